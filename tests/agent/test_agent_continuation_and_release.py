"""ProMPAgent after the release: the tracked continuation, the tracking law, the detectors.

The agent is fed a held-out simulated demonstration sample by sample (hand-made observations
of the env's v0 layout), so that the release time and the palm at the release are known
exactly, and its plan is compared with what the class docstring says: the predicted
continuation of the recognised task, time-scaled by the estimated duration (times
``duration_scale``) and started from the hand's current state, ending at the predicted end
point or, with ``end_point="demos"``, at the task's demonstrated end point along a
minimum-jerk ramp; tracked by a P controller with the path's velocity as feed-forward.
"""

import numpy as np
import pytest

from icub_collab_env.faithfulness import simulate_demos
from predictor.agent import ObsLayout, ProMPAgent, track_path

from .conftest import HEIGHTS

LAY = ObsLayout()


@pytest.fixture(scope="module")
def demo():
    """A held-out demonstration of 'top' (seeds apart from the model's)."""
    return next(d for d in simulate_demos(HEIGHTS, 1, seed=5000) if d["target_name"] == "top")


def obs_of(demo, k, contact=1.0, palm=None, t=None):
    obs = np.zeros(LAY.size)
    obs[LAY.time] = demo["time"][k] if t is None else t
    obs[LAY.palm_pos] = demo["hand"][k] if palm is None else palm
    obs[LAY.wrench] = demo["wrench"][k]
    obs[LAY.contact] = contact
    return obs


def release_at(agent, demo, k_release):
    """Guide for samples 0..k_release-1, let go at sample k_release; the release action."""
    agent.reset()
    for k in range(k_release):
        assert not np.any(agent.act(obs_of(demo, k)))
    return agent.act(obs_of(demo, k_release, contact=0.0))


def min_jerk_ramp(tau):
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


K_REL = 30  # of 72 samples


def test_the_continuation_starts_at_the_hand_and_ends_at_the_predicted_end(heights_model, demo):
    agent = ProMPAgent(heights_model)
    release_at(agent, demo, K_REL)
    assert agent.phase == "tracking" and agent.chosen_task == "top"
    t_rel, palm = demo["time"][K_REL], demo["hand"][K_REL]
    assert agent.release_time_ == t_rel
    ref_t, ref_pos = agent.reference_
    pred = agent.prediction_
    times, mean = np.asarray(pred.times), np.asarray(pred.mean)[:, :3]
    # time-scaled by the estimated duration, from the release on
    np.testing.assert_allclose(ref_t, t_rel + times - times[0], atol=1e-12)
    # from the hand's current state to the predicted end point: the gap at the release fades
    np.testing.assert_allclose(ref_pos[0], palm, atol=1e-12)
    np.testing.assert_allclose(ref_pos[-1], mean[-1], atol=1e-12)
    fade = 1 - (times - times[0]) / (times[-1] - times[0])
    np.testing.assert_allclose(ref_pos, mean + fade[:, None] * (palm - mean[0]), atol=1e-12)


def test_duration_scale_stretches_the_remaining_time_only(heights_model, demo):
    plain, slow = ProMPAgent(heights_model), ProMPAgent(heights_model, duration_scale=2.0)
    release_at(plain, demo, K_REL)
    release_at(slow, demo, K_REL)
    t_rel = demo["time"][K_REL]
    (t1, p1), (t2, p2) = plain.reference_, slow.reference_
    np.testing.assert_allclose(p2, p1, atol=1e-12)
    np.testing.assert_allclose(t2 - t_rel, 2.0 * (t1 - t_rel), atol=1e-12)
    assert t2[-1] - t_rel == pytest.approx(2 * (plain.prediction_.end_time - t_rel), rel=0.05)


