"""Recognition of the intended task among K ProMPs and prediction of the continuation.

:class:`IntentionModel` learns one :class:`~predictor.promp.ProMP` per task together with the
distribution of its durations. Given the first samples of a new movement it returns the
posterior probability of each task (the duration marginalised over a grid), the duration
estimate and the predicted continuation to the predicted end, with per-time covariance bands
and the predicted goal.

References
----------
.. [1] O. Dermy et al., "Prediction of intention during interaction with iCub with
   Probabilistic Movement Primitives", Frontiers in Robotics and AI 4:45, 2017.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import mixture_moments, posterior_from_stats, workspace
from .basis import RBFBasis
from .duration import (
    DurationEstimate,
    LogNormalPrior,
    OnsetDurationPrior,
    check_method,
    detect_onset,
    duration_grid,
    fit_alpha_regression,
)
from .marginal import _pair_log_marginal
from .promp import (
    NotFittedError,
    ProMP,
    _as_2d_finite,
    _check_block_times,
    check_trajectories,
    phases_from_times,
)

__all__ = [
    "BlockStats",
    "IntentionModel",
    "Prediction",
    "Recognition",
]


#: Attributes that :meth:`IntentionModel.fit` learns (removed again when a fit fails).
_LEARNED = (
    "tasks_", "components_", "component_task_", "component_log_weight_", "promps_",
    "duration_priors_", "train_", "end_dwell_ratio_", "n_dims_", "grid_", "_chol_cache",
    "_longest", "start_mean_", "start_cov_",
)  # fmt: skip


def _positive_finite(value: object) -> bool:
    """Whether ``value`` is a real number, finite and > 0."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(v) and v > 0)


def _dim_tuple(value: object, name: str) -> tuple[int, ...]:
    """``value`` as a tuple of dimension indices (integers), or a ValueError naming ``name``."""
    arr = np.asarray(value)
    if arr.ndim != 1 or not (
        arr.size == 0 or np.issubdtype(arr.dtype, np.integer) or np.all(arr == np.round(arr))
    ):
        raise ValueError(f"{name} must be a sequence of dimension indices, got {value!r}")
    return tuple(int(d) for d in arr)


def _check_n_points(n_points: object) -> None:
    """Refuse a number of predicted steps that cannot span a continuation (< 2)."""
    if not (isinstance(n_points, int | np.integer) and n_points >= 2):
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")


def logsumexp(x: NDArray[np.float64]) -> float:
    """Log of the sum of exponentials of a 1-D array (``-inf`` entries allowed)."""
    x = np.asarray(x, dtype=float)
    m = float(x.max())
    if not np.isfinite(m):
        return m
    return m + float(np.log(np.exp(x - m).sum()))


@dataclass(frozen=True)
class Recognition:
    """Posterior over tasks given an observed block.

    Attributes
    ----------
    tasks : tuple of str
        Task names, in model order.
    posterior : ndarray, shape (K,)
        Posterior probability of each task.
    log_evidence : ndarray, shape (K,)
        Log marginal likelihood of the block under each task (duration marginalised for
        ``bayes``, at the estimated duration otherwise).
    durations : dict of str to DurationEstimate
        Duration estimate under each task (under its most probable component).
    components : dict of str to str
        Most probable component of each task (``IntentionModel.components_``); empty when the
        model has one component per task.
    """

    tasks: tuple[str, ...]
    posterior: NDArray[np.float64]
    log_evidence: NDArray[np.float64]
    durations: dict[str, DurationEstimate] = field(repr=False)
    components: dict[str, str] = field(default_factory=dict, repr=False)

    def component(self, task: str) -> str:
        """Return the most probable component of ``task`` (the task itself with one component)."""
        return self.components.get(task, task)

    @property
    def map_task(self) -> str:
        """Most probable task."""
        return self.tasks[int(np.argmax(self.posterior))]

    @property
    def confidence(self) -> float:
        """Posterior probability of the most probable task."""
        return float(np.max(self.posterior))

    @property
    def margin(self) -> float:
        """Difference between the two largest task probabilities."""
        p = np.sort(self.posterior)[::-1]
        return float(p[0] - (p[1] if p.size > 1 else 0.0))

    @property
    def entropy(self) -> float:
        """Entropy of the task posterior (nats)."""
        p = self.posterior[self.posterior > 0]
        return float(-(p * np.log(p)).sum())


@dataclass(frozen=True)
class Prediction:
    """Predicted continuation of a movement.

    Attributes
    ----------
    task : str
        Task whose ProMP produced the prediction (``"mixture"`` for a mixture).
    times : ndarray, shape (n_points,)
        Time stamps from the last observed sample to the predicted end (s), in the time base
        of the observed time stamps (an observed block stamped from 5 s gives times after 5 s).
    mean : ndarray, shape (n_points, D)
        Predicted mean trajectory.
    cov : ndarray, shape (n_points, D, D)
        Per-time covariance of the prediction.
    end_time : float
        Predicted end of the movement (s, in the time base of the observed time stamps).
    onset : float
        Onset time used (s, in the same time base). ``recognition.durations`` holds the
        per-task estimates with times counted from the first observed sample instead.
    goal_mean : ndarray, shape (D,)
        Predicted end point.
    goal_cov : ndarray, shape (D, D)
        Covariance of the end point.
    recognition : Recognition
        The task posterior behind the prediction.
    """

    task: str
    times: NDArray[np.float64]
    mean: NDArray[np.float64]
    cov: NDArray[np.float64]
    end_time: float
    onset: float
    goal_mean: NDArray[np.float64]
    goal_cov: NDArray[np.float64]
    recognition: Recognition = field(repr=False)

    @property
    def std(self) -> NDArray[np.float64]:
        """Per-time standard deviation of each dimension, shape (n_points, D)."""
        return np.sqrt(np.maximum(np.diagonal(self.cov, axis1=1, axis2=2), 0.0))


