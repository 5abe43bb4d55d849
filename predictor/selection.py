"""Hyperparameter selection on the training demonstrations only (nested cross-validation).

:class:`SelectedModel` chooses among candidate :class:`~predictor.recognition.IntentionModel`
configurations by K-fold cross-validation *inside* the demonstrations it is given: each
training demonstration is predicted from models fitted on the other folds, after observing
its first samples under the protocols of interest (fractions of the demonstration and fixed
time windows). The configuration with the best score is then refitted on all the given
demonstrations. Used inside a leave-one-out loop, the held-out demonstration never influences
the choice.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .promp import NotFittedError
from .recognition import IntentionModel, Prediction, Recognition

__all__ = ["SelectedModel", "cross_validate", "inner_posteriors", "resample_span"]

# Fewest demonstrations per task for which the inner cross-validation has a held-out test
# (with ``n_folds >= 2``): some fold then keeps at least 2 of every task for training.
_MIN_INNER_DEMOS = 3


def observed_counts(
    t: NDArray[np.float64], fractions: Sequence[float], windows: Sequence[float]
) -> list[int]:
    """Observed sample counts of one demonstration for the fractions and time windows.

    Counts that leave fewer than two samples to predict are dropped; the others are at least 2.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Time stamps of the demonstration.
    fractions : sequence of float
        Observed fractions of its samples.
    windows : sequence of float
        Observed time windows (s) from its first sample.

    Returns
    -------
    list of int
    """
    n = len(t)
    ks = [int(round(p * n)) for p in fractions]
    ks += [int(np.searchsorted(t - t[0], w, side="right")) for w in windows]
    return [max(k, 2) for k in ks if k < n - 1]


def resample_span(t: np.ndarray, y: np.ndarray, n: int = 50) -> np.ndarray:
    """Resample ``y`` (len(t), d) at n points evenly spread over its own span ``t[0]..t[-1]``.

    The remainder RMSE of ``scripts/seed_eval.py`` compares a prediction and the truth each
    resampled this way, so that a timing error does not count as a path error.
    """
    if len(t) < 2 or t[-1] <= t[0]:
        return np.repeat(y[-1:], n, axis=0)
    s = (t - t[0]) / (t[-1] - t[0])
    u = np.linspace(0, 1, n)
    return np.stack([np.interp(u, s, y[:, d]) for d in range(y.shape[1])], axis=1)


def _held_out_blocks(
    candidates: Sequence[dict],
    demos: Mapping[str, Sequence[np.ndarray]],
    times: Mapping[str, Sequence[np.ndarray]],
    n_folds: int,
    fractions: Sequence[float],
    windows: Sequence[float],
    rng: np.random.Generator | None,
    counts: dict[str, int],
) -> Iterator[tuple[list[IntentionModel], int, str, np.ndarray, np.ndarray, int]]:
    """Yield the held-out tests of the inner K-fold cross-validation, fold after fold.

    Demonstrations are assigned to folds per task, round robin after a shuffle by ``rng``
    (default seeded with 0). A fold whose training set keeps fewer than two demonstrations
    of some task is skipped. Every candidate is fitted on the other folds, and each held-out
    demonstration is observed for the counts of :func:`observed_counts`; a block that lasts
    longer than a fitted candidate accepts (``IntentionModel.longest_block``) is left out.

    Yields
    ------
    models : list of IntentionModel
        The candidates fitted on the fold's training demonstrations.
    task_index, task : int, str
        The true task of the held-out demonstration (its index in ``demos``).
    t, y : ndarray
        The held-out demonstration's time stamps and samples.
    n_obs : int
        Number of its first samples observed.

    ``counts["tests"]`` and ``counts["skipped"]`` (blocks left out for their length) are
    incremented as the tests are yielded.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    tasks = list(demos)
    folds = {k: rng.permutation(len(v)) % n_folds for k, v in demos.items()}
    for f in range(n_folds):
        train = {k: [y for y, g in zip(demos[k], folds[k], strict=True) if g != f] for k in tasks}
        ttrain = {k: [t for t, g in zip(times[k], folds[k], strict=True) if g != f] for k in tasks}
        if any(len(v) < 2 for v in train.values()):
            continue
        models = [IntentionModel(**dict(c)).fit(train, ttrain) for c in candidates]
        longest = min(m.longest_block() for m in models)
        for ki, k in enumerate(tasks):
            for y, t, g in zip(demos[k], times[k], folds[k], strict=True):
                if g != f:
                    continue
                for n_obs in observed_counts(t, fractions, windows):
                    if t[n_obs - 1] - t[0] > longest:
                        counts["skipped"] += 1
                        continue
                    counts["tests"] += 1
                    yield models, ki, k, t, y, n_obs


