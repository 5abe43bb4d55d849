"""ProMP, basis, duration priors and marginals: contracts a mutation audit found unchecked.

A second mutation audit of ``predictor.promp``, ``predictor.duration``, ``predictor.marginal``
and ``predictor.basis`` (1,630 AST mutants, 1,191 run) left these behaviours untested: input
checks the docstrings promise, the hemisphere reference of quaternion demonstrations, the
read-only basis centres and limit cases of the duration priors.
"""

import re

import numpy as np
import pytest
from scipy.linalg import solve_triangular
from scipy.stats import lognorm

from predictor.basis import RBFBasis
from predictor.duration import LogNormalPrior, OnsetDurationPrior, detect_onset, duration_grid
from predictor.marginal import batched_log_marginal, stacked_log_marginal
from predictor.promp import NotFittedError, ProMP, check_trajectories, group_noise
from predictor.quaternion import normalise_quaternions


def _demos(rng, n=5, d=2, k=30):
    t = np.linspace(0.0, 1.0, k)
    out = []
    for _ in range(n):
        amp = 1 + 0.2 * rng.standard_normal(d)
        out.append(np.sin(np.pi * t)[:, None] * amp + 1e-3 * rng.standard_normal((k, d)))
    return out


# ---------------------------------------------------------------------------------- basis


def test_basis_centres_are_read_only():
    """``RBFBasis.centers`` is documented read-only: the array is shared between bases."""
    b = RBFBasis(5)
    with pytest.raises(ValueError, match="read-only"):
        b.centers[0] = 0.5
    np.testing.assert_array_equal(RBFBasis(5).centers, np.linspace(0.0, 1.0, 5))


def test_basis_needs_at_least_two_functions():
    with pytest.raises(ValueError, match="n_basis must be an integer >= 2, got 1"):
        RBFBasis(1)


@pytest.mark.parametrize("width", [0.0, -0.01, np.nan, np.inf])
def test_basis_refuses_a_width_that_is_not_a_positive_finite_variance(width):
    with pytest.raises(ValueError, match="width must be a positive finite float or None"):
        RBFBasis(5, width=width)


@pytest.mark.parametrize("z", [[0.1, 0.5, 0.9], [-1.5, 0.5, 2.5]], ids=["near", "far"])
def test_transposed_basis_is_written_into_out(z):
    """``out`` receives the result, also far from the centres (the max-subtracted evaluation)."""
    b = RBFBasis(10, width=1e-3)
    out = np.full((10, 3), np.nan)
    got = b.transposed(z, out=out)
    assert got is out
    np.testing.assert_allclose(out, b(z).T, atol=1e-12)


def test_a_batch_of_phase_rows_is_evaluated_row_by_row():
    """``z`` of shape (..., n): each row gives the basis of that row, also far from the centres."""
    b = RBFBasis(10, width=1e-3)
    z = np.array([[-1.5, 0.5, 0.7], [0.5, 1.7, 2.5]])
    phi = b(z)
    assert phi.shape == (2, 3, 10)
    for row, want in zip(z, phi, strict=True):
        np.testing.assert_allclose(want, b(row), atol=1e-12)
    np.testing.assert_allclose(phi.sum(axis=-1), 1.0)


# ---------------------------------------------------------------------------------- duration


def test_detect_onset_accepts_nested_lists():
    """``t`` and ``y`` are array-like: plain lists give the same onset as arrays."""
    t = np.arange(0.0, 0.5, 0.1)
    y = np.array([[0.0, 0.0], [0.0, 0.0], [0.01, 0.0], [0.05, 0.02], [0.1, 0.05]])
    want = detect_onset(t, y, threshold=0.03)
    assert want == pytest.approx(0.3)
    assert detect_onset(t.tolist(), y.tolist(), threshold=0.03) == want


