"""Unit-quaternion helpers: hemisphere alignment and re-normalisation.

q and -q are the same rotation; a ProMP that averages quaternions must first put them on one
hemisphere, and its Gaussian predictions are projected back onto the unit sphere.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["align_hemisphere", "normalise_quaternions"]


def align_hemisphere(q: ArrayLike, reference: ArrayLike | None = None) -> NDArray[np.float64]:
    """Flip quaternion signs for continuity and agreement with a reference.

    Parameters
    ----------
    q : array-like, shape (n, 4)
        Quaternions (w, x, y, z), not necessarily unit.
    reference : array-like, shape (4,), optional
        The first sample is put on the hemisphere of ``reference`` (default: left as is);
        every later sample on the hemisphere of its predecessor.

    Returns
    -------
    aligned : ndarray, shape (n, 4)
    """
    q = np.array(q, dtype=float, copy=True)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"quaternions must have shape (n, 4), got {q.shape}")
    if q.shape[0] == 0:
        return q
    if reference is not None and float(np.dot(q[0], np.asarray(reference, dtype=float))) < 0:
        q[0] = -q[0]
    # Sign of each sample relative to its predecessor, accumulated along the sequence.
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    signs = np.concatenate([[1.0], np.cumprod(np.where(dots < 0, -1.0, 1.0))])
    return q * signs[:, None]


def normalise_quaternions(q: ArrayLike) -> NDArray[np.float64]:
    """Project quaternions onto the unit sphere.

    Parameters
    ----------
    q : array-like, shape (n, 4)

    Returns
    -------
    unit : ndarray, shape (n, 4)

    Raises
    ------
    ValueError
        If a quaternion has (almost) zero norm.
    """
    q = np.asarray(q, dtype=float)
    norms = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norms < 1e-12):
        raise ValueError("cannot normalise a quaternion of zero norm")
    return q / norms
