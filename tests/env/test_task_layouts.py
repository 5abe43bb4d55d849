"""The task layouts of ``icub_collab_env.tasks``: geometry as documented, and target look-up.

Positions are in the iCub root frame (x backward, y to the robot's right, z up; docs/env.md,
"Robot model"), so "in front" is -x and "left" is -y. What is checked comes from the module's
docstrings and docs/env.md: a target's goal (the recorded mean stopping point) lies in front of
and above its sphere; the heights targets are stacked; FLT is front, left and top; the sorting
bins sit below the FLT front and left targets, with the FLT goals and start, and each drop
gesture tips the fixed orientation by 40 degrees about the palm's own x or y axis (56 degrees
apart), reachable exactly at the goal points.
"""

import mujoco
import numpy as np
import pytest

from icub_collab_env import model as M
from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.robot import FIXED_QUAT, ICubArm, quat_angle, solve_ik
from icub_collab_env.tasks import TASKS, _rotated

R = M.SPHERE_RADIUS


def _mat(quat):
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


@pytest.mark.parametrize("task", sorted(TASKS))
def test_one_sphere_goal_orientation_and_person_per_target(task):
    spec = TASKS[task]
    n = len(spec.target_names)
    assert spec.name == task and len(set(spec.target_names)) == n >= 2
    assert len(spec.spheres) == len(spec.goals) == len(spec.goal_quats) == n
    assert spec.human_v1 is not None and len(spec.human_v1) == n
    for quat in spec.goal_quats:
        # unit quaternions on the w >= 0 hemisphere, as the palm orientation is reported
        assert len(quat) == 4 and np.linalg.norm(quat) == pytest.approx(1.0, abs=1e-12)
        assert quat[0] >= 0.0
    assert all(s > 0.0 for s in spec.start_std) and max(spec.start_std) < 0.02
    assert spec.use_orientation == (task == "sorting")


@pytest.mark.parametrize("task", sorted(TASKS))
def test_goals_lie_in_front_of_and_above_their_spheres(task):
    """The recorded mean end point is a few cm in front of (-x) and above (+z) the sphere
    centre, outside the sphere (measured 2.7-5.9 cm)."""
    spec = TASKS[task]
    for sphere, goal in zip(spec.spheres, spec.goals, strict=True):
        offset = np.subtract(goal, sphere)
        assert offset[0] < -0.01 and offset[2] > 0.005, (task, offset)
        assert abs(offset[1]) < 0.02, (task, offset)
        assert R < 0.025 < np.linalg.norm(offset) < 0.06, (task, offset)


@pytest.mark.parametrize("task", sorted(TASKS))
def test_start_point_is_beside_the_start_sphere_and_targets_are_apart(task):
    spec = TASKS[task]
    start = np.array(spec.start_point)
    assert R < np.linalg.norm(start - spec.start_sphere) < 0.05
    centres = np.array([spec.start_sphere, *spec.spheres])
    for i in range(len(centres)):
        for j in range(i):
            # no two spheres (start, targets) overlap
            assert np.linalg.norm(centres[i] - centres[j]) > 2 * R, (task, i, j)
    # every goal is at least 5 cm from the start point: there is a reach to predict
    assert np.min(np.linalg.norm(np.array(spec.goals) - start, axis=1)) > 0.05


def test_heights_targets_are_stacked_in_one_column():
    spec = TASKS["heights"]
    assert spec.target_names == ("bottom", "middle", "top")
    spheres, goals = np.array(spec.spheres), np.array(spec.goals)
    assert np.all(np.diff(spheres[:, 2]) > 2 * R) and np.all(np.diff(goals[:, 2]) > 0.05)
    assert np.ptp(spheres[:, 0]) < 0.01 and np.ptp(spheres[:, 1]) < 0.01


def test_flt_targets_are_front_left_and_top():
    spec = TASKS["FLT"]
    assert spec.target_names == ("front", "left", "top")
    spheres = np.array(spec.spheres)
    assert np.argmin(spheres[:, 0]) == 0  # front: furthest forward (-x)
    assert np.argmin(spheres[:, 1]) == 1  # left: furthest to the robot's left (-y)
    assert np.argmax(spheres[:, 2]) == 2  # top: highest
    assert spheres[1, 1] < spheres[0, 1] - 0.1 and spheres[2, 2] > spheres[0, 2] + 0.1


def test_sorting_bins_sit_below_the_flt_front_and_left_targets():
    sorting, flt = TASKS["sorting"], TASKS["FLT"]
    assert sorting.target_names == flt.target_names[:2] == ("front", "left")
    for b, t in zip(sorting.spheres, flt.spheres[:2], strict=True):
        np.testing.assert_allclose(b[:2], t[:2], atol=2e-3)
        assert b[2] < t[2] - R
    assert sorting.goals == flt.goals[:2]
    assert sorting.start_sphere == flt.start_sphere and sorting.start_point == flt.start_point
    assert sorting.start_std == flt.start_std
    # the FLT people, without the recorded ranges (no sorting person was recorded)
    assert sorting.human_v1 is not None and flt.human_v1 is not None
    for s, f in zip(sorting.human_v1, flt.human_v1[:2], strict=True):
        assert s.path_range_m is None and s.dwell_range_s is None and s.duration_range_s is None
        assert s.end_std == f.end_std and s.path_mean == f.path_mean


