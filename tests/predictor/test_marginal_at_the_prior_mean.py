"""Weight-space marginal likelihoods in limit cases the random comparisons never reach.

Found by a mutation audit of ``predictor.marginal``: the random cases of
``test_fast_marginal`` always have a non-zero innovation ``y - Phi mu``, so the constant that
keeps the augmented matrix ``[[B, v], [v^T, s]]`` positive definite when ``v = 0`` was never
exercised.
"""

import numpy as np
import pytest
from scipy.linalg import solve_triangular
from scipy.stats import multivariate_normal

from predictor.basis import RBFBasis, block_design
from predictor.marginal import batched_log_marginal, stacked_log_marginal


def _case(rng, d=2, m=4, n=9):
    basis = RBFBasis(m)
    phi = basis(np.sort(rng.uniform(0, 1, n)))
    a = rng.normal(size=(d * m, d * m + 2))
    cov = a @ a.T / (d * m) + 1e-3 * np.eye(d * m)
    noise = rng.uniform(1e-3, 1e-2, size=d)
    return phi, cov, noise


def test_an_observation_on_the_prior_mean_has_the_density_at_the_mode():
    """y = Phi mu exactly (zero innovation): log N(0; 0, Phi Sigma Phi^T + R), both forms."""
    rng = np.random.default_rng(0)
    d, m, n = 2, 4, 9
    phi, cov, noise = _case(rng, d, m, n)
    mu = np.zeros(d * m)
    y = np.zeros((n, d))
    big = block_design(phi, d)
    dense = big @ cov @ big.T + np.diag(np.repeat(noise, n))
    want = multivariate_normal(np.zeros(n * d), dense).logpdf(y.T.ravel())

    chol = np.linalg.cholesky(cov)
    gram, cross, sumsq = (phi.T @ phi)[None], (phi.T @ y)[None], (y**2).sum(axis=0)
    ll, _, u = batched_log_marginal(mu, chol, gram, cross, sumsq, noise, n)
    assert ll[0] == pytest.approx(want, rel=1e-10)
    np.testing.assert_array_equal(u, 0.0)

    li = solve_triangular(chol, np.eye(d * m), lower=True)
    sd = np.repeat(np.sqrt(noise), m)
    prec = (li.T @ li) * sd[:, None] * sd[None, :]
    logdet = 2.0 * np.log(np.diag(chol)).sum()
    bound = 1.0 / np.linalg.eigvalsh(prec)[0]
    ll2 = stacked_log_marginal(
        prec[None], np.array([logdet]), mu[None], gram, cross, sumsq, noise[None], n,
        np.array([bound]),
    )  # fmt: skip
    assert ll2[0, 0] == pytest.approx(want, rel=1e-10)
