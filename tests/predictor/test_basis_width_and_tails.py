"""Normalised RBF basis: default width and far extrapolation (gaps found by a mutation audit).

The default suite never evaluates a narrow basis far from its centres, where every raw
Gaussian underflows and only the max-subtracted evaluation stays finite, and never pins the
default width of the uniform layout.
"""

import numpy as np
import pytest

from predictor.basis import RBFBasis


@pytest.mark.parametrize("m", [2, 5, 12])
def test_default_uniform_width_is_half_the_squared_spacing(m):
    """h = (spacing / 2)**2 * 2: neighbouring Gaussians cross at exp(-1/4) of their peak."""
    b = RBFBasis(m)
    spacing = 1.0 / (m - 1)
    assert b.h == pytest.approx(0.5 * spacing**2)
    mid = 0.5 * spacing
    assert np.exp(-(mid**2) / (2 * b.h)) == pytest.approx(np.exp(-0.25))


@pytest.mark.parametrize(
    "n_basis, width, z",
    [
        # 1 / (2h) = 500: every Gaussian underflows more than about 1.2 from the centres
        (10, 1e-3, [-1.5, -0.6, 0.5]),
        (10, 1e-3, [0.5, 1.7, 2.5]),
        (2, 5e-4, [-0.9, 0.5, 1.9]),  # 1 / (2h) = 1000: underflow within one unit
    ],
)
def test_narrow_basis_far_from_its_centres_tends_to_the_nearest_function(n_basis, width, z):
    """Beyond the centres the normalised basis is the nearest (last or first) function alone.

    The raw Gaussians underflow to zero there (exp below -745); the normalised values are
    still well defined: ratios of Gaussians, dominated by the nearest centre.
    """
    b = RBFBasis(n_basis, width=width)
    z = np.asarray(z)
    c = b.centers
    # reference in log space: softmax of the logits
    logits = -((z[:, None] - c[None, :]) ** 2) / (2 * width)
    logits -= logits.max(axis=1, keepdims=True)
    want = np.exp(logits) / np.exp(logits).sum(axis=1, keepdims=True)
    for phi in (b(z), np.swapaxes(b.transposed(z), 0, 1)):
        assert np.all(np.isfinite(phi))
        np.testing.assert_allclose(phi.sum(axis=1), 1.0)
        np.testing.assert_allclose(phi, want, atol=1e-12)
    far = (z < c[0]) | (z > c[-1])
    nearest = np.abs(z[:, None] - c[None, :]).argmin(axis=1)
    np.testing.assert_allclose(b(z)[far, nearest[far]], 1.0)
