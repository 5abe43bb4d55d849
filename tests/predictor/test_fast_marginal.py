"""The stacked precision-form marginal equals the reference weight-space form (issue 4, speed).

``stacked_log_marginal`` replaced the per-task ``batched_log_marginal`` in recognition; the
batch path also skips the statistics of candidates the block rules out. Both must leave the
results unchanged.
"""

import numpy as np
import pytest
from scipy.linalg import solve_triangular
from synthetic_reaches import dataset, reach

from predictor.marginal import batched_log_marginal, stacked_log_marginal
from predictor.recognition import IntentionModel


def _precision_terms(chol, noise, m):
    p = chol.shape[0]
    li = solve_triangular(chol, np.eye(p), lower=True)
    sd = np.repeat(np.sqrt(noise), m)
    prec = (li.T @ li) * sd[:, None] * sd[None, :]
    return prec, 2 * np.log(np.diag(chol)).sum(), 1.0 / np.linalg.eigvalsh(prec)[0]


def test_stacked_equals_reference_on_random_cases():
    rng = np.random.default_rng(1)
    for _ in range(40):
        k, d, m = (int(x) for x in rng.integers([1, 1, 3], [4, 4, 10]))
        j, n = int(rng.integers(1, 8)), int(rng.integers(1, 200))
        p = d * m
        mus = rng.normal(size=(k, p))
        noise = rng.uniform(1e-6, 1e-3, size=(k, d))
        chols, terms = [], []
        for i in range(k):
            a = rng.normal(size=(p, p + 2))
            cov = a @ a.T / p * rng.uniform(1e-4, 1) + 1e-6 * np.eye(p)
            chols.append(np.linalg.cholesky(cov))
            terms.append(_precision_terms(chols[-1], noise[i], m))
        phi = rng.uniform(size=(j, n, m))
        y = 0.1 * rng.normal(size=(n, d))
        gram, cross = np.swapaxes(phi, 1, 2) @ phi, np.swapaxes(phi, 1, 2) @ y
        sumsq = (y**2).sum(0)
        prec, logdet, bound = (np.array(x) for x in zip(*terms, strict=True))
        new = stacked_log_marginal(prec, logdet, mus, gram, cross, sumsq, noise, n, bound)
        ref = np.array(
            [batched_log_marginal(mus[i], chols[i], gram, cross, sumsq, noise[i], n)[0]
             for i in range(k)]
        )  # fmt: skip
        np.testing.assert_allclose(new, ref, rtol=1e-9, atol=1e-8)


@pytest.mark.parametrize("method", ["bayes", "ml", "mean", "distance", "model"])
def test_skipping_ruled_out_candidates_changes_nothing(method):
    rng = np.random.default_rng(2)
    demos, times = dataset(rng)
    model = IntentionModel(n_basis=8, noise=1e-5, duration_method=method).fit(demos, times)
    for n_obs in (5, 40, 90):
        t, y = reach([0.1, 0.0, 0.15], 0.85, 0.2, rng=rng)
        tt, yy, dims, onset = model._prepare(t[:n_obs], y[:n_obs], None)
        full = model.recognise_from_stats(model._grid_stats(tt, yy, onset, n_obs), dims)
        fast = model.recognise(t[:n_obs], y[:n_obs])
        np.testing.assert_allclose(fast.log_evidence, full.log_evidence, rtol=1e-12)
        for k in model.tasks_:
            assert fast.durations[k].duration_mean == pytest.approx(
                full.durations[k].duration_mean, rel=1e-12
            )


def test_cov_trajectory_equals_explicit_product():
    rng = np.random.default_rng(3)
    demos, times = dataset(rng)
    pm = IntentionModel(n_basis=7, noise=1e-5).fit(demos, times).promps_["a"]
    z = np.linspace(0, 1, 11)
    phi = pm.design(z)
    big = np.stack([np.kron(np.eye(pm.n_dims_), row[None]) for row in phi])  # (n, D, D*M)
    ref = big @ pm.weight_cov_ @ np.swapaxes(big, 1, 2)
    np.testing.assert_allclose(pm.cov_trajectory(z), ref, rtol=1e-10, atol=1e-14)


def test_reference_form_takes_one_task():
    with pytest.raises(ValueError, match=r"mu must have shape \(d \* M,\) \(one task\)"):
        batched_log_marginal(np.zeros((2, 6)), np.eye(6), np.zeros((4, 3, 3)),
                             np.zeros((4, 3, 2)), np.zeros(2), np.ones(2), 10)  # fmt: skip
