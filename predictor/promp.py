"""Probabilistic Movement Primitive (ProMP) estimator.

``xi(t) = Phi(z(t)) w + eps`` with ``w ~ N(mu_w, Sigma_w)`` and ``eps ~ N(0, Sigma_y)``;
``Phi`` is block-diagonal over the D dimensions (normalised Gaussian RBFs of the phase z) and
``Sigma_w`` is a full covariance across dimensions, so that observing some dimensions
predicts the others.

References
----------
.. [1] O. Dermy, A. Paraschos, M. Ewerton, J. Peters, F. Charpillet, S. Ivaldi, "Prediction of
   intention during interaction with iCub with Probabilistic Movement Primitives",
   Frontiers in Robotics and AI 4:45, 2017.
.. [2] A. Paraschos, C. Daniel, J. Peters, G. Neumann, "Probabilistic Movement Primitives",
   NIPS 2013.
.. [3] K. P. Murphy, "Conjugate Bayesian analysis of the Gaussian distribution", 2007
   (Normal-inverse-Wishart posterior).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import cho_factor, cho_solve, solve_triangular

from . import _linalg
from .basis import RBFBasis
from .quaternion import align_hemisphere, normalise_quaternions

__all__ = ["NotFittedError", "ProMP", "check_trajectories", "group_noise", "phases_from_times"]


class NotFittedError(RuntimeError):
    """Raised when a model is used before ``fit``."""


def _as_2d_finite(y: ArrayLike, name: str, n_dims: int | None = None) -> NDArray[np.float64]:
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"{name} must have shape (n_samples, n_dims), got shape {arr.shape}")
    if n_dims is not None and arr.shape[1] != n_dims:
        raise ValueError(f"{name} must have {n_dims} dimensions (columns), got {arr.shape[1]}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(
            f"{name} must be finite, got {arr[tuple(bad)]} at sample {bad[0]}, dimension {bad[1]}"
        )
    return arr


def _check_block_times(t: ArrayLike, n_obs: int) -> NDArray[np.float64]:
    """Time stamps of an observed block of ``n_obs`` samples, as a float array.

    Refuses a count other than one stamp per observation, an empty block, and stamps that
    are not finite or not strictly increasing (the messages of ``IntentionModel``).
    """
    tt = np.asarray(t, dtype=float).ravel()
    if tt.shape[0] != n_obs:
        raise ValueError(f"times must have one entry per observation ({n_obs}), got {tt.shape[0]}")
    if n_obs == 0:
        raise ValueError("the observed block must contain at least one sample, got 0")
    if not np.all(np.isfinite(tt)) or np.any(np.diff(tt) <= 0):
        raise ValueError("observation times must be finite and strictly increasing")
    return tt


def check_trajectories(
    trajectories: Sequence[ArrayLike],
    times: Sequence[ArrayLike] | None = None,
    dt: float | None = None,
    n_dims: int | None = None,
    min_demos: int = 2,
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    """Validate demonstrations and their time stamps.

    Parameters
    ----------
    trajectories : sequence of array-like, each shape (n_i, D)
        Demonstrations; lengths may differ.
    times : sequence of array-like, each shape (n_i,), optional
        Strictly increasing time stamps in seconds.
    dt : float, optional
        Fixed sampling period used when ``times`` is None (default 0.01 s).
    n_dims : int, optional
        Expected number of dimensions.
    min_demos : int
        Minimal number of demonstrations.

    Returns
    -------
    trajs : list of ndarray, each shape (n_i, D)
    times : list of ndarray, each shape (n_i,)
        Copies, never views of the caller's arrays: a model may keep them as training data.

    Raises
    ------
    ValueError
        On non-finite samples, wrong or inconsistent dimensions, demonstrations with fewer
        than two samples, too few demonstrations or non-increasing time stamps.
    """
    if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
        raise ValueError(
            "trajectories must be a sequence of arrays of shape (n_i, D), got one 2-D array; "
            "wrap a single demonstration in a list"
        )
    trajs = list(trajectories)
    if len(trajs) < min_demos:
        raise ValueError(
            f"need at least {min_demos} demonstrations to learn a distribution, got {len(trajs)}"
        )
    out_y: list[NDArray[np.float64]] = []
    out_t: list[NDArray[np.float64]] = []
    if times is not None and len(times) != len(trajs):
        raise ValueError(
            f"times must have one entry per demonstration ({len(trajs)}), got {len(times)}"
        )
    if dt is not None and not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive finite float, got {dt!r}")
    for i, y in enumerate(trajs):
        arr = _as_2d_finite(y, f"demonstration {i}", n_dims)
        if arr.shape[0] < 2:
            raise ValueError(f"demonstration {i} must have at least 2 samples, got {arr.shape[0]}")
        n_dims = arr.shape[1]
        if times is None:
            t = np.arange(arr.shape[0]) * (0.01 if dt is None else float(dt))
        else:
            t = np.asarray(times[i], dtype=float).ravel()
            if t.shape[0] != arr.shape[0]:
                raise ValueError(
                    f"times[{i}] must have {arr.shape[0]} entries (one per sample), "
                    f"got {t.shape[0]}"
                )
            if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
                raise ValueError(f"times[{i}] must be finite and strictly increasing")
        # copies: a model that keeps its training data must not see later edits by the caller
        out_y.append(np.array(arr, copy=True))
        out_t.append(np.array(t, copy=True))
    return out_y, out_t


def group_noise(
    n_dims: int, groups: Mapping[str, tuple[Sequence[int], float]]
) -> NDArray[np.float64]:
    """Per-dimension noise variances from dimension groups.

    Positions and forces have very different observation noise (footnote 17 of [1]); this
    builds the per-dimension vector accepted by ``noise=`` everywhere.

    Parameters
    ----------
    n_dims : int
        Number D of dimensions.
    groups : mapping of str to (sequence of int, float)
        ``{name: (dims, variance)}``; every dimension must belong to exactly one group.

    Returns
    -------
    noise : ndarray, shape (D,)

    Examples
    --------
    >>> group_noise(9, {"position": (range(3), 1e-5), "wrench": (range(3, 9), 25.0)})[[0, 5]]
    array([1.e-05, 2.5e+01])
    """
    out = np.full(int(n_dims), np.nan)
    for name, (dims, var) in groups.items():
        idx = np.asarray(list(dims), dtype=int)
        if np.any(idx < 0) or np.any(idx >= n_dims):
            raise ValueError(f"group {name!r}: dims must lie in [0, {n_dims}), got {idx.tolist()}")
        if not (np.isfinite(var) and var >= 0):
            raise ValueError(f"group {name!r}: variance must be finite and >= 0, got {var!r}")
        if np.any(np.isfinite(out[idx])):
            raise ValueError(f"group {name!r}: dims {idx.tolist()} overlap another group")
        out[idx] = float(var)
    if np.any(np.isnan(out)):
        raise ValueError(f"dims {np.flatnonzero(np.isnan(out)).tolist()} belong to no group")
    return out


def phases_from_times(t: ArrayLike, duration: float, onset: float = 0.0) -> NDArray[np.float64]:
    """Phase ``z = clip((t - onset) / duration, 0, None)``.

    Parameters
    ----------
    t : array-like, shape (n,)
        Times relative to the start of the recording (s).
    duration : float
        Movement duration T after the onset (s).
    onset : float
        Onset time (s); samples before it are at phase 0 (the hand waits at the start).

    Returns
    -------
    z : ndarray, shape (n,)
    """
    # Time modulation, equation (6) of [1] in the form z = alpha t / s_bar = t / T, shifted by
    # the onset so that the dwell before the movement does not stretch the phase.
    return np.maximum(np.asarray(t, dtype=float) - onset, 0.0) / duration


class SufficientStatistics(TypedDict):
    """Weight-space statistics of an observed block, from :meth:`ProMP.sufficient_statistics`."""

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    q: float
    n: int
    logdet_r: float


class ProMP:
    """Probabilistic Movement Primitive with a regularised weight distribution.

    Parameters
    ----------
    n_basis : int
        Number M of radial basis functions per dimension.
    width : float or None
        Variance of each Gaussian basis function (see :class:`~predictor.basis.RBFBasis`).
    layout : {"uniform", "2017"}
        Basis layout; ``"2017"`` with ``n_basis=5`` reproduces the 2017 settings.
    ridge : float
        Ridge penalty (relative to the trace of ``Phi^T Phi / M``) of the per-demonstration
        weight fit.
    prior_strength : float
        Pseudo-count ``n0 > 0`` of the Normal-inverse-Wishart prior on the weight covariance
        (centred on the diagonal of the sample covariance); see ``fit``.
    noise : float, array-like of shape (D,), or None
        Observation noise variance per dimension (units squared), finite and > 0; one value
        applies to every dimension. ``None`` uses the mean squared residual of the
        per-demonstration fits, per dimension.
    min_noise : float
        Lower bound on the estimated noise variances.
    quaternion_dims : sequence of 4 ints or None
        Columns (w, x, y, z) holding a unit quaternion: demonstrations and observations are
        aligned to one hemisphere and predicted quaternions are re-normalised.

    Attributes
    ----------
    weight_mean_ : ndarray, shape (M * D,)
    weight_cov_ : ndarray, shape (M * D, M * D)
    noise_ : ndarray, shape (D,)
        Observation noise variance per dimension.
    durations_ : ndarray, shape (N,)
        Movement duration T_i of each demonstration after its onset (s).
    onsets_ : ndarray, shape (N,)
        Onset time of each demonstration (s after its first sample).
    end_dwells_ : ndarray, shape (N,)
        Time spent at the goal after the movement end (0 without ``ends``).
    weights_ : ndarray, shape (N, M * D)
        Per-demonstration ridge weights.
    n_dims_ : int
    n_demos_ : int

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.linspace(0, 1, 50)
    >>> demos = [np.c_[np.sin(np.pi * t) * (1 + 0.1 * rng.standard_normal())] for _ in range(5)]
    >>> model = ProMP(n_basis=8).fit(demos, dt=0.02)
    >>> model.weight_cov_.shape
    (8, 8)
    """

    def __init__(
        self,
        n_basis: int = 10,
        width: float | None = None,
        layout: str = "uniform",
        ridge: float = 1e-6,
        prior_strength: float = 1.0,
        noise: float | ArrayLike | None = None,
        min_noise: float = 1e-10,
        quaternion_dims: Sequence[int] | None = None,
    ) -> None:
        self.n_basis = n_basis
        self.width = width
        self.layout = layout
        self.ridge = ridge
        self.prior_strength = prior_strength
        self.noise = noise
        self.min_noise = min_noise
        self.quaternion_dims = quaternion_dims

    # ------------------------------------------------------------------ helpers
    @property
    def basis(self) -> RBFBasis:
        """The basis functions used by the model."""
        return RBFBasis(self.n_basis, self.width, self.layout)

    def _check_fitted(self) -> None:
        if not hasattr(self, "weight_mean_"):
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet; call fit(trajectories, ...) first"
            )

    def _quat_idx(self, n_dims: int) -> NDArray[np.intp] | None:
        if self.quaternion_dims is None:
            return None
        idx = np.asarray(self.quaternion_dims, dtype=int)
        if idx.shape != (4,) or np.any(idx < 0) or np.any(idx >= n_dims):
            raise ValueError(
                f"quaternion_dims must be 4 column indices in [0, {n_dims}), "
                f"got {self.quaternion_dims!r}"
            )
        return idx

    def _dims(self, dims: Sequence[int] | NDArray[np.integer] | None) -> NDArray[np.intp]:
        if dims is None:
            return np.arange(self.n_dims_)
        d = np.asarray(dims, dtype=int).ravel()
        if d.size == 0 or np.any(d < 0) or np.any(d >= self.n_dims_) or len(set(d)) != d.size:
            raise ValueError(
                f"dims must be distinct indices in [0, {self.n_dims_}), got {list(np.ravel(dims))}"
            )
        return d

    def _noise_vector(self, noise: float | ArrayLike | None) -> NDArray[np.float64]:
        if noise is None:
            return self.noise_
        v = np.broadcast_to(np.asarray(noise, dtype=float), (self.n_dims_,)).copy()
        if np.any(~np.isfinite(v)) or np.any(v < 0):
            raise ValueError(f"noise variances must be finite and >= 0, got {v}")
        return v

    def _fixed_noise(self, n_dims: int) -> NDArray[np.float64]:
        """Return ``noise`` as D variances; refuse anything but finite values > 0.

        One variance (a scalar or a length-1 sequence) applies to every dimension.
        """
        expected = f"noise must be None, one variance or {n_dims} (one per dimension)"
        try:
            v = np.array(self.noise, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{expected}, got {self.noise!r}") from exc
        if v.ndim > 1 or v.size not in (1, n_dims):
            raise ValueError(f"{expected}, got {self.noise!r} (shape {v.shape})")
        if not np.all(np.isfinite(v) & (v > 0)):
            raise ValueError(f"noise variances must be finite and > 0, got {self.noise!r}")
        return np.broadcast_to(v.ravel(), (n_dims,)).copy()

    # ------------------------------------------------------------------ learning
    def fit(
        self,
        trajectories: Sequence[ArrayLike],
        times: Sequence[ArrayLike] | None = None,
        dt: float | None = None,
        onsets: ArrayLike | None = None,
        ends: ArrayLike | None = None,
    ) -> ProMP:
        """Learn the weight distribution from demonstrations.

        Parameters
        ----------
        trajectories : sequence of array-like, each shape (n_i, D)
            At least two demonstrations; lengths and sampling may differ.
        times : sequence of array-like, each shape (n_i,), optional
            Time stamps (s). When absent, samples are ``dt`` apart.
        dt : float, optional
            Sampling period when ``times`` is None (default 0.01 s).
        onsets : array-like, shape (N,), optional
            Onset of the movement in each demonstration (s after its first sample); the
            phase is ``z = max(t - onset, 0) / T_i`` with ``T_i = t_end - onset``. Default 0.
        ends : array-like, shape (N,), optional
            End of the movement in each demonstration (s after its first sample), when the
            hand reaches the goal before the recording stops: ``T_i = end - onset`` and the
            phase is clipped at 1 afterwards (the hand waits at the goal). Default: the last
            sample.

        Returns
        -------
        self : ProMP

        Raises
        ------
        ValueError
            On bad input (see :func:`check_trajectories`), a ``noise`` that is not None, one
            or D finite variances > 0, or demonstrations with no variance.

        Notes
        -----
        Each demonstration is fitted by ridge regression (equation (4) of [1] solved in
        closed form). With the N weight vectors, the weight distribution is the posterior
        mean under a Normal-inverse-Wishart prior [3] with ``Psi_0 = n0 D0``,
        ``nu_0 = P + 1 + n0`` and a flat prior on the mean:
        ``Sigma_w = (n0 D0 + S) / (n0 + N)``, where S is the scatter matrix of the weights
        and D0 the diagonal of the unbiased sample covariance. It is positive definite for
        any N >= 2 unless the demonstrations are identical.
        """
        trajs, ts = check_trajectories(trajectories, times, dt)
        n_dims = trajs[0].shape[1]
        for i, y in enumerate(trajs):
            if y.shape[1] != n_dims:
                raise ValueError(
                    f"all demonstrations must have the same number of dimensions: demonstration 0 "
                    f"has {n_dims}, demonstration {i} has {y.shape[1]}"
                )
        if not (np.isfinite(self.prior_strength) and self.prior_strength > 0):
            raise ValueError(f"prior_strength must be > 0, got {self.prior_strength!r}")
        if self.noise is not None:
            self._fixed_noise(n_dims)  # refuse a bad noise before any work
        qidx = self._quat_idx(n_dims)
        if qidx is not None:
            ref = None
            aligned = []
            for y in trajs:
                y = y.copy()
                y[:, qidx] = align_hemisphere(y[:, qidx], ref)
                ref = y[0, qidx] if ref is None else ref
                aligned.append(y)
            trajs = aligned
            self.quaternion_reference_ = ref
        n = len(trajs)
        if onsets is None:
            on = np.zeros(n)
        else:
            # a copy: onsets_ must not alias the caller's array
            on = np.array(onsets, dtype=float).ravel()
            if on.shape != (n,):
                raise ValueError(f"onsets must have shape ({n},), got {on.shape}")
        basis = self.basis
        m = basis.n_basis
        weights = np.empty((n, m * n_dims))
        sq_res = np.zeros(n_dims)
        n_res = 0
        durations = np.empty(n)
        end_dwells = np.zeros(n)
        if ends is not None:
            ends = np.asarray(ends, dtype=float).ravel()
            if ends.shape != (n,):
                raise ValueError(f"ends must have shape ({n},), got {ends.shape}")
        for i, (y, t) in enumerate(zip(trajs, ts, strict=True)):
            t = t - t[0]
            end = t[-1] if ends is None else ends[i]
            if not (0 <= on[i] < end <= t[-1]):
                raise ValueError(
                    f"demonstration {i}: expected 0 <= onset < end <= {t[-1]:.4g} s, "
                    f"got onset {on[i]}, end {end}"
                )
            dur = end - on[i]
            durations[i] = dur
            end_dwells[i] = t[-1] - end
            phi = basis(np.minimum(phases_from_times(t, dur, on[i]), 1.0))
            g = phi.T @ phi
            lam = self.ridge * np.trace(g) / m
            w = cho_solve(cho_factor(g + lam * np.eye(m)), phi.T @ y)  # (M, D)
            weights[i] = w.T.ravel()
            sq_res += ((y - phi @ w) ** 2).sum(axis=0)
            n_res += y.shape[0]
        mean = weights.mean(axis=0)
        dev = weights - mean
        scatter = dev.T @ dev
        d0 = np.diag(scatter) / (n - 1)
        scale = float(np.max(d0))
        if not scale > 1e-14 * max(1.0, float(np.max(mean**2))):
            raise ValueError(
                "demonstrations have (almost) no variance: expected demonstrations that differ, "
                f"got weight variances at most {scale:.3g} (identical demonstrations?)"
            )
        d0 = np.maximum(d0, 1e-6 * scale)
        n0 = float(self.prior_strength)
        # Normal-inverse-Wishart posterior mean of the weight covariance (see Notes).
        cov = (n0 * np.diag(d0) + scatter) / (n0 + n)
        self.weights_ = weights
        self.weight_mean_ = mean
        self.weight_cov_ = 0.5 * (cov + cov.T)
        self.weight_chol_ = np.linalg.cholesky(self.weight_cov_)
        est = sq_res / n_res if self.noise is None else self._fixed_noise(n_dims)
        self.noise_ = np.maximum(est, self.min_noise)
        self.durations_ = durations
        self.onsets_ = on
        self.end_dwells_ = end_dwells
        self.n_dims_ = n_dims
        self.n_demos_ = n
        return self

    # ------------------------------------------------------------------ distribution
    def design(self, z: ArrayLike) -> NDArray[np.float64]:
        """Per-dimension basis matrix at phases z, shape (n, M)."""
        zz = np.asarray(z, dtype=float).ravel()
        if not np.isfinite(zz).all():
            raise ValueError(f"phases must be finite, got {zz[~np.isfinite(zz)][0]}")
        return self.basis(zz)

    def _weights_per_dim(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        return w.reshape(self.n_dims_, -1)  # (D, M)

    def mean_trajectory(self, z: ArrayLike) -> NDArray[np.float64]:
        """Mean trajectory ``Phi(z) mu_w``.

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases.

        Returns
        -------
        mean : ndarray, shape (n, D)
        """
        self._check_fitted()
        y = self.design(z) @ self._weights_per_dim(self.weight_mean_).T
        qidx = self._quat_idx(self.n_dims_)
        if qidx is not None:
            y[:, qidx] = normalise_quaternions(y[:, qidx])
        return y

    def cov_trajectory(self, z: ArrayLike, include_noise: bool = False) -> NDArray[np.float64]:
        """Per-time covariance across dimensions ``Phi_t Sigma_w Phi_t^T``.

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases.
        include_noise : bool
            Add the observation noise.

        Returns
        -------
        cov : ndarray, shape (n, D, D)
        """
        self._check_fitted()
        phi = self.design(z)
        m, d = phi.shape[1], self.n_dims_
        s = self.weight_cov_.reshape(d, m, d, m)
        # two stages instead of one three-operand einsum: (phi S) then the contraction with phi
        ps = (phi @ s.transpose(1, 0, 2, 3).reshape(m, d * d * m)).reshape(-1, d, d, m)
        cov = np.einsum("tijn,tn->tij", ps, phi)
        if include_noise:
            cov = cov + np.diag(self.noise_)
        return cov

    def std_trajectory(self, z: ArrayLike) -> NDArray[np.float64]:
        """Per-time standard deviation of each dimension, shape (n, D)."""
        return np.sqrt(np.maximum(np.diagonal(self.cov_trajectory(z), axis1=1, axis2=2), 0.0))

    def sample_trajectories(
        self, z: ArrayLike, n_samples: int, rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """Draw trajectories from the weight distribution.

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases.
        n_samples : int
            Number of trajectories.
        rng : numpy.random.Generator
            Random generator (explicit, never the global one).

        Returns
        -------
        samples : ndarray, shape (n_samples, n, D)
        """
        self._check_fitted()
        w = self.weight_mean_ + rng.standard_normal((n_samples, self.weight_mean_.size)) @ (
            self.weight_chol_.T
        )
        phi = self.design(z)
        return np.einsum("tm,sdm->std", phi, w.reshape(n_samples, self.n_dims_, -1))

    # ------------------------------------------------------------------ inference
    def _check_obs(
        self, z: ArrayLike, y: ArrayLike, dims: Sequence[int] | NDArray[np.integer] | None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
        self._check_fitted()
        d = self._dims(dims)
        yy = _as_2d_finite(y, "observations", len(d))
        zz = np.asarray(z, dtype=float).ravel()
        if zz.shape[0] != yy.shape[0]:
            raise ValueError(
                f"phases must have one entry per observation ({yy.shape[0]}), got {zz.shape[0]}"
            )
        if yy.shape[0] == 0:
            raise ValueError("observations must contain at least one sample, got 0")
        if not np.all(np.isfinite(zz)):
            raise ValueError("phases must be finite")
        qidx = self._quat_idx(self.n_dims_)
        if qidx is not None and set(qidx) <= set(d):
            cols = [int(np.where(d == k)[0][0]) for k in qidx]
            yy = yy.copy()
            yy[:, cols] = align_hemisphere(yy[:, cols], self.quaternion_reference_)
        return zz, yy, d

    def sufficient_statistics(
        self,
        z: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | NDArray[np.integer] | None = None,
        noise: float | ArrayLike | None = None,
    ) -> SufficientStatistics:
        """Sufficient statistics of an observed block in weight space.

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases of the observations.
        y : array-like, shape (n, len(dims))
            Observed values.
        dims : sequence of int, optional
            Observed dimensions (default all).
        noise : float or array-like of shape (D,), optional
            Observation noise variances (default ``noise_``); must be > 0 here.

        Returns
        -------
        stats : dict
            ``a`` (P, P) = ``Phi^T R^-1 Phi``, ``b`` (P,) = ``Phi^T R^-1 y``,
            ``q`` = ``y^T R^-1 y``, ``n`` scalar observations, ``logdet_r``.
        """
        zz, yy, d = self._check_obs(z, y, dims)
        nv = self._noise_vector(noise)[d]
        if np.any(nv <= 0):
            raise ValueError("weight-space statistics need noise variances > 0")
        phi = self.design(zz)
        m = phi.shape[1]
        p = m * self.n_dims_
        a = np.zeros((p, p))
        b = np.zeros(p)
        g = phi.T @ phi
        h = phi.T @ yy  # (M, d)
        for j, k in enumerate(d):
            sl = slice(k * m, (k + 1) * m)
            a[sl, sl] = g / nv[j]
            b[sl] = h[:, j] / nv[j]
        q = float(((yy**2).sum(axis=0) / nv).sum())
        n = yy.size
        logdet_r = float(yy.shape[0] * np.log(nv).sum())
        return {"a": a, "b": b, "q": q, "n": n, "logdet_r": logdet_r}

    def log_likelihood(
        self,
        z: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None = None,
        noise: float | ArrayLike | None = None,
    ) -> float:
        """Log-likelihood of an observed block under the ProMP marginal.

        ``log N(y; Phi_o mu_w, Phi_o Sigma_w Phi_o^T + Sigma_y)``, computed in weight space
        with the Woodbury identity and the matrix determinant lemma (cost O(n M^2 D + M^3 D^3)
        instead of O(n^3)).

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases.
        y : array-like, shape (n, len(dims))
            Observed values.
        dims : sequence of int, optional
            Observed dimensions.
        noise : float or array-like of shape (D,), optional
            Observation noise variances (> 0).

        Returns
        -------
        ll : float
        """
        s = self.sufficient_statistics(z, y, dims, noise)
        return float(
            _linalg.log_marginal(
                self.weight_mean_, self.weight_chol_, s["a"], s["b"], s["q"], s["n"], s["logdet_r"]
            )
        )

    def condition(
        self,
        z: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None = None,
        noise: float | ArrayLike | None = None,
    ) -> ProMP:
        """Condition the weight distribution on an observed block.

        Parameters
        ----------
        z : array-like, shape (n,)
            Phases of the observations.
        y : array-like, shape (n, len(dims))
            Observed values.
        dims : sequence of int, optional
            Observed dimensions (default all); the other dimensions are predicted through the
            cross-dimension covariance of the weights.
        noise : float or array-like of shape (D,), optional
            Observation noise variance per dimension (default ``noise_``). Zero is allowed
            when ``n * len(dims) <= M * D``.

        Returns
        -------
        posterior : ProMP
            A new fitted ProMP; ``self`` is not modified.

        Notes
        -----
        Equations (9)-(10) of [1] (Gaussian conditioning of w) in one block update.
        When the block has fewer scalar observations than weights, the observation-space form
        ``K = Sigma Phi^T (Phi Sigma Phi^T + R)^-1`` is solved with one Cholesky factorisation;
        otherwise the information form ``Sigma' = L (I + L^T Phi^T R^-1 Phi L)^-1 L^T`` is
        used. Neither forms an explicit inverse.
        """
        zz, yy, d = self._check_obs(z, y, dims)
        nv = self._noise_vector(noise)
        phi = self.design(zz)
        m = phi.shape[1]
        p = m * self.n_dims_
        mu, sig = self.weight_mean_, self.weight_cov_
        if yy.size <= p or np.any(nv[d] == 0):
            rows = np.zeros((yy.size, p))
            for j, k in enumerate(d):
                rows[j * len(zz) : (j + 1) * len(zz), k * m : (k + 1) * m] = phi
            yv = yy.T.ravel()
            r = np.repeat(nv[d], len(zz))
            s_phi_t = sig @ rows.T
            s_obs = rows @ s_phi_t + np.diag(r)
            try:
                c = np.linalg.cholesky(0.5 * (s_obs + s_obs.T))
            except np.linalg.LinAlgError as exc:
                raise ValueError(
                    "the observed block is degenerate: zero noise needs at most M * D "
                    f"= {p} linearly independent scalar observations, got {yy.size}"
                ) from exc
            # K^T = S^-1 Phi Sigma, via two triangular solves with the Cholesky factor.
            kt = solve_triangular(c, s_phi_t.T, lower=True, check_finite=False)
            innov = solve_triangular(c, yv - rows @ mu, lower=True, check_finite=False)
            new_mu = mu + kt.T @ innov
            new_cov = sig - kt.T @ kt
        else:
            s = self.sufficient_statistics(zz, yy, d, nv)
            new_mu, new_cov = _linalg.posterior_from_stats(mu, self.weight_chol_, s["a"], s["b"])
        new = copy.copy(self)
        new.weight_mean_ = new_mu
        new.weight_cov_ = 0.5 * (new_cov + new_cov.T)
        try:
            new.weight_chol_ = np.linalg.cholesky(new.weight_cov_)
        except np.linalg.LinAlgError:
            # singular posterior (zero noise): keep a PSD square root instead
            evals, evecs = np.linalg.eigh(new.weight_cov_)
            new.weight_chol_ = evecs * np.sqrt(np.maximum(evals, 0.0))
        return new
