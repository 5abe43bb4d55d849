"""Hyperparameters chosen on data that is never a test demonstration.

The number of basis functions, the observation noise and the onset threshold of an
:class:`~predictor.recognition.IntentionModel` are chosen here by the cross-validated
predictive log-likelihood of the observed block (the quantity that recognition compares
between tasks) on a separate set of demonstrations, e.g. the single-class ``traj1`` folder of
the seed data. The recognition test sets (heights, FLT) are not looked at.

For a configuration and a held-out demonstration with its first samples ``y_o`` (a fraction of
its samples or a time window), the score is ``log p(y_o | training demonstrations)``, the
duration marginalised exactly as in recognition. The configuration with the highest mean
score over folds and blocks wins.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .recognition import IntentionModel

__all__ = ["TuningResult", "tune_multi_task", "tune_single_task"]


@dataclass(frozen=True)
class TuningResult:
    """Outcome of :func:`tune_single_task`.

    Attributes
    ----------
    best_params : dict
        The winning configuration (``base`` updated with the chosen grid values).
    scores : list of (dict, float)
        Every grid point with its mean held-out log-likelihood per observed sample.
    """

    best_params: dict
    scores: list


def _n_observed(t: np.ndarray, protocol: str, value: float) -> int | None:
    n = t.size
    if protocol == "fraction":
        k = int(round(value * n))
    else:
        k = int(np.searchsorted(t - t[0], value, side="right"))
    if k >= n - 1:
        return None
    return max(k, 2)


def tune_single_task(
    demos: Sequence[ArrayLike],
    times: Sequence[ArrayLike],
    base: Mapping,
    grid: Mapping[str, Sequence],
    fractions: Sequence[float] = (0.3,),
    windows: Sequence[float] = (0.5,),
    n_folds: int = 5,
) -> TuningResult:
    """Choose hyperparameters by cross-validated predictive likelihood on one task.

    Parameters
    ----------
    demos : sequence of array-like, each shape (n_i, D)
        Demonstrations of one task (not the test demonstrations of the evaluation).
    times : sequence of array-like, each shape (n_i,)
        Their time stamps (s).
    base : mapping
        Fixed :class:`IntentionModel` parameters.
    grid : mapping of str to sequence
        Values to try for each tuned parameter (full Cartesian product).
    fractions, windows : sequence of float
        Observed blocks scored: fractions of the held-out demonstration and time windows (s).
        A block that leaves fewer than two samples to predict, or lasts longer than the fold's
        model accepts (``IntentionModel.longest_block``), is left out.
    n_folds : int
        Cross-validation folds (contiguous, in the given order).

    Returns
    -------
    result : TuningResult
    """
    n = len(demos)
    if n < 2 * n_folds:
        raise ValueError(f"need at least {2 * n_folds} demonstrations for {n_folds} folds, got {n}")
    if not grid:
        raise ValueError("grid must name at least one parameter to tune")
    folds = np.array_split(np.arange(n), n_folds)
    keys = list(grid)
    scores = []
    for values in itertools.product(*(grid[k] for k in keys)):
        params = {**base, **dict(zip(keys, values, strict=True))}
        total, count, too_long = 0.0, 0, 0
        for test in folds:
            train = [i for i in range(n) if i not in set(test)]
            model = IntentionModel(**params).fit(
                {"task": [demos[i] for i in train]}, {"task": [times[i] for i in train]}
            )
            longest = model.longest_block()
            for i in test:
                t = np.asarray(times[i], dtype=float)
                y = np.asarray(demos[i], dtype=float)
                blocks = [("fraction", f) for f in fractions] + [("window", w) for w in windows]
                for proto, value in blocks:
                    k = _n_observed(t, proto, value)
                    if k is None:
                        continue
                    if t[k - 1] - t[0] > longest:  # as selection.cross_validate does
                        too_long += 1
                        continue
                    ev = model.recognise(t[:k], y[:k]).log_evidence[0]
                    total += float(ev) / k
                    count += 1
        if count == 0:
            raise ValueError(
                "no held-out block to score: expected blocks that leave at least two samples "
                "of the demonstration to predict and last no longer than the fold model's "
                f"longest_block(), got none ({too_long} left out for their length) with "
                f"params {params}"
            )
        scores.append((params, total / count))
    best = max(scores, key=lambda s: s[1])[0]
    return TuningResult(dict(best), scores)


def tune_multi_task(
    demos: Mapping[str, Sequence[ArrayLike]],
    times: Mapping[str, Sequence[ArrayLike]],
    base: Mapping,
    grid: Mapping[str, Sequence],
    fractions: Sequence[float] = (0.3,),
    windows: Sequence[float] = (0.5,),
    n_folds: int = 5,
) -> TuningResult:
    """Choose hyperparameters by the cross-validated recognition log score on K tasks.

    Meant for demonstrations that are not the evaluation's (e.g. simulated demonstrations of
    the same targets from the env): the score is the mean log posterior of the true task
    (:func:`predictor.selection.cross_validate`), a proper scoring rule that penalises an
    over-confident likelihood.

    Parameters
    ----------
    demos : mapping of str to sequence of array-like, each shape (n_i, D)
        Demonstrations per task.
    times : mapping of str to sequence of array-like, each shape (n_i,)
        Their time stamps (s).
    base : mapping
        Fixed :class:`IntentionModel` parameters.
    grid : mapping of str to sequence
        Values to try for each tuned parameter (full Cartesian product).
    fractions, windows : sequence of float
        Observed blocks scored.
    n_folds : int
        Cross-validation folds.

    Returns
    -------
    result : TuningResult
        ``scores`` hold the mean log score of every grid point.
    """
    from .selection import cross_validate

    if not grid:
        raise ValueError("grid must name at least one parameter to tune")
    # cross_validate slices and subtracts the samples: array-likes such as lists become arrays
    demo_arrays = {k: [np.asarray(y) for y in v] for k, v in demos.items()}
    time_arrays = {k: [np.asarray(t) for t in v] for k, v in times.items()}
    keys = list(grid)
    scores = []
    for values in itertools.product(*(grid[k] for k in keys)):
        params = {**base, **dict(zip(keys, values, strict=True))}
        _, _, log_score = cross_validate(
            params, demo_arrays, time_arrays, n_folds, fractions, windows, with_rmse=False
        )
        scores.append((params, log_score))
    best = max(scores, key=lambda s: s[1])[0]
    return TuningResult(dict(best), scores)
