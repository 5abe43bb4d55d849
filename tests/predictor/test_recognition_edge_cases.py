"""Recognition in cases the default suite does not reach (gaps found by a mutation audit).

Durations shorter than the observed block (an arrival model, or a told duration), blocks long
enough for the grid statistics to be computed in several chunks of candidates, the onsets of
training demonstrations that barely move, unobserved start points, onset offsets, the
correlated-noise prediction and one task.
"""

import numpy as np
import pytest
from scipy.stats import multivariate_normal
from synthetic_reaches import GOALS, dataset, reach

from predictor.basis import block_design
from predictor.recognition import IntentionModel, Recognition, logsumexp


def _arrival_data(rng, n=5, dt=0.01):
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(n):
            dur = np.exp(rng.normal(np.log(0.8), 0.15))
            t, y = reach(np.asarray(g), dur, 0.0, dt=dt, rng=rng)
            hold = np.repeat(y[-1:], int(0.3 * dur / dt), axis=0)
            y = np.vstack([y, hold + 2e-4 * rng.standard_normal(hold.shape)])
            demos[k].append(y)
            times[k].append(np.arange(len(y)) * dt)
    return demos, times


def _dense_loglik(model, task, t, y, duration):
    """log N(y; Phi mu, Phi Sigma Phi^T + R) with the phases clip(t / T, 0, 1)."""
    promp = model.promps_[task]
    phi = block_design(promp.design(np.minimum(t / duration, 1.0)), promp.n_dims_)
    cov = phi @ promp.weight_cov_ @ phi.T + np.diag(np.repeat(model._noise(task), t.size))
    return multivariate_normal(phi @ promp.weight_mean_, cov).logpdf(y.T.ravel())


def test_a_told_duration_shorter_than_the_block_puts_the_rest_at_phase_one():
    """Samples after the end of a (told) movement sit at phase 1: the hand waits at the goal."""
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=5, onset=0.0)
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False
    ).fit(demos, times)
    t, y = reach(GOALS["a"], 0.6, rng=rng)
    t, y = t[::3], y[::3]
    duration = 0.4  # shorter than the block: its last third is after the end
    assert t[-1] > duration
    ll = model.with_known_duration(duration, duration_prior=False).recognise(t, y).log_evidence
    for got, task in zip(ll, model.tasks_, strict=True):
        assert got == pytest.approx(_dense_loglik(model, task, t, y, duration), rel=1e-10)


def test_an_arrival_model_keeps_the_candidates_shorter_than_the_block():
    """With an arrival threshold the hand may already wait at the goal: every candidate, also
    those shorter than the elapsed time, enters the duration marginal (prior over the grid)."""
    rng = np.random.default_rng(1)
    demos, times = _arrival_data(rng)
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False,
        arrival_threshold=0.005, n_durations=8,
    ).fit(demos, times)  # fmt: skip
    t, y = reach(np.asarray(GOALS["b"]), 0.7, rng=rng)
    t, y = t[::4], y[::4]
    grid = model.grid_
    assert (grid < t[-1]).sum() >= 2  # some candidates are shorter than the block
    rec = model.recognise(t, y)
    for k, task in enumerate(model.tasks_):
        ll = np.array([_dense_loglik(model, task, t, y, d) for d in grid])
        logw = model.duration_priors_[task].logpdf(grid) + np.log(grid)
        logw -= logsumexp(logw)
        assert rec.log_evidence[k] == pytest.approx(logsumexp(ll + logw), rel=1e-9)
        assert np.all(np.isfinite(rec.durations[task].log_posterior))


def test_the_evidence_of_a_long_densely_sampled_block_is_the_sum_over_known_durations():
    """A block of thousands of samples: the grid statistics are built in several chunks of
    candidates; the evidence is still log sum_j p(y | T_j) w_j."""
    rng = np.random.default_rng(2)
    demos, times = dataset(rng, n=5, onset=0.0)
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False, n_durations=12
    ).fit(demos, times)
    t, y = reach(GOALS["c"], 0.9, dt=0.0001, rng=rng)
    t, y = t[:4000], y[:4000]  # 0.4 s at 10 kHz
    rec = model.recognise(t, y)
    grid = model.grid_
    allowed = grid >= t[-1]
    assert 0 < allowed.sum() < grid.size
    # the statistics of the allowed candidates take more than one chunk of about 1 MB
    assert allowed.sum() * t.size * model.n_basis * 8 > 1 << 20
    for k, task in enumerate(model.tasks_):
        told = [model.with_known_duration(d, duration_prior=False) for d in grid[allowed]]
        ll = np.array([m.recognise(t, y).log_evidence[k] for m in told])
        logw = model.duration_priors_[task].logpdf(grid[allowed]) + np.log(grid[allowed])
        logw -= logsumexp(logw)
        assert rec.log_evidence[k] == pytest.approx(logsumexp(ll + logw), rel=1e-10)


