"""The Cartesian controller's joint-limit handling, on the real model and independent of versions.

``CartesianController.joint_velocity`` promises (its docstring, the class docstring and
docs/env.md, "Controllers"): a joint at a limit is never driven further in; a joint that the
solution would drive further in is removed from the Jacobians and the other joints take over,
so the palm still moves toward the reference; inside ``limit_margin`` of a limit a repulsion
in the null space of the position task pushes the joint away without moving the palm, and
outside the margin nothing changes; the result stays within the joint velocity limits, scaled
as a whole so its direction is kept. These checks hold for any MuJoCo/NumPy version, unlike the
rollout hashes of ``tests/env/test_versions.py``, which also exercise the branch.
"""

import numpy as np
import pytest

from icub_collab_env.robot import START_QPOS, VELOCITY_LIMITS, CartesianController

#: Every joint at least 0.1 rad (more than the 0.08 rad margin) inside its limits.
INNER = 0.1


def _q0(arm):
    return np.clip(START_QPOS, arm.lower + INNER, arm.upper - INNER)


def _unlimited_velocity(arm, controller, pos_ref, quat_ref):
    """The controller's command with the joint limits moved 1 rad outward (no limit active)."""
    lower, upper = arm.lower, arm.upper
    arm.lower, arm.upper = lower - 1.0, upper + 1.0
    try:
        return controller.joint_velocity(pos_ref, quat_ref)
    finally:
        arm.lower, arm.upper = lower, upper


def _outward(side, qd_i):
    return qd_i < 0.0 if side == "lower" else qd_i > 0.0


@pytest.mark.parametrize("side", ["lower", "upper"])
@pytest.mark.parametrize("joint", range(7))
def test_a_joint_at_its_limit_is_never_driven_further_in_and_the_others_take_over(arm, joint, side):
    """References that the unlimited solution reaches by driving ``joint`` through its limit."""
    controller = CartesianController(arm)
    q = _q0(arm)
    q[joint] = arm.lower[joint] if side == "lower" else arm.upper[joint]
    arm.set_joint_state(q)
    jacp, _ = arm.jacobian()
    palm, quat = arm.palm_pos, arm.palm_quat
    rng = np.random.default_rng(joint)
    n_pushing = 0
    for _ in range(30):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        ref = palm + 0.01 * direction
        unlimited = _unlimited_velocity(arm, controller, ref, quat)[joint]
        if not _outward(side, unlimited) or abs(unlimited) < 0.05:
            continue
        n_pushing += 1
        qd = controller.joint_velocity(ref, quat)
        assert not _outward(side, qd[joint]), (joint, side, qd[joint])
        assert np.all(np.abs(qd) <= VELOCITY_LIMITS + 1e-12)
        # The other joints take over: the palm still moves toward the reference.
        v = jacp @ qd
        assert v @ direction > 0.3 * np.linalg.norm(v) > 0.0, (joint, side)
    assert n_pushing >= 8  # the case is really exercised


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_a_joint_past_its_limit_is_not_driven_further_out(arm, side):
    """MuJoCo's soft limits let a joint overshoot a little; the command must not add to it."""
    controller = CartesianController(arm)
    for joint in range(7):
        q = _q0(arm)
        q[joint] = arm.lower[joint] - 0.01 if side == "lower" else arm.upper[joint] + 0.01
        arm.set_joint_state(q)
        jacp, _ = arm.jacobian()
        # Ask the palm to move where driving this joint further out would take it.
        sign = -1.0 if side == "lower" else 1.0
        ref = arm.palm_pos + 0.02 * sign * jacp[:, joint] / np.linalg.norm(jacp[:, joint])
        qd = controller.joint_velocity(ref, arm.palm_quat)
        assert not _outward(side, qd[joint]), (joint, qd[joint])