def _no_test_error(
    demos: Mapping[str, Sequence[np.ndarray]], n_folds: int, n_skipped: int | None = None
) -> ValueError:
    """Build the error raised when the inner cross-validation produced no held-out test.

    Parameters
    ----------
    demos : mapping of str to sequence of ndarray
        The demonstrations per task given to the cross-validation.
    n_folds : int
        Its number of folds.
    n_skipped : int, optional
        Held-out blocks left out because they lasted longer than a fold's model accepts.

    Returns
    -------
    ValueError
    """
    counts = {k: len(v) for k, v in demos.items()}
    if n_folds < 2 or min(counts.values(), default=0) < _MIN_INNER_DEMOS:
        return ValueError(
            f"inner cross-validation produced no test: need at least {_MIN_INNER_DEMOS} "
            "demonstrations per task (each inner fold trains on 2 or more per task) and "
            f"n_folds >= 2, got {counts} demonstrations per task and n_folds={n_folds}"
        )
    skipped = "" if n_skipped is None else f"{n_skipped} of them "
    return ValueError(
        "inner cross-validation produced no test: expected held-out blocks that leave at least "
        "2 samples to predict (fractions, windows) and last no longer than the fold's "
        f"longest_block(), got none ({skipped}left out for their length) with {counts} "
        f"demonstrations per task and n_folds={n_folds}"
    )


def cross_validate(
    params: dict,
    demos: Mapping[str, Sequence[np.ndarray]],
    times: Mapping[str, Sequence[np.ndarray]],
    n_folds: int = 5,
    fractions: Sequence[float] = (0.3,),
    windows: Sequence[float] = (0.5,),
    rng: np.random.Generator | None = None,
    with_rmse: bool = True,
) -> tuple[float, float, float]:
    """Recognition rate, remainder RMSE and log score of a configuration by K-fold CV.

    Parameters
    ----------
    params : dict
        Keyword arguments of :class:`IntentionModel`.
    demos, times : mapping of str to sequence of ndarray
        Demonstrations (each shape (n_i, D)) and time stamps (each shape (n_i,)) per task.
    n_folds : int
        Number of folds (demonstrations are assigned to folds per task, round robin after a
        shuffle).
    fractions, windows : sequence of float
        Observed fractions and observed windows (s) at which each held-out demonstration is
        predicted.
    rng : numpy.random.Generator, optional
        Shuffles the fold assignment (default: a generator seeded with 0).
    with_rmse : bool
        Also predict the remainder and score its RMSE (NaN otherwise; recognition only is
        about twice as fast).

    Blocks that last longer than the fold's model accepts (``IntentionModel.longest_block``)
    are left out, as in :func:`inner_posteriors`.

    Returns
    -------
    recognition : float
        Fraction of correct recognitions.
    rmse : float
        Mean RMSE of the predicted remainder (units of the data), first 3 dims.
    log_score : float
        Mean log posterior probability of the true task (floored at log 1e-3): a proper
        scoring rule, much less noisy than the 0/1 recognition rate.

    Raises
    ------
    ValueError
        If no held-out test is left (e.g. fewer than 3 demonstrations of a task).
    """
    hits, errs, logp = [], [], []
    counts = {"tests": 0, "skipped": 0}
    for models, _, k, t, y, n_obs in _held_out_blocks(
        [params], demos, times, n_folds, fractions, windows, rng, counts
    ):
        model = models[0]
        if with_rmse:
            pred = model.predict(t[:n_obs], y[:n_obs])
            rec = pred.recognition
            truth = resample_span(t[n_obs - 1 :], y[n_obs - 1 :, :3])
            guess = resample_span(pred.times, pred.mean[:, :3])
            errs.append(np.sqrt(np.mean(np.sum((guess - truth) ** 2, axis=1))))
        else:
            rec = model.recognise(t[:n_obs], y[:n_obs])
        hits.append(rec.map_task == k)
        logp.append(np.log(max(rec.posterior[rec.tasks.index(k)], 1e-3)))
    if not hits:
        raise _no_test_error(demos, n_folds, counts["skipped"])
    rmse = float(np.mean(errs)) if errs else float("nan")
    return float(np.mean(hits)), rmse, float(np.mean(logp))


