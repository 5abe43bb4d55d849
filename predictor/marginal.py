"""Marginal likelihood of an observed block over a grid of candidate durations.

For each candidate duration T_j the observed samples sit at phases ``z = (t - onset) / T_j``;
with a Gaussian weight prior ``w ~ N(mu, Sigma)`` per task and white observation noise ``R``
per dimension, the block's likelihood is ``N(y; Phi_j mu, Phi_j Sigma Phi_j^T + R)``
(equation (8) of [1] with the ProMP covariance included). These kernels evaluate it for many
(task, candidate) pairs from the grid's sufficient statistics ``phi^T phi`` (J, M, M),
``phi^T y`` (J, M, d) and ``sum y^2`` (d,), in weight space (Woodbury identity and matrix
determinant lemma), without forming an ``n x n`` matrix or an explicit inverse.

:func:`stacked_log_marginal` (and its pair form used by
:class:`~predictor.recognition.IntentionModel`) factorises one augmented matrix per pair;
:func:`batched_log_marginal` is the per-task form, kept as the reference the tests compare
with.

References
----------
.. [1] O. Dermy et al., "Prediction of intention during interaction with iCub with
   Probabilistic Movement Primitives", Frontiers in Robotics and AI 4:45, 2017.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ._linalg import _LOG_2PI, cholesky, workspace

__all__ = ["batched_log_marginal", "stacked_log_marginal"]

#: Bytes of augmented matrices factorised per call of the batched Cholesky in
#: stacked_log_marginal (small enough to stay in a core's cache while they are built).
_CHUNK_BYTES = 1 << 19


def batched_log_marginal(
    mu: NDArray[np.float64],
    chol: NDArray[np.float64],
    gram: NDArray[np.float64],
    cross: NDArray[np.float64],
    sumsq: NDArray[np.float64],
    noise: NDArray[np.float64],
    n_samples: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Log marginal likelihood of one block under one task for J candidate phase maps.

    The observation noise is diagonal with one variance per observed dimension, so
    ``A = Phi^T R^-1 Phi`` is block-diagonal with blocks ``G / r_d`` (``G = phi^T phi``);
    ``L^T A L`` is one stacked product.

    Parameters
    ----------
    mu : ndarray, shape (d * M,)
        Prior weight mean of the observed dimensions.
    chol : ndarray, shape (d * M, d * M)
        Cholesky factor of their prior weight covariance.
    gram : ndarray, shape (J, M, M)
        ``phi^T phi`` for each candidate.
    cross : ndarray, shape (J, M, d)
        ``phi^T y`` for each candidate.
    sumsq : ndarray, shape (d,)
        ``sum_t y_t^2`` per dimension.
    noise : ndarray, shape (d,)
        Observation noise variances.
    n_samples : int
        Number of observed time steps.

    Returns
    -------
    ll : ndarray, shape (J,)
        Log marginal likelihoods.
    c : ndarray, shape (J, dM, dM)
        Cholesky factors of ``B = I + L^T A L``.
    u : ndarray, shape (J, dM)
        Whitened innovations ``C^-1 L^T Phi^T R^-1 (y - Phi mu)``.
    """
    if np.ndim(mu) != 1:
        raise ValueError(f"mu must have shape (d * M,) (one task), got shape {np.shape(mu)}")
    n_cand, m = gram.shape[0], gram.shape[-1]
    d = noise.shape[0]
    p = m * d
    inv_sd = 1.0 / np.sqrt(noise)
    k_mat = chol * np.repeat(inv_sd, m)[:, None]  # rows of block k scaled by r_k^-1/2
    gk = np.concatenate([gram @ k_mat[k * m : (k + 1) * m] for k in range(d)], axis=1)
    # Augmented matrix [[B, v], [v^T, s]]: its Cholesky factor holds C (factor of B) and, in
    # its last row, u = C^-1 v; one factorisation gives the determinant and the Woodbury
    # quadratic form without a separate triangular solve.
    aug = np.empty((n_cand, p + 1, p + 1))
    aug[:, :p, :p] = k_mat.T @ gk  # sum_k L_k^T G L_k / r_k, shape (J, P, P)
    idx = np.arange(p)
    aug[:, idx, idx] += 1.0
    mus = mu.reshape(d, m)
    gmu = gram @ mus.T  # (J, M, d): G mu_k
    res = (cross - gmu) * inv_sd  # whitened Phi^T R^-1/2 (y - Phi mu), per block
    v = np.swapaxes(res, 1, 2).reshape(n_cand, p) @ k_mat  # L^T Phi^T R^-1 (y - Phi mu)
    r_r = ((sumsq - 2.0 * np.einsum("jmk,km->jk", cross, mus)
            + np.einsum("jmk,km->jk", gmu, mus)) / noise).sum(-1)  # fmt: skip
    aug[:, p, :p] = v
    aug[:, :p, p] = v
    # u^T u = v^T B^-1 v <= v^T v because B >= I, so this keeps the augmented matrix PD
    aug[:, p, p] = (v * v).sum(-1) + 1.0
    full = np.linalg.cholesky(aug)
    c = full[:, :p, :p]
    u = full[:, p, :p]
    # Woodbury for the quadratic form and the matrix determinant lemma for
    # log |Phi Sigma Phi^T + R| (see predictor._linalg)
    quad = r_r - (u * u).sum(-1)
    logdet = n_samples * np.log(noise).sum() + 2.0 * np.log(np.diagonal(c, axis1=-2, axis2=-1)).sum(
        -1
    )
    ll = -0.5 * (n_samples * d * _LOG_2PI + logdet + quad)
    return ll, c, u


