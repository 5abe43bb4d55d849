"""Core ProMP: basis, learning, conditioning, likelihood (issue 4, items 1-4)."""

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from predictor.basis import RBFBasis, block_design
from predictor.promp import NotFittedError, ProMP, group_noise


def make_demos(rng, n=6, d=3, lengths=(40, 55, 70)):
    demos, times = [], []
    for i in range(n):
        k = lengths[i % len(lengths)]
        t = np.linspace(0, 1, k)
        amp = 1 + 0.2 * rng.standard_normal(d)
        y = np.stack([amp[j] * np.sin(np.pi * t * (j + 1) / 2) for j in range(d)], axis=1)
        y[:, -1] += 0.5 * y[:, 0]  # correlated dims
        demos.append(y + 1e-3 * rng.standard_normal(y.shape))
        times.append(t * (0.5 + 0.1 * i))
    return demos, times


def test_basis_normalised_and_2017_settings():
    b = RBFBasis(5, layout="2017")
    np.testing.assert_allclose(b.centers, [0, 0.2, 0.4, 0.6, 0.8])
    assert b.h == pytest.approx(1 / 25)
    phi = b(np.linspace(0, 1, 11))
    np.testing.assert_allclose(phi.sum(axis=1), 1.0)
    big = block_design(phi, 3)
    assert big.shape == (33, 15)
    np.testing.assert_array_equal(big[11:22, 5:10], phi)
    with pytest.raises(ValueError, match="layout"):
        RBFBasis(5, layout="foo")


def test_fit_shapes_and_pd_cov_with_two_demos():
    rng = np.random.default_rng(0)
    demos, times = make_demos(rng, n=2)
    m = ProMP(n_basis=8).fit(demos, times)
    assert m.weight_mean_.shape == (24,)
    assert m.weight_cov_.shape == (24, 24)
    assert np.all(np.linalg.eigvalsh(m.weight_cov_) > 0)
    np.testing.assert_allclose(m.durations_, [times[0][-1], times[1][-1]])


def test_fit_reproduces_mean_shape():
    rng = np.random.default_rng(1)
    demos, times = make_demos(rng, n=10)
    m = ProMP(n_basis=12).fit(demos, times)
    z = np.linspace(0, 1, 30)
    truth = np.mean([np.interp(z, np.linspace(0, 1, len(y)), y[:, 0]) for y in demos], axis=0)
    np.testing.assert_allclose(m.mean_trajectory(z)[:, 0], truth, atol=0.01)


@pytest.mark.parametrize(
    "bad, match",
    [
        ([np.zeros((10, 2))], "at least 2 demonstrations"),
        ([np.zeros((10, 2)), np.full((10, 2), np.nan)], "finite"),
        ([np.zeros((10, 2)), np.zeros((10, 3))], "dimensions"),
        ([np.zeros((10, 2)), np.zeros((1, 2))], "at least 2 samples"),
        ([np.zeros((10, 2)), np.zeros((0, 2))], "at least 2 samples"),
        ([np.ones((10, 2)), np.ones((10, 2))], "no variance"),
    ],
)
def test_fit_bad_input(bad, match):
    with pytest.raises(ValueError, match=match):
        ProMP(n_basis=4).fit(bad)


def test_unfitted_raises():
    with pytest.raises(NotFittedError, match="not fitted"):
        ProMP().mean_trajectory([0.0, 1.0])


def test_zero_noise_conditioning_reproduces_observations():
    rng = np.random.default_rng(2)
    demos, times = make_demos(rng)
    prior = ProMP(n_basis=8).fit(demos, times)
    mu0, cov0 = prior.weight_mean_.copy(), prior.weight_cov_.copy()
    z = np.array([0.1, 0.5, 0.9])
    y = np.array([[0.2, 0.1, 0.3], [0.8, 0.5, 1.0], [1.0, 0.9, 1.2]])
    post = prior.condition(z, y, noise=0.0)
    np.testing.assert_allclose(post.mean_trajectory(z), y, atol=1e-8)
    assert np.max(np.abs(post.cov_trajectory(z))) < 1e-8
    # the prior is untouched and the posterior is a new object
    assert post is not prior
    np.testing.assert_array_equal(prior.weight_mean_, mu0)
    np.testing.assert_array_equal(prior.weight_cov_, cov0)