def test_conditional_of_a_degenerate_joint_prior_is_a_proper_density():
    """Perfectly correlated (log onset, log T): the conditional variance c11 - c01^2/c00 is 0.

    The conditional must still be a log-normal density (finite everywhere, sigma > 0) centred
    on the regression line ``m1 + c01 / c00 (log onset - m0)``.
    """
    m0, m1 = np.log(0.2), np.log(0.9)
    j = OnsetDurationPrior((m0, m1), ((0.25, 0.5), (0.5, 1.0)))  # c11 - c01^2 / c00 == 0 exactly
    cond = j.conditional(0.3)
    assert cond.mu == pytest.approx(m1 + 0.5 / 0.25 * (np.log(0.3) - m0))
    assert cond.sigma > 0
    t = np.array([0.5, np.exp(cond.mu), 2.0])
    lp = cond.logpdf(t)
    assert np.all(np.isfinite(lp))
    np.testing.assert_allclose(lp, lognorm.logpdf(t, s=cond.sigma, scale=np.exp(cond.mu)))


def test_joint_prior_keeps_a_negative_correlation():
    """Shorter movements after longer waits: the covariance is still the sample covariance."""
    on = np.array([0.1, 0.25, 0.2, 0.4, 0.3])
    dur = np.array([1.3, 0.8, 1.2, 0.7, 0.9])
    j = OnsetDurationPrior.fit(on, dur)
    x = np.log(np.stack([on, dur]))
    assert -0.95 < np.corrcoef(x)[0, 1] < -0.5
    np.testing.assert_allclose(np.array(j.cov), np.cov(x), rtol=1e-12)


def test_log_normal_density_of_a_list_of_durations():
    p = LogNormalPrior(mu=np.log(0.8), sigma=0.3)
    np.testing.assert_allclose(p.logpdf([0.5, 1.2]), lognorm.logpdf([0.5, 1.2], s=0.3, scale=0.8))


@pytest.mark.parametrize(
    "onsets, durations",
    [
        ([0.1, 0.2], [0.8, 0.9, 1.0]),
        ([0.1, 0.2], [0.8, 0.0]),
        ([0.1, 0.2], [0.8, np.nan]),
        ([], []),
    ],
)
def test_joint_prior_refuses_unmatched_or_non_positive_durations(onsets, durations):
    with pytest.raises(ValueError, match="need matching positive onsets and durations"):
        OnsetDurationPrior.fit(onsets, durations)


def test_duration_grid_spans_the_training_range_with_at_least_two_candidates():
    grid = duration_grid([0.6, 1.2, 0.9], n=5, margin=1.5)
    np.testing.assert_allclose(grid, np.geomspace(0.4, 1.8, 5))
    for n in (0, 1):
        with pytest.raises(ValueError, match=f"at least 2 candidates, got {n}"):
            duration_grid([0.6, 1.2], n=n)


def test_an_onset_at_the_recording_start_gives_a_finite_joint_prior():
    """Onsets of 0 (``detect_onset`` clips at the recording start) are raised to ``min_onset``."""
    on, dur = [0.0, 0.1, 0.3, 0.2], [0.7, 0.9, 1.2, 1.0]
    j = OnsetDurationPrior.fit(on, dur)
    assert np.all(np.isfinite(j.mean)) and np.all(np.isfinite(j.cov))
    floored = OnsetDurationPrior.fit(on, dur, min_onset=0.05)
    assert floored.mean[0] == pytest.approx(np.mean(np.log([0.05, 0.1, 0.3, 0.2])))
    # an onset observed at 0 s: finite likelihood and a proper conditional prior
    assert np.isfinite(j.onset_log_likelihood(0.0, t_last=0.3))
    cond = j.conditional(0.0)
    assert np.isfinite(cond.mu) and np.isfinite(cond.sigma) and cond.sigma > 0


def test_joint_prior_of_three_demonstrations_has_their_correlation():
    """From three demonstrations on, the covariance is the sample one (correlation included)."""
    on, dur = np.array([0.1, 0.2, 0.4]), np.array([0.7, 1.1, 1.0])
    x = np.log(np.stack([on, dur]))
    assert abs(np.corrcoef(x)[0, 1]) < 0.95
    np.testing.assert_allclose(np.array(OnsetDurationPrior.fit(on, dur).cov), np.cov(x))