def inner_posteriors(
    candidates: Sequence[dict],
    demos: Mapping[str, Sequence[np.ndarray]],
    times: Mapping[str, Sequence[np.ndarray]],
    n_folds: int = 5,
    fractions: Sequence[float] = (0.3,),
    windows: Sequence[float] = (0.5,),
    rng: np.random.Generator | None = None,
    log_evidence: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Task posteriors of several configurations on held-out training demonstrations.

    Parameters
    ----------
    candidates : sequence of dict
        Keyword arguments of :class:`IntentionModel`.
    demos, times : mapping of str to sequence of ndarray
        Demonstrations (each shape (n_i, D)) and time stamps per task.
    n_folds : int
        Folds (per task, round robin after a shuffle).
    fractions, windows : sequence of float
        Observed fractions and windows (s) at which each held-out demonstration is recognised.
    rng : numpy.random.Generator, optional
        Fold assignment (default seeded with 0).
    log_evidence : bool
        Return the task log evidences instead of the posteriors.

    Blocks that last longer than a candidate accepts (``IntentionModel.longest_block``) are
    left out.

    Returns
    -------
    posteriors : ndarray, shape (n_tests, n_candidates, K)
        Task posteriors (or log evidences) of each candidate for each held-out test; empty
        (``n_tests == 0``) when the cross-validation produced no test.
    truth : ndarray, shape (n_tests,)
        Index of the true task of each test.
    """
    posts, truth = [], []
    counts = {"tests": 0, "skipped": 0}
    for models, ki, _, t, y, n_obs in _held_out_blocks(
        candidates, demos, times, n_folds, fractions, windows, rng, counts
    ):
        recs = [m.recognise(t[:n_obs], y[:n_obs]) for m in models]
        posts.append([r.log_evidence if log_evidence else r.posterior for r in recs])
        truth.append(ki)
    return np.asarray(posts), np.asarray(truth, dtype=int)


class SelectedModel:
    """An IntentionModel whose configuration is chosen by cross-validation on its training set.

    Parameters
    ----------
    candidates : sequence of dict
        Candidate keyword arguments of :class:`IntentionModel`.
    n_folds : int
        Folds of the inner cross-validation.
    fractions, windows : sequence of float
        Protocols scored by the inner cross-validation.
    rmse_weight : float
        Score = mean log posterior of the true task - rmse_weight * RMSE (RMSE in the
        data's units). With 0 (default) only recognition is run in the inner folds.

    Attributes
    ----------
    scores_ : list of tuple
        (recognition, rmse, log score, score) of each candidate.
    best_params_ : dict
    model_ : IntentionModel
        The chosen configuration refitted on all the demonstrations.
    """

    def __init__(
        self,
        candidates: Sequence[dict],
        n_folds: int = 5,
        fractions: Sequence[float] = (0.3,),
        windows: Sequence[float] = (0.5,),
        rmse_weight: float = 0.0,
    ) -> None:
        self.candidates = candidates
        self.n_folds = n_folds
        self.fractions = fractions
        self.windows = windows
        self.rmse_weight = rmse_weight

    def fit(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]],
    ) -> SelectedModel:
        """Score every candidate by inner cross-validation, then refit the best one.

        Parameters
        ----------
        demos : mapping of str to sequence of array-like, each shape (n_i, D)
            Demonstrations per task.
        times : mapping of str to sequence of array-like, each shape (n_i,)
            Time stamps per demonstration.

        Returns
        -------
        self : SelectedModel

        Raises
        ------
        ValueError
            If the inner cross-validation produces no held-out test (e.g. fewer than 3
            demonstrations of a task).
        """
        if len(self.candidates) == 0:
            raise ValueError("candidates must hold at least one configuration, got none")
        demo_arrays = {k: [np.asarray(y, float) for y in v] for k, v in demos.items()}
        time_arrays = {k: [np.asarray(t, float) for t in v] for k, v in times.items()}
        scores = []
        for params in self.candidates:
            rec, rmse, logp = cross_validate(
                dict(params), demo_arrays, time_arrays, self.n_folds, self.fractions, self.windows,
                with_rmse=self.rmse_weight > 0,
            )  # fmt: skip
            score = logp - (self.rmse_weight * rmse if self.rmse_weight > 0 else 0.0)
            scores.append((rec, rmse, logp, score))
        best = int(np.argmax([s[3] for s in scores]))
        model = IntentionModel(**self.candidates[best]).fit(demo_arrays, time_arrays)
        # assigned together once the refit succeeded (a failed fit changes nothing)
        self.scores_, self.best_params_, self.model_ = scores, dict(self.candidates[best]), model
        return self

    def _check(self) -> IntentionModel:
        if not hasattr(self, "model_"):
            raise NotFittedError("this SelectedModel is not fitted yet; call fit first")
        return self.model_

    def recognise(self, t: ArrayLike, y: ArrayLike, **kwargs: Any) -> Recognition:
        """Delegate to :meth:`IntentionModel.recognise` of the chosen model."""
        return self._check().recognise(t, y, **kwargs)

    def predict(self, t: ArrayLike, y: ArrayLike, **kwargs: Any) -> Prediction:
        """Delegate to :meth:`IntentionModel.predict` of the chosen model."""
        return self._check().predict(t, y, **kwargs)
