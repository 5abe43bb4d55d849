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

#: Distance (m) the hand must leave its start point by to end the initial dwell.
DWELL_THRESHOLD = 0.005


def read_record(path: str | Path) -> NDArray[np.float64]:
    """Read one ``record<k>.txt`` file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    numpy.ndarray, shape (n_samples, 13)
        The raw columns.

    Raises
    ------
    ValueError
        If the file does not have 13 columns.
    """
    data = np.loadtxt(path, ndmin=2)
    if data.shape[1] != 13:
        raise ValueError(f"{path}: expected 13 columns, got {data.shape[1]}")
    return data


def write_record(
    path: str | Path,
    time: NDArray[np.float64],
    hand: NDArray[np.float64],
    wrench: NDArray[np.float64],
) -> None:
    """Write a demonstration in the 2017 13-column layout.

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

    Raises
    ------
    ValueError
        If the shapes disagree.
    """
    time = np.asarray(time, dtype=float)
    hand = np.asarray(hand, dtype=float)
    wrench = np.asarray(wrench, dtype=float)
    n = time.shape[0]
    if hand.shape != (n, 3) or wrench.shape != (n, 6):
        raise ValueError(
            f"expected hand (n, 3) and wrench (n, 6) with n={n}, got {hand.shape}, {wrench.shape}"
        )
    device = np.column_stack([-(hand[:, 0] + 0.3), -(hand[:, 1] + 0.1), hand[:, 2] - 0.1])
    table = np.column_stack([time, device, wrench, hand])
    np.savetxt(path, table, fmt="%.6f")


def hand_positions(record: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the hand positions (root frame) of a record.

    Parameters
    ----------
    record : numpy.ndarray, shape (n_samples, 13)
        A record as read by :func:`read_record`.

    Returns
    -------
    numpy.ndarray, shape (n_samples, 3)
        Columns 11-13.
    """
    return record[:, 10:13]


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
    """Read the hand trajectories of every ``record<k>.txt`` under a folder (recursively).

    Parameters
    ----------
    folder : str or pathlib.Path
        For example ``seed-data/heights/top``.

    Returns
    -------
    list of numpy.ndarray, each shape (n_samples, 3)
        Hand positions in the root frame, sorted by path.
    """
    files = sorted(Path(folder).rglob("record*.txt"))
    return [hand_positions(read_record(f)) for f in files]