def test_log_normal_fit_refuses_durations_that_are_not_positive_and_finite():
    for bad in ([], [0.8, 0.0], [0.8, -1.0], [0.8, np.nan], [0.8, np.inf]):
        with pytest.raises(ValueError, match="durations must be positive and finite"):
            LogNormalPrior.fit(bad)


def test_log_normal_fit_of_one_duration_is_centred_on_it_with_the_floor():
    p = LogNormalPrior.fit([0.8], min_sigma=0.05)
    assert (p.mu, p.sigma) == (pytest.approx(np.log(0.8)), 0.05)


def test_equal_training_durations_give_a_proper_prior():
    """The default ``min_sigma`` floor: equal durations still give a finite density."""
    p = LogNormalPrior.fit([0.8, 0.8, 0.8])
    assert p.mu == pytest.approx(np.log(0.8)) and p.sigma > 0
    assert np.all(np.isfinite(p.logpdf([0.5, 0.8, 1.2])))


# ---------------------------------------------------------------------------------- promp input


def test_group_noise_is_the_per_dimension_vector_of_the_groups():
    noise = group_noise(
        5, {"position": ([0, 2], 1e-5), "wrench": (range(3, 5), 25.0), "x": ([1], 0.0)}
    )
    np.testing.assert_array_equal(noise, [1e-5, 0.0, 1e-5, 25.0, 25.0])


def test_group_noise_refuses_a_negative_or_non_finite_variance():
    for bad in (-1e-3, np.inf):
        with pytest.raises(ValueError, match="group 'wrench': variance must be finite and >= 0"):
            group_noise(4, {"position": ([0, 1], 1e-5), "wrench": ([2, 3], bad)})


def test_one_repeated_time_stamp_is_refused():
    """Time stamps must be strictly increasing: a single repeated stamp is enough to refuse."""
    rng = np.random.default_rng(0)
    demos = _demos(rng, n=3)
    times = [np.linspace(0.0, 1.0, 30) for _ in demos]
    times[1] = times[1].copy()
    times[1][10] = times[1][9]
    with pytest.raises(ValueError, match=r"times\[1\] must be finite and strictly increasing"):
        ProMP(n_basis=5).fit(demos, times)
    times[1][10] = np.nan  # one non-finite stamp
    with pytest.raises(ValueError, match=r"times\[1\] must be finite and strictly increasing"):
        ProMP(n_basis=5).fit(demos, times)


@pytest.mark.parametrize("shape", [(30, 2, 1), (2, 3, 4, 5)])
def test_arrays_of_more_than_two_dimensions_are_refused(shape):
    """Demonstrations and observed blocks have shape (n_samples, n_dims)."""
    rng = np.random.default_rng(0)
    demos = _demos(rng, n=3)
    with pytest.raises(ValueError, match=r"demonstration 1 must have shape \(n_samples, n_dims\)"):
        ProMP(n_basis=4).fit([demos[0], np.zeros(shape), demos[2]])
    model = ProMP(n_basis=4).fit(demos)
    with pytest.raises(ValueError, match=r"observations must have shape \(n_samples, n_dims\)"):
        model.log_likelihood(np.linspace(0, 1, shape[0]), np.zeros(shape))


def test_samples_are_one_hundredth_of_a_second_apart_by_default():
    """Without ``times`` nor ``dt`` the sampling period is 0.01 s."""
    rng = np.random.default_rng(0)
    demos = _demos(rng, n=3, k=30)
    np.testing.assert_allclose(ProMP(n_basis=4).fit(demos).durations_, 0.29)


def test_an_onset_at_the_end_of_the_movement_is_refused():
    """The phase divides by ``end - onset``: an onset equal to the end is refused."""
    rng = np.random.default_rng(0)
    demos = _demos(rng, n=3, k=30)
    ends = [0.2, 0.2, 0.2]
    with pytest.raises(ValueError, match="demonstration 0: expected 0 <= onset < end"):
        ProMP(n_basis=4).fit(demos, dt=0.01, onsets=ends, ends=ends)


def test_conditioning_refuses_a_negative_noise_variance():
    rng = np.random.default_rng(0)
    model = ProMP(n_basis=4).fit(_demos(rng))
    z = np.linspace(0.0, 0.3, 3)
    with pytest.raises(ValueError, match="noise variances must be finite and >= 0"):
        model.condition(z, model.mean_trajectory(z), noise=[-1e-4, 1e-4])


