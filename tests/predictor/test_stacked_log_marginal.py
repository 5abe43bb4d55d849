"""Weight-space Gaussian algebra on stacks of blocks (a gap found by a mutation audit).

``log_marginal`` documents statistics of shape (..., P, P) but the default suite only calls
it with one block, through ``ProMP.log_likelihood``; the batched triangular solve behind it
was never run.
"""

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from predictor._linalg import log_marginal


def test_log_marginal_of_a_stack_of_blocks_is_each_blocks_gaussian_density():
    """log N(y_j; Phi_j mu, Phi_j Sigma Phi_j^T + r I) for three blocks in one call."""
    rng = np.random.default_rng(0)
    p, n, r = 4, 6, 0.05
    a_ = rng.normal(size=(p, p))
    sigma = a_ @ a_.T + 0.1 * np.eye(p)
    chol = np.linalg.cholesky(sigma)
    mu = rng.normal(size=p)
    phis = rng.normal(size=(3, n, p))
    ys = rng.normal(size=(3, n))
    a = np.swapaxes(phis, 1, 2) @ phis / r
    b = np.einsum("jnp,jn->jp", phis, ys) / r
    q = (ys**2).sum(axis=1) / r
    ll = log_marginal(mu, chol, a, b, q, n, n * np.log(r))
    assert ll.shape == (3,)
    for j in range(3):
        cov = phis[j] @ sigma @ phis[j].T + r * np.eye(n)
        want = multivariate_normal(phis[j] @ mu, cov).logpdf(ys[j])
        assert ll[j] == pytest.approx(want, rel=1e-10)
        one = log_marginal(mu, chol, a[j], b[j], q[j], n, n * np.log(r))
        assert one == pytest.approx(want, rel=1e-10)
