"""``ICubCollabEnv`` spaces and steps against its class docstring's tables.

The Observation Space table's bounds are the observation space's (and what the observation is
clipped to); the Action Space table's scaling is the palm reference's and the orientation
reference's.
"""

import re

import mujoco
import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.robot import quat_angle


def observation_table():
    """Rows of the Observation Space table: (first, last index, min text, max text)."""
    doc = ICubCollabEnv.__doc__.split("## Observation Space")[1].split("##")[0]
    rows = re.findall(r"^\s*\| (\d+)(?:-(\d+))? \| [^|]+ \| ([^|]+) \| ([^|]+) \|", doc, re.M)
    return [(int(a), int(b or a), lo.strip(), hi.strip()) for a, b, lo, hi in rows]


def bound(text, n, limits):
    """A table entry as an array of n: a number, a tuple, or ``limit -/+ 0.1``."""
    if text.startswith("limit"):
        sign = -1.0 if "-" in text else 1.0
        return limits + sign * float(text.split()[-1])
    values = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", text)]
    return np.broadcast_to(values, (n,)) if len(values) == 1 else np.array(values)


@pytest.mark.parametrize("task", ["heights", "sorting"])
def test_observation_bounds_are_the_documented_table(task):
    env = ICubCollabEnv(task=task)
    low, high = env.observation_space.low, env.observation_space.high
    rows = observation_table()
    if task != "sorting":
        rows = [r for r in rows if r[0] < 31]  # the palm quaternion is sorting's only
    covered = []
    for first, last, lo, hi in rows:
        n = last - first + 1
        sl = slice(first, last + 1)
        np.testing.assert_array_equal(low[sl], bound(lo, n, env.arm.lower), err_msg=lo)
        np.testing.assert_array_equal(high[sl], bound(hi, n, env.arm.upper), err_msg=hi)
        covered += range(first, last + 1)
    assert covered == list(range(low.size))


def world_rotated(quat, omega):
    """``quat`` turned by the rotation vector ``omega`` (rad) about world axes."""
    angle = float(np.linalg.norm(omega))
    rot, out = np.empty(4), np.empty(4)
    mujoco.mju_axisAngle2Quat(rot, np.asarray(omega) / angle, angle)
    mujoco.mju_mulQuat(out, rot, np.asarray(quat, dtype=float))
    return out / np.linalg.norm(out)


@pytest.mark.parametrize("rule", ["reject", "project"])
def test_angular_action_turns_the_orientation_reference_at_max_hand_rot_speed(rule):
    """Action Space: actions 3-5 are the palm angular velocity (world frame) in units of
    ``max_hand_rot_speed``; the reference integrates them from the palm's orientation."""
    env = ICubCollabEnv(task="sorting", max_hand_rot_speed=1.5, orientation_reference=rule)
    env.reset(seed=0, options={"release_time": 0.0})
    palm0 = env.arm.palm_quat
    action = np.array([0.0, 0.0, 0.0, 0.4, -1.0, 3.0])  # the last one is clipped to 1
    env.step(action)
    expected = world_rotated(palm0, np.array([0.4, -1.0, 1.0]) * 1.5 * 0.01)
    np.testing.assert_allclose(env._quat_ref, expected, atol=1e-12)
    for _ in range(5):
        ref, palm = env._quat_ref.copy(), env.arm.palm_quat
        env.step(np.array([0.0, 0.0, 0.0, 0.0, 0.0, -1.0]))
        expected = world_rotated(ref, np.array([0.0, 0.0, -0.015]))
        # within the 0.5 rad band, both rules integrate the command alone
        assert quat_angle(expected, palm) < 0.5
        np.testing.assert_allclose(env._quat_ref, expected, atol=1e-12)


def test_reported_arrays_are_copies_that_callers_may_modify():
    """Changing ``info`` arrays or ``human_wrench`` leaves the env (its goal, its person and
    what it reports at the next step) unchanged."""
    env = ICubCollabEnv(task="sorting")
    _, info = env.reset(seed=0, options={"release_fraction": 0.3})
    goal = np.array(env.task_spec.goals[info["target_index"]])
    quat = np.array(env.task_spec.goal_quats[info["target_index"]])
    stop = env.human.plan_.stop.copy()
    for _ in range(60):
        _, _, _, _, info = env.step(np.zeros(6))
        np.testing.assert_array_equal(info["target_position"], goal)
        np.testing.assert_array_equal(info["target_quat"], quat)
        np.testing.assert_array_equal(info["human_wrench"], env.human_wrench)
        np.testing.assert_array_equal(env.human.plan_.stop, stop)
        assert info["goal_distance"] == pytest.approx(np.linalg.norm(env.arm.palm_pos - goal))
        wrench = env.human_wrench
        expected = wrench.copy()
        for arr in (info["target_position"], info["target_quat"], info["stop_point"], wrench):
            arr += 1.0
        info["human_wrench"][:] = 5.0
        np.testing.assert_array_equal(env.human_wrench, expected)