def test_check_trajectories_refuses_demonstrations_with_other_dimensions():
    with pytest.raises(ValueError, match=r"demonstration 1 must have 2 dimensions \(columns\)"):
        check_trajectories([np.zeros((5, 2)), np.zeros((5, 3))])


@pytest.mark.parametrize("dims", [[3, -1], [3, 4]], ids=["negative", "past the end"])
def test_group_noise_refuses_dimensions_outside_the_range(dims):
    want = re.escape(f"group 'wrench': dims must lie in [0, 4), got {dims}")
    with pytest.raises(ValueError, match=want):
        group_noise(4, {"position": ([0, 1, 2], 1e-5), "wrench": (dims, 25.0)})


def test_group_noise_names_the_dimensions_no_group_covers():
    """The message lists plain integers (not NumPy scalars)."""
    with pytest.raises(ValueError, match=r"^dims \[1, 3\] belong to no group$"):
        group_noise(4, {"a": ([0], 1e-5), "b": ([2], 25.0)})


@pytest.mark.parametrize("qdims", [(-1, 1, 2, 3), (1, 2, 3), (2, 3, 4, 5)])
def test_quaternion_dims_must_be_four_columns_of_the_demonstrations(qdims):
    rng = np.random.default_rng(0)
    demos = _quat_demos(rng, [_rot_x(0.1), _rot_x(0.2), _rot_x(0.3)], col0=1)
    with pytest.raises(ValueError, match=r"quaternion_dims must be 4 column indices in \[0, 5\)"):
        ProMP(n_basis=4, quaternion_dims=qdims).fit(demos)


@pytest.mark.parametrize("dims", [[0, -1], [0, 2], [1, 1], []])
def test_observed_dimensions_must_be_distinct_indices_of_the_model(dims):
    rng = np.random.default_rng(0)
    model = ProMP(n_basis=4).fit(_demos(rng))
    z = np.linspace(0.0, 0.3, 3)
    with pytest.raises(ValueError, match=r"dims must be distinct indices in \[0, 2\)"):
        model.condition(z, np.zeros((3, len(dims))), dims=dims)


def test_weight_space_statistics_refuse_a_zero_noise_variance():
    """``sufficient_statistics`` and ``log_likelihood`` divide by the noise: it must be > 0."""
    rng = np.random.default_rng(0)
    model = ProMP(n_basis=4).fit(_demos(rng))
    z = np.linspace(0.0, 0.3, 3)
    y = model.mean_trajectory(z)
    for call in (model.sufficient_statistics, model.log_likelihood):
        with pytest.raises(ValueError, match="weight-space statistics need noise variances > 0"):
            call(z, y, noise=[0.0, 1e-4])


def test_group_noise_refuses_overlapping_groups():
    with pytest.raises(ValueError, match=r"group 'b': dims \[1, 2\] overlap another group"):
        group_noise(3, {"a": ([0, 1], 1e-5), "b": ([1, 2], 25.0)})


def test_the_model_does_not_depend_on_the_clock_of_the_recordings():
    """Times relative to the first sample matter, not the absolute time stamps."""
    rng = np.random.default_rng(0)
    demos = _demos(rng, n=4, k=30)
    times = [np.linspace(0.0, 0.6 + 0.1 * i, 30) for i in range(4)]
    ref = ProMP(n_basis=5).fit(demos, times, onsets=[0.05] * 4)
    late = ProMP(n_basis=5).fit(demos, [t + 100.0 for t in times], onsets=[0.05] * 4)
    np.testing.assert_allclose(late.durations_, ref.durations_)
    np.testing.assert_allclose(late.weight_mean_, ref.weight_mean_)
    np.testing.assert_allclose(late.weight_cov_, ref.weight_cov_)


