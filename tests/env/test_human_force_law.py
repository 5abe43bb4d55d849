"""The scripted person's documented force law, plan and release (the env's Human Force section).

The person pulls the palm with a spring-damper (stiffness, damping) toward a desired point that
waits for the dwell, then follows the phase profile on the planned path to the stopping point;
the force is saturated at ``max_force``, the torque (rotational spring-damper toward the goal
orientation) at ``max_torque``, and both vanish once the person lets go.
"""

import numpy as np
import pytest

from icub_collab_env.human import STYLES_V2, ScriptedHuman, beta_phase, min_jerk, path_points
from icub_collab_env.robot import FIXED_QUAT, quat_error
from icub_collab_env.tasks import TASKS

SPEC = TASKS["heights"]
START = np.array(SPEC.start_point)
STOP = np.array(SPEC.goals[2])  # top


def planned(calibration="v0", seed=0, **kw):
    """A person planned from the heights start to the top goal (no tremor unless given)."""
    kw.setdefault("tremor_amplitude", 0.0)
    human = ScriptedHuman(calibration=calibration, **kw)
    v1 = calibration != "v0"
    plan = human.plan(
        np.random.default_rng(seed),
        start=START,
        nominal_stop=STOP,
        quat_start=FIXED_QUAT,
        quat_goal=np.array(SPEC.goal_quats[2]),
        styles=SPEC.styles,
        release_fraction=0.5,
        target=SPEC.human_v1[2] if v1 else None,
        start_z=np.zeros(3) if v1 else None,
    )
    return human, plan


def rotated(quat, axis, angle):
    import mujoco

    rot = np.empty(4)
    mujoco.mju_axisAngle2Quat(rot, np.asarray(axis, float), angle)
    out = np.empty(4)
    mujoco.mju_mulQuat(out, rot, quat)
    return out


def test_force_is_the_spring_damper_toward_the_desired_point():
    human, plan = planned()
    k, c = human.stiffness, human.damping
    assert (k, c, human.max_force) == (400.0, 25.0, 30.0)
    rng = np.random.default_rng(1)
    for t in np.linspace(0.0, plan.release_time - 1e-6, 9):
        pos, vel, _ = human.desired(t)
        palm = pos + rng.uniform(-0.02, 0.02, 3)  # 2 cm at most: below the saturation
        palm_vel = vel + rng.uniform(-0.1, 0.1, 3)
        force, _ = human.wrench(t, palm, palm_vel, FIXED_QUAT, np.zeros(3))
        np.testing.assert_allclose(force, k * (pos - palm) + c * (vel - palm_vel), atol=1e-12)
        assert np.linalg.norm(force) <= 30.0


def test_force_saturates_at_max_force_along_the_spring_damper_direction():
    human, plan = planned()
    t = plan.dwell + 0.25 * plan.duration
    pos, vel, _ = human.desired(t)
    for offset in (np.array([0.1, 0.0, 0.0]), np.array([0.0, -0.3, 0.2])):
        palm = pos - offset  # 10-36 cm behind the desired point: 40-144 N unsaturated
        force, _ = human.wrench(t, palm, vel, FIXED_QUAT, np.zeros(3))
        assert np.linalg.norm(force) == pytest.approx(30.0)
        np.testing.assert_allclose(force / 30.0, offset / np.linalg.norm(offset), atol=1e-12)
    # at exactly the saturation nothing is rescaled
    palm = pos - np.array([0.0, 0.0, 30.0 / 400.0])
    force, _ = human.wrench(t, palm, vel, FIXED_QUAT, np.zeros(3))
    np.testing.assert_allclose(force, [0.0, 0.0, 30.0], atol=1e-9)


def test_torque_turns_the_hand_toward_the_desired_orientation_and_saturates():
    human, plan = planned()
    assert (human.rot_stiffness, human.max_torque) == (1.0, 1.0)
    t = plan.dwell + 0.3 * plan.duration
    pos, vel, quat = human.desired(t)
    palm_quat = rotated(quat, (0.0, 0.0, 1.0), 0.3)  # 0.3 rad off about z
    angvel = np.array([0.5, -1.0, 2.0])
    _, torque = human.wrench(t, pos, vel, palm_quat, angvel)
    expected = human.rot_stiffness * quat_error(quat, palm_quat) - human.rot_damping * angvel
    np.testing.assert_allclose(torque, expected, atol=1e-12)
    np.testing.assert_allclose(quat_error(quat, palm_quat), [0.0, 0.0, -0.3], atol=1e-9)
    # 2 rad off: 2 N m unsaturated, 1 N m applied, about the same axis
    palm_quat = rotated(quat, (1.0, 0.0, 0.0), 2.0)
    _, torque = human.wrench(t, pos, vel, palm_quat, np.zeros(3))
    assert np.linalg.norm(torque) == pytest.approx(1.0)
    np.testing.assert_allclose(torque, [-1.0, 0.0, 0.0], atol=1e-9)


