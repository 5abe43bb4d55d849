"""Online intention prediction, one sample at a time.

:class:`IntentionPredictor` keeps, for every candidate duration of the model's grid, the
sufficient statistics ``sum phi phi^T``, ``sum phi y^T`` and ``sum y^2`` of the samples seen so
far. Each new sample adds one rank-one term per candidate (no recomputation from scratch);
recognition and the duration posterior are then evaluated from the statistics in weight space.
Before the onset every sample sits at phase 0 for every candidate, so detecting the onset
later never invalidates the accumulated statistics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .calibration import _check_temperature, tempered_posterior
from .duration import check_method
from .recognition import BlockStats, IntentionModel, Prediction, Recognition

__all__ = ["IntentionPredictor", "OnlineState", "UNDECIDED"]

#: Decision reported while no task posterior has passed the threshold.
UNDECIDED = "undecided"


@dataclass(frozen=True)
class OnlineState:
    """Recognition after the latest sample.

    Attributes
    ----------
    n_samples : int
        Samples seen.
    recognition : Recognition
        Task posterior and duration estimates.
    decision : str
        The committed task, or ``"undecided"``.
    confidence : float
        Probability of the MAP task after the predictor's temperature (what the commit rule
        compares with the threshold; ``recognition.confidence`` with temperature 1).
    """

    n_samples: int
    recognition: Recognition
    decision: str
    confidence: float


class IntentionPredictor:
    """Continuous recognition and prediction from a stream of samples.

    Parameters
    ----------
    model : IntentionModel
        A fitted model (``max_dwell`` and ``onset_offsets`` must be None). The stream may
        last as long as the model's :meth:`~predictor.recognition.IntentionModel.longest_block`;
        a later sample is refused, as the batch methods refuse a longer block.
    threshold : float
        The predictor commits to a task once its posterior probability reaches this value;
        until then it reports ``"undecided"``. Once committed it keeps the decision unless
        ``sticky=False``. The rule is only as safe as the model's posterior is calibrated:
        a white-noise likelihood at 100 Hz is over-confident, and a correlated noise
        (``IntentionModel(noise_time_constant=...)``) or a larger noise makes it wait longer
        and err less (measured in docs/predictor.md, "The commit rule").
    dims : sequence of int, optional
        Dimensions present in each sample (default all).
    method : str, optional
        Duration estimator (default the model's).
    sticky : bool
        Keep a committed decision for the rest of the movement.
    temperature : float
        Factor beta on the task log evidences before the commit rule compares the MAP task's
        probability with ``threshold`` (:func:`predictor.calibration.tempered_posterior`);
        :func:`predictor.calibration.fit_temperature` fits it on the training
        demonstrations. It does not change the recognised task or the model's posterior.

    Examples
    --------
    >>> predictor = IntentionPredictor(model, threshold=0.95)  # doctest: +SKIP
    >>> for t, y in stream:  # doctest: +SKIP
    ...     state = predictor.update(t, y)
    """

    # set by add (the previous sample's relative time, basis row and sample; the latest sample)
    _prev_t: float
    _prev_phi: NDArray[np.float64]
    _prev_y: NDArray[np.float64]
    _y_last: NDArray[np.float64]

    def __init__(
        self,
        model: IntentionModel,
        threshold: float = 0.9,
        dims: Sequence[int] | None = None,
        method: str | None = None,
        sticky: bool = True,
        temperature: float = 1.0,
    ) -> None:
        if not isinstance(model, IntentionModel):
            raise TypeError(f"model must be a fitted IntentionModel, got {type(model).__name__}")
        model._check_fitted()
        if model.max_dwell is not None:
            raise ValueError("online prediction needs a model with max_dwell=None")
        if model.onset_offsets:
            # the offsets change the phases of samples already added (see
            # IntentionModel._recognise_block); the statistics here hold one onset
            raise ValueError(
                "online prediction needs a model with onset_offsets=None, "
                f"got {model.onset_offsets!r}"
            )
        if not 0.0 < threshold <= 1.0:
            raise ValueError(f"threshold must be in (0, 1], got {threshold!r}")
        self.model = model
        self.threshold = float(threshold)
        self.dims = list(range(model.n_dims_)) if dims is None else [int(d) for d in dims]
        if any(d < 0 or d >= model.n_dims_ for d in self.dims) or len(set(self.dims)) != len(
            self.dims
        ):
            raise ValueError(
                f"dims must be distinct indices in [0, {model.n_dims_}), got {self.dims}"
            )
        self.method = None if method is None else check_method(method)
        if not isinstance(sticky, bool | np.bool_):
            raise ValueError(f"sticky must be a bool, got {type(sticky).__name__} {sticky!r}")
        self.sticky = bool(sticky)
        self.temperature = _check_temperature(temperature)
        od = model._onset_dims(model.n_dims_)
        self._onset_cols = [self.dims.index(d) for d in od if d in self.dims]
        if model.onset_threshold is not None and not self._onset_cols:
            raise ValueError(
                f"onset detection needs the onset dims {od} among the observed dims {self.dims}"
            )
        self._longest = model.longest_block()
        self._basis = model.promps_[model.components_[0]].basis
        self.reset()

    def reset(self) -> None:
        """Forget the current movement."""
        j, m, d = self.model.grid_.size, self._basis.n_basis, len(self.dims)
        self._gram = np.zeros((j, m, m))
        self._cross = np.zeros((j, m, d))
        self._sumsq = np.zeros(d)
        self._n = 0
        self._t0: float | None = None
        self._y0: NDArray[np.float64] | None = None
        self._t_last = -np.inf
        self._onset: float | None = None if self.model.onset_threshold is not None else 0.0
        self._times: list[float] = []
        self._samples: list[NDArray[np.float64]] = []
        self._decision = UNDECIDED
        self._log_jac = 0.0

    def add(self, t: float, y: ArrayLike) -> None:
        """Add one sample to the sufficient statistics (no recognition).

        Parameters
        ----------
        t : float
            Time stamp (s), strictly after the previous one.
        y : array-like, shape (len(dims),)
            The sample.
        """
        y = np.asarray(y, dtype=float).ravel()
        if y.shape != (len(self.dims),):
            raise ValueError(f"a sample must have {len(self.dims)} values, got {y.shape[0]}")
        if not (np.all(np.isfinite(y)) and np.isfinite(t)):
            raise ValueError(f"samples and time stamps must be finite, got t={t}, y={y}")
        if self._t0 is None:
            self._t0, self._y0 = float(t), y.copy()
        elif t <= self._t_last:
            raise ValueError(f"time stamps must increase: got {t} after {self._t_last}")
        elif not self.accepts(t):
            raise ValueError(
                f"the observed block would last {t - self._t0:.3g} s, longer than any training "
                f"demonstration can explain (longest {self._longest:.3g} s)"
            )
        self._t_last = float(t)
        tr = float(t) - self._t0
        assert self._y0 is not None  # set with _t0 by the first sample
        self._times.append(float(t))
        self._samples.append(y.copy())
        if self._onset is None and self._onset_cols:
            dist = np.linalg.norm(y[self._onset_cols] - self._y0[self._onset_cols])
            # _onset starts as None only for a model with an onset threshold (reset)
            if dist > cast("float", self.model.onset_threshold):
                self._onset = tr
        yr = y.copy()
        if self.model.relative_to_start:
            yr[self._onset_cols] -= self._y0[self._onset_cols]
        on = tr if self._onset is None else self._onset
        phi = self._basis(np.minimum(max(tr - on, 0.0) / self.model.grid_, 1.0))  # (J, M)
        phi_w, y_w = phi, yr
        tau = self.model.noise_time_constant
        if tau is not None and self._n > 0:
            # Ornstein-Uhlenbeck noise: whiten against the previous row (see IntentionModel)
            rho = np.exp(-(tr - self._prev_t) / tau)
            scale = 1.0 / np.sqrt(1.0 - rho * rho)
            phi_w = (phi - rho * self._prev_phi) * scale
            y_w = (yr - rho * self._prev_y) * scale
            self._log_jac += yr.size * np.log(scale)
        self._prev_t, self._prev_phi, self._prev_y = tr, phi, yr
        # rank-one updates of the sufficient statistics for every candidate duration
        self._gram += phi_w[:, :, None] * phi_w[:, None, :]
        self._cross += phi_w[:, :, None] * y_w[None, None, :]
        self._sumsq += y_w * y_w
        self._n += 1
        self._y_last = yr

    def accepts(self, t: float) -> bool:
        """Whether a sample at time ``t`` keeps the stream within the model's longest block.

        Parameters
        ----------
        t : float
            Time stamp (s) of the next sample.

        Returns
        -------
        bool
        """
        return self._t0 is None or float(t) - self._t0 <= self._longest

    def stats(self) -> BlockStats:
        """Return the current sufficient statistics.

        The arrays are the predictor's own buffers (no copy, for speed): they change when a
        sample is added, so use the returned object before the next :meth:`add`.
        """
        if self._n == 0:
            raise ValueError("no sample has been added yet")
        assert self._t0 is not None  # set by the first add
        return BlockStats(
            self._t_last - self._t0,
            self._onset,
            self._gram,
            self._cross,
            self._sumsq,
            self._n,
            self._first_rel(),
            self._y_last,
            self._n,
            self._log_jac,
        )

    def _first_rel(self) -> NDArray[np.float64]:
        y = self._samples[0].copy()
        if self.model.relative_to_start:
            y[self._onset_cols] = 0.0
        return y

    def update(self, t: float, y: ArrayLike) -> OnlineState:
        """Add one sample and return the current recognition and decision.

        Parameters
        ----------
        t : float
            Time stamp (s).
        y : array-like, shape (len(dims),)
            The sample.

        Returns
        -------
        state : OnlineState
        """
        self.add(t, y)
        return self.recognise()

    def recognise(self) -> OnlineState:
        """Recognise from the samples added so far and update the decision (no new sample).

        Returns
        -------
        state : OnlineState
        """
        if self._n == 0:
            raise ValueError("no sample has been added yet")
        rec = self.model.recognise_from_stats(self.stats(), self.dims, self.method)
        conf = rec.confidence
        if self.temperature != 1.0:
            conf = float(np.max(tempered_posterior(rec.log_evidence, self.temperature)))
        if self._decision == UNDECIDED or not self.sticky:
            self._decision = rec.map_task if conf >= self.threshold else UNDECIDED
        return OnlineState(self._n, rec, self._decision, conf)

    @property
    def decision(self) -> str:
        """The committed task or ``"undecided"``."""
        return self._decision

    def predict(self, n_points: int = 50, task: str | None = None) -> Prediction:
        """Predict the rest of the movement from the samples seen so far.

        Parameters
        ----------
        n_points : int
            Number of predicted time steps.
        task : str, optional
            Force the task (default: the committed task if any, else the MAP task).

        Returns
        -------
        prediction : Prediction
        """
        if self._n == 0:
            raise ValueError("no sample has been added yet")
        if task is None and self._decision != UNDECIDED:
            task = self._decision
        return self.model.predict(
            np.asarray(self._times),
            np.asarray(self._samples),
            dims=self.dims,
            method=self.method,
            task=task,
            n_points=n_points,
        )
