"""Baseline2017 validates its observed block as IntentionModel does (audit B13)."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.baseline import Baseline2017
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=4)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    base = Baseline2017().fit(demos, times)
    model = IntentionModel(n_basis=6, noise=1e-6).fit(demos, times)
    return base, model, t[:40], y[:40]


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda t, y: (t[::-1], y), "observation times must be finite and strictly increasing"),
        (lambda t, y: (np.r_[t[:5], t[4], t[6:]], y), "finite and strictly increasing"),
        (lambda t, y: (np.r_[np.nan, t[1:]], y), "finite and strictly increasing"),
        (lambda t, y: (t[:-1], y), r"times must have one entry per observation \(40\), got 39"),
        (lambda t, y: (t[:0], y[:0]), "the observed block must contain at least one sample, got 0"),
        (lambda t, y: (t, y[:, :2]), "observations must have 3 dimensions"),
        (lambda t, y: (t, np.where(np.arange(40)[:, None] == 3, np.nan, y)), "must be finite"),
    ],
)
def test_predict_refuses_bad_blocks_as_intention_model(fitted, change, match):
    base, model, t, y = fitted
    tt, yy = change(t, y)
    for est in (base, model):  # the same message as IntentionModel's
        with pytest.raises(ValueError, match=match):
            est.predict(tt, yy)


@pytest.mark.parametrize("n_points", [1, 0, 2.5, "50"])
def test_predict_refuses_bad_n_points(fitted, n_points):
    base, _, t, y = fitted
    with pytest.raises(ValueError, match=r"n_points must be an integer >= 2, got"):
        base.predict(t, y, n_points=n_points)


def test_valid_block_still_predicts(fitted):
    base, _, t, y = fitted
    pred = base.predict(t + 3.0, y, n_points=2)  # time origin anywhere
    assert pred.task == "b" and pred.times.shape == (2,)  # the block reaches for goal b
    assert pred.times[0] == pytest.approx(t[-1] + 3.0) and pred.onset == pytest.approx(3.0)
    # negative control: a block reaching for another goal is recognised as that one
    tc, yc = reach(GOALS["c"], 0.8, onset=0.2, rng=np.random.default_rng(5))
    assert base.predict(tc[:40], yc[:40], n_points=2).task == "c"


def test_fit_refuses_a_bad_noise():
    demos, times = dataset(np.random.default_rng(1), n=3)
    with pytest.raises(ValueError, match="noise variances must be finite and > 0, got nan"):
        Baseline2017(noise=np.nan).fit(demos, times)


def test_predict_refuses_observations_whose_distances_overflow(fitted):
    """Finite values near 1e160 overflowed every squared distance: a TypeError on None came."""
    base, _, t, y = fitted
    with (
        np.errstate(over="ignore"),
        pytest.raises(ValueError, match="squared distance .* overflowed"),
    ):
        base.predict(t, y * 1e160 + np.linspace(0.0, 1e160, y.shape[0])[:, None])


def test_duration_estimate_is_a_point_mass_on_the_grid_of_training_durations(fitted):
    """log_posterior had shape (1,) where DurationEstimate documents (J,), like its grid."""
    base, _, t, y = fitted
    for est in base.predict(t, y).recognition.durations.values():
        assert est.log_posterior.shape == est.grid.shape
        assert np.exp(est.log_posterior).sum() == 1.0
        assert est.grid[np.argmax(est.log_posterior)] == est.duration
