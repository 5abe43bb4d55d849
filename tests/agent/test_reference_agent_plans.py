"""The reference agents' plans: minimum-jerk reaches, extrapolation, the nearest target.

Each test drives an agent with hand-made observations (the env's v0 layout) and checks the
plan its docstring describes through the actions it returns: a path-tracking command
``(v_ref(t) + gain (p_ref(t) - palm)) / max_hand_speed``, so that with the palm on the path
the action is the path's velocity in units of ``max_hand_speed``.
"""

import numpy as np
import pytest

from predictor.agent import ObsLayout
from predictor.references import (
    ExtrapolateAgent,
    NearestAgent,
    OracleAgent,
    ProMPTrueDurationAgent,
    min_jerk_path,
    reach_duration,
)

LAY = ObsLayout()


def obs_at(t, palm, vel=(0.0, 0.0, 0.0), contact=0.0):
    obs = np.zeros(LAY.size)
    obs[LAY.time] = t
    obs[LAY.palm_pos] = palm
    obs[LAY.palm_vel] = vel
    obs[LAY.contact] = contact
    return obs


def min_jerk(tau):
    """Flash and Hogan's position profile and its derivative in the phase tau."""
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4


def test_min_jerk_path_is_the_flash_hogan_profile():
    start, goal = np.array([0.1, -0.2, 0.05]), np.array([-0.1, 0.1, 0.2])
    t0, duration = 2.0, 0.7
    t, p, v = min_jerk_path(start, goal, t0, duration, n=21)
    tau = np.linspace(0.0, 1.0, 21)
    s, ds = min_jerk(tau)
    np.testing.assert_allclose(t, t0 + duration * tau, atol=1e-12)
    np.testing.assert_allclose(p, start + s[:, None] * (goal - start), atol=1e-12)
    np.testing.assert_allclose(v, ds[:, None] * (goal - start) / duration, atol=1e-12)
    # peak speed at mid-course: 1.875 distance / duration
    speed = np.linalg.norm(v, axis=1)
    assert speed.argmax() == 10
    assert speed.max() == pytest.approx(1.875 * np.linalg.norm(goal - start) / duration)


def test_reach_duration_sets_the_peak_speed():
    for distance, fraction in [(0.2, 0.8), (0.35, 0.5)]:
        dur = reach_duration(distance, 0.5, fraction)
        assert dur == pytest.approx(1.875 * distance / (fraction * 0.5))
        _, _, v = min_jerk_path(np.zeros(3), np.array([distance, 0, 0]), 0.0, dur, n=101)
        assert np.linalg.norm(v, axis=1).max() == pytest.approx(fraction * 0.5)
    # a short reach is not made faster than 0.3 s
    assert reach_duration(0.01, 0.5, 0.8) == pytest.approx(0.3)


def test_oracle_reaches_along_the_minimum_jerk_plan_to_the_true_goal():
    """Palm on the plan: the command is the plan's velocity; off it, a P term pulls it back."""
    p0, goal = np.array([-0.25, -0.1, 0.05]), np.array([-0.25, 0.1, 0.2])
    agent = OracleAgent(speed_fraction=0.8, max_hand_speed=0.5, gain=10.0)
    agent.reset()
    agent.observe_info({"target_position": goal, "target_name": "top"})
    assert not np.any(agent.act(obs_at(0.9, p0, contact=1.0)))  # still guided
    t_rel = 1.0
    first = agent.act(obs_at(t_rel, p0))  # the release: the plan starts at rest
    np.testing.assert_allclose(first, 0.0, atol=1e-6)
    assert agent.chosen_task == "top" and agent.release_time_ == t_rel
    dist = np.linalg.norm(goal - p0)
    dur = 1.875 * dist / (0.8 * 0.5)
    direction = (goal - p0) / dist
    for tau in (0.25, 0.5, 0.75):
        s, ds = min_jerk(tau)
        palm = p0 + s * (goal - p0)
        action = agent.act(obs_at(t_rel + tau * dur, palm))
        np.testing.assert_allclose(action, ds * dist / dur / 0.5 * direction, atol=2e-3)
    # at mid-course the command is the requested fraction of the top speed
    s, _ = min_jerk(0.5)
    mid = agent.act(obs_at(t_rel + 0.5 * dur, p0 + s * (goal - p0)))
    assert np.linalg.norm(mid) == pytest.approx(0.8, rel=1e-3)
    # after the plan's end: hold the goal (P term only, no feed-forward)
    off = np.array([0.0, -0.01, 0.0])
    late = agent.act(obs_at(t_rel + dur + 0.5, goal + off))
    np.testing.assert_allclose(late, -10.0 * off / 0.5, atol=1e-6)