def test_demos_end_point_bends_the_path_to_the_demonstrated_goal(heights_model, demo):
    goals = {"bottom": [-0.3, -0.1, -0.1], "middle": [-0.3, 0.0, 0.05], "top": [-0.25, 0.05, 0.3]}
    pred_agent = ProMPAgent(heights_model)
    demos_agent = ProMPAgent(heights_model, end_point="demos", goal_points=goals)
    release_at(pred_agent, demo, K_REL)
    release_at(demos_agent, demo, K_REL)
    assert demos_agent.chosen_task == "top"
    (t1, p1), (t2, p2) = pred_agent.reference_, demos_agent.reference_
    np.testing.assert_allclose(t2, t1)
    np.testing.assert_allclose(p2[0], demo["hand"][K_REL], atol=1e-12)  # from the hand
    np.testing.assert_allclose(p2[-1], goals["top"], atol=1e-12)  # to the demonstrated goal
    tau = (t1 - t1[0]) / (t1[-1] - t1[0])
    bend = min_jerk_ramp(tau)[:, None] * (np.asarray(goals["top"]) - p1[-1])
    np.testing.assert_allclose(p2, p1 + bend, atol=1e-12)


def test_tracking_law_feed_forward_plus_p_term(heights_model, demo):
    """On the path the command is the path's velocity; 1 cm off it, gain x 1 cm is added."""
    agent = ProMPAgent(heights_model, gain=10.0, max_hand_speed=0.5)
    release_at(agent, demo, K_REL)
    ref_t, ref_pos = agent.reference_
    checked = 0
    for i in range(5, len(ref_t) - 5, 10):
        # at a path point, on the path: the action is the path's velocity / max_hand_speed
        obs = obs_of(demo, K_REL, contact=0.0, palm=ref_pos[i], t=ref_t[i])
        v_path = (ref_pos[i + 1] - ref_pos[i - 1]) / (ref_t[i + 1] - ref_t[i - 1])
        if np.abs(v_path).max() / 0.5 > 0.9:
            continue  # saturated
        on = agent.act(obs)
        np.testing.assert_allclose(on, v_path / 0.5, atol=0.02 + 0.05 * np.abs(v_path).max())
        # between two path points: the path's linear interpolation
        tm = 0.5 * (ref_t[i] + ref_t[i + 1])
        pm = 0.5 * (ref_pos[i] + ref_pos[i + 1])
        mid = agent.act(obs_of(demo, K_REL, contact=0.0, palm=pm, t=tm))
        v_mid = (ref_pos[i + 1] - ref_pos[i]) / (ref_t[i + 1] - ref_t[i])
        np.testing.assert_allclose(mid, v_mid / 0.5, atol=0.02 + 0.05 * np.abs(v_mid).max())
        off = np.array([0.0, 0.01, -0.005])
        moved = agent.act(obs_of(demo, K_REL, contact=0.0, palm=ref_pos[i] + off, t=ref_t[i]))
        if np.abs(moved).max() < 1.0:
            np.testing.assert_allclose(moved - on, -10.0 * off / 0.5, atol=1e-5)
        checked += 1
    assert checked >= 3
    # after the path's end: hold its last point, no feed-forward
    obs = obs_of(demo, K_REL, contact=0.0, palm=ref_pos[-1] + [0.01, 0, 0], t=ref_t[-1] + 1.0)
    np.testing.assert_allclose(agent.act(obs), [-0.2, 0, 0], atol=1e-6)


def test_track_path_interpolates_between_path_points():
    t = np.array([0.0, 0.2, 0.4])
    pos = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.01], [0.06, 0.0, 0.01]])
    vel = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.05], [0.3, 0.1, 0.0]])
    palm = np.array([0.03, 0.01, 0.0])
    for tk, w in ((0.25, 0.25), (0.3, 0.5), (0.35, 0.75)):
        a, i = track_path(t, pos, vel, tk, palm, 2.0, 0.5)
        p_des, v_ff = (1 - w) * pos[1] + w * pos[2], (1 - w) * vel[1] + w * vel[2]
        np.testing.assert_allclose(a, (v_ff + 2.0 * (p_des - palm)) / 0.5, atol=1e-12)
        assert i == 2
    # before the path's start: its first point and velocity
    a, i = track_path(t, pos, vel, -0.1, palm, 2.0, 0.5)
    np.testing.assert_allclose(a, (vel[0] + 2.0 * (pos[0] - palm)) / 0.5, atol=1e-12)


