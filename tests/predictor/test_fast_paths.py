"""The fast paths of recognition agree with the reference computations (issue 4 speed work)."""

import numpy as np
import pytest

from predictor._linalg import cholesky, workspace
from predictor.basis import RBFBasis
from predictor.io import load_dataset
from predictor.marginal import batched_log_marginal, stacked_log_marginal
from predictor.recognition import IntentionModel


def reach(goal, duration, onset, dt, rng):
    t = np.arange(0.0, onset + duration, dt)
    s = np.clip((t - onset) / duration, 0, 1)
    prof = 10 * s**3 - 15 * s**4 + 6 * s**5
    return t, prof[:, None] * goal[None, :] + 2e-4 * rng.standard_normal((t.size, 3))


def synthetic(rng, n_tasks=3, n_demos=8):
    demos, times = {}, {}
    for k in range(n_tasks):
        g = rng.normal(0, 0.15, 3)
        demos[f"task{k}"], times[f"task{k}"] = [], []
        for _ in range(n_demos):
            gk = g * (1 + 0.05 * rng.standard_normal(3))
            t, y = reach(gk, rng.uniform(2.5, 4.0), rng.uniform(0.2, 0.4), 0.01, rng)
            demos[f"task{k}"].append(y)
            times[f"task{k}"].append(t)
    return demos, times


@pytest.mark.parametrize("layout", ["uniform", "2017"])
def test_transposed_basis_matches_the_basis(layout):
    basis = RBFBasis(16, layout=layout)
    z = np.random.default_rng(0).uniform(-0.2, 1.2, (4, 37))
    ref = np.swapaxes(basis(z), -1, -2)
    np.testing.assert_allclose(basis.transposed(z), ref, rtol=1e-13, atol=1e-300)
    out = np.empty_like(ref)
    assert basis.transposed(z, out) is out
    # far outside [0, 1] the basis subtracts the max logit first; so does the transposed one
    far = np.array([[-3.0, 0.5, 4.0]])
    np.testing.assert_allclose(
        RBFBasis(40).transposed(far), np.swapaxes(RBFBasis(40)(far), -1, -2), rtol=1e-13
    )


def test_cholesky_into_a_workspace_matches_numpy():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((5, 7, 7))
    a = x @ np.swapaxes(x, 1, 2) + 7 * np.eye(7)
    out = workspace("test_chol", a.shape)
    np.testing.assert_allclose(cholesky(a, out=out), np.linalg.cholesky(a), rtol=1e-14)
    with pytest.raises(np.linalg.LinAlgError):
        cholesky(-a, out=out)


def test_stacked_matches_the_weight_space_form():
    rng = np.random.default_rng(2)
    demos, times = synthetic(rng)
    model = IntentionModel(n_basis=8, noise=1e-5, n_durations=20).fit(demos, times)
    t, y = reach(demos["task1"][0][-1], 3.0, 0.3, 0.01, rng)
    tt, yy, obs, onset = model._prepare(t[:150], y[:150], None)
    st = model._grid_stats(tt, yy, onset, 150)
    dims = (0, 1, 2)
    mus, precs, logdets, noise, bounds = model._stacked_prior(dims)
    ll = stacked_log_marginal(precs, logdets, mus, st.gram, st.cross, st.sumsq, noise, st.n, bounds)
    for k, task in enumerate(model.tasks_):
        mu, chol = model._sub_prior(task, dims)
        ref, _, _ = batched_log_marginal(mu, chol, st.gram, st.cross, st.sumsq, noise[k], st.n)
        np.testing.assert_allclose(ll[k], ref, rtol=1e-8)


def compare_grid_searches(model, blocks):
    """Largest posterior difference of the adaptive grid against the exhaustive one."""
    worst = 0.0
    for t, y in blocks:
        model.grid_search = "exhaustive"
        a = model.recognise(t, y)
        model.grid_search = "adaptive"
        b = model.recognise(t, y)
        assert a.map_task == b.map_task
        worst = max(worst, float(np.abs(a.posterior - b.posterior).max()))
        for task in model.tasks_:
            da, db = a.durations[task], b.durations[task]
            assert abs(np.log(da.duration_mean / db.duration_mean)) < 1e-3
    model.grid_search = "exhaustive"
    return worst


@pytest.mark.parametrize("n_basis", [12, 16])
def test_adaptive_grid_matches_exhaustive_on_synthetic_data(n_basis):
    rng = np.random.default_rng(3)
    demos, times = synthetic(rng)
    model = IntentionModel(n_basis=n_basis, noise=1e-5, n_durations=50).fit(demos, times)
    blocks = []
    for task in model.tasks_:
        t, y = reach(demos[task][0][-1], rng.uniform(2.6, 3.8), 0.3, 0.01, rng)
        blocks += [(t[:n], y[:n]) for n in range(10, min(t.size, 320), 15)]
    assert compare_grid_searches(model, blocks) < 1e-3


def test_adaptive_grid_is_opt_in():
    assert IntentionModel().grid_search == "exhaustive"
    model = IntentionModel()
    model.grid_search = "coarse"
    with pytest.raises(ValueError, match="grid_search"):
        model._adaptive("bayes", [0, 1, 2])


@pytest.mark.seed_data
@pytest.mark.parametrize("dataset", ["heights", "FLT"])
def test_adaptive_grid_matches_exhaustive_on_recorded_data(seed_data, dataset):
    data = load_dataset(seed_data / dataset)
    tasks = list(data)
    # leave the first recording of each task out, observe it at several fractions
    train = {k: [r.position for r in data[k][1:]] for k in tasks}
    times = {k: [r.time for r in data[k][1:]] for k in tasks}
    model = IntentionModel(n_basis=12, noise=1e-5).fit(train, times)
    blocks = []
    for k in tasks:
        rec = data[k][0]
        for frac in (0.1, 0.2, 0.3, 0.5, 0.7, 0.9):
            n = max(2, int(frac * len(rec.time)))
            blocks.append((rec.time[:n], rec.position[:n]))
    assert compare_grid_searches(model, blocks) < 1e-3


def test_adaptive_grid_matches_exhaustive_online():
    from predictor.online import IntentionPredictor

    rng = np.random.default_rng(4)
    demos, times = synthetic(rng)
    model = IntentionModel(n_basis=12, noise=1e-5, n_durations=50).fit(demos, times)
    t, y = reach(demos["task2"][0][-1], 3.2, 0.3, 0.01, rng)
    online = IntentionPredictor(model)
    worst = 0.0
    for i, (tk, yk) in enumerate(zip(t[:300], y[:300], strict=True)):
        online.add(tk, yk)
        if i % 25 == 24:
            model.grid_search = "exhaustive"
            a = model.recognise_from_stats(online.stats())
            model.grid_search = "adaptive"
            b = model.recognise_from_stats(online.stats())
            model.grid_search = "exhaustive"
            assert a.map_task == b.map_task
            worst = max(worst, float(np.abs(a.posterior - b.posterior).max()))
    assert worst < 1e-3
