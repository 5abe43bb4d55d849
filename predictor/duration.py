"""Time modulation: onset detection, duration priors and duration estimators.

The 2017 work rescales time with one factor alpha = s_bar / T per movement (equation (6) of
[1]) and estimates it from the first observed samples with four methods: the mean training
alpha, maximum likelihood over candidate alphas, minimum distance to the mean trajectory, and a
regression of alpha on the displacement during the first n_o samples. This module implements
them, on a grid of candidate durations, together with the Bayesian estimator used by default:
a posterior over the grid combining a log-normal prior fitted to the training durations with
the ProMP marginal likelihood of the observed block.

Human reaching movements start after a variable wait. When an onset threshold is set, the phase
is ``z = max(t - t_onset, 0) / T``: the wait and the movement duration are modelled separately
(two-parameter time warp), and only T is uncertain once the onset has been seen.

References
----------
.. [1] O. Dermy et al., "Prediction of intention during interaction with iCub with
   Probabilistic Movement Primitives", Frontiers in Robotics and AI 4:45, 2017.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DURATION_METHODS",
    "DurationEstimate",
    "LogNormalPrior",
    "OnsetDurationPrior",
    "detect_onset",
    "duration_grid",
    "fit_alpha_regression",
]

#: Valid names of the duration (time-modulation) estimators.
DURATION_METHODS: tuple[str, ...] = ("bayes", "mean", "ml", "distance", "model")


def check_method(name: str) -> str:
    """Return ``name`` if it is a valid estimator, else raise a ValueError listing them."""
    if name not in DURATION_METHODS:
        raise ValueError(f"unknown duration method {name!r}; valid methods are {DURATION_METHODS}")
    return name


def detect_onset(t: ArrayLike, y: ArrayLike, threshold: float, lead: float = 0.0) -> float | None:
    """Time at which the movement leaves its start point.

    Parameters
    ----------
    t : array-like, shape (n,)
        Time stamps relative to the start of the recording (s).
    y : array-like, shape (n, d)
        Positions (m).
    threshold : float
        Distance from the first sample (m) that marks the onset.
    lead : float
        Seconds subtracted from the crossing time (the movement starts slightly before the
        threshold is crossed).

    Returns
    -------
    onset : float or None
        Onset time (s), clipped at 0, or None if the threshold has not been crossed.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    dist = np.linalg.norm(y - y[0], axis=1)
    above = np.flatnonzero(dist > threshold)
    if above.size == 0:
        return None
    return max(float(t[above[0]]) - lead, 0.0)


@dataclass(frozen=True)
class LogNormalPrior:
    """Log-normal prior over durations fitted to training durations.

    Parameters
    ----------
    mu : float
        Mean of log T.
    sigma : float
        Standard deviation of log T.
    """

    mu: float
    sigma: float

    @classmethod
    def fit(cls, durations: ArrayLike, min_sigma: float = 0.05) -> LogNormalPrior:
        """Maximum-likelihood fit (sigma floored at ``min_sigma``).

        Parameters
        ----------
        durations : array-like, shape (N,)
            Positive training durations (s).
        min_sigma : float
            Floor on sigma (two or three durations can be almost equal).

        Returns
        -------
        prior : LogNormalPrior
        """
        d = np.asarray(durations, dtype=float).ravel()
        if d.size == 0 or np.any(~np.isfinite(d)) or np.any(d <= 0):
            raise ValueError(f"durations must be positive and finite, got {d}")
        logd = np.log(d)
        return cls(float(logd.mean()), float(max(logd.std(), min_sigma)))

    def logpdf(self, t: ArrayLike) -> NDArray[np.float64]:
        """Log density of durations t (s), shape like t."""
        t = np.asarray(t, dtype=float)
        z = (np.log(t) - self.mu) / self.sigma
        return -0.5 * z * z - np.log(t * self.sigma * np.sqrt(2 * np.pi))