def test_condition_forms_agree_and_subset_dims_predict_others():
    rng = np.random.default_rng(3)
    demos, times = make_demos(rng, n=12)
    prior = ProMP(n_basis=6).fit(demos, times)
    test = demos[0]
    z = np.linspace(0, 1, len(test))[:20]
    # observation-space form (few obs) vs information form (many obs) on the same data
    few = prior.condition(z[:4], test[:4], noise=1e-4)
    s = prior.sufficient_statistics(z[:4], test[:4], noise=1e-4)
    from predictor._linalg import posterior_from_stats

    mu, cov = posterior_from_stats(prior.weight_mean_, prior.weight_chol_, s["a"], s["b"])
    np.testing.assert_allclose(few.weight_mean_, mu, atol=1e-8)
    np.testing.assert_allclose(few.weight_cov_, cov, atol=1e-10)
    # observe dim 0 only: the correlated dim 2 must get closer to the truth than the prior
    post = prior.condition(z, test[:20, [0]], dims=[0], noise=1e-4)
    zz = np.linspace(0, 1, len(test))
    err_post = np.abs(post.mean_trajectory(zz)[:, 2] - test[:, 2]).mean()
    err_prior = np.abs(prior.mean_trajectory(zz)[:, 2] - test[:, 2]).mean()
    assert err_post < 0.7 * err_prior


def test_log_likelihood_matches_scipy():
    rng = np.random.default_rng(4)
    demos, times = make_demos(rng, n=8)
    model = ProMP(n_basis=5).fit(demos, times)
    z = np.array([0.0, 0.3, 0.35, 0.8])
    y = demos[1][[0, 10, 12, 30]][:, [0, 2]]
    noise = np.array([1e-3, 5e-3, 2e-2])
    ll = model.log_likelihood(z, y, dims=[0, 2], noise=noise)
    phi = block_design(model.design(z), 3)
    rows = np.r_[0:4, 8:12]
    big = phi[rows]
    cov = big @ model.weight_cov_ @ big.T + np.diag(np.repeat(noise[[0, 2]], 4))
    ref = multivariate_normal(big @ model.weight_mean_, cov).logpdf(y.T.ravel())
    assert ll == pytest.approx(ref, rel=1e-9, abs=1e-9)


def test_sample_statistics():
    rng = np.random.default_rng(5)
    demos, times = make_demos(rng, n=10)
    model = ProMP(n_basis=6).fit(demos, times)
    z = np.linspace(0, 1, 7)
    s = model.sample_trajectories(z, 4000, np.random.default_rng(0))
    np.testing.assert_allclose(s.mean(axis=0), model.mean_trajectory(z), atol=0.02)
    np.testing.assert_allclose(s.std(axis=0), model.std_trajectory(z), rtol=0.1, atol=1e-3)


