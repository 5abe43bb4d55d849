"""Duration estimators and K-task recognition on synthetic data (issue 4, items 5-7)."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.duration import DURATION_METHODS, LogNormalPrior, OnsetDurationPrior, detect_onset
from predictor.recognition import IntentionModel


def test_unknown_method_lists_valid_ones():
    with pytest.raises(ValueError, match="valid methods"):
        IntentionModel(duration_method="magic").fit({"a": [np.zeros((3, 1))] * 2})


def test_priors_and_onset():
    p = LogNormalPrior.fit([1.0, 2.0, 4.0])
    assert p.mu == pytest.approx(np.log(2.0))
    j = OnsetDurationPrior.fit([0.1, 0.2, 0.4, 0.8], [0.5, 1.0, 2.0, 4.0])
    # perfectly correlated in log: the conditional is centred on the matching duration
    assert np.exp(j.conditional(0.4).mu) == pytest.approx(2.0, rel=0.05)
    t, y = reach([0.1, 0, 0], 1.0, onset=0.3)
    assert detect_onset(t, y, 0.005) == pytest.approx(0.3 + 0.19, abs=0.05)
    assert detect_onset(t[:10], y[:10], 0.005) is None


@pytest.mark.parametrize("method", DURATION_METHODS)
def test_duration_recovered_on_time_scaled_data(method):
    rng = np.random.default_rng(0)
    demos, times = dataset(rng)
    model = IntentionModel(n_basis=10, noise=1e-6, onset_threshold=0.005).fit(demos, times)
    for true_dur in (0.6, 1.0):
        t, y = reach(GOALS["a"], true_dur, onset=0.2, rng=rng)
        n_obs = int(0.5 * len(t))
        rec = model.recognise(t[:n_obs], y[:n_obs], method=method)
        est = rec.durations["a"]
        tol = 0.1 if method in ("bayes", "ml", "distance") else 0.35
        if method == "mean":
            assert est.duration_mean == pytest.approx(np.mean(model.promps_["a"].durations_))
        else:
            # the model's duration runs from the detected onset: compare the end times
            assert abs(est.end_time - t[-1]) < tol * true_dur


def test_recognition_and_prediction_on_synthetic_tasks():
    rng = np.random.default_rng(1)
    demos, times = dataset(rng)
    model = IntentionModel(n_basis=10, noise=1e-6).fit(demos, times)
    for k, g in GOALS.items():
        t, y = reach(np.asarray(g) * 1.02, 0.9, onset=0.2, rng=rng)
        n_obs = int(0.4 * len(t))
        pred = model.predict(t[:n_obs], y[:n_obs])
        assert pred.task == k
        assert pred.recognition.confidence > 0.9
        np.testing.assert_allclose(pred.goal_mean, y[-1], atol=0.01)
        assert pred.end_time == pytest.approx(t[-1], rel=0.15)
        assert pred.mean.shape == (50, 3) and pred.cov.shape == (50, 3, 3)
        assert np.all(pred.std >= 0)
        mix = model.predict_mixture(t[:n_obs], y[:n_obs])
        np.testing.assert_allclose(mix.goal_mean, pred.goal_mean, atol=0.01)


def test_recognise_from_some_dims_and_predict_the_others():
    rng = np.random.default_rng(2)
    demos, times = dataset(rng)
    model = IntentionModel(n_basis=10, noise=1e-6, onset_dims=(0, 2)).fit(demos, times)
    t, y = reach(GOALS["b"], 0.9, onset=0.2, rng=rng)
    n_obs = int(0.5 * len(t))
    # dims 0 and 2 cannot separate a and b early on their own scale; dim 1 is unobserved
    pred = model.predict(t[:n_obs], y[:n_obs][:, [0, 1]], dims=[0, 1])
    assert pred.task == "b"
    assert abs(pred.goal_mean[2] - y[-1, 2]) < 0.02


def test_bad_observations():
    rng = np.random.default_rng(3)
    demos, times = dataset(rng, n=3)
    model = IntentionModel(n_basis=6, noise=1e-6).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8)
    with pytest.raises(ValueError, match="finite"):
        model.recognise(t[:10], np.full((10, 3), np.nan))
    with pytest.raises(ValueError, match="3 dimensions"):
        model.recognise(t[:10], y[:10, :2])
    with pytest.raises(ValueError, match="longer than any training"):
        model.recognise(np.arange(2000) * 0.01, np.zeros((2000, 3)))
    with pytest.raises(ValueError, match="at least one sample"):
        model.recognise(t[:0], y[:0])
    with pytest.raises(ValueError, match="task 'a'"):
        IntentionModel().fit({"a": [y], "b": [y, y * 2]})


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"noise": -1e-5}, "positive and finite"),
        ({"noise": float("nan")}, "positive and finite"),
        ({"noise": 0.0}, "positive and finite"),
        ({"noise": [1e-5, 1e-5]}, "one per dimension"),
        ({"noise_time_constant": -0.1}, "noise_time_constant must be a positive"),
        ({"noise_time_constant": float("inf")}, "noise_time_constant must be a positive"),
        ({"onset_threshold": -0.01}, "onset_threshold must be a positive"),
        ({"arrival_threshold": 0.0}, "arrival_threshold must be a positive"),
        ({"max_dwell": -1}, "max_dwell must be an integer"),
        ({"point_estimate": "median"}, "point_estimate must be 'mean' or 'map', got 'median'"),
        ({"noise_inflation": 0.0}, "noise_inflation must be > 0, got 0.0"),
        # a truthy string would silently turn the option on
        ({"relative_to_start": "no"}, "relative_to_start must be a bool, got str 'no'"),
        ({"onset_prior": 1}, "onset_prior must be a bool, got int 1"),
        ({"onset_evidence": "false"}, "onset_evidence must be a bool"),
        ({"survival_evidence": None}, "survival_evidence must be a bool, got NoneType"),
    ],
)
def test_bad_hyperparameters_are_refused_at_fit(params, match):
    demos, times = dataset(np.random.default_rng(4), n=3)
    with pytest.raises(ValueError, match=match):
        IntentionModel(n_basis=6, **params).fit(demos, times)


def test_bad_times_and_prediction_sizes():
    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=3)
    expected = r"times must map every task of demos \(\['a', 'b', 'c'\]\), got tasks \['a'\]"
    with pytest.raises(ValueError, match=expected):
        IntentionModel(n_basis=6).fit(demos, {"a": times["a"]})
    model = IntentionModel(n_basis=6, noise=1e-6).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8)
    for n_points in (0, 1, 2.5):
        with pytest.raises(ValueError, match="n_points must be an integer >= 2"):
            model.predict(t[:20], y[:20], n_points=n_points)
        with pytest.raises(ValueError, match="n_points must be an integer >= 2"):
            model.predict_mixture(t[:20], y[:20], n_points=n_points)
    assert model.predict(t[:20], y[:20], n_points=2).mean.shape == (2, 3)
    with pytest.raises(ValueError, match="phases must be finite"):
        model.promps_["a"].mean_trajectory([0.5, np.nan])


def test_a_failed_fit_leaves_the_model_unfitted():
    """A refit that fails half way (second task bad) must not leave a mix of two fits."""
    from predictor.promp import NotFittedError

    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=3)
    model = IntentionModel(n_basis=6, noise=1e-6).fit(demos, times)
    bad = dict(demos)
    bad["b"] = [demos["b"][0], demos["b"][1][:, :2], demos["b"][2]]
    with pytest.raises(ValueError, match="task 'b'"):
        model.fit(bad, times)
    t, y = reach(GOALS["a"], 0.8)
    with pytest.raises(NotFittedError):
        model.predict(t[:20], y[:20])
    assert not any(k.endswith("_") and not k.startswith("__") for k in vars(model))
    # and it fits again from scratch
    assert model.fit(demos, times).predict(t[:20], y[:20]).task == "a"


def test_arrival_model_predicts_the_wait_at_the_goal():
    rng = np.random.default_rng(4)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(6):
            dur = np.exp(rng.normal(np.log(0.8), 0.15))
            t, y = reach(np.asarray(g), dur, 0.2, rng=rng)
            hold = np.repeat(y[-1:], int(0.3 * dur / 0.01), axis=0)  # waits 30 % of T at the goal
            y = np.vstack([y, hold + 2e-4 * rng.standard_normal(hold.shape)])
            demos[k].append(y)
            times[k].append(np.arange(len(y)) * 0.01)
    model = IntentionModel(n_basis=10, noise=1e-6, arrival_threshold=0.005).fit(demos, times)
    # the arrival (5 mm from the goal) comes before the end of the minimum-jerk profile
    assert model.end_dwell_ratio_["a"] > 0.3
    t, y = reach(np.asarray(GOALS["a"]), 0.8, 0.2, rng=rng)
    t_end = t[-1] + 0.3 * 0.8  # the test movement waits too
    pred = model.predict(t[:50], y[:50])
    assert pred.task == "a"
    assert pred.end_time == pytest.approx(t_end, rel=0.15)
    np.testing.assert_allclose(pred.mean[-5:], np.repeat(pred.goal_mean[None], 5, 0), atol=1e-9)


def test_mixture_moments_law_of_total_covariance():
    from predictor._linalg import mixture_moments

    rng = np.random.default_rng(0)
    w = np.array([0.2, 0.5, 0.3])
    means = rng.normal(size=(3, 4, 2))
    a = rng.normal(size=(3, 4, 2, 2))
    covs = a @ np.swapaxes(a, -1, -2)
    mean, cov = mixture_moments(w, means, covs)
    np.testing.assert_allclose(mean, sum(w[k] * means[k] for k in range(3)))
    second = sum(
        w[k] * (covs[k] + means[k][..., :, None] * means[k][..., None, :]) for k in range(3)
    )
    np.testing.assert_allclose(cov, second - mean[..., :, None] * mean[..., None, :], atol=1e-12)
    # one component: its own moments
    m1, c1 = mixture_moments(np.ones(1), means[:1], covs[:1])
    np.testing.assert_allclose(m1, means[0])
    np.testing.assert_allclose(c1, covs[0])


def slow_and_fast(rng, n=6):
    """Two tasks along the same path, ``slow`` (about 1.4 s) and ``fast`` (about 0.6 s)."""
    demos, times = {}, {}
    for name, mean_dur in (("slow", 1.4), ("fast", 0.6)):
        demos[name], times[name] = [], []
        for _ in range(n):
            t, y = reach(GOALS["a"], mean_dur * np.exp(0.08 * rng.standard_normal()), rng=rng)
            demos[name].append(y)
            times[name].append(t)
    return demos, times


def test_known_duration_keeps_the_duration_prior():
    """Told T, the task evidence is p(y | T, task) p(T | task); the fitted model is untouched.

    Two tasks follow the same path at different speeds. Given the duration, the likelihood
    alone prefers the wrong one here (the fixed rest after the movement is a larger share of a
    fast recording's phase); the duration prior puts it right (negative control: the copy
    whose prior term is normalised away, what the env's true-duration reference once did).
    """
    import copy

    from predictor.duration import OnsetDurationPrior

    rng = np.random.default_rng(7)
    demos, times = slow_and_fast(rng)
    model = IntentionModel(n_basis=8, noise=1e-6).fit(demos, times)
    grid = model.grid_.copy()
    t, y = reach(GOALS["a"], 1.4, rng=rng)
    n = 40
    onset = model.recognise(t[:n], y[:n]).durations["slow"].onset
    told = model.with_known_duration(1.4)
    rec = told.recognise(t[:n], y[:n])
    assert rec.map_task == "slow" and rec.confidence > 0.99
    # by hand: the likelihood at T (grid of one, prior normalised away) plus log p(T | task)
    alone = copy.copy(model)
    alone.grid_ = np.array([1.4])
    ll = alone.recognise(t[:n], y[:n]).log_evidence
    assert model.tasks_[int(np.argmax(ll))] == "fast"
    np.testing.assert_array_equal(
        model.with_known_duration(1.4, duration_prior=False).recognise(t[:n], y[:n]).log_evidence,
        ll,
    )
    prior = [model.duration_priors_[k] for k in model.tasks_]
    logp = [p.conditional(onset).logpdf(1.4) if isinstance(p, OnsetDurationPrior)
            else p.logpdf(1.4) for p in prior]  # fmt: skip
    np.testing.assert_allclose(rec.log_evidence, ll + np.ravel(logp), rtol=0, atol=1e-9)
    assert told.predict(t[:n], y[:n]).end_time == pytest.approx(t[0] + onset + 1.4)
    np.testing.assert_array_equal(model.grid_, grid)
    assert not hasattr(model, "_known_duration")
    with pytest.raises(ValueError, match="duration must be a positive finite number"):
        model.with_known_duration(-1.0)
    # refitted, a told copy estimates the duration again
    refit = told.fit(demos, times)
    assert refit.grid_.size == model.grid_.size and not hasattr(refit, "_known_duration")


def test_survival_evidence_adds_the_probability_of_a_movement_still_under_way():
    """With survival_evidence, a task's evidence gains log P(T >= elapsed | task) on the grid."""
    from predictor.duration import OnsetDurationPrior
    from predictor.recognition import logsumexp

    rng = np.random.default_rng(8)
    demos, times = slow_and_fast(rng)
    # the duration prior alone (no onset coupling), so that the survival is the fast one's
    kw = dict(n_basis=8, noise=1e-6, onset_prior=False)
    off = IntentionModel(**kw).fit(demos, times)
    on = IntentionModel(survival_evidence=True, **kw).fit(demos, times)
    t, y = reach(GOALS["a"], 1.4, rng=rng)
    n = 90  # about 0.65 s after the onset: longer than every fast movement
    r_off, r_on = off.recognise(t[:n], y[:n]), on.recognise(t[:n], y[:n])
    delta = []
    for task in off.tasks_:
        onset = r_off.durations[task].onset
        prior = off.duration_priors_[task]
        if isinstance(prior, OnsetDurationPrior):
            prior = prior.conditional(onset)
        w = prior.logpdf(off.grid_) + np.log(off.grid_)
        allowed = off.grid_ >= t[n - 1] - t[0] - onset
        delta.append(logsumexp(w[allowed]) - logsumexp(w))
    np.testing.assert_allclose(r_on.log_evidence - r_off.log_evidence, delta, atol=1e-9)
    fast = off.tasks_.index("fast")
    assert delta[fast] < np.log(0.5) and delta[fast] < delta[1 - fast]
    odds = lambda r: r.log_evidence[1 - fast] - r.log_evidence[fast]  # noqa: E731
    assert odds(r_on) > odds(r_off) + 1.0  # the slow task gains
    # the durations' posterior is the same (only the evidence changes)
    np.testing.assert_allclose(
        r_on.durations["slow"].duration_mean, r_off.durations["slow"].duration_mean
    )


def test_margin_and_entropy_of_the_task_posterior():
    from scipy.stats import entropy

    rng = np.random.default_rng(7)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    for n_obs in (25, 40, 60):
        rec = model.recognise(t[:n_obs], y[:n_obs])
        p = np.sort(rec.posterior)[::-1]
        assert rec.margin == pytest.approx(p[0] - p[1], abs=1e-15)
        assert rec.entropy == pytest.approx(entropy(rec.posterior), rel=1e-12, abs=1e-300)
        assert 0.0 <= rec.entropy <= np.log(3) + 1e-12
    # limit cases: one certain task, and a uniform posterior
    certain = type(rec)(rec.tasks, np.array([0.0, 1.0, 0.0]), rec.log_evidence, rec.durations)
    assert certain.entropy == 0.0 and certain.margin == 1.0
    flat = type(rec)(rec.tasks, np.full(3, 1 / 3), rec.log_evidence, rec.durations)
    assert flat.entropy == pytest.approx(np.log(3)) and flat.margin == 0.0


def test_onset_likelihood_is_the_log_normal_of_the_wait():
    from scipy.stats import lognorm

    j = OnsetDurationPrior.fit([0.1, 0.2, 0.4, 0.25], [0.5, 1.0, 2.0, 0.9])
    (m0, _), ((c00, _), _) = j.mean, j.cov
    sd = np.sqrt(c00)
    for onset in (0.05, 0.2, 0.7):
        ref = lognorm.logpdf(onset, s=sd, scale=np.exp(m0))
        assert j.onset_log_likelihood(onset, 1.0) == pytest.approx(ref, rel=1e-12)
    # not started yet after t_last: the probability that the wait is longer
    assert j.onset_log_likelihood(None, 0.3) == pytest.approx(
        lognorm.logsf(0.3, s=sd, scale=np.exp(m0)), rel=1e-12
    )


def test_onset_evidence_adds_the_wait_likelihood_of_each_task():
    rng = np.random.default_rng(8)
    demos, times = dataset(rng, n=5)
    params = dict(n_basis=6, noise=1e-4, onset_threshold=0.005, onset_prior=True)
    plain = IntentionModel(**params).fit(demos, times)
    with_wait = IntentionModel(**params, onset_evidence=True).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.3, rng=rng)
    for n_obs in (20, 45):  # before and after the onset
        a = plain.recognise(t[:n_obs], y[:n_obs])
        b = with_wait.recognise(t[:n_obs], y[:n_obs])
        onset = a.durations["a"].onset if n_obs == 45 else None
        for i, k in enumerate(plain.tasks_):
            prior = plain.duration_priors_[k]
            expected = prior.onset_log_likelihood(onset, t[n_obs - 1] - t[0])
            assert expected != 0.0
            assert b.log_evidence[i] - a.log_evidence[i] == pytest.approx(expected, abs=1e-9)


