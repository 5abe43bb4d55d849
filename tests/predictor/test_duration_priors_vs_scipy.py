"""Duration priors and estimators against their textbook definitions (mutation-audit gaps).

The default suite compares the Bayesian duration posterior with ``LogNormalPrior.logpdf``
itself, so a wrong density went unnoticed; the joint (onset, duration) prior, its
conditional, the onset lead and the 2017 alpha regression were only checked loosely.
"""

import numpy as np
import pytest
from scipy.stats import lognorm, multivariate_normal, norm

from predictor.duration import (
    LogNormalPrior,
    OnsetDurationPrior,
    detect_onset,
    fit_alpha_regression,
)


def test_log_normal_prior_density_is_scipys():
    p = LogNormalPrior(mu=np.log(0.8), sigma=0.3)
    t = np.array([0.2, 0.5, 0.8, 1.3, 3.0])
    np.testing.assert_allclose(p.logpdf(t), lognorm.logpdf(t, s=0.3, scale=0.8), rtol=1e-12)


def test_log_normal_fit_is_the_maximum_likelihood_one_with_a_floor():
    d = np.array([0.5, 0.9, 1.6, 2.2])
    p = LogNormalPrior.fit(d, min_sigma=0.05)
    shape, _, scale = lognorm.fit(d, floc=0)
    assert p.mu == pytest.approx(np.log(scale), rel=1e-6)
    assert p.sigma == pytest.approx(shape, rel=1e-6)
    # (almost) equal durations: the spread is floored
    assert LogNormalPrior.fit([1.0, 1.001, 0.999], min_sigma=0.05).sigma == 0.05


def test_joint_prior_is_the_sample_moments_of_the_logs():
    """Mean and unbiased covariance of (log onset, log T) when no floor or clip applies."""
    on = np.array([0.1, 0.25, 0.2, 0.4, 0.3])
    dur = np.array([0.7, 1.1, 0.8, 1.5, 0.9])
    j = OnsetDurationPrior.fit(on, dur, min_sigma=0.05)
    x = np.log(np.stack([on, dur]))
    np.testing.assert_allclose(j.mean, x.mean(axis=1), rtol=1e-12)
    np.testing.assert_allclose(np.array(j.cov), np.cov(x), rtol=1e-12)
    assert abs(np.corrcoef(x)[0, 1]) < 0.95  # the clip did not apply


@pytest.mark.parametrize("n", [1, 2])
def test_joint_prior_from_one_or_two_demonstrations_is_uncorrelated(n):
    """One demonstration: no spread (floored); two: their variances, but no correlation."""
    on, dur = np.array([0.1, 0.3])[:n], np.array([0.6, 1.2])[:n]
    j = OnsetDurationPrior.fit(on, dur, min_sigma=0.05)
    assert j.cov[0][1] == 0.0 and j.cov[1][0] == 0.0
    if n == 1:
        np.testing.assert_allclose(np.diag(np.array(j.cov)), [0.05**2, 0.05**2])
    else:
        np.testing.assert_allclose(
            np.diag(np.array(j.cov)), np.var(np.log([on, dur]), axis=1, ddof=1)
        )


def test_conditional_duration_prior_is_bayes_rule_on_the_joint_log_normal():
    """p(T | onset) = p(log onset, log T) / p(log onset) / T (density of T, not log T)."""
    j = OnsetDurationPrior((np.log(0.2), np.log(0.9)), ((0.09, 0.05), (0.05, 0.06)))
    mean, cov = np.array(j.mean), np.array(j.cov)
    for onset in (0.1, 0.2, 0.5):
        lo = np.log(onset)
        t = np.array([0.4, 0.9, 1.7])
        joint = multivariate_normal(mean, cov).logpdf(np.c_[np.full(t.size, lo), np.log(t)])
        want = joint - norm.logpdf(lo, mean[0], np.sqrt(cov[0, 0])) - np.log(t)
        np.testing.assert_allclose(j.conditional(onset).logpdf(t), want, rtol=1e-10)
    # before the onset: the marginal of log T
    np.testing.assert_allclose(
        j.conditional(None).logpdf(t), lognorm.logpdf(t, s=np.sqrt(0.06), scale=0.9), rtol=1e-12
    )


def test_onset_lead_moves_the_onset_earlier():
    t = np.arange(0.0, 1.0, 0.01)
    y = np.c_[np.clip(t - 0.3, 0, None), np.zeros_like(t)]  # leaves the start at 0.3 s
    crossing = detect_onset(t, y, threshold=0.045)
    assert crossing == pytest.approx(0.35)
    assert detect_onset(t, y, threshold=0.045, lead=0.1) == pytest.approx(0.25)
    assert detect_onset(t, y, threshold=0.045, lead=1.0) == 0.0  # clipped at the recording start


def test_alpha_regression_recovers_a_linear_law_and_falls_back_to_the_mean():
    """alpha = 1 / T = a + b * displacement (section 2.3.2 of Dermy et al. 2017)."""
    x = np.array([0.01, 0.02, 0.04, 0.05])
    a, b = fit_alpha_regression(x, 1.0 / (0.5 + 20.0 * x))
    assert (a, b) == (pytest.approx(0.5), pytest.approx(20.0))
    # no spread in the displacements: the mean rate, no slope
    a, b = fit_alpha_regression([0.03, 0.03, 0.03], [0.5, 1.0, 2.0])
    assert a == pytest.approx(np.mean([2.0, 1.0, 0.5]))
    assert b == 0.0
