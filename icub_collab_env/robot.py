"""Robot layer: named accessors of the iCub left arm, its controllers and a bounded IK.

Everything here works through MuJoCo name lookup; no task code indexes ``qpos`` directly.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from icub_collab_env.model import ARM_JOINTS, PALM_SITE, WRIST_FT_SITE

#: The 2017 fixed hand orientation, quaternion (w, x, y, z) of the palm frame in the root frame.
FIXED_QUAT = np.array([0.14428, -0.03871, 0.59502, -0.78966])
FIXED_QUAT = FIXED_QUAT / np.linalg.norm(FIXED_QUAT)

#: Joint angles (rad) at which the palm is at the mean recorded start point with the fixed
#: orientation (seed-data README).
START_QPOS = np.deg2rad([-36.1, 53.0, 71.7, 98.3, -35.5, -66.3, 25.0])

#: Joint velocity limits (rad/s) of the Cartesian controller.
VELOCITY_LIMITS = np.array([3.0, 3.0, 3.0, 3.0, 4.0, 4.0, 4.0])


def quat_error(q_ref: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vector (rad, world frame) that takes orientation ``q`` to ``q_ref``.

    The error is ``log(q_ref * conj(q))``, a world-frame (spatial) error: a world angular
    velocity ``omega = k * quat_error(q_ref, q)`` drives ``q`` to ``q_ref``. The product is
    put on the hemisphere with a non-negative scalar part, so the rotation takes the shortest
    way round (angle in [0, pi]). Computed with MuJoCo's ``mju_mulQuat`` and ``mju_quat2Vel``.

    ``predictor.quaternion.quat_error_world`` (the agent's error) is the same function in
    NumPy; it is not imported here because the env does not depend on the ``predictor``
    package, and the two agree to rounding (``tests/agent/test_agent.py``).

    Parameters
    ----------
    q_ref, q : numpy.ndarray, shape (4,)
        Unit quaternions (w, x, y, z), scalar first as in MuJoCo, of the body frame in the
        world (root) frame.

    Returns
    -------
    numpy.ndarray, shape (3,)
        ``log(q_ref * conj(q))`` as a rotation vector: axis times angle (rad), world frame.
    """
    conj = np.array([q[0], -q[1], -q[2], -q[3]])
    err = np.empty(4)
    mujoco.mju_mulQuat(err, q_ref, conj)
    if err[0] < 0:
        err = -err
    vec = np.empty(3)
    mujoco.mju_quat2Vel(vec, err, 1.0)
    return vec


def quat_angle(q1: NDArray[np.float64], q2: NDArray[np.float64]) -> float:
    """Angle (rad) between two orientations.

    Parameters
    ----------
    q1, q2 : numpy.ndarray, shape (4,)
        Unit quaternions (w, x, y, z).

    Returns
    -------
    float
        The rotation angle in [0, pi].
    """
    return float(2.0 * np.arccos(np.clip(abs(float(np.dot(q1, q2))), 0.0, 1.0)))


