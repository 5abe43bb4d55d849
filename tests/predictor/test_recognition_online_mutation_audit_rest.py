"""Behaviour that the second pass of a mutation audit of ``predictor/recognition.py`` and
``predictor/online.py`` found untested (the mutants the first pass did not run).

Like ``test_recognition_mutation_audit.py`` and ``test_online_mutation_audit.py``: the tests
state the documented behaviour or the science (limit cases, incremental equals batch, the
refusals with their messages), not the implementation.
"""

import copy
import dataclasses

import numpy as np
import pytest
from synthetic_reaches import GOALS, append_jump, dataset, farther_when_longer, reach

from predictor.online import IntentionPredictor
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(41)
    demos, times = dataset(rng, n=5)
    return IntentionModel(n_basis=6, noise=1e-4, n_durations=16).fit(demos, times)


def with_waits_at_the_goal(rng, n=4, hold=30):
    """Reaches to every goal followed by ``hold`` samples resting at the goal."""
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(n):
            t, y = reach(np.asarray(g), rng.uniform(0.6, 1.0), rng.uniform(0.1, 0.3), rng=rng)
            rest = np.repeat(y[-1:], hold, axis=0)
            demos[k].append(np.vstack([y, rest + 2e-4 * rng.standard_normal(rest.shape)]))
            times[k].append(np.arange(len(demos[k][-1])) * 0.01)
    return demos, times


def test_online_states_are_immutable(model):
    """OnlineState is a frozen record, like Recognition and Prediction."""
    rng = np.random.default_rng(1)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    state = IntentionPredictor(model).update(t[0], y[0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        state.decision = "a"  # type: ignore[misc]


def test_duration_of_span_inverts_the_end_dwell(model):
    """``duration_of_span`` is the inverse of ``T + end_dwell(task, T)``: the identity without
    ``arrival_threshold`` (no rest is added), T back from its span with it."""
    for task in (*model.tasks_, None):
        assert model.duration_of_span(task, 0.9) == 0.9
        assert model.end_dwell(task or "a", 0.9) == 0.0
    rng = np.random.default_rng(2)
    demos, times = with_waits_at_the_goal(rng)
    arrival = IntentionModel(n_basis=6, noise=1e-4, arrival_threshold=0.005).fit(demos, times)
    for task in arrival.tasks_:
        assert arrival.end_dwell(task, 0.7) > 0.05
        span = 0.7 + arrival.end_dwell(task, 0.7)
        assert arrival.duration_of_span(task, span) == pytest.approx(0.7, rel=1e-12)
    ratio = np.median([arrival.end_dwell_ratio_[k] for k in arrival.tasks_])
    assert arrival.duration_of_span(None, 1.0) == pytest.approx(1.0 / (1.0 + ratio), rel=1e-12)
    # a task the model does not know takes the median ratio both ways, so they stay inverses
    for task in (None, "unknown"):
        assert arrival.end_dwell(task, 0.7) == pytest.approx(ratio * 0.7, rel=1e-12)
        span = 0.7 + arrival.end_dwell(task, 0.7)
        assert arrival.duration_of_span(task, span) == pytest.approx(0.7, rel=1e-12)


def test_a_refitted_model_accepts_the_blocks_of_its_new_demonstrations():
    """``longest_block`` follows a refit: the longest new training recording, not the old one."""
    rng = np.random.default_rng(3)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=12).fit(demos, times)
    assert model.longest_block() == pytest.approx(max(t[-1] for v in times.values() for t in v))
    longer = {k: [reach(np.asarray(g), 1.6 + 0.1 * i, 0.2, rng=rng) for i in range(4)]
              for k, g in GOALS.items()}  # fmt: skip
    model.fit({k: [p[1] for p in v] for k, v in longer.items()},
              {k: [p[0] for p in v] for k, v in longer.items()})  # fmt: skip
    assert model.longest_block() == pytest.approx(0.2 + 1.9, abs=0.011)
    t, y = longer["b"][3]
    assert model.recognise(t, y).map_task == "b"


def test_a_tasks_end_dwell_pools_its_speed_components():
    """With speed components, a task's end-dwell ratio (``end_dwell``, ``duration_of_span``) is
    the median over all its demonstrations: the ratio of the one-component model."""
    rng = np.random.default_rng(4)
    demos, times = with_waits_at_the_goal(rng)
    kw = dict(n_basis=6, noise=1e-4, arrival_threshold=0.005, min_component_demos=2)
    one = IntentionModel(**kw).fit(demos, times)
    two = IntentionModel(n_components=2, **kw).fit(demos, times)
    assert two.components_ != two.tasks_
    for task in two.tasks_:
        assert one.end_dwell(task, 0.8) > 0.05
        assert two.end_dwell(task, 0.8) == pytest.approx(one.end_dwell(task, 0.8), rel=1e-12)
        span = 0.8 + one.end_dwell(task, 0.8)
        assert two.duration_of_span(task, span) == pytest.approx(0.8, rel=1e-12)
        pm = one.promps_[task]  # the ratio: median of the demonstrations' end dwell / T
        ratio = np.median(pm.end_dwells_ / pm.durations_)
        assert two.end_dwell(task, 0.8) == pytest.approx(0.8 * ratio, rel=1e-12)


def test_times_that_are_not_a_mapping_of_the_tasks_are_refused():
    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=3)
    for bad in (list(times.values()), times["a"], {"a": times["a"]}):
        with pytest.raises(ValueError, match="times must map every task"):
            IntentionModel(n_basis=5).fit(demos, bad)


