"""Online predictor behaviour that a mutation audit of ``predictor/online.py`` found untested.

Incremental statistics equal the batch ones in the cases the default suite leaves out, the
commit rule drives the prediction, and the documented refusals.
"""

import copy

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.online import UNDECIDED, IntentionPredictor
from predictor.promp import NotFittedError
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(21)
    demos, times = dataset(rng, n=5)
    return IntentionModel(n_basis=6, noise=1e-4, n_durations=16).fit(demos, times)


def test_only_a_fitted_intention_model_is_accepted(model):
    with pytest.raises(TypeError, match="IntentionModel"):
        IntentionPredictor(model.promps_["a"])
    with pytest.raises(TypeError, match="IntentionModel"):
        IntentionPredictor(object())


def test_no_prediction_before_the_first_sample(model):
    online = IntentionPredictor(model)
    with pytest.raises(ValueError, match="no sample"):
        online.predict()
    with pytest.raises(ValueError, match="no sample"):
        online.stats()


def test_the_prediction_follows_the_committed_task(model):
    """Once committed, ``predict()`` predicts the committed task, not the current MAP task.

    A threshold so low that the predictor commits at the first sample (to whatever task the
    resting hand favours), then a reach to another task: the batch MAP task moves on, the
    sticky decision and its prediction do not.
    """
    rng = np.random.default_rng(3)
    online = IntentionPredictor(model, threshold=1e-6)
    t, y = reach(GOALS["a"], 0.8, onset=0.1, rng=rng)
    y0 = y[0]
    committed = online.update(t[0], y0).decision
    assert committed != UNDECIDED
    goal = next(k for k in model.tasks_ if k != committed)
    t, y = reach(GOALS[goal], 0.8, onset=0.1, rng=rng)
    y = y - y[0] + y0  # same start point as the first sample
    for tk, yk in zip(t[1:60], y[1:60], strict=True):
        online.update(tk, yk)
    assert online.decision == committed
    assert model.recognise(t[:60], y[:60]).map_task == goal
    pred = online.predict()
    assert pred.task == committed
    ref = model.predict(t[:60], y[:60], task=committed)
    np.testing.assert_allclose(pred.mean, ref.mean, rtol=1e-10, atol=1e-12)
    forced = online.predict(task=goal)  # a forced task wins over the decision
    assert forced.task == goal
    ref = model.predict(t[:60], y[:60], task=goal)
    np.testing.assert_allclose(forced.mean, ref.mean, rtol=1e-10, atol=1e-12)


def test_a_model_that_drops_dwell_samples_is_refused(model):
    """The online statistics hold every sample: a ``max_dwell`` model cannot be streamed."""
    capped = copy.copy(model)
    capped.max_dwell = 5
    with pytest.raises(ValueError, match="max_dwell"):
        IntentionPredictor(capped)
    capped.max_dwell = 0
    with pytest.raises(ValueError, match="max_dwell"):
        IntentionPredictor(capped)


def test_thresholds_in_the_half_open_unit_interval(model):
    """A threshold of 1 is allowed (commit only on certainty); 0 and above 1 are refused."""
    assert IntentionPredictor(model, threshold=1.0).threshold == 1.0
    for bad in (0.0, 1.0 + 1e-9, -0.5):
        with pytest.raises(ValueError, match="threshold"):
            IntentionPredictor(model, threshold=bad)


@pytest.mark.parametrize("temperature", [0.5, 1.0, 1.5, 3.0])
def test_the_confidence_is_the_tempered_posterior_of_the_map_task(model, temperature):
    """confidence = max softmax(beta log p(y | task)): p_max^beta / sum_k p_k^beta."""
    rng = np.random.default_rng(5)
    g = 0.5 * (np.asarray(GOALS["a"]) + np.asarray(GOALS["b"]))
    t, y = reach(g, 0.9, onset=0.2, rng=rng)
    online = IntentionPredictor(model, threshold=1.0, temperature=temperature)
    for k in range(35):
        state = online.update(t[k], y[k])
    p = state.recognition.posterior
    assert 1e-3 < p.min() and p.max() < 1 - 1e-3
    assert state.confidence == pytest.approx(
        p.max() ** temperature / (p**temperature).sum(), rel=1e-9
    )
    assert state.decision == UNDECIDED


def test_a_sample_exactly_at_the_onset_threshold_is_not_the_onset_online_either():
    """The onset is the first sample *farther* than ``onset_threshold`` from the start, online
    as in the batch detection (``predictor.duration.detect_onset``)."""
    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, onset_threshold=0.25, n_durations=12)
    model.fit(demos, times)
    t = np.arange(12) * 0.01
    y = np.zeros((12, 3))
    y[5:, 0] = 0.25  # exactly at the threshold from sample 5 on, beyond it from sample 9
    y[9:, 0] = 0.3
    online = IntentionPredictor(model)
    for k in range(12):
        state = online.update(t[k], y[k])
        batch = model.recognise(t[: k + 1], y[: k + 1])
        np.testing.assert_allclose(state.recognition.log_evidence, batch.log_evidence, rtol=1e-9)
    assert online.stats().onset == pytest.approx(0.09)


def test_incremental_equals_batch_in_the_phase_model_from_the_first_sample():
    """Without an onset threshold the phase runs from the first sample (the 2017 model),
    online as in the batch recognition and prediction."""
    rng = np.random.default_rng(7)
    demos, times = dataset(rng, n=4, onset=0.0)
    model = IntentionModel(n_basis=6, noise=1e-4, onset_threshold=None, n_durations=12)
    model.fit(demos, times)
    t, y = reach(GOALS["b"], 0.8, rng=rng)
    online = IntentionPredictor(model)
    for k in range(40):
        state = online.update(t[k] + 5.0, y[k])
    batch = model.recognise(t[:40] + 5.0, y[:40])
    np.testing.assert_allclose(state.recognition.log_evidence, batch.log_evidence, rtol=1e-9)
    for task in model.tasks_:
        assert state.recognition.durations[task].onset == 0.0
    np.testing.assert_allclose(
        online.predict().mean, model.predict(t[:40] + 5.0, y[:40]).mean, rtol=1e-10
    )


def test_an_unfitted_model_is_refused():
    with pytest.raises(NotFittedError):
        IntentionPredictor(IntentionModel())
