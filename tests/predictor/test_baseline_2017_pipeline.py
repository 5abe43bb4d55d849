"""Baseline2017 follows the 2017 pipeline of its module docstring step by step.

The duration of each task is the training duration whose start-aligned mean trajectory has
the least squared distance to the observed block; the task is the one whose start-aligned
mean (at its duration) has the least mean absolute distance; the prediction conditions that
task's ProMP on the block with the 2017 noise and runs to the end of the chosen duration.
"""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.baseline import Baseline2017


@pytest.fixture(scope="module")
def fitted():
    demos, times = dataset(np.random.default_rng(0), n=5)
    return Baseline2017().fit(demos, times)


def aligned_mean(pm, tt, y, dur):
    mean = pm.mean_trajectory(np.clip(tt / dur, 0.0, 1.0))
    return mean - mean[0] + y[0]


def block(goal, duration, n, rng_seed, t0=0.0):
    t, y = reach(GOALS[goal], duration, onset=0.2, rng=np.random.default_rng(rng_seed))
    return t[:n] + t0, y[:n]


@pytest.mark.parametrize(("goal", "duration", "n"), [("b", 0.9, 45), ("a", 0.7, 60)])
def test_duration_and_task_are_the_least_distance_choices(fitted, goal, duration, n):
    t, y = block(goal, duration, n, rng_seed=3, t0=1.5)
    tt = t - t[0]
    rec = fitted.predict(t, y, n_points=20).recognition
    dists = []
    for task in fitted.tasks_:
        pm = fitted.promps_[task]
        cands = np.unique(pm.durations_)
        sq = [((aligned_mean(pm, tt, y, d) - y) ** 2).sum() for d in cands]
        best = cands[int(np.argmin(sq))]
        assert rec.durations[task].duration == pytest.approx(best)
        dists.append(np.abs(aligned_mean(pm, tt, y, best) - y).mean())
    np.testing.assert_allclose(rec.log_evidence, -np.array(dists), rtol=1e-12)
    k = int(np.argmin(dists))
    assert rec.map_task == fitted.tasks_[k] == goal
    np.testing.assert_array_equal(rec.posterior, np.eye(len(fitted.tasks_))[k])


def test_the_choice_does_not_depend_on_where_the_block_starts(fitted):
    """Start points are aligned: a block moved by 5 cm gets the same task and durations."""
    t, y = block("c", 0.8, 50, rng_seed=4)
    a = fitted.predict(t, y).recognition
    b = fitted.predict(t, y + [0.05, -0.05, 0.02]).recognition
    assert a.map_task == b.map_task == "c"
    for task in fitted.tasks_:
        assert a.durations[task].duration == b.durations[task].duration
    np.testing.assert_allclose(a.log_evidence, b.log_evidence, atol=1e-12)


def test_prediction_conditions_the_chosen_task_and_runs_to_its_duration(fitted):
    t0 = 2.0
    t, y = block("b", 0.9, 45, rng_seed=5, t0=t0)
    tt = t - t[0]
    pred = fitted.predict(t, y, n_points=30)
    pm = fitted.promps_[pred.task]
    dur = pred.recognition.durations[pred.task].duration
    assert dur > tt[-1]
    post = pm.condition(np.clip(tt / dur, 0.0, 1.0), y, noise=1e-5)
    times = np.linspace(tt[-1], dur, 30)
    np.testing.assert_allclose(pred.times, times + t0, atol=1e-12)
    np.testing.assert_allclose(pred.mean, post.mean_trajectory(times / dur), atol=1e-12)
    np.testing.assert_allclose(pred.cov, post.cov_trajectory(times / dur), atol=1e-15)
    assert pred.end_time == pytest.approx(t0 + dur) and pred.onset == pytest.approx(t0)
    np.testing.assert_allclose(pred.goal_mean, post.mean_trajectory([1.0])[0], atol=1e-12)
    np.testing.assert_allclose(pred.goal_cov, post.cov_trajectory([1.0])[0], atol=1e-15)
    # no onset detection in 2017; the candidates are the task's training durations
    est = pred.recognition.durations[pred.task]
    assert est.onset == 0.0 and est.method == "2017"
    np.testing.assert_array_equal(est.grid, np.unique(pm.durations_))
    # the conditioned mean passes near the observations (noise 1e-5)
    np.testing.assert_allclose(pred.mean[0], y[-1], atol=5e-3)


def test_a_block_longer_than_every_duration_predicts_the_end_point_now(fitted):
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=np.random.default_rng(6))
    slow = np.r_[t, t[-1] + 0.01 * np.arange(1, 101)]  # 1 s more, at rest
    ys = np.r_[y, np.repeat(y[-1:], 100, axis=0)]
    pred = fitted.predict(slow, ys, n_points=5)
    assert pred.task == "a"
    # the chosen duration is shorter than the block: the prediction is the end point, now
    assert pred.recognition.durations["a"].duration < slow[-1] - slow[0]
    np.testing.assert_allclose(pred.times, slow[-1], atol=1e-12)
    assert pred.end_time == pytest.approx(slow[-1])


def test_fit_uses_the_2017_basis_and_noise():
    demos, times = dataset(np.random.default_rng(1), n=3)
    base = Baseline2017().fit(demos, times)
    assert base.tasks_ == ("a", "b", "c") and base.n_dims_ == 3
    for pm in base.promps_.values():
        assert pm.n_basis == 5 and pm.layout == "2017" and pm.n_demos_ == 3
        np.testing.assert_allclose(pm.noise_, 1e-5)
    # a sampling period instead of time stamps: the same model
    by_dt = Baseline2017().fit(demos, dt=0.01)
    t, y = block("b", 0.9, 45, rng_seed=7)
    a, b = base.predict(t, y), by_dt.predict(t, y)
    assert a.task == b.task
    np.testing.assert_allclose(a.mean, b.mean, atol=1e-12)
