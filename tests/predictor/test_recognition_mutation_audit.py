"""Recognition behaviour that a mutation audit of ``predictor/recognition.py`` found untested.

Each test states the science or the documented behaviour: agreement with scipy on small cases,
invariances (the ``method`` argument equals the model's ``duration_method``), limit cases.
"""

import copy
import dataclasses

import numpy as np
import pytest
from scipy.special import logsumexp as scipy_logsumexp
from synthetic_reaches import GOALS, append_jump, dataset, farther_when_longer, reach

from predictor.promp import NotFittedError
from predictor.recognition import IntentionModel, logsumexp


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(11)
    demos, times = dataset(rng, n=5)
    return IntentionModel(n_basis=6, noise=1e-4, n_durations=16).fit(demos, times)


@pytest.mark.parametrize(
    "x",
    [
        [0.0, 1.0, -2.0],
        [-np.inf, 3.0, -np.inf],
        [-np.inf, -np.inf],
        [np.inf, 1.0],
        [-1e300, -1e300 + 1.0],
    ],
)
def test_logsumexp_agrees_with_scipy_including_infinite_entries(x):
    """log sum exp x, with -inf entries (zero weights) and the all -inf / +inf limits."""
    x = np.asarray(x, dtype=float)
    ref = scipy_logsumexp(x)
    got = logsumexp(x)
    if np.isfinite(ref):
        assert got == pytest.approx(ref, rel=1e-14)
    else:
        assert got == ref


def test_recognitions_and_predictions_are_immutable(model):
    """Recognition and Prediction are frozen records: a caller cannot rewrite a result."""
    rng = np.random.default_rng(2)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    pred = model.predict(t[:40], y[:40])
    with pytest.raises(dataclasses.FrozenInstanceError):
        pred.task = "b"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        pred.recognition.tasks = ()  # type: ignore[misc]


@pytest.mark.parametrize("method", ["mean", "model", "ml", "distance"])
def test_the_method_argument_equals_the_models_duration_method(model, method):
    """``recognise(method=m)`` on a ``bayes`` model is the model fitted with ``m``.

    The block lasts past the mean training duration (onset included), so that the point
    estimators ``mean`` and ``model`` may pick a candidate the block rules out, whose
    statistics the ``bayes`` path need not compute.
    """
    rng = np.random.default_rng(4)
    t, y = reach(GOALS["b"], 1.4, onset=0.2, rng=rng)
    t, y = t[:130], y[:130]
    other = copy.copy(model)
    other.duration_method = method
    got = model.recognise(t, y, method=method)
    ref = other.recognise(t, y)
    np.testing.assert_allclose(got.log_evidence, ref.log_evidence, rtol=1e-12)
    np.testing.assert_allclose(got.posterior, ref.posterior, atol=1e-12)
    for task in model.tasks_:
        assert got.durations[task].duration == ref.durations[task].duration


def test_an_unfitted_model_has_no_longest_block():
    with pytest.raises(NotFittedError):
        IntentionModel().longest_block()


def test_onset_dims_none_is_refused_at_fit():
    """``onset_dims=None`` is refused with the ValueError that names it.

    It was a TypeError from the onset detection, before the dims check that names it.
    """
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    with pytest.raises(ValueError, match="onset_dims"):
        IntentionModel(n_basis=5, onset_dims=None).fit(demos, times)


def test_bayes_evidence_under_correlated_noise_is_the_sum_over_known_durations():
    """With Ornstein-Uhlenbeck noise, ``bayes`` marginalises the duration over the grid too.

    A block long enough to rule out the shortest candidates: the evidence is log sum_j
    p(y | T_j) w_j over the allowed ones, each p(y | T_j) from a model told T_j (an
    independent path, a one-candidate grid), the weights the prior's cell masses.
    """
    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=5, onset=0.0)
    t, y = reach(GOALS["c"], 0.9, rng=rng)
    t, y = t[:75], y[:75]
    model = IntentionModel(
        n_basis=6, noise=1e-4, noise_time_constant=0.05, onset_threshold=None,
        relative_to_start=False, n_durations=10,
    ).fit(demos, times)  # fmt: skip
    grid = model.grid_
    allowed = grid >= t[-1] - t[0]
    assert 0 < allowed.sum() < grid.size
    rec = model.recognise(t, y)
    for k, task in enumerate(model.tasks_):
        told = [model.with_known_duration(d, duration_prior=False) for d in grid[allowed]]
        ll = np.array([m.recognise(t, y).log_evidence[k] for m in told])
        logw = model.duration_priors_[task].logpdf(grid[allowed]) + np.log(grid[allowed])
        logw -= logsumexp(logw)
        assert rec.log_evidence[k] == pytest.approx(logsumexp(ll + logw), rel=1e-10, abs=1e-8)


