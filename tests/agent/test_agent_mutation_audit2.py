"""Agent, references and evaluation: documented behaviour a mutation audit found unchecked.

Small hand-made observations, stand-in models and stand-in SB3 modules keep these fast; each
test checks what a docstring or docs/agent.md says, not incidental numbers.
"""

import sys
import types
import warnings

import numpy as np
import pytest

from predictor.agent import ObsLayout, ProMPAgent
from predictor.evaluation import load_sb3, markdown_table, recognise_recordings

from .conftest import HEIGHTS, MOVED_LAYOUT, reach_obs, to_moved_layout, wrench_release_step

LAY = ObsLayout()


def release(agent, k_release=40, size=LAY.size):
    agent.reset()
    for k in range(k_release):
        agent.act(reach_obs(k, size=size))
    return agent.act(reach_obs(k_release, contact=0.0, size=size))


# ---------------------------------------------------------------- the ProMP agent


def test_reset_forgets_the_episode(heights_model):
    """Before the release (and after a reset) there is no task, plan, prediction or release."""
    agent = ProMPAgent(heights_model)

    def forgotten():
        assert agent.phase == "guided" and not agent.stalled
        assert agent.chosen_task is None and agent.task_ is None
        assert agent.prediction_ is None and agent.recognition_ is None
        assert agent.release_time_ is None and agent.reference_ is None

    forgotten()
    release(agent)
    assert agent.prediction_ is not None and agent.reference_ is not None
    agent.reset()
    forgotten()
    assert not np.any(agent.act(reach_obs(0)))  # guided again: zero actions


def test_a_two_point_continuation_still_has_the_paths_velocity_as_feed_forward(heights_model):
    """n_points >= 2 is allowed: with 2 points the path still runs over the remaining time, and
    the command at the release is its velocity (feed-forward), not a P term alone."""
    agent = ProMPAgent(heights_model, n_points=2, gain=10.0, max_hand_speed=0.5)
    action = release(agent)
    assert agent.phase == "tracking"
    ref_t, ref_pos = agent.reference_
    assert len(ref_t) == 2 and ref_t[-1] > ref_t[0]
    v = (ref_pos[1] - ref_pos[0]) / (ref_t[1] - ref_t[0])
    expected = v / 0.5 / max(1.0, np.abs(v / 0.5).max())  # the hand is on the path
    assert np.abs(expected).max() > 0.05
    np.testing.assert_allclose(action, expected, atol=1e-6)


# ---------------------------------------------------------------- the evaluation


def test_markdown_table_has_one_cell_per_column_and_dashes_for_missing_values():
    row = {
        "env": "icub_collab_env/Heights-v3",
        "agent": "hold",
        "release": 0.4,
        "episodes": 3,
        "success_pct": 0.0,
        "goal_err_median_mm": 80.5,
        "goal_err_p90_mm": 120.0,
        "recognition_pct": None,
        "stall_pct": 0.0,
        "time_to_reach_median_s": None,
        "latency_median_ms": 0.01,
    }
    lines = markdown_table([row]).splitlines()
    assert len(lines) == 3
    cells = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines]
    head, rule, body = cells
    assert len(head) == len(rule) == len(body) == 11  # a valid Markdown table
    assert all(c == "---" for c in rule)
    named = dict(zip(head, body, strict=True))
    assert named["env"] == "Heights-v3" and named["agent"] == "hold"
    assert named["release"] == "0.40" and named["episodes"] == "3"
    assert named["goal err median mm"] == "80.5" and named["goal err p90 mm"] == "120.0"
    assert named["recognition %"] == "-" and named["time to reach s"] == "-"
    assert named["latency median ms"] == "0.01"


class _Algo:
    """Stands in for an SB3 algorithm class: load returns what it was asked to load."""

    @classmethod
    def load(cls, path, device="auto"):
        return (cls.__name__, path, device)


def _fake_module(name, **classes):
    mod = types.ModuleType(name)
    for cls_name, value in classes.items():
        setattr(mod, cls_name, value)
    return mod


