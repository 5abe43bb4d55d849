"""Logarithmic opinion pool of intention models."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.ensemble import PooledModel
from predictor.recognition import IntentionModel

A = dict(n_basis=8, noise=1e-6)
B = dict(n_basis=8, noise=1e-6, onset_threshold=None, onset_prior=False)


def test_pool_is_the_normalised_geometric_mean():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=4)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    pool = PooledModel([A, B], weights=[0.25, 0.75]).fit(demos, times)
    pa = IntentionModel(**A).fit(demos, times).recognise(t[:35], y[:35]).posterior
    pb = IntentionModel(**B).fit(demos, times).recognise(t[:35], y[:35]).posterior
    ref = pa**0.25 * pb**0.75
    np.testing.assert_allclose(pool.recognise(t[:35], y[:35]).posterior, ref / ref.sum())
    pred = pool.predict(t[:35], y[:35])
    assert pred.task == "a" and pred.mean.shape == (50, 3)
    # one member: the pool is that model
    single = PooledModel([A]).fit(demos, times)
    ma = IntentionModel(**A).fit(demos, times)
    np.testing.assert_allclose(single.predict(t[:35], y[:35]).mean, ma.predict(t[:35], y[:35]).mean)
    with pytest.raises(ValueError, match="weights"):
        PooledModel([A, B], weights=[1.0]).fit(demos, times)


def test_cv_weights_come_from_training_folds():
    rng = np.random.default_rng(1)
    demos, times = dataset(rng, n=6)
    pool = PooledModel([A, B], weights="cv", n_folds=3).fit(demos, times)
    w = pool.pool_weights_
    assert w.sum() == pytest.approx(1.0) and w[0] in pool.weight_grid
    assert np.isfinite(pool.cv_score_)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    assert pool.predict(t[:45], y[:45]).task == "c"
    with pytest.raises(ValueError, match="'cv'"):
        PooledModel([A, B], weights="magic").fit(demos, times)


def test_cv_score_is_set_with_the_fitted_members_only(monkeypatch):
    import predictor.ensemble as ensemble_module

    rng = np.random.default_rng(1)
    demos, times = dataset(rng, n=6)
    # a member whose settings are refused fails in the inner cross-validation already
    bad = PooledModel([A, dict(n_basis=-1)], weights="cv", n_folds=3)
    with pytest.raises(ValueError, match="n_basis must be an integer >= 2, got -1"):
        bad.fit(demos, times)
    assert not hasattr(bad, "cv_score_") and not hasattr(bad, "models_")

    # a member fit that fails after the weights were chosen (on all the demonstrations: the
    # inner folds fit through predictor.selection) leaves the pool unfitted too
    class FailsOnAllDemos(IntentionModel):
        def fit(self, *args, **kwargs):
            if self.onset_threshold is None:  # member B
                raise ValueError("member B failed on all the demonstrations")
            return super().fit(*args, **kwargs)

    monkeypatch.setattr(ensemble_module, "IntentionModel", FailsOnAllDemos)
    late = PooledModel([A, B], weights="cv", n_folds=3)
    with pytest.raises(ValueError, match="member B failed on all the demonstrations"):
        late.fit(demos, times)
    assert not [k for k in vars(late) if k.endswith("_")]  # no cv_score_, models_, weights
    monkeypatch.undo()
    # a refit with fixed weights drops the score of the earlier cv fit
    pool = PooledModel([A, B], weights="cv", n_folds=3).fit(demos, times)
    pool.weights = [0.5, 0.5]
    assert not hasattr(pool.fit(demos, times), "cv_score_")


def test_pooled_mixture_prediction():
    rng = np.random.default_rng(2)
    demos, times = dataset(rng, n=5)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    # one member: the pooled mixture is the model's own mixture over tasks
    single = PooledModel([A]).fit(demos, times).predict_mixture(t[:30], y[:30])
    ref = IntentionModel(**A).fit(demos, times).predict_mixture(t[:30], y[:30])
    assert single.task == "mixture"
    np.testing.assert_allclose(single.mean, ref.mean, atol=1e-12)
    np.testing.assert_allclose(single.cov, ref.cov, atol=1e-12)
    np.testing.assert_allclose(single.goal_mean, ref.goal_mean, atol=1e-12)
    np.testing.assert_allclose(single.end_time, ref.end_time)
    # two members: the posterior-weighted mean of the per-task pooled predictions
    pool = PooledModel([A, B]).fit(demos, times)
    mix = pool.predict_mixture(t[:30], y[:30])
    per_task = [pool.predict(t[:30], y[:30], task=k) for k in pool.tasks_]
    w = mix.recognition.posterior
    np.testing.assert_allclose(mix.mean, np.einsum("k,ktd->td", w, [p.mean for p in per_task]))
    np.testing.assert_allclose(w, pool.recognise(t[:30], y[:30]).posterior)


def test_cv_weights_without_inner_test_raise_a_clear_error():
    """B10: with 2 demonstrations per task no inner fold can be scored."""
    demos, times = dataset(np.random.default_rng(3), n=2)
    pool = PooledModel([A, B], weights="cv", n_folds=3)
    with pytest.raises(
        ValueError,
        match=r"inner cross-validation produced no test: need at least 3 demonstrations per "
        r"task.*got \{'a': 2, 'b': 2, 'c': 2\}",
    ):
        pool.fit(demos, times)
    assert not [k for k in vars(pool) if k.endswith("_")]  # nothing half fitted
    # fixed weights need no inner test
    assert PooledModel([A, B]).fit(demos, times).pool_weights_.tolist() == [0.5, 0.5]
