"""The arm's controllers and named accessors (``icub_collab_env.robot``) on the real model.

Checked against the docstrings and docs/env.md, "Controllers": the Cartesian controller
corrects ``position_gain`` of the position error and ``orientation_gain`` of the orientation
error per second, the orientation in the null space of the position task; its joint PD is the
computed-torque law it documents and the motors get it clipped to their torque limits; the
compliant follower's posture spring exerts nothing at the palm (null space of the palm
Jacobian), so it never resists the person; ``move_palm`` and ``solve_ik`` reach nearby poses
within the joint limits, ``solve_ik`` restoring the arm's state.
"""

import mujoco
import numpy as np
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import (
    FIXED_QUAT,
    START_QPOS,
    CartesianController,
    CompliantFollower,
    move_palm,
    quat_angle,
    quat_error,
    solve_ik,
)
from icub_collab_env.tasks import TASKS


def _near_start(arm, rng):
    """A posture near the recorded start, every joint 0.1 rad inside its limits."""
    return np.clip(START_QPOS + rng.normal(0.0, 0.15, 7), arm.lower + 0.1, arm.upper - 0.1)


def _mat(quat):
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def _turned(quat, omega):
    """``quat`` turned by the world-frame rotation vector ``omega``."""
    dq, out = np.empty(4), np.empty(4)
    angle = np.linalg.norm(omega)
    mujoco.mju_axisAngle2Quat(dq, omega / angle, angle)
    mujoco.mju_mulQuat(out, dq, quat)
    return out


def test_position_error_is_corrected_at_the_position_gain(arm):
    """A 1 mm error gives a palm velocity of ``position_gain`` times the error (within the
    damping's few per cent), and doubling the gain doubles it."""
    controller = CartesianController(arm)
    double = CartesianController(arm, position_gain=2 * controller.position_gain)
    rng = np.random.default_rng(0)
    for _ in range(10):
        arm.set_joint_state(_near_start(arm, rng))
        jacp, _ = arm.jacobian()
        err = rng.normal(size=3)
        err *= 1e-3 / np.linalg.norm(err)
        ref, quat = arm.palm_pos + err, arm.palm_quat
        v = jacp @ controller.joint_velocity(ref, quat)
        np.testing.assert_allclose(v, controller.position_gain * err, rtol=0, atol=0.1 * 0.02)
        np.testing.assert_allclose(jacp @ double.joint_velocity(ref, quat), 2 * v, rtol=1e-9)


def test_damped_least_squares_slows_the_palm_along_badly_conditioned_directions(arm):
    """Along each singular direction of the position Jacobian (singular value ``s``) the palm
    moves at ``s^2 / (s^2 + damping^2)`` of the commanded speed: a little slower where the arm
    is badly conditioned, never faster."""
    controller = CartesianController(arm)
    rng = np.random.default_rng(10)
    for _ in range(5):
        arm.set_joint_state(_near_start(arm, rng))
        jacp, _ = arm.jacobian()
        u, s, _ = np.linalg.svd(jacp)
        expected = s**2 / (s**2 + controller.damping**2)
        assert expected[-1] < 0.97  # the weakest direction is noticeably damped
        for i in range(3):
            err = 1e-3 * u[:, i]
            qd = controller.joint_velocity(arm.palm_pos + err, arm.palm_quat)
            ratio = (jacp @ qd) @ u[:, i] / (controller.position_gain * 1e-3)
            assert ratio == pytest.approx(expected[i], abs=2e-3)
            assert ratio < 1.0