def test_onset_offsets_average_the_evidence_over_the_offsets():
    rng = np.random.default_rng(9)
    demos, times = dataset(rng, n=5)
    params = dict(n_basis=6, noise=1e-4, onset_threshold=0.005)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    t, y = t[:45], y[:45]

    def rec(offsets):
        return IntentionModel(**params, onset_offsets=offsets).fit(demos, times).recognise(t, y)

    base, zero, twice = rec(None), rec((0.0,)), rec((0.0, 0.0))
    for r in (zero, twice):  # the detected onset alone: the plain model
        np.testing.assert_allclose(r.log_evidence, base.log_evidence, rtol=1e-12)
        np.testing.assert_allclose(r.posterior, base.posterior, rtol=1e-10, atol=1e-15)
    early, late, both = rec((-0.04,)), rec((0.03,)), rec((-0.04, 0.03))
    expected = np.logaddexp(early.log_evidence, late.log_evidence) - np.log(2)
    np.testing.assert_allclose(both.log_evidence, expected, rtol=1e-12)
    assert not np.allclose(early.log_evidence, late.log_evidence)  # the offsets matter
    # durations from each task's most likely offset
    for i, k in enumerate(both.tasks):
        pick = early if early.log_evidence[i] >= late.log_evidence[i] else late
        assert both.durations[k].onset == pytest.approx(pick.durations[k].onset)


