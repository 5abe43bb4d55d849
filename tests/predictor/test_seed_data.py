"""Checks on the recorded 2017 demonstrations (skipped when ../shared/seed-data is absent).

Regression tests for issue 4: leave-one-out recognition and prediction on real human
reaching movements.
"""

import numpy as np
import pytest

from predictor.baseline import Baseline2017
from predictor.io import load_dataset
from predictor.recognition import IntentionModel

pytestmark = pytest.mark.seed_data

START = dict(n_basis=12, noise=1e-5, onset_threshold=None, onset_prior=False)
ONSET = dict(n_basis=12, noise=1e-5)


def leave_one_out(data, make, n_obs_fn, every=1):
    tasks = list(data)
    hits, errs = [], []
    for task in tasks:
        for i in range(0, len(data[task]), every):
            train = {
                k: [r.position for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks
            }
            times = {
                k: [r.time for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks
            }
            rec = data[task][i]
            n = n_obs_fn(rec)
            pred = make().fit(train, times).predict(rec.time[:n], rec.position[:n])
            hits.append(pred.task == task)
            errs.append(np.linalg.norm(pred.goal_mean[:3] - rec.position[-1]))
    return float(np.mean(hits)), float(np.mean(errs))


def window(seconds):
    return lambda r: int(np.searchsorted(r.time - r.time[0], seconds, side="right"))


def test_flt_window_recognition_beats_2017(seed_data):
    data = load_dataset(seed_data / "FLT")
    rec, goal_err = leave_one_out(data, lambda: IntentionModel(**START), window(0.5), every=4)
    assert rec == 1.0
    assert goal_err < 0.02  # predicted end point within 2 cm on average
    rec30, _ = leave_one_out(
        data, lambda: IntentionModel(**START), lambda r: int(0.3 * len(r.time)), every=4
    )
    base30, _ = leave_one_out(data, Baseline2017, lambda r: int(0.3 * len(r.time)), every=4)
    assert rec30 > base30


def test_heights_full_leave_one_out(seed_data):
    data = load_dataset(seed_data / "heights")
    rec, _ = leave_one_out(data, lambda: IntentionModel(**ONSET), window(0.5))
    assert rec >= 0.75


def test_flt_pool_recognises_at_30_percent(seed_data):
    """Regression check for the project's best method (issue 4): 98.3 % on the full LOO."""
    from predictor.ensemble import PooledModel

    data = load_dataset(seed_data / "FLT")
    members = [ONSET, dict(START, relative_to_start=False)]
    rec, _ = leave_one_out(
        data, lambda: PooledModel(members), lambda r: int(round(0.3 * len(r.time))), every=2
    )
    assert rec >= 0.95


def final_online_decisions(data, cfg, task, indices):
    """Sticky online decision (threshold 0.9) after streaming each held-out recording."""
    from predictor.online import IntentionPredictor

    out = []
    for i in indices:
        train = {k: [r for j, r in enumerate(v) if (k, j) != (task, i)] for k, v in data.items()}
        model = IntentionModel(**cfg).fit(
            {k: [r.position for r in v] for k, v in train.items()},
            times={k: [r.time for r in v] for k, v in train.items()},
        )
        online = IntentionPredictor(model, threshold=0.9)
        for t, y in zip(data[task][i].time, data[task][i].position, strict=True):
            online.update(t, y)
        out.append(online.decision)
    return out


def test_commit_rule_waits_on_the_fast_persons_top_reaches(seed_data):
    """OU noise keeps the online rule from committing to 'middle' on reaches that start alike.

    The first four heights 'top' recordings are one fast person's; white noise at each
    ProMP's residual variance (the negative control) commits to a wrong target on all four.
    """
    data = load_dataset(seed_data / "heights")
    ou = dict(n_basis=12, noise=1e-4, onset_threshold=0.01, noise_time_constant=0.2)
    assert set(final_online_decisions(data, ou, "top", range(4))) <= {"top", "undecided"}
    control = final_online_decisions(data, {"noise": None}, "top", range(4))
    assert all(d not in ("top", "undecided") for d in control)


def test_seed_eval_mixture_keeps_the_recognition(seed_data, tmp_path):
    """``--prediction mixture`` changes the scored continuation, not the recognised task."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "scripts" / "seed_eval.py"
    rows = {}
    for how in ("map", "mixture"):
        out = tmp_path / f"{how}.json"
        subprocess.run(
            [sys.executable, str(script), "--data", str(seed_data / "heights"), "--methods",
             "onset,2017", "--observed", "0.2", "--window-s", "", "--limit", "12",
             "--prediction", how, "--json", str(out)],
            check=True, capture_output=True,
        )  # fmt: skip
        rows[how] = {r["method"]: r for r in json.loads(out.read_text())}
    for method in ("onset", "2017"):
        a, b = rows["map"][method], rows["mixture"][method]
        assert a["n_tests"] == b["n_tests"] == 12
        assert a["recognition_pct"] == b["recognition_pct"]
    # the 2017 baseline keeps its own prediction; the ProMP model's continuation changes
    assert rows["mixture"]["2017"]["prediction"] == "map"
    assert rows["mixture"]["2017"]["rmse_mm"] == rows["map"]["2017"]["rmse_mm"]
    assert rows["mixture"]["onset"]["prediction"] == "mixture"
    assert rows["mixture"]["onset"]["rmse_mm"] != rows["map"]["onset"]["rmse_mm"]