def test_a_max_dwell_longer_than_the_wait_keeps_every_sample(model):
    """``max_dwell`` keeps at most that many samples before the onset: all of a shorter wait."""
    rng = np.random.default_rng(8)
    t, y = reach(GOALS["c"], 0.8, onset=0.15, rng=rng)
    t, y = t[:50], y[:50]
    capped = copy.copy(model)
    capped.max_dwell = 40  # the wait is about 15 samples
    a, b = model.recognise(t, y), capped.recognise(t, y)
    np.testing.assert_allclose(b.log_evidence, a.log_evidence, rtol=1e-12)
    pa, pb = model.predict(t, y), capped.predict(t, y)
    np.testing.assert_allclose(pb.mean, pa.mean, rtol=1e-10, atol=1e-12)
    capped.max_dwell = 3  # now the first samples of the wait are left out
    assert not np.allclose(capped.recognise(t, y).log_evidence, a.log_evidence, rtol=1e-6)


def test_the_prediction_std_is_the_square_root_of_the_covariance_diagonal(model):
    rng = np.random.default_rng(9)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    for pred in (model.predict(t[:45], y[:45]), model.predict_mixture(t[:45], y[:45])):
        var = np.einsum("tii->ti", pred.cov)
        assert np.all(var > 0)
        np.testing.assert_allclose(pred.std, np.sqrt(var), rtol=1e-14)


def test_the_model_estimator_clips_its_duration_to_the_grid(model):
    """A displacement far faster than any training reach gives the shortest candidate."""
    rng = np.random.default_rng(10)
    t, y = reach(3 * np.asarray(GOALS["b"]), 0.3, onset=0.05, rng=rng)
    t, y = t[:25], y[:25]
    rec = model.recognise(t, y, method="model")
    grid = model.grid_
    for task in model.tasks_:
        est = rec.durations[task]
        assert grid[0] <= est.duration <= grid[-1]
        assert est.duration == est.duration_mean
    assert any(rec.durations[k].duration == grid[0] for k in model.tasks_)


def test_the_adaptive_grid_matches_the_exhaustive_one_when_candidates_are_ruled_out():
    """Coarse-to-fine ``bayes`` gives the exhaustive evidence also late in a movement.

    The block outlasts the shortest candidates: the prior mass is renormalised over the
    allowed ones in both searches, and the candidates the adaptive search interpolates lie
    more than ``adaptive_margin`` nats below the best.
    """
    rng = np.random.default_rng(12)
    demos, times = dataset(rng, n=5)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=30).fit(demos, times)
    t, y = reach(GOALS["a"], 0.85, onset=0.2, rng=rng)
    t, y = t[:90], y[:90]
    assert 8 < model.grid_[model.grid_ >= t[-1] - 0.2].size < model.grid_.size - 3
    ref = model.recognise(t, y)
    adaptive = copy.copy(model)
    adaptive.grid_search = "adaptive"
    got = adaptive.recognise(t, y)
    np.testing.assert_allclose(got.log_evidence, ref.log_evidence, rtol=0, atol=1e-6)
    for task in model.tasks_:
        assert got.durations[task].duration == ref.durations[task].duration
        assert got.durations[task].duration_mean == pytest.approx(
            ref.durations[task].duration_mean, rel=1e-6
        )


def reaches_of_durations(durations, rng):
    """One reach of each duration (after a 0.2 s wait) to every goal: demos and times."""
    demos, times = {}, {}
    for k, g in GOALS.items():
        pairs = [reach(np.asarray(g), d, onset=0.2, rng=rng) for d in durations]
        times[k], demos[k] = [p[0] for p in pairs], [p[1] for p in pairs]
    return demos, times