@pytest.mark.parametrize("point", ["mean", "map"])
def test_the_predicted_duration_is_the_posterior_mean_or_map(model, point):
    """``point_estimate``: the prediction ends at onset + the posterior mean of log T (as
    exp) or at onset + the MAP candidate of the ``bayes`` duration posterior."""
    rng = np.random.default_rng(6)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    t, y = t[:50], y[:50]
    chosen = copy.copy(model)
    chosen.point_estimate = point
    pred = chosen.predict(t, y, task="a")
    est = pred.recognition.durations["a"]
    post = np.exp(est.log_posterior)
    t_map = model.grid_[np.argmax(est.log_posterior)]
    t_mean = np.exp(post @ np.log(model.grid_))
    assert abs(np.log(t_map / t_mean)) > 1e-3  # the two differ
    assert est.duration == t_map
    expected = t_mean if point == "mean" else t_map
    assert est.duration_mean == pytest.approx(expected, rel=1e-12)
    assert pred.end_time == pytest.approx(est.onset + expected, rel=1e-12)


@pytest.mark.parametrize("relative", [True, False])
def test_incremental_equals_batch_in_absolute_and_relative_coordinates(relative):
    """Online recognition equals the batch one for a reach that starts away from the origin,
    whether the model takes positions relative to the first sample or as they are, also for
    the ``model`` estimator (which reads the displacement from the first sample)."""
    rng = np.random.default_rng(7)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-3, n_durations=12, relative_to_start=relative)
    model.fit(demos, times)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    t, y = t[:45], y[:45] + np.array([0.02, -0.01, 0.03])
    for method in ("bayes", "model"):
        online = IntentionPredictor(model, method=method)
        for k in range(45):
            state = online.update(t[k], y[k])
        batch = model.recognise(t, y, method=method)
        np.testing.assert_allclose(state.recognition.log_evidence, batch.log_evidence, rtol=1e-9)
        for task in model.tasks_:
            assert state.recognition.durations[task].duration == pytest.approx(
                batch.durations[task].duration, rel=1e-12
            )
        ref = model.predict(t, y, method=method)
        np.testing.assert_allclose(online.predict().mean, ref.mean, rtol=1e-9)


def test_the_model_estimator_gives_the_longest_candidate_when_alpha_is_not_positive():
    """``model`` regresses alpha = 1 / T on the displacement; when the regression gives
    alpha <= 0 (a block that travelled farther than any slow training reach), the duration is
    the longest candidate of the grid, not a negative or infinite one clipped to the shortest.
    Longer reaches travel farther here (goal scale ~ T^4), so the slope b is negative."""
    rng = np.random.default_rng(8)
    demos, times = farther_when_longer(rng)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=16, onset_threshold=None)
    model.fit(demos, times)
    n = 40
    disp = [np.linalg.norm(y[n - 1] - y[0]) for y in demos["b"]]
    b, a = np.polyfit(disp, 1.0 / model.promps_["b"].durations_, 1)
    assert b < 0
    t, y = reach(np.asarray(GOALS["b"]), 1.0)
    t, y = t[:n], y[:n] / np.linalg.norm(y[n - 1] - y[0])  # travels 1 m, scaled below
    for alpha in (-0.5, -1e-3):
        x = (alpha - a) / b
        est = model.recognise(t, x * y, method="model").durations["b"]
        assert est.duration == model.grid_[-1]


