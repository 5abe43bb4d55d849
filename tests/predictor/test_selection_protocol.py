"""The inner cross-validation's protocol: observed counts, resampling, skips, default folds."""

import numpy as np
import pytest
from synthetic_reaches import dataset

from predictor.recognition import IntentionModel
from predictor.selection import cross_validate, inner_posteriors, observed_counts, resample_span


def test_observed_counts_of_fractions_and_windows():
    t = 3.0 + 0.01 * np.arange(10)  # 10 samples; the clock need not start at 0
    # fractions of the samples, at least 2; a count that leaves < 2 samples to predict is dropped
    assert observed_counts(t, [0.05, 0.3, 0.8, 0.9, 1.0], []) == [2, 3, 8]
    # windows from the first sample: the samples at most w s after it
    assert observed_counts(t, [], [0.035, 0.075, 0.085]) == [4, 8]


def test_resample_span_with_two_samples_or_no_span():
    y = np.array([[0.0, 1.0], [1.0, 3.0]])
    out = resample_span(np.array([5.0, 6.0]), y, n=3)
    np.testing.assert_allclose(out, [[0.0, 1.0], [0.5, 2.0], [1.0, 3.0]])
    # samples without a span (a prediction that ends now): the last value repeated
    y3 = np.array([[0.0, 1.0], [1.0, 3.0], [2.0, 5.0]])
    np.testing.assert_array_equal(resample_span(np.full(3, 2.0), y3, n=4), np.repeat(y3[-1:], 4, 0))


def test_a_block_longer_than_any_candidate_accepts_is_left_out_for_all(monkeypatch):
    """Two candidates, one of which accepts shorter blocks: the tests are that one's.

    Every fitted model now accepts its fold's longest recording (an arrival model's
    ``longest_block`` used to leave out the wait at the goal, which this test relied on), so
    the candidate that accepts less is a stand-in: the arrival model, 0.3 s shorter.
    """
    real = IntentionModel.longest_block
    monkeypatch.setattr(
        IntentionModel,
        "longest_block",
        lambda self: real(self) - (0.3 if self.arrival_threshold else 0.0),
    )
    demos, times = dataset(np.random.default_rng(0), n=4)
    whole = dict(n_basis=6, noise=1e-6)
    arrival = dict(n_basis=6, noise=1e-6, arrival_threshold=0.01)  # shorter longest_block
    kw = dict(n_folds=2, fractions=(0.95,), windows=())
    alone, truth_alone = inner_posteriors([arrival], demos, times, **kw)
    both, truth_both = inner_posteriors([whole, arrival], demos, times, **kw)
    _, truth_whole = inner_posteriors([whole], demos, times, **kw)
    assert 0 < len(truth_alone) < len(truth_whole)
    np.testing.assert_array_equal(truth_both, truth_alone)
    np.testing.assert_allclose(both[:, 1], alone[:, 0], atol=1e-12)


def test_the_default_folds_are_those_of_a_generator_seeded_with_0():
    demos, times = dataset(np.random.default_rng(2), n=4)
    params = dict(n_basis=6, noise=1e-6)
    kw = dict(n_folds=2, with_rmse=False)
    default = cross_validate(params, demos, times, **kw)
    seeded = cross_validate(params, demos, times, rng=np.random.default_rng(0), **kw)
    assert (seeded[0], seeded[2]) == (default[0], default[2])
    assert np.isnan(default[1])  # recognition only: no remainder scored
    posts, truth = inner_posteriors([params], demos, times, n_folds=2)
    again, truth_again = inner_posteriors(
        [params], demos, times, n_folds=2, rng=np.random.default_rng(0)
    )
    np.testing.assert_array_equal(truth, truth_again)
    np.testing.assert_allclose(posts, again)
    # the log score is the floored mean log posterior of the true task over those tests
    expected = np.mean(np.log(np.maximum(posts[np.arange(len(truth)), 0, truth], 1e-3)))
    assert default[2] == pytest.approx(expected)


def _four_dim(demos, rng):
    """The reaches with a 4th dimension (e.g. a force) that the remainder RMSE leaves out."""
    return {
        k: [np.c_[y, 0.3 + 0.01 * rng.standard_normal(len(y))] for y in v] for k, v in demos.items()
    }


def test_remainder_rmse_is_the_mean_over_tests_of_the_resampled_3d_rmse():
    """The documented protocol: folds per task (round robin after a default_rng(0) shuffle),
    each held-out block predicted by the model of the other folds; RMSE on the first 3 dims of
    the remainder and the prediction, each resampled over its own span."""
    from predictor.recognition import IntentionModel

    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=4)
    demos = _four_dim(demos, rng)
    params = dict(n_basis=6, noise=1e-5)
    n_folds, fractions, windows = 2, (0.3, 0.6), (0.5,)
    rec, rmse, logp = cross_validate(params, demos, times, n_folds, fractions, windows)
    shuffle = np.random.default_rng(0)
    folds = {k: shuffle.permutation(len(v)) % n_folds for k, v in demos.items()}
    hits, errs = [], []
    for f in range(n_folds):
        train = {k: [y for y, g in zip(demos[k], folds[k], strict=True) if g != f] for k in demos}
        ttrain = {k: [t for t, g in zip(times[k], folds[k], strict=True) if g != f] for k in demos}
        model = IntentionModel(**params).fit(train, ttrain)
        for k in demos:
            for y, t, g in zip(demos[k], times[k], folds[k], strict=True):
                if g != f:
                    continue
                for n in observed_counts(t, fractions, windows):
                    pred = model.predict(t[:n], y[:n])
                    truth = resample_span(t[n - 1 :], y[n - 1 :, :3])
                    guess = resample_span(pred.times, pred.mean[:, :3])
                    errs.append(np.sqrt(np.mean(np.sum((guess - truth) ** 2, axis=1))))
                    hits.append(pred.task == k)
    assert len(errs) == 12 * 3  # every demonstration is held out once, 3 blocks each
    assert rmse == pytest.approx(np.mean(errs), rel=1e-12)
    assert rec == pytest.approx(np.mean(hits))


def test_selected_model_scores_log_score_minus_weighted_rmse():
    from predictor.selection import SelectedModel

    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=4)
    cands = [dict(n_basis=6, noise=1e-5), dict(n_basis=3, noise=1e-3)]
    sel = SelectedModel(cands, n_folds=2, rmse_weight=0.5).fit(demos, times)
    for c, (rec, rmse, logp, score) in zip(cands, sel.scores_, strict=True):
        ref = cross_validate(c, demos, times, 2, (0.3,), (0.5,), with_rmse=True)
        assert (rec, rmse, logp) == pytest.approx(ref)
        assert np.isfinite(rmse) and score == pytest.approx(logp - 0.5 * rmse)
    best = int(np.argmax([s[3] for s in sel.scores_]))
    assert sel.best_params_ == cands[best]
    # rmse_weight 0 (the default): recognition only, no remainder predicted
    plain = SelectedModel(cands, n_folds=2).fit(demos, times)
    for (_, rmse, logp, score), (_, _, logp_w, _) in zip(plain.scores_, sel.scores_, strict=True):
        assert np.isnan(rmse) and score == logp == pytest.approx(logp_w)