def test_speed_components_split_by_recording_length_whatever_the_order():
    """``n_components`` groups a task's demonstrations by speed, not by their order."""
    rng = np.random.default_rng(13)
    durations = rng.permutation(np.linspace(0.5, 1.3, 8))
    demos, times = reaches_of_durations(durations, rng)
    model = IntentionModel(
        n_basis=6, noise=1e-4, n_durations=16, n_components=2, min_component_demos=4
    ).fit(demos, times)
    for k in GOALS:
        fast, slow = model.promps_[f"{k}|0"], model.promps_[f"{k}|1"]
        assert fast.n_demos_ == slow.n_demos_ == 4
        assert fast.durations_.max() < slow.durations_.min()


def test_recognition_needs_the_onset_dims_when_it_detects_the_onset():
    rng = np.random.default_rng(14)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    one_dim = IntentionModel(n_basis=5, noise=1e-4, onset_dims=(1,))
    demos, times = dataset(np.random.default_rng(1), n=3)
    one_dim.fit(demos, times)
    with pytest.raises(ValueError, match="onset dims"):
        one_dim.recognise(t[:30], y[:30, [0, 2]], dims=[0, 2])


def test_a_prediction_made_after_the_predicted_end_stays_at_the_last_sample(model):
    """Told a duration the block already outlasts, the prediction spans no time."""
    rng = np.random.default_rng(15)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    t, y = t[:80] + 2.0, y[:80]
    told = model.with_known_duration(0.3)
    pred = told.predict(t, y)
    assert pred.end_time == pytest.approx(t[-1], abs=1e-12)
    np.testing.assert_allclose(pred.times, t[-1], rtol=0, atol=1e-12)
    assert pred.onset + 0.3 < t[-1]


def test_observed_dims_must_exist(model):
    rng = np.random.default_rng(16)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    with pytest.raises(ValueError, match="observed dims"):
        model.recognise(t[:20], y[:20], dims=[0, 1, 3])
    with pytest.raises(ValueError, match="observed dims"):
        model.predict(t[:20], y[:20, :1], dims=[model.n_dims_])


def test_a_demonstration_that_jumps_to_its_goal_lasts_two_samples():
    """With ``arrival_threshold`` the duration runs from the onset to the arrival, two samples
    at least: a reach that jumps to its goal in one sample does not get a zero duration."""
    rng = np.random.default_rng(17)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for i in range(4):
            dur = 0.6 + 0.1 * i
            t, y = reach(np.asarray(g), dur, onset=0.2, rng=rng)
            y = np.vstack([y, np.repeat(y[-1:], 20, axis=0)])
            demos[k].append(y)
            times[k].append(np.arange(len(y)) * 0.01)
    append_jump(demos, times, rng, n_samples=60, jump_at=30)
    model = IntentionModel(n_basis=6, noise=1e-4, arrival_threshold=0.01).fit(demos, times)
    pm = model.promps_["a"]
    assert pm.onsets_[-1] == pytest.approx(0.30)
    assert pm.durations_[-1] == pytest.approx(0.02)


def test_adaptive_search_with_few_candidates_evaluates_them_all():
    """With at most ``2 * adaptive_stride`` allowed candidates there is no coarse pass: the
    duration posterior is the exhaustive one even with a margin of 0 nats.

    A fast reach puts task c's best duration at the shortest candidate, so that a coarse pass
    (candidates 0, 6 and 11 of the 12) would leave the gap between 6 and 11 interpolated.
    """
    rng = np.random.default_rng(18)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=12).fit(demos, times)
    t, y = reach(GOALS["c"], 0.4, onset=0.2, rng=rng)
    ref = model.recognise(t[:40], y[:40])
    assert np.all(np.isfinite(ref.durations["c"].log_posterior))
    assert np.argmax(ref.durations["c"].log_posterior) < 3
    model.grid_search, model.adaptive_stride, model.adaptive_margin = "adaptive", 6, 0.0
    got = model.recognise(t[:40], y[:40])
    np.testing.assert_array_equal(got.log_evidence, ref.log_evidence)
    for task in model.tasks_:
        np.testing.assert_array_equal(
            got.durations[task].log_posterior, ref.durations[task].log_posterior
        )