@dataclass(frozen=True)
class OnsetDurationPrior:
    """Joint log-normal prior over the onset (wait) and the movement duration.

    ``(log t_onset, log T) ~ N(m, C)``. People who wait longer also tend to move slower
    (correlation 0.65-0.74 on the heights demonstrations), so once the onset has been observed
    the conditional prior ``p(T | t_onset)`` is much sharper than the marginal one.

    Parameters
    ----------
    mean : tuple of float
        Means of log onset and log T.
    cov : tuple of tuple of float
        2 x 2 covariance of (log onset, log T).
    """

    mean: tuple[float, float]
    cov: tuple[tuple[float, float], tuple[float, float]]

    @classmethod
    def fit(
        cls,
        onsets: ArrayLike,
        durations: ArrayLike,
        min_sigma: float = 0.05,
        min_onset: float = 0.01,
    ) -> OnsetDurationPrior:
        """Fit to training onsets and durations.

        Parameters
        ----------
        onsets : array-like, shape (N,)
            Onset times (s); values below ``min_onset`` are raised to it.
        durations : array-like, shape (N,)
            Movement durations after the onset (s).
        min_sigma : float
            Floor on both log standard deviations.
        min_onset : float
            Floor on the onsets (log of zero is undefined).

        Returns
        -------
        prior : OnsetDurationPrior
        """
        on = np.maximum(np.asarray(onsets, dtype=float).ravel(), min_onset)
        d = np.asarray(durations, dtype=float).ravel()
        if d.size == 0 or on.shape != d.shape or np.any(d <= 0) or np.any(~np.isfinite(d)):
            raise ValueError(
                f"need matching positive onsets and durations, got shapes {on.shape}, {d.shape}"
            )
        x = np.stack([np.log(on), np.log(d)])
        mean = x.mean(axis=1)
        cov = np.cov(x) if d.size > 1 else np.zeros((2, 2))
        sd = np.sqrt(np.maximum(np.diag(cov), min_sigma**2))
        corr = cov[0, 1] / np.sqrt(max(cov[0, 0] * cov[1, 1], 1e-300)) if d.size > 2 else 0.0
        corr = float(np.clip(corr, -0.95, 0.95))
        c = ((sd[0] ** 2, corr * sd[0] * sd[1]), (corr * sd[0] * sd[1], sd[1] ** 2))
        return cls((float(mean[0]), float(mean[1])), c)

    def onset_log_likelihood(self, onset: float | None, t_last: float) -> float:
        """Log density of an observed onset, or log P(onset > t_last) before the onset.

        Parameters
        ----------
        onset : float or None
            Observed onset (s), None if the movement has not started by ``t_last``.
        t_last : float
            Time of the last observed sample (s).

        Returns
        -------
        ll : float
        """
        from scipy.stats import norm

        m0, sd = self.mean[0], float(np.sqrt(self.cov[0][0]))
        if onset is None:
            return float(norm.logsf(np.log(max(t_last, 1e-3)), m0, sd))
        lo = np.log(max(onset, 1e-3))
        return float(norm.logpdf(lo, m0, sd) - lo)

    def conditional(self, onset: float | None) -> LogNormalPrior:
        """Log-normal prior of T given the onset (the marginal when ``onset`` is None)."""
        (m0, m1), ((c00, c01), (_, c11)) = self.mean, self.cov
        if onset is None:
            return LogNormalPrior(m1, float(np.sqrt(c11)))
        lo = np.log(max(onset, 1e-3))
        mu = m1 + c01 / c00 * (lo - m0)
        return LogNormalPrior(float(mu), float(np.sqrt(max(c11 - c01**2 / c00, 1e-6))))


def duration_grid(durations: ArrayLike, n: int = 60, margin: float = 1.5) -> NDArray[np.float64]:
    """Geometric grid of candidate durations covering the training range.

    Parameters
    ----------
    durations : array-like
        Training durations (s) of all tasks.
    n : int
        Number of candidates.
    margin : float
        The grid spans ``[min / margin, max * margin]``.

    Returns
    -------
    grid : ndarray, shape (n,)
    """
    d = np.asarray(durations, dtype=float).ravel()
    if n < 2:
        raise ValueError(f"the duration grid needs at least 2 candidates, got {n}")
    return np.geomspace(d.min() / margin, d.max() * margin, int(n))


def fit_alpha_regression(displacements: ArrayLike, durations: ArrayLike) -> tuple[float, float]:
    """Linear regression of alpha = 1 / T on the displacement of the first samples.

    The 2017 ``model`` estimator (section 2.3.2 of [1]): ``alpha = a + b * delta`` with delta
    the distance travelled during the first n_o samples of each training demonstration.

    Parameters
    ----------
    displacements : array-like, shape (N,)
        Displacement (m) of each training demonstration after n_o samples.
    durations : array-like, shape (N,)
        Durations (s) of the same demonstrations.

    Returns
    -------
    a, b : float
        Intercept and slope.
    """
    x = np.asarray(displacements, dtype=float).ravel()
    alpha = 1.0 / np.asarray(durations, dtype=float).ravel()
    if np.ptp(x) < 1e-12:
        return float(alpha.mean()), 0.0
    b, a = np.polyfit(x, alpha, 1)
    return float(a), float(b)


@dataclass(frozen=True)
class DurationEstimate:
    """Estimate of the movement duration of one task.

    Attributes
    ----------
    method : str
        Name of the estimator.
    duration : float
        Point estimate of the duration after the onset (s): MAP for ``bayes``.
    duration_mean : float
        Duration that predictions use (s after the onset; :attr:`end_time` adds the onset):
        for ``bayes`` the posterior mean of log T, exponentiated, or the MAP when the model's
        ``point_estimate`` is ``"map"``; the point estimate for the others.
    onset : float
        Onset time used (s after the start of the recording).
    grid : ndarray, shape (J,)
        Candidate durations.
    log_posterior : ndarray, shape (J,)
        Normalised log posterior over the grid (``bayes``), or the criterion for others.
    """

    method: str
    duration: float
    duration_mean: float
    onset: float
    grid: NDArray[np.float64]
    log_posterior: NDArray[np.float64]

    @property
    def end_time(self) -> float:
        """Predicted end of the movement (s after the start of the recording)."""
        return self.onset + self.duration_mean
