"""Faithfulness to the 2017 recordings (issue 3): reachability, stopping points, human timing."""

import numpy as np
import pytest

import icub_collab_env
from icub_collab_env import faithfulness as F
from icub_collab_env.records import load_class, path_shape, progress_times, summarise

pytestmark = pytest.mark.seed_data


def test_ik_reaches_recorded_hand_positions(seed_data):
    # Every 120th sample of every heights and FLT demonstration (about 260 positions).
    res = F.ik_reach(seed_data, stride=120)
    assert res["n"] > 200
    assert res["within_1cm"] >= 0.99
    # Position first: the fixed orientation is only secondary, and it gives way at the top.
    assert res["orientation_median_deg"] < 10.0
    high = res["z"] > 0.15
    assert np.median(res["orientation_deg"][high]) > np.median(res["orientation_deg"][~high])


def test_success_radius_covers_recorded_end_points(seed_data):
    cov = F.success_radius_coverage(seed_data, radius=0.03)
    assert cov["all"] >= 0.95
    # Negative control: a 1 cm radius would reject most recorded end points.
    assert F.success_radius_coverage(seed_data, radius=0.01)["all"] < 0.6


def test_full_demos_end_within_3cm_of_stopping_point():
    demos = F.simulate_demos("icub_collab_env/Heights-v0", n_per_target=4, seed=100)
    errs = [np.linalg.norm(d["hand"][-1] - d["stop_point"]) for d in demos]
    assert np.mean(np.array(errs) < 0.03) >= 0.95


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_simulated_statistics_within_recorded_ranges(seed_data, task):
    env_id, classes = F.RECORDED_TASKS[task]
    demos = F.simulate_demos(env_id, n_per_target=6, seed=0)
    rec_all = [t for c in classes for t in load_class(seed_data / task / c)]
    rec = summarise(rec_all)
    sim = summarise([d["hand"] for d in demos])
    for key in ("duration_s", "path_length_m", "dwell_s"):
        # Simulated medians inside the recorded range, with a 20 % tolerance on the edges.
        assert 0.8 * rec[f"{key}_min"] <= sim[f"{key}_median"] <= 1.2 * rec[f"{key}_max"], key
    # End-point scatter per class about 1 cm, as recorded.
    for idx, cls in enumerate(classes):
        ends = np.array([d["hand"][-1] for d in demos if d["target_index"] == idx])
        rec_ends = np.array([t[-1] for t in load_class(seed_data / task / cls)])
        assert np.linalg.norm(ends.mean(0) - rec_ends.mean(0)) < 0.015, cls
    styles = {d["style"] for d in demos}
    assert len(styles) >= (3 if task == "heights" else 1)


@pytest.mark.slow
@pytest.mark.parametrize("env_id", [eid for eid, _, _ in icub_collab_env.ALL_ENV_IDS])
def test_full_demos_end_within_3cm_many_episodes(env_id):
    demos = F.simulate_demos(env_id, n_per_target=40, seed=1000)
    errs = np.array([np.linalg.norm(d["hand"][-1] - d["stop_point"]) for d in demos])
    assert len(errs) >= 80
    assert np.mean(errs < 0.03) >= 0.95


#: Relative tolerance on the extremes of the path lengths only, per version and task. The
#: recorded FLT left and top path ranges (3.7 and 3.1 cm) are narrower than their spread
#: suggests (std 1.1 cm); the simulated std matches (0.8-1.4 cm), so a 20-sample block can
#: exceed them by a few mm. v2 draws the recorded mean path shapes instead of v1's wide random
#: bumps: its heights/bottom minimum is 6.2 cm against 6.9 recorded on this seed block (6.8 on
#: seeds 1000..), its FLT/left maximum 23.4 against 22.2 (docs/env.md).
PATH_EXTREME_TOL = {("v1", "FLT"): 0.05, ("v2", "FLT"): 0.06, ("v2", "heights"): 0.11}

#: Absolute tolerance (s) on the extremes of the initial dwell, per version: the v2 middle-height
#: maximum is 0.45 s against 0.42 recorded on this seed block (0.41 on seeds 1000..).
DWELL_EXTREME_TOL = {"v2": 0.04}

#: v3 redraws the v2 person until the plan lies inside the recorded ranges: no tolerance.
assert not any(version == "v3" for version, _ in PATH_EXTREME_TOL) and "v3" not in DWELL_EXTREME_TOL


