"""icub_collab_env.rl: RLPolicy's episode handling and evaluate_run's record (mutation audit, 2).

The models are untrained (no learning): what is tested is how RLPolicy feeds them, per its
docstrings: ``reset()`` / ``episode_start`` begin a new episode, the LSTM state is passed
through, the HER policy needs the goal of the episode; and what evaluate_run records.
"""

import json
import time

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import RLPolicy, algo_class, evaluate_run, make_vec_env

pytest.importorskip("stable_baselines3")

ENV = "icub_collab_env/Heights-v0"


def _model(algo, policy="MlpPolicy", **kwargs):
    venv = make_vec_env(ENV, algo)
    model = algo_class(algo)(policy, venv, seed=0, device="cpu", **kwargs)
    venv.close()
    return model


def _episode(seed, steps, release=0.3):
    """Raw observations of a seeded episode driven by a fixed action."""
    env = gym.make(ENV)
    obs, _ = env.reset(seed=seed, options={"release_fraction": release})
    out = [obs]
    for _ in range(steps - 1):
        obs, *_ = env.step(np.array([0.3, -0.2, 0.1], dtype=np.float32))
        out.append(obs)
    return out


def _actions(policy, episode, first=None):
    """Actions of ``policy`` on an episode; ``first``: predict kwargs of its first step."""
    acts = [policy.predict(episode[0], **(first or {}))[0]]
    acts += [policy.predict(obs)[0] for obs in episode[1:]]
    return np.array(acts)


@pytest.fixture(scope="module")
def history_model():
    return _model("ppo", n_steps=64)


def test_reset_and_episode_start_begin_a_new_history(history_model):
    """After reset(), or with episode_start=True, the history restarts from that observation."""
    a, b = _episode(0, 40), _episode(1, 20, release=0.5)
    fresh = _actions(RLPolicy(history_model, "history"), b)
    for first in (None, {"episode_start": True}, {"episode_start": np.array([True])}):
        policy = RLPolicy(history_model, "history")
        _actions(policy, a)
        if first is None:
            policy.reset()
        np.testing.assert_array_equal(_actions(policy, b, first), fresh)
    # Without either, the second episode's features continue the first one's.
    policy = RLPolicy(history_model, "history")
    _actions(policy, a)
    assert not np.array_equal(_actions(policy, b, {"episode_start": False}), fresh)


def test_recurrent_policy_passes_the_lstm_state_through():
    """RecurrentPPO: the state goes to the model and back; episode_start resets it."""
    model = _model("recurrent_ppo", "MlpLstmPolicy", n_steps=32, batch_size=32)
    policy = RLPolicy(model, "raw")
    episode = _episode(2, 15)
    state, want_state, start = None, None, True
    for obs in episode:
        action, state = policy.predict(obs, state=state, episode_start=start)
        want, want_state = model.predict(
            obs[None], state=want_state, episode_start=np.array([start]), deterministic=True
        )
        np.testing.assert_array_equal(action, want.reshape(-1))
        start = False
    # A new episode with the last episode's state: the LSTM starts again from zeros.
    first, _ = RLPolicy(model, "raw").predict(episode[0])
    np.testing.assert_array_equal(policy.predict(episode[0], state, episode_start=True)[0], first)
    policy.reset()
    np.testing.assert_array_equal(policy.predict(episode[0], state)[0], first)
    # Mid-episode the state matters (an untrained LSTM still carries its input forward).
    assert not np.array_equal(policy.predict(episode[0], state, episode_start=False)[0], first)


def test_her_policy_needs_the_goal_of_the_episode():
    """predict needs observe_info(info) first; reset() forgets the goal of the episode."""
    model = _model("sac_her", "MultiInputPolicy", buffer_size=100)
    policy = RLPolicy(model, "goal")
    env = gym.make(ENV)
    obs, info = env.reset(seed=0)
    with pytest.raises(RuntimeError, match=r"needs observe_info\(info\) before predict"):
        policy.predict(obs)
    policy.observe_info(info)
    action, _ = policy.predict(obs)
    assert action.shape == (3,)
    policy.reset()
    with pytest.raises(RuntimeError, match="needs observe_info"):
        policy.predict(obs)


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory, history_model):
    folder = tmp_path_factory.mktemp("ppo2") / "run"
    folder.mkdir()
    history_model.save(str(folder / "model.zip"))
    (folder / "config.json").write_text(json.dumps({"algo": "ppo", "env": ENV}))
    return folder


def test_evaluate_run_records_the_wall_clock_of_the_evaluation(ppo_run, tmp_path):
    """wall_s: seconds taken by the evaluation, within the time of the whole call."""
    out = tmp_path / "e.json"
    t0 = time.perf_counter()
    evaluate_run(ppo_run, ENV, episodes=1, releases=(0.4,), json_out=out)
    elapsed = time.perf_counter() - t0
    wall = json.loads((tmp_path / "e.config.json").read_text())["wall_s"]
    assert 0 < wall <= elapsed + 0.01


class _Stop(Exception):
    pass


def test_evaluate_run_shows_a_progress_bar_only_when_asked(ppo_run, monkeypatch):
    """progress (default False) goes to the evaluation loop."""
    import predictor.evaluation as pe

    seen = []

    def spy(env, agents, releases, episodes, seed=0, progress=False, **kwargs):
        seen.append(progress)
        raise _Stop

    monkeypatch.setattr(pe, "evaluate", spy)
    for kw in ({}, {"progress": True}, {"progress": False}):
        with pytest.raises(_Stop):
            evaluate_run(ppo_run, ENV, **kw)
    assert seen == [False, True, False]
