"""Inner cross-validation picks the configuration that fits the data (issue 4, item 12)."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.promp import NotFittedError
from predictor.selection import SelectedModel, cross_validate


def test_selection_prefers_the_working_configuration():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=6)
    good = dict(n_basis=10, noise=1e-6)
    crippled = dict(n_basis=2, noise=1.0)  # negative control: a model that cannot recognise
    rec_good, _, logp_good = cross_validate(good, demos, times, n_folds=3, with_rmse=False)
    rec_bad, _, logp_bad = cross_validate(crippled, demos, times, n_folds=3, with_rmse=False)
    assert rec_good > rec_bad and logp_good > logp_bad
    sel = SelectedModel([crippled, good], n_folds=3).fit(demos, times)
    assert sel.best_params_ == good
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    assert sel.predict(t[:40], y[:40]).task == "c"
    with pytest.raises(NotFittedError):
        SelectedModel([good]).predict(t, y)
    with pytest.raises(ValueError, match="at least one"):
        SelectedModel([]).fit(demos, times)


def test_resample_span_spreads_points_over_the_span():
    from predictor.selection import resample_span

    t = np.array([2.0, 2.1, 2.5, 3.0])  # uneven sampling
    y = np.c_[t - 2.0, 3.0 * (t - 2.0)]
    out = resample_span(t, y, n=5)
    u = np.linspace(0.0, 1.0, 5)
    np.testing.assert_allclose(out, np.c_[u, 3 * u], atol=1e-12)  # linear: exact
    # one sample (or no span): its value repeated
    np.testing.assert_array_equal(resample_span(t[:1], y[:1], n=3), np.repeat(y[:1], 3, axis=0))


def _slow_outlier_data():
    """Two tasks of 4 demos; one of task a is much slower: held out, its 90 % block is longer
    than any demonstration of the other folds."""
    rng = np.random.default_rng(1)
    demos, times = {"a": [], "b": []}, {"a": [], "b": []}
    for k, s, lengths in (("a", 1, (60, 62, 64, 200)), ("b", -1, (60, 62, 64, 64))):
        for n in lengths:
            t = np.arange(n) * 0.01
            u = t / t[-1]
            demos[k].append(
                np.c_[
                    u * 0.1,
                    s * u * 0.1 * (1 + 0.05 * rng.standard_normal()),
                    0.001 * rng.standard_normal(n),
                ]
            )
            times[k].append(t)
    return demos, times


def test_cross_validate_skips_blocks_longer_than_the_fold_accepts():
    """B9: the slow demo's block is left out (as in inner_posteriors) instead of raising."""
    from predictor.selection import inner_posteriors

    demos, times = _slow_outlier_data()
    params = dict(n_basis=6, noise=1e-4, onset_threshold=None)
    kw = dict(n_folds=4, fractions=(0.9,), windows=())
    rec, rmse, logp = cross_validate(params, demos, times, with_rmse=False, **kw)
    # the same tests as inner_posteriors: the same skip logic
    posts, truth = inner_posteriors([params], demos, times, **kw)
    assert len(truth) == 7  # the slow demo's block left out, not the others
    expected = np.mean(np.log(np.maximum(posts[np.arange(len(truth)), 0, truth], 1e-3)))
    assert logp == pytest.approx(expected, abs=1e-12)
    assert rec == pytest.approx(np.mean(np.argmax(posts[:, 0], axis=1) == truth))
    assert np.isnan(rmse)
    # with the remainder scored too, and through SelectedModel
    rec2, rmse2, logp2 = cross_validate(params, demos, times, with_rmse=True, **kw)
    assert (rec2, logp2) == pytest.approx((rec, logp)) and np.isfinite(rmse2)
    sel = SelectedModel([params], **kw).fit(demos, times)
    assert np.isfinite(sel.scores_[0][3])


def test_no_inner_test_raises_a_clear_error():
    """B10: 2 demonstrations per task leave every inner fold without 2 training demos."""
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=2)
    params = dict(n_basis=6, noise=1e-6)
    match = (
        r"inner cross-validation produced no test: need at least 3 demonstrations per task.*"
        r"got \{'a': 2, 'b': 2, 'c': 2\}"
    )
    with pytest.raises(ValueError, match=match):
        cross_validate(params, demos, times, n_folds=3, with_rmse=False)
    sel = SelectedModel([params, dict(n_basis=8, noise=1e-6)], n_folds=3)
    with pytest.raises(ValueError, match=match):
        sel.fit(demos, times)
    assert not hasattr(sel, "scores_") and not hasattr(sel, "model_")  # nothing half fitted
    # enough demonstrations, but a 5 s window leaves no sample of these reaches to predict
    demos, times = dataset(rng, n=4)
    with pytest.raises(ValueError, match=r"produced no test: expected held-out blocks.*got none"):
        cross_validate(params, demos, times, n_folds=2, fractions=(), windows=(5.0,))
