"""Logarithmic opinion pool of several intention models (e.g. two phase models).

The onset-aligned phase model and the phase from the recording start fail on different
movements: the first on slow starters whose drift before the 5 mm onset already shows the
direction, the second on people whose waits vary. :class:`PooledModel` combines their task
posteriors with a weighted geometric mean (logarithmic opinion pool)

    p(task | y) ∝ prod_m p_m(task | y) ** w_m,   sum_m w_m = 1,

which is the distribution that minimises the weighted sum of KL divergences to the members'
posteriors. With equal weights it needs no tuning. The prediction for the chosen task mixes
the members' predictions with weights ``w_m p_m(task | y)`` (moment-matched).

References
----------
.. [1] C. Genest, J. V. Zidek, "Combining probability distributions: a critique and an
   annotated bibliography", Statistical Science 1(1), 1986.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._linalg import mixture_moments
from .promp import NotFittedError
from .recognition import IntentionModel, Prediction, Recognition

__all__ = ["PooledModel"]


def _resample(times: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, len(times))
    u = np.linspace(0.0, 1.0, n)
    flat = values.reshape(len(times), -1)
    out = np.stack([np.interp(u, s, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    return out.reshape((n,) + values.shape[1:])


class PooledModel:
    """Logarithmic opinion pool of :class:`IntentionModel` configurations.

    Parameters
    ----------
    members : sequence of dict
        Keyword arguments of each member :class:`IntentionModel`.
    weights : sequence of float, "cv", or None
        Pool weights (normalised to sum to one); None gives equal weights. ``"cv"`` chooses
        them on the training demonstrations only: the members' task posteriors on held-out
        folds (:func:`predictor.selection.inner_posteriors`) score every weight vector of a
        grid by the mean log pooled posterior of the true task (``fit`` raises a ValueError
        when the folds leave no held-out test, e.g. with 2 demonstrations per task).
    n_folds : int
        Inner folds for ``weights="cv"``.
    weight_grid : sequence of float
        Candidate weights of the first member for ``weights="cv"`` with two members (the
        second gets 1 - w); with more members, the grid's values on each member, normalised.

    Attributes
    ----------
    models_ : list of IntentionModel
    tasks_ : tuple of str
    pool_weights_ : ndarray, shape (n_members,)
        The normalised pool weights.
    cv_score_ : float
        With ``weights="cv"`` only: the mean held-out log pooled posterior of the true task
        that the chosen weights reach (set once every member is fitted).
    """

    def __init__(
        self,
        members: Sequence[dict],
        weights: Sequence[float] | str | None = None,
        n_folds: int = 5,
        weight_grid: Sequence[float] = (0.0, 0.25, 0.5, 0.75, 1.0),
    ) -> None:
        self.members = members
        self.weights = weights
        self.n_folds = n_folds
        self.weight_grid = weight_grid

    def fit(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]] | None = None,
        dt: float | None = None,
    ) -> PooledModel:
        """Fit every member on the same demonstrations.

        Parameters
        ----------
        demos : mapping of str to sequence of array-like, each shape (n_i, D)
        times : mapping of str to sequence of array-like, each shape (n_i,), optional
        dt : float, optional

        Returns
        -------
        self : PooledModel
        """
        if len(self.members) == 0:
            raise ValueError("members must hold at least one configuration, got none")
        if isinstance(self.weights, str):
            if self.weights != "cv":
                raise ValueError(f"weights must be a sequence, None or 'cv', got {self.weights!r}")
            w, cv_score = self._cv_weights(demos, times, dt)
        elif self.weights is None:
            w, cv_score = np.ones(len(self.members)), None
        else:
            w, cv_score = np.asarray(self.weights, float), None
        if w.shape != (len(self.members),) or np.any(w < 0) or not w.sum() > 0:
            raise ValueError(
                f"weights must be {len(self.members)} non-negative numbers, got {self.weights!r}"
            )
        models = [IntentionModel(**dict(p)).fit(demos, times, dt) for p in self.members]
        # assigned together once every member is fitted (a failed fit changes nothing)
        self.pool_weights_, self.models_, self.tasks_ = w / w.sum(), models, models[0].tasks_
        if cv_score is None:
            self.__dict__.pop("cv_score_", None)  # no score left over from an earlier fit
        else:
            self.cv_score_ = cv_score
        return self

    def _cv_weights(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]] | None,
        dt: float | None,
    ) -> tuple[np.ndarray, float]:
        from itertools import product

        from .promp import check_trajectories
        from .selection import _no_test_error, inner_posteriors

        ys = {
            k: check_trajectories(v, None if times is None else times[k], dt)[0]
            for k, v in demos.items()
        }
        ts = {
            k: check_trajectories(v, None if times is None else times[k], dt)[1]
            for k, v in demos.items()
        }
        posts, truth = inner_posteriors(self.members, ys, ts, self.n_folds)
        if truth.size == 0:
            # no held-out test to score the weights on (e.g. 2 demonstrations per task)
            raise _no_test_error(ys, self.n_folds)
        if len(self.members) == 2:
            cands = [np.array([g, 1.0 - g]) for g in self.weight_grid]
        else:
            cands = [np.array(c) for c in product(self.weight_grid, repeat=len(self.members))]
            cands = [c / c.sum() for c in cands if c.sum() > 0]
        logp = np.log(np.maximum(posts, 1e-300))  # (n, M, K)
        best, best_score = cands[0], -np.inf
        for c in cands:
            pooled = np.einsum("m,nmk->nk", c, logp)
            pooled -= pooled.max(axis=1, keepdims=True)
            lp = pooled - np.log(np.exp(pooled).sum(axis=1, keepdims=True))
            score = float(np.mean(np.maximum(lp[np.arange(len(truth)), truth], np.log(1e-3))))
            if score > best_score:
                best, best_score = c, score
        return best, best_score

    def _check(self) -> None:
        if not hasattr(self, "models_"):
            raise NotFittedError("this PooledModel is not fitted yet; call fit first")

    def _pool(self, recs: list[Recognition]) -> Recognition:
        logp = sum(
            w * np.log(np.maximum(r.posterior, 1e-300))
            for w, r in zip(self.pool_weights_, recs, strict=True)
        )
        post = np.exp(logp - logp.max())
        post /= post.sum()
        return Recognition(
            self.tasks_, post, logp, recs[int(np.argmax(self.pool_weights_))].durations
        )

    def recognise(self, t: ArrayLike, y: ArrayLike, **kwargs: Any) -> Recognition:
        """Pooled task posterior (see the module docstring).

        Parameters
        ----------
        t : array-like, shape (n,)
        y : array-like, shape (n, D)
        **kwargs
            Passed to :meth:`IntentionModel.recognise`.

        Returns
        -------
        recognition : Recognition
            ``log_evidence`` holds the pooled (unnormalised) log posterior.
        """
        self._check()
        return self._pool([m.recognise(t, y, **kwargs) for m in self.models_])

    def predict(
        self, t: ArrayLike, y: ArrayLike, task: str | None = None, n_points: int = 50, **kwargs: Any
    ) -> Prediction:
        """Pooled recognition and the members' predictions for the chosen task, mixed.

        Parameters
        ----------
        t : array-like, shape (n,)
        y : array-like, shape (n, D)
        task : str, optional
            Force the task (default: the pooled MAP task).
        n_points : int
        **kwargs
            ``dims`` and ``method``, passed to the members.

        Returns
        -------
        prediction : Prediction
        """
        self._check()
        dims, method = kwargs.get("dims"), kwargs.get("method")
        # one recognition per member; a member's prediction is redone only when its own
        # MAP task differs from the pooled one
        both = [m._recognise_and_predict(t, y, dims, method, task, n_points) for m in self.models_]
        recs = [b[0] for b in both]
        rec = self._pool(recs)
        task = rec.map_task if task is None else task
        k = self.tasks_.index(task)
        preds = [
            p if p.task == task else m._recognise_and_predict(t, y, dims, method, task, n_points)[1]
            for m, (_, p) in zip(self.models_, both, strict=True)
        ]
        a = self.pool_weights_ * np.array([r.posterior[k] for r in recs])
        a = a / a.sum() if a.sum() > 0 else self.pool_weights_
        mean, cov = mixture_moments(
            a,
            [_resample(p.times, p.mean, n_points) for p in preds],
            [_resample(p.times, p.cov, n_points) for p in preds],
        )
        end = float(a @ np.array([p.end_time for p in preds]))
        times = np.linspace(preds[0].times[0], max(end, preds[0].times[0]), n_points)
        gm, gc = mixture_moments(a, [p.goal_mean for p in preds], [p.goal_cov for p in preds])
        onset = float(a @ np.array([p.onset for p in preds]))
        return Prediction(task, times, mean, cov, end, onset, gm, gc, rec)

    def predict_mixture(
        self, t: ArrayLike, y: ArrayLike, n_points: int = 50, **kwargs: Any
    ) -> Prediction:
        """Mixture over tasks of the pooled predictions, weighted by the pooled posterior.

        The moment-matched Gaussian of the mixture, as ``IntentionModel.predict_mixture``:
        each task's :meth:`predict` is taken on its own normalised remaining time axis, and
        its mean is the posterior mean of the continuation, which minimises the expected
        squared error when the task is uncertain.

        Parameters
        ----------
        t : array-like, shape (n,)
        y : array-like, shape (n, D)
        n_points : int
        **kwargs
            ``dims`` and ``method``, passed to the members.

        Returns
        -------
        prediction : Prediction
            ``task == "mixture"``; ``times`` and ``end_time`` are posterior-weighted.
        """
        self._check()
        preds = [self.predict(t, y, task=k, n_points=n_points, **kwargs) for k in self.tasks_]
        rec = preds[0].recognition
        w = rec.posterior
        mean, cov = mixture_moments(w, [p.mean for p in preds], [p.cov for p in preds])
        times = w @ np.stack([p.times for p in preds])
        gm, gc = mixture_moments(w, [p.goal_mean for p in preds], [p.goal_cov for p in preds])
        end = float(w @ np.array([p.end_time for p in preds]))
        onset = float(w @ np.array([p.onset for p in preds]))
        return Prediction("mixture", times, mean, cov, end, onset, gm, gc, rec)
