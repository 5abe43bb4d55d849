"""ProMP, basis, duration priors and marginals: contracts the last 439 mutants found unchecked.

The third pass of the mutation audit of ``predictor.promp``, ``predictor.duration``,
``predictor.marginal`` and ``predictor.basis`` ran the 439 mutants the second pass had no time
for. These tests cover what their survivors showed untested.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from predictor.promp import ProMP, phases_from_times


def _sine_demos(rng: np.random.Generator, scale: float, spread: float) -> list[np.ndarray]:
    """Four 2-D demonstrations ``scale * (1 + sin)``, each scaled by ``1 + spread * N(0, 1)``."""
    t = np.linspace(0.0, 1.0, 30)
    base = np.sin(np.pi * t)[:, None] * [1.0, 2.0] + 1.0
    return [scale * base * (1.0 + spread * rng.standard_normal()) for _ in range(4)]


def _fitted(rng: np.random.Generator) -> ProMP:
    return ProMP(n_basis=4).fit(_sine_demos(rng, 1.0, 0.1))


# ---------------------------------------------------------------------------------- promp


@pytest.mark.parametrize("scale", [1.0, 1e4, 1e8])
def test_demonstrations_equal_to_rounding_are_refused_in_any_unit(scale: float) -> None:
    """Demonstrations that differ by 1e-10 of their size have "(almost) no variance".

    The refusal is relative to the size of the weights, so it does not depend on the unit
    (m, mm, ...); demonstrations that really differ (1e-3) are accepted at every size.
    """
    rng = np.random.default_rng(3)
    with pytest.raises(ValueError, match=r"\(almost\) no variance"):
        ProMP(n_basis=6).fit(_sine_demos(rng, scale, 1e-10))
    model = ProMP(n_basis=6).fit(_sine_demos(rng, scale, 1e-3))
    assert np.all(np.linalg.eigvalsh(model.weight_cov_) > 0)


@pytest.mark.parametrize("method", ["condition", "log_likelihood", "sufficient_statistics"])
def test_a_noise_vector_with_one_non_finite_variance_is_refused(method: str) -> None:
    """``noise=`` of an observed block must hold finite variances, in every dimension."""
    model = _fitted(np.random.default_rng(4))
    z = np.linspace(0.0, 0.5, 6)
    call: Callable[..., object] = getattr(model, method)
    for bad in (np.nan, np.inf):
        with pytest.raises(ValueError, match="noise variances must be finite"):
            call(z, model.mean_trajectory(z), noise=[1e-4, bad])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_one_non_finite_sample_is_named_by_sample_and_dimension(bad: float) -> None:
    """A single non-finite entry is a ValueError that says where it is."""
    rng = np.random.default_rng(5)
    demos = _sine_demos(rng, 1.0, 0.1)
    demos[1][3, 1] = bad
    where = rf"demonstration 1 must be finite, got {bad} at sample 3, dimension 1"
    with pytest.raises(ValueError, match=where):
        ProMP(n_basis=4).fit(demos)
    model = _fitted(rng)
    z = np.linspace(0.0, 0.5, 6)
    y = model.mean_trajectory(z)
    y[4, 0] = bad
    where = rf"observations must be finite, got {bad} at sample 4, dimension 0"
    with pytest.raises(ValueError, match=where):
        model.log_likelihood(z, y)


def test_phase_without_an_onset_is_time_over_duration() -> None:
    """Equation (6) of the paper: ``z = alpha t / s_bar = t / T`` when no onset is given."""
    t = np.array([0.0, 0.3, 1.2, 2.4, 3.0])
    np.testing.assert_allclose(phases_from_times(t, 2.4), t / 2.4)
    # before the onset the hand waits at phase 0
    want = [0.0, 0.0, 0.375, 0.875, 1.125]
    np.testing.assert_allclose(phases_from_times(t, 2.4, onset=0.3), want)
