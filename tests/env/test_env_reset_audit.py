"""``ICubCollabEnv.reset`` as documented (Starting State, the reset options, ``info``).

The start point scatters around the task's mean start point by ``start_std``; the reset options
are checked by name; a ``style`` of another task is allowed; giving ``release_fraction`` skips
only the draw just before the tremor, so the rest of the person is the seed's.
"""

import math
import types

import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv


@pytest.fixture(scope="module")
def flt():
    return ICubCollabEnv(task="FLT")


def test_start_point_scatters_by_the_recorded_spread(flt):
    spec = flt.task_spec
    starts = []
    for seed in range(80):
        flt.reset(seed=seed)
        starts.append(flt.arm.palm_pos)
    starts = np.array(starts)
    std = np.array(spec.start_std)
    np.testing.assert_allclose(starts.mean(axis=0), spec.start_point, atol=0.4 * std.max())
    np.testing.assert_allclose(starts.std(axis=0), std, rtol=0.25)
    # the plan starts where the palm is
    np.testing.assert_allclose(flt.human.plan_.start, flt.arm.palm_pos, atol=1e-12)


def test_release_time_must_be_a_time_at_least_zero(flt):
    for bad in (float("nan"), -0.01):
        with pytest.raises(ValueError, match=r"release_time must be a time >= 0 s, got"):
            flt.reset(seed=0, options={"release_time": bad})
    for ok in (0.0, 0.3, math.inf):
        _, info = flt.reset(seed=0, options={"release_time": ok})
        assert info["release_time"] == ok
    for bad in (float("nan"), -0.01, 1.01):
        with pytest.raises(ValueError, match=r"release_fraction must be in \[0, 1\], got"):
            flt.reset(seed=0, options={"release_fraction": bad})
    for ok in (0.0, 1.0):
        _, info = flt.reset(seed=0, options={"release_fraction": ok})
        assert info["release_fraction"] == pytest.approx(ok)


def test_options_may_be_any_mapping(flt):
    _, info = flt.reset(seed=0, options=types.MappingProxyType({"target": "top"}))
    assert info["target_name"] == "top"
    with pytest.raises(TypeError, match="reset options must be a dict or None, got tuple"):
        flt.reset(seed=0, options=(("target", "top"),))


def test_a_style_of_another_task_is_allowed(flt):
    _, info = flt.reset(seed=0, options={"style": "slow"})
    assert info["style"] == "slow" == flt.human.plan_.style
    with pytest.raises(ValueError, match=r"unknown style 'sloppy'; expected one of \("):
        flt.reset(seed=0, options={"style": "sloppy"})
    styles = {flt.reset(seed=s)[1]["style"] for s in range(5)}
    assert styles == set(flt.task_spec.styles)


def test_release_fraction_option_only_changes_the_tremor(flt):
    """Documented: the release fraction is drawn just before the tremor."""
    for seed in range(3):
        obs0, info0 = flt.reset(seed=seed)
        p0 = flt.human.plan_
        obs1, info1 = flt.reset(seed=seed, options={"release_fraction": 0.5})
        p1 = flt.human.plan_
        np.testing.assert_array_equal(obs0, obs1)
        assert info1["target_index"] == info0["target_index"] and p1.style == p0.style
        assert (p1.dwell, p1.duration) == (p0.dwell, p0.duration)
        np.testing.assert_array_equal(p1.stop, p0.stop)
        np.testing.assert_array_equal(p1.bump, p0.bump)
        assert not np.array_equal(p1.tremor_amp, p0.tremor_amp)
        assert p1.release_time == pytest.approx(p1.dwell + 0.5 * p1.duration)


@pytest.mark.parametrize("calibration", ["v0", "v1", "v2", "v3"])
def test_release_options_of_every_calibration(calibration):
    env = ICubCollabEnv(task="heights", human_calibration=calibration)
    _, info = env.reset(seed=1, options={"release_fraction": 0.25})
    plan = env.human.plan_
    assert info["release_time"] == pytest.approx(plan.dwell + 0.25 * plan.duration)
    assert info["release_fraction"] == pytest.approx(0.25)
    assert info["movement_end_time"] == pytest.approx(plan.dwell + plan.duration)
    _, info = env.reset(seed=1, options={"release_time": 0.3})
    assert info["release_time"] == 0.3
    _, info = env.reset(seed=1, options={"full_demo": True})
    assert info["release_time"] == math.inf
    lo, hi = env.release_range
    fracs = [env.reset(seed=s)[1]["release_fraction"] for s in range(30)]
    assert lo <= min(fracs) < lo + 0.1 and hi - 0.1 < max(fracs) <= hi


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_start_posture_reaches_the_mean_start_point(task):
    """Starting State: the joint angles that reach the task's mean start point (position first,
    the 2017 orientation second): within 2 mm (docs/env.md: the IK reaches the recorded hand
    positions within 1.5 mm)."""
    env = ICubCollabEnv(task=task)
    env.arm.set_joint_state(env.start_qpos)
    assert np.linalg.norm(env.arm.palm_pos - env.task_spec.start_point) < 0.002


def test_release_range_bounds_are_inclusive_and_checked():
    """``release_range`` must satisfy 0 <= low <= high <= 1; the default fraction is drawn on it."""
    for ok in ((0.0, 0.0), (0.5, 1.0), (1.0, 1.0)):
        env = ICubCollabEnv(task="FLT", release_range=ok)
        _, info = env.reset(seed=0)
        assert ok[0] <= info["release_fraction"] <= ok[1] + 1e-12
    for bad in ((-0.1, 0.5), (0.6, 0.5), (0.5, 1.1)):
        with pytest.raises(ValueError, match=r"release_range must satisfy 0 <= low <= high <= 1"):
            ICubCollabEnv(task="FLT", release_range=bad)