def test_recognition_runs_every_n_samples_and_at_the_release(heights_model, demo):
    every = ProMPAgent(heights_model, recognise_every=10)
    always = ProMPAgent(heights_model, recognise_every=1)
    every.reset()
    always.reset()
    seen = []
    for k in range(25):
        every.act(obs_of(demo, k))
        always.act(obs_of(demo, k))
        seen.append(always.recognition_.posterior.copy())
        # the last recognition is that of the last multiple of 10 samples
        if k >= 9:
            last = (k + 1) // 10 * 10
            np.testing.assert_allclose(every.recognition_.posterior, seen[last - 1], atol=1e-12)
    # the released sample is recognised whatever the schedule
    every.act(obs_of(demo, 25, contact=0.0))
    always.act(obs_of(demo, 25, contact=0.0))
    np.testing.assert_allclose(
        every.recognition_.posterior, always.recognition_.posterior, atol=1e-12
    )
    assert every.chosen_task == always.chosen_task


def test_an_observation_seen_again_is_not_fed_twice(heights_model, demo):
    agent = ProMPAgent(heights_model, recognise_every=1)
    ref = ProMPAgent(heights_model, recognise_every=1)
    agent.reset()
    ref.reset()
    for k in range(20):
        agent.act(obs_of(demo, k))
        agent.act(obs_of(demo, k))  # the same observation again (e.g. a second predict)
        ref.act(obs_of(demo, k))
    np.testing.assert_allclose(agent.recognition_.posterior, ref.recognition_.posterior)
    assert agent.predictor.stats().t_last == ref.predictor.stats().t_last


def wrench_obs(k, force, torque=(0.0, 0.0, 0.0)):
    obs = np.zeros(LAY.size)
    obs[LAY.time] = 0.01 * k
    obs[LAY.palm_pos] = [-0.26, -0.10 + 1e-3 * k, 0.05 + 2e-3 * k]
    obs[LAY.wrench] = np.r_[force, torque]
    obs[LAY.contact] = 1.0  # ignored by the wrench detector
    return obs


def run_wrench(agent, forces, torques=None):
    """Index of the sample at which the agent left the guided phase (None if it never did)."""
    agent.reset()
    for k, f in enumerate(forces):
        tq = (0.0, 0.0, 0.0) if torques is None else torques[k]
        agent.act(wrench_obs(k, f, tq))
        if agent.phase != "guided":
            return k
    return None


def test_wrench_detector_arms_on_force_on_and_releases_after_off_steps_quiet(heights_model):
    agent = ProMPAgent(heights_model, release="wrench", force_on=1.0, force_off=0.3, off_steps=5)
    f0 = np.array([0.0, 0.0, -2.4])
    push = f0 + [1.5, 0.0, 0.0]
    # held for 20 samples, let go at sample 30: released on its 5th quiet sample
    forces = [f0] * 10 + [push] * 20 + [f0 + [0.1, 0, 0]] * 20
    assert run_wrench(agent, forces) == 34
    assert agent.release_time_ == pytest.approx(0.34)
    # quiet means within force_off of the first value; 0.5 N away is not quiet
    forces = [f0] * 10 + [push] * 20 + [f0 + [0.5, 0, 0]] * 20
    assert run_wrench(agent, forces) is None
    # a quiet spell shorter than off_steps does not count
    forces = [f0] * 10 + [push] * 20 + [f0] * 4 + [push] * 3 + [f0] * 10
    assert run_wrench(agent, forces) == 41
    # never armed (the force never moved more than force_on): never released
    forces = [f0] * 10 + [f0 + [0.9, 0, 0]] * 20 + [f0] * 20
    assert run_wrench(agent, forces) is None
    # the torque half of the wrench is not the wrist force
    forces = [f0] * 10 + [push] * 20 + [f0] * 20
    torques = [(0.0, 0.0, 0.0)] * 10 + [(3.0, 3.0, 3.0)] * 40
    assert run_wrench(agent, forces, torques) == 34


def test_the_release_command_starts_with_the_paths_velocity(heights_model, demo):
    """At the release the hand is on the path: the command is the path's initial velocity."""
    agent = ProMPAgent(heights_model, max_hand_speed=0.5)
    action = release_at(agent, demo, K_REL)
    ref_t, ref_pos = agent.reference_
    v0 = (ref_pos[1] - ref_pos[0]) / (ref_t[1] - ref_t[0])
    expected = v0 / 0.5 / max(1.0, np.abs(v0 / 0.5).max())  # saturated, same direction
    np.testing.assert_allclose(action, expected, atol=0.02)
    # just before the path's end the feed-forward fades to the final rest
    tm = 0.5 * (ref_t[-2] + ref_t[-1])
    pm = 0.5 * (ref_pos[-2] + ref_pos[-1])
    late = agent.act(obs_of(demo, K_REL, contact=0.0, palm=pm, t=tm))
    v_end = (ref_pos[-1] - ref_pos[-2]) / (ref_t[-1] - ref_t[-2])
    assert np.abs(late).max() <= np.abs(v_end / 0.5).max() + 0.05


