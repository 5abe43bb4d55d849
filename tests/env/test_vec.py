"""Every registered id runs in SB3's SubprocVecEnv (issue 3)."""

import numpy as np
import pytest

import icub_collab_env

ALL_IDS = [eid for eid, _, _ in icub_collab_env.ALL_ENV_IDS]


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_subproc_vec_env(env_id):
    vec = pytest.importorskip("stable_baselines3.common.env_util")
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # "module:id" makes each worker process import the package, which registers the ids.
    venv = vec.make_vec_env(
        f"icub_collab_env:{env_id}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv
    )
    try:
        obs = venv.reset()
        assert obs.shape == (2, *venv.observation_space.shape)
        zero = np.zeros((2, *venv.action_space.shape), dtype=np.float32)
        for _ in range(20):
            obs, rew, done, info = venv.step(zero)
        assert np.all(np.isfinite(obs)) and len(info) == 2
        assert not np.array_equal(obs[0], obs[1])
    finally:
        venv.close()