def test_onsets_of_demonstrations_that_barely_move():
    """A demonstration that never leaves its start, or only at its last sample, has onset 0."""
    rng = np.random.default_rng(3)
    demos, times = dataset(rng, n=4)
    t = np.arange(0.0, 1.5, 0.01)
    still = np.zeros((t.size, 3)) + 1e-4 * rng.standard_normal((t.size, 3))
    late = still.copy()
    late[-1] += 0.02  # crosses the 5 mm threshold at its last sample only
    demos["a"] = [*demos["a"], still, late]
    times["a"] = [*times["a"], t, t]
    model = IntentionModel(n_basis=6, noise=1e-4, onset_threshold=0.005).fit(demos, times)
    np.testing.assert_array_equal(model.promps_["a"].onsets_[-2:], [0.0, 0.0])
    assert np.all(model.promps_["a"].onsets_[:-2] > 0.05)


def test_with_one_task_the_margin_is_the_whole_probability():
    rec = Recognition(("a",), np.array([1.0]), np.array([-3.0]), {})
    assert rec.margin == 1.0
    assert rec.confidence == 1.0
    assert rec.entropy == 0.0


def test_the_goal_is_the_end_of_the_predicted_trajectory_also_for_an_unobserved_start():
    """Observing only dims 1 and 2 of a start-relative model: dim 0 gets the training start
    points back (mean and covariance), in the trajectory and in the goal alike."""
    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=6)
    demos = {k: [y + rng.normal(0, 0.01, 3) for y in v] for k, v in demos.items()}
    model = IntentionModel(n_basis=6, noise=1e-4).fit(demos, times)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    pred = model.predict(t[:50], y[:50, 1:], dims=[1, 2])
    assert pred.times[-1] == pytest.approx(pred.end_time)  # the last step is the goal
    np.testing.assert_allclose(pred.mean[-1], pred.goal_mean, atol=1e-12)
    np.testing.assert_allclose(pred.cov[-1], pred.goal_cov, atol=1e-15)
    # the unobserved start adds the start points' variance to every step of dim 0
    assert np.all(pred.cov[:, 0, 0] >= model.start_cov_[pred.task][0, 0])


def test_predictions_move_with_the_clock():
    """Shifting every time stamp by 3 s shifts the predicted times, end and onset by 3 s."""
    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=5)
    model = IntentionModel(n_basis=6, noise=1e-4).fit(demos, times)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    for predict in (model.predict, model.predict_mixture):
        a, b = predict(t[:45], y[:45]), predict(t[:45] + 3.0, y[:45])
        np.testing.assert_allclose(b.times, a.times + 3.0, atol=1e-12)
        assert b.end_time == pytest.approx(a.end_time + 3.0, abs=1e-12)
        assert b.onset == pytest.approx(a.onset + 3.0, abs=1e-12)
        np.testing.assert_allclose(b.mean, a.mean, atol=1e-12)


def test_the_model_estimator_does_not_depend_on_where_the_movement_starts():
    """The 2017 ``model`` estimator regresses 1 / T on the displacement, not the position:
    moving the whole data set (absolute coordinates) changes no duration estimate."""
    rng = np.random.default_rng(7)
    demos, times = dataset(rng, n=5)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    out = []
    for shift in (np.zeros(3), np.array([0.4, -0.3, 0.2])):
        moved = {k: [d + shift for d in v] for k, v in demos.items()}
        model = IntentionModel(
            n_basis=6, noise=1e-4, duration_method="model", relative_to_start=False
        ).fit(moved, times)
        rec = model.recognise(t[:40], y[:40] + shift)
        out.append([rec.durations[k].duration for k in model.tasks_])
    np.testing.assert_allclose(out[1], out[0], rtol=1e-9)


