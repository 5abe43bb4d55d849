"""The scripted person of calibration v0 as the env's Human Force section documents it.

The style table (median movement, planned dwell, the tasks drawing each style), the
distance scaling of ``brisk``, the person and episode offsets of the stopping point (0.6 and
0.5 cm per axis), the half-sine bump (2-15 % of the distance, perpendicular to the chord) and
the 8-12 Hz tremor of at most 0.5 mm per axis, checked on the plans the person draws.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.human import STYLES, STYLES_V1, STYLES_V2, ScriptedHuman
from icub_collab_env.robot import FIXED_QUAT
from icub_collab_env.tasks import TASKS

SPEC = TASKS["heights"]
START = np.array(SPEC.start_point)
TOP = np.array(SPEC.goals[2])
V2_FIT = Path(__file__).resolve().parents[2] / "docs" / "results" / "env" / "human_v2_fit.json"


def style_table():
    """Rows of the Human Force style table: name -> (tasks, median text, dwell range)."""
    doc = ICubCollabEnv.__doc__.split("## Human Force")[1].split("##")[0]
    rows = re.findall(r"^\s*\| `(\w+)` \| ([^|]+) \| ([^|]+) \| ([\d.]+)-([\d.]+) \|", doc, re.M)
    return {
        name: ({t.strip() for t in tasks.split(",")}, median.strip(), (float(lo), float(hi)))
        for name, tasks, median, lo, hi in rows
    }


def plans(style, n, human=None, stop=TOP, start=START):
    human = human or ScriptedHuman()
    return [
        human.plan(np.random.default_rng(seed), start, stop, FIXED_QUAT, FIXED_QUAT, (style,))
        for seed in range(n)
    ]


def test_style_table_is_the_v0_style_definitions():
    table = style_table()
    assert sorted(table) == sorted(STYLES)
    for name, (tasks, median, dwell) in table.items():
        style = STYLES[name]
        assert tasks == {t for t, spec in TASKS.items() if name in spec.styles}, name
        assert style.dwell_s == dwell, name
        assert float(median.split()[0]) == style.movement_s, name
        if "distance" in median:
            exponent = float(median.split("^")[1])
            assert (style.distance_exponent, style.reference_m) == (exponent, 0.15)
        else:
            assert style.distance_exponent == 0.0, name


@pytest.mark.parametrize("style", sorted(STYLES))
def test_planned_dwell_is_drawn_uniformly_on_the_documented_range(style):
    lo, hi = style_table()[style][2]
    dwell = np.array([p.dwell for p in plans(style, 150)])
    assert np.all((lo <= dwell) & (dwell <= hi))
    # spread over the whole range, not a narrower one
    assert dwell.min() < lo + 0.05 * (hi - lo) and dwell.max() > hi - 0.05 * (hi - lo)


def test_duration_is_the_style_median_and_brisk_scales_with_the_square_root_of_distance():
    """Without the log-normal factor (``duration_log_std=0``) the duration is the median."""
    human = ScriptedHuman(duration_log_std=0.0)
    for style in ("fast", "steady", "careful"):
        (plan,) = plans(style, 1, human)
        assert plan.duration == pytest.approx(STYLES[style].movement_s, rel=1e-12)
        assert plan.style == style
    for distance, expected in ((0.15, 0.7), (0.6, 1.4), (0.0375, 0.35)):
        stop = START + np.array([0.0, 0.0, distance])
        (plan,) = plans("brisk", 1, human, stop=stop)
        assert plan.duration == pytest.approx(expected, rel=1e-12), distance
    # and clipped to 0.35-3.6 s beyond
    (plan,) = plans("brisk", 1, human, stop=START + np.array([0.0, 0.0, 0.02]))
    assert plan.duration == 0.35


def test_stopping_point_scatters_by_the_person_and_episode_offsets():
    """Per axis, the person's 0.6 cm and the episode's 0.5 cm offsets: 0.78 cm together."""
    stops = np.array([p.stop for p in plans("steady", 400)])
    dev = stops - TOP
    assert np.all(np.abs(dev.mean(axis=0)) < 0.0015)
    np.testing.assert_allclose(dev.std(axis=0), np.hypot(0.006, 0.005), rtol=0.15)
    # each offset counts: without one the spread is the other's
    only_person = plans("steady", 400, ScriptedHuman(scatter_std=0.0))
    dev = np.array([p.stop for p in only_person]) - TOP
    np.testing.assert_allclose(dev.std(axis=0), 0.006, rtol=0.15)
    only_episode = plans("steady", 400, ScriptedHuman(stop_offset_std=0.0))
    dev = np.array([p.stop for p in only_episode]) - TOP
    np.testing.assert_allclose(dev.std(axis=0), 0.005, rtol=0.15)


def test_bump_is_perpendicular_and_2_to_15_percent_of_the_distance():
    fractions = []
    for plan in plans("careful", 200):
        chord = plan.stop - plan.start
        length = np.linalg.norm(chord)
        assert abs(plan.bump @ chord) < 1e-12 * length
        fractions.append(np.linalg.norm(plan.bump) / length)
    fractions = np.array(fractions)
    assert np.all((0.02 <= fractions) & (fractions <= 0.15))
    assert fractions.min() < 0.03 and fractions.max() > 0.14
    # the direction is random: no preferred side
    bumps = np.array([p.bump / np.linalg.norm(p.bump) for p in plans("careful", 200)])
    assert np.all(np.abs(bumps.mean(axis=0)) < 0.2)


def test_tremor_is_8_to_12_hz_and_at_most_half_a_millimetre_per_axis():
    ps = plans("fast", 200)
    amp = np.array([p.tremor_amp for p in ps])
    freq = np.array([p.tremor_freq for p in ps])
    phase = np.array([p.tremor_phase for p in ps])
    assert np.all((0.0 <= amp) & (amp <= 0.0005)) and amp.max() > 0.00048
    assert np.all((8.0 <= freq) & (freq <= 12.0)) and freq.min() < 8.1 and freq.max() > 11.9
    assert np.all((0.0 <= phase) & (phase <= 2 * np.pi)) and np.ptp(phase) > 6.0
    assert ScriptedHuman().tremor_amplitude == 0.0005


def v1_plans(n, target=None, start_z=None, stop=TOP):
    human = ScriptedHuman(calibration="v1")
    kw = {"styles": ("steady",), "target": target, "start_z": start_z}
    return [
        human.plan(np.random.default_rng(seed), START, stop, FIXED_QUAT, FIXED_QUAT, **kw)
        for seed in range(n)
    ]


def test_v1_without_a_target_uses_the_scalar_offsets_and_ignores_start_z():
    """``start_z`` is correlated to the stop through ``target.start_corr``: no target, no
    correlation (and the stop scatters by the scalar offsets, 0.78 cm per axis)."""
    z = np.array([2.0, -2.0, 2.0])
    with_z, without = v1_plans(300, start_z=z), v1_plans(300)
    for a, b in zip(with_z, without, strict=True):
        np.testing.assert_array_equal(a.stop, b.stop)
    dev = np.array([p.stop for p in with_z]) - TOP
    np.testing.assert_allclose(dev.std(axis=0), np.hypot(0.006, 0.005), rtol=0.15)


def test_v1_stopping_point_is_correlated_with_the_start_point_by_start_corr():
    """noise = rho z + sqrt(1 - rho^2) n: mean rho z sigma, std sqrt(1 - rho^2) sigma."""
    target, bottom = SPEC.human_v1[0], np.array(SPEC.goals[0])
    rho, sigma = np.array(target.start_corr), np.array(target.end_std)
    z = np.array([1.5, -1.5, 1.5])
    dev = np.array([p.stop for p in v1_plans(400, target, z, bottom)]) - bottom
    np.testing.assert_allclose(dev.mean(axis=0), rho * z * sigma, atol=0.15 * sigma.max())
    np.testing.assert_allclose(dev.std(axis=0), np.sqrt(1 - rho**2) * sigma, rtol=0.15)
    assert rho.max() > 0.3  # a correlation that shows


def test_v2_styles_are_the_committed_fit_on_the_v1_timing():
    """STYLES_V2: the profiles and median durations of ``docs/results/env/human_v2_fit.json``,
    ``a, b >= 2``, the rest v1's but for ``slow`` (log std 0.17, planned dwell 0.05-0.15 s)."""
    fit = json.loads(V2_FIT.read_text())["styles"]
    assert sorted(fit) == sorted(STYLES_V2) == sorted(STYLES_V1)
    for name, style in STYLES_V2.items():
        assert style.profile == tuple(fit[name]["profile"]), name
        assert style.movement_s == fit[name]["movement_s"], name
        assert min(style.profile) >= 2.0 and style.skew == 1.0
        v1 = STYLES_V1[name]
        assert (style.distance_exponent, style.reference_m) == (v1.distance_exponent, 0.15)
        if name == "slow":
            assert (style.log_std, style.dwell_s) == (0.17, (0.05, 0.15))
            assert (v1.log_std, v1.dwell_s) == (0.18, (0.08, 0.18))
        else:
            assert (style.log_std, style.dwell_s) == (v1.log_std, v1.dwell_s), name
    # v1's phase warps (Version History): 1.4 / 1.8 / 2.5 for steady / careful / slow
    skews = {name: style.skew for name, style in STYLES_V1.items()}
    assert skews == {"fast": 1.0, "steady": 1.4, "careful": 1.8, "slow": 2.5, "brisk": 1.0}
