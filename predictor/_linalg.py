"""Weight-space Gaussian algebra shared by the ProMP, the duration estimators and online use.

All functions work on the sufficient statistics of an observed block with a diagonal
observation noise ``R``:

* ``A = Phi^T R^-1 Phi``, shape (..., P, P)
* ``b = Phi^T R^-1 y``, shape (..., P)
* ``q = y^T R^-1 y``, shape (...,)
* ``n`` scalar observations and ``logdet_r = log|R|``

With the prior ``w ~ N(mu, Sigma)`` and ``Sigma = L L^T`` (Cholesky), the matrix
``B = I + L^T A L`` gives both the posterior over w and, through the matrix determinant lemma
and the Woodbury identity, the marginal likelihood ``N(y; Phi mu, Phi Sigma Phi^T + R)``
without ever forming the ``n x n`` matrix or an explicit inverse.
"""

from __future__ import annotations

import math
import threading
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

_LOG_2PI = float(np.log(2.0 * np.pi))

_CHOLESKY_LO: np.ufunc | None

try:  # the gufunc behind np.linalg.cholesky, which accepts an output array
    from numpy.linalg import _umath_linalg as _ul

    _CHOLESKY_LO = _ul.cholesky_lo
except (ImportError, AttributeError):  # pragma: no cover - other numpy layouts
    _CHOLESKY_LO = None

_WORKSPACE = threading.local()


