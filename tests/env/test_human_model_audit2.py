"""The scripted person (``icub_collab_env.human``), second audit.

The path helpers as their docstrings define them, a person without a plan, the desired
velocity as the rate of the desired point, and the tremor as a sinusoid of its planned
amplitude, frequency and phase.
"""

import re

import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.human import ScriptedHuman, path_points, planned_path_length
from icub_collab_env.robot import FIXED_QUAT
from icub_collab_env.tasks import TASKS

START = np.array([-0.26, -0.10, 0.05])
STOP = np.array([-0.30, -0.02, 0.25])
BUMP = np.array([0.004, 0.011, 0.016])  # not perpendicular to the chord (v2 shapes are not)
BUMP2 = np.array([-0.001, -0.004, -0.002])


def test_path_points_of_a_phase_grid_are_the_points_of_each_phase():
    """``path_points``: the straight start-stop line plus ``sin(pi s) bump`` (and
    ``sin(2 pi s) bump2``), for one phase or an array of them (shape (n, 3))."""
    s = np.linspace(0.0, 1.0, 11)
    for bump2 in (None, BUMP2):
        grid = path_points(START, STOP, BUMP, bump2, s)
        assert grid.shape == (11, 3)
        for i, si in enumerate(s):
            expected = START + si * (STOP - START) + np.sin(np.pi * si) * BUMP
            if bump2 is not None:
                expected = expected + np.sin(2 * np.pi * si) * bump2
            np.testing.assert_allclose(grid[i], expected, atol=1e-15)
            np.testing.assert_allclose(path_points(START, STOP, BUMP, bump2, si), expected)
        np.testing.assert_allclose(grid[0], START, atol=1e-15)
        np.testing.assert_allclose(grid[-1], STOP, atol=1e-15)


def test_planned_path_length_is_the_chord_for_a_straight_path_and_longer_with_a_bump():
    """``planned_path_length``: the length of ``path_points`` on a 201-point phase grid."""
    chord = float(np.linalg.norm(STOP - START))
    zero = np.zeros(3)
    assert np.isclose(planned_path_length(START, STOP, zero, None), chord, rtol=1e-12)
    # a half-sine bump h perpendicular to a chord c: about c (1 + (pi h / c)^2 / 4)
    side = np.cross(STOP - START, [1.0, 0.0, 0.0])
    h = 0.02 * side / np.linalg.norm(side)
    expected = chord * (1 + (np.pi * 0.02 / chord) ** 2 / 4)
    assert np.isclose(planned_path_length(START, STOP, h, None), expected, rtol=2e-3)
    # in general: the length of the polyline through the path's points on 201 phases
    points = path_points(START, STOP, BUMP, BUMP2, np.linspace(0.0, 1.0, 201))
    polyline = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
    assert np.isclose(planned_path_length(START, STOP, BUMP, BUMP2), polyline, rtol=1e-12)


def test_a_person_without_a_plan_holds_nothing():
    """Before its first ``plan`` the person has no plan (``plan_`` None): it does not hold the
    hand and applies no wrench."""
    human = ScriptedHuman()
    assert human.plan_ is None
    assert not human.holding(0.0)
    force, torque = human.wrench(0.0, START, np.zeros(3), FIXED_QUAT, np.zeros(3))
    np.testing.assert_array_equal(np.concatenate([force, torque]), np.zeros(6))


@pytest.mark.parametrize("calibration", ["v0", "v1", "v2", "v3"])
def test_desired_velocity_is_the_rate_of_change_of_the_desired_point(calibration):
    """The spring-damper pulls toward the desired point and damps toward its velocity:
    ``desired`` returns that point and its time derivative, the tremor included (8-12 Hz,
    up to 0.5 mm: up to 4 cm/s)."""
    spec = TASKS["heights"]
    human = ScriptedHuman(calibration=calibration, tremor_amplitude=0.0005)
    v1 = calibration != "v0"
    plan = human.plan(
        np.random.default_rng(5),
        start=np.array(spec.start_point),
        nominal_stop=np.array(spec.goals[0]),
        quat_start=FIXED_QUAT,
        quat_goal=np.array(spec.goal_quats[0]),
        styles=spec.styles,
        full_demo=True,
        target=spec.human_v1[0] if v1 else None,
        start_z=np.zeros(3) if v1 else None,
    )
    assert plan.tremor_amp.max() > 0.0002
    h = 1e-6
    # in the dwell, along the movement and after it (not at its two ends, where the phase has a
    # kink in its higher derivatives only)
    times = np.concatenate(
        [
            np.linspace(0.01, plan.dwell - 0.01, 3),
            plan.dwell + plan.duration * np.linspace(0.05, 0.95, 9),
            [plan.end_time + 0.1],
        ]
    )
    for t in times:
        _, vel, _ = human.desired(t)
        rate = (human.desired(t + h)[0] - human.desired(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(vel, rate, atol=2e-6, err_msg=f"t = {t}")


def test_tremor_is_a_sinusoid_of_the_planned_amplitude_frequency_and_phase():
    """Human Force: an 8-12 Hz tremor of at most 0.5 mm per axis on the desired point: the
    desired point minus the one of the same plan without tremor is
    ``tremor_amp sin(2 pi tremor_freq t + tremor_phase)`` per axis."""
    spec = TASKS["heights"]
    human, quiet = ScriptedHuman(), ScriptedHuman()
    args = (START, np.array(spec.goals[1]), FIXED_QUAT, FIXED_QUAT, ("steady",))
    plan = human.plan(np.random.default_rng(2), *args, full_demo=True)
    quiet.plan(np.random.default_rng(2), *args, full_demo=True)
    quiet.plan_.tremor_amp = np.zeros(3)
    assert np.all(plan.tremor_amp > 1e-4)
    for t in np.linspace(0.0, plan.end_time + 0.2, 57):
        tremor = plan.tremor_amp * np.sin(2 * np.pi * plan.tremor_freq * t + plan.tremor_phase)
        np.testing.assert_allclose(human.desired(t)[0] - quiet.desired(t)[0], tremor, atol=1e-15)


def v3_path_margins():
    """Version History, v3: the recorded path range "less 3 / 6 mm at the lower / upper end"."""
    doc = ICubCollabEnv.__doc__.split("## Version History")[1]
    lo, hi = re.search(r"less (\d+) / (\d+) mm\s+at the lower / upper end", doc).groups()
    return float(lo) / 1000, float(hi) / 1000


def test_v3_planned_path_lies_inside_the_recorded_range_less_the_documented_margins():
    """v3 keeps the planned path length of every class within the recorded range less 3 mm at
    the lower and 6 mm at the upper end, and no farther inside: plans come within 3 mm of both
    limits."""
    lower, upper = v3_path_margins()
    human = ScriptedHuman(calibration="v3")
    near_low = near_high = 0
    for task in ("heights", "FLT"):
        spec = TASKS[task]
        for i, target in enumerate(spec.human_v1):
            lo, hi = target.path_range_m
            for seed in range(120):
                rng = np.random.default_rng(seed)
                z = rng.normal(size=3)
                start = np.array(spec.start_point) + z * np.array(spec.start_std)
                stop = np.array(spec.goals[i])
                plan = human.plan(
                    rng, start, stop, FIXED_QUAT, FIXED_QUAT, spec.styles, target=target, start_z=z
                )
                length = planned_path_length(plan.start, plan.stop, plan.bump, plan.bump2)
                assert lo + lower <= length <= hi - upper, (task, i, seed)
                near_low += length < lo + lower + 0.003
                near_high += length > hi - upper - 0.003
    assert near_low > 10 and near_high > 10
