"""PooledModel: the members' predictions of the chosen task mixed with w_m p_m(task | y)."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.ensemble import PooledModel
from predictor.recognition import IntentionModel

A = dict(n_basis=8, noise=1e-6)
B = dict(n_basis=8, noise=1e-6, onset_threshold=None, onset_prior=False)
C = dict(n_basis=6, noise=1e-5)


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(4)
    demos, times = dataset(rng, n=4)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    return demos, times, t[:30], y[:30]


def test_prediction_is_the_moment_matched_mixture_of_the_members(data):
    demos, times, t, y = data
    weights = np.array([0.3, 0.7])
    pool = PooledModel([A, B], weights=list(weights)).fit(demos, times)
    members = [IntentionModel(**p).fit(demos, times) for p in (A, B)]
    for task in pool.tasks_:  # the MAP task and the others, forced
        pred = pool.predict(t, y, task=task, n_points=40)
        k = pool.tasks_.index(task)
        preds = [m.predict(t, y, task=task, n_points=40) for m in members]
        post = np.array([m.recognise(t, y).posterior[k] for m in members])
        a = weights * post / (weights * post).sum()
        assert pred.task == task
        means = np.array([p.mean for p in preds])
        mean = np.einsum("m,mtd->td", a, means)
        np.testing.assert_allclose(pred.mean, mean, atol=1e-10)
        # the covariance adds the spread of the members' means (moment matching)
        spread = np.einsum("m,mti,mtj->tij", a, means - mean, means - mean)
        cov = np.einsum("m,mtij->tij", a, np.array([p.cov for p in preds])) + spread
        np.testing.assert_allclose(pred.cov, cov, atol=1e-12)
        assert pred.end_time == pytest.approx(a @ [p.end_time for p in preds])
        assert pred.onset == pytest.approx(a @ [p.onset for p in preds])
        np.testing.assert_allclose(pred.goal_mean, a @ np.array([p.goal_mean for p in preds]))
        np.testing.assert_allclose(
            pred.times, np.linspace(preds[0].times[0], pred.end_time, 40), atol=1e-12
        )


def test_pool_weights_are_normalised_and_the_durations_come_from_the_heaviest(data):
    demos, times, t, y = data
    pool = PooledModel([A, B], weights=[1.0, 3.0]).fit(demos, times)
    np.testing.assert_allclose(pool.pool_weights_, [0.25, 0.75])
    rec = pool.recognise(t, y)
    ref = IntentionModel(**B).fit(demos, times).recognise(t, y)
    for task in pool.tasks_:
        assert rec.durations[task].duration == pytest.approx(ref.durations[task].duration)
    # the pooled log evidence is the weighted sum of the members' log posteriors
    pa = IntentionModel(**A).fit(demos, times).recognise(t, y).posterior
    np.testing.assert_allclose(
        rec.log_evidence, 0.25 * np.log(pa) + 0.75 * np.log(ref.posterior), rtol=1e-10
    )


def test_cv_weights_with_three_members_maximise_the_held_out_log_score():
    """Three members: every grid vector (normalised) is scored; the best one is kept."""
    from itertools import product

    from predictor.selection import inner_posteriors

    rng = np.random.default_rng(1)
    demos, times = dataset(rng, n=6)
    grid = (0.0, 0.5, 1.0)
    pool = PooledModel([A, B, C], weights="cv", n_folds=3, weight_grid=grid).fit(demos, times)
    posts, truth = inner_posteriors([A, B, C], demos, times, 3)
    logp = np.log(np.maximum(posts, 1e-300))

    def score(w):
        pooled = np.einsum("m,nmk->nk", w, logp)
        lp = pooled - np.log(np.exp(pooled).sum(axis=1, keepdims=True))
        return np.mean(np.maximum(lp[np.arange(len(truth)), truth], np.log(1e-3)))

    cands = [np.array(c) / sum(c) for c in product(grid, repeat=3) if sum(c) > 0]
    scores = [score(c) for c in cands]
    assert pool.cv_score_ == pytest.approx(max(scores))
    assert pool.pool_weights_.sum() == pytest.approx(1.0)
    assert score(pool.pool_weights_) == pytest.approx(max(scores))


def test_cv_weights_of_two_members_are_w_and_one_minus_w():
    from predictor.selection import inner_posteriors

    rng = np.random.default_rng(1)
    demos, times = dataset(rng, n=6)
    grid = (0.2, 0.6, 0.9)  # no 0 or 1: the chosen pair has two non-zero weights
    pool = PooledModel([A, C], weights="cv", n_folds=3, weight_grid=grid).fit(demos, times)
    posts, truth = inner_posteriors([A, C], demos, times, 3)
    logp = np.log(np.maximum(posts, 1e-300))

    def score(w):
        pooled = np.einsum("m,nmk->nk", w, logp)
        lp = pooled - np.log(np.exp(pooled).sum(axis=1, keepdims=True))
        return np.mean(np.maximum(lp[np.arange(len(truth)), truth], np.log(1e-3)))

    scores = {g: score(np.array([g, 1.0 - g])) for g in grid}
    g = max(scores, key=scores.get)
    np.testing.assert_allclose(pool.pool_weights_, [g, 1.0 - g])
    assert pool.cv_score_ == pytest.approx(scores[g])
    # a sampling period instead of time stamps: the same folds, the same weights
    by_dt = PooledModel([A, C], weights="cv", n_folds=3, weight_grid=grid).fit(demos, dt=0.01)
    np.testing.assert_allclose(by_dt.pool_weights_, pool.pool_weights_)
    assert by_dt.cv_score_ == pytest.approx(pool.cv_score_)


def test_a_task_every_member_rules_out_is_predicted_with_the_pool_weights(data):
    demos, times, _, _ = data
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=np.random.default_rng(4))
    t, y = t[:60], y[:60]  # far enough for both members to give 'a' a posterior of 0
    pool = PooledModel([A, B], weights=[0.3, 0.7]).fit(demos, times)
    k = pool.tasks_.index("a")
    assert all(m.recognise(t, y).posterior[k] == 0.0 for m in pool.models_)
    pred = pool.predict(t, y, task="a")
    means = [m.predict(t, y, task="a").mean for m in pool.models_]
    np.testing.assert_allclose(pred.mean, 0.3 * means[0] + 0.7 * means[1], atol=1e-10)
    mix = pool.predict_mixture(t, y)
    assert np.isfinite(mix.mean).all() and np.isfinite(mix.cov).all()


def test_the_default_task_is_the_pooled_map_task_even_when_members_disagree(data):
    demos, times, _, _ = data
    pool = PooledModel([A, B]).fit(demos, times)
    disagreements = 0
    for seed, goal in ((100, "a"), (107, "b"), (110, "b")):
        rng = np.random.default_rng(seed)
        dur, onset = np.exp(rng.normal(np.log(0.8), 0.2)), 0.2 * (1 + 0.2 * rng.standard_normal())
        t, y = reach(GOALS[goal], dur, onset=onset, rng=rng)
        t, y = t[:15], y[:15]
        maps = {m.recognise(t, y).map_task for m in pool.models_}
        task = pool.recognise(t, y).map_task
        disagreements += len(maps) > 1
        pred, forced = pool.predict(t, y), pool.predict(t, y, task=task)
        assert pred.task == task
        np.testing.assert_allclose(pred.mean, forced.mean, atol=1e-12)
        np.testing.assert_allclose(pred.cov, forced.cov, atol=1e-15)
        assert pred.end_time == pytest.approx(forced.end_time)
    assert disagreements >= 2  # the members' own MAP tasks differ from each other