def test_adaptive_search_refines_the_gaps_next_to_the_best_coarse_candidate():
    """Every candidate in the gaps next to the best coarse candidate (within 0 nats of the
    best), and the longest one, carry their exact likelihood: relative to the best, their log
    posterior is the exhaustive one."""
    rng = np.random.default_rng(19)
    demos, times = dataset(rng, n=5)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=40).fit(demos, times)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    t, y = t[:45], y[:45]
    ref = model.recognise(t, y)
    adaptive = copy.copy(model)
    adaptive.grid_search, adaptive.adaptive_stride, adaptive.adaptive_margin = "adaptive", 4, 0.0
    got = adaptive.recognise(t, y)
    for task in model.tasks_:
        lp_ref = ref.durations[task].log_posterior
        lp_got = got.durations[task].log_posterior
        cand = np.flatnonzero(np.isfinite(lp_ref))
        assert cand.size > 8
        coarse = sorted(set(range(0, cand.size, 4)) | {cand.size - 1})
        best = coarse[int(np.argmax(lp_ref[cand[coarse]]))]
        lo, hi = max(best - 4, 0), min(best + 4, cand.size - 1)
        near = cand[lo : hi + 1]
        np.testing.assert_allclose(
            lp_got[near] - lp_got[cand[best]], lp_ref[near] - lp_ref[cand[best]], atol=1e-9
        )
        # the longest allowed candidate is always among the coarse ones
        assert (cand.size - 1) % 4 != 0
        last = cand[-1]
        assert lp_got[last] - lp_got[cand[best]] == pytest.approx(
            lp_ref[last] - lp_ref[cand[best]], abs=1e-9
        )


def test_one_component_per_task_by_default():
    """Speed components are opt-in: by default each task has one ProMP, named as the task."""
    rng = np.random.default_rng(20)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=5, noise=1e-4, min_component_demos=2).fit(demos, times)
    assert model.components_ == model.tasks_
    assert all(w == 0.0 for w in model.component_log_weight_.values())


def test_noise_inflation_multiplies_the_noise_variances(model):
    """``noise_inflation`` c is the noise variance times c: the same evidence and prediction."""
    rng = np.random.default_rng(22)
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    t, y = t[:50], y[:50]
    inflated, scaled = copy.copy(model), copy.copy(model)
    inflated.noise_inflation = 9.0
    scaled.noise = 9.0 * model.noise
    a, b = inflated.recognise(t, y), scaled.recognise(t, y)
    np.testing.assert_allclose(a.log_evidence, b.log_evidence, rtol=1e-10)
    assert not np.allclose(a.log_evidence, model.recognise(t, y).log_evidence, rtol=1e-3)
    np.testing.assert_allclose(inflated.predict(t, y).cov, scaled.predict(t, y).cov, rtol=1e-8)


@pytest.mark.parametrize("method", ["ml", "distance"])
def test_point_estimators_never_pick_a_duration_the_block_rules_out(model, method):
    """Late in a reach to b, a duration shorter than the elapsed movement is ruled out for
    every task, also for a task (c) whose mean goes the other way, where predicting no
    movement at all would be closer to the block than any allowed candidate."""
    rng = np.random.default_rng(23)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    t, y = t[:95], y[:95]
    rec = model.recognise(t, y, method=method)
    elapsed = t[-1] - rec.durations["b"].onset
    assert model.grid_[0] < elapsed < model.grid_[-1]
    for task in model.tasks_:
        assert rec.durations[task].duration >= elapsed


def test_an_arrival_model_accepts_its_own_longest_demonstration():
    """With ``arrival_threshold`` the phase is clipped at 1 during the wait at the goal: a block
    as long as the longest training recording is explained (the error message says the block
    is "longer than any training demonstration can explain").

    ``longest_block`` was the onset plus the duration only, without the wait at the goal, and
    the model refused its own longest demonstration. Negative control: a block one sample
    longer than every training recording is still refused.
    """
    rng = np.random.default_rng(2)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(4):
            t, y = reach(np.asarray(g), np.exp(rng.normal(np.log(0.8), 0.15)), 0.2, rng=rng)
            hold = np.repeat(y[-1:], 30, axis=0)
            demos[k].append(np.vstack([y, hold + 2e-4 * rng.standard_normal(hold.shape)]))
            times[k].append(np.arange(len(demos[k][-1])) * 0.01)
    model = IntentionModel(n_basis=6, noise=1e-4, arrival_threshold=0.005).fit(demos, times)
    k, i = max(((k, i) for k in times for i in range(4)), key=lambda p: times[p[0]][p[1]][-1])
    assert model.longest_block() == pytest.approx(times[k][i][-1], abs=1e-12)
    assert model.recognise(times[k][i], demos[k][i]).map_task == k
    t_more = np.r_[times[k][i], times[k][i][-1] + 0.01]
    with pytest.raises(ValueError, match="longer than any training demonstration"):
        model.recognise(t_more, np.vstack([demos[k][i], demos[k][i][-1:]]))


