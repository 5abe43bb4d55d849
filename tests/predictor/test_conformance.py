"""Estimator contract for every predictor, in the spirit of sklearn's parametrize_with_checks."""

import copy
import inspect

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.baseline import Baseline2017
from predictor.ensemble import PooledModel
from predictor.promp import NotFittedError, ProMP
from predictor.quaternion import align_hemisphere, normalise_quaternions
from predictor.recognition import IntentionModel
from predictor.selection import SelectedModel

MULTI_TASK = [
    lambda: IntentionModel(n_basis=6, noise=1e-6),
    lambda: IntentionModel(n_basis=6, noise=1e-6, onset_threshold=None, duration_method="ml"),
    lambda: Baseline2017(),
    lambda: SelectedModel([dict(n_basis=6, noise=1e-6)], n_folds=2),
    lambda: PooledModel(
        [dict(n_basis=6, noise=1e-6), dict(n_basis=6, noise=1e-6, onset_threshold=None)]
    ),
]


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=4)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    return demos, times, t[:40], y[:40]


@pytest.mark.parametrize("make", MULTI_TASK)
def test_multi_task_contract(make, data):
    demos, times, t, y = data
    est = make()
    # the constructor stores its parameters and nothing learned
    for name in inspect.signature(type(est).__init__).parameters:
        if name != "self":
            assert hasattr(est, name)
    assert not [k for k in vars(est) if k.endswith("_")]
    with pytest.raises(NotFittedError):
        est.predict(t, y)
    assert est.fit(demos, times) is est
    assert [k for k in vars(est) if k.endswith("_")]
    learned = copy.deepcopy({k: v for k, v in vars(est).items() if k.endswith("_")})
    pred = est.predict(t, y)
    assert pred.task in demos
    assert np.all(np.isfinite(pred.mean)) and np.all(np.isfinite(pred.cov))
    np.testing.assert_allclose(pred.recognition.posterior.sum(), 1.0)
    # prediction never mutates the learned state
    for k, v in learned.items():
        if isinstance(v, np.ndarray):
            np.testing.assert_array_equal(getattr(est, k), v)
    # deterministic
    again = est.predict(t, y)
    np.testing.assert_array_equal(again.mean, pred.mean)


def test_quaternion_dims_hemisphere_and_renormalisation():
    rng = np.random.default_rng(1)
    base = normalise_quaternions(np.array([[0.1443, -0.0387, 0.5950, -0.7897]]))[0]
    demos = []
    for i in range(6):
        q = normalise_quaternions(base + 0.02 * rng.standard_normal((30, 4)))
        if i % 2:
            q = -q  # the same rotations on the other hemisphere
        pos = np.linspace(0, 0.1, 30)[:, None] * np.ones(3) + 1e-3 * rng.standard_normal((30, 3))
        demos.append(np.hstack([pos, q]))
    model = ProMP(n_basis=5, quaternion_dims=(3, 4, 5, 6)).fit(demos)
    mean_q = model.mean_trajectory(np.linspace(0, 1, 7))[:, 3:]
    np.testing.assert_allclose(np.linalg.norm(mean_q, axis=1), 1.0)
    # without alignment the average of q and -q would collapse towards zero
    assert np.all(np.abs(mean_q @ base) > 0.99)
    flipped = align_hemisphere(-np.tile(base, (3, 1)), reference=base)
    np.testing.assert_allclose(flipped, np.tile(base, (3, 1)))
