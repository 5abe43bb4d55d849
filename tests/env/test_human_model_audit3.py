"""The scripted person (``icub_collab_env.human``), third audit.

Calibration v3's timing: the planned 5 mm onset and the planned recording length are kept
within the recorded ranges of their class less the documented margins, and no farther inside;
a plan that never gets inside is the last of 64 draws. The v1 duration spread, truncated at
2 std, the v2 path shape drawn around the class's mean with its recorded spread, and the
checks of every number argument.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.special import betainc

from icub_collab_env.human import STYLES_V1, STYLES_V2, ScriptedHuman, path_points
from icub_collab_env.records import DWELL_THRESHOLD, RECORD_TAIL_S
from icub_collab_env.robot import FIXED_QUAT
from icub_collab_env.tasks import TASKS


def v3_plans(seeds):
    """``(target, plan)`` of full v3 demonstrations of every recorded class (``heights`` and
    ``FLT``), the start point drawn as the env draws it."""
    human = ScriptedHuman(calibration="v3")
    for task in ("heights", "FLT"):
        spec = TASKS[task]
        for i, target in enumerate(spec.human_v1):
            for seed in seeds:
                rng = np.random.default_rng(seed)
                z = rng.normal(size=3)
                start = np.array(spec.start_point) + z * np.array(spec.start_std)
                stop = np.array(spec.goals[i])
                args = (rng, start, stop, FIXED_QUAT, FIXED_QUAT, spec.styles)
                yield target, human.plan(*args, full_demo=True, target=target, start_z=z)


def planned_onset(plan, step=0.001):
    """First time (s, on a 1 ms grid) the planned path (the Beta speed profile of v2 and v3)
    is more than 5 mm from the start: the planned end of the initial dwell."""
    t = np.arange(0.0, plan.end_time, step)
    s = betainc(*plan.profile, np.clip((t - plan.dwell) / plan.duration, 0.0, 1.0))
    points = path_points(plan.start, plan.stop, plan.bump, plan.bump2, s)
    return t[np.argmax(np.linalg.norm(points - plan.start, axis=1) > DWELL_THRESHOLD)]


def test_v3_planned_onset_lies_20_ms_inside_the_recorded_dwell_range():
    """docs/env.md, v3: the dwell is redrawn while the planned 5 mm onset lies outside the
    recorded dwell range "less 20 ms at the upper end" (the followed hand crosses 5 mm 10-40 ms
    after the plan): no plan's onset comes later than 20 ms before the recorded maximum, and
    plans do come within 15 ms of that limit (the margin is no wider)."""
    near = 0
    for target, plan in v3_plans(range(400)):
        limit = target.dwell_range_s[1] - 0.020
        onset = planned_onset(plan)
        assert onset <= limit + 0.001, (target.dwell_range_s, plan)  # 1 ms grid
        near += onset > limit - 0.015
    assert near > 20


def test_v3_planned_recording_lies_inside_the_recorded_duration_range_less_10_ms():
    """``V3_DURATION_MARGIN_S``: the planned movement end plus ``records.RECORD_TAIL_S`` and
    one sample (10 ms at 100 Hz), the planned recording length, lies inside the recorded
    duration range less 10 ms at the upper end; plans do come within 10 ms of that limit."""
    near = 0
    for target, plan in v3_plans(range(400)):
        recording = plan.end_time + RECORD_TAIL_S + 0.01
        lo, hi = target.duration_range_s
        assert lo <= recording <= hi - 0.01, (target.duration_range_s, recording)
        near += recording > hi - 0.02
    assert near > 5


class CountingGenerator:
    """The env's generator, recording the draws of the person's dwell (``uniform`` on the
    style's dwell range) and of its path shape (``normal`` of shape (2, 3))."""

    def __init__(self, seed, dwell_range):
        self.rng, self.dwell_range = np.random.default_rng(seed), dwell_range
        self.dwells, self.shapes = [], 0

    def uniform(self, *args, **kwargs):
        out = self.rng.uniform(*args, **kwargs)
        if args == self.dwell_range:
            self.dwells.append(out)
        return out

    def normal(self, loc=0.0, scale=1.0, size=None):
        self.shapes += size == (2, 3)
        return self.rng.normal(loc, scale, size)

    def __getattr__(self, name):
        return getattr(self.rng, name)


def test_v3_keeps_the_last_of_64_draws_when_none_lies_inside_the_recorded_ranges():
    """``V3_MAX_DRAWS``: the v3 person tries 64 path draws and 64 timing draws, and keeps the
    last one, when none lies inside the recorded ranges (as for a ``slow`` person on ``FLT``,
    an allowed style of another task, whose 2 s movements exceed every FLT recording)."""
    spec = TASKS["FLT"]
    human = ScriptedHuman(calibration="v3")
    style = STYLES_V2["slow"]
    for i, recorded in enumerate(spec.human_v1):
        # a path range no path meets (1 m or more) too: 64 path draws, then 64 timing draws
        for target, paths in ((recorded, None), (replace(recorded, path_range_m=(1.0, 1.1)), 64)):
            rng = CountingGenerator(i, style.dwell_s)
            start, stop = np.array(spec.start_point), np.array(spec.goals[i])
            args = (rng, start, stop, FIXED_QUAT, FIXED_QUAT, ("slow",))
            plan = human.plan(*args, full_demo=True, target=target, start_z=np.zeros(3))
            assert len(rng.dwells) == 64
            assert paths is None or rng.shapes == paths
            assert plan.dwell == rng.dwells[-1] + target.dwell_offset_s


def test_v1_durations_spread_log_normally_truncated_at_2_std():
    """Version History, v1: a duration spread per style (its log std) "truncated at 2 std":
    the log of duration / median, in units of the style's log std, fills [-2, 2] and no
    more (a ``steady`` person, whose median does not depend on the distance)."""
    style = STYLES_V1["steady"]
    assert style.distance_exponent == 0.0
    human = ScriptedHuman(calibration="v1")
    spec = TASKS["heights"]
    start, stop = np.array(spec.start_point), np.array(spec.goals[1])
    z = []
    for seed in range(400):
        args = (np.random.default_rng(seed), start, stop, FIXED_QUAT, FIXED_QUAT, ("steady",))
        plan = human.plan(*args, full_demo=True)
        z.append(np.log(plan.duration / style.movement_s) / style.log_std)
    z = np.array(z)
    assert np.all(np.abs(z) <= 2.0 + 1e-12)
    assert np.mean(z <= -2.0 + 1e-9) > 0.01 and np.mean(z >= 2.0 - 1e-9) > 0.01
    assert 0.8 < np.std(z) < 1.0


NUMBERS = (
    "stiffness", "damping", "max_force", "rot_stiffness", "rot_damping", "max_torque",
    "stop_offset_std", "scatter_std", "duration_log_std", "tremor_amplitude", "scatter_scale",
    "max_log_z",
)  # fmt: skip


@pytest.mark.parametrize("name", NUMBERS)
def test_every_number_argument_is_checked_by_name(name):
    """``ScriptedHuman`` Raises: ``ValueError`` for a NaN, infinite or negative number,
    ``TypeError`` for a non-number, the message naming the argument, what was expected and
    what came."""
    for value, error in ((-1.0, ValueError), (float("nan"), ValueError), ("1", TypeError)):
        with pytest.raises(error, match=rf"^{name} must be a finite number >= 0, got "):
            ScriptedHuman(**{name: value})
    ScriptedHuman(**{name: 0.0})


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_v2_path_shape_is_drawn_around_the_class_mean_with_its_recorded_spread(task):
    """``TargetHuman.path_mean`` / ``path_std`` (Version History, v2: two harmonics per axis
    "with their recorded spread"): each episode draws its own shape, the ``sin(pi s)`` and
    ``sin(2 pi s)`` deviations ``bump`` and ``bump2``, with the class's per-axis mean and std."""
    spec = TASKS[task]
    human = ScriptedHuman(calibration="v2")
    for i, target in enumerate(spec.human_v1):
        shapes = []
        for seed in range(300):
            rng = np.random.default_rng(seed)
            args = (rng, np.array(spec.start_point), np.array(spec.goals[i]), FIXED_QUAT)
            plan = human.plan(*args, FIXED_QUAT, spec.styles, target=target, start_z=np.zeros(3))
            shapes.append([plan.bump, plan.bump2])
        mean, std = np.array(target.path_mean), np.array(target.path_std)
        assert np.all(std > 0)
        np.testing.assert_allclose(np.mean(shapes, axis=0), mean, atol=0.25 * std.max())
        np.testing.assert_allclose(np.std(shapes, axis=0), std, rtol=0.2)