def stacked_log_marginal(
    prec: NDArray[np.float64],
    logdet_sigma: NDArray[np.float64],
    mu: NDArray[np.float64],
    gram: NDArray[np.float64],
    cross: NDArray[np.float64],
    sumsq: NDArray[np.float64],
    noise: NDArray[np.float64],
    n_samples: int,
    bound: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Log marginal likelihood of one block for K tasks and J candidates in one factorisation.

    Same quantity as :func:`batched_log_marginal`, in the precision form: with
    ``S = diag(r_d^-1/2)`` per block, ``Sigma^-1 + A = S H S`` where
    ``H = S^-1 Sigma^-1 S^-1 + I_d (x) G``. ``S^-1 Sigma^-1 S^-1`` is precomputed per task, so
    building H for a candidate is an addition of its Gram matrix to the diagonal blocks (no
    matrix product), and one batched Cholesky factorisation of the stacked (K * J) augmented
    matrices ``[[H, g], [g^T, s]]`` gives every log-determinant and quadratic form:

    * ``log |Phi Sigma Phi^T + R| = n log|R_d| + log|Sigma| + log|H| - M sum_d log r_d``;
    * ``e^T (Phi Sigma Phi^T + R)^-1 e = e^T R^-1 e - g^T H^-1 g`` (Woodbury), with
      ``e = y - Phi mu`` and ``g = S^-1 Phi^T R^-1 e``.

    Parameters
    ----------
    prec : ndarray, shape (K, d * M, d * M)
        ``S^-1 Sigma^-1 S^-1`` of the observed dimensions of each task.
    logdet_sigma : ndarray, shape (K,)
        ``log |Sigma|`` of the same blocks.
    mu : ndarray, shape (K, d * M)
        Prior weight means.
    gram : ndarray, shape (J, M, M)
        ``phi^T phi`` per candidate.
    cross : ndarray, shape (J, M, d)
        ``phi^T y`` per candidate.
    sumsq : ndarray, shape (d,)
        ``sum_t y_t^2`` per dimension.
    noise : ndarray, shape (K, d)
        Observation noise variances.
    n_samples : int
        Number of observed time steps.
    bound : ndarray, shape (K,)
        ``1 / lambda_min`` of ``prec`` (or any larger number).

    Returns
    -------
    ll : ndarray, shape (K, J)
        Log marginal likelihoods.
    """
    n_tasks, n_cand = mu.shape[0], gram.shape[0]
    task_of = np.repeat(np.arange(n_tasks), n_cand)
    cand_of = np.tile(np.arange(n_cand), n_tasks)
    ll = _pair_log_marginal(
        prec, logdet_sigma, mu, gram, cross, sumsq, noise, n_samples, bound, task_of, cand_of
    )
    return ll.reshape(n_tasks, n_cand)


def _pair_log_marginal(
    prec: NDArray[np.float64],
    logdet_sigma: NDArray[np.float64],
    mu: NDArray[np.float64],
    gram: NDArray[np.float64],
    cross: NDArray[np.float64],
    sumsq: NDArray[np.float64],
    noise: NDArray[np.float64],
    n_samples: int,
    bound: NDArray[np.float64],
    task_of: NDArray[np.intp],
    cand_of: NDArray[np.intp],
) -> NDArray[np.float64]:
    """:func:`stacked_log_marginal` for (task, candidate) pairs sorted by task, (n_pairs,)."""
    n_tasks, m = mu.shape[0], gram.shape[-1]
    d = noise.shape[1]
    p = m * d
    n_pairs = task_of.size
    mus = mu.reshape(n_tasks, d, m)[task_of]  # (N, d, M)
    grams = gram[cand_of]  # (N, M, M)
    noise_p = noise[task_of]  # (N, d)
    gmu = np.matmul(mus, grams)  # (G mu_d)^T per pair (G symmetric), (N, d, M)
    crs = np.swapaxes(cross[cand_of], 1, 2)  # (N, d, M)
    # r^T R^-1 r with r = y - Phi mu
    r_r = (
        (sumsq[None] - 2.0 * np.einsum("nda,nda->nd", crs, mus)
         + np.einsum("nda,nda->nd", gmu, mus)) / noise_p
    ).sum(-1)  # fmt: skip
    # S^-1 Phi^T R^-1 e = (Phi^T y - G mu) / sqrt(r)
    g = (crs - gmu) * (1.0 / np.sqrt(noise_p))[:, :, None]
    g = g.reshape(n_pairs, p)
    # g^T H^-1 g <= g^T g / lambda_min(H) <= g^T g * bound (H >= S^-1 Sigma^-1 S^-1), so
    # this keeps the augmented matrix PD; the value of s does not change u = C^-1 g
    s_last = np.einsum("np,np->n", g, g) * bound[task_of] + 1.0
    uu = np.empty(n_pairs)
    logdet_h = np.empty(n_pairs)
    # the augmented matrices [[H, g], [g^T, s]], factorised in chunks that stay in a core's
    # cache, built in reused buffers (fresh pages for a few MB at every call cost more than
    # the factorisation, see predictor._linalg.workspace)
    chunk = max(1, _CHUNK_BYTES // (8 * (p + 1) ** 2))
    chunk = -(-n_pairs // -(-n_pairs // chunk))  # equal chunks
    starts = np.searchsorted(task_of, np.arange(n_tasks + 1))  # pairs sorted by task
    for a in range(0, n_pairs, chunk):
        b = min(a + chunk, n_pairs)
        aug = workspace("stacked_aug", (b - a, p + 1, p + 1))
        for t in range(n_tasks):
            lo, hi = max(starts[t], a), min(starts[t + 1], b)
            if hi > lo:
                aug[lo - a : hi - a, :p, :p] = prec[t]
        blocks = aug[:, :p, :p].reshape(b - a, d, m, d, m)
        for k in range(d):
            blocks[:, k, :, k, :] += grams[a:b]
        aug[:, p, :p] = g[a:b]
        aug[:, :p, p] = g[a:b]
        aug[:, p, p] = s_last[a:b]
        full = cholesky(aug, out=workspace("stacked_chol", aug.shape))
        u = full[:, p, :p]
        uu[a:b] = np.einsum("np,np->n", u, u)
        logdet_h[a:b] = 2.0 * np.log(np.diagonal(full[:, :p, :p], axis1=-2, axis2=-1)).sum(-1)
    quad = r_r - uu
    log_r = np.log(noise).sum(-1)  # (K,)
    logdet = ((n_samples - m) * log_r + logdet_sigma)[task_of] + logdet_h
    return -0.5 * (n_samples * d * _LOG_2PI + logdet + quad)