def test_two_samples_per_demonstration_are_enough():
    """Only demonstrations with fewer than two samples are refused."""
    demos = [np.array([[0.0], [1.0 + 0.1 * i]]) for i in range(3)]
    model = ProMP(n_basis=2).fit(demos, dt=0.5)
    np.testing.assert_allclose(model.durations_, 0.5)
    with pytest.raises(ValueError, match="demonstration 1 must have at least 2 samples"):
        ProMP(n_basis=2).fit([demos[0], demos[1][:1], demos[2]])


def test_a_dimension_the_basis_fits_exactly_keeps_a_positive_noise_variance():
    """A column that is zero in every demonstration has zero residual: the estimated noise is
    floored (``min_noise``) so that likelihoods of new blocks stay defined."""
    rng = np.random.default_rng(1)
    demos = [np.c_[d[:, 0], np.zeros(len(d))] for d in _demos(rng)]
    model = ProMP(n_basis=4).fit(demos)
    assert np.all(model.noise_ > 0)
    z = np.linspace(0.0, 0.5, 6)
    assert np.isfinite(model.log_likelihood(z, model.mean_trajectory(z)))


@pytest.mark.parametrize("noise", [0.0, [0.0, 1e-4]], ids=["all", "one dimension"])
def test_zero_noise_conditioning_on_more_observations_than_weights_is_refused(noise):
    """Zero noise is allowed for at most M * D scalar observations; beyond, a clear error."""
    rng = np.random.default_rng(0)
    model = ProMP(n_basis=4).fit(_demos(rng))
    z = np.full(5, 0.5)  # 5 samples x 2 dims = 10 scalar observations > M * D = 8
    with pytest.raises(ValueError, match=r"degenerate: zero noise needs at most M \* D = 8"):
        model.condition(z, model.mean_trajectory(z), noise=noise)


_UNFITTED = {
    "mean_trajectory": lambda m: m.mean_trajectory([0.0, 1.0]),
    "cov_trajectory": lambda m: m.cov_trajectory([0.0, 1.0]),
    "std_trajectory": lambda m: m.std_trajectory([0.0, 1.0]),
    "sample_trajectories": lambda m: m.sample_trajectories([0.0, 1.0], 2, np.random.default_rng(0)),
    "log_likelihood": lambda m: m.log_likelihood([0.0, 1.0], np.zeros((2, 2))),
    "condition": lambda m: m.condition([0.0, 1.0], np.zeros((2, 2))),
    "sufficient_statistics": lambda m: m.sufficient_statistics([0.0, 1.0], np.zeros((2, 2))),
}


@pytest.mark.parametrize("call", _UNFITTED.values(), ids=_UNFITTED.keys())
def test_every_query_of_an_unfitted_model_raises_not_fitted(call):
    with pytest.raises(NotFittedError, match="not fitted"):
        call(ProMP(n_basis=4))


# ---------------------------------------------------------------------------------- quaternions


