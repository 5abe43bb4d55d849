"""The documented reward, success test, info and episode end of ``ICubCollabEnv``.

Checked against the env class docstring (Rewards, Episode End, ``info``) on seeded steps,
with non-default weights so that every term counts, and against MuJoCo's named palm site.
"""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import icub_collab_env  # noqa: F401  (registers the ids)
from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.model import PALM_SITE
from icub_collab_env.robot import quat_angle, quat_error

TERMS = ("reward_distance", "reward_orientation", "reward_ctrl")


def palm_pose(env):
    """Palm position and unit quaternion read from MuJoCo's named site."""
    site = env.data.site(PALM_SITE)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, site.xmat)
    return site.xpos.copy(), quat


@pytest.mark.parametrize("task", ["heights", "sorting"])
def test_reward_terms_are_the_documented_formulas(task):
    weights = {"distance_weight": 2.0, "orientation_weight": 0.3, "ctrl_cost_weight": 0.05}
    env = ICubCollabEnv(task=task, **weights)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=3, options={"release_fraction": 0.2})
    n_auto = 0
    for _ in range(150):
        action = rng.uniform(-1.5, 1.5, env.action_space.shape)  # partly outside the box
        _, reward, terminated, truncated, info = env.step(action)
        assert not terminated and not truncated  # never: the time limit is the registration's
        assert reward == pytest.approx(sum(info[k] for k in TERMS), abs=1e-12)
        if info["action_ignored"]:
            assert [info[k] for k in TERMS] == [0.0, 0.0, 0.0] and reward == 0.0
            continue
        n_auto += 1
        palm, quat = palm_pose(env)
        goal = info["target_position"]
        clipped = np.clip(action, -1.0, 1.0)
        assert info["reward_distance"] == pytest.approx(-2.0 * np.linalg.norm(palm - goal))
        assert info["reward_ctrl"] == pytest.approx(-0.05 * float(clipped @ clipped))
        if task == "sorting":
            ori = quat_angle(quat, info["target_quat"])
            assert info["reward_orientation"] == pytest.approx(-0.3 * ori)
            assert info["reward_orientation"] < 0.0
        else:
            assert info["reward_orientation"] == 0.0
    assert n_auto > 50


@pytest.mark.parametrize("task", ["FLT", "sorting"])
def test_success_iff_within_the_radius_and_angle(task):
    """``is_success`` is ``goal_distance <= success_radius`` (and the angle for sorting)."""
    env = ICubCollabEnv(task=task, success_radius=0.05, success_angle_deg=25.0)
    _, info = env.reset(seed=1, options={"target": 1, "release_fraction": 0.3})
    seen = set()
    for _ in range(250):
        a = np.zeros(env.action_space.shape)
        if info["phase"] == "autonomous":
            a[:3] = np.clip(10.0 * (info["target_position"] - env.arm.palm_pos), -1, 1)
            if task == "sorting" and info["time"] > 1.2:  # turn once the goal point is reached
                a[3:] = np.clip(quat_error(info["target_quat"], env.arm.palm_quat), -1, 1)
        _, _, _, _, info = env.step(a)
        palm, quat = palm_pose(env)
        dist = float(np.linalg.norm(palm - info["target_position"]))
        ori = quat_angle(quat, info["target_quat"])
        assert info["goal_distance"] == pytest.approx(dist, abs=1e-12)
        assert info["orientation_error"] == pytest.approx(ori, abs=1e-12)
        expected = dist <= 0.05 and (task != "sorting" or ori <= np.deg2rad(25.0))
        assert info["is_success"] == expected
        seen.add((dist <= 0.05, info["is_success"]))
    assert (True, True) in seen and (False, False) in seen
    if task == "sorting":
        assert (True, False) in seen  # at the goal point, the drop gesture not yet made


def test_success_boundary_is_inclusive():
    env = ICubCollabEnv(task="heights")
    _, info = env.reset(seed=0, options={"full_demo": True})
    env.success_radius = info["goal_distance"]  # exactly at the radius: a success
    assert env._get_info(env._zero_terms(), True)["is_success"]
    env.success_radius = info["goal_distance"] * (1 - 1e-9)
    assert not env._get_info(env._zero_terms(), True)["is_success"]


def test_info_names_the_intended_target_and_the_persons_plan():
    env = ICubCollabEnv(task="sorting")
    _, info = env.reset(seed=2, options={"target": "left", "release_fraction": 0.4})
    spec, plan = env.task_spec, env.human.plan_
    assert info["target_index"] == 1 and info["target_name"] == "left"
    np.testing.assert_array_equal(info["target_position"], spec.goals[1])
    np.testing.assert_array_equal(info["target_sphere"], spec.spheres[1])
    np.testing.assert_array_equal(info["target_quat"], spec.goal_quats[1])
    np.testing.assert_array_equal(info["stop_point"], plan.stop)
    assert info["release_time"] == plan.release_time
    assert info["release_fraction"] == pytest.approx(0.4)
    assert info["movement_end_time"] == pytest.approx(plan.dwell + plan.duration)
    assert info["style"] == plan.style and info["time"] == 0.0
    assert info["phase"] == "guided" and info["contact"] is True and info["action_ignored"]


def test_truncation_by_the_registered_time_limit_only():
    for env_id, steps in (("icub_collab_env/FLT-v0", 300), ("icub_collab_env/Sorting-v3", 400)):
        env = gym.make(env_id)
        env.reset(seed=0, options={"release_time": 0.0})
        for k in range(1, steps + 1):
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            assert not terminated
            assert truncated == (k == steps)
        assert info["time"] == pytest.approx(steps * 0.01)