def test_positions_predict_forces_with_group_noise():
    """Cross-dimension covariance: observing positions predicts a correlated force (item 3)."""
    rng = np.random.default_rng(0)
    demos = []
    for _ in range(12):
        t = np.linspace(0, 1, 60)
        amp = 1 + 0.3 * rng.standard_normal()
        pos = amp * np.sin(np.pi * t / 2)
        force = 20.0 * amp * t + 2.0 * rng.standard_normal(t.size)  # noisy force ~ amplitude
        demos.append(np.c_[pos, force])
    noise = group_noise(2, {"position": ([0], 1e-6), "force": ([1], 4.0)})
    prior = ProMP(n_basis=6, noise=noise).fit(demos)
    t = np.linspace(0, 1, 60)
    test_amp = 1.5
    post = prior.condition(t[:20], (test_amp * np.sin(np.pi * t / 2))[:20, None], dims=[0])
    err_post = abs(post.mean_trajectory([1.0])[0, 1] - 20.0 * test_amp)
    err_prior = abs(prior.mean_trajectory([1.0])[0, 1] - 20.0 * test_amp)
    assert err_post < 0.5 * err_prior  # seeded: 2.9 N against 9.2 N
    with pytest.raises(ValueError, match="belong to no group"):
        group_noise(3, {"position": ([0, 1], 1e-6)})
    with pytest.raises(ValueError, match="overlap"):
        group_noise(2, {"a": ([0, 1], 1.0), "b": ([1], 1.0)})


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"trajectories": np.zeros((10, 2))}, "wrap a single demonstration in a list"),
        ({"times": [np.linspace(0, 1, 40)]}, r"times must have one entry per demonstration \(6\)"),
        ({"dt": 0.0}, "dt must be a positive finite float, got 0.0"),
        ({"dt": float("nan")}, "dt must be a positive finite float"),
        ({"times": "short"}, r"times\[0\] must have 40 entries"),
        ({"times": "reversed"}, r"times\[0\] must be finite and strictly increasing"),
        ({"onsets": [0.0, 0.1]}, r"onsets must have shape \(6,\), got \(2,\)"),
        ({"ends": [0.3]}, r"ends must have shape \(6,\), got \(1,\)"),
        ({"onsets": [0.6] * 6}, "demonstration 0: expected 0 <= onset < end"),
        ({"ends": [9.0] * 6}, "demonstration 0: expected 0 <= onset < end"),
    ],
)
def test_fit_refuses_inconsistent_times_onsets_and_ends(kwargs, match):
    demos, times = make_demos(np.random.default_rng(2), n=6)
    args = {"trajectories": demos, "times": times, **kwargs}
    if isinstance(args["times"], str):
        t0 = times[0] if args["times"] == "reversed" else times[0][:-1]
        args["times"] = [t0[::-1] if args["times"] == "reversed" else t0, *times[1:]]
    if "dt" in kwargs:
        args["times"] = None
    with pytest.raises(ValueError, match=match):
        ProMP(n_basis=4).fit(args.pop("trajectories"), **args)


def test_bad_model_settings_and_query_dims():
    demos, times = make_demos(np.random.default_rng(3), n=4)
    with pytest.raises(ValueError, match="prior_strength must be > 0, got 0"):
        ProMP(n_basis=4, prior_strength=0).fit(demos, times)
    with pytest.raises(ValueError, match="quaternion_dims must be 4 column indices in"):
        ProMP(n_basis=4, quaternion_dims=(0, 1, 2)).fit(demos, times)
    m = ProMP(n_basis=4).fit(demos, times)
    z, y = np.linspace(0, 0.5, 5), demos[0][:5]
    for dims in ([], [0, 0, 1], [3]):
        with pytest.raises(ValueError, match=r"dims must be distinct indices in \[0, 3\)"):
            m.condition(z, y[:, : max(len(dims), 1)], dims=dims)
    with pytest.raises(ValueError, match="noise variances must be finite and >= 0"):
        m.condition(z, y, noise=-1.0)
    with pytest.raises(ValueError, match=r"phases must have one entry per observation \(5\)"):
        m.condition(z[:4], y)
    with pytest.raises(ValueError, match="at least one sample, got 0"):
        m.condition(z[:0], y[:0])


@pytest.mark.parametrize(
    ("noise", "match"),
    [
        (np.nan, r"noise variances must be finite and > 0, got nan"),
        (np.inf, r"noise variances must be finite and > 0, got inf"),
        (0.0, r"noise variances must be finite and > 0, got 0.0"),
        (-1.0, r"noise variances must be finite and > 0, got -1.0"),
        ([1e-3, np.nan, 1e-3], r"noise variances must be finite and > 0"),
        ([1e-3, 1e-3], r"noise must be None, one variance or 3 \(one per dimension\), got"),
        ([[1e-3] * 3], r"noise must be None, one variance or 3 .*shape \(1, 3\)"),
        ("loud", r"noise must be None, one variance or 3 \(one per dimension\), got 'loud'"),
    ],
)
def test_fit_refuses_a_bad_noise_hyperparameter(noise, match):
    """B8: NaN, inf, <= 0 or a wrong length fail at fit, naming what was expected."""
    demos, times = make_demos(np.random.default_rng(4), n=4)
    model = ProMP(n_basis=4, noise=noise)
    with pytest.raises(ValueError, match=match):
        model.fit(demos, times)
    assert not hasattr(model, "weight_mean_")  # nothing half fitted