def test_a_release_before_the_first_recognition_still_commits(heights_model, demo):
    """Released on an observation that repeats the last time stamp, before any recognition."""
    agent = ProMPAgent(heights_model, recognise_every=50)
    agent.reset()
    for k in range(K_REL):
        agent.act(obs_of(demo, k))
    assert agent.recognition_ is None  # 30 samples, none recognised yet
    agent.act(obs_of(demo, K_REL - 1, contact=0.0))  # let go, same time stamp
    assert agent.phase == "tracking" and agent.recognition_ is not None
    assert agent.chosen_task == agent.recognition_.map_task


def _quat_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]


def _quat_demos(rng, n=5):
    """Reaches to two goals while the palm turns about z by +-0.6 rad (minimum-jerk)."""
    goals = {"left": ([-0.25, 0.1, 0.1], 0.6), "right": ([-0.25, -0.2, 0.1], -0.6)}
    ys, ts = {}, {}
    for name, (goal, turn) in goals.items():
        ys[name], ts[name] = [], []
        for _ in range(n):
            dur = 0.8 * np.exp(0.1 * rng.standard_normal())
            t = np.arange(0.0, 0.3 + dur + 0.1, 0.01)
            s = np.clip((t - 0.3) / dur, 0, 1)
            prof = 10 * s**3 - 15 * s**4 + 6 * s**5
            g = np.asarray(goal) * (1 + 0.03 * rng.standard_normal(3))
            start = np.array([-0.25, -0.05, -0.05])
            pos = start + prof[:, None] * (g - start) + 2e-4 * rng.standard_normal((len(t), 3))
            quat = np.array([_quat_about([0, 0, 1], turn * p) for p in prof])
            ys[name].append(np.hstack([pos, quat]))
            ts[name].append(t)
    return ys, ts


def test_orientation_command_is_rot_gain_times_the_error_to_the_predicted_quaternion():
    from predictor.quaternion import quat_error_world
    from predictor.recognition import IntentionModel

    from .conftest import PARAMS

    ys, ts = _quat_demos(np.random.default_rng(0))
    model = IntentionModel(**dict(PARAMS, noise=[1e-5] * 3 + [1e-4] * 4)).fit(ys, ts)
    guide_y, guide_t = _quat_demos(np.random.default_rng(9), n=1)
    y, t = guide_y["left"][0], guide_t["left"][0]
    agent = ProMPAgent(model, features=("position", "quat"), rot_gain=0.5, max_hand_rot_speed=2.0)
    agent.reset()
    k_rel = 60
    for k in range(k_rel + 1):
        obs = np.zeros(LAY.size_with_quat)
        obs[LAY.time], obs[LAY.palm_pos], obs[LAY.palm_quat] = t[k], y[k, :3], y[k, 3:]
        obs[LAY.contact] = float(k < k_rel)
        action = agent.act(obs)
    assert action.shape == (6,) and agent.chosen_task == "left"
    ref_t, ref_pos = agent.reference_
    q_path = np.asarray(agent.prediction_.mean)[:, 3:7]
    q_path /= np.linalg.norm(q_path, axis=1, keepdims=True)
    for j in (20, 50, 80):
        palm_q = _quat_about([1, 0, 0], 0.3)  # 0.3 rad about x: far from the path
        obs = np.zeros(LAY.size_with_quat)
        obs[LAY.time], obs[LAY.palm_pos], obs[LAY.palm_quat] = ref_t[j], ref_pos[j], palm_q
        omega = agent.act(obs)[3:]
        expected = 0.5 * quat_error_world(q_path[j], palm_q) / 2.0
        assert np.abs(expected).max() < 1.0  # not saturated
        np.testing.assert_allclose(omega, expected, atol=3e-3)