def test_adaptive_grid_with_few_candidates_is_the_exhaustive_one():
    rng = np.random.default_rng(10)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, onset_threshold=0.005, n_durations=12)
    model.fit(demos, times)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    ref = model.recognise(t[:40], y[:40])
    model.grid_search = "adaptive"
    for stride in (1, 6, 100):  # no coarse pass: every allowed candidate is evaluated
        model.adaptive_stride = stride
        r = model.recognise(t[:40], y[:40])
        np.testing.assert_array_equal(r.log_evidence, ref.log_evidence)
    model.grid_search = "coarse"
    with pytest.raises(ValueError, match="grid_search must be 'exhaustive' or 'adaptive'"):
        model.recognise(t[:40], y[:40])


def test_forcing_an_unknown_task_is_refused():
    demos, times = dataset(np.random.default_rng(11), n=3)
    model = IntentionModel(n_basis=6, noise=1e-4).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8)
    with pytest.raises(ValueError, match=r"unknown task 'z'; tasks are \('a', 'b', 'c'\)"):
        model.predict(t[:20], y[:20], task="z")
    assert model.predict(t[:20], y[:20], task="c").task == "c"


@pytest.mark.parametrize(
    ("relative_to_start", "post_tol", "mean_tol"),
    [(True, 1e-10, 1e-12), (False, 1e-3, 1e-5)],
)
def test_moving_the_frame_moves_the_prediction(relative_to_start, post_tol, mean_tol):
    """Translation equivariance: shifting demonstrations and observations by 1 m per axis.

    Displacements from the start are exactly equivariant. Absolute positions are only nearly
    so: the per-demonstration ridge pulls the weights toward zero, not toward the start, and a
    1 m offset must move the posterior by less than 1e-3 and the predicted mean by less than
    10 µm.
    """
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=6)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    shift = np.array([1.0, -1.0, 1.0])
    out = []
    for off in (np.zeros(3), shift):
        moved = {k: [d + off for d in v] for k, v in demos.items()}
        model = IntentionModel(n_basis=8, noise=1e-5, relative_to_start=relative_to_start)
        model.fit(moved, times)
        rec = model.recognise(t[:35], y[:35] + off)
        out.append((rec.posterior, model.predict(t[:35], y[:35] + off).mean - off))
    assert out[0][0].argmax() == 1  # goal b, recognised in both frames
    np.testing.assert_allclose(out[1][0], out[0][0], atol=post_tol)
    np.testing.assert_allclose(out[1][1], out[0][1], atol=mean_tol)
    assert not np.allclose(out[0][0], out[0][0].max())  # a real decision, not a flat posterior