def test_fit_accepts_none_one_or_d_noise_variances():
    demos, times = make_demos(np.random.default_rng(4), n=4)
    estimated = ProMP(n_basis=4).fit(demos, times).noise_  # None: from the residuals
    assert estimated.shape == (3,) and np.all(estimated > 0)
    np.testing.assert_array_equal(ProMP(n_basis=4, noise=2e-3).fit(demos, times).noise_, 2e-3)
    np.testing.assert_array_equal(ProMP(n_basis=4, noise=[2e-3]).fit(demos, times).noise_, 2e-3)
    per_dim = ProMP(n_basis=4, noise=np.array([1e-3, 2e-3, 3e-3])).fit(demos, times)
    np.testing.assert_array_equal(per_dim.noise_, [1e-3, 2e-3, 3e-3])


def test_learned_state_does_not_alias_the_callers_arrays():
    """D5: editing the demonstrations, times or onsets after fit changes nothing learned."""
    from predictor.promp import check_trajectories

    demos, times = make_demos(np.random.default_rng(5), n=4)
    onsets = np.full(4, 0.05)
    model = ProMP(n_basis=4).fit(demos, times, onsets=onsets)
    learned = {k: np.copy(v) for k, v in vars(model).items() if isinstance(v, np.ndarray)}
    ys, ts = check_trajectories(demos, times)
    for a in [*demos, *times, onsets]:
        a[...] = 0.0
    for k, v in learned.items():
        np.testing.assert_array_equal(getattr(model, k), v)
    # the validated copies that models keep as training data (IntentionModel.train_)
    assert all(np.any(y != 0) for y in ys) and all(np.any(t != 0) for t in ts)
    from predictor.recognition import IntentionModel

    demos, times = make_demos(np.random.default_rng(5), n=4)
    model = IntentionModel(n_basis=4, noise=1e-4, relative_to_start=False, onset_threshold=None)
    model.fit({"a": demos[:2], "b": demos[2:]}, {"a": times[:2], "b": times[2:]})
    kept = [np.copy(y) for y in model.train_["a"][0]]
    demos[0][...] = 0.0
    np.testing.assert_array_equal(model.train_["a"][0][0], kept[0])


def test_conditioning_equals_the_textbook_gaussian_formula():
    """Posterior weights: mu + S P^T (P S P^T + R)^-1 (y - P mu), S - S P^T (...)^-1 P S.

    Computed densely with numpy.linalg.solve on a small case (observing dims 0 and 2 of 3, with
    one noise variance per dimension), against both conditioning paths of the class.
    """
    rng = np.random.default_rng(6)
    demos, times = make_demos(rng, n=8)
    prior = ProMP(n_basis=5).fit(demos, times)
    z = np.array([0.05, 0.2, 0.45, 0.6])
    y = demos[3][[2, 8, 18, 25]][:, [0, 2]]
    noise = np.array([1e-3, 5e-3, 2e-2])
    big = block_design(prior.design(z), 3)[np.r_[0:4, 8:12]]
    r = np.diag(np.repeat(noise[[0, 2]], 4))
    mu, s = prior.weight_mean_, prior.weight_cov_
    gain = np.linalg.solve(big @ s @ big.T + r, big @ s).T
    want_mu = mu + gain @ (y.T.ravel() - big @ mu)
    want_cov = s - gain @ big @ s
    post = prior.condition(z, y, dims=[0, 2], noise=noise)
    np.testing.assert_allclose(post.weight_mean_, want_mu, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(post.weight_cov_, want_cov, rtol=1e-7, atol=1e-12)
    assert np.abs(post.weight_mean_ - mu).max() > 1e-3  # the observations moved the weights