def test_onset_offsets_shift_the_detected_onset_and_are_clipped_to_the_block():
    rng = np.random.default_rng(9)
    demos, times = dataset(rng, n=5)
    params = dict(n_basis=6, noise=1e-4, onset_threshold=0.005)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    t, y = t[:45], y[:45]

    def onsets(offsets):
        rec = IntentionModel(**params, onset_offsets=offsets).fit(demos, times).recognise(t, y)
        return np.array([rec.durations[k].onset for k in rec.tasks])

    detected = onsets(None)
    np.testing.assert_allclose(onsets((0.03,)), detected + 0.03, atol=1e-12)
    np.testing.assert_allclose(onsets((-0.05,)), detected - 0.05, atol=1e-12)
    np.testing.assert_allclose(onsets((-10.0,)), 0.0)  # not before the first sample
    np.testing.assert_allclose(onsets((10.0,)), t[-1] - t[0])  # not after the last one


@pytest.mark.parametrize("n_obs", [4, 30])
def test_prediction_under_correlated_noise_is_the_dense_gaussian_conditional(n_obs):
    """Ornstein-Uhlenbeck noise: the predicted mean is Phi(z) of the weights conditioned with
    the dense noise covariance r exp(-|t_s - t_t| / tau), for a block with fewer scalar
    observations than weights (4 samples) and one with more (30)."""
    rng = np.random.default_rng(10)
    demos, times = dataset(rng, n=5, onset=0.0)
    tau = 0.05
    model = IntentionModel(
        n_basis=6, noise=1e-4, noise_time_constant=tau, onset_threshold=None,
        relative_to_start=False,
    ).fit(demos, times)  # fmt: skip
    t, y = reach(GOALS["a"], 0.8, rng=rng)
    t, y = t[:n_obs], y[:n_obs]
    pred = model.predict(t, y, task="a")
    est = pred.recognition.durations["a"]
    promp = model.promps_["a"]
    big = block_design(promp.design(np.minimum((t - est.onset) / est.duration_mean, 1.0)), 3)
    k = np.exp(-np.abs(t[:, None] - t[None, :]) / tau)
    r = np.kron(np.diag(np.broadcast_to(model._noise("a"), 3)), k)
    mu, s = promp.weight_mean_, promp.weight_cov_
    gain = np.linalg.solve(big @ s @ big.T + r, big @ s).T
    w = mu + gain @ (y.T.ravel() - big @ mu)
    z = np.minimum((pred.times - est.onset) / est.duration_mean, 1.0)
    want = promp.design(z) @ w.reshape(3, -1).T
    np.testing.assert_allclose(pred.mean, want, rtol=1e-6, atol=1e-9)


def _white_model(rng, **kw):
    demos, times = dataset(rng, n=5, onset=0.0)
    params = dict(n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False)
    return IntentionModel(**params, **kw).fit(demos, times)


def test_evidence_with_separate_duration_dims_weights_by_their_duration_posterior():
    """sum_j p(y_rec | T_j) p(T_j | y_dur): the recognition dims' likelihood averaged over the
    duration posterior of the duration dims (the posterior of a model using those dims)."""
    rng = np.random.default_rng(11)
    model = _white_model(rng, recognition_dims=(0, 1, 2), duration_dims=(2,), n_durations=10)
    t, y = reach(GOALS["a"], 0.8, rng=rng)
    t, y = t[:40], y[:40]
    rec = model.recognise(t, y)
    dur_only = _white_model(np.random.default_rng(11), recognition_dims=(2,), n_durations=10)
    ref = dur_only.recognise(t, y)
    grid = model.grid_
    for k, task in enumerate(model.tasks_):
        lp = rec.durations[task].log_posterior
        np.testing.assert_allclose(lp, ref.durations[task].log_posterior, rtol=1e-10)
        ok = np.isfinite(lp)
        ll = np.array([_dense_loglik(model, task, t, y, d) for d in grid[ok]])
        assert rec.log_evidence[k] == pytest.approx(logsumexp(ll + lp[ok]), rel=1e-10)


@pytest.mark.parametrize("method", ["mean", "model"])
@pytest.mark.parametrize("n_obs", [30, 90])
def test_point_estimators_take_the_likelihood_at_the_nearest_candidate(method, n_obs):
    """``mean`` and ``model`` pick T, then the evidence is p(y | T_j) at the grid candidate
    nearest to T in log, even one shorter than the block (its end is at phase 1)."""
    rng = np.random.default_rng(12)
    model = _white_model(rng, duration_method=method)
    t, y = reach(GOALS["b"], 0.8, rng=rng)
    t, y = t[:n_obs], y[:n_obs]
    rec = model.recognise(t, y)
    grid = model.grid_
    for k, task in enumerate(model.tasks_):
        est = rec.durations[task]
        if method == "mean":
            assert est.duration == pytest.approx(np.mean(model.promps_[task].durations_))
        j = int(np.argmin(np.abs(np.log(grid) - np.log(est.duration))))
        want = _dense_loglik(model, task, t, y, grid[j])
        assert rec.log_evidence[k] == pytest.approx(want, rel=1e-10)
    if n_obs == 90:  # the block outlasts some of the chosen candidates
        assert any(rec.durations[k].duration < t[-1] for k in model.tasks_)