def test_load_sb3_finds_the_named_class_case_insensitively_then_in_sb3_contrib(monkeypatch):
    """load_sb3 looks the algorithm up by class name (case-insensitive) in stable_baselines3,
    then in sb3_contrib, and loads it on the CPU."""
    ppo, sac, tqc = (type(n, (_Algo,), {}) for n in ("PPO", "SAC", "TQC"))
    sb3 = _fake_module("stable_baselines3", A2C=type("A2C", (_Algo,), {}), PPO=ppo, SAC=sac)
    sb3.ppo = "a module attribute of the same name, not a class"
    contrib = _fake_module("sb3_contrib", ARS=type("ARS", (_Algo,), {}), TQC=tqc)
    monkeypatch.setitem(sys.modules, "stable_baselines3", sb3)
    monkeypatch.setitem(sys.modules, "sb3_contrib", contrib)
    assert load_sb3("run/model.zip", "sac") == ("SAC", "run/model.zip", "cpu")
    assert load_sb3("m.zip") == ("PPO", "m.zip", "cpu")
    assert load_sb3("m.zip", "TQC") == ("TQC", "m.zip", "cpu")  # from sb3_contrib
    with pytest.raises(ValueError, match="unknown SB3 algorithm 'DQN'"):
        load_sb3("m.zip", "DQN")


class _ScoringModel:
    """Stands in for an IntentionModel: records what it observes, predicts a fixed answer."""

    tasks_ = ["left", "right"]

    def __init__(self, answers):
        self.answers, self.seen = answers, []

    def predict(self, t, y):
        self.seen.append((np.asarray(t).copy(), np.asarray(y).copy()))
        task, goal = self.answers[len(self.seen) - 1]
        return types.SimpleNamespace(task=task, goal_mean=np.asarray(goal, float))


def _recording(n, end, wrench_value):
    t = 0.01 * np.arange(n)
    pos = np.outer(np.linspace(0, 1, n), end)
    return types.SimpleNamespace(time=t, position=pos, wrench=np.full((n, 6), wrench_value))


def test_recognise_recordings_observes_the_fraction_and_scores_task_and_end_point():
    """Each recording is observed up to round(fraction * n) samples (position, plus the
    wrench when it is a feature); recognition and the median end-point error per fraction."""
    data = {
        "left": [_recording(20, [0.1, 0.0, 0.0], 1.0), _recording(10, [0.2, 0.0, 0.0], 2.0)],
        "right": [_recording(30, [0.0, 0.3, 0.0], 3.0)],
    }
    # end-point errors 10, 50 and 20 mm; the second recording is recognised wrongly
    answers = [("left", [0.11, 0, 0]), ("right", [0.25, 0, 0]), ("right", [0, 0.3, 0.02])]
    model = _ScoringModel(answers)
    (row,) = recognise_recordings(model, data, [0.4], features=("position", "wrench"))
    assert [len(t) for t, _ in model.seen] == [8, 4, 12]  # round(0.4 n) samples
    for (t, y), rec in zip(model.seen, [*data["left"], *data["right"]], strict=True):
        n = len(t)
        np.testing.assert_array_equal(t, rec.time[:n])
        np.testing.assert_array_equal(y, np.hstack([rec.position[:n], rec.wrench[:n]]))
    assert row["observed"] == 0.4 and row["n_tests"] == 3
    assert row["recognition_pct"] == pytest.approx(100 * 2 / 3, abs=0.05)
    assert row["recognition_by_task_pct"] == {"left": 50.0, "right": 100.0}
    assert row["endpoint_median_mm"] == pytest.approx(20.0)
    # position only: the wrench is not fed
    model = _ScoringModel(answers)
    recognise_recordings(model, data, [0.4])
    assert [y.shape[1] for _, y in model.seen] == [3, 3, 3]