def test_heights_and_flt_goals_use_the_fixed_orientation():
    for task in ("heights", "FLT"):
        for quat in TASKS[task].goal_quats:
            np.testing.assert_allclose(quat, FIXED_QUAT, atol=1e-12)


def test_sorting_drop_gestures_tip_the_palm_by_40_degrees_about_its_own_x_and_y():
    q_front, q_left = (np.array(q) for q in TASKS["sorting"].goal_quats)
    for quat, axis in ((q_front, 0), (q_left, 1)):
        assert np.rad2deg(quat_angle(quat, FIXED_QUAT)) == pytest.approx(40.0, abs=1e-9)
        # relative rotation in the palm frame: R_fixed^T R_goal, a turn of -40 degrees about
        # the palm's own x (front) or y (left) axis
        rel = _mat(FIXED_QUAT).T @ _mat(quat)
        expected = np.eye(3)
        c, s = np.cos(np.deg2rad(-40.0)), np.sin(np.deg2rad(-40.0))
        i, j = [k for k in range(3) if k != axis]
        sign = 1.0 if axis == 0 else -1.0  # rotation about y has the sine terms swapped
        expected[i, i] = expected[j, j] = c
        expected[j, i], expected[i, j] = sign * s, -sign * s
        np.testing.assert_allclose(rel, expected, atol=1e-12)
    assert np.rad2deg(quat_angle(q_front, q_left)) == pytest.approx(56.0, abs=0.05)


def test_sorting_drop_gestures_are_reachable_exactly_at_the_goal_points():
    """tasks.py: bounded IK reaches position and orientation with errors below 1e-4."""
    model = M.load_model()
    arm = ICubArm(model, mujoco.MjData(model))
    spec = TASKS["sorting"]
    for goal, quat in zip(spec.goals, spec.goal_quats, strict=True):
        q, pos_err, ori_err = solve_ik(arm, np.array(goal), np.array(quat), tol=1e-10)
        assert pos_err < 1e-4 and ori_err < 1e-4
        assert np.all(q >= arm.lower) and np.all(q <= arm.upper)


@pytest.mark.parametrize("task", sorted(TASKS))
def test_the_world_shows_the_spheres_where_the_layout_puts_them(task):
    env = ICubCollabEnv(task=task)
    spec, model = TASKS[task], env.model
    for name, sphere in zip(spec.target_names, spec.spheres, strict=True):
        site = model.site(f"target_{name}")
        np.testing.assert_allclose(site.pos, sphere, atol=1e-12)
        assert site.size[0] == pytest.approx(R)
    np.testing.assert_allclose(model.site("start_sphere").pos, spec.start_sphere, atol=1e-12)
    env.close()


def test_rotated_turns_about_the_local_axis_and_keeps_w_non_negative():
    rng = np.random.default_rng(0)
    for _ in range(20):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        deg = rng.uniform(-170.0, 170.0)
        out = _rotated(quat, tuple(axis), deg)
        assert out[0] >= 0.0 and np.linalg.norm(out) == pytest.approx(1.0)
        assert np.rad2deg(quat_angle(out, quat)) == pytest.approx(abs(deg), abs=1e-9)
        # a turn about a body-fixed axis leaves that axis where it was in the world
        np.testing.assert_allclose(_mat(out) @ axis, _mat(quat) @ axis, atol=1e-12)
        # and the body-frame rotation is the one asked for (right-handed, by deg)
        rel = _mat(quat).T @ _mat(out)
        perp = np.cross(axis, [1.0, 0.0, 0.0])
        perp /= np.linalg.norm(perp)
        turned = rel @ perp
        np.testing.assert_allclose(
            np.rad2deg(np.arctan2(np.cross(perp, turned) @ axis, perp @ turned)), deg, atol=1e-9
        )
        back = _rotated(out, tuple(axis), -deg)
        np.testing.assert_allclose(back, quat if quat[0] >= 0 else -quat, atol=1e-12)


@pytest.mark.parametrize("task", sorted(TASKS))
def test_target_index_by_name_or_index(task):
    spec = TASKS[task]
    for i, name in enumerate(spec.target_names):
        assert spec.target_index(name) == i
        assert spec.target_index(i) == i
        assert spec.target_index(np.int64(i)) == i
        assert type(spec.target_index(np.int64(i))) is int


@pytest.mark.parametrize("bad", ["nowhere", "", -1, 3, True, False, 1.0, None, (0,)], ids=repr)
def test_target_index_rejects_unknown_targets(bad):
    spec = TASKS["heights"]
    with pytest.raises(ValueError, match="unknown target .* for task 'heights'"):
        spec.target_index(bad)
    with pytest.raises(ValueError, match="unknown target"):
        TASKS["sorting"].target_index(2)  # sorting has two bins only