def test_one_observed_dim_may_be_given_as_a_flat_array(model):
    """``y`` of shape (n,) for one observed dim is the column (n, 1): same prediction."""
    rng = np.random.default_rng(24)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    t, y = t[:40] + 1.0, y[:40] + np.array([0.3, -0.2, 0.1])  # start away from the origin
    flat = model.predict(t, y[:, 0], dims=[0])
    col = model.predict(t, y[:, :1], dims=[0])
    np.testing.assert_allclose(flat.mean, col.mean, rtol=1e-12)
    np.testing.assert_allclose(flat.goal_mean, col.goal_mean, rtol=1e-12)
    assert flat.mean[0, 0] == pytest.approx(y[-1, 0], abs=0.02)  # absolute coordinates


def test_the_documented_defaults():
    """The default model is the reported onset configuration (docs/predictor.md): M = 12,
    noise 1e-5 m^2, onset threshold 5 mm, ``bayes``, one component per task."""
    model = IntentionModel()
    assert model.n_basis == 12
    assert model.noise == 1e-5
    assert model.onset_threshold == 0.005
    assert model.duration_method == "bayes"
    assert model.n_components == 1
    assert model.noise_inflation == 1.0
    assert model.noise_time_constant is None


def test_arrival_durations_run_from_the_onset_to_the_arrival():
    """With ``arrival_threshold`` a demonstration's T runs from its onset (first sample farther
    than ``onset_threshold`` from the start) to its arrival: the first sample from which the
    hand stays within ``arrival_threshold`` of the final position (the last sample for a
    reach that is still moving, or for a hand that never moves)."""
    rng = np.random.default_rng(25)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(4):
            t, y = reach(np.asarray(g), rng.uniform(0.6, 1.0), rng.uniform(0.1, 0.3), rng=rng)
            y = np.vstack([y, np.repeat(y[-1:], 30, axis=0)])
            demos[k].append(y + 2e-4 * rng.standard_normal(y.shape))
            times[k].append(np.arange(len(y)) * 0.01)
    # a reach cut while the hand still moves fast: it arrives at its last sample
    t, y = reach(np.asarray(GOALS["a"]), 0.8, 0.2, rng=rng)
    demos["a"].append(y[:70])
    times["a"].append(t[:70])
    # a hand that never leaves the start (nor the arrival radius): T is the whole recording
    demos["b"].append(1e-4 * rng.standard_normal((50, 3)))
    times["b"].append(np.arange(50) * 0.01)
    model = IntentionModel(
        n_basis=6, noise=1e-4, onset_threshold=0.005, arrival_threshold=0.004
    ).fit(demos, times)
    for k in GOALS:
        for i, (t, y) in enumerate(zip(times[k], demos[k], strict=True)):
            y = y - y[0]
            moved = np.flatnonzero(np.linalg.norm(y, axis=1) > 0.005)
            onset = t[moved[0]] if moved.size else 0.0
            far = np.flatnonzero(np.linalg.norm(y - y[-1], axis=1) > 0.004)
            arrival = t[far[-1] + 1] if far.size else t[-1]
            assert model.promps_[k].onsets_[i] == pytest.approx(onset, abs=1e-12)
            assert model.promps_[k].durations_[i] == pytest.approx(arrival - onset, abs=1e-12)