def test_extrapolate_keeps_the_release_velocity_for_the_horizon():
    p0, v0 = np.array([0.0, 0.1, 0.0]), np.array([0.1, 0.0, -0.05])
    agent = ExtrapolateAgent(horizon=0.4, max_hand_speed=0.5, gain=10.0)
    agent.reset()
    t_rel = 2.0
    for dt in (0.0, 0.1, 0.3):
        action = agent.act(obs_at(t_rel + dt, p0 + v0 * dt, v0))
        np.testing.assert_allclose(action, v0 / 0.5, atol=1e-6)
    # after the horizon the palm is held at the extrapolated point
    end = p0 + v0 * 0.4
    np.testing.assert_allclose(agent.act(obs_at(t_rel + 0.6, end)), 0.0, atol=1e-6)
    off = np.array([0.0, 0.02, 0.0])
    np.testing.assert_allclose(agent.act(obs_at(t_rel + 0.7, end + off)), -10 * off / 0.5)


def test_extrapolate_limits_the_release_speed_to_the_action_range():
    v0 = np.array([1.2, 1.6, 0.0])  # 2 m/s, four times the top speed
    agent = ExtrapolateAgent(horizon=0.5, max_hand_speed=0.5)
    agent.reset()
    action = agent.act(obs_at(0.0, np.zeros(3), v0))
    np.testing.assert_allclose(action, [0.6, 0.8, 0.0], atol=1e-6)  # 0.5 m/s along v0
    # along the limited path 0.2 s later, still the same command
    np.testing.assert_allclose(agent.act(obs_at(0.2, 0.1 * np.array([0.6, 0.8, 0]))), action)


TARGETS = {"left": [0.0, 0.2, 0.0], "front": [0.2, 0.0, 0.0], "up": [0.0, 0.0, 0.2]}


@pytest.mark.parametrize(
    ("vel", "expected"),
    [([0.05, 0.01, 0.0], "front"), ([0.0, 0.03, 0.01], "left"), ([0.01, 0.0, 0.05], "up")],
)
def test_nearest_heads_to_the_target_best_aligned_with_the_release_velocity(vel, expected):
    start, p0 = np.zeros(3), np.array([0.02, 0.02, 0.02])
    agent = NearestAgent(TARGETS, speed_fraction=0.8, max_hand_speed=0.5)
    agent.reset()
    agent.act(obs_at(0.0, start, contact=1.0))
    agent.act(obs_at(0.5, p0, vel))
    assert agent.chosen_task == expected
    # the plan is the oracle's minimum-jerk reach to that target
    goal = np.asarray(TARGETS[expected])
    dur = reach_duration(np.linalg.norm(goal - p0), 0.5, 0.8)
    s, ds = min_jerk(0.5)
    action = agent.act(obs_at(0.5 + 0.5 * dur, p0 + s * (goal - p0)))
    np.testing.assert_allclose(action, ds * (goal - p0) / dur / 0.5, atol=2e-3)


@pytest.mark.parametrize(
    ("targets", "p0", "vel", "expected"),
    [
        # the direction from the hand, not from the origin: "a" is straight ahead of the hand
        ({"a": [0.3, 0.1, 0.0], "b": [0.1, 0.3, 0.0]}, [0.3, -0.1, 0.0], [0.0, 0.05, 0.0], "a"),
        # the angle, not the projection: a near target dead ahead beats a far one 27 deg off
        ({"near": [0.1, 0.0, 0.0], "far": [1.0, 0.5, 0.0]}, [0.0, 0.0, 0.0], [0.05, 0, 0], "near"),
    ],
)
def test_nearest_compares_directions_from_the_hand(targets, p0, vel, expected):
    agent = NearestAgent(targets)
    agent.reset()
    agent.act(obs_at(0.0, np.zeros(3), contact=1.0))
    agent.act(obs_at(0.5, p0, vel))
    assert agent.chosen_task == expected


def test_nearest_uses_the_displacement_below_the_minimum_speed():
    """A release almost at rest: the direction is the displacement since the start."""
    start = np.array([0.1, 0.1, 0.05])
    p0 = start + [0.0, 0.0, 0.03]  # moved up ...
    slow = np.array([0.015, 0.0, 0.0])  # ... and drifts forward, below min_speed
    agent = NearestAgent(TARGETS, min_speed=0.02)
    agent.reset()
    agent.act(obs_at(0.0, start, contact=1.0))
    agent.act(obs_at(0.4, p0, slow))
    assert agent.chosen_task == "up"
    fast = NearestAgent(TARGETS, min_speed=0.01)  # the same drift counts as a direction
    fast.reset()
    fast.act(obs_at(0.0, start, contact=1.0))
    fast.act(obs_at(0.4, p0, slow))
    assert fast.chosen_task == "front"


def test_the_base_agent_without_a_plan_commands_nothing():
    from predictor.references import ReleaseAgent

    for size in (LAY.size, LAY.size_with_quat):
        agent = ReleaseAgent()
        obs = np.zeros(size)
        obs[LAY.contact] = 1.0
        assert not np.any(agent.act(obs))
        obs[LAY.contact] = 0.0
        action = agent.act(obs)
        assert action.shape == (3 if size == LAY.size else 6,) and not np.any(action)
        assert agent.release_time_ == 0.0 and agent.chosen_task is None


_DEMOS = {}