class ICubArm:
    """Named view of the left arm in a MuJoCo model.

    Parameters
    ----------
    model : mujoco.MjModel
        Model built by :mod:`icub_collab_env.model`.
    data : mujoco.MjData
        Its data.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model = model
        self.data = data
        self.joint_names = ARM_JOINTS
        self._jid = {n: model.joint(n).id for n in ARM_JOINTS}
        self.qadr = np.array([model.jnt_qposadr[self._jid[n]] for n in ARM_JOINTS])
        self.vadr = np.array([model.jnt_dofadr[self._jid[n]] for n in ARM_JOINTS])
        self.palm_id = model.site(PALM_SITE).id
        self.hand_body = model.site_bodyid[self.palm_id]
        self.lower = model.jnt_range[[self._jid[n] for n in ARM_JOINTS], 0].copy()
        self.upper = model.jnt_range[[self._jid[n] for n in ARM_JOINTS], 1].copy()
        self.act_ids = np.array([model.actuator(f"{n}_motor").id for n in ARM_JOINTS])
        self.torque_limits = model.actuator_ctrlrange[self.act_ids, 1].copy()
        self._force_adr = model.sensor_adr[model.sensor("wrist_force").id]
        self._torque_adr = model.sensor_adr[model.sensor("wrist_torque").id]
        self.ft_site = model.site(WRIST_FT_SITE).id
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    # --- joint state -------------------------------------------------------------------------
    @property
    def qpos(self) -> NDArray[np.float64]:
        """Arm joint angles (rad), shape (7,), in :data:`ARM_JOINTS` order."""
        return self.data.qpos[self.qadr].copy()

    @property
    def qvel(self) -> NDArray[np.float64]:
        """Arm joint velocities (rad/s), shape (7,)."""
        return self.data.qvel[self.vadr].copy()

    def joint_qpos(self, name: str) -> float:
        """Return the angle (rad) of the named arm joint.

        Parameters
        ----------
        name : str
            One of :data:`ARM_JOINTS`.

        Returns
        -------
        float
            The joint angle.
        """
        return float(self.data.qpos[self.model.jnt_qposadr[self._joint(name)]])

    def joint_qvel(self, name: str) -> float:
        """Return the velocity (rad/s) of the named arm joint.

        Parameters
        ----------
        name : str
            One of :data:`ARM_JOINTS`.

        Returns
        -------
        float
            The joint velocity.
        """
        return float(self.data.qvel[self.model.jnt_dofadr[self._joint(name)]])

    def _joint(self, name: str) -> int:
        if name not in self._jid:
            raise ValueError(f"unknown arm joint {name!r}; expected one of {ARM_JOINTS}")
        return self._jid[name]

    def set_joint_state(
        self, qpos: NDArray[np.float64], qvel: NDArray[np.float64] | None = None
    ) -> None:
        """Set the arm state and recompute kinematics.

        Parameters
        ----------
        qpos : numpy.ndarray, shape (7,)
            Joint angles (rad).
        qvel : numpy.ndarray, shape (7,), optional
            Joint velocities (rad/s); zero by default.
        """
        self.data.qpos[self.qadr] = qpos
        self.data.qvel[self.vadr] = 0.0 if qvel is None else qvel
        mujoco.mj_forward(self.model, self.data)

    # --- palm --------------------------------------------------------------------------------
    @property
    def palm_pos(self) -> NDArray[np.float64]:
        """Palm (``l_hand_dh_frame``) position in the root frame (m), shape (3,)."""
        return self.data.site_xpos[self.palm_id].copy()

    @property
    def palm_quat(self) -> NDArray[np.float64]:
        """Palm orientation, unit quaternion (w, x, y, z) with w >= 0, shape (4,)."""
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, self.data.site_xmat[self.palm_id])
        return q if q[0] >= 0 else -q

    def jacobian(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the palm site's translational and rotational Jacobians (arm joints).

        Returns
        -------
        jacp : numpy.ndarray, shape (3, 7)
            d(palm position)/dq.
        jacr : numpy.ndarray, shape (3, 7)
            d(palm angular velocity)/dq.
        """
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.palm_id)
        return self._jacp[:, self.vadr].copy(), self._jacr[:, self.vadr].copy()

    def palm_velocity(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Linear (m/s) and angular (rad/s) palm velocity in the root frame.

        Returns
        -------
        linear : numpy.ndarray, shape (3,)
        angular : numpy.ndarray, shape (3,)
        """
        jacp, jacr = self.jacobian()
        qd = self.qvel
        return jacp @ qd, jacr @ qd

    # --- wrench ------------------------------------------------------------------------------
    def wrench(self) -> NDArray[np.float64]:
        """Wrist force/torque sensor read-out, shape (6,): force (N) then torque (N m).

        MuJoCo's ``force``/``torque`` sensors give the wrench the forearm exerts on the hand
        through the wrist, in the sensor site frame (fixed to the hand); it includes the hand's
        weight and inertia as a real sensor would.

        Returns
        -------
        numpy.ndarray, shape (6,)
        """
        d = self.data.sensordata
        return np.concatenate(
            [d[self._force_adr : self._force_adr + 3], d[self._torque_adr : self._torque_adr + 3]]
        )

    def apply_palm_wrench(self, force: NDArray[np.float64], torque: NDArray[np.float64]) -> None:
        """Apply an external force and torque at the palm site (world frame).

        Sets ``xfrc_applied`` of the hand body (replacing what was there), with the moment of
        the force about the body's centre of mass added, as ``mj_applyFT`` does.

        Parameters
        ----------
        force : numpy.ndarray, shape (3,)
            Force (N) applied at the palm site.
        torque : numpy.ndarray, shape (3,)
            Torque (N m).
        """
        lever = self.data.site_xpos[self.palm_id] - self.data.xipos[self.hand_body]
        self.data.xfrc_applied[self.hand_body, :3] = force
        self.data.xfrc_applied[self.hand_body, 3:] = torque + np.cross(lever, force)

    def clear_palm_wrench(self) -> None:
        """Remove the external wrench on the hand."""
        self.data.xfrc_applied[self.hand_body] = 0.0

    def mass_matrix(self) -> NDArray[np.float64]:
        """Joint-space inertia matrix of the arm (armature included), shape (7, 7).

        Returns
        -------
        numpy.ndarray, shape (7, 7)
        """
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, full)
        return full[np.ix_(self.vadr, self.vadr)]

    def set_torque(self, tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Send joint torques to the motors, clipped to their torque limits.

        Parameters
        ----------
        tau : numpy.ndarray, shape (7,)
            Requested torques (N m).

        Returns
        -------
        numpy.ndarray, shape (7,)
            The torques sent.
        """
        tau = np.clip(tau, -self.torque_limits, self.torque_limits)
        self.data.ctrl[self.act_ids] = tau
        return tau


def move_palm(
    arm: ICubArm,
    target: NDArray[np.float64],
    quat: NDArray[np.float64],
    iterations: int = 10,
    damping: float = 1e-3,
    max_step: float = 0.05,
) -> NDArray[np.float64]:
    """Move the palm to a nearby pose with a few damped Gauss-Newton steps (no dynamics).

    Cheap enough for every reset: it is meant for poses a few centimetres from the current
    one; use :func:`solve_ik` for anything else. The joint angles stay within the limits.

    Parameters
    ----------
    arm : ICubArm
        The arm, whose state is changed (velocities zeroed).
    target : numpy.ndarray, shape (3,)
        Palm position (m).
    quat : numpy.ndarray, shape (4,)
        Palm orientation (w, x, y, z).
    iterations : int
        Number of steps.
    damping : float
        Damping of the least-squares steps.
    max_step : float
        Largest joint change per step (rad).

    Returns
    -------
    numpy.ndarray, shape (7,)
        The new joint angles (rad).
    """
    q = arm.qpos
    for it in range(iterations):
        jacp, jacr = arm.jacobian()
        ep = target - arm.palm_pos
        er = quat_error(quat, arm.palm_quat)
        free = np.ones(7)
        for _ in range(2):  # drop the joints that the step would push through a limit
            jp, jr = jacp * free, jacr * free
            jpinv = jp.T @ np.linalg.inv(jp @ jp.T + damping**2 * np.eye(3))
            dq = jpinv @ ep
            if it < iterations // 2:
                # Position first, orientation in the null space of the position task.
                null = (np.eye(7) - jpinv @ jp) * free
                dq = dq + null @ _dls(jr @ null, er - jr @ dq, 0.05)
            out = ((q + dq < arm.lower) & (dq < 0)) | ((q + dq > arm.upper) & (dq > 0))
            if not out.any():
                break
            free = free * ~out
        biggest = float(np.max(np.abs(dq)))
        if biggest > max_step:
            dq = dq * (max_step / biggest)
        q = np.clip(q + dq, arm.lower, arm.upper)
        arm.set_joint_state(q)
    return q


def _dls(jac: NDArray[np.float64], err: NDArray[np.float64], damping: float) -> NDArray:
    """Damped least-squares step ``J^T (J J^T + damping^2 I)^-1 err``."""
    jjt = jac @ jac.T
    return jac.T @ np.linalg.solve(jjt + damping**2 * np.eye(jjt.shape[0]), err)


class CartesianController:
    """Differential IK (position first, orientation second) with a joint-space PD layer.

    Each control step it computes a joint velocity that moves the palm toward a reference
    position (damped least squares), adds in the null space of the position task the velocity
    that turns the palm toward the reference orientation, then a joint-limit repulsion in the
    null space of the position task (it leaves the palm position, up to the damping, but may
    turn the palm). Joints at a limit that the solution would drive further in are removed
    from the Jacobians and the solution recomputed (active set). The result is scaled to the
    joint velocity limits and tracked with a
    computed-torque PD law clipped to the motor torque limits. Gravity is compensated by the
    model (body ``gravcomp``), as the iCub's torque controllers do.

    Parameters
    ----------
    arm : ICubArm
        The arm.
    dt : float
        Control period (s).
    position_gain : float
        Fraction of the position error corrected per second (1/s).
    orientation_gain : float
        Same for the orientation error (1/s).
    damping : float
        Damping of the least-squares solutions.
    kp, kd : float
        Joint PD gains, as natural frequency squared (1/s^2) and twice the frequency (1/s); they
        are multiplied by the mass matrix (computed torque).
    limit_margin : float
        Distance (rad) to a joint limit inside which the limit repulsion acts.
    velocity_limits : numpy.ndarray, shape (7,)
        Joint velocity limits (rad/s).
    """

    def __init__(
        self,
        arm: ICubArm,
        dt: float = 0.01,
        position_gain: float = 20.0,
        orientation_gain: float = 5.0,
        damping: float = 0.02,
        kp: float = 400.0,
        kd: float = 40.0,
        limit_margin: float = 0.08,
        velocity_limits: NDArray[np.float64] = VELOCITY_LIMITS,
    ):
        self.arm = arm
        self.dt = dt
        self.position_gain = position_gain
        self.orientation_gain = orientation_gain
        self.damping = damping
        self.kp = kp
        self.kd = kd
        self.limit_margin = limit_margin
        self.velocity_limits = np.asarray(velocity_limits, dtype=float)

    def joint_velocity(
        self, pos_ref: NDArray[np.float64], quat_ref: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Joint velocity (rad/s) toward the palm reference, within the velocity limits.

        Parameters
        ----------
        pos_ref : numpy.ndarray, shape (3,)
            Reference palm position (m).
        quat_ref : numpy.ndarray, shape (4,)
            Reference palm orientation (w, x, y, z).

        Returns
        -------
        numpy.ndarray, shape (7,)
        """
        arm = self.arm
        jacp, jacr = arm.jacobian()
        vp = self.position_gain * (pos_ref - arm.palm_pos)
        vr = self.orientation_gain * quat_error(quat_ref, arm.palm_quat)
        q = arm.qpos
        lo = q - arm.lower
        hi = arm.upper - q
        m = self.limit_margin
        push = np.where(lo < m, (m - lo) / m, 0.0) - np.where(hi < m, (m - hi) / m, 0.0)
        free = np.ones(7)
        eye = np.eye(7)
        for _ in range(3):
            # Active set: a joint at a limit that the solution would drive further in is
            # removed from the Jacobians, and the others take over its share.
            jp, jr = jacp * free, jacr * free
            jpinv = jp.T @ np.linalg.inv(jp @ jp.T + self.damping**2 * np.eye(3))
            qd = jpinv @ vp
            # Null space of the (damped) position task, restricted to the free joints.
            null = free[:, None] * (eye - jpinv @ jp)
            qd = qd + null @ _dls(jr @ null, vr - jr @ qd, 0.1)
            # Joint-limit repulsion in the position task's null space: it leaves the palm
            # position (up to the damping) but may turn the palm.
            qd = qd + null @ (2.0 * push * free)
            blocked = ((lo < 1e-3) & (qd < 0.0)) | ((hi < 1e-3) & (qd > 0.0))
            if not blocked.any():
                break
            free = free * ~blocked
        # Do not drive a joint further into its limit.
        qd = np.where((lo < 1e-3) & (qd < 0.0), 0.0, qd)
        qd = np.where((hi < 1e-3) & (qd > 0.0), 0.0, qd)
        scale = np.max(np.abs(qd) / self.velocity_limits)
        if scale > 1.0:
            qd = qd / scale
        return qd

    def torque(self, qd_des: NDArray[np.float64]) -> NDArray[np.float64]:
        """Computed-torque PD law tracking ``q + qd_des * dt`` and ``qd_des``.

        Parameters
        ----------
        qd_des : numpy.ndarray, shape (7,)
            Desired joint velocity (rad/s).

        Returns
        -------
        numpy.ndarray, shape (7,)
            Torques (N m), before the motor limits.
        """
        arm = self.arm
        acc = self.kp * (qd_des * self.dt) + self.kd * (qd_des - arm.qvel)
        return arm.mass_matrix() @ acc

    def step(
        self, pos_ref: NDArray[np.float64], quat_ref: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Compute and send the motor torques for one control step.

        Parameters
        ----------
        pos_ref : numpy.ndarray, shape (3,)
            Reference palm position (m).
        quat_ref : numpy.ndarray, shape (4,)
            Reference palm orientation (w, x, y, z).

        Returns
        -------
        numpy.ndarray, shape (7,)
            Torques sent (N m).
        """
        return self.arm.set_torque(self.torque(self.joint_velocity(pos_ref, quat_ref)))


class CompliantFollower:
    """Zero-torque follower with a weak posture spring in the null space of the palm.

    While the person holds the hand the iCub runs in zero-torque mode: gravity is compensated,
    joint friction and damping are low, so a wrench at the hand moves the arm. With seven joints
    and a six-dimensional wrench the elbow has one free direction; a weak spring toward the
    start posture, projected into the null space of the palm Jacobian, keeps it from drifting
    without resisting the person.

    Parameters
    ----------
    arm : ICubArm
        The arm.
    posture : numpy.ndarray, shape (7,)
        Rest posture (rad).
    stiffness : float
        Posture stiffness (N m/rad).
    damping : float
        Posture damping (N m s/rad).
    """

    def __init__(
        self,
        arm: ICubArm,
        posture: NDArray[np.float64] = START_QPOS,
        stiffness: float = 1.0,
        damping: float = 0.05,
    ):
        self.arm = arm
        self.posture = np.asarray(posture, dtype=float)
        self.stiffness = stiffness
        self.damping = damping

    def step(self) -> NDArray[np.float64]:
        """Compute and send the null-space posture torques.

        Returns
        -------
        numpy.ndarray, shape (7,)
            Torques sent (N m).
        """
        arm = self.arm
        jacp, jacr = arm.jacobian()
        jac = np.vstack([jacp, jacr])
        tau = -self.stiffness * (arm.qpos - self.posture) - self.damping * arm.qvel
        jt_pinv = np.linalg.pinv(jac.T, rcond=1e-3)
        tau = tau - jac.T @ (jt_pinv @ tau)
        return arm.set_torque(tau)


def solve_ik(
    arm: ICubArm,
    target: NDArray[np.float64],
    quat: NDArray[np.float64] | None = FIXED_QUAT,
    q0: NDArray[np.float64] | None = None,
    orientation_weight: float = 0.01,
    tol: float = 1e-6,
) -> tuple[NDArray[np.float64], float, float]:
    """Bounded least-squares IK of the palm: position first, orientation as a weighted term.

    Minimises ``|p(q) - target|^2 + w^2 |rot(q_ref, q)|^2`` within the joint limits
    (``scipy.optimize.least_squares``, trust-region reflective). With a small weight ``w`` the
    position is reached wherever it is reachable and the orientation stays as close as the arm
    allows. The arm's state is restored afterwards.

    Parameters
    ----------
    arm : ICubArm
        The arm.
    target : numpy.ndarray, shape (3,)
        Palm position (m).
    quat : numpy.ndarray, shape (4,) or None
        Preferred orientation (w, x, y, z); ``None`` for position only.
    q0 : numpy.ndarray, shape (7,), optional
        Initial guess; :data:`START_QPOS` by default.
    orientation_weight : float
        Weight ``w`` of the orientation error (m/rad).
    tol : float
        Tolerance passed as ``ftol``/``xtol``/``gtol``.

    Returns
    -------
    q : numpy.ndarray, shape (7,)
        Joint angles (rad) within the limits.
    position_error : float
        Remaining palm position error (m).
    orientation_error : float
        Angle (rad) between the palm orientation and ``quat`` (0 if ``quat`` is None).
    """
    saved_q, saved_v = arm.qpos, arm.qvel
    model, data = arm.model, arm.data
    target = np.asarray(target, dtype=float)

    def fk(q: NDArray[np.float64]) -> None:
        data.qpos[arm.qadr] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)

    def resid(q: NDArray[np.float64]) -> NDArray[np.float64]:
        fk(q)
        r = data.site_xpos[arm.palm_id] - target
        if quat is None:
            return r
        return np.concatenate([r, orientation_weight * -quat_error(quat, arm.palm_quat)])

    def jac(q: NDArray[np.float64]) -> NDArray[np.float64]:
        fk(q)
        jacp, jacr = arm.jacobian()
        return jacp if quat is None else np.vstack([jacp, orientation_weight * jacr])

    lo, hi = arm.lower, arm.upper
    x0 = np.clip(START_QPOS if q0 is None else q0, lo + 1e-9, hi - 1e-9)
    sol = least_squares(
        resid, x0, jac=jac, bounds=(lo, hi), method="trf", ftol=tol, xtol=tol, gtol=tol
    )
    q = np.clip(sol.x, lo, hi)
    fk(q)
    pos_err = float(np.linalg.norm(data.site_xpos[arm.palm_id] - target))
    ori_err = 0.0 if quat is None else quat_angle(arm.palm_quat, quat)
    arm.set_joint_state(saved_q, saved_v)
    return q, pos_err, ori_err
