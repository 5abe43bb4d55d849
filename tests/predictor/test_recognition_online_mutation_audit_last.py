"""Behaviour that the last pass of a mutation audit of ``predictor/recognition.py`` and
``predictor/online.py`` found untested (the mutants the second pass did not reach, and those
of the shared end-dwell ratio of ``end_dwell`` and ``duration_of_span``).

Like ``test_recognition_online_mutation_audit_rest.py``: the tests state the documented
behaviour or the science (limit cases, incremental equals batch, the refusals with their
messages), not the implementation.
"""

import copy

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.online import IntentionPredictor
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(41)
    demos, times = dataset(rng, n=5)
    return IntentionModel(n_basis=6, noise=1e-4, n_durations=16).fit(demos, times)


def test_a_speed_component_needs_25_demonstrations_by_default():
    """``min_component_demos`` defaults to 25 (docs/predictor.md): with two components asked
    for, a task of 50 demonstrations is split in two, one of 49 keeps a single ProMP."""
    rng = np.random.default_rng(5)
    demos, times = dataset(rng, n=50)
    sizes = {"a": 50, "b": 49, "c": 3}
    model = IntentionModel(n_basis=5, noise=1e-4, n_durations=8, n_components=2).fit(
        {k: demos[k][:n] for k, n in sizes.items()}, {k: times[k][:n] for k, n in sizes.items()}
    )
    assert model.components_ == ("a|0", "a|1", "b", "c")


def test_the_online_dims_must_be_indices_below_the_models_dimension(model):
    """The observed dims are indices in [0, n_dims): the model's dimension itself is refused."""
    assert model.n_dims_ == 3
    IntentionPredictor(model, dims=[0, 2])
    with pytest.raises(
        ValueError, match=r"dims must be distinct indices in \[0, 3\), got \[0, 3\]"
    ):
        IntentionPredictor(model, dims=[0, 3])


def test_the_adaptive_search_with_stride_one_is_the_exhaustive_one_at_every_block_length():
    """With ``adaptive_stride = 1`` the adaptive search evaluates every allowed candidate, so
    it gives the exhaustive evidence and duration posterior for a block of any length,
    including those whose elapsed movement has just passed a candidate duration."""
    rng = np.random.default_rng(6)
    demos, times = dataset(rng, n=4)
    exhaustive = IntentionModel(n_basis=6, noise=1e-4, n_durations=12).fit(demos, times)
    adaptive = copy.deepcopy(exhaustive)
    adaptive.grid_search, adaptive.adaptive_stride = "adaptive", 1
    t, y = reach(GOALS["b"], 1.1, onset=0.2, rng=rng)
    for n in range(30, len(t) + 1):
        ref, got = exhaustive.recognise(t[:n], y[:n]), adaptive.recognise(t[:n], y[:n])
        np.testing.assert_array_equal(got.log_evidence, ref.log_evidence)
        for task in exhaustive.tasks_:
            np.testing.assert_array_equal(
                got.durations[task].log_posterior, ref.durations[task].log_posterior
            )


@pytest.mark.parametrize(
    ("noise", "message"),
    [
        ([1e-4, 0.0, 1e-4], r"noise variances must be positive and finite, got \[0.0001, 0.0"),
        ([1e-4, np.inf, 1e-4], "noise variances must be positive and finite"),
        ([[1e-4, 1e-4, 1e-4]], r"noise must be None, one variance or 3 .*got shape \(1, 3\)"),
    ],
)
def test_every_noise_variance_must_be_positive_and_one_per_dimension(noise, message):
    """``noise`` is one variance or a flat vector of one per dimension, each > 0 and finite:
    one bad dimension is enough to refuse it, and a (1, D) matrix is not a vector."""
    demos, times = dataset(np.random.default_rng(7), n=3)
    with pytest.raises(ValueError, match=message):
        IntentionModel(n_basis=5, noise=noise, n_durations=8).fit(demos, times)


def test_speed_components_split_by_recording_length_whatever_the_sampling_rate():
    """The components group a task's demonstrations by quantiles of their log recording
    length: a recording sampled at 4 Hz that lasts 1.0 s is among the long ones, though its
    last-but-one sample (0.75 s) comes before every sample of the 0.9 s ones at 100 Hz."""
    rng = np.random.default_rng(8)
    lengths, steps = [0.9, 0.95, 1.0, 1.1], [0.01, 0.01, 0.25, 0.01]
    demos, times = {}, {}
    for k in ("a", "b"):
        pairs = [reach(GOALS[k], d, dt=s, rng=rng) for d, s in zip(lengths, steps, strict=True)]
        times[k], demos[k] = [p[0] for p in pairs], [p[1] for p in pairs]
    model = IntentionModel(
        n_basis=4, noise=1e-4, n_durations=8, onset_threshold=None, n_components=2,
        min_component_demos=2,
    ).fit(demos, times)  # fmt: skip
    for k in ("a", "b"):
        np.testing.assert_allclose(np.sort(model.promps_[f"{k}|0"].durations_), [0.9, 0.95])
        np.testing.assert_allclose(np.sort(model.promps_[f"{k}|1"].durations_), [1.0, 1.1])


def test_the_adaptive_search_refines_the_gap_before_the_longest_candidate():
    """The last candidate is a coarse one: when it is the best, the gap before it is refined
    too, so a slow reach gets the exhaustive duration posterior near the longest candidate."""
    rng = np.random.default_rng(18)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=12).fit(demos, times)
    t, y = reach(GOALS["c"], 2.0, onset=0.2, rng=rng)
    ref = model.recognise(t[:85], y[:85]).durations["c"].log_posterior
    assert np.argmax(ref) >= 10 and ref[11] > ref[8] + 1.0  # the coarse pass: 0, 4, 8 and 11
    model.grid_search, model.adaptive_stride, model.adaptive_margin = "adaptive", 4, 0.0
    got = model.recognise(t[:85], y[:85]).durations["c"].log_posterior
    np.testing.assert_allclose(got[8:], ref[8:], rtol=0, atol=1e-6)
