"""Faithfulness to the 2017 recordings (issue 3): reachability, stopping points, human timing."""

import numpy as np
import pytest

import icub_collab_env
from icub_collab_env import faithfulness as F
from icub_collab_env.records import load_class, summarise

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


#: Relative tolerance on the extremes of the v1 path lengths only. The recorded FLT left and top
#: path ranges (3.7 and 3.1 cm) are narrower than their spread suggests (std 1.1 cm); the
#: simulated std matches (0.8-1.4 cm), so a 20-sample block can exceed them by a few mm.
PATH_EXTREME_TOL = 0.05


@pytest.fixture(scope="module")
def v1_comparison(seed_data):
    return F.compare(seed_data, n_per_target=20, seed=0, version="v1")


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_v1_statistics_within_recorded_ranges(v1_comparison, task):
    for cls, res in v1_comparison[task].items():
        rec, sim = res["recorded"], res["simulated"]
        assert sim["n"] == 20
        for key in ("duration_s", "path_length_m", "dwell_s"):
            lo, hi, med = rec[f"{key}_min"], rec[f"{key}_max"], rec[f"{key}_median"]
            tol = PATH_EXTREME_TOL if key == "path_length_m" and task == "FLT" else 0.0
            where = f"{task}/{cls} {key}"
            assert lo * (1 - tol) - 1e-9 <= sim[f"{key}_min"], where
            assert sim[f"{key}_max"] <= hi * (1 + tol) + 1e-9, where
            assert lo <= sim[f"{key}_median"] <= hi, where
            assert abs(sim[f"{key}_median"] - med) <= 0.25 * med, where
        assert abs(sim["end_std_m"] - rec["end_std_m"]) <= 0.003, f"{task}/{cls} end std"
        assert res["stop_error_within_3cm"] >= 0.95
