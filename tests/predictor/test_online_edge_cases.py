"""Online predictor: cases the default suite does not reach (gaps found by a mutation audit).

A movement that starts away from the origin, an arrival model streamed past the end of the
movement, the commit rule with and without ``sticky``, and a temperature of exactly 2.
"""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.calibration import tempered_posterior
from predictor.online import UNDECIDED, IntentionPredictor
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng)
    return IntentionModel(n_basis=10, noise=1e-6).fit(demos, times)


def _assert_same(state, batch):
    np.testing.assert_allclose(state.recognition.log_evidence, batch.log_evidence, rtol=1e-9)
    for task in batch.tasks:
        assert state.recognition.durations[task].onset == pytest.approx(
            batch.durations[task].onset, abs=1e-12
        )


def test_online_onset_is_measured_from_the_first_sample(model):
    """The onset is a displacement from the start point, wherever the hand starts."""
    rng = np.random.default_rng(1)
    t, y = reach(GOALS["a"], 0.9, onset=0.25, rng=rng)
    y = y + np.array([0.3, -0.2, 0.4])  # a start point far from the origin
    online = IntentionPredictor(model)
    for k in range(60):
        state = online.update(t[k], y[k])
    batch = model.recognise(t[:60], y[:60])
    _assert_same(state, batch)
    assert 0.25 < batch.durations["a"].onset < 0.5


def test_online_arrival_model_equals_batch_after_the_end_of_the_movement():
    """With an arrival threshold, samples after a candidate's end sit at phase 1 online too."""
    rng = np.random.default_rng(2)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(5):
            dur = np.exp(rng.normal(np.log(0.8), 0.15))
            t, y = reach(np.asarray(g), dur, 0.2, rng=rng)
            hold = np.repeat(y[-1:], int(0.3 * dur / 0.01), axis=0)
            demos[k].append(np.vstack([y, hold + 2e-4 * rng.standard_normal(hold.shape)]))
            times[k].append(np.arange(len(demos[k][-1])) * 0.01)
    arrival = IntentionModel(n_basis=8, noise=1e-5, arrival_threshold=0.005).fit(demos, times)
    t, y = reach(np.asarray(GOALS["b"]), 0.7, 0.2, rng=rng)
    online = IntentionPredictor(arrival)
    for k in range(len(t)):
        state = online.update(t[k], y[k])
    assert t[-1] - 0.2 > arrival.grid_[0]  # the block outlasts the shortest candidates
    _assert_same(state, arrival.recognise(t, y))


def _ambiguous_stream():
    """A reach to the midpoint of goals a and b: b leads (p > 0.9), then a wins."""
    g = 0.5 * (np.asarray(GOALS["a"]) + np.asarray(GOALS["b"]))
    return reach(g, 0.9, onset=0.3, rng=np.random.default_rng(5))


def test_a_sticky_decision_is_kept_and_a_non_sticky_one_follows_the_posterior(model):
    t, y = _ambiguous_stream()
    sticky = IntentionPredictor(model, threshold=0.9)
    loose = IntentionPredictor(model, threshold=0.9, sticky=False)
    kept, followed = [], []
    for tk, yk in zip(t, y, strict=True):
        kept.append(sticky.update(tk, yk).decision)
        s = loose.update(tk, yk)
        followed.append(s.decision)
        want = s.recognition.map_task if s.confidence >= 0.9 else UNDECIDED
        assert s.decision == want
    assert "b" in followed and followed[-1] == "a"  # the posterior changed its mind
    first = kept.index("b")
    assert all(d == UNDECIDED for d in kept[:first])
    assert all(d == "b" for d in kept[first:])


def test_a_temperature_of_two_squares_the_odds(model):
    t, y = _ambiguous_stream()
    online = IntentionPredictor(model, threshold=0.99, temperature=2.0)
    for k in range(25):
        state = online.update(t[k], y[k])
    p = state.recognition.posterior
    assert 0.5 < p.max() < 0.99  # undecided at temperature 1
    assert state.confidence == pytest.approx(p.max() ** 2 / (p**2).sum(), rel=1e-9)
    assert state.confidence == pytest.approx(
        tempered_posterior(state.recognition.log_evidence, 2.0).max(), rel=1e-12
    )