def test_an_arrival_model_finds_the_maximum_likelihood_duration_among_all_candidates():
    """``ml`` on an arrival model: the hand may wait at the goal, so a duration shorter than
    the block can be the most likely one."""
    rng = np.random.default_rng(13)
    demos, times = _arrival_data(rng)
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False,
        arrival_threshold=0.005, n_durations=10, duration_method="ml",
    ).fit(demos, times)  # fmt: skip
    t, y = reach(np.asarray(GOALS["c"]), 0.6, rng=rng)
    t = np.r_[t, t[-1] + 0.01 * np.arange(1, 21)]  # then waits 0.2 s at the goal
    y = np.vstack([y, np.repeat(y[-1:], 20, axis=0)])
    t, y = t[::3], y[::3]
    rec = model.recognise(t, y)
    grid = model.grid_
    k = model.tasks_.index("c")
    ll = np.array([_dense_loglik(model, "c", t, y, d) for d in grid])
    assert grid[np.argmax(ll)] < t[-1]  # the most likely duration ended before the block
    assert rec.durations["c"].duration == grid[np.argmax(ll)]
    assert rec.log_evidence[k] == pytest.approx(ll.max(), rel=1e-10)


@pytest.mark.parametrize("method", ["ml", "mean", "distance"])
def test_onset_evidence_adds_the_wait_likelihood_for_point_estimators_too(method):
    rng = np.random.default_rng(14)
    demos, times = dataset(rng, n=5)
    params = dict(n_basis=6, noise=1e-4, onset_threshold=0.005, duration_method=method)
    plain = IntentionModel(**params).fit(demos, times)
    with_wait = IntentionModel(**params, onset_evidence=True).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.3, rng=rng)
    a, b = plain.recognise(t[:45], y[:45]), with_wait.recognise(t[:45], y[:45])
    for i, k in enumerate(plain.tasks_):
        onset = a.durations[k].onset
        expected = plain.duration_priors_[k].onset_log_likelihood(onset, t[44] - t[0])
        assert expected != 0.0
        assert b.log_evidence[i] - a.log_evidence[i] == pytest.approx(expected, abs=1e-9)


def test_duration_of_span_inverts_the_duration_plus_the_wait_at_the_goal():
    rng = np.random.default_rng(15)
    demos, times = _arrival_data(rng)
    for task, ratio in (("a", 0.5), ("b", 0.2), ("c", 0.1)):
        demos[task] = [np.vstack([y, np.repeat(y[-1:], int(ratio * 80), 0)]) for y in demos[task]]
        times[task] = [np.arange(len(y)) * 0.01 for y in demos[task]]
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, arrival_threshold=0.005
    ).fit(demos, times)
    ratios = model.end_dwell_ratio_
    assert len({round(r, 3) for r in ratios.values()}) == 3  # the tasks wait differently
    for task in model.tasks_:
        for d in (0.5, 0.9):
            span = d + model.end_dwell(task, d)
            assert span == pytest.approx(d * (1 + ratios[task]))
            assert model.duration_of_span(task, span) == pytest.approx(d)
    median = float(np.median(list(ratios.values())))
    assert model.duration_of_span(None, 1.3) == pytest.approx(1.3 / (1 + median))


def test_a_movement_longer_than_every_candidate_keeps_the_longest_one():
    """Training waits longer than half the movements: a block may then last, after its onset,
    longer than the longest candidate (1.5 x the longest training duration). The longest
    candidate is kept, instead of ruling every duration out."""
    rng = np.random.default_rng(16)
    demos, times = dataset(rng, n=5, onset=1.2)
    model = IntentionModel(n_basis=6, noise=1e-4).fit(demos, times)
    t, y = reach(GOALS["a"], 2.5, onset=0.0, rng=rng)
    n = int(np.searchsorted(t, min(model.longest_block(), t[-1])))
    rec = model.recognise(t[:n], y[:n])
    onset = rec.durations["a"].onset
    assert t[n - 1] - onset > model.grid_[-1]  # every candidate is shorter than the movement
    assert np.all(np.isfinite(rec.log_evidence)) and np.isclose(rec.posterior.sum(), 1.0)
    for k in model.tasks_:
        assert rec.durations[k].duration_mean == pytest.approx(model.grid_[-1])