def top_demo(env_id, simulate_demos):
    """A held-out demonstration of 'top' (simulated once per env)."""
    if env_id not in _DEMOS:
        demos = simulate_demos(env_id, 1, seed=5000)
        _DEMOS[env_id] = next(d for d in demos if d["target_name"] == "top")
    return _DEMOS[env_id]


class _TellingModel:
    """A fitted IntentionModel that records the durations it is told."""

    def __init__(self, model, **overrides):
        self._model, self.told = model, []
        self.__dict__.update(overrides)

    def __getattr__(self, name):
        return getattr(self._model, name)

    def with_known_duration(self, duration, duration_prior=False):
        self.told.append(duration)
        return self._model.with_known_duration(duration, duration_prior=duration_prior)


# a duration that ends at the release leaves a path of one instant: its velocity is zero, not
# the 0/0 of a gradient over equal time stamps (which warned)
@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize(
    ("k_release", "end_after_start", "expected"),
    [
        (30, 0.6, lambda onset, span: 0.6 + 0.1 - onset),  # planned end + settling - onset
        (30, 0.05, lambda onset, span: span - onset),  # already longer: the observed span
        (12, 0.6, lambda onset, span: 0.6 + 0.1),  # released before the onset: none to remove
    ],
)
def test_true_duration_agent_is_told_the_persons_duration(
    heights_model, k_release, end_after_start, expected
):
    """Duration = end of the planned movement + settle_s - the detected onset (clock-free)."""
    from icub_collab_env.faithfulness import simulate_demos
    from predictor.duration import detect_onset

    from .conftest import HEIGHTS

    demo = top_demo(HEIGHTS, simulate_demos)
    t0 = 0.5  # the guidance need not start at time 0
    agent = ProMPTrueDurationAgent(heights_model, settle_s=0.1)
    agent.model = _TellingModel(heights_model)
    agent.reset()
    agent.observe_info({"movement_end_time": t0 + end_after_start, "target_name": "top"})
    for k in range(k_release + 1):
        obs = obs_at(t0 + demo["time"][k], demo["hand"][k], contact=float(k < k_release))
        action = agent.act(obs)
    assert np.all(np.isfinite(action))
    t, y = demo["time"][: k_release + 1], demo["hand"][: k_release + 1]
    onset = detect_onset(t, y, heights_model.onset_threshold)
    assert (onset is None) == (k_release < 15)
    span = t[-1] - t[0]
    assert agent.model.told == [pytest.approx(expected(onset, span), abs=1e-9)]
    assert agent.chosen_task == agent.prediction_.task


def test_true_duration_without_onset_detection_counts_from_the_first_sample(heights_model):
    from icub_collab_env.faithfulness import simulate_demos

    from .conftest import HEIGHTS

    demo = top_demo(HEIGHTS, simulate_demos)
    agent = ProMPTrueDurationAgent(heights_model, settle_s=0.1)
    agent.model = _TellingModel(heights_model, onset_threshold=None)
    agent.reset()
    agent.observe_info({"movement_end_time": 0.6, "target_name": "top"})
    for k in range(31):
        agent.act(obs_at(demo["time"][k], demo["hand"][k], contact=float(k < 30)))
    assert agent.model.told == [pytest.approx(0.6 + 0.1)]


def test_oracle_turns_the_palm_toward_the_true_goal_orientation():
    """35-element (sorting) observation: a 6-D action whose last 3 turn the palm to target_quat."""
    from predictor.quaternion import quat_error_world

    goal_quat = np.array([np.cos(0.3), 0.0, np.sin(0.3), 0.0])  # 0.6 rad about y
    palm_quat = np.array([1.0, 0.0, 0.0, 0.0])
    agent = OracleAgent(rot_gain=5.0, max_hand_rot_speed=2.0)
    agent.reset()
    agent.observe_info(
        {"target_position": [0.1, 0.0, 0.0], "target_name": "left", "target_quat": goal_quat}
    )
    obs = np.zeros(LAY.size_with_quat)
    obs[LAY.palm_quat] = palm_quat
    obs[LAY.time] = 1.0
    action = agent.act(obs)
    assert action.shape == (6,)
    err = quat_error_world(goal_quat, palm_quat)
    np.testing.assert_allclose(err, [0.0, 0.6, 0.0], atol=1e-12)
    np.testing.assert_allclose(action[3:], [0.0, 1.0, 0.0], atol=1e-6)  # 5 x 0.6 / 2, saturated
    # a smaller error is not saturated: rot_gain x error / max_hand_rot_speed
    obs[LAY.palm_quat] = [np.cos(0.25), 0.0, np.sin(0.25), 0.0]  # 0.1 rad short of the goal
    np.testing.assert_allclose(agent.act(obs)[3:], [0.0, 5.0 * 0.1 / 2.0, 0.0], atol=1e-6)
    # no goal orientation in info: the palm is not turned
    plain = OracleAgent()
    plain.reset()
    plain.observe_info({"target_position": [0.1, 0.0, 0.0], "target_name": "left"})
    action = plain.act(obs)
    assert action.shape == (6,) and not np.any(action[3:])