def test_orientation_error_is_corrected_at_the_orientation_gain_without_moving_the_palm(arm):
    controller = CartesianController(arm)
    rng = np.random.default_rng(1)
    for _ in range(10):
        arm.set_joint_state(_near_start(arm, rng))
        jacp, jacr = arm.jacobian()
        omega = rng.normal(size=3)
        omega *= 0.01 / np.linalg.norm(omega)
        quat_ref = _turned(arm.palm_quat, omega)
        np.testing.assert_allclose(quat_error(quat_ref, arm.palm_quat), omega, atol=1e-12)
        qd = controller.joint_velocity(arm.palm_pos, quat_ref)
        target = controller.orientation_gain * omega
        assert np.linalg.norm(jacr @ qd - target) < 0.12 * np.linalg.norm(target)
        # in the null space of the position task: the palm point barely moves
        assert np.linalg.norm(jacp @ qd) < 0.005 * np.linalg.norm(jacp, 2) * np.linalg.norm(qd)


def test_no_error_no_motion(arm):
    controller = CartesianController(arm)
    arm.set_joint_state(_near_start(arm, np.random.default_rng(2)))
    np.testing.assert_allclose(
        controller.joint_velocity(arm.palm_pos, arm.palm_quat), 0.0, atol=1e-12
    )


def test_joint_pd_is_the_documented_computed_torque_law(arm):
    """``torque(qd) = M (kp qd dt + kd (qd - qvel))``: with the arm already at the desired
    velocity only the position term is left, at rest only ``kp dt + kd``, and a moving arm
    asked to stop is damped."""
    controller = CartesianController(arm)
    rng = np.random.default_rng(3)
    kp, kd, dt = controller.kp, controller.kd, controller.dt
    for _ in range(5):
        q, qd = _near_start(arm, rng), rng.normal(0.0, 0.5, 7)
        arm.set_joint_state(q, qd)
        full = np.zeros((arm.model.nv, arm.model.nv))
        mujoco.mj_fullM(arm.model, arm.data, full)
        mass = full[np.ix_(arm.vadr, arm.vadr)]
        np.testing.assert_allclose(arm.mass_matrix(), mass)
        np.testing.assert_allclose(controller.torque(qd), mass @ (kp * dt * qd), atol=1e-12)
        np.testing.assert_allclose(controller.torque(np.zeros(7)), -kd * mass @ qd, atol=1e-12)
        arm.set_joint_state(q)
        np.testing.assert_allclose(controller.torque(qd), (kp * dt + kd) * mass @ qd, atol=1e-12)


def test_step_sends_the_pd_torques_clipped_to_the_motor_limits(arm):
    controller = CartesianController(arm)
    np.testing.assert_array_equal(arm.torque_limits, M.TORQUE_LIMITS)
    rng = np.random.default_rng(4)
    n_clipped = 0
    for scale, speed in ((0.001, 0.0), (0.3, 20.0)):  # small error at rest: unclipped
        arm.set_joint_state(_near_start(arm, rng), rng.normal(0.0, speed, 7))
        ref = arm.palm_pos + scale * np.array([1.0, -1.0, 1.0])
        wanted = controller.torque(controller.joint_velocity(ref, FIXED_QUAT))
        sent = controller.step(ref, FIXED_QUAT)
        np.testing.assert_array_equal(arm.data.ctrl[arm.act_ids], sent)
        np.testing.assert_array_equal(sent, np.clip(wanted, -arm.torque_limits, arm.torque_limits))
        n_clipped += int(np.any(np.abs(wanted) > arm.torque_limits))
    assert n_clipped == 1
    tau = arm.set_torque(np.array([100.0, -100.0, 1.0, -1.0, 5.0, -5.0, 0.5]))
    np.testing.assert_array_equal(tau, [12.0, -12.0, 1.0, -1.0, 2.0, -2.0, 0.5])


