"""Online IntentionPredictor: incremental statistics equal the batch ones (issue 4, item 8)."""

import copy

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.online import UNDECIDED, IntentionPredictor
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng)
    return IntentionModel(n_basis=10, noise=1e-6).fit(demos, times)


@pytest.mark.parametrize("method", ["bayes", "ml", "distance", "model", "mean", "bayes-ar"])
def test_incremental_equals_batch(model, method):
    if method == "bayes-ar":
        # correlated (Ornstein-Uhlenbeck) noise: whitened rows, updated incrementally too
        model = copy.copy(model)
        model.noise_time_constant = 0.05
        method = "bayes"
    rng = np.random.default_rng(1)
    t, y = reach(GOALS["c"], 0.9, onset=0.2, rng=rng)
    t = t + 3.0  # absolute time stamps
    online = IntentionPredictor(model, method=method)
    for k in range(len(t) // 2):
        state = online.update(t[k], y[k])
        if k in (0, 5, 25, 40, len(t) // 2 - 1):
            batch = model.recognise(t[: k + 1], y[: k + 1], method=method)
            np.testing.assert_allclose(
                state.recognition.log_evidence, batch.log_evidence, rtol=1e-9
            )
            np.testing.assert_allclose(state.recognition.posterior, batch.posterior, atol=1e-9)
            for task in model.tasks_:
                assert state.recognition.durations[task].duration_mean == pytest.approx(
                    batch.durations[task].duration_mean, rel=1e-9
                )
    pred = online.predict()
    ref = model.predict(t[: len(t) // 2], y[: len(t) // 2], method=method, task=pred.task)
    np.testing.assert_allclose(pred.mean, ref.mean)


def test_commit_rule(model):
    rng = np.random.default_rng(2)
    t, y = reach(GOALS["a"], 0.9, onset=0.3, rng=rng)
    online = IntentionPredictor(model, threshold=0.99)
    decisions = [online.update(tk, yk).decision for tk, yk in zip(t, y, strict=True)]
    assert decisions[0] == UNDECIDED  # nothing has moved yet
    assert decisions[-1] == "a"
    first = decisions.index("a")
    assert all(d == "a" for d in decisions[first:])
    assert all(d == UNDECIDED for d in decisions[:first])


def test_recognise_after_add_equals_update(model):
    """recognise() after add() gives update()'s state, and refuses an empty predictor."""
    rng = np.random.default_rng(3)
    t, y = reach(GOALS["b"], 0.9, onset=0.2, rng=rng)
    # not sticky: the decision is the rule applied to the latest recognition only
    by_update, by_add = (IntentionPredictor(model, sticky=False) for _ in range(2))
    with pytest.raises(ValueError, match="no sample has been added yet"):
        by_add.recognise()
    for k in range(40):
        a = by_update.update(t[k], y[k])
        by_add.add(t[k], y[k])
    b = by_add.recognise()
    assert (a.n_samples, a.decision) == (b.n_samples, b.decision)
    np.testing.assert_allclose(b.recognition.log_evidence, a.recognition.log_evidence)
    assert b.confidence == pytest.approx(a.confidence)


def test_online_bad_input(model):
    online = IntentionPredictor(model)
    with pytest.raises(ValueError, match="3 values"):
        online.update(0.0, [1.0, 2.0])
    online.update(0.0, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="increase"):
        online.update(0.0, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        online.update(0.1, [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="threshold"):
        IntentionPredictor(model, threshold=1.5)
    with pytest.raises(ValueError, match="sticky must be a bool, got str 'no'"):
        IntentionPredictor(model, sticky="no")  # truthy: it would have stuck
    with pytest.raises(TypeError, match="fitted IntentionModel, got ProMP"):
        IntentionPredictor(model.promps_[model.tasks_[0]])