def test_recognise_recordings_skips_recordings_left_with_too_little_to_predict():
    """At least 2 samples are observed; a recording left with fewer than 2 to predict is not
    tested; a fraction that tests nothing gives None, not NaN, and no warning."""
    short, long_ = _recording(3, [0.1, 0.0, 0.0], 0.0), _recording(20, [0.1, 0.0, 0.0], 0.0)
    model = _ScoringModel([("left", [0.1, 0, 0])] * 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        low, high = recognise_recordings(model, {"left": [short, long_]}, [0.05, 0.9])
    # 0.05: 2 samples of each (the floor); the 3-sample recording has 1 left, so it is skipped;
    # 0.9: 18 of 20 leave 2 to predict, so the long one is tested; the short one never is
    assert [len(t) for t, _ in model.seen] == [2, 18]
    assert low["n_tests"] == 1 and high["n_tests"] == 1
    model = _ScoringModel([])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (row,) = recognise_recordings(model, {"left": [short]}, [0.5])
    assert row["n_tests"] == 0 and model.seen == []
    assert row["recognition_pct"] is None and row["endpoint_median_mm"] is None
    assert row["recognition_by_task_pct"] == {}


def test_rl_agent_of_an_env_built_without_gym_make_is_loaded_without_an_env_check(monkeypatch):
    """make_agent("rl") hands the env's id to load_policy for the check, None without a spec."""
    import gymnasium as gym

    from icub_collab_env.envs.collab_v0 import ICubCollabEnv
    from predictor.evaluation import make_agent, make_env

    seen = []
    monkeypatch.setattr(
        "icub_collab_env.rl.load_policy", lambda path, algo, env_id: seen.append(env_id) or path
    )
    bare = gym.wrappers.TimeLimit(ICubCollabEnv(task="heights"), 5)
    assert bare.spec is None
    assert make_agent("rl", bare, rl_path="run") == "run"
    made = make_env(HEIGHTS)
    make_agent("rl", made, rl_path="run", rl_algo="ppo")
    assert seen == [None, HEIGHTS]
    bare.close()
    made.close()


# ---------------------------------------------------------------- the reference agents


def test_the_true_duration_ceiling_reports_the_recognition_it_committed_on(heights_model):
    """recognition_ is the task posterior at the release: for the ceiling, the one under the
    told duration, whose MAP task is the one executed."""
    from predictor.references import ProMPTrueDurationAgent

    agent = ProMPTrueDurationAgent(heights_model, settle_s=0.1)
    agent.observe_info({"movement_end_time": 0.9, "target_name": "top"})
    release(agent, 25)
    assert agent.phase == "tracking"
    told = agent.prediction_.recognition
    assert agent.recognition_.map_task == told.map_task == agent.chosen_task
    np.testing.assert_allclose(agent.recognition_.posterior, told.posterior)


class _Told:
    """The fitted model, recording how it is told the duration."""

    def __init__(self, model):
        self._model, self.priors = model, []

    def __getattr__(self, name):
        return getattr(self._model, name)

    def with_known_duration(self, duration, duration_prior=False):
        self.priors.append(duration_prior)
        return self._model.with_known_duration(duration, duration_prior=duration_prior)


def test_the_true_duration_ceiling_compares_the_tasks_without_the_duration_prior_by_default(
    heights_model,
):
    """By default the tasks are compared by their likelihood at the told duration alone;
    duration_prior=True adds the duration's prior density."""
    from predictor.references import ProMPTrueDurationAgent

    for kwargs, expected in (({}, [False]), ({"duration_prior": True}, [True])):
        agent = ProMPTrueDurationAgent(heights_model, **kwargs)
        agent.model = _Told(heights_model)
        agent.observe_info({"movement_end_time": 0.9, "target_name": "top"})
        release(agent, 25)
        assert agent.model.priors == expected


def test_the_agents_default_speeds_are_the_envs():
    """max_hand_speed (and max_hand_rot_speed) are documented as the env's: the defaults match
    the env's defaults, so an agent built without make_agent commands the right speed."""
    import inspect

    from icub_collab_env.envs.collab_v0 import ICubCollabEnv
    from predictor import references

    env_defaults = inspect.signature(ICubCollabEnv).parameters
    speed = env_defaults["max_hand_speed"].default
    rot_speed = env_defaults["max_hand_rot_speed"].default
    for cls in (ProMPAgent, references.ReleaseAgent, references.ProMPTrueDurationAgent):
        params = inspect.signature(cls).parameters
        if "max_hand_speed" in params:
            assert params["max_hand_speed"].default == speed, cls
    for agent in (
        references.HoldAgent(),
        references.ExtrapolateAgent(),
        references.OracleAgent(),
        references.NearestAgent({"a": [0.0, 0.0, 0.0]}),
    ):
        assert agent.max_hand_speed == speed, type(agent)
    assert references.OracleAgent().max_hand_rot_speed == rot_speed
    assert inspect.signature(ProMPAgent).parameters["max_hand_rot_speed"].default == rot_speed


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": -0.1}, "horizon must be >= 0 s"),
        ({"horizon": float("nan")}, "horizon must be >= 0 s"),
        ({"max_hand_speed": 0.0}, "max_hand_speed and gain must be > 0"),
        ({"gain": -1.0}, "max_hand_speed and gain must be > 0"),
    ],
)
def test_the_extrapolating_reference_refuses_a_negative_horizon_or_speed(kwargs, match):
    from predictor.references import ExtrapolateAgent

    with pytest.raises(ValueError, match=match):
        ExtrapolateAgent(**kwargs)
    ExtrapolateAgent(horizon=0.0)  # a zero horizon stops at once: allowed


