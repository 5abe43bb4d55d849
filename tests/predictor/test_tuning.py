"""Hyperparameters chosen on a separate single-task dataset (issue 4, no leakage)."""

import numpy as np
import pytest
from synthetic_reaches import reach

from predictor.tuning import tune_multi_task, tune_single_task


def _demos(rng, n=12):
    demos, times = [], []
    for _ in range(n):
        t, y = reach(np.array([0.1, 0.0, 0.15]) * (1 + 0.05 * rng.standard_normal(3)),
                     np.exp(rng.normal(np.log(0.8), 0.2)), 0.2, rng=rng)  # fmt: skip
        demos.append(y)
        times.append(t)
    return demos, times


def test_tuning_scores_every_grid_point_and_returns_the_best():
    rng = np.random.default_rng(0)
    demos, times = _demos(rng)
    res = tune_single_task(
        demos, times, dict(onset_threshold=0.005), dict(n_basis=(6, 8), noise=(1e-7, 1e-2)),
        n_folds=3,
    )  # fmt: skip
    assert len(res.scores) == 4
    best = max(res.scores, key=lambda s: s[1])[0]
    assert res.best_params == best
    # noise 1e-2 m^2 (10 cm) is far above the 0.2 mm jitter of the data: likelihood rejects it
    assert res.best_params["noise"] == 1e-7
    assert res.best_params["onset_threshold"] == 0.005


def test_tuning_validates_its_input():
    rng = np.random.default_rng(1)
    demos, times = _demos(rng, n=4)
    with pytest.raises(ValueError, match="at least 6 demonstrations"):
        tune_single_task(demos, times, {}, dict(n_basis=(6,)), n_folds=3)
    demos, times = _demos(rng, n=8)
    with pytest.raises(ValueError, match="grid must name"):
        tune_single_task(demos, times, {}, {}, n_folds=3)


def test_multi_task_tuning_prefers_a_calibrated_noise():
    from synthetic_reaches import dataset

    from predictor.tuning import tune_multi_task

    rng = np.random.default_rng(2)
    demos, times = dataset(rng, n=6)
    res = tune_multi_task(
        demos, times, dict(n_basis=6, onset_threshold=0.005), dict(noise=(1e-5, 1.0)), n_folds=3
    )
    assert [p["noise"] for p, _ in res.scores] == [1e-5, 1.0]
    # a 1 m noise makes every task equally likely (log score log 1/3); 1e-5 separates them
    assert res.best_params["noise"] == 1e-5
    assert res.scores[1][1] == pytest.approx(np.log(1 / 3), abs=0.05)


def test_multi_task_tuning_takes_lists_as_its_signature_says():
    """Nested lists (array-likes) crashed in the cross-validation ('list' - 'float')."""
    rng = np.random.default_rng(2)
    demos, times = {}, {}
    for task, goal in (("a", [0.1, 0.0, 0.15]), ("b", [-0.1, 0.05, 0.1])):
        demos[task], times[task] = [], []
        for _ in range(6):
            t, y = reach(np.array(goal) * (1 + 0.05 * rng.standard_normal(3)),
                         np.exp(rng.normal(np.log(0.8), 0.2)), 0.2, rng=rng)  # fmt: skip
            demos[task].append(y)
            times[task].append(t)
    base, grid = dict(onset_threshold=0.005, n_basis=6), dict(noise=(1e-6, 1e-3))
    arrays = tune_multi_task(demos, times, base, grid, n_folds=3)
    lists = tune_multi_task(
        {k: [y.tolist() for y in v] for k, v in demos.items()},
        {k: [t.tolist() for t in v] for k, v in times.items()},
        base, grid, n_folds=3,
    )  # fmt: skip
    assert lists.scores == arrays.scores and lists.best_params == arrays.best_params
