"""Read, write and summarise demonstrations in the 2017 ``record<k>.txt`` 13-column layout.

Columns (1-based): 1 time (s); 2-4 hand position in the haptic device frame,
``(-(x + 0.3), -(y + 0.1), z - 0.1)``; 5-7 force (N); 8-10 moment (N m); 11-13 hand (palm frame)
position in the iCub root frame (m).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from predictor.io import Recording, load_recordings, save_record

#: Distance (m) the hand must leave its start point by to end the initial dwell.
DWELL_THRESHOLD = 0.005


def write_record(
    path: str | Path,
    time: NDArray[np.float64],
    hand: NDArray[np.float64],
    wrench: NDArray[np.float64],
) -> Path:
    """Write a demonstration in the 2017 13-column layout (see :func:`predictor.io.save_record`).

    Parameters
    ----------
    path : str or pathlib.Path
        Output file.
    time : numpy.ndarray, shape (n_samples,)
        Time since the start (s).
    hand : numpy.ndarray, shape (n_samples, 3)
        Palm position in the iCub root frame (m).
    wrench : numpy.ndarray, shape (n_samples, 6)
        Force (N) and moment (N m) at the hand.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        If the shapes disagree.
    """
    time = np.asarray(time, dtype=float)
    recording = Recording(
        time=time,
        position=np.asarray(hand, dtype=float),
        wrench=np.asarray(wrench, dtype=float),
        wrench_valid=np.ones(time.shape[0], dtype=bool),
    )
    return save_record(path, recording)


def trajectory_stats(hand: NDArray[np.float64], dt: float = 0.01) -> dict[str, float]:
    """Summarise one hand trajectory.

    Parameters
    ----------
    hand : numpy.ndarray, shape (n_samples, 3)
        Hand positions (m), sampled every ``dt``.
    dt : float
        Sampling period (s).

    Returns
    -------
    dict
        ``duration_s`` (number of samples times ``dt``), ``path_length_m``, ``dwell_s`` (time
        until the hand is ``DWELL_THRESHOLD`` away from its start), ``straightness`` (path length
        over start-end distance).
    """
    steps = np.linalg.norm(np.diff(hand, axis=0), axis=1)
    path = float(steps.sum())
    dist = np.linalg.norm(hand - hand[0], axis=1)
    moved = np.nonzero(dist > DWELL_THRESHOLD)[0]
    dwell = float(moved[0] * dt) if moved.size else float(len(hand) * dt)
    chord = float(np.linalg.norm(hand[-1] - hand[0]))
    return {
        "duration_s": len(hand) * dt,
        "path_length_m": path,
        "dwell_s": dwell,
        "straightness": path / chord if chord > 1e-9 else float("nan"),
    }


def summarise(trajectories: Iterable[NDArray[np.float64]], dt: float = 0.01) -> dict[str, float]:
    """Summarise a set of trajectories of one class.

    Parameters
    ----------
    trajectories : iterable of numpy.ndarray, each shape (n_samples, 3)
        Hand trajectories.
    dt : float
        Sampling period (s).

    Returns
    -------
    dict
        Ranges (min, median, max) of duration, path length and dwell, the mean end point and the
        per-axis end-point standard deviation (m).
    """
    trajs = list(trajectories)
    stats = [trajectory_stats(t, dt) for t in trajs]
    ends = np.array([t[-1] for t in trajs])
    out: dict[str, float] = {"n": float(len(trajs))}
    for key in ("duration_s", "path_length_m", "dwell_s", "straightness"):
        vals = np.array([s[key] for s in stats])
        out[f"{key}_min"] = float(np.min(vals))
        out[f"{key}_median"] = float(np.median(vals))
        out[f"{key}_max"] = float(np.max(vals))
    out["end_std_m"] = float(np.mean(ends.std(axis=0)))
    for i, ax in enumerate("xyz"):
        out[f"end_mean_{ax}"] = float(ends[:, i].mean())
    return out


def load_class(folder: str | Path) -> list[NDArray[np.float64]]:
    """Read the hand trajectories of every recording below a folder (any depth).

    Parameters
    ----------
    folder : str or pathlib.Path
        For example ``seed-data/heights/top``.

    Returns
    -------
    list of numpy.ndarray, each shape (n_samples, 3)
        Hand positions in the root frame, in the order of :func:`predictor.io.find_recordings`.
    """
    return [rec.position for rec in load_recordings(folder)]
