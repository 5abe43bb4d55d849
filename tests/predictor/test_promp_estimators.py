"""ProMP learning checked against the documented estimators (gaps found by a mutation audit).

The noise estimate (``noise=None``), the Normal-inverse-Wishart shrinkage target, the phase
clipping after an arrival (``ends``) and the quaternion hemisphere of the demonstrations were
not pinned by the default suite.
"""

import numpy as np
import pytest

from predictor.basis import RBFBasis
from predictor.promp import ProMP


def _basis_demos(rng, n_demos=6, n=200, m=6, d=2, sd=0.0):
    """Demonstrations that are exact combinations of the basis, plus white noise of std ``sd``."""
    t = np.linspace(0.0, 1.0, n)
    phi = RBFBasis(m)(t)
    demos = [
        phi @ rng.normal(size=(m, d)) + sd * rng.standard_normal((n, d)) for _ in range(n_demos)
    ]
    return demos, [t] * n_demos


def test_estimated_noise_is_the_mean_squared_residual_of_the_demonstrations():
    """noise=None: the per-dimension residual variance recovers the true noise variance."""
    rng = np.random.default_rng(0)
    sd = np.sqrt(np.array([1e-4, 4e-4]))
    clean, times = _basis_demos(rng)
    t = times[0]
    phi = RBFBasis(6)(t)
    noisy = [c + sd * rng.standard_normal(c.shape) for c in clean]
    model = ProMP(n_basis=6, noise=None).fit(noisy, times)
    # least squares with M = 6 parameters leaves (n - M) / n of the noise in the residuals
    expected = sd**2 * (t.size - 6) / t.size
    np.testing.assert_allclose(model.noise_, expected, rtol=0.1)
    # and it is exactly the mean squared residual of the per-demonstration fits
    res = [y - phi @ w.reshape(2, 6).T for y, w in zip(noisy, model.weights_, strict=True)]
    np.testing.assert_allclose(model.noise_, np.mean(np.concatenate(res) ** 2, axis=0), rtol=1e-10)