@pytest.fixture(scope="module", params=["v1", "v2", "v3"])
def refitted_comparison(request, seed_data):
    version = request.param
    return version, F.compare(seed_data, n_per_target=20, seed=0, version=version)


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_refitted_statistics_within_recorded_ranges(refitted_comparison, task):
    version, comparison = refitted_comparison
    for cls, res in comparison[task].items():
        rec, sim = res["recorded"], res["simulated"]
        assert sim["n"] == 20
        for key in ("duration_s", "path_length_m", "dwell_s"):
            lo, hi, med = rec[f"{key}_min"], rec[f"{key}_max"], rec[f"{key}_median"]
            tol = PATH_EXTREME_TOL.get((version, task), 0.0) if key == "path_length_m" else 0.0
            slack = DWELL_EXTREME_TOL.get(version, 0.0) if key == "dwell_s" else 0.0
            where = f"{version} {task}/{cls} {key}"
            assert lo * (1 - tol) - slack - 1e-9 <= sim[f"{key}_min"], where
            assert sim[f"{key}_max"] <= hi * (1 + tol) + slack + 1e-9, where
            assert lo <= sim[f"{key}_median"] <= hi, where
            assert abs(sim[f"{key}_median"] - med) <= 0.25 * med, where
        assert abs(sim["end_std_m"] - rec["end_std_m"]) <= 0.003, f"{task}/{cls} end std"
        assert res["stop_error_within_3cm"] >= 0.95


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_v3_ranges_are_the_recorded_ones(seed_data, task):
    """The ranges calibration v3 keeps its person in are those of the recorded classes."""
    from icub_collab_env.tasks import TASKS

    _, classes = F.RECORDED_TASKS[task]
    for target, cls in zip(TASKS[task].human_v1, classes, strict=True):
        rec = summarise(load_class(seed_data / task / cls))
        for field, key, digits in (
            ("path_range_m", "path_length_m", 4),
            ("dwell_range_s", "dwell_s", 2),
            ("duration_range_s", "duration_s", 2),
        ):
            lo, hi = getattr(target, field)
            assert (lo, hi) == (round(rec[f"{key}_min"], digits), round(rec[f"{key}_max"], digits))


def _reach(shape=None, dwell=20, n=150):
    """A minimum-jerk straight reach with a given path shape, after a dwell (100 Hz)."""
    shape = np.zeros((2, 3)) if shape is None else shape
    tau = np.linspace(0.0, 1.0, n)
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    chord = np.array([-0.05, 0.0, 0.2])
    hand = s[:, None] * chord + np.sin(np.pi * s)[:, None] * shape[0]
    hand = hand + np.sin(2 * np.pi * s)[:, None] * shape[1]
    return np.concatenate([np.zeros((dwell, 3)), hand])


def test_path_shape_recovers_the_harmonics():
    assert np.abs(path_shape(_reach())).max() < 1e-12
    # a deviation orthogonal to the chord is recovered (the chord-parallel part is progress)
    shape = np.array([[0.008, 0.012, 0.002], [-0.003, 0.004, -0.00075]])
    np.testing.assert_allclose(path_shape(_reach(shape)), shape, atol=2e-4)


def test_progress_times_of_a_minimum_jerk_reach():
    out = progress_times(_reach(dwell=20, n=201))
    # the 5 mm onset comes about 0.3 s into the 2 s minimum-jerk movement (2.4 % of the way),
    # so the movement time is shorter and the half-way point earlier than half of it
    assert 1.6 < out["movement_s"] < 1.8
    assert 0.35 < out["progress_50"] < 0.45
    assert out["progress_10"] < out["progress_50"] < out["progress_90"] < 1.0
    still = progress_times(np.zeros((30, 3)))
    assert still["movement_s"] == 0.0


def _shape_and_timing(trajs):
    shapes = np.array([path_shape(t) for t in trajs])
    p50 = np.median([progress_times(t)["progress_50"] for t in trajs])
    return shapes.mean(axis=0), float(p50)


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_v2_shapes_and_speed_profiles_follow_the_recordings(seed_data, task):
    """v2 reproduces the recorded mean path shape and half-way time per class; v1 does not."""
    ids = {"heights": "icub_collab_env/Heights-v{}", "FLT": "icub_collab_env/FLT-v{}"}[task]
    sims = {v: F.simulate_demos(ids.format(v), n_per_target=12, seed=500) for v in (1, 2)}
    worst, timing = {1: 0.0, 2: 0.0}, {1: [], 2: []}
    for idx, cls in enumerate(F.RECORDED_TASKS[task][1]):
        rec_shape, rec_p50 = _shape_and_timing(load_class(seed_data / task / cls))
        for v, demos in sims.items():
            shape, p50 = _shape_and_timing([d["hand"] for d in demos if d["target_index"] == idx])
            err = float(np.abs(shape[0] - rec_shape[0]).max())
            worst[v] = max(worst[v], err)
            timing[v].append(abs(p50 - rec_p50))
            if v == 2:
                assert err < 0.006, (cls, shape[0], rec_shape[0])
                # one profile per person, fitted on all its classes
                assert abs(p50 - rec_p50) < 0.12, (cls, p50, rec_p50)
    # negative controls: v1's randomly oriented bumps have no mean shape, and its profiles
    # cover half the way earlier than the recorded people
    assert worst[1] > 0.006 > worst[2]
    assert np.mean(timing[2]) < 0.07 and np.mean(timing[2]) < np.mean(timing[1])