def test_compliant_follower_exerts_nothing_at_the_palm_and_pulls_toward_the_posture(arm):
    rng = np.random.default_rng(5)
    posture = np.clip(START_QPOS, arm.lower, arm.upper)
    follower = CompliantFollower(arm, posture=posture)
    arm.set_joint_state(posture)
    np.testing.assert_allclose(follower.step(), 0.0, atol=1e-12)  # at rest at the posture
    for _ in range(5):
        q, qd = _near_start(arm, rng), rng.normal(0.0, 0.5, 7)
        arm.set_joint_state(q, qd)
        jacp, jacr = arm.jacobian()
        jac = np.vstack([jacp, jacr])
        tau = follower.step()
        np.testing.assert_array_equal(arm.data.ctrl[arm.act_ids], tau)
        # no palm wrench: tau has no component in the range of J^T
        wrench, *_ = np.linalg.lstsq(jac.T, tau, rcond=None)
        assert np.linalg.norm(jac.T @ wrench) < 1e-6 * max(np.linalg.norm(tau), 1e-9)
        # the spring (at rest) pulls toward the posture, the damper opposes the motion
        arm.set_joint_state(q)
        spring = follower.step()
        assert np.linalg.norm(spring) > 1e-3 and spring @ (q - posture) < 0.0
        arm.set_joint_state(posture, qd)
        damper = follower.step()
        assert damper @ qd < 0.0


def test_move_palm_reaches_nearby_start_points_within_the_limits(arm):
    """As at every reset: from the IK start posture to start points drawn with the recorded
    start scatter (about 1 cm), position reached, velocities zeroed, joints within limits."""
    rng = np.random.default_rng(6)
    ori = []
    for task in ("heights", "FLT"):
        spec = TASKS[task]
        q0, _, _ = solve_ik(arm, np.array(spec.start_point), FIXED_QUAT, orientation_weight=0.05)
        for _ in range(10):
            arm.set_joint_state(q0, np.ones(7))
            target = np.array(spec.start_point) + rng.normal(0.0, spec.start_std)
            q = move_palm(arm, target, FIXED_QUAT)
            np.testing.assert_array_equal(arm.qpos, q)
            np.testing.assert_array_equal(arm.qvel, 0.0)
            assert np.linalg.norm(arm.palm_pos - target) < 1e-4
            assert np.all(q >= arm.lower) and np.all(q <= arm.upper)
            if task == "heights":  # the fixed orientation is reachable there (0.5 deg)
                ori.append(np.rad2deg(quat_angle(arm.palm_quat, FIXED_QUAT)))
    # the orientation is kept too, mostly (position comes first; measured median 0.2 deg)
    assert np.median(ori) < 1.0
    # a target out of reach: the joints still stay within the limits
    arm.set_joint_state(np.clip(START_QPOS, arm.lower, arm.upper))
    q = move_palm(arm, np.array([-1.0, -1.0, 1.0]), FIXED_QUAT, iterations=40)
    assert np.all(q >= arm.lower) and np.all(q <= arm.upper)
    assert np.any(q == arm.lower) or np.any(q == arm.upper)


def test_move_palm_changes_no_joint_by_more_than_max_step_per_iteration(arm, monkeypatch):
    """Each of move_palm's steps moves every joint by at most ``max_step``, the largest by it."""
    states = []
    real = arm.set_joint_state
    monkeypatch.setattr(arm, "set_joint_state", lambda q, qd=None: (states.append(q), real(q, qd)))
    start = np.clip(START_QPOS, arm.lower + 0.1, arm.upper - 0.1)
    for max_step in (0.05, 0.01):
        real(start)
        states.clear()
        target = arm.palm_pos + np.array([-0.05, 0.05, 0.08])
        move_palm(arm, target, FIXED_QUAT, iterations=12, max_step=max_step)
        steps = np.abs(np.diff(np.array([start, *states]), axis=0)).max(axis=1)
        assert len(steps) == 12 and np.all(steps <= max_step + 1e-12)
        assert steps[0] == pytest.approx(max_step)  # a 10 cm move needs more than one step


