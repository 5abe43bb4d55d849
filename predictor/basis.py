"""Normalised Gaussian radial basis functions over the movement phase.

The ProMP of Dermy et al. (2017) writes a D-dimensional trajectory as
``xi(t) = Phi(z(t)) w + eps`` where ``Phi`` is block-diagonal over the dimensions and each
block holds M normalised Gaussian radial basis functions of the phase ``z in [0, 1]``.

References
----------
.. [1] O. Dermy, A. Paraschos, M. Ewerton, J. Peters, F. Charpillet, S. Ivaldi, "Prediction of
   intention during interaction with iCub with Probabilistic Movement Primitives",
   Frontiers in Robotics and AI 4:45, 2017.
.. [2] A. Paraschos, C. Daniel, J. Peters, G. Neumann, "Probabilistic Movement Primitives",
   NIPS 2013.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["RBFBasis", "block_design"]

_LAYOUTS = ("uniform", "2017")


@dataclass(frozen=True)
class RBFBasis:
    """Normalised Gaussian radial basis functions of the phase.

    ``psi_i(z) = exp(-(z - c_i)^2 / (2 h))`` and ``phi_i(z) = psi_i(z) / sum_j psi_j(z)``.

    Parameters
    ----------
    n_basis : int
        Number M of basis functions per dimension (at least 2).
    width : float or None
        Variance ``h`` of each Gaussian. ``None`` picks ``1 / M**2`` for the ``"2017"`` layout
        and ``(spacing / 2)**2 * 2`` otherwise (neighbours cross at exp(-1/4), about 0.78 of
        the peak).
    layout : {"uniform", "2017"}
        ``"uniform"`` places the centres at ``linspace(0, 1, M)``; ``"2017"`` reproduces the
        2017 code: centres ``(i - 1) / M`` for ``i = 1..M`` and ``h = 1 / M**2``.

    Examples
    --------
    >>> basis = RBFBasis(5, layout="2017")
    >>> basis(np.array([0.0, 0.5, 1.0])).sum(axis=1)
    array([1., 1., 1.])
    """

    n_basis: int = 10
    width: float | None = None
    layout: str = "uniform"

    def __post_init__(self) -> None:
        if int(self.n_basis) != self.n_basis or self.n_basis < 2:
            raise ValueError(f"n_basis must be an integer >= 2, got {self.n_basis!r}")
        if self.layout not in _LAYOUTS:
            raise ValueError(f"layout must be one of {_LAYOUTS}, got {self.layout!r}")
        if self.width is not None and not (np.isfinite(self.width) and self.width > 0):
            raise ValueError(f"width must be a positive finite float or None, got {self.width!r}")

    @property
    def centers(self) -> NDArray[np.float64]:
        """Centres ``c_i`` of the Gaussians, shape (n_basis,) (read-only)."""
        return _centers(int(self.n_basis), self.layout)

    @property
    def h(self) -> float:
        """Variance of each Gaussian."""
        if self.width is not None:
            return float(self.width)
        m = int(self.n_basis)
        if self.layout == "2017":
            return 1.0 / m**2
        spacing = 1.0 / (m - 1)
        return 0.5 * spacing**2

    def _exp_is_safe(self, z: NDArray[np.float64]) -> bool:
        """Whether ``exp`` of the raw logits cannot underflow to zero for every basis at once.

        Within one unit of the centres the nearest logit stays above -1/(2h) > -700; elsewhere
        the evaluation subtracts the largest logit first.
        """
        c = self.centers
        return not z.size or (
            0.5 / self.h < 700.0 and z.min() >= c[0] - 1.0 and z.max() <= c[-1] + 1.0
        )

    def __call__(self, z: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the normalised basis.

        Parameters
        ----------
        z : array-like, shape (n,) or (..., n)
            Phases; values outside [0, 1] are allowed (the functions extrapolate smoothly).

        Returns
        -------
        phi : ndarray, shape (..., n, n_basis)
            Each row sums to one.
        """
        z = np.asarray(z, dtype=float)
        c = self.centers
        d = z[..., None] - c
        # Equation (2) of [1]: psi_i(z) = exp(-(z - c_i)^2 / (2h)), normalised over i.
        logits = d * d
        logits *= -0.5 / self.h
        if not self._exp_is_safe(z):
            logits -= logits.max(axis=-1, keepdims=True)
        psi = np.exp(logits, out=logits)
        psi /= psi.sum(axis=-1, keepdims=True)
        return psi

    def transposed(
        self, z: ArrayLike, out: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """Evaluate the normalised basis with the functions first, ``phi(z)^T``.

        Same values as ``np.swapaxes(self(z), -1, -2)`` (to rounding), computed in the
        (..., M, n) layout: the normalisation sums over a leading axis of contiguous rows,
        which is about twice as fast as over a short last axis, and ``phi^T phi`` and
        ``phi^T y`` of a block are then plain products of C-contiguous arrays.

        Parameters
        ----------
        z : array-like, shape (n,) or (..., n)
            Phases.
        out : ndarray, shape (..., n_basis, n), optional
            Array to write the result to.

        Returns
        -------
        phit : ndarray, shape (..., n_basis, n)
            Each column sums to one.
        """
        z = np.asarray(z, dtype=float)
        c = self.centers
        a = 0.5 / self.h
        if not self._exp_is_safe(z):
            phit = np.swapaxes(self(z), -1, -2)
            if out is None:
                return phit
            out[...] = phit
            return out
        # the same operations as __call__ (no max subtraction needed, see there)
        psi = np.subtract(z[..., None, :], c[:, None], out=out)
        np.multiply(psi, psi, out=psi)
        psi *= -a
        np.exp(psi, out=psi)
        psi /= psi.sum(axis=-2, keepdims=True)
        return psi


@lru_cache(maxsize=64)
def _centers(m: int, layout: str) -> NDArray[np.float64]:
    c = np.arange(m, dtype=float) / m if layout == "2017" else np.linspace(0.0, 1.0, m)
    c.flags.writeable = False
    return c


def block_design(phi: ArrayLike, n_dims: int) -> NDArray[np.float64]:
    """Block-diagonal design matrix over dimensions.

    Parameters
    ----------
    phi : array-like, shape (n, M)
        Basis evaluated at n phases.
    n_dims : int
        Number D of trajectory dimensions.

    Returns
    -------
    Phi : ndarray, shape (n * D, M * D)
        ``kron(I_D, phi)``: rows are ordered dimension-major (all times of dimension 0, then
        dimension 1, ...), matching a weight vector ``w = [w_0, ..., w_{D-1}]`` of M weights per
        dimension.
    """
    phi = np.asarray(phi, dtype=float)
    return np.kron(np.eye(int(n_dims)), phi)
