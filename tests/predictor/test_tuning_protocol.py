"""The tuning protocol: held-out scores by definition, leak-free folds, block rules, errors."""

import numpy as np
import pytest
from synthetic_reaches import reach

import predictor.tuning as tuning
from predictor.recognition import IntentionModel
from predictor.tuning import tune_multi_task, tune_single_task

GOAL = np.array([0.1, 0.0, 0.15])


def _demos(rng, n=8, durations=None, start=2.5):
    """Noisy single-task reaches; the clocks start at ``start`` s (they need not start at 0)."""
    demos, times = [], []
    for i in range(n):
        dur = np.exp(rng.normal(np.log(0.8), 0.2)) if durations is None else durations
        t, y = reach(GOAL * (1 + 0.05 * rng.standard_normal(3)), dur, 0.2, rng=rng)
        demos.append(y)
        times.append(t + start + i)
    return demos, times


def _observed(t, fractions, windows):
    """First-sample counts scored per block: a fraction of the samples or the samples at most
    ``w`` s after the first, at least 2, and left out if fewer than 2 samples remain."""
    n = len(t)
    ks = [int(np.round(f * n)) for f in fractions]
    ks += [int(np.count_nonzero(t - t[0] <= w)) for w in windows]
    return [max(k, 2) for k in ks if n - k >= 2]


def test_scores_are_the_mean_held_out_log_likelihood_per_observed_sample():
    """Each grid point's score is the mean over folds and blocks of log p(y_o | other folds) / k,
    with contiguous folds in the given order; the best is the highest score."""
    demos, times = _demos(np.random.default_rng(3), n=8)
    base = dict(onset_threshold=0.005)
    grid = dict(n_basis=(6,), noise=(1e-6, 1e-4))
    fractions, windows = (0.3, 0.004, 0.6), (0.5, 0.001, 0.25)
    res = tune_single_task(demos, times, base, grid, fractions, windows, n_folds=4)
    expected = []
    for noise in grid["noise"]:
        params = dict(base, n_basis=6, noise=noise)
        per_block = []
        for fold in ([0, 1], [2, 3], [4, 5], [6, 7]):
            train = [i for i in range(8) if i not in fold]
            model = IntentionModel(**params).fit(
                {"task": [demos[i] for i in train]}, {"task": [times[i] for i in train]}
            )
            for i in fold:
                for k in _observed(times[i], fractions, windows):
                    ev = model.recognise(times[i][:k], demos[i][:k]).log_evidence[0]
                    per_block.append(ev / k)
        expected.append(np.mean(per_block))
    assert [p for p, _ in res.scores] == [dict(base, n_basis=6, noise=v) for v in grid["noise"]]
    np.testing.assert_allclose([s for _, s in res.scores], expected, rtol=1e-10)
    assert res.best_params == res.scores[int(np.argmax(expected))][0]


def test_no_model_scores_a_demonstration_it_was_fitted_on(monkeypatch):
    """No leak: every demonstration is scored only by the model fitted on the other folds."""
    demos, times = _demos(np.random.default_rng(4), n=10)
    key = {id(y): i for i, y in enumerate(demos)}
    fitted_on, scored_by = [], []

    class Spy(IntentionModel):
        def fit(self, d, t):
            fitted_on.append(sorted(key[id(y)] for y in d["task"]))
            self._spy = len(fitted_on) - 1
            return super().fit(d, t)

        def recognise(self, t, y, *args, **kwargs):
            first = [i for i, d in enumerate(demos) if np.array_equal(d[: len(y)], y)]
            assert len(first) == 1
            scored_by.append((first[0], self._spy))
            return super().recognise(t, y, *args, **kwargs)

    monkeypatch.setattr(tuning, "IntentionModel", Spy)
    tune_single_task(demos, times, {}, dict(n_basis=(6,), noise=(1e-6,)), n_folds=5)
    # five contiguous folds of two, each fitted on the other eight
    assert fitted_on == [[i for i in range(10) if i // 2 != f] for f in range(5)]
    assert {i for i, _ in scored_by} == set(range(10))
    for i, model in scored_by:
        assert i not in fitted_on[model]


def test_a_block_is_scored_while_two_samples_remain_to_predict():
    """With 101-sample demonstrations, 99 observed samples are scored and 100 are not."""
    demos, times = _demos(np.random.default_rng(5), n=6, durations=0.8)
    assert {len(t) for t in times} == {101}
    grid = dict(n_basis=(6,), noise=(1e-6,))
    res = tune_single_task(demos, times, {}, grid, fractions=(99 / 101,), windows=(), n_folds=3)
    assert np.isfinite(res.scores[0][1])
    with pytest.raises(ValueError, match="no held-out block"):
        tune_single_task(demos, times, {}, grid, fractions=(100 / 101,), windows=(), n_folds=3)
    # a window that covers the whole demonstration leaves nothing to predict either
    with pytest.raises(ValueError, match="no held-out block"):
        tune_single_task(demos, times, {}, grid, fractions=(), windows=(1.0,), n_folds=3)


def test_multi_task_tuning_refuses_an_empty_grid():
    demos, times = _demos(np.random.default_rng(6), n=6)
    other = [y[:, ::-1] for y in demos]
    with pytest.raises(ValueError, match="grid must name"):
        tune_multi_task({"a": demos, "b": other}, {"a": times, "b": times}, {}, {}, n_folds=3)


def test_a_block_longer_than_the_fold_model_accepts_is_left_out():
    """A held-out block lasting longer than its fold model's ``longest_block`` is skipped, as
    ``selection.cross_validate`` does, rather than stopping the tuning with recognise's error;
    the score is the mean over the remaining blocks, and none left is a clear error."""
    rng = np.random.default_rng(8)
    demos, times = _demos(rng, n=6, durations=0.8)
    t_long, y_long = reach(GOAL, 3.0, 0.2, rng=rng)  # 3.2 s against 1.0 s for the others
    demos[0], times[0] = y_long, t_long
    params = dict(n_basis=6, noise=1e-6)
    grid = {"noise": (1e-6,)}
    res = tune_single_task(
        demos, times, {"n_basis": 6}, grid, fractions=(0.5,), windows=(), n_folds=3
    )
    per_block = []
    for fold in ([0, 1], [2, 3], [4, 5]):
        train = [i for i in range(6) if i not in fold]
        model = IntentionModel(**params).fit(
            {"task": [demos[i] for i in train]}, {"task": [times[i] for i in train]}
        )
        for i in fold:
            k = int(round(0.5 * len(times[i])))
            if times[i][k - 1] - times[i][0] > model.longest_block():
                assert i == 0  # only the long one is too long for its fold model
                continue
            per_block.append(model.recognise(times[i][:k], demos[i][:k]).log_evidence[0] / k)
    assert len(per_block) == 5
    np.testing.assert_allclose(res.scores[0][1], np.mean(per_block), rtol=1e-10)
    # the slow reaches all in the first fold, whose model knows only fast ones, and a window
    # that covers every fast reach: nothing is left to score, and the error says why
    slow = [reach(GOAL, 3.0, 0.2, rng=rng) for _ in range(2)]
    fast = [reach(GOAL, 0.8, 0.2, rng=rng) for _ in range(4)]
    with pytest.raises(ValueError, match=r"no held-out block.*\(2 left out for their length\)"):
        tune_single_task(
            [y for _, y in slow + fast],
            [t for t, _ in slow + fast],
            {"n_basis": 6},
            grid,
            fractions=(),
            windows=(2.0,),
            n_folds=3,
        )