@dataclass
class BlockStats:
    """Sufficient statistics of an observed block over the candidate durations.

    Attributes
    ----------
    t_last : float
        Time of the last sample (s after the first one).
    onset : float or None
        Detected onset (s), None while the hand has not left its start.
    gram : ndarray, shape (J, M, M)
        ``sum_t phi_j(t) phi_j(t)^T`` for each candidate duration j.
    cross : ndarray, shape (J, M, d)
        ``sum_t phi_j(t) y_t^T``.
    sumsq : ndarray, shape (d,)
        ``sum_t y_t^2`` per observed dimension.
    n : int
        Number of samples in the statistics.
    y_first, y_last : ndarray, shape (d,)
        First and last samples (start-relative when the model is).
    n_observed : int
        Number of samples seen (including any dwell samples left out of the statistics).
    log_jacobian : float
        Log-Jacobian of the noise whitening over all observed dimensions (0 for white noise).
    computed : ndarray of bool, shape (J,), or None
        Candidates whose ``gram`` and ``cross`` were computed (None: all). The batch path
        skips the candidates that the block already rules out.
    """

    t_last: float
    onset: float | None
    gram: NDArray[np.float64]
    cross: NDArray[np.float64]
    sumsq: NDArray[np.float64]
    n: int
    y_first: NDArray[np.float64]
    y_last: NDArray[np.float64]
    n_observed: int
    log_jacobian: float = 0.0
    computed: NDArray[np.bool_] | None = None

    def allowed(self, grid: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Candidate durations compatible with the block (the movement is not over yet)."""
        return _allowed(grid, self.onset, self.t_last)


@lru_cache(maxsize=32)
def _phase0(basis: RBFBasis) -> NDArray[np.float64]:
    """Evaluate the basis at phase 0, where every sample before the onset sits (read-only)."""
    phi0 = basis(np.zeros(1))[0]
    phi0.flags.writeable = False
    return phi0


def _allowed(grid: NDArray[np.float64], onset: float | None, t_last: float) -> NDArray[np.bool_]:
    """Candidate durations not shorter than the movement elapsed since the onset."""
    if onset is None:
        return np.ones(grid.size, bool)
    ok = grid >= (t_last - onset)
    if not ok.any():
        ok[-1] = True
    return ok


class IntentionModel:
    """K-task ProMP model: learn, recognise, estimate the duration, predict.

    Parameters
    ----------
    n_basis : int
        Basis functions per dimension.
    width : float or None
        Basis width (variance); None for the layout's default.
    layout : {"uniform", "2017"}
        Basis layout.
    prior_strength : float
        Normal-inverse-Wishart pseudo-count of the weight covariance.
    noise : float, array-like of shape (D,), or None
        Observation noise variance per dimension used for inference (units squared; the
        default 1e-5 m^2 is the 2017 software's and suits positions in metres: give one value
        per dimension when other quantities, such as a wrench, are fitted). None uses each
        ProMP's residual variance times ``noise_inflation``, which is far smaller than the
        error of a new person's movement around the mean: on the recorded demonstrations the
        task posterior is then over-confident from the first samples (docs/predictor.md,
        "The commit rule").
    noise_inflation : float
        Factor applied to the noise variances. Successive residuals at 100 Hz are strongly
        correlated; a factor ``(1 + rho) / (1 - rho)`` (AR(1) effective sample size) keeps the
        likelihood from being over-confident.
    duration_method : {"bayes", "mean", "ml", "distance", "model"}
        Time-modulation estimator (see :mod:`predictor.duration`).
    n_durations : int
        Number of candidate durations of the grid.
    onset_threshold : float or None
        Distance (m) from the start point that marks the movement onset; None makes the
        phase start with the recording (the 2017 time modulation).
    onset_dims : sequence of int
        Dimensions (positions) used to detect the onset and by the ``model`` estimator.
    max_dwell : int or None
        Keep at most this many observed samples before the onset in the likelihood and the
        conditioning (they all sit at phase 0 and are strongly correlated).
    recognition_dims : sequence of int or None
        Dimensions used for the task likelihood (default all observed dimensions).
    duration_dims : sequence of int or None
        Dimensions used for the duration posterior (default ``recognition_dims``).
    point_estimate : {"mean", "map"}
        Duration used for the prediction with ``bayes``: posterior mean or MAP.
    onset_prior : bool
        With an onset threshold, use the joint prior of (onset, duration) so that the
        observed wait informs the duration (:class:`~predictor.duration.OnsetDurationPrior`).
    relative_to_start : bool
        Model the onset dimensions (positions) relative to the first sample of each
        movement: the start point varies between sessions and people, and the displacement
        is what carries the intention. Predictions are returned in absolute coordinates.
    onset_offsets : sequence of float or None
        Offsets (s) added to the detected onset and marginalised with a uniform prior (the
        threshold crossing jitters by a few samples). None uses the detected onset only.
    noise_time_constant : float or None
        Correlation time tau (s) of an Ornstein-Uhlenbeck (continuous AR(1)) observation
        noise, ``corr(eps_t, eps_s) = exp(-|t - s| / tau)``: at 100 Hz successive residuals
        are strongly correlated and white noise makes the likelihood far too confident. The
        likelihood and the conditioning use the exactly whitened rows. None is white noise.
    onset_evidence : bool
        Include the likelihood of the observed wait under each task's onset distribution
        (or, before the onset, the probability that it has not happened yet) in the task
        evidence.
    survival_evidence : bool
        Include ``log P(T >= elapsed | task)`` in the task evidence: the probability that a
        movement of the task is still under way after the elapsed time (durations shorter
        than it are ruled out). False conditions on it instead (the duration prior is
        renormalised over the allowed candidates), as every reported configuration does.
    arrival_threshold : float or None
        Distance (m) to the final position that marks the arrival in each training
        demonstration. The duration T then runs from the onset to the arrival, the phase is
        clipped at 1 during the wait at the goal, and the predicted end adds the task's median
        wait (as a fraction of T). None: the movement lasts until the last sample.
    n_components : int
        Speed components per task. The demonstrations of a task are split into this many
        groups by quantiles of their log recording length (how fast the person moves), each
        with its own ProMP and duration prior; the evidence of a task is the mixture
        ``log sum_c pi_c p(y | c)`` over its components, with ``pi_c`` the component's share
        of the task's demonstrations, and a prediction follows the task's most probable
        component. One ProMP per task mixes fast and slow people into one weight
        distribution whose early part cannot tell a fast short reach from a slow long one.
    min_component_demos : int
        Fewest demonstrations per component: a task gets
        ``min(n_components, n_demos // min_component_demos)`` components (at least one).

    Attributes
    ----------
    tasks_ : tuple of str
    components_ : tuple of str
        Names of the fitted units: the task names with one component per task, else
        ``"task|c"`` for component c of a task.
    component_task_ : dict of str to str
        Task of each unit of ``components_``.
    component_log_weight_ : dict of str to float
        Log share of its task's demonstrations of each unit.
    promps_ : dict of str to ProMP
        The ProMP of each unit of ``components_``.
    duration_priors_ : dict of str to LogNormalPrior or OnsetDurationPrior
        The duration prior of each unit.
    grid_ : ndarray, shape (n_durations,)
    n_dims_ : int
    start_mean_, start_cov_ : dict of str to ndarray, shapes (D,) and (D, D)
        Mean and covariance of the first samples of each unit's demonstrations: with
        ``relative_to_start``, the start point of an onset dim that is not observed.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.linspace(0, 1, 60)
    >>> demos = {
    ...     "up": [np.c_[t, (1 + 0.1 * rng.standard_normal()) * t] for _ in range(4)],
    ...     "down": [np.c_[t, -(1 + 0.1 * rng.standard_normal()) * t] for _ in range(4)],
    ... }
    >>> model = IntentionModel(n_basis=6, noise=1e-4, onset_threshold=None).fit(demos, dt=0.01)
    >>> model.recognise(t[:20] * 0.59, demos["up"][0][:20]).map_task
    'up'
    """

    #: How the ``bayes`` estimator evaluates the duration grid. ``"exhaustive"`` (default)
    #: computes the likelihood of every allowed candidate. ``"adaptive"`` computes every
    #: ``adaptive_stride``-th allowed candidate (and the last), then, per task, every
    #: candidate of the gaps next to a coarse candidate whose log posterior is within
    #: ``adaptive_margin`` nats of the best; the likelihood of the candidates left out is
    #: interpolated linearly in log T (they lie in gaps whose both ends are more than the
    #: margin below the best). Only the ``bayes`` estimator with the same recognition and
    #: duration dimensions uses it. A class attribute (not a constructor parameter): set it
    #: on an instance, ``model.grid_search = "adaptive"``.
    grid_search: str = "exhaustive"
    adaptive_stride: int = 3
    adaptive_margin: float = 20.0
    #: Set (in the instance dict only) on a :meth:`with_known_duration` copy: whether its
    #: task evidence includes the duration prior.
    _known_duration: bool

    def __init__(
        self,
        n_basis: int = 12,
        width: float | None = None,
        layout: str = "uniform",
        prior_strength: float = 1.0,
        noise: float | ArrayLike | None = 1e-5,
        noise_inflation: float = 1.0,
        duration_method: str = "bayes",
        n_durations: int = 60,
        onset_threshold: float | None = 0.005,
        onset_dims: Sequence[int] = (0, 1, 2),
        max_dwell: int | None = None,
        recognition_dims: Sequence[int] | None = None,
        duration_dims: Sequence[int] | None = None,
        point_estimate: str = "mean",
        onset_prior: bool = True,
        relative_to_start: bool = True,
        onset_offsets: Sequence[float] | None = None,
        noise_time_constant: float | None = None,
        onset_evidence: bool = False,
        survival_evidence: bool = False,
        arrival_threshold: float | None = None,
        n_components: int = 1,
        min_component_demos: int = 25,
    ) -> None:
        self.n_basis = n_basis
        self.width = width
        self.layout = layout
        self.prior_strength = prior_strength
        self.noise = noise
        self.noise_inflation = noise_inflation
        self.duration_method = duration_method
        self.n_durations = n_durations
        self.onset_threshold = onset_threshold
        self.onset_dims = onset_dims
        self.max_dwell = max_dwell
        self.recognition_dims = recognition_dims
        self.duration_dims = duration_dims
        self.point_estimate = point_estimate
        self.onset_prior = onset_prior
        self.relative_to_start = relative_to_start
        self.onset_offsets = onset_offsets
        self.noise_time_constant = noise_time_constant
        self.onset_evidence = onset_evidence
        self.survival_evidence = survival_evidence
        self.arrival_threshold = arrival_threshold
        self.n_components = n_components
        self.min_component_demos = min_component_demos

    # ------------------------------------------------------------------ learning
    def _onset_dims(self, n_dims: int) -> list[int]:
        return [d for d in self.onset_dims if d < n_dims] or list(range(n_dims))

    def fit(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]] | None = None,
        dt: float | None = None,
    ) -> IntentionModel:
        """Learn one ProMP and one duration prior per task.

        Parameters
        ----------
        demos : mapping of str to sequence of array-like, each shape (n_i, D)
            Demonstrations of each task (at least two per task).
        times : mapping of str to sequence of array-like, each shape (n_i,), optional
            Time stamps (s) of each demonstration; default samples ``dt`` apart.
        dt : float, optional
            Sampling period when ``times`` is None (default 0.01 s).

        Returns
        -------
        self : IntentionModel
        """
        self._check_hyperparameters()
        if not isinstance(demos, Mapping) or len(demos) == 0:
            raise ValueError(
                "demos must be a non-empty mapping {task name: list of demonstrations}, "
                f"got {type(demos).__name__}"
            )
        if times is not None and (not isinstance(times, Mapping) or not set(demos) <= set(times)):
            got = f"tasks {sorted(times)}" if isinstance(times, Mapping) else type(times).__name__
            raise ValueError(f"times must map every task of demos ({sorted(demos)}), got {got}")
        try:
            return self._fit(demos, times, dt)
        except BaseException:
            # a failed fit leaves the model unfitted, never half fitted
            for name in _LEARNED:
                self.__dict__.pop(name, None)
            raise

    def _check_hyperparameters(self) -> None:
        """Raise a ValueError naming the first constructor argument ``fit`` cannot use.

        The ProMP arguments (``n_basis``, ``width``, ``layout``, ``prior_strength``) are
        checked by :class:`~predictor.promp.ProMP`, the noise by :meth:`_check_noise` and the
        dims by :meth:`_check_dim_params`, once the number of dimensions is known.
        """
        check_method(self.duration_method)
        if self.point_estimate not in ("mean", "map"):
            raise ValueError(f"point_estimate must be 'mean' or 'map', got {self.point_estimate!r}")
        if not (np.isfinite(self.noise_inflation) and self.noise_inflation > 0):
            raise ValueError(f"noise_inflation must be > 0, got {self.noise_inflation!r}")
        for name in ("noise_time_constant", "onset_threshold", "arrival_threshold"):
            value = getattr(self, name)
            if value is not None and not _positive_finite(value):
                raise ValueError(f"{name} must be a positive finite number or None, got {value!r}")
        if self.onset_dims is None:  # needed before the dims are known (the onsets)
            raise ValueError("onset_dims must be a sequence of dimension indices, got None")
        if self.max_dwell is not None and not (
            isinstance(self.max_dwell, int | np.integer) and self.max_dwell >= 0
        ):
            raise ValueError(f"max_dwell must be an integer >= 0 or None, got {self.max_dwell!r}")
        if not (isinstance(self.n_durations, int | np.integer) and self.n_durations >= 2):
            raise ValueError(f"n_durations must be an integer >= 2, got {self.n_durations!r}")
        if self.onset_offsets is not None:
            off = np.asarray(self.onset_offsets, dtype=float)
            if off.ndim != 1 or not np.all(np.isfinite(off)):
                raise ValueError(
                    "onset_offsets must be None or a sequence of finite offsets (s), "
                    f"got {self.onset_offsets!r}"
                )
        if not (isinstance(self.n_components, int | np.integer) and self.n_components >= 1):
            raise ValueError(f"n_components must be an integer >= 1, got {self.n_components!r}")
        if not (
            isinstance(self.min_component_demos, int | np.integer) and self.min_component_demos >= 2
        ):
            raise ValueError(
                f"min_component_demos must be an integer >= 2, got {self.min_component_demos!r}"
            )
        for name in ("onset_prior", "relative_to_start", "onset_evidence", "survival_evidence"):
            value = getattr(self, name)
            if not isinstance(value, bool | np.bool_):
                # a truthy string such as "no" would silently turn the option on
                raise ValueError(f"{name} must be a bool, got {type(value).__name__} {value!r}")

    def _fit(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]] | None,
        dt: float | None,
    ) -> IntentionModel:
        self.__dict__.pop("_known_duration", None)  # a refitted told copy is a model again
        self.tasks_ = tuple(demos)
        self.components_: tuple[str, ...] = ()
        self.component_task_: dict[str, str] = {}
        self.component_log_weight_: dict[str, float] = {}
        self.promps_: dict[str, ProMP] = {}
        self.duration_priors_: dict[str, LogNormalPrior | OnsetDurationPrior] = {}
        self.train_: dict[str, tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]] = {}
        self.start_mean_: dict[str, NDArray[np.float64]] = {}
        self.start_cov_: dict[str, NDArray[np.float64]] = {}
        self.end_dwell_ratio_: dict[str, float] = {}
        n_dims: int | None = None
        all_durations = []
        units = []
        for task in self.tasks_:
            try:
                ys, ts = check_trajectories(
                    demos[task], None if times is None else times[task], dt, n_dims
                )
            except ValueError as exc:
                raise ValueError(f"task {task!r}: {exc}") from exc
            n_dims = ys[0].shape[1]
            ts = [t - t[0] for t in ts]
            groups = self._component_groups(ts)
            names = [task] if len(groups) == 1 else [f"{task}|{g}" for g in range(len(groups))]
            if len(groups) > 1 and any(n in demos for n in names):
                raise ValueError(
                    f"component names {names} of task {task!r} clash with task names "
                    f"{list(demos)}; rename the tasks"
                )
            for name, idx in zip(names, groups, strict=True):
                try:
                    self._fit_unit(name, [ys[i] for i in idx], [ts[i] for i in idx])
                except ValueError as exc:
                    raise ValueError(f"task {task!r}: {exc}") from exc
                pm = self.promps_[name]
                units.append(name)
                self.component_task_[name] = task
                self.component_log_weight_[name] = float(np.log(len(idx) / len(ys)))
                all_durations.append(pm.durations_)
        assert n_dims is not None  # fit checked that demos is non-empty
        self.n_dims_ = int(n_dims)
        self._check_noise()
        self._check_dim_params()
        self.components_ = tuple(units)
        self._set_task_end_dwell_ratios()
        self.grid_ = duration_grid(np.concatenate(all_durations), self.n_durations)
        self._chol_cache: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        self._longest: float | None = None
        return self

    def _set_task_end_dwell_ratios(self) -> None:
        """Each task's end-dwell ratio over the demonstrations of all its components.

        The ratio of a task (public ``end_dwell`` and ``duration_of_span``) pools its units'
        ``end_dwells_ / durations_``; with one component per task it is the unit's own ratio.
        """
        for task in self.tasks_:
            ratios = [
                self.promps_[u].end_dwells_ / self.promps_[u].durations_
                for u in self.components_
                if self.component_task_[u] == task
            ]
            self.end_dwell_ratio_[task] = float(np.median(np.concatenate(ratios)))

    def _component_groups(self, ts: list[NDArray[np.float64]]) -> list[NDArray[np.intp]]:
        """Return the indices of a task's demonstrations in each speed component.

        ``min(n_components, n // min_component_demos)`` groups (at least one) by quantiles of
        the log recording length, so that each component keeps enough demonstrations. When
        tied lengths would leave a group with fewer than two demonstrations (e.g. recordings
        resampled to one length), the sorted demonstrations are cut into equal parts instead.
        """
        n_groups = max(1, min(int(self.n_components), len(ts) // int(self.min_component_demos)))
        if n_groups == 1:
            return [np.arange(len(ts))]
        log_len = np.log([max(float(t[-1]), 1e-9) for t in ts])
        bounds = np.quantile(log_len, np.linspace(0.0, 1.0, n_groups + 1)[1:-1])
        label = np.searchsorted(bounds, log_len)
        groups = [np.flatnonzero(label == g) for g in range(n_groups)]
        if min(g.size for g in groups) < 2:
            groups = [
                np.sort(g) for g in np.array_split(np.argsort(log_len, kind="stable"), n_groups)
            ]
        return groups

    def _fit_unit(
        self, name: str, ys: list[NDArray[np.float64]], ts: list[NDArray[np.float64]]
    ) -> None:
        """Fit the ProMP and duration prior of one task (or one component of a task)."""
        n_dims = ys[0].shape[1]
        od = self._onset_dims(n_dims)
        starts = np.stack([y[0] for y in ys])  # (N, D)
        self.start_mean_[name] = starts.mean(axis=0)
        self.start_cov_[name] = np.atleast_2d(np.cov(starts, rowvar=False))
        if self.relative_to_start:
            ys = [self._shift(y, od, y[0, od]) for y in ys]
        onsets = np.zeros(len(ys))
        if self.onset_threshold is not None:
            for i, (y, t) in enumerate(zip(ys, ts, strict=True)):
                on = detect_onset(t, y[:, od], self.onset_threshold)
                # a demonstration that never leaves its start keeps the onset at 0
                onsets[i] = 0.0 if on is None or on >= t[-1] else on
        ends = None
        if self.arrival_threshold is not None:
            ends = np.empty(len(ys))
            for i, (y, t) in enumerate(zip(ys, ts, strict=True)):
                far = np.flatnonzero(
                    np.linalg.norm(y[:, od] - y[-1, od], axis=1) > self.arrival_threshold
                )
                k = far[-1] + 1 if far.size else len(t) - 1
                ends[i] = max(t[min(k, len(t) - 1)], onsets[i] + 2 * (t[1] - t[0]))
                ends[i] = min(ends[i], t[-1])
        promp = ProMP(
            n_basis=self.n_basis,
            width=self.width,
            layout=self.layout,
            prior_strength=self.prior_strength,
        )
        promp.fit(ys, ts, onsets=onsets, ends=ends)
        self.promps_[name] = promp
        if self.onset_threshold is not None and self.onset_prior:
            self.duration_priors_[name] = OnsetDurationPrior.fit(promp.onsets_, promp.durations_)
        else:
            self.duration_priors_[name] = LogNormalPrior.fit(promp.durations_)
        self.train_[name] = (ys, ts)
        self.end_dwell_ratio_[name] = float(np.median(promp.end_dwells_ / promp.durations_))

    @staticmethod
    def _shift(
        y: NDArray[np.float64], cols: list[int], origin: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        y = y.copy()
        y[:, cols] -= origin
        return y

    def with_known_duration(self, duration: float, duration_prior: bool = True) -> IntentionModel:
        """Return a copy of the model told the movement's duration (a reference, not a method).

        The copy's duration grid holds ``duration`` alone. With ``duration_prior`` each task's
        evidence is ``p(y | T, task) p(T | task)``: the likelihood at that duration times the
        density of the duration under the task's prior (given the onset the model uses, for
        the joint (wait, duration) prior), Bayes' rule for the task once T is known, which
        keeps what the duration says about the task. Without it the tasks are compared by
        ``p(y | T, task)`` alone, which is robust to a duration prior that misfits the test
        people (the env's true-duration reference, see docs/agent.md). The fitted model is not
        modified.

        Parameters
        ----------
        duration : float
            Duration T (s) in the model's convention: from the onset for an onset-aligned
            model, from the first sample otherwise (up to the arrival with
            ``arrival_threshold``, see :meth:`duration_of_span`).
        duration_prior : bool
            Include ``log p(T | task)`` in the task evidence.

        Returns
        -------
        IntentionModel
        """
        self._check_fitted()
        if not _positive_finite(duration):
            raise ValueError(f"duration must be a positive finite number (s), got {duration!r}")
        told = copy.copy(self)
        told.grid_ = np.array([float(duration)])
        told._known_duration = bool(duration_prior)
        return told

    def longest_block(self) -> float:
        """Longest observed block (s, first to last sample) the model accepts.

        The wait plus the movement of the longest training demonstration (with
        ``arrival_threshold``, plus its wait at the goal, where the phase stays at 1): a block
        that lasts longer cannot be explained by any duration the model knows, and
        :meth:`recognise` and :meth:`predict` refuse it.
        """
        self._check_fitted()
        longest = self.__dict__.get("_longest")
        if longest is None:
            longest = max(
                float(np.max(pm.onsets_ + pm.durations_ + pm.end_dwells_))
                for pm in self.promps_.values()
            )
            self._longest = longest
        return longest

    def _check_fitted(self) -> None:
        if not hasattr(self, "promps_"):
            raise NotFittedError(
                "this IntentionModel is not fitted yet; call fit(demos, ...) first"
            )

    def _check_dim_params(self) -> None:
        """Refuse ``onset_dims``, ``recognition_dims`` or ``duration_dims`` the data cannot have.

        The default ``onset_dims`` (0, 1, 2) keeps the dims the data has (the positions of a
        model with fewer dims); dims given otherwise must all exist.
        """
        n = self.n_dims_
        for name in ("onset_dims", "recognition_dims", "duration_dims"):
            value = getattr(self, name)
            if value is None:  # onset_dims None is refused before (_check_hyperparameters)
                continue
            dims = _dim_tuple(value, name)
            if name == "onset_dims" and dims == (0, 1, 2):
                continue
            if not dims or any(d < 0 or d >= n for d in dims) or len(set(dims)) != len(dims):
                raise ValueError(
                    f"{name} must be distinct dimension indices in [0, {n}) (the demonstrations "
                    f"have {n} dims), got {list(dims)}"
                )

    def _rec_dur_dims(self, obs_dims: list[int]) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """Dims of the task likelihood and of the duration posterior, as tuples of ints.

        ``recognition_dims`` None means the observed dims, ``duration_dims`` None the
        recognition dims: the two are compared by value, however they were written.
        """
        rec = tuple(obs_dims)
        if self.recognition_dims is not None:
            rec = _dim_tuple(self.recognition_dims, "recognition_dims")
        dur = rec if self.duration_dims is None else _dim_tuple(self.duration_dims, "duration_dims")
        return rec, dur

    def _check_noise(self) -> None:
        """Refuse a ``noise`` that is not None, one variance or one per dimension (> 0)."""
        if self.noise is None:
            return
        v = np.asarray(self.noise, dtype=float)
        if v.ndim > 1 or v.size not in (1, self.n_dims_):
            raise ValueError(
                f"noise must be None, one variance or {self.n_dims_} (one per dimension), "
                f"got shape {v.shape}"
            )
        if not np.all(np.isfinite(v) & (v > 0)):
            raise ValueError(f"noise variances must be positive and finite, got {self.noise!r}")

    def _noise(self, task: str) -> NDArray[np.float64]:
        if self.noise is None:
            base = self.promps_[task].noise_
        else:
            base = np.broadcast_to(np.asarray(self.noise, dtype=float), (self.n_dims_,))
        return base * float(self.noise_inflation)

    def _sub_prior(self, task: str, dims: tuple[int, ...]) -> tuple:
        key = (task, dims)
        if key not in self._chol_cache:
            pm = self.promps_[task]
            m = pm.basis.n_basis
            idx = np.concatenate([np.arange(d * m, (d + 1) * m) for d in dims])
            cov = pm.weight_cov_[np.ix_(idx, idx)]
            self._chol_cache[key] = (pm.weight_mean_[idx], np.linalg.cholesky(cov))
        return self._chol_cache[key]

    # ------------------------------------------------------------------ inference helpers
    def _prepare(
        self, t: ArrayLike, y: ArrayLike, dims: Sequence[int] | None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[int], float | None]:
        self._check_fitted()
        obs_dims = list(range(self.n_dims_)) if dims is None else [int(d) for d in dims]
        if any(d < 0 or d >= self.n_dims_ for d in obs_dims) or len(set(obs_dims)) != len(obs_dims):
            raise ValueError(
                f"observed dims must be distinct indices in [0, {self.n_dims_}), got {obs_dims}"
            )
        yy = _as_2d_finite(y, "observations", len(obs_dims))
        tt = _check_block_times(t, yy.shape[0])
        longest = self.longest_block()
        if tt[-1] - tt[0] > longest:
            raise ValueError(
                f"the observed block lasts {tt[-1] - tt[0]:.3g} s, longer than any training "
                f"demonstration can explain (longest {longest:.3g} s)"
            )
        tt = tt - tt[0]
        onset: float | None = 0.0
        if self.onset_threshold is not None:
            od = [obs_dims.index(d) for d in self._onset_dims(self.n_dims_) if d in obs_dims]
            if not od:
                raise ValueError("onset detection needs the onset dims among the observed dims")
            onset = detect_onset(tt, yy[:, od], self.onset_threshold)
        if self.relative_to_start:
            cols = [obs_dims.index(d) for d in self._onset_dims(self.n_dims_) if d in obs_dims]
            yy = self._shift(yy, cols, yy[0, cols])
        if onset is not None and self.max_dwell is not None:
            first = max(int(np.searchsorted(tt, onset)) - int(self.max_dwell), 0)
            tt, yy = tt[first:], yy[first:]
        return tt, yy, obs_dims, onset

    def _grid_stats(
        self,
        tt: NDArray[np.float64],
        yy: NDArray[np.float64],
        onset: float | None,
        n_obs: int,
        skip_ruled_out: bool = False,
        lazy: bool = False,
    ) -> BlockStats:
        grid = self.grid_
        on = tt[-1] if onset is None else onset
        basis = self.promps_[self.components_[0]].basis
        if skip_ruled_out and self.noise_time_constant is None and onset is not None:
            # candidates shorter than the elapsed movement are ruled out (BlockStats.allowed):
            # compute the statistics of the others only
            keep = _allowed(grid, onset, float(tt[-1]))
            if lazy:
                # only those the adaptive grid search asks for, when it asks (_eval_pairs)
                m = basis.n_basis
                st = BlockStats(
                    float(tt[-1]), onset, np.zeros((grid.size, m, m)),
                    np.zeros((grid.size, m, yy.shape[1])), (yy**2).sum(axis=0), yy.shape[0],
                    yy[0], yy[-1], n_obs, computed=np.zeros(grid.size, bool),
                )  # fmt: skip
                st.__dict__["_lazy"] = (tt, yy, on, basis, keep)
                return st
            if not keep.all():
                idx = np.flatnonzero(keep)
                sub = self._grid_stats_on(tt, yy, on, grid[idx], basis)
                gram = np.zeros((grid.size, *sub[0].shape[1:]))
                cross = np.zeros((grid.size, *sub[1].shape[1:]))
                gram[idx], cross[idx] = sub
                return BlockStats(
                    float(tt[-1]), onset, gram, cross, (yy**2).sum(axis=0), yy.shape[0],
                    yy[0], yy[-1], n_obs, computed=keep,
                )  # fmt: skip
        if self.noise_time_constant is not None:
            z = np.minimum(np.maximum(tt - on, 0.0)[None, :] / grid[:, None], 1.0)
            phi_w, y_w, log_jac = self._whiten(tt, basis(z), yy)
            phit = np.swapaxes(phi_w, 1, 2)
            return BlockStats(
                float(tt[-1]), onset, phit @ phi_w, phit @ y_w, (y_w**2).sum(axis=0),
                yy.shape[0], yy[0], yy[-1], n_obs, log_jac,
            )  # fmt: skip
        gram, cross = self._grid_stats_on(tt, yy, on, grid, basis)
        return BlockStats(
            float(tt[-1]),
            onset,
            gram,
            cross,
            (yy**2).sum(axis=0),
            yy.shape[0],
            yy[0],
            yy[-1],
            n_obs,
        )

    @staticmethod
    def _grid_stats_on(
        tt: NDArray[np.float64],
        yy: NDArray[np.float64],
        on: float,
        grid: NDArray[np.float64],
        basis: RBFBasis,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """White-noise ``phi^T phi`` (J, M, M) and ``phi^T y`` (J, M, d) for the durations."""
        # samples up to the onset all sit at phase 0: aggregate them into one rank-one term
        pre = int(np.searchsorted(tt, on, side="right"))
        phi0 = _phase0(basis)  # (M,)
        m, n_cand = phi0.size, grid.size
        gram0 = pre * np.outer(phi0, phi0)
        cross0 = np.outer(phi0, yy[:pre].sum(axis=0))
        if pre >= tt.size:
            return (
                np.broadcast_to(gram0, (n_cand, m, m)).copy(),
                np.broadcast_to(cross0, (n_cand, m, yy.shape[1])).copy(),
            )
        gram = np.empty((n_cand, m, m))
        cross = np.empty((n_cand, m, yy.shape[1]))
        # phases beyond 1 only occur for candidates shorter than the elapsed movement,
        # which are excluded (BlockStats.allowed); clipping keeps the basis cheap there
        dt_on, y_on = tt[pre:] - on, yy[pre:]
        # candidates in chunks of about 1 MB of basis values (the (J, M, n') layout of
        # RBFBasis.transposed makes both products C-contiguous), in a reused buffer
        step = max(1, (1 << 17) // (dt_on.size * m))
        for a in range(0, n_cand, step):
            b = min(a + step, n_cand)
            z = np.minimum(dt_on[None, :] / grid[a:b, None], 1.0)  # (j, n')
            phit = basis.transposed(z, workspace("grid_phit", (b - a, m, dt_on.size)))
            np.matmul(phit, np.swapaxes(phit, 1, 2), out=gram[a:b])
            np.matmul(phit, y_on, out=cross[a:b])
        gram += gram0
        cross += cross0
        return gram, cross

    def _ar_coefficients(self, tt: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Per-step AR(1) coefficients rho_t and innovation scales 1 / sqrt(1 - rho_t^2)."""
        assert self.noise_time_constant is not None  # only called for AR(1) noise
        rho = np.exp(-np.diff(tt) / float(self.noise_time_constant))
        return rho, 1.0 / np.sqrt(1.0 - rho * rho)

    def _whiten(
        self, tt: NDArray[np.float64], phi: NDArray[np.float64], yy: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """Whiten basis rows and samples for Ornstein-Uhlenbeck (AR(1)) observation noise.

        With ``eps_t = rho_t eps_{t-1} + eta_t``, ``rho_t = exp(-dt_t / tau)`` and a stationary
        variance r, the rows ``(x_t - rho_t x_{t-1}) / sqrt(1 - rho_t^2)`` (and ``x_0``) have
        independent noise of variance r. Returns the whitened phi (..., n, M), y (n, d) and
        the log-Jacobian ``d * sum_t log(1 / sqrt(1 - rho_t^2))`` of the transformation.
        """
        rho, scale = self._ar_coefficients(tt)
        phi_w = phi.copy()
        phi_w[..., 1:, :] = (phi[..., 1:, :] - rho[:, None] * phi[..., :-1, :]) * scale[:, None]
        y_w = yy.copy()
        y_w[1:] = (yy[1:] - rho[:, None] * yy[:-1]) * scale[:, None]
        return phi_w, y_w, float(yy.shape[1] * np.log(scale).sum())

    def _stacked_prior(self, dims: tuple[int, ...]) -> tuple:
        """Per-task precision-form quantities of the observed dims, stacked over tasks."""
        pre = None
        if self.noise is not None:
            # the noise is the model's (not the ProMPs'): key on it without stacking it
            raw = np.asarray(self.noise, dtype=float).tobytes()
            pre = ("stacked_pre", dims, raw, float(self.noise_inflation))
            if pre in self._chol_cache:
                return self._chol_cache[pre]
        noise = np.stack([self._noise(k)[list(dims)] for k in self.components_])
        key = ("stacked", dims, noise.tobytes())
        if key not in self._chol_cache:
            from scipy.linalg import solve_triangular

            mus, precs, logdets, bounds = [], [], [], []
            for i, k in enumerate(self.components_):
                mu, chol = self._sub_prior(k, dims)
                p = mu.size
                m = p // len(dims)
                li = solve_triangular(chol, np.eye(p), lower=True, check_finite=False)
                sd = np.repeat(np.sqrt(noise[i]), m)
                prec = (li.T @ li) * sd[:, None] * sd[None, :]
                prec = 0.5 * (prec + prec.T)
                mus.append(mu)
                precs.append(prec)
                logdets.append(2.0 * np.log(np.diagonal(chol)).sum())
                bounds.append(2.0 / max(float(np.linalg.eigvalsh(prec)[0]), 1e-300))
            self._chol_cache[key] = (
                np.stack(mus), np.stack(precs), np.array(logdets), noise, np.array(bounds)
            )  # fmt: skip
        if pre is not None:
            self._chol_cache[pre] = self._chol_cache[key]
        return self._chol_cache[key]

    def _task_loglik(
        self,
        task: str,
        st: BlockStats,
        obs_dims: list[int],
        use_dims: Sequence[int] | None,
        candidates: NDArray[np.bool_] | None = None,
        adaptive: bool = False,
    ) -> NDArray[np.float64]:
        """Log marginal likelihood over the grid; ``-inf`` outside ``candidates``.

        Only the candidates in ``candidates`` (default those allowed by the block, see
        :meth:`BlockStats.allowed`, and whose statistics were computed) are evaluated, for all
        tasks at once; the others are computed on demand when a later call asks for them.
        ``adaptive`` (default candidates only) uses the coarse-to-fine evaluation of
        :attr:`grid_search` and returns interpolated values for the candidates it skips.
        """
        dims = tuple(obs_dims) if use_dims is None else tuple(int(d) for d in use_dims)
        cache = st.__dict__.setdefault("_ll_cache", {})
        n_grid = st.gram.shape[0]
        adaptive = adaptive and candidates is None
        if candidates is None:
            candidates = self._default_candidates(st)
        if dims not in cache:
            if not set(dims) <= set(obs_dims):
                raise ValueError(f"dims {dims} must be among the observed dims {obs_dims}")
            n_tasks = len(self.components_)
            cache[dims] = (np.full((n_tasks, n_grid), -np.inf), np.zeros((n_tasks, n_grid), bool))
        lls, done = cache[dims]
        k = self.components_.index(task)
        if adaptive:
            key = ("adaptive", dims)
            if key not in cache:
                cache[key] = self._adaptive_loglik(st, obs_dims, dims, candidates)
            return cache[key][k]
        todo = candidates[None] & ~done
        if todo.any():
            self._eval_pairs(st, obs_dims, dims, *np.nonzero(todo))
        return lls[k]

    def _eval_pairs(
        self,
        st: BlockStats,
        obs_dims: list[int],
        dims: tuple[int, ...],
        task_of: NDArray[np.intp],
        cand_of: NDArray[np.intp],
    ) -> None:
        """Evaluate and cache the log-likelihoods of (task, candidate) pairs sorted by task."""
        lls, done = st.__dict__["_ll_cache"][dims]
        cols = [obs_dims.index(d) for d in dims]
        used = np.zeros(lls.shape[1], bool)
        used[cand_of] = True
        uc = np.flatnonzero(used)
        inv = (np.cumsum(used) - 1)[cand_of]  # position of each pair's candidate in uc
        lazy, computed = st.__dict__.get("_lazy"), st.computed  # a lazy block has both
        if lazy is not None and computed is not None and not computed[uc].all():
            tt, yy, on, basis, _ = lazy
            miss = uc[~computed[uc]]
            st.gram[miss], st.cross[miss] = self._grid_stats_on(tt, yy, on, self.grid_[miss], basis)
            computed[miss] = True
        mus, precs, logdets, noise, bounds = self._stacked_prior(dims)
        ll = _pair_log_marginal(
            precs, logdets, mus, st.gram[uc], st.cross[uc][:, :, cols], st.sumsq[cols],
            noise, st.n, bounds, task_of, inv,
        )  # fmt: skip
        lls[task_of, cand_of] = ll + st.log_jacobian * len(dims) / st.sumsq.size
        done[task_of, cand_of] = True

    def _adaptive_loglik(
        self,
        st: BlockStats,
        obs_dims: list[int],
        dims: tuple[int, ...],
        candidates: NDArray[np.bool_],
    ) -> NDArray[np.float64]:
        """Coarse-to-fine log-likelihoods (K, J) over ``candidates`` (see ``grid_search``)."""
        lls, done = st.__dict__["_ll_cache"][dims]
        cand = np.flatnonzero(candidates)
        stride = int(self.adaptive_stride)
        n_tasks, nc = len(self.components_), cand.size
        if stride <= 1 or nc <= 2 * stride:
            todo = candidates[None] & ~done
            if todo.any():
                self._eval_pairs(st, obs_dims, dims, *np.nonzero(todo))
            return lls
        logw = np.stack([self._log_weights(t, st)[0][cand] for t in self.components_])  # (K, nc)
        ev = np.zeros((n_tasks, nc), bool)
        ev[:, ::stride] = True
        ev[:, -1] = True
        tk, jc = np.nonzero(ev & ~done[:, cand])
        if tk.size:
            self._eval_pairs(st, obs_dims, dims, tk, cand[jc])
        # fill every gap between coarse candidates with an end within the margin of the best
        # coarse log posterior. One round is enough: the best only rises as candidates are
        # added, so no other coarse candidate can come within the margin, and the candidates
        # of a filled gap have evaluated neighbours on both sides.
        lp = np.where(ev, lls[:, cand] + logw, -np.inf)
        good = lp >= lp.max(axis=1, keepdims=True) - float(self.adaptive_margin)
        prev = np.arange(nc) // stride * stride  # coarse neighbours of each candidate
        nxt = np.minimum(prev + stride, nc - 1)
        new = ~ev & (good[:, prev] | good[:, nxt])
        tk, jc = np.nonzero(new & ~done[:, cand])
        if tk.size:
            self._eval_pairs(st, obs_dims, dims, tk, cand[jc])
        ev |= new | done[:, cand]  # (and any candidate evaluated by an earlier call)
        out = np.full_like(lls, -np.inf)
        logt = np.log(self.grid_[cand])
        for t in range(n_tasks):
            out[t, cand] = np.interp(logt, logt[ev[t]], lls[t, cand[ev[t]]])
        return out

    def _default_candidates(self, st: BlockStats) -> NDArray[np.bool_]:
        if self.arrival_threshold is not None:
            ok = np.ones(self.grid_.size, bool)
        else:
            ok = st.allowed(self.grid_)
        computed = st.__dict__.get("computed")
        lazy = st.__dict__.get("_lazy")
        if lazy is not None:
            return ok & lazy[4]
        return ok if computed is None else ok & computed

    def _adaptive(self, method: str, obs_dims: list[int]) -> bool:
        """Whether the coarse-to-fine grid evaluation applies (see ``grid_search``)."""
        if self.grid_search not in ("exhaustive", "adaptive"):
            raise ValueError(
                f"grid_search must be 'exhaustive' or 'adaptive', got {self.grid_search!r}"
            )
        rec, dur = self._rec_dur_dims(obs_dims)
        return self.grid_search == "adaptive" and method == "bayes" and rec == dur

    def _log_weights(self, task: str, st: BlockStats) -> tuple[NDArray[np.float64], float, float]:
        """Log prior weights of the grid, the onset used and the onset log-likelihood."""
        cache = st.__dict__.setdefault("_logw_cache", {})
        if task in cache:
            return cache[task]
        grid = self.grid_
        onset = st.onset
        allowed = st.allowed(grid) if self.arrival_threshold is None else np.ones(grid.size, bool)
        on = float(st.t_last if onset is None else onset)
        if onset is None:
            # not moving yet: the onset lies in the future; use the typical training onset
            on = max(on, float(np.median(self.promps_[task].onsets_)))
        prior = self.duration_priors_[task]
        onset_ll = 0.0
        if isinstance(prior, OnsetDurationPrior):
            if self.onset_evidence:
                onset_ll = prior.onset_log_likelihood(onset, st.t_last)
            prior = prior.conditional(on)
        if self.__dict__.get("_known_duration"):
            # told T with its prior (with_known_duration): the prior density at T,
            # unnormalised, so that the evidence keeps p(T | task); told T without it, the
            # normalisation below leaves 0 at the one candidate
            logw = np.where(allowed, prior.logpdf(grid), -np.inf)
            cache[task] = (logw, on, onset_ll)
            return cache[task]
        # geometric grid: the cell width is proportional to T
        logw = prior.logpdf(grid) + np.log(grid)
        if self.survival_evidence:
            # normalised over the whole grid: the allowed mass P(T >= elapsed | task) stays in
            logw = np.where(allowed, logw - logsumexp(logw), -np.inf)
        else:
            logw = np.where(allowed, logw, -np.inf)
            logw -= logsumexp(logw)
        cache[task] = (logw, on, onset_ll)
        return cache[task]

    def _estimate(
        self, task: str, method: str, obs_dims: list[int], st: BlockStats
    ) -> tuple[DurationEstimate, float]:
        grid = self.grid_
        rec_dims, dur_dims = self._rec_dur_dims(obs_dims)
        adaptive = self._adaptive(method, obs_dims)
        ll_rec = self._task_loglik(task, st, obs_dims, rec_dims, adaptive=adaptive)
        ll_dur = ll_rec if dur_dims == rec_dims else self._task_loglik(task, st, obs_dims, dur_dims)
        logw, on, onset_ll = self._log_weights(task, st)
        if method == "bayes":
            lp = ll_dur + logw
            norm = logsumexp(lp)
            lp = lp - norm
            post = np.exp(lp)
            j = int(np.argmax(lp))
            t_map = float(grid[j])
            t_mean = float(np.exp(post @ np.log(grid)))  # posterior mean of log T
            if dur_dims == rec_dims:
                evidence = float(norm)  # logsumexp(ll_rec + logw)
            else:
                evidence = float(logsumexp(ll_rec + lp))
            point = t_mean if self.point_estimate == "mean" else t_map
            return DurationEstimate(method, t_map, point, on, grid, lp), evidence + onset_ll
        allowed = st.allowed(grid) if self.arrival_threshold is None else np.ones(grid.size, bool)
        if method == "mean":
            dur = float(np.mean(self.promps_[task].durations_))
            crit = -np.abs(np.log(grid) - np.log(dur))
        elif method == "ml":
            crit = np.where(allowed, ll_dur, -np.inf)
            dur = float(grid[int(np.argmax(crit))])
        elif method == "distance":
            # sum_t ||y_t - Phi_t mu||^2 from the sufficient statistics
            dims = list(dur_dims)
            pm = self.promps_[task]
            wm = pm.weight_mean_.reshape(pm.n_dims_, -1)
            err = np.zeros(grid.size)
            for d in dims:
                c = obs_dims.index(d)
                err += st.sumsq[c] - 2 * st.cross[:, :, c] @ wm[d] + (st.gram @ wm[d]) @ wm[d]
            crit = np.where(allowed, -err, -np.inf)
            dur = float(grid[int(np.argmax(crit))])
        else:  # model
            ys, _ = self.train_[task]
            od = self._onset_dims(self.n_dims_)
            n_o = st.n_observed
            disp = [np.linalg.norm(y[min(n_o, len(y)) - 1, od] - y[0, od]) for y in ys]
            cols = [obs_dims.index(d) for d in od if d in obs_dims]
            x = float(np.linalg.norm(st.y_last[cols] - st.y_first[cols])) if cols else 0.0
            pm = self.promps_[task]
            a, b = fit_alpha_regression(disp, pm.durations_)
            alpha = a + b * x
            dur = 1.0 / alpha if alpha > 1.0 / grid[-1] else float(grid[-1])
            dur = float(np.clip(dur, grid[0], grid[-1]))
            crit = -np.abs(np.log(grid) - np.log(dur))
        j = int(np.argmax(crit))
        if not np.isfinite(ll_rec[j]):
            # a candidate the block rules out (skipped so far): evaluate it now
            one = np.zeros(grid.size, bool)
            one[j] = True
            ll_rec = self._task_loglik(task, st, obs_dims, rec_dims, candidates=one)
        # likelihood at the chosen duration (nearest grid point)
        evidence = float(ll_rec[j]) + onset_ll
        return DurationEstimate(method, dur, dur, on, grid, crit), evidence

    def recognise_from_stats(
        self, st: BlockStats, obs_dims: Sequence[int] | None = None, method: str | None = None
    ) -> Recognition:
        """Task posterior from the sufficient statistics of an observed block.

        Parameters
        ----------
        st : BlockStats
            Statistics accumulated over the candidate durations (see ``block_stats``).
        obs_dims : sequence of int, optional
            Observed dimensions (default all).
        method : str, optional
            Duration estimator (default ``duration_method``).

        Returns
        -------
        recognition : Recognition
        """
        method = check_method(self.duration_method if method is None else method)
        obs_dims = list(range(self.n_dims_)) if obs_dims is None else [int(d) for d in obs_dims]
        durs, evidences = {}, []
        for unit in self.components_:
            est, e = self._estimate(unit, method, obs_dims, st)
            durs[unit] = est
            evidences.append(e)
        ev = np.asarray(evidences)
        if self.components_ == self.tasks_:
            post = np.exp(ev - logsumexp(ev))
            return Recognition(self.tasks_, post, ev, durs)
        # a task's evidence is the mixture over its components (weights: their shares)
        ev = ev + np.array([self.component_log_weight_[u] for u in self.components_])
        task_evidences, best = [], {}
        for task in self.tasks_:
            idx = [i for i, u in enumerate(self.components_) if self.component_task_[u] == task]
            task_evidences.append(logsumexp(ev[idx]))
            best[task] = self.components_[idx[int(np.argmax(ev[idx]))]]
        task_ev = np.asarray(task_evidences)
        post = np.exp(task_ev - logsumexp(task_ev))
        return Recognition(
            self.tasks_, post, task_ev, {k: durs[best[k]] for k in self.tasks_}, best
        )

    def _skips_ruled_out(self, method: str | None) -> bool:
        """Whether the estimator never looks at candidates the block rules out."""
        method = self.duration_method if method is None else method
        return self.arrival_threshold is None and method in ("bayes", "ml", "distance")

    def _recognise_block(
        self,
        tt: NDArray[np.float64],
        yy: NDArray[np.float64],
        obs_dims: list[int],
        onset: float | None,
        n_obs: int,
        method: str | None,
    ) -> Recognition:
        offsets = self.onset_offsets
        lazy = self._adaptive(
            check_method(self.duration_method if method is None else method), obs_dims
        )
        if onset is None or not offsets:
            skip = self._skips_ruled_out(method)
            return self.recognise_from_stats(
                self._grid_stats(tt, yy, onset, n_obs, skip, lazy), obs_dims, method
            )
        # marginalise a small uniform uncertainty on the detected onset (threshold crossings
        # jitter by a few samples): evidence averaged over the offsets, durations from the
        # most likely offset of each task
        recs = []
        for off in offsets:
            on = min(max(onset + off, 0.0), float(tt[-1]))
            recs.append(
                self.recognise_from_stats(
                    self._grid_stats(tt, yy, on, n_obs, self._skips_ruled_out(method), lazy),
                    obs_dims,
                    method,
                )
            )
        ev = np.stack([r.log_evidence for r in recs])  # (L, K)
        total = np.array([logsumexp(ev[:, k]) for k in range(ev.shape[1])]) - np.log(len(recs))
        best = np.argmax(ev, axis=0)
        durs = {k: recs[int(best[i])].durations[k] for i, k in enumerate(self.tasks_)}
        comps = {k: recs[int(best[i])].component(k) for i, k in enumerate(self.tasks_)}
        post = np.exp(total - logsumexp(total))
        return Recognition(self.tasks_, post, total, durs, comps)

    # ------------------------------------------------------------------ public inference
    def recognise(
        self,
        t: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None = None,
        method: str | None = None,
    ) -> Recognition:
        """Posterior over tasks given the first samples of a movement.

        Parameters
        ----------
        t : array-like, shape (n,)
            Time stamps (s); the first observed sample is the start of the movement.
        y : array-like, shape (n, len(dims))
            Observed samples.
        dims : sequence of int, optional
            Dimensions present in ``y`` (default all).
        method : str, optional
            Duration estimator (default ``duration_method``).

        Returns
        -------
        recognition : Recognition
        """
        tt, yy, obs_dims, onset = self._prepare(t, y, dims)
        return self._recognise_block(tt, yy, obs_dims, onset, int(np.asarray(t).size), method)

    def end_dwell(self, task: str | None, duration: float) -> float:
        """Rest (s) that a prediction adds after the duration of ``task``.

        With ``arrival_threshold`` the duration ends at the arrival and the hand then rests
        ``end_dwell_ratio_[task]`` times it (a task unknown to the model, or None, takes the
        tasks' median ratio, as in :meth:`duration_of_span`); otherwise the rest is 0.

        Parameters
        ----------
        task : str or None
        duration : float
            Duration T (s), from the onset.

        Returns
        -------
        float
        """
        if not self.arrival_threshold:
            return 0.0
        return self._end_dwell_ratio(task) * duration

    def _end_dwell_ratio(self, task: str | None) -> float:
        ratio = self.end_dwell_ratio_.get(task) if task is not None else None
        if ratio is None:
            ratio = float(np.median([self.end_dwell_ratio_[k] for k in self.tasks_]))
        return float(ratio)

    def duration_of_span(self, task: str | None, span: float) -> float:
        """Duration whose prediction lasts ``span`` from the onset.

        The inverse of ``duration + end_dwell(task, duration)``; a task unknown to the model
        (or None) takes the tasks' median end-dwell ratio.

        Parameters
        ----------
        task : str or None
        span : float
            Time (s) from the onset to the end of the movement.

        Returns
        -------
        float
        """
        if not self.arrival_threshold:
            return float(span)
        return float(span) / (1.0 + self._end_dwell_ratio(task))

    def _predict_task(
        self,
        task: str,
        tt: NDArray[np.float64],
        yy: NDArray[np.float64],
        obs_dims: list[int],
        est: DurationEstimate,
        n_points: int,
    ) -> tuple[
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        float,
        NDArray[np.float64],
        NDArray[np.float64],
    ]:
        pm = self.promps_[task]
        dur = est.duration_mean
        z_obs = np.minimum(phases_from_times(tt, dur, est.onset), 1.0)
        noise = self._noise(task)
        p = pm.basis.n_basis * pm.n_dims_
        fast = (
            pm._quat_idx(pm.n_dims_) is None and yy.size > p and bool(np.all(noise[obs_dims] > 0))
        )
        if self.noise_time_constant is None and not fast:
            post = pm.condition(z_obs, yy, dims=obs_dims, noise=noise)
        else:
            # information-form block update (what ProMP.condition does for these blocks,
            # without its validation and the Cholesky factor of the posterior); with OU
            # noise, on the whitened rows of the correlated-noise model
            phi_w, y_w = pm.design(z_obs), yy
            if self.noise_time_constant is not None:
                phi_w, y_w, _ = self._whiten(tt, phi_w, yy)
            m = phi_w.shape[1]
            p = m * pm.n_dims_
            a, b = np.zeros((p, p)), np.zeros(p)
            g, h = phi_w.T @ phi_w, phi_w.T @ y_w
            for j, k in enumerate(obs_dims):
                sl = slice(k * m, (k + 1) * m)
                a[sl, sl] = g / noise[k]
                b[sl] = h[:, j] / noise[k]
            mu, cov = posterior_from_stats(pm.weight_mean_, pm.weight_chol_, a, b)
            post = copy.copy(pm)
            post.weight_mean_, post.weight_cov_ = mu, 0.5 * (cov + cov.T)
        t_end = max(est.onset + dur + self.end_dwell(task, dur), tt[-1])
        times = np.linspace(tt[-1], t_end, n_points)
        z = np.minimum(phases_from_times(times, dur, est.onset), 1.0)
        # the trajectory and the goal (phase 1) in one evaluation
        z = np.append(z, 1.0)
        mean = post.mean_trajectory(z)
        cov = post.cov_trajectory(z)
        return times, mean[:-1], cov[:-1], t_end, mean[-1], cov[-1]

    def _check_predictable(self, obs_dims: list[int]) -> None:
        """Refuse to predict relative dims whose start point the model cannot supply.

        With ``relative_to_start`` the onset dims are modelled as displacements from the
        movement's first sample; an unobserved one takes the training start points' mean and
        covariance (``start_mean_``, ``start_cov_``), which a model loaded from a file written
        before they were learned does not have.
        """
        if not self.relative_to_start or "start_mean_" in self.__dict__:
            return
        missing = [d for d in self._onset_dims(self.n_dims_) if d not in obs_dims]
        if missing:
            raise ValueError(
                f"dims {missing} are modelled relative to the movement's first sample "
                "(relative_to_start=True) and this model has no training start points to "
                f"predict them from; observe them (observed dims {obs_dims}) or refit"
            )

    def _unshift(
        self,
        unit: str,
        mean: NDArray[np.float64],
        cov: NDArray[np.float64],
        goal: NDArray[np.float64],
        goal_cov: NDArray[np.float64],
        y: ArrayLike,
        obs_dims: list[int],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Add the start point back to the relative dimensions of a prediction.

        An observed onset dim gets the movement's first sample; an unobserved one the mean
        start point of the unit's training demonstrations, and the start points' covariance
        is added to its block of the covariances (start and displacement taken independent).
        Returns new arrays.
        """
        if not self.relative_to_start:
            return mean, cov, goal, goal_cov
        y0 = np.asarray(y, dtype=float)
        y0 = (y0[:, None] if y0.ndim == 1 else y0)[0]
        mean, cov, goal, goal_cov = mean.copy(), cov.copy(), goal.copy(), goal_cov.copy()
        od = self._onset_dims(self.n_dims_)
        for d in od:
            if d in obs_dims:
                mean[:, d] += y0[obs_dims.index(d)]
                goal[d] += y0[obs_dims.index(d)]
        un = np.array([d for d in od if d not in obs_dims], dtype=np.intp)
        if un.size:
            s_mean = self.start_mean_[unit][un]
            s_cov = self.start_cov_[unit][np.ix_(un, un)]
            mean[:, un] += s_mean
            goal[un] += s_mean
            cov[np.ix_(np.arange(cov.shape[0]), un, un)] += s_cov
            goal_cov[np.ix_(un, un)] += s_cov
        return mean, cov, goal, goal_cov

    def predict(
        self,
        t: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None = None,
        method: str | None = None,
        task: str | None = None,
        n_points: int = 50,
    ) -> Prediction:
        """Recognise the task and predict the rest of the movement.

        Parameters
        ----------
        t : array-like, shape (n,)
            Time stamps (s) of the observed samples.
        y : array-like, shape (n, len(dims))
            Observed samples.
        dims : sequence of int, optional
            Observed dimensions (default all); the others are predicted. With
            ``relative_to_start`` the onset dims must be among them (their start point is
            what turns the predicted displacement into a position).
        method : str, optional
            Duration estimator (default ``duration_method``).
        task : str, optional
            Force the task instead of the MAP task.
        n_points : int
            Number of predicted time steps, from the last observed sample to the predicted end.

        Returns
        -------
        prediction : Prediction
        """
        return self._recognise_and_predict(t, y, dims, method, task, n_points)[1]

    def _recognise_and_predict(
        self,
        t: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None,
        method: str | None,
        task: str | None | object,
        n_points: int,
    ) -> tuple[Recognition, Prediction]:
        """Recognition, then the prediction for ``task`` (a callable picks it from the result)."""
        _check_n_points(n_points)
        tt, yy, obs_dims, onset = self._prepare(t, y, dims)
        self._check_predictable(obs_dims)
        rec = self._recognise_block(tt, yy, obs_dims, onset, int(np.asarray(t).size), method)
        if callable(task):
            task = task(rec)
        task = rec.map_task if task is None else task
        if task not in self.tasks_:
            raise ValueError(f"unknown task {task!r}; tasks are {self.tasks_}")
        task = cast("str", task)  # one of tasks_
        unit = rec.component(task)
        times, mean, cov, t_end, gm, gc = self._predict_task(
            unit, tt, yy, obs_dims, rec.durations[task], n_points
        )
        t0 = float(np.asarray(t, dtype=float).ravel()[0])
        times = times + t0
        mean, cov, gm, gc = self._unshift(unit, mean, cov, gm, gc, y, obs_dims)
        return rec, Prediction(
            task, times, mean, cov, t_end + t0, rec.durations[task].onset + t0, gm, gc, rec
        )

    def predict_mixture(
        self,
        t: ArrayLike,
        y: ArrayLike,
        dims: Sequence[int] | None = None,
        method: str | None = None,
        n_points: int = 50,
    ) -> Prediction:
        """Mixture of the task predictions weighted by the task posterior.

        Each task's prediction (from its most probable component, see ``n_components``) is
        resampled on a common normalised time axis from the last
        observed sample to its own predicted end; the mixture mean and covariance are the
        moment-matched Gaussian of the mixture (law of total covariance).

        Parameters
        ----------
        t : array-like, shape (n,)
            Time stamps (s).
        y : array-like, shape (n, len(dims))
            Observed samples.
        dims : sequence of int, optional
            Observed dimensions.
        method : str, optional
            Duration estimator.
        n_points : int
            Number of predicted time steps.

        Returns
        -------
        prediction : Prediction
            ``task == "mixture"``; ``times`` and ``end_time`` are posterior-weighted.
        """
        _check_n_points(n_points)
        tt, yy, obs_dims, onset = self._prepare(t, y, dims)
        self._check_predictable(obs_dims)
        rec = self._recognise_block(tt, yy, obs_dims, onset, int(np.asarray(t).size), method)
        t0 = float(np.asarray(t, dtype=float).ravel()[0])
        parts = []  # per task: times, mean, cov, end time, goal mean, goal cov
        for k in self.tasks_:
            unit = rec.component(k)
            times, mean, cov, t_end, gm, gc = self._predict_task(
                unit, tt, yy, obs_dims, rec.durations[k], n_points
            )
            mean, cov, gm, gc = self._unshift(unit, mean, cov, gm, gc, y, obs_dims)
            parts.append((times + t0, mean, cov, t_end, gm, gc))
        w = rec.posterior
        mean, cov = mixture_moments(w, [p[1] for p in parts], [p[2] for p in parts])
        times = w @ np.stack([p[0] for p in parts])
        gm, gc = mixture_moments(w, [p[4] for p in parts], [p[5] for p in parts])
        t_end = float(w @ np.array([p[3] for p in parts])) + t0
        onset = float(w @ np.array([rec.durations[k].onset for k in self.tasks_])) + t0
        return Prediction("mixture", times, mean, cov, t_end, onset, gm, gc, rec)
