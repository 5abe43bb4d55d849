"""run_episode's and evaluate()'s protocol with an agent that records what it is given."""

import time

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from predictor.evaluation import evaluate, run_episode

from .conftest import FLT, HEIGHTS


class Recorder:
    """Zero actions; records every call the loop makes."""

    def __init__(self, uses_info=False):
        self.uses_info = uses_info
        self.calls = []

    def reset(self):
        self.calls.append(("reset",))

    def observe_info(self, info):
        self.calls.append(("info", info["phase"], float(info["time"])))

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        flag = bool(np.asarray(episode_start).ravel()[0])
        self.calls.append(("predict", flag, deterministic, float(obs[27])))
        return np.zeros(3, np.float32), state


def test_the_loop_resets_then_shows_info_after_the_reset_and_every_step():
    env = gym.make(FLT)
    rec = Recorder(uses_info=True)
    t0 = time.perf_counter()
    res = run_episode(env, rec, 3, {"target": 1, "release_fraction": 0.3})
    wall_ms = (time.perf_counter() - t0) * 1e3
    calls = rec.calls
    assert res.env == FLT and res.seed == 3 and res.target == "left"
    assert calls[0] == ("reset",) and calls[1][:2] == ("info", "guided")
    assert calls[1][2] == 0.0  # the info of env.reset
    predicts = [c for c in calls if c[0] == "predict"]
    infos = [c for c in calls if c[0] == "info"]
    assert len(predicts) == res.steps and len(infos) == res.steps + 1
    # predict, then the info of that step, alternately
    assert [c[0] for c in calls[2:]] == ["predict", "info"] * res.steps
    # episode_start only on the first call; always deterministic
    assert [p[1] for p in predicts] == [True] + [False] * (res.steps - 1)
    assert all(p[2] is True for p in predicts)
    # the latencies are the wall times of the predict calls
    assert len(res.latency_ms) == res.steps
    assert min(res.latency_ms) >= 0.0 and sum(res.latency_ms) <= wall_ms
    # an agent without uses_info is reset but never shown info
    plain = Recorder()
    run_episode(env, plain, 3, {"target": 1, "release_fraction": 0.3})
    assert plain.calls[0] == ("reset",)
    assert not [c for c in plain.calls if c[0] == "info"]


def test_time_to_reach_is_from_the_release_to_the_first_step_within_the_radius():
    from predictor.evaluation import make_agent

    class Infos(gym.Wrapper):
        def step(self, action):
            out = super().step(action)
            self.infos.append(out[-1])
            return out

    env = Infos(gym.make(HEIGHTS))
    env.infos = []
    opts = {"target": 2, "release_fraction": 0.3}
    res = run_episode(env, make_agent("oracle", env), 4, opts, record=True)
    radius = env.unwrapped.success_radius
    auto = [i for i in env.infos if i["phase"] == "autonomous"]
    t_release = auto[0]["release_time"]
    first = next(i for i in auto if i["goal_distance"] <= radius)
    assert res.release_time_s == pytest.approx(t_release)
    assert res.time_to_reach_s == pytest.approx(first["time"] - t_release)
    assert 0.0 < res.time_to_reach_s < first["time"]
    assert res.success and res.goal_error_m == pytest.approx(env.infos[-1]["goal_distance"])
    # the recorded path: the palm of every observation, from the reset's to the last one
    assert len(res.actions) == res.steps and len(res.path) == res.steps + 1
    goal = env.infos[-1]["target_position"]
    assert np.linalg.norm(np.subtract(res.path[-1], goal)) == pytest.approx(res.goal_error_m)
    assert np.linalg.norm(np.subtract(res.path[0], goal)) > 0.05


def test_evaluate_balances_the_targets_and_pairs_the_seeds():
    """Episode j aims at target j mod K with seed seed + j, the same for every agent."""
    env = gym.make(FLT)
    seen = []
    out = evaluate(env, {"a": Recorder(), "b": Recorder()}, [0.9], 4, seed=30, callback=seen.append)
    assert seen == out and len(out) == 8
    names = list(env.unwrapped.task_spec.target_names)
    for name in ("a", "b"):
        rs = [r for r in out if r.agent == name]
        assert [r.seed for r in rs] == [30, 31, 32, 33]
        assert [r.target for r in rs] == [names[j % len(names)] for j in range(4)]
        assert all(r.release == 0.9 for r in rs)


def test_the_progress_bar_is_shown_only_when_asked_and_names_the_env(capsys):
    env = gym.make(FLT, max_episode_steps=5)  # short episodes
    evaluate(env, {"a": Recorder()}, [0.5], 1)
    assert capsys.readouterr().err == ""
    evaluate(env, {"a": Recorder()}, [0.5], 1, progress=True)
    assert "evaluate FLT-v0" in capsys.readouterr().err
