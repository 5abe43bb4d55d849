"""The env runs in SB3's SubprocVecEnv (issue 3)."""

import numpy as np
import pytest


def test_subproc_vec_env():
    vec = pytest.importorskip("stable_baselines3.common.env_util")
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # "module:id" makes each worker process import the package, which registers the ids.
    venv = vec.make_vec_env(
        "icub_collab_env:icub_collab_env/FLT-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv
    )
    try:
        obs = venv.reset()
        assert obs.shape == (2, 31)
        for _ in range(20):
            obs, rew, done, info = venv.step(np.zeros((2, 3), dtype=np.float32))
        assert np.all(np.isfinite(obs)) and len(info) == 2
        assert not np.array_equal(obs[0], obs[1])
    finally:
        venv.close()
