"""icub_collab_env.rl: loading runs, RLPolicy and evaluate_run (mutation audit).

The runs here are untrained models saved straight after construction (no learning): what is
tested is the plumbing around them, not what they learnt.
"""

import json

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import RLPolicy, algo_class, evaluate_run, load_policy, make_vec_env
from icub_collab_env.wrappers import HistoryWrapper

pytest.importorskip("stable_baselines3")

ENV = "icub_collab_env/Heights-v0"


def _save_untrained(algo, folder, config=None, **kwargs):
    """An untrained model of ``algo`` in ``folder/model.zip`` (plus ``config.json``)."""
    venv = make_vec_env(ENV, algo)
    model = algo_class(algo)("MlpPolicy", venv, seed=0, device="cpu", **kwargs)
    folder.mkdir(parents=True, exist_ok=True)
    model.save(str(folder / "model.zip"))
    venv.close()
    if config is not None:
        (folder / "config.json").write_text(json.dumps(config))
    return folder


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    """An untrained PPO + history run of Heights-v0 (model.zip and config.json)."""
    folder = tmp_path_factory.mktemp("ppo") / "run"
    return _save_untrained("ppo", folder, {"algo": "ppo", "env": ENV}, n_steps=64)


class _Stop(Exception):
    pass


def test_evaluate_run_defaults_are_those_of_the_evaluate_script(ppo_run, monkeypatch):
    """30 episodes per release fraction 0.2-0.6, from seed 100 (scripts/evaluate.py)."""
    import predictor.evaluation as pe

    seen = {}

    def spy(env, agents, releases, episodes, seed=0, **kwargs):
        seen.update(agents=list(agents), releases=releases, episodes=episodes, seed=seed)
        raise _Stop

    monkeypatch.setattr(pe, "evaluate", spy)
    with pytest.raises(_Stop):
        evaluate_run(ppo_run, ENV)
    assert seen == dict(agents=["ppo"], releases=[0.2, 0.3, 0.4, 0.5, 0.6], episodes=30, seed=100)


def test_evaluate_run_records_its_settings_next_to_the_rows(ppo_run, tmp_path):
    """json_out: the rows, plus .config.json (what was evaluated, how) and .episodes.json."""
    run = ppo_run
    out = tmp_path / "ev" / "new" / "e.json"  # missing folders are made
    rows = evaluate_run(run, ENV, episodes=1, releases=(0.3,), seed=7, json_out=out, name="u")
    assert json.loads(out.read_text()) == rows and rows[0]["agent"] == "u"
    meta = json.loads((out.parent / "e.config.json").read_text())
    assert meta["function"] == "icub_collab_env.rl.evaluate_run"
    assert meta["model"] == str(run) and meta["env"] == ENV and meta["env_kwargs"] == {}
    assert meta["agent"] == "u" and meta["episodes"] == 1 and meta["releases"] == [0.3]
    assert meta["seed"] == 7 and meta["deterministic"] is True and meta["wall_s"] >= 0
    episodes = json.loads((out.parent / "e.episodes.json").read_text())
    assert len(episodes) == 1


def _save_untrained_her(env_id, folder):
    from stable_baselines3 import HerReplayBuffer

    venv = make_vec_env(env_id, "sac_her")
    model = algo_class("sac_her")(
        "MultiInputPolicy", venv, replay_buffer_class=HerReplayBuffer, buffer_size=2000,
        learning_starts=0, seed=0, device="cpu",
    )  # fmt: skip
    folder.mkdir(parents=True, exist_ok=True)
    model.save(str(folder / "model.zip"))
    venv.close()
    return folder


def test_her_model_without_config_loads_with_the_algo_given(tmp_path):
    """A bare SAC + HER model.zip (no config.json) loads with algo= and acts on raw obs."""
    _save_untrained_her(ENV, tmp_path)
    with pytest.raises(ValueError, match="config.json is missing; give algo="):
        load_policy(tmp_path)
    policy = load_policy(tmp_path / "model.zip", algo="sac_her")
    assert policy.uses_info and policy.vecnormalize is None
    env = gym.make(ENV)
    obs, info = env.reset(seed=0)
    policy.reset()
    policy.observe_info(info)
    action, _ = policy.predict(obs)
    assert action.shape == (3,) and np.all(np.abs(action) <= 1)


def test_policy_rebuilds_the_history_of_the_run_s_wrapper_kwargs(tmp_path):
    """A run trained with window=4, stride=2 sees the wrapper's observation at every step."""
    wkw = {"window": 4, "stride": 2}
    venv = make_vec_env(ENV, "ppo", wrapper_kwargs=wkw)
    model = algo_class("ppo")("MlpPolicy", venv, n_steps=64, seed=0, device="cpu")
    model.save(str(tmp_path / "model.zip"))
    venv.close()
    cfg = {"algo": "ppo", "env": ENV, "wrapper_kwargs": wkw}
    (tmp_path / "config.json").write_text(json.dumps(cfg))
    policy = load_policy(tmp_path)
    raw_env, wrapped_env = gym.make(ENV), HistoryWrapper(gym.make(ENV), **wkw)
    raw, _ = raw_env.reset(seed=0)
    wrapped, _ = wrapped_env.reset(seed=0)
    for _ in range(30):  # the features carry over from step to step within the episode
        action, _ = policy.predict(raw)
        np.testing.assert_array_equal(action, model.predict(wrapped, deterministic=True)[0])
        raw, *_ = raw_env.step(action)
        wrapped, *_ = wrapped_env.step(action)


def test_policy_actions_are_deterministic_by_default(ppo_run):
    """predict(obs) gives the model's deterministic action (the evaluation's setting)."""
    policy = load_policy(ppo_run)
    obs, _ = gym.make(ENV).reset(seed=0)
    first, _ = policy.predict(obs)
    for _ in range(3):
        policy.reset()
        np.testing.assert_array_equal(policy.predict(obs)[0], first)


def test_rl_policy_defaults_and_frozen_statistics():
    """RLPolicy: named "rl" by default, HER reads info, VecNormalize switched to evaluation."""
    from types import SimpleNamespace

    stats = SimpleNamespace(training=True)
    policy = RLPolicy(None, "raw", vecnormalize=stats)
    assert policy.name == "rl" and not policy.uses_info and stats.training is False
    assert RLPolicy(None, "goal").uses_info and not RLPolicy(None, "history").uses_info
    assert RLPolicy(None, "history", name="ppo").name == "ppo"
    with pytest.raises(ValueError, match="unknown variant 'memory'"):
        RLPolicy(None, "memory")