@pytest.mark.parametrize("mixture", [False, True])
def test_prediction_times_are_in_the_time_base_of_the_observations(mixture):
    """Stamping the observed block 5 s later moves the predicted times, end and onset by 5 s.

    The posterior, the predicted positions and the per-task duration estimates (counted from
    the first observed sample) do not move. Negative control: the unshifted prediction's
    times are not the shifted ones.
    """
    rng = np.random.default_rng(1)
    demos, times = dataset(rng, n=6)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    model = IntentionModel(n_basis=8, noise=1e-5).fit(demos, times)
    call = model.predict_mixture if mixture else model.predict
    a, b = call(t[:35], y[:35]), call(t[:35] + 5.0, y[:35])
    np.testing.assert_allclose(b.times, a.times + 5.0, rtol=0, atol=1e-12)
    assert b.times[0] == pytest.approx(t[34] + 5.0, abs=1e-12)
    assert b.end_time == pytest.approx(a.end_time + 5.0, abs=1e-12)
    assert b.onset == pytest.approx(a.onset + 5.0, abs=1e-12)
    np.testing.assert_allclose(b.mean, a.mean, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.recognition.posterior, a.recognition.posterior, atol=1e-12)
    for task in model.tasks_:
        da, db = a.recognition.durations[task], b.recognition.durations[task]
        assert db.onset == pytest.approx(da.onset, abs=1e-12)
        assert db.duration == pytest.approx(da.duration, abs=1e-12)
    assert not np.allclose(a.times, b.times)


