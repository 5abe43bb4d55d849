"""tempered_log_score is the mean log tempered posterior of the true task."""

import numpy as np
import pytest

from predictor.calibration import tempered_log_score, tempered_posterior


def test_tempered_log_score_is_the_mean_log_posterior_of_the_true_task():
    rng = np.random.default_rng(0)
    ev = -50.0 + 10.0 * rng.standard_normal((12, 3))
    truth = rng.integers(0, 3, size=12)
    for beta in (0.05, 0.5, 1.0, 4.0):
        post = tempered_posterior(ev, beta)
        expected = np.mean(np.log(post[np.arange(12), truth]))
        assert tempered_log_score(ev, truth, beta) == pytest.approx(expected, rel=1e-12)
    # a confident right answer scores near 0, a confident wrong one very low
    ev = np.array([[0.0, -30.0], [0.0, -30.0]])
    assert tempered_log_score(ev, [0, 0], 1.0) == pytest.approx(0.0, abs=1e-12)
    assert tempered_log_score(ev, [1, 1], 1.0) == pytest.approx(-30.0, rel=1e-9)
    assert tempered_log_score(ev, [1, 1], 0.1) == pytest.approx(-3.0 - np.log1p(np.exp(-3.0)))
