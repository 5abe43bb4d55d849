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

#: A simulated full demonstration is recorded until this long (s) after the person's planned
#: movement end, as the recordings of the 2017 study go on briefly after the hand stops.
RECORD_TAIL_S = 0.1


def _hand_positions(hand: NDArray[np.float64]) -> NDArray[np.float64]:
    """``hand`` as a float array, refused unless it is a finite (n_samples >= 1, 3) array."""
    arr = np.asarray(hand, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ValueError(
            f"expected hand positions of shape (n_samples >= 1, 3), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(
            f"expected finite hand positions, got {int(np.sum(~np.isfinite(arr)))} NaN or "
            "infinite values"
        )
    return arr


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


def dwell_end(hand: NDArray[np.float64]) -> int | None:
    """Index of the first sample ``DWELL_THRESHOLD`` away from the start (None: never).

    Parameters
    ----------
    hand : numpy.ndarray, shape (n_samples, 3)
        Hand positions (m).

    Returns
    -------
    int or None

    Raises
    ------
    ValueError
        If ``hand`` is not a finite array of shape (n_samples >= 1, 3).
    """
    return _dwell_end(_hand_positions(hand))


def _dwell_end(hand: NDArray[np.float64]) -> int | None:
    """:func:`dwell_end` of positions already checked by :func:`_hand_positions`."""
    dist = np.linalg.norm(hand - hand[0], axis=1)
    moved = np.nonzero(dist > DWELL_THRESHOLD)[0]
    return int(moved[0]) if moved.size else None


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
        over start-end distance; NaN when the hand ends within 1e-9 m of where it started, where
        the ratio is undefined).

    Raises
    ------
    ValueError
        If ``hand`` is not a finite array of shape (n_samples >= 1, 3).
    """
    return _trajectory_stats(_hand_positions(hand), dt)


def _trajectory_stats(hand: NDArray[np.float64], dt: float) -> dict[str, float]:
    """:func:`trajectory_stats` of positions already checked by :func:`_hand_positions`."""
    steps = np.linalg.norm(np.diff(hand, axis=0), axis=1)
    path = float(steps.sum())
    onset = _dwell_end(hand)
    dwell = float((len(hand) if onset is None else onset) * dt)
    chord = float(np.linalg.norm(hand[-1] - hand[0]))
    return {
        "duration_s": len(hand) * dt,
        "path_length_m": path,
        "dwell_s": dwell,
        "straightness": path / chord if chord > 1e-9 else float("nan"),
    }


def _chord_progress(hand: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
    """Displacements (n, 3) from the start, the start-end chord (3,) and the progress (n,)."""
    disp = hand - hand[0]
    chord = disp[-1]
    return disp, chord, disp @ chord / max(float(chord @ chord), 1e-18)


#: Fractions of the way (progress along the start-end chord) whose times :func:`progress_times`
#: reports.
PROGRESS_LEVELS = (0.1, 0.5, 0.9)


def progress_times(hand: NDArray[np.float64], dt: float = 0.01) -> dict[str, float]:
    """When the hand covers 10, 50 and 90 % of the way, as fractions of its movement time.

    The movement time runs from the end of the initial dwell (the hand ``DWELL_THRESHOLD`` away
    from its start) to the last sample; the progress is the projection of the displacement on
    the start-end chord, over the chord length. This is the speed profile a recogniser sees:
    the recorded slow person covers half the way in the first 27-30 % of the movement time,
    a minimum-jerk person at about 40 % of it (after the 0.1 s settle of a demonstration).

    Parameters
    ----------
    hand : numpy.ndarray, shape (n_samples, 3)
        Hand positions (m), sampled every ``dt``.
    dt : float
        Sampling period (s).

    Returns
    -------
    dict
        ``movement_s`` and ``progress_10``, ``progress_50``, ``progress_90`` (fractions in
        [0, 1]; 1 when a level is never reached).

    Raises
    ------
    ValueError
        If ``hand`` is not a finite array of shape (n_samples >= 1, 3).
    """
    hand = _hand_positions(hand)
    onset = _dwell_end(hand)
    onset = len(hand) - 1 if onset is None else onset
    span = max(len(hand) - 1 - onset, 1)
    _, _, progress = _chord_progress(hand)
    out = {"movement_s": (len(hand) - 1 - onset) * dt}
    for q in PROGRESS_LEVELS:
        hit = np.nonzero(progress >= q)[0]
        key = f"progress_{int(round(q * 100))}"
        out[key] = max(int(hit[0]) - onset, 0) / span if hit.size else 1.0
    return out


def path_shape(hand: NDArray[np.float64]) -> NDArray[np.float64]:
    """Least-squares path shape: deviations carried by ``sin(pi u)`` and ``sin(2 pi u)``.

    The deviation of every sample from the straight start-end line, as a function of its
    progress u along that line (clipped to [0, 1]), fitted by two half-wave harmonics per axis
    (the path model of the scripted person, calibration v2).

    Parameters
    ----------
    hand : numpy.ndarray, shape (n_samples, 3)
        Hand positions (m).

    Returns
    -------
    numpy.ndarray, shape (2, 3)
        Root-frame coefficients (m) of ``sin(pi u)`` (row 0) and ``sin(2 pi u)`` (row 1).

    Raises
    ------
    ValueError
        If ``hand`` is not a finite array of shape (n_samples >= 1, 3).
    """
    disp, chord, u = _chord_progress(_hand_positions(hand))
    dev = disp - u[:, None] * chord
    u = np.clip(u, 0.0, 1.0)
    basis = np.stack([np.sin(np.pi * u), np.sin(2 * np.pi * u)], axis=1)
    return np.linalg.lstsq(basis, dev, rcond=None)[0]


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
        ``n``; ``<key>_min``, ``<key>_median``, ``<key>_max`` for the keys of
        :func:`trajectory_stats` (duration, path length, dwell, straightness); ``end_mean_x``,
        ``end_mean_y``, ``end_mean_z``, the mean end point (m); ``end_std_m``, the standard
        deviation of the end points along each axis, averaged over the three axes (m).

    Raises
    ------
    ValueError
        If there is no trajectory, or one is not a finite array of shape (n_samples >= 1, 3).
    """
    trajs = [_hand_positions(t) for t in trajectories]
    if not trajs:
        raise ValueError("expected at least one trajectory to summarise, got none")
    stats = [_trajectory_stats(t, dt) for t in trajs]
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