def test_the_agent_reads_the_observation_through_the_layout_it_is_given(heights_model):
    """A layout with other indices: the agent fed the same reach there plans the same path."""
    moved, remap = MOVED_LAYOUT, to_moved_layout

    plain, other = ProMPAgent(heights_model), ProMPAgent(heights_model, layout=moved)
    assert other.layout is moved
    plain.reset()
    other.reset()
    for k in range(41):
        obs = reach_obs(k, contact=float(k < 40))
        np.testing.assert_array_equal(other.act(remap(obs)), plain.act(obs))
    assert other.phase == plain.phase == "tracking" and other.release_time_ == 0.4
    assert other.chosen_task == plain.chosen_task
    for a, b in zip(other.reference_, plain.reference_, strict=True):
        np.testing.assert_array_equal(a, b)


def test_load_config_without_a_section_for_the_env_names_the_sections(tmp_path):
    """Raises ValueError (documented) naming the env sections, not a KeyError."""
    from predictor.evaluation import load_config

    path = tmp_path / "promp.yaml"
    path.write_text("icub_collab_env/FLT-v0:\n  features: [position]\ndefaults: {}\n")
    with pytest.raises(ValueError, match=r"no section for 'icub_collab_env/Heights-v0'.*FLT-v0"):
        load_config(str(path), HEIGHTS)
    cfg = load_config(str(path), "icub_collab_env/FLT-v0")
    assert cfg == {"features": ["position"], "model": {}, "agent": {}, "references": {}}


def test_the_nearest_reference_takes_an_array_like_observation():
    """act(obs) takes an array-like, like every agent; the first observation sets the start."""
    from predictor.references import NearestAgent

    agent = NearestAgent({"up": [0.0, 0.0, 0.3], "left": [0.0, 0.3, 0.0]})
    agent.reset()
    start = reach_obs(0)
    assert not np.any(agent.act(start.tolist()))
    moved = reach_obs(10, contact=0.0)
    moved[LAY.palm_vel] = 0.0  # at rest: the direction is the displacement since the start
    agent.act(list(moved))
    assert agent.chosen_task == "up"


def test_track_path_of_a_single_point_holds_it_at_any_time():
    """A one-point path: its point with no feed-forward, before it as after it."""
    from predictor.agent import track_path

    t, pos, vel = np.array([1.0]), np.array([[0.1, 0.0, 0.2]]), np.array([[0.3, 0.0, 0.0]])
    palm = np.array([0.1, 0.01, 0.2])
    for now in (0.5, 1.0, 2.0):
        action, i = track_path(t, pos, vel, now, palm, 10.0, 0.5)
        np.testing.assert_allclose(action, [0.0, -0.2, 0.0], atol=1e-12)
        assert i == 0


def test_the_documented_defaults_of_the_agent(heights_model):
    """docs/agent.md: commit past 0.9, recognise every 10 samples, gain 10 1/s; the wrench
    detector arms past 1 N and releases after 5 steps within 0.3 N of the first force."""
    agent = ProMPAgent(heights_model, release="wrench")
    assert (agent.threshold, agent.recognise_every, agent.gain) == (0.9, 10, 10.0)
    assert agent.undecided == "commit" and agent.release == "wrench"
    f0 = np.array([0.0, 0.0, -2.4])
    forces = [f0] * 5 + [f0 + [1.05, 0.0, 0.0]] * 10 + [f0 + [0.29, 0.0, 0.0]] * 10
    # armed at sample 5 (1.05 N > 1 N), the 5th quiet sample is sample 19
    assert wrench_release_step(agent, forces) == 19