def test_the_mixture_prediction_is_the_moment_matched_mixture_of_the_task_predictions(model):
    """``predict_mixture``: mean sum_k w_k m_k and covariance sum_k w_k (C_k + m_k m_k^T) - m m^T
    (law of total covariance) of the task predictions, step by step and at the goal."""
    rng = np.random.default_rng(9)
    g = 0.5 * (np.asarray(GOALS["a"]) + np.asarray(GOALS["c"]))
    t, y = reach(g, 0.8, onset=0.2, rng=rng)
    t, y = t[:45], y[:45]
    mix = model.predict_mixture(t, y, n_points=7)
    w = mix.recognition.posterior
    assert w.max() < 0.999
    parts = [model.predict(t, y, task=k, n_points=7) for k in model.tasks_]

    def total(means, covs):
        m = np.einsum("k,k...->...", w, means)
        second = np.einsum("k,k...ij->...ij", w, covs + means[..., :, None] * means[..., None, :])
        return m, second - m[..., :, None] * m[..., None, :]

    m, c = total(np.stack([p.mean for p in parts]), np.stack([p.cov for p in parts]))
    np.testing.assert_allclose(mix.mean, m, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(mix.cov, c, rtol=1e-8, atol=1e-14)
    gm, gc = total(np.stack([p.goal_mean for p in parts]), np.stack([p.goal_cov for p in parts]))
    np.testing.assert_allclose(mix.goal_mean, gm, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(mix.goal_cov, gc, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(mix.times, w @ np.stack([p.times for p in parts]), rtol=1e-12)


@pytest.mark.parametrize("dims", [None, [0]])
def test_a_relative_prediction_starts_from_the_first_observed_sample(model, dims):
    """With ``relative_to_start`` the predicted displacement is added to the movement's first
    sample: the prediction passes through the last observed sample, also when the block skips
    from its first sample to the middle of the reach (the second sample 9 cm away)."""
    rng = np.random.default_rng(10)
    t, y = reach(GOALS["a"], 0.8, onset=0.0, rng=rng)
    keep = np.r_[0, 40:60]
    t, y = t[keep] + 2.0, y[keep] + np.array([0.3, -0.2, 0.1])
    assert np.linalg.norm(y[1] - y[0]) > 0.08
    if dims is None:
        np.testing.assert_allclose(model.predict(t, y).mean[0], y[-1], atol=0.02)
    else:  # one observed dim, given as a flat array
        assert y[1, 0] - y[0, 0] > 0.04
        assert model.predict(t, y[:, 0], dims=dims).mean[0, 0] == pytest.approx(y[-1, 0], abs=0.02)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(n_durations=1), "n_durations must be an integer >= 2"),
        (dict(n_durations=2.0), "n_durations must be an integer >= 2"),
    ],
)
def test_hyperparameters_that_fit_cannot_use_are_refused_by_name(kwargs, match):
    rng = np.random.default_rng(11)
    demos, times = dataset(rng, n=3)
    with pytest.raises(ValueError, match=match):
        IntentionModel(n_basis=5, **kwargs).fit(demos, times)


def test_the_model_estimator_does_not_depend_on_the_noise_model():
    """``model`` reads the duration off the displacement since the first sample (regressed on
    the training demonstrations): white or Ornstein-Uhlenbeck noise, the same duration."""
    rng = np.random.default_rng(12)
    demos, times = dataset(rng, n=5)
    kw = dict(n_basis=6, noise=1e-4, n_durations=16, duration_method="model")
    white = IntentionModel(**kw).fit(demos, times)
    ou = IntentionModel(noise_time_constant=0.05, **kw).fit(demos, times)
    t, y = reach(GOALS["b"], 0.9, onset=0.2, rng=rng)
    for n in (40, 60):
        a, b = white.recognise(t[:n], y[:n]), ou.recognise(t[:n], y[:n])
        for task in white.tasks_:
            assert a.durations[task].duration == b.durations[task].duration
        assert len({a.durations[k].duration for k in white.tasks_}) > 1


def test_an_arrival_model_accepts_a_demonstration_that_moves_at_its_last_samples():
    """A demonstration that leaves its start at its second-to-last sample (and reaches its
    final position there): its duration is the last sample interval, cut at the end of the
    recording (not the two samples a duration otherwise lasts at least)."""
    rng = np.random.default_rng(13)
    demos, times = with_waits_at_the_goal(rng)
    append_jump(demos, times, rng, n_samples=40, jump_at=38)
    model = IntentionModel(n_basis=6, noise=1e-4, arrival_threshold=0.005).fit(demos, times)
    pm = model.promps_["a"]
    assert pm.onsets_[-1] == pytest.approx(0.38)
    assert pm.durations_[-1] == pytest.approx(0.01)
    assert pm.end_dwells_[-1] == pytest.approx(0.0, abs=1e-12)