@pytest.mark.parametrize("tau", [None, 0.05])
def test_block_likelihood_equals_scipy_with_the_dense_covariance(tau):
    """The evidence at a known duration is N(y; Phi mu, Phi Sigma Phi^T + R) (issue 4, item 4).

    White noise (``tau`` None, R = r I) or Ornstein-Uhlenbeck noise, R[s, t] = r exp(-|t_s -
    t_t| / tau) per dimension, which the model whitens as an AR(1) process: exact also for
    irregular time stamps (two samples are dropped below).
    """
    from scipy.stats import multivariate_normal

    from predictor.basis import block_design

    rng = np.random.default_rng(3)
    demos, times = dataset(rng, n=5, onset=0.0)
    t, y = reach(GOALS["a"], 0.8, rng=rng)
    keep = np.r_[0:10, 12:20, 21:30]
    t, y, duration = t[keep], y[keep], 0.85
    model = IntentionModel(
        n_basis=6, noise=1e-4, noise_time_constant=tau, onset_threshold=None,
        relative_to_start=False,
    ).fit(demos, times)  # fmt: skip
    ll = model.with_known_duration(duration, duration_prior=False).recognise(t, y).log_evidence
    k = np.eye(t.size) if tau is None else np.exp(-np.abs(t[:, None] - t[None, :]) / tau)
    for got, task in zip(ll, model.tasks_, strict=True):
        promp = model.promps_[task]
        phi = block_design(promp.design(np.minimum(t / duration, 1.0)), 3)
        noise = np.kron(np.diag(np.broadcast_to(model._noise(task), 3)), k)
        cov = phi @ promp.weight_cov_ @ phi.T + noise
        ref = multivariate_normal(phi @ promp.weight_mean_, cov).logpdf(y.T.ravel())
        assert got == pytest.approx(ref, rel=1e-10, abs=1e-9)