def test_the_feed_forward_is_the_paths_velocity_from_the_first_segment_on(heights_model):
    """On the path, the command is the path's velocity at every point, the first ones too, and
    the path ends at rest (zero velocity at its last point)."""
    agent = ProMPAgent(heights_model, gain=10.0, max_hand_speed=0.5)
    release(agent)
    ref_t, ref_pos = agent.reference_
    speeds = []
    for i in (1, 2, len(ref_t) // 2):
        obs = reach_obs(0, contact=0.0)
        obs[LAY.time], obs[LAY.palm_pos] = ref_t[i], ref_pos[i]
        v = (ref_pos[i + 1] - ref_pos[i - 1]) / (ref_t[i + 1] - ref_t[i - 1])
        assert np.abs(v).max() / 0.5 < 1.0  # not saturated
        np.testing.assert_allclose(agent.act(obs), v / 0.5, atol=1e-6)
        speeds.append(np.linalg.norm(v))
    assert min(speeds) > 0.01  # a moving path: a zero command would fail
    obs = reach_obs(0, contact=0.0)
    obs[LAY.time], obs[LAY.palm_pos] = ref_t[-1] - 1e-9, ref_pos[-1]
    np.testing.assert_allclose(agent.act(obs), 0.0, atol=1e-6)


def _push_pull_model(rng):
    """Two tasks with the same hand path, told apart only by the wrist force (x: +-3 N)."""
    from predictor.recognition import IntentionModel

    from .conftest import PARAMS

    ys, ts = {}, {}
    for task, sign in (("push", 1.0), ("pull", -1.0)):
        ys[task], ts[task] = [], []
        for _ in range(6):
            dur = 0.8 * np.exp(0.1 * rng.standard_normal())
            t = np.arange(0.0, 0.2 + dur + 0.1, 0.01)
            s = np.clip((t - 0.2) / dur, 0, 1)
            prof = 10 * s**3 - 15 * s**4 + 6 * s**5
            pos = np.outer(prof, [0.1, 0.0, 0.15]) + 2e-4 * rng.standard_normal((len(t), 3))
            wrench = 0.02 * rng.standard_normal((len(t), 6))
            wrench[:, 0] += sign * 3.0 * prof
            ys[task].append(np.hstack([pos, wrench]))
            ts[task].append(t)
    return IntentionModel(**dict(PARAMS, noise=1e-4)).fit(ys, ts)


def test_an_agent_with_the_wrench_feature_feeds_the_wrist_wrench(rng):
    """features ("position", "wrench"): 3 + 6 model dimensions, the wrench read from the
    observation's wrench slice; it alone tells these two tasks apart."""
    model = _push_pull_model(rng)
    for task, sign in (("push", 1.0), ("pull", -1.0)):
        agent = ProMPAgent(model, features=("position", "wrench"), recognise_every=1)
        agent.reset()
        for k in range(61):
            s = np.clip((0.01 * k - 0.2) / 0.8, 0, 1)
            prof = 10 * s**3 - 15 * s**4 + 6 * s**5
            obs = np.zeros(LAY.size)
            obs[LAY.time], obs[LAY.contact] = 0.01 * k, float(k < 60)
            obs[LAY.palm_pos] = prof * np.array([0.1, 0.0, 0.15])
            obs[LAY.wrench] = [sign * 3.0 * prof, 0, 0, 0, 0, 0]
            agent.act(obs)
        assert agent.phase == "tracking" and agent.chosen_task == task
        assert agent.recognition_.posterior[model.tasks_.index(task)] > 0.9


def test_make_agent_takes_the_speeds_and_layout_of_the_env(heights_model):
    """make_agent uses the env's max_hand_speed, max_hand_rot_speed and observation layout."""
    from predictor.evaluation import make_agent, make_env

    env = make_env(HEIGHTS, max_hand_speed=0.3, max_hand_rot_speed=1.5)
    for name in ("promp", "promp_true_duration", "oracle", "hold", "extrapolate", "nearest"):
        agent = make_agent(name, env, model=heights_model)
        assert agent.max_hand_speed == 0.3, name
        assert agent.layout == ObsLayout.from_env(env), name
        if name in ("promp", "promp_true_duration", "oracle"):
            assert agent.max_hand_rot_speed == 1.5, name
    # the ProMP agent never reads info; its true-duration ceiling does
    promp = make_agent("promp", env, model=heights_model)
    assert type(promp) is ProMPAgent and not getattr(promp, "uses_info", False)
    assert make_agent("promp_true_duration", env, model=heights_model).uses_info
    # a model of another task layout is refused, naming the env
    with pytest.raises(ValueError, match=r"not the targets of icub_collab_env/FLT-v0"):
        make_agent("promp", make_env("icub_collab_env/FLT-v0"), model=heights_model)
    # options given explicitly win over the env's
    assert make_agent("hold", env, agent_kwargs={"max_hand_speed": 0.2}).max_hand_speed == 0.2
    env.close()


def test_the_latencies_are_the_wall_times_of_the_predict_calls():
    """latency_ms: the wall time of every predict call, in ms."""
    import time

    from predictor.evaluation import make_env, run_episode

    class Slow:
        own_ms = []

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            t0 = time.perf_counter()
            time.sleep(0.02)
            self.own_ms.append((time.perf_counter() - t0) * 1e3)
            return np.zeros(3, np.float32), state

    env = make_env("icub_collab_env/FLT-v0", max_episode_steps=4)
    agent = Slow()
    res = run_episode(env, agent, 0, {"target": 0, "release_fraction": 0.5})
    assert len(res.latency_ms) == res.steps == 4
    for lat, own in zip(res.latency_ms, agent.own_ms, strict=True):
        assert 20.0 <= own <= lat <= 1.3 * own, (lat, own)  # the call, not a multiple of it
    assert res.actions is None and res.path is None  # kept only when recorded
    env.close()


def test_the_extrapolating_reference_keeps_the_release_velocity_for_half_a_second():
    """docs/agent.md: extrapolate keeps the release velocity for 0.5 s, then stops."""
    from predictor.references import ExtrapolateAgent

    agent = ExtrapolateAgent(max_hand_speed=0.5)
    agent.reset()
    p0, v0 = np.array([-0.26, -0.10, 0.05]), np.array([0.0, 0.1, 0.2])
    obs = reach_obs(0, contact=0.0)
    obs[LAY.time], obs[LAY.palm_pos], obs[LAY.palm_vel] = 1.0, p0, v0
    np.testing.assert_allclose(agent.act(obs), v0 / 0.5, atol=1e-6)
    for dt, moving in ((0.45, True), (0.6, False)):
        obs[LAY.time], obs[LAY.palm_pos] = 1.0 + dt, p0 + v0 * min(dt, 0.5)
        np.testing.assert_allclose(agent.act(obs), v0 / 0.5 if moving else 0.0, atol=1e-6)


def test_evaluate_refuses_no_episodes_and_release_fractions_outside_0_1():
    """Release fractions in [0, 1] and at least one episode, refused before any episode."""
    from predictor.evaluation import evaluate, make_env

    class Never:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            raise AssertionError("no episode should run")

    env = make_env("icub_collab_env/FLT-v0", max_episode_steps=2)
    for releases, episodes, match in (
        ([1.2], 1, r"release fractions must be in \[0, 1\], got 1.2"),
        ([-0.1], 1, r"release fractions must be in \[0, 1\]"),
        ([0.5], 0, "episodes must be >= 1, got 0"),
    ):
        with pytest.raises(ValueError, match=match):
            evaluate(env, {"never": Never()}, releases, episodes)
    env.close()


def test_the_quat_feature_needs_the_35_element_observation(rng):
    """features ("position", "quat") on a 31-element observation: a clear ValueError."""
    from predictor.recognition import IntentionModel

    from .conftest import PARAMS

    ys, ts = {}, {}
    for task, goal in (("a", [0.1, 0.0, 0.15]), ("b", [0.1, 0.1, 0.0])):
        ys[task], ts[task] = [], []
        for _ in range(4):
            t = np.arange(0.0, 1.0, 0.01)
            s = np.clip((t - 0.2) / 0.7, 0, 1)
            prof = 10 * s**3 - 15 * s**4 + 6 * s**5
            pos = np.outer(prof, goal) + 2e-4 * rng.standard_normal((len(t), 3))
            quat = [1.0, 0.0, 0.0, 0.0] + 1e-3 * rng.standard_normal((len(t), 4))
            ys[task].append(np.hstack([pos, quat]))
            ts[task].append(t)
    model = IntentionModel(**dict(PARAMS, noise=1e-4)).fit(ys, ts)
    agent = ProMPAgent(model, features=("position", "quat"))
    with pytest.raises(ValueError, match="'quat' needs the 35-element observation"):
        agent.act(reach_obs(0))
    agent.reset()
    assert not np.any(agent.act(reach_obs(0, size=LAY.size_with_quat)))


def test_track_path_returns_the_end_of_the_segment_that_holds_t():
    """The documented index: the first path point after t (at least 1), the last one from the
    path's end on."""
    from predictor.agent import track_path

    t, pos, vel = np.array([0.0, 0.2, 0.4]), np.zeros((3, 3)), np.zeros((3, 3))
    got = [track_path(t, pos, vel, now, np.zeros(3), 10.0, 0.5)[1]
           for now in (-1.0, 0.0, 0.1, 0.2, 0.3, 0.4, 9.0)]  # fmt: skip
    assert got == [1, 1, 1, 2, 2, 2, 2]
