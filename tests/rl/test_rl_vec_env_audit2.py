"""icub_collab_env.rl.make_vec_env: env ids of the ``module:id`` form (mutation audit, 2)."""

import pytest

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import make_vec_env

pytest.importorskip("stable_baselines3")

ENV = "icub_collab_env/Heights-v0"


@pytest.mark.parametrize("env_id", [ENV, f"icub_collab_env:{ENV}"])
@pytest.mark.parametrize("vec_env", ["dummy", "subproc"])
def test_make_vec_env_takes_plain_and_module_prefixed_ids(env_id, vec_env, monkeypatch):
    """gymnasium's ``module:id`` ids work with either vectorisation (subproc stood in for)."""
    import stable_baselines3.common.vec_env as sb3_vec
    from stable_baselines3.common.vec_env import DummyVecEnv

    class InProcess(DummyVecEnv):
        pass

    monkeypatch.setattr(sb3_vec, "SubprocVecEnv", InProcess)
    venv = make_vec_env(env_id, "ppo_nohist", n_envs=1, vec_env=vec_env)
    assert venv.envs[0].spec.id == ENV and venv.reset().shape == (1, 31)
    venv.close()