def workspace(name: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """Uninitialised float array reused between calls of the same thread.

    Hot paths that allocate the same large temporaries at every call (a few hundred kB)
    otherwise pay for fresh zero-filled pages each time (glibc returns them to the system
    with ``mmap``/``trim``), which costs more than the arithmetic on them. The buffer of
    ``name`` is grown as needed and a view of the requested shape returned; a caller must
    not keep it across calls that use the same name.
    """
    bufs = _WORKSPACE.__dict__.setdefault("bufs", {})
    size = math.prod(shape)
    buf = bufs.get(name)
    if buf is None or buf.size < size:
        buf = bufs[name] = np.empty(max(size, 1))
    return buf[:size].reshape(shape)


def mixture_moments(
    weights: ArrayLike, means: ArrayLike, covs: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean and covariance of a Gaussian mixture (moment matching, law of total covariance).

    Parameters
    ----------
    weights : array-like, shape (K,)
        Mixture weights (summing to one).
    means : array-like, shape (K, ..., D)
        Component means.
    covs : array-like, shape (K, ..., D, D)
        Component covariances.

    Returns
    -------
    mean : ndarray, shape (..., D)
    cov : ndarray, shape (..., D, D)
    """
    w = np.asarray(weights, dtype=float)
    means, covs = np.asarray(means, dtype=float), np.asarray(covs, dtype=float)
    mean = np.tensordot(w, means, axes=1)
    dev = means - mean
    cov = np.tensordot(w, covs, axes=1) + np.einsum("k,k...i,k...j->...ij", w, dev, dev)
    return mean, cov


def _raise_not_pd(err: str, flag: int) -> None:
    raise np.linalg.LinAlgError("Matrix is not positive definite")


def cholesky(a: NDArray[np.float64], out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """Lower Cholesky factors of a stack of float64 matrices, optionally into ``out``.

    Same results and errors as ``np.linalg.cholesky`` (the same LAPACK call); ``out`` lets hot
    paths reuse a :func:`workspace` buffer.
    """
    if _CHOLESKY_LO is None or out is None:
        return cast("NDArray[np.float64]", np.linalg.cholesky(a))
    with np.errstate(
        call=_raise_not_pd, invalid="call", over="ignore", divide="ignore", under="ignore"
    ):
        return _CHOLESKY_LO(a, out=out, signature="d->d")


def _tri_solve(c: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Solve ``C x = v`` for lower-triangular C (batched, vectors in the last axis)."""
    if c.ndim == 2:
        return _trtrs(c, v)
    return cast("NDArray[np.float64]", np.linalg.solve(c, v[..., None])[..., 0])


def _trtrs(c: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``solve_triangular(c, v, lower=True)`` through LAPACK directly (a third of the cost)."""
    from scipy.linalg.lapack import dtrtrs

    x, info = dtrtrs(c, v, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular triangular factor (dtrtrs info {info})")
    return x


def weight_space_terms(
    mu: NDArray[np.float64],
    chol_sigma: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Cholesky factor of ``B = I + L^T A L`` and the whitened innovation.

    Parameters
    ----------
    mu : ndarray, shape (P,)
        Prior mean of the weights.
    chol_sigma : ndarray, shape (P, P)
        Lower Cholesky factor L of the prior covariance.
    a : ndarray, shape (..., P, P)
        ``Phi^T R^-1 Phi``.
    b : ndarray, shape (..., P)
        ``Phi^T R^-1 y``.

    Returns
    -------
    c : ndarray, shape (..., P, P)
        Lower Cholesky factor of B.
    u : ndarray, shape (..., P)
        ``C^-1 L^T (b - A mu)``.
    g : ndarray, shape (..., P)
        ``b - A mu = Phi^T R^-1 (y - Phi mu)``.
    """
    lt_a_l = np.swapaxes(chol_sigma, -1, -2) @ a @ chol_sigma
    p = mu.shape[-1]
    bmat = lt_a_l + np.eye(p)
    c = cast("NDArray[np.float64]", np.linalg.cholesky(bmat))
    g = b - np.einsum("...ij,j->...i", a, mu)
    v = np.einsum("ji,...j->...i", chol_sigma, g)  # L^T g
    u = _tri_solve(c, v)
    return c, u, g


def log_marginal(
    mu: NDArray[np.float64],
    chol_sigma: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    q: NDArray[np.float64] | float,
    n: int | NDArray[np.float64],
    logdet_r: NDArray[np.float64] | float,
) -> NDArray[np.float64]:
    """Log of ``N(y; Phi mu, Phi Sigma Phi^T + R)`` from sufficient statistics.

    Parameters
    ----------
    mu : ndarray, shape (P,)
        Prior weight mean.
    chol_sigma : ndarray, shape (P, P)
        Lower Cholesky factor of the prior weight covariance.
    a, b : ndarray, shapes (..., P, P) and (..., P)
        Sufficient statistics ``Phi^T R^-1 Phi`` and ``Phi^T R^-1 y``.
    q : float or ndarray, shape (...)
        ``y^T R^-1 y``.
    n : int or ndarray
        Number of scalar observations.
    logdet_r : float or ndarray
        ``log |R|``.

    Returns
    -------
    ll : ndarray, shape (...)
        Log marginal likelihood.
    """
    c, u, g = weight_space_terms(mu, chol_sigma, a, b)
    # r^T R^-1 r with r = y - Phi mu, expanded in the sufficient statistics.
    r_r = q - 2.0 * (b @ mu) + np.einsum("...i,i->...", np.einsum("...ij,j->...i", a, mu), mu)
    # Woodbury: r^T (R + Phi Sigma Phi^T)^-1 r = r^T R^-1 r - u^T u.
    quad = r_r - np.einsum("...i,...i->...", u, u)
    # Determinant lemma: |R + Phi Sigma Phi^T| = |R| |I + L^T Phi^T R^-1 Phi L|.
    logdet = logdet_r + 2.0 * np.log(np.diagonal(c, axis1=-2, axis2=-1)).sum(axis=-1)
    return -0.5 * (n * _LOG_2PI + logdet + quad)


def posterior_from_stats(
    mu: NDArray[np.float64],
    chol_sigma: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Posterior mean and covariance of w in weight space (information form).

    Parameters
    ----------
    mu : ndarray, shape (P,)
        Prior weight mean.
    chol_sigma : ndarray, shape (P, P)
        Lower Cholesky factor of the prior covariance.
    a, b : ndarray, shapes (P, P) and (P,)
        Sufficient statistics of the observed block.

    Returns
    -------
    mean : ndarray, shape (P,)
        ``mu + Sigma_post Phi^T R^-1 (y - Phi mu)``.
    cov : ndarray, shape (P, P)
        ``Sigma_post = L B^-1 L^T = (L C^-T)(L C^-T)^T``.
    """
    c, u, _ = weight_space_terms(mu, chol_sigma, a, b)
    # L C^-T: solve C X^T = L^T for X^T.
    lct = _trtrs(c, chol_sigma.T).T
    mean = mu + lct @ u
    cov = lct @ lct.T
    return mean, 0.5 * (cov + cov.T)