def test_bayes_evidence_is_the_prior_weighted_sum_over_known_durations():
    """``bayes`` marginalises the duration: log sum_j p(y | T_j) w_j over the allowed grid.

    Brute force through an independent path: one model told each candidate duration in turn
    (a one-candidate grid), combined with the log-normal prior's cell masses on the geometric
    grid (density times T_j, normalised over the candidates the block allows).
    """
    from predictor.recognition import logsumexp

    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=5, onset=0.0)
    t, y = reach(GOALS["b"], 0.9, rng=rng)
    t, y = t[:60], y[:60]
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=None, relative_to_start=False, n_durations=12
    ).fit(demos, times)
    rec = model.recognise(t, y)
    grid = model.grid_
    allowed = grid >= t[-1] - t[0]  # the movement is not over yet
    assert 0 < allowed.sum() < grid.size  # the test covers the exclusion too
    for k, task in enumerate(model.tasks_):
        told = [model.with_known_duration(d, duration_prior=False) for d in grid[allowed]]
        ll = np.array([m.recognise(t, y).log_evidence[k] for m in told])
        logw = model.duration_priors_[task].logpdf(grid[allowed]) + np.log(grid[allowed])
        logw -= logsumexp(logw)
        evidence = logsumexp(ll + logw)
        assert rec.log_evidence[k] == pytest.approx(evidence, rel=1e-12, abs=1e-9)
        post = np.exp(ll + logw - evidence)
        est = rec.durations[task]
        np.testing.assert_allclose(np.exp(est.log_posterior[allowed]), post, atol=1e-12)
        assert est.duration_mean == pytest.approx(np.exp(post @ np.log(grid[allowed])))
        assert est.duration == grid[allowed][np.argmax(post)]
    assert rec.map_task == "b"