def test_solve_ik_reaches_restores_the_state_and_reports_true_errors(arm):
    rng = np.random.default_rng(7)
    q_goal = _near_start(arm, rng)
    arm.set_joint_state(q_goal)
    goal, goal_quat = arm.palm_pos, arm.palm_quat
    state_q, state_v = _near_start(arm, rng), rng.normal(0.0, 0.3, 7)
    arm.set_joint_state(state_q, state_v)
    for quat in (goal_quat, None):
        q, pos_err, ori_err = solve_ik(arm, goal, quat, tol=1e-10)
        np.testing.assert_array_equal(arm.qpos, state_q)  # state restored
        np.testing.assert_array_equal(arm.qvel, state_v)
        assert np.all(q >= arm.lower) and np.all(q <= arm.upper)
        assert pos_err < 1e-6
        if quat is None:
            assert ori_err == 0.0
        else:
            assert ori_err < 1e-4
        # the reported errors are those of the returned angles
        arm.set_joint_state(q)
        assert pos_err == pytest.approx(np.linalg.norm(arm.palm_pos - goal), abs=1e-12)
        if quat is not None:
            assert ori_err == pytest.approx(quat_angle(arm.palm_quat, quat), abs=1e-12)
        arm.set_joint_state(state_q, state_v)
    # out of reach: the best point within the limits, with its true distance
    far = np.array([-0.8, -0.3, 0.2])
    q, pos_err, _ = solve_ik(arm, far, None)
    assert np.all(q >= arm.lower) and np.all(q <= arm.upper) and pos_err > 0.1
    arm.set_joint_state(q)
    assert pos_err == pytest.approx(np.linalg.norm(arm.palm_pos - far), abs=1e-12)


def test_solve_ik_starts_from_the_given_guess(arm):
    """From a guess that reaches the target solve_ik stays; from the default it goes elsewhere."""
    rng = np.random.default_rng(13)
    n_apart = 0
    for _ in range(3):
        q_goal = _near_start(arm, rng)
        arm.set_joint_state(q_goal)
        goal = arm.palm_pos
        q, pos_err, _ = solve_ik(arm, goal, None, q0=q_goal)
        np.testing.assert_allclose(q, q_goal, atol=1e-8)
        assert pos_err < 1e-9
        q_default, _, _ = solve_ik(arm, goal, None)
        n_apart += int(np.max(np.abs(q_default - q_goal)) > 0.05)
    assert n_apart == 3


#: Targets out of reach on which the solver's last evaluation is a rejected trial point, not
#: its answer (found by search; SciPy 1.x trust-region reflective, tol 1e-10).
FAR_TARGETS = [
    ((-0.674, -0.501, 0.094), FIXED_QUAT),
    ((-0.389, -0.377, 0.123), FIXED_QUAT),
    ((-0.402, 0.2, -0.116), FIXED_QUAT),
    ((-0.242, 0.232, 0.184), None),
]


def test_solve_ik_reports_the_errors_of_the_angles_it_returns_out_of_reach(arm):
    """Out of reach, the reported errors are those of the returned angles, wherever it stopped."""
    state = np.clip(START_QPOS, arm.lower, arm.upper)
    for target, quat in FAR_TARGETS:
        arm.set_joint_state(state)
        q, pos_err, ori_err = solve_ik(arm, np.array(target), quat, tol=1e-10)
        np.testing.assert_array_equal(arm.qpos, state)
        arm.set_joint_state(q)
        assert pos_err == pytest.approx(np.linalg.norm(arm.palm_pos - target), abs=1e-12)
        if quat is not None:
            assert ori_err == pytest.approx(quat_angle(arm.palm_quat, quat), abs=1e-12)