def test_a_duration_equal_to_the_elapsed_movement_is_allowed(model):
    """A movement that has lasted exactly T since its onset may end now (its last sample at
    phase 1): the candidate T keeps a finite posterior, the shorter ones are ruled out."""
    rng = np.random.default_rng(14)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    t, y = t[:70].copy(), y[:70]
    onset = model.recognise(t, y).durations["a"].onset
    grid = model.grid_
    j = next(j for j, g in enumerate(grid) if g > t[-2] - onset and (onset + g) - onset == g)
    t[-1] = onset + grid[j]
    rec = model.recognise(t, y)
    for task in model.tasks_:
        lp = rec.durations[task].log_posterior
        assert rec.durations[task].onset == onset
        assert np.isfinite(lp[j]) and np.all(lp[:j] == -np.inf)


def test_the_time_stamps_of_the_demonstrations_are_used():
    """Demonstrations sampled every 20 ms: their time stamps give the same model as ``dt=0.02``,
    and durations in seconds (not in samples of the default 10 ms)."""
    rng = np.random.default_rng(15)
    demos, _ = dataset(rng, n=4)
    times = {k: [0.02 * np.arange(len(y)) for y in v] for k, v in demos.items()}
    a = IntentionModel(n_basis=5, noise=1e-4, n_durations=12).fit(demos, times)
    b = IntentionModel(n_basis=5, noise=1e-4, n_durations=12).fit(demos, dt=0.02)
    np.testing.assert_allclose(a.grid_, b.grid_, rtol=1e-12)
    for k in demos:
        pm = a.promps_[k]
        ends = [t[-1] for t in times[k]]
        np.testing.assert_allclose(pm.onsets_ + pm.durations_, ends, rtol=1e-12)


def test_a_recognition_names_no_components_with_one_component_per_task(model):
    """``Recognition.components`` is empty for a model with one component per task, and
    ``component(task)`` is then the task itself."""
    rng = np.random.default_rng(16)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    rec = model.recognise(t[:40], y[:40])
    assert rec.components == {}
    assert [rec.component(k) for k in model.tasks_] == list(model.tasks_)


def test_incremental_equals_batch_for_correlated_noise_and_a_wait_at_the_goal():
    """Ornstein-Uhlenbeck noise with ``arrival_threshold``: every candidate stays allowed and
    the phase is clipped at 1 once a candidate's movement is over, online as in the batch
    recognition, also for a block that lasts longer than the shortest candidates."""
    rng = np.random.default_rng(17)
    demos, times = with_waits_at_the_goal(rng)
    model = IntentionModel(
        n_basis=6, noise=1e-4, noise_time_constant=0.03, arrival_threshold=0.005, n_durations=12
    ).fit(demos, times)
    t, y = reach(GOALS["a"], 0.7, onset=0.2, rng=rng)
    n = 85
    assert t[n - 1] - 0.2 > 1.2 * model.grid_[0]
    online = IntentionPredictor(model)
    for k in range(n):
        state = online.update(t[k], y[k])
    batch = model.recognise(t[:n], y[:n])
    np.testing.assert_allclose(state.recognition.log_evidence, batch.log_evidence, rtol=1e-9)
    for task in model.tasks_:
        np.testing.assert_allclose(
            state.recognition.durations[task].log_posterior,
            batch.durations[task].log_posterior,
            rtol=1e-7, atol=1e-7,
        )  # fmt: skip


def test_a_threshold_of_one_commits_once_the_posterior_is_certain(model):
    """The predictor commits once the tempered posterior of the MAP task *reaches* the
    threshold: with a threshold of 1, when it is 1 in floating point."""
    rng = np.random.default_rng(18)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    online = IntentionPredictor(model, threshold=1.0)
    for k in range(80):
        state = online.update(t[k], y[k])
        if state.confidence == 1.0:
            break
    assert state.confidence == 1.0
    assert state.decision == "c"


def test_a_sample_exactly_at_the_arrival_threshold_has_arrived():
    """The arrival is the first sample from which the hand stays *within*
    ``arrival_threshold`` of its final position: a sample at exactly that distance has
    arrived (binary-exact positions: 1/8 m and 1/8 - 1/256 m)."""
    rng = np.random.default_rng(19)
    demos, times = with_waits_at_the_goal(rng)
    x = np.r_[np.zeros(20), np.linspace(0.0, 0.1, 6)[1:], 0.125 - 2.0**-8, np.full(20, 0.125)]
    demos["a"].append(np.c_[x, np.zeros((x.size, 2))])
    times["a"].append(np.arange(x.size) * 0.01)
    model = IntentionModel(n_basis=6, noise=1e-4, arrival_threshold=2.0**-8).fit(demos, times)
    pm = model.promps_["a"]
    assert pm.onsets_[-1] == pytest.approx(0.20)
    assert pm.onsets_[-1] + pm.durations_[-1] == pytest.approx(0.25)  # the sample at 1/8 - 1/256