def test_joints_away_from_the_limits_are_unaffected_by_the_limit_handling(arm):
    """More than ``limit_margin`` inside every limit, the margin does not change the command."""
    controller = CartesianController(arm)
    no_margin = CartesianController(arm, limit_margin=1e-9)
    rng = np.random.default_rng(1)
    inner_lo, inner_hi = arm.lower + INNER, arm.upper - INNER
    for _ in range(20):
        q = rng.uniform(inner_lo, inner_hi)
        arm.set_joint_state(q)
        ref = arm.palm_pos + rng.normal(0.0, 0.02, 3)
        quat = rng.normal(size=4)
        quat_ref = quat / np.linalg.norm(quat)
        np.testing.assert_array_equal(
            controller.joint_velocity(ref, quat_ref), no_margin.joint_velocity(ref, quat_ref)
        )


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_inside_the_margin_the_repulsion_pushes_away_without_moving_the_palm(arm, side):
    """With the palm at its reference, a joint inside the margin (or at the limit) is pushed
    away from the limit, the more the nearer it is; outside the margin it is left alone; the
    palm position stays put (the repulsion may turn the palm: it is not in the null space of
    the orientation task)."""
    controller = CartesianController(arm)
    margin = controller.limit_margin
    for joint in range(7):
        speeds = []
        for depth in (0.0, 0.2, 0.5, 0.9, 1.5):  # distance to the limit, in margins
            q = _q0(arm)
            q[joint] = (
                arm.lower[joint] + depth * margin
                if side == "lower"
                else arm.upper[joint] - depth * margin
            )
            arm.set_joint_state(q)
            jacp, _ = arm.jacobian()
            qd = controller.joint_velocity(arm.palm_pos, arm.palm_quat)
            away = qd[joint] if side == "lower" else -qd[joint]
            speeds.append(away)
            # The repulsion acts in the null space of the (damped) position task: the palm
            # moves at most 6 % of what the same joint speed could move it (the damping leak;
            # 0.2-5 % measured), at most a few mm/s (6.3 mm/s measured, elbow at its limit).
            palm_speed = np.linalg.norm(jacp @ qd)
            assert palm_speed <= 0.06 * np.linalg.norm(jacp, 2) * np.linalg.norm(qd) + 1e-12
            assert palm_speed < 0.01
        # strongest right at the limit: a joint at its limit is pushed off it
        assert speeds[0] > speeds[1] > speeds[2] > speeds[3] > 0.0, (joint, side, speeds)
        assert speeds[4] == pytest.approx(0.0, abs=1e-12), (joint, side, speeds)


def test_commands_stay_within_the_velocity_limits_and_keep_their_direction(arm):
    """A large error saturates the fastest joint at its limit; the command is scaled as a
    whole, so it is the unlimited command shrunk (same direction)."""
    controller = CartesianController(arm)
    unlimited = CartesianController(arm, velocity_limits=np.full(7, 1e9))
    rng = np.random.default_rng(2)
    n_saturated = 0
    for _ in range(20):
        arm.set_joint_state(rng.uniform(arm.lower + INNER, arm.upper - INNER))
        ref = arm.palm_pos + rng.normal(0.0, 0.05, 3)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        qd = controller.joint_velocity(ref, quat)
        free = unlimited.joint_velocity(ref, quat)
        ratio = np.max(np.abs(free) / VELOCITY_LIMITS)
        assert np.all(np.abs(qd) <= VELOCITY_LIMITS * (1.0 + 1e-12))
        if ratio > 1.0:
            n_saturated += 1
            assert np.max(np.abs(qd) / VELOCITY_LIMITS) == pytest.approx(1.0)
            np.testing.assert_allclose(qd, free / ratio, rtol=1e-9, atol=1e-12)
        else:
            np.testing.assert_allclose(qd, free, rtol=1e-12, atol=1e-15)
    assert n_saturated >= 5


def test_several_joints_at_their_limits_at_once(arm):
    """Up to all seven joints at a limit, with references in every direction: none is ever
    driven further in, however many rounds the active set needs."""
    controller = CartesianController(arm)
    rng = np.random.default_rng(3)
    n_checked = 0
    for _ in range(60):
        q = _q0(arm)
        at_lower = rng.random(7) < 0.4
        at_upper = ~at_lower & (rng.random(7) < 0.6)
        q[at_lower], q[at_upper] = arm.lower[at_lower], arm.upper[at_upper]
        arm.set_joint_state(q)
        quat = rng.normal(size=4)
        ref = arm.palm_pos + rng.normal(0.0, 0.03, 3)
        qd = controller.joint_velocity(ref, quat / np.linalg.norm(quat))
        assert np.all(qd[at_lower] >= 0.0) and np.all(qd[at_upper] <= 0.0)
        assert np.all(np.abs(qd) <= VELOCITY_LIMITS + 1e-12)
        n_checked += int(at_lower.sum() + at_upper.sum())
    assert n_checked > 200