def test_solve_ik_passes_its_tolerance_and_the_joint_limits_to_the_solver(arm, monkeypatch):
    """solve_ik runs bounded TRF least squares within the joint limits, tol as ftol/xtol/gtol."""
    import icub_collab_env.robot as robot

    calls = []
    real = robot.least_squares

    def spy(fun, x0, **kwargs):
        calls.append(kwargs)
        return real(fun, x0, **kwargs)

    monkeypatch.setattr(robot, "least_squares", spy)
    arm.set_joint_state(np.clip(START_QPOS, arm.lower, arm.upper))
    solve_ik(arm, arm.palm_pos + 0.01, FIXED_QUAT, tol=1e-7)
    (kwargs,) = calls
    assert kwargs.get("method", "trf") == "trf"
    assert (kwargs["ftol"], kwargs["xtol"], kwargs["gtol"]) == (1e-7, 1e-7, 1e-7)
    lo, hi = kwargs["bounds"]
    np.testing.assert_array_equal(lo, arm.lower)
    np.testing.assert_array_equal(hi, arm.upper)


def test_named_joint_accessors(arm):
    rng = np.random.default_rng(8)
    q, qd = _near_start(arm, rng), rng.normal(size=7)
    arm.set_joint_state(q, qd)
    np.testing.assert_array_equal(arm.qpos, q)
    np.testing.assert_array_equal(arm.qvel, qd)
    for i, name in enumerate(M.ARM_JOINTS):
        assert arm.joint_qpos(name) == q[i] and arm.joint_qvel(name) == qd[i]
    with pytest.raises(ValueError, match="unknown arm joint 'r_elbow'"):
        arm.joint_qpos("r_elbow")
    with pytest.raises(ValueError, match="unknown arm joint"):
        arm.joint_qvel("torso_pitch")


def test_palm_velocity_is_the_rate_of_change_of_the_palm_pose(arm):
    rng = np.random.default_rng(9)
    q, qd = _near_start(arm, rng), rng.normal(0.0, 0.5, 7)
    arm.set_joint_state(q, qd)
    lin, ang = arm.palm_velocity()
    p0, quat0 = arm.palm_pos, arm.palm_quat
    h = 1e-6
    arm.set_joint_state(q + h * qd)
    np.testing.assert_allclose((arm.palm_pos - p0) / h, lin, atol=1e-5)
    np.testing.assert_allclose(quat_error(arm.palm_quat, quat0) / h, ang, atol=1e-5)


def test_palm_quat_is_the_site_orientation_on_the_w_non_negative_hemisphere(arm):
    rng = np.random.default_rng(11)
    signs = set()
    for _ in range(20):
        arm.set_joint_state(rng.uniform(arm.lower, arm.upper))
        quat = arm.palm_quat
        assert quat[0] >= 0.0 and np.linalg.norm(quat) == pytest.approx(1.0)
        np.testing.assert_allclose(_mat(quat), arm.data.site_xmat[arm.palm_id].reshape(3, 3))
        raw = np.empty(4)
        mujoco.mju_mat2Quat(raw, arm.data.site_xmat[arm.palm_id])
        signs.add(bool(raw[0] >= 0.0))
    assert signs == {True, False}  # both hemispheres were met and folded


def test_quat_error_is_the_shortest_world_frame_rotation_vector():
    """``quat_error(q_ref, q)`` is the world-frame rotation vector taking ``q`` to ``q_ref``:
    the same for either sign of the quaternions, of angle at most pi."""
    rng = np.random.default_rng(12)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        omega = rng.normal(size=3)
        omega *= rng.uniform(0.01, 3.1) / np.linalg.norm(omega)
        q_ref = _turned(q, omega)
        for a, b in ((q_ref, q), (-q_ref, q), (q_ref, -q)):
            np.testing.assert_allclose(quat_error(a, b), omega, atol=1e-9)
        assert quat_angle(q_ref, q) == pytest.approx(np.linalg.norm(omega), abs=1e-7)
        assert quat_angle(-q_ref, q) == pytest.approx(np.linalg.norm(omega), abs=1e-7)
    # a turn of more than pi is reported the short way round, about the opposite axis
    q = np.array([1.0, 0.0, 0.0, 0.0])
    axis = np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(quat_error(_turned(q, 4.0 * axis), q), -(2 * np.pi - 4.0) * axis)
