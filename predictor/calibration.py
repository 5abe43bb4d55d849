"""Calibrated task confidence: a posterior temperature fitted on the training demonstrations.

A white-noise likelihood at 100 Hz, or a noise level chosen on people more regular than the
ones met later, makes the task posterior over-confident, and a commit rule that declares a
task once its probability passes a threshold then declares wrong tasks (docs/predictor.md,
"The commit rule"). Tempering the task evidence,

    p_beta(k | y) = exp(beta l_k) / sum_j exp(beta l_j),    l_k = log p(y | k),

keeps the recognised task (the arg max does not depend on beta > 0) and rescales the
confidence: beta < 1 softens an over-confident posterior. :func:`fit_temperature` chooses
beta by the cross-validated log score of the true task on the training demonstrations only
(prefixes of every held-out demonstration at several observed fractions), where it is a
concave function of beta. :class:`~predictor.online.IntentionPredictor` applies it to its
commit rule (``temperature``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar
from scipy.special import log_softmax

from .recognition import _positive_finite
from .selection import inner_posteriors

__all__ = ["fit_temperature", "tempered_posterior", "tempered_log_score"]

#: Observed fractions of each held-out demonstration scored by :func:`fit_temperature`: the
#: online commit rule looks at every prefix, so the fit covers the whole movement.
DEFAULT_FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)


def _check_temperature(temperature: float) -> float:
    if not _positive_finite(temperature):
        raise ValueError(f"temperature must be a finite positive number, got {temperature!r}")
    return float(temperature)


def tempered_posterior(log_evidence: ArrayLike, temperature: float) -> NDArray[np.float64]:
    """Task posterior ``softmax(temperature * log_evidence)`` (uniform task prior).

    Parameters
    ----------
    log_evidence : array-like, shape (..., K)
        Log marginal likelihood of the observed block under each task.
    temperature : float
        Positive factor beta; 1 gives the model's posterior.

    Returns
    -------
    posterior : ndarray, shape (..., K)
    """
    beta = _check_temperature(temperature)
    return np.exp(log_softmax(beta * np.asarray(log_evidence, dtype=float), axis=-1))


def tempered_log_score(log_evidence: ArrayLike, truth: ArrayLike, temperature: float) -> float:
    """Mean log tempered posterior of the true task.

    Parameters
    ----------
    log_evidence : array-like, shape (n, K)
        Log evidences of n observed blocks.
    truth : array-like of int, shape (n,)
        Index of the true task of each block.
    temperature : float
        Positive factor beta.

    Returns
    -------
    float
    """
    beta = _check_temperature(temperature)
    ev = np.asarray(log_evidence, dtype=float)
    truth = np.asarray(truth, dtype=int)
    lp = log_softmax(beta * ev, axis=-1)
    return float(np.mean(lp[np.arange(truth.size), truth]))


def fit_temperature(
    params: Mapping,
    demos: Mapping[str, Sequence[ArrayLike]],
    times: Mapping[str, Sequence[ArrayLike]],
    n_folds: int = 5,
    fractions: Sequence[float] = DEFAULT_FRACTIONS,
    windows: Sequence[float] = (),
    bounds: tuple[float, float] = (1e-3, 10.0),
    rng: np.random.Generator | None = None,
) -> float:
    """Posterior temperature that maximises the cross-validated log score of the true task.

    Every demonstration is held out in turn (``n_folds`` folds per task), the model of
    ``params`` is fitted on the others and recognises its first samples at each observed
    fraction and window; beta maximises the mean of ``log p_beta(true task | block)`` over
    all those blocks (a concave function of beta, maximised in log beta).

    Parameters
    ----------
    params : mapping
        Keyword arguments of :class:`~predictor.recognition.IntentionModel`.
    demos : mapping of str to sequence of array-like, each shape (n_i, D)
        Training demonstrations per task (never the test ones).
    times : mapping of str to sequence of array-like, each shape (n_i,)
        Their time stamps (s).
    n_folds : int
        Inner folds.
    fractions, windows : sequence of float
        Observed fractions and time windows (s) scored.
    bounds : (float, float)
        Range of beta searched.
    rng : numpy.random.Generator, optional
        Fold assignment (default seeded with 0).

    Returns
    -------
    float
        The fitted temperature beta.
    """
    lo, hi = (float(b) for b in bounds)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise ValueError(f"bounds must satisfy 0 < low < high < inf, got {bounds!r}")
    ys = {k: [np.asarray(y, dtype=float) for y in v] for k, v in demos.items()}
    ts = {k: [np.asarray(t, dtype=float) for t in v] for k, v in times.items()}
    ev, truth = inner_posteriors(
        [dict(params)], ys, ts, n_folds, fractions, windows, rng, log_evidence=True
    )
    if truth.size == 0:
        counts = {k: len(v) for k, v in demos.items()}
        raise ValueError(
            "no held-out block to score: each inner fold needs 2 training demonstrations per "
            f"task and blocks shorter than the demonstration; got {n_folds} folds of "
            f"{counts} demonstrations"
        )
    ev = ev[:, 0]  # (n, K)
    res = minimize_scalar(
        lambda lb: -tempered_log_score(ev, truth, np.exp(lb)),
        bounds=(np.log(lo), np.log(hi)),
        method="bounded",
        options={"xatol": 1e-4},
    )
    return float(np.exp(res.x))
