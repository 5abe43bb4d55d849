"""Unit-quaternion helpers: hemisphere alignment, re-normalisation, product and error.

q and -q are the same rotation; a ProMP that averages quaternions must first put them on one
hemisphere, and its Gaussian predictions are projected back onto the unit sphere.

Convention (shared with the env): quaternions are (w, x, y, z), scalar first, as in MuJoCo,
and orientations map the body frame to the world (root) frame. :func:`quat_error_world` is the
predictor's orientation error; ``icub_collab_env.robot.quat_error`` computes the same rotation
vector with MuJoCo's C routines (the env must not depend on this package and keeps its
dynamics bit for bit), and ``tests/agent/test_agent.py`` checks that the two agree.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["align_hemisphere", "normalise_quaternions", "quat_error_world", "quat_multiply"]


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


def quat_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``a b`` of two quaternions (w, x, y, z).

    Parameters
    ----------
    a, b : array-like, shape (4,)
        Quaternions (w, x, y, z), not necessarily unit.

    Returns
    -------
    product : ndarray, shape (4,)
        ``a b``: the rotation ``b`` followed by ``a`` (for unit quaternions).
    """
    w1, x1, y1, z1 = np.asarray(a, dtype=float)
    w2, x2, y2, z2 = np.asarray(b, dtype=float)
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def quat_error_world(q_des: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Rotation vector, in the world frame, that turns orientation ``q`` into ``q_des``.

    The error is ``log(q_des q^-1)``: a world-frame (spatial) error, so that an angular
    velocity ``omega = k * quat_error_world(q_des, q)`` in the world frame drives ``q`` to
    ``q_des``. The sign of ``q_des q^-1`` is chosen with a non-negative scalar part, so the
    rotation takes the shortest way round (angle in [0, pi]).

    Parameters
    ----------
    q_des, q : array-like, shape (4,)
        Unit quaternions (w, x, y, z) of the body frame in the world frame.

    Returns
    -------
    error : ndarray, shape (3,)
        Rotation axis times angle (rad), world frame; zeros when the orientations coincide.

    See Also
    --------
    icub_collab_env.robot.quat_error : the env's implementation of the same error.
    """
    q = np.asarray(q, dtype=float)
    conj = np.array([q[0], -q[1], -q[2], -q[3]])
    e = quat_multiply(q_des, conj)
    if e[0] < 0:
        e = -e
    s = float(np.linalg.norm(e[1:]))
    if s < 1e-12:
        return np.zeros(3)
    angle = 2.0 * np.arctan2(s, e[0])
    return e[1:] / s * angle