def test_speed_components_are_cut_at_quantiles_of_the_log_length():
    """Three components of eight demonstrations: the terciles of the log recording length put
    three, two and three demonstrations in the fast, middle and slow components."""
    rng = np.random.default_rng(26)
    durations = rng.permutation(np.geomspace(0.5, 1.2, 8))
    demos, times = reaches_of_durations(durations, rng)
    model = IntentionModel(
        n_basis=5, noise=1e-4, n_durations=12, n_components=3, min_component_demos=2
    ).fit(demos, times)
    for k in GOALS:
        sizes = [model.promps_[f"{k}|{c}"].n_demos_ for c in range(3)]
        assert sizes == [3, 2, 3]
        w = [model.component_log_weight_[f"{k}|{c}"] for c in range(3)]
        np.testing.assert_allclose(np.exp(w), np.array(sizes) / 8)


def test_the_model_estimator_follows_the_speed_beyond_one_second():
    """The ``model`` estimator (alpha = 1 / T regressed on the displacement) gives longer
    durations to slower reaches, also past 1 s, in line with the ``bayes`` estimate."""
    rng = np.random.default_rng(27)
    demos, times = {}, {}
    for k, g in GOALS.items():
        pairs = [reach(np.asarray(g), d, onset=0.2, rng=rng) for d in np.linspace(0.9, 1.7, 6)]
        times[k], demos[k] = [p[0] for p in pairs], [p[1] for p in pairs]
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=20).fit(demos, times)
    estimates = []
    for dur in (1.0, 1.2, 1.4):
        t, y = reach(np.asarray(GOALS["b"]), dur, onset=0.2, rng=rng)
        n = int(np.searchsorted(t, 0.2 + 0.3 * dur))
        est = model.recognise(t[:n], y[:n], method="model").durations["b"].duration
        ref = model.recognise(t[:n], y[:n]).durations["b"].duration
        assert est == pytest.approx(ref, rel=0.15)
        estimates.append(est)
    assert estimates[0] < estimates[1] < estimates[2] < 0.8 * model.grid_[-1]
    assert estimates[2] > 1.0


def test_a_copy_told_the_duration_needs_a_fitted_model():
    with pytest.raises(NotFittedError):
        IntentionModel().with_known_duration(0.8)


@pytest.mark.parametrize("name", ["noise_time_constant", "onset_threshold", "arrival_threshold"])
@pytest.mark.parametrize("value", ["soon", [0.1, 0.2], -1.0, np.nan])
def test_positive_settings_refuse_what_is_not_a_positive_number(name, value):
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    with pytest.raises(ValueError, match=name):
        IntentionModel(n_basis=5, **{name: value}).fit(demos, times)


def test_a_told_duration_must_be_a_positive_number(model):
    for bad in ("long", None, 0.0, -0.5, np.inf):
        with pytest.raises(ValueError, match="duration must be a positive finite number"):
            model.with_known_duration(bad)


def test_a_mixture_prediction_needs_the_start_points_of_unobserved_relative_dims(model):
    """Like ``predict``, ``predict_mixture`` refuses an unobserved relative dim when the model
    has no training start points (a model file written before they were learned)."""
    rng = np.random.default_rng(28)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    old = copy.copy(model)
    del old.start_mean_, old.start_cov_
    with pytest.raises(ValueError, match="no training start points"):
        old.predict_mixture(t[:40], y[:40, 1:], dims=[1, 2])
    mix = old.predict_mixture(t[:40], y[:40])  # every relative dim observed: fine
    assert mix.task == "mixture"


def test_demonstrations_must_be_a_non_empty_mapping_of_tasks():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    for bad in ({}, list(demos.values()), demos["a"]):
        with pytest.raises(ValueError, match="non-empty mapping"):
            IntentionModel(n_basis=5).fit(bad)