@pytest.mark.parametrize("n0", [1e-9, 1.0, 1e9])
def test_weight_covariance_is_the_normal_inverse_wishart_posterior_mean(n0):
    """Sigma_w = (n0 D0 + S) / (n0 + N), D0 = diag of the unbiased sample covariance.

    Limits: n0 -> 0 gives the maximum-likelihood covariance S / N, n0 -> inf the diagonal of
    the unbiased sample covariance.
    """
    rng = np.random.default_rng(1)
    demos, times = _basis_demos(rng, n_demos=5, n=60, m=4, d=2, sd=1e-3)
    model = ProMP(n_basis=4, prior_strength=n0).fit(demos, times)
    w = model.weights_
    n = w.shape[0]
    ml = np.cov(w, rowvar=False, bias=True)
    d0 = np.diag(np.diag(np.cov(w, rowvar=False, ddof=1)))
    want = (n0 * d0 + n * ml) / (n0 + n)
    np.testing.assert_allclose(model.weight_cov_, want, rtol=1e-9, atol=1e-14)
    if n0 > 1e6:
        np.testing.assert_allclose(model.weight_cov_, d0, rtol=1e-6, atol=1e-7)
    if n0 < 1e-6:
        np.testing.assert_allclose(model.weight_cov_, ml, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(model.weight_mean_, w.mean(axis=0))


def test_samples_after_the_arrival_sit_at_phase_one():
    """With ``ends`` the phase is clip((t - onset) / (end - onset), 0, 1) (equation (4) of [1]).

    Each demonstration's weights are then the ridge solution on the basis at those phases,
    computed densely here; a phase that runs past 1 during the wait at the goal would fit
    the wait with the basis' extrapolation instead.
    """
    rng = np.random.default_rng(2)
    m, ridge = 5, 1e-6
    demos, times, onsets, ends = [], [], [], []
    for _ in range(4):
        t = np.arange(0.0, 1.5, 0.01)
        on, end = rng.uniform(0.1, 0.2), rng.uniform(0.9, 1.1)
        s = np.clip((t - on) / (end - on), 0, 1)
        y = np.c_[10 * s**3 - 15 * s**4 + 6 * s**5, s**2] * rng.uniform(0.8, 1.2, 2)
        demos.append(y + 1e-3 * rng.standard_normal(y.shape))
        times.append(t)
        onsets.append(on)
        ends.append(end)
    model = ProMP(n_basis=m, ridge=ridge).fit(demos, times, onsets=onsets, ends=ends)
    for y, t, on, end, w in zip(demos, times, onsets, ends, model.weights_, strict=True):
        phi = RBFBasis(m)(np.clip((t - on) / (end - on), 0.0, 1.0))
        g = phi.T @ phi
        want = np.linalg.solve(g + ridge * np.trace(g) / m * np.eye(m), phi.T @ y)
        np.testing.assert_allclose(w, want.T.ravel(), rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(model.durations_, np.subtract(ends, onsets))
    np.testing.assert_allclose(model.end_dwells_, 1.49 - np.asarray(ends), atol=1e-9)


def test_a_dimension_that_never_varies_gets_the_floor_variance():
    """A dimension equal in every demonstration (a fixed coordinate) keeps Sigma_w PD.

    Its shrinkage target is floored at 1e-6 times the largest weight variance, so the model
    can still be fitted and conditioned; only demonstrations that are identical in every
    dimension are refused.
    """
    rng = np.random.default_rng(4)
    demos, times = _basis_demos(rng, n_demos=5, n=50, m=4, d=2, sd=1e-3)
    demos = [np.c_[y, np.full(len(y), 0.3)] for y in demos]  # dimension 2 never moves
    model = ProMP(n_basis=4, prior_strength=1.0).fit(demos, times)
    d0 = np.var(model.weights_, axis=0, ddof=1)
    floor = 1e-6 * d0.max()
    n = len(demos)
    np.testing.assert_allclose(np.diag(model.weight_cov_)[8:], floor / (1.0 + n), rtol=1e-6)
    assert np.linalg.eigvalsh(model.weight_cov_).min() > 0
    np.testing.assert_allclose(model.mean_trajectory(np.linspace(0, 1, 5))[:, 2], 0.3, atol=1e-5)


def test_trajectory_covariance_with_noise_is_the_observation_covariance():
    """cov_trajectory(include_noise=True) = Phi_t Sigma_w Phi_t^T + Sigma_y (the predictive
    covariance of an observation), from the dense block design."""
    from predictor.basis import block_design

    rng = np.random.default_rng(5)
    demos, times = _basis_demos(rng, n_demos=5, n=50, m=4, d=2, sd=1e-2)
    model = ProMP(n_basis=4, noise=[1e-3, 4e-3]).fit(demos, times)
    z = np.array([0.0, 0.37, 1.0])
    for i, zi in enumerate(z):
        big = block_design(model.design([zi]), 2)  # (D, D * M)
        want = big @ model.weight_cov_ @ big.T + np.diag([1e-3, 4e-3])
        np.testing.assert_allclose(model.cov_trajectory(z, include_noise=True)[i], want,
                                   rtol=1e-10, atol=1e-15)  # fmt: skip
        np.testing.assert_allclose(model.cov_trajectory(z)[i], want - np.diag([1e-3, 4e-3]),
                                   rtol=1e-10, atol=1e-15)  # fmt: skip


def test_samples_of_a_zero_noise_posterior_pass_through_the_observations():
    """Conditioning on exact observations leaves a singular weight covariance; its square root
    (the sampling factor) must still reproduce it, so every sample hits the observations."""
    rng = np.random.default_rng(6)
    demos, times = _basis_demos(rng, n_demos=6, n=40, m=5, d=2, sd=1e-3)
    prior = ProMP(n_basis=5).fit(demos, times)
    z = np.array([0.1, 0.45, 0.8])
    y = np.array([[0.2, -0.1], [0.5, 0.3], [-0.4, 0.6]])
    post = prior.condition(z, y, noise=0.0)
    root = post.weight_chol_
    np.testing.assert_allclose(root @ root.T, post.weight_cov_, atol=1e-10)
    samples = post.sample_trajectories(z, 200, np.random.default_rng(0))
    np.testing.assert_allclose(samples, np.broadcast_to(y, samples.shape), atol=1e-6)
