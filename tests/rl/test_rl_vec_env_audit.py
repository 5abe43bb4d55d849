"""icub_collab_env.rl: the training env stack and the hyperparameter files (mutation audit).

make_vec_env, wrap_env, load_hyperparams and run_env_kwargs against their docstrings and
docs/rl.md.
"""

import json

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import load_hyperparams, make_vec_env, run_env_kwargs, wrap_env

pytest.importorskip("stable_baselines3")

ENV = "icub_collab_env/Heights-v0"


def test_make_vec_env_defaults_to_one_env_reset_with_seed_0():
    """Defaults: n_envs=1, seed=0 (env i is reset first with seed + i), no normalisation."""
    venv = make_vec_env(ENV, "ppo_nohist")
    assert venv.num_envs == 1
    want, _ = gym.make(ENV).reset(seed=0)
    np.testing.assert_array_equal(venv.reset()[0], want)
    venv.close()


def test_make_vec_env_arguments_reach_every_env(tmp_path):
    """n_envs, seed (env i: seed + i), env_kwargs (gymnasium.make) and the Monitor files."""
    kw = {"max_hand_speed": 0.1}
    venv = make_vec_env(ENV, "ppo_nohist", n_envs=2, seed=3, env_kwargs=kw, monitor_dir=tmp_path)
    assert venv.num_envs == 2
    assert [e.unwrapped.max_hand_speed for e in venv.envs] == [0.1, 0.1]
    obs = venv.reset()
    for i in range(2):
        np.testing.assert_array_equal(obs[i], gym.make(ENV, **kw).reset(seed=3 + i)[0])
    venv.close()
    for i in range(2):
        header = (tmp_path / f"{i}.monitor.csv").read_text().splitlines()[1]
        assert header.split(",") == ["r", "l", "t", "is_success"]


def test_wrap_env_passes_the_wrapper_kwargs_on():
    """wrapper_kwargs go to HistoryWrapper (window, stride) or GoalConditionedWrapper."""
    env = wrap_env(gym.make(ENV), "history", {"window": 4, "stride": 2})
    # 31 raw numbers, 4 samples of 6 numbers, the 12-number guided summary.
    assert env.observation_space.shape == (31 + 4 * 6 + 12,)
    assert wrap_env(gym.make(ENV), "history").observation_space.shape == (31 + 60,)
    dense = wrap_env(gym.make(ENV), "goal", {"reward_type": "dense"})
    ag, dg = np.zeros((1, 3)), np.array([[0.2, 0.0, 0.0]])
    np.testing.assert_allclose(dense.compute_reward(ag, dg, None), [-0.2])
    with pytest.raises(ValueError, match="raw"):
        wrap_env(gym.make(ENV), "raw", {"window": 4})


def test_make_vec_env_normalize_takes_vecnormalize_kwargs():
    """normalize: a dict of VecNormalize arguments, True for its defaults, falsy for none."""
    from stable_baselines3.common.vec_env import VecNormalize

    venv = make_vec_env(ENV, "ppo", normalize={"norm_reward": False, "clip_obs": 5.0})
    assert isinstance(venv, VecNormalize) and not venv.norm_reward and venv.clip_obs == 5.0
    venv.close()
    venv = make_vec_env(ENV, "ppo", normalize=True)
    assert isinstance(venv, VecNormalize) and venv.norm_reward and venv.clip_obs == 10.0
    venv.close()
    assert not isinstance(make_vec_env(ENV, "ppo", normalize=False), VecNormalize)
    # The goal variant normalises the three parts of its dict unless told otherwise.
    keys = ["observation", "achieved_goal", "desired_goal"]
    assert make_vec_env(ENV, "sac_her", normalize=True).norm_obs_keys == keys
    venv = make_vec_env(ENV, "sac_her", normalize={"norm_obs_keys": ["observation"]})
    assert venv.norm_obs_keys == ["observation"]


def test_load_hyperparams_merges_the_env_section_over_the_defaults(tmp_path):
    """A top-level ``defaults`` section is merged under the env's section."""
    path = tmp_path / "hp.yml"
    path.write_text(
        "defaults:\n  n_envs: 4\n  gamma: 0.9\n"
        f"{ENV}:\n  gamma: 0.99\n  n_timesteps: 1000\n"
        "icub_collab_env/FLT-v0:\n"
    )
    assert load_hyperparams(path, ENV) == {"n_envs": 4, "gamma": 0.99, "n_timesteps": 1000}
    assert load_hyperparams(path, "icub_collab_env/FLT-v0") == {"n_envs": 4, "gamma": 0.9}
    sections = r"sections: \['icub_collab_env/Heights-v0', 'icub_collab_env/FLT-v0'\]"
    with pytest.raises(
        ValueError, match="no section for 'icub_collab_env/Sorting-v0'.*" + sections
    ):
        load_hyperparams(path, "icub_collab_env/Sorting-v0")
    path.write_text("")  # an empty file has no section either
    with pytest.raises(ValueError, match="no section"):
        load_hyperparams(path, ENV)


def test_run_env_kwargs_is_empty_unless_the_run_has_some(tmp_path):
    """The env_kwargs of config.json's hyperparams; {} without config.json or without them."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "model.zip").write_bytes(b"")
    assert run_env_kwargs(run) == {}
    for cfg in ({"algo": "ppo"}, {"hyperparams": None}, {"hyperparams": {"n_envs": 4}}):
        (run / "config.json").write_text(json.dumps(cfg))
        assert run_env_kwargs(run) == {} and run_env_kwargs(run / "model.zip") == {}
    cfg = {"hyperparams": {"env_kwargs": {"max_hand_speed": 0.1}}}
    (run / "config.json").write_text(json.dumps(cfg))
    assert run_env_kwargs(run / "model.zip") == {"max_hand_speed": 0.1}


def test_make_vec_env_refuses_an_unknown_algo_or_vectorisation():
    with pytest.raises(ValueError, match="unknown vec_env 'shm'"):
        make_vec_env(ENV, "ppo", vec_env="shm")
    with pytest.raises(ValueError, match="unknown algo 'dqn'"):
        make_vec_env(ENV, "dqn")


def test_make_vec_env_subproc_selects_subprocvecenv(monkeypatch):
    """vec_env="subproc" vectorises with SubprocVecEnv (stood in for: no worker processes)."""
    import stable_baselines3.common.vec_env as sb3_vec
    from stable_baselines3.common.vec_env import DummyVecEnv

    class InProcess(DummyVecEnv):
        pass

    monkeypatch.setattr(sb3_vec, "SubprocVecEnv", InProcess)
    venv = make_vec_env(ENV, "ppo", n_envs=2, vec_env="subproc")
    assert type(venv) is InProcess and venv.reset().shape == (2, 91)
    venv.close()
    assert type(make_vec_env(ENV, "ppo")) is DummyVecEnv