def test_the_model_estimator_is_the_2017_regression_of_one_over_t_on_the_displacement():
    """``model`` (section 2.3.2 of Dermy et al. 2017): alpha = a + b delta, fitted on the
    distance delta each training demonstration travels during its first n samples; the
    duration of a block of n samples that travelled x is 1 / (a + b x), within the grid.

    Longer reaches travel farther here (goal scale ~ T^4), so b < 0 and a block that travels far
    gets a long duration: the expected values lie in the grid's top cell and beyond it.
    """
    rng = np.random.default_rng(30)
    demos, times = farther_when_longer(rng)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=16, onset_threshold=None)
    model.fit(demos, times)
    grid, n = model.grid_, 40
    for k in model.tasks_:
        disp = [np.linalg.norm(y[n - 1] - y[0]) for y in demos[k]]
        b, a = np.polyfit(disp, 1.0 / model.promps_[k].durations_, 1)
        assert b < 0
        t, y = reach(np.asarray(GOALS[k]), 1.0)
        t, y = t[:n], y[:n] / np.linalg.norm(y[n - 1] - y[0])  # travels 1 m, scaled below
        for target in (grid[8], 0.5 * (grid[-2] + grid[-1]), 1.5 * grid[-1]):
            x = (1.0 / target - a) / b
            est = model.recognise(t, x * y + 0.3, method="model").durations[k]
            expected = min(1.0 / (a + b * x), grid[-1]) if a + b * x > 0 else grid[-1]
            assert est.duration == pytest.approx(expected, rel=1e-9)


def test_the_mixture_onset_and_end_are_posterior_weighted(model):
    """``predict_mixture`` reports the posterior-weighted onset and end of the task
    predictions, in the time base of the observations."""
    rng = np.random.default_rng(31)
    g = 0.5 * (np.asarray(GOALS["a"]) + np.asarray(GOALS["c"]))
    t, y = reach(g, 0.8, onset=0.2, rng=rng)
    t, y = t[:45] + 7.0, y[:45]
    mix = model.predict_mixture(t, y)
    w = mix.recognition.posterior
    assert w.max() < 0.999
    parts = [model.predict(t, y, task=k) for k in model.tasks_]
    assert mix.onset == pytest.approx(w @ [p.onset for p in parts], rel=1e-12)
    assert mix.end_time == pytest.approx(w @ [p.end_time for p in parts], rel=1e-12)
    assert 7.0 < mix.onset < t[-1]


@pytest.mark.parametrize("dims", [[0, 1.5], [0.5], [[0, 1]]])
def test_recognition_dims_must_be_integer_indices(dims):
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    with pytest.raises(ValueError, match="recognition_dims"):
        IntentionModel(n_basis=5, recognition_dims=dims).fit(demos, times)


def test_before_the_onset_the_predicted_onset_is_the_typical_training_onset(model):
    """While the hand rests, the onset lies in the future: a prediction starts the movement at
    the median training onset of the task (or now, once the wait is longer than that)."""
    rng = np.random.default_rng(32)
    t, y = reach(GOALS["a"], 0.8, onset=0.5, rng=rng)
    rec = model.recognise(t[:6], y[:6])
    for task in model.tasks_:
        median = float(np.median(model.promps_[task].onsets_))
        assert t[5] < median
        assert rec.durations[task].onset == pytest.approx(median, abs=1e-12)
    pred = model.predict(t[:6] + 3.0, y[:6])
    assert pred.onset == pytest.approx(3.0 + np.median(model.promps_[pred.task].onsets_))
    late = model.recognise(t[:45], y[:45])  # still resting, after the typical onsets
    for task in model.tasks_:
        assert late.durations[task].onset == pytest.approx(t[44], abs=1e-12)


def test_recognition_dims_must_be_observed(model):
    rng = np.random.default_rng(33)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    picky = copy.copy(model)
    picky.recognition_dims = (0, 1, 2)
    with pytest.raises(ValueError, match="must be among the observed dims"):
        picky.recognise(t[:30], y[:30, :2], dims=[0, 1])


def test_tied_recording_lengths_still_give_components_of_two():
    """Tied lengths 0.5, 0.5, 0.5, 0.8, 1.1, 1.1 s: the terciles would leave a component with
    one demonstration, so the sorted demonstrations are cut into equal parts instead."""
    rng = np.random.default_rng(34)
    demos, times = {}, {}
    for k, g in GOALS.items():
        pairs = [reach(np.asarray(g), d, rng=rng) for d in (0.5, 1.1, 0.5, 0.8, 1.1, 0.5)]
        times[k], demos[k] = [p[0] for p in pairs], [p[1] for p in pairs]
    model = IntentionModel(
        n_basis=5, noise=1e-4, n_durations=12, n_components=3, min_component_demos=2
    ).fit(demos, times)
    for k in GOALS:
        assert [model.promps_[f"{k}|{c}"].n_demos_ for c in range(3)] == [2, 2, 2]