def _rot_x(angle):
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` about x."""
    return np.array([np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0])


def _quat_demos(rng, firsts, k=25, col0=0):
    demos = []
    for q0 in firsts:
        q = normalise_quaternions(q0 + 1e-3 * rng.standard_normal((k, 4)))
        pos = np.linspace(0, 0.1, k)[:, None] + 1e-3 * rng.standard_normal((k, 1))
        demos.append(np.hstack([q, pos]) if col0 == 0 else np.hstack([pos, q]))
    return demos


def test_quaternion_columns_may_start_at_column_zero():
    """``quaternion_dims`` are column indices in [0, D): the columns 0-3 are valid."""
    rng = np.random.default_rng(3)
    base = _rot_x(0.4)
    demos = _quat_demos(rng, [base, -base, base, -base])
    model = ProMP(n_basis=4, quaternion_dims=(0, 1, 2, 3)).fit(demos)
    mean_q = model.mean_trajectory(np.linspace(0, 1, 5))[:, :4]
    np.testing.assert_allclose(np.linalg.norm(mean_q, axis=1), 1.0)
    assert np.all(np.abs(mean_q @ base) > 0.99)


def test_every_demonstration_is_aligned_to_the_hemisphere_of_the_first():
    """One reference for all demonstrations: the first sample of the first demonstration.

    The demonstrations start at rotations of 0, 120 and 240 degrees about x: the third is
    within 90 degrees (in quaternion space) of the second but not of the first, so aligning
    each demonstration to its predecessor would give a different average.
    """
    rng = np.random.default_rng(4)
    firsts = [_rot_x(0.0), _rot_x(2 * np.pi / 3), _rot_x(4 * np.pi / 3)]
    demos = _quat_demos(rng, firsts, col0=1)
    model = ProMP(n_basis=4, quaternion_dims=(1, 2, 3, 4)).fit(demos)
    ref = demos[0][0, 1:]
    aligned = [np.sign(d[0, 1:] @ ref) * d[0, 1:] for d in demos]
    want = normalise_quaternions(np.mean(aligned, axis=0)[None])[0]
    got = model.mean_trajectory([0.0])[0, 1:]
    np.testing.assert_allclose(got, want, atol=2e-2)
    np.testing.assert_allclose(model.quaternion_reference_, ref)


def test_observed_quaternions_are_aligned_to_the_demonstrations_hemisphere():
    """q and -q are the same rotation: negating the observed quaternions changes nothing, also
    with the observed dimensions listed in another order."""
    rng = np.random.default_rng(5)
    base = _rot_x(0.4)
    demos = _quat_demos(rng, [_rot_x(0.4 + 0.05 * i) for i in range(5)], col0=1)
    model = ProMP(n_basis=4, quaternion_dims=(1, 2, 3, 4)).fit(demos)
    z = np.linspace(0.0, 0.4, 8)
    y = model.mean_trajectory(z) + 1e-3 * rng.standard_normal((8, 5))
    flipped = y.copy()
    flipped[:, 1:] *= -1
    kept = flipped.copy()
    ll = model.log_likelihood(z, y)
    assert model.log_likelihood(z, flipped) == pytest.approx(ll, rel=1e-9)
    order = [4, 0, 2, 1, 3]
    assert model.log_likelihood(z, flipped[:, order], dims=order) == pytest.approx(ll, rel=1e-9)
    post = model.condition(z, flipped[:, order], dims=order)
    np.testing.assert_allclose(post.weight_mean_, model.condition(z, y).weight_mean_, atol=1e-9)
    assert np.all(post.mean_trajectory([0.5])[0, 1:] @ base > 0.99)
    np.testing.assert_array_equal(flipped, kept)  # the caller's block is not aligned in place
    # observing the quaternion columns alone
    q_only = model.log_likelihood(z, y[:, 1:], dims=[1, 2, 3, 4])
    assert model.log_likelihood(z, flipped[:, 1:], dims=[1, 2, 3, 4]) == pytest.approx(q_only)


# ---------------------------------------------------------------------------------- marginal


def test_stacked_marginal_of_a_model_larger_than_one_chunk():
    """P = M * d = 260 weights: one augmented matrix exceeds the chunk budget of the batched
    factorisation; the stacked form must still equal the per-task reference."""
    rng = np.random.default_rng(0)
    m, d, n = 10, 26, 12
    p = m * d
    phi = RBFBasis(m)(np.linspace(0.0, 0.6, n))
    a = rng.normal(size=(p, p + 2))
    cov = a @ a.T / p + 1e-2 * np.eye(p)
    chol = np.linalg.cholesky(cov)
    mu = rng.normal(size=p)
    noise = rng.uniform(1e-3, 1e-2, size=d)
    y = rng.normal(size=(n, d))
    gram, cross, sumsq = (phi.T @ phi)[None], (phi.T @ y)[None], (y**2).sum(axis=0)
    want, _, _ = batched_log_marginal(mu, chol, gram, cross, sumsq, noise, n)
    li = solve_triangular(chol, np.eye(p), lower=True)
    sd = np.repeat(np.sqrt(noise), m)
    prec = (li.T @ li) * sd[:, None] * sd[None, :]
    bound = 1.0 / np.linalg.eigvalsh(prec)[0]
    got = stacked_log_marginal(
        prec[None], np.array([2.0 * np.log(np.diag(chol)).sum()]), mu[None], gram, cross,
        sumsq, noise[None], n, np.array([bound]),
    )  # fmt: skip
    assert got[0, 0] == pytest.approx(want[0], rel=1e-9)