def test_no_force_or_torque_once_released():
    human, plan = planned()
    assert human.holding(plan.release_time - 1e-9)
    assert not human.holding(plan.release_time)  # lets go at the release time itself
    for t in (plan.release_time, plan.release_time + 0.01, plan.end_time + 1.0):
        pos, vel, quat = human.desired(t)
        force, torque = human.wrench(t, pos - 0.05, vel + 1.0, rotated(quat, (0, 1, 0), 0.5), vel)
        assert not human.holding(t)
        assert np.array_equal(force, np.zeros(3)) and np.array_equal(torque, np.zeros(3))


def test_release_time_is_the_documented_fraction_of_the_movement():
    human, plan = planned()
    assert plan.release_time == pytest.approx(plan.dwell + 0.5 * plan.duration)
    assert plan.release_fraction == pytest.approx(0.5)
    assert plan.end_time == pytest.approx(plan.dwell + plan.duration)


@pytest.mark.parametrize("calibration", ["v0", "v2"])
def test_desired_point_waits_for_the_dwell_then_reaches_the_stopping_point(calibration):
    human, plan = planned(calibration)
    for t in (0.0, 0.5 * plan.dwell, plan.dwell):
        pos, vel, quat = human.desired(t)
        np.testing.assert_allclose(pos, plan.start, atol=1e-12)
        np.testing.assert_allclose(vel, 0.0, atol=1e-12)
        np.testing.assert_allclose(quat, plan.quat_start, atol=1e-12)
    for t in (plan.end_time, plan.end_time + 0.5):
        pos, vel, quat = human.desired(t)
        np.testing.assert_allclose(pos, plan.stop, atol=1e-12)
        np.testing.assert_allclose(vel, 0.0, atol=1e-12)
        assert abs(abs(quat @ plan.quat_goal) - 1.0) < 1e-12
    # in between, on the planned path at the phase of the speed profile
    for frac in (0.2, 0.5, 0.8):
        t = plan.dwell + frac * plan.duration
        if plan.profile is None:
            s, ds = min_jerk(frac)
        else:
            s, ds = beta_phase(frac, *plan.profile)
        pos, vel, _ = human.desired(t)
        np.testing.assert_allclose(pos, path_points(plan.start, plan.stop, plan.bump,
                                                    plan.bump2, s), atol=1e-12)  # fmt: skip
        # the velocity is the time derivative of the desired point
        h = 1e-6
        fd = (human.desired(t + h)[0] - human.desired(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(vel, fd, atol=1e-6)
        assert np.linalg.norm(vel) > 0.0 and ds > 0.0


def test_v2_speed_profile_is_the_styles_beta_profile():
    human, plan = planned("v2")
    assert plan.profile == STYLES_V2[plan.style].profile


def test_tremor_stays_within_its_amplitude_and_8_to_12_hz():
    human, plan = planned(tremor_amplitude=0.0005)
    assert np.all((0.0 <= plan.tremor_amp) & (plan.tremor_amp <= 0.0005))
    assert np.all((8.0 <= plan.tremor_freq) & (plan.tremor_freq <= 12.0))
    quiet = ScriptedHuman(tremor_amplitude=0.0)
    quiet.plan_ = plan.__class__(**{**plan.__dict__, "tremor_amp": np.zeros(3)})
    for t in np.linspace(0.0, plan.end_time + 0.2, 37):
        dev = human.desired(t)[0] - quiet.desired(t)[0]
        assert np.all(np.abs(dev) <= plan.tremor_amp + 1e-15)


def test_v0_durations_are_log_normal_and_truncated_to_0_35_3_6_s():
    """The v0 movement durations: the style median times a log-normal factor, kept in 0.35-3.6 s.

    About 1 % of the fast and slow people's draws fall outside (log std 0.15 and 0.22 about
    0.55 and 2.2 s), so 400 plans of each hit both bounds.
    """
    human = ScriptedHuman()
    durations = {}
    for style in ("fast", "slow"):
        d = []
        for seed in range(400):
            p = human.plan(np.random.default_rng(seed), START, STOP, FIXED_QUAT, FIXED_QUAT,
                           (style,))  # fmt: skip
            d.append(p.duration)
        durations[style] = np.array(d)
    fast, slow = durations["fast"], durations["slow"]
    assert fast.min() == 0.35 and slow.max() == 3.6
    assert np.all((0.35 <= fast) & (fast <= 3.6)) and np.all((0.35 <= slow) & (slow <= 3.6))
    assert np.median(fast) == pytest.approx(0.55, rel=0.05)
    assert np.median(slow) == pytest.approx(2.2, rel=0.05)
    assert np.std(np.log(slow[(slow > 0.35) & (slow < 3.6)])) == pytest.approx(0.22, rel=0.15)
