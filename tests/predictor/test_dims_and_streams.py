"""How the observed dims and the stream's length are handled (issue 4, items 6-8, bad input).

The same dimensions give the same answer however they are written; an unobserved relative
dimension is predicted in absolute coordinates; the online predictor refuses what the batch
methods refuse, before changing its state.
"""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.online import IntentionPredictor
from predictor.recognition import IntentionModel
from predictor.serialization import load_model, save_model


@pytest.fixture(scope="module")
def data():
    return dataset(np.random.default_rng(11), n=5)


def _posterior(data, **dims):
    demos, times = data
    model = IntentionModel(n_basis=8, noise=1e-5, **dims).fit(demos, times)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=np.random.default_rng(1))
    return model.recognise(t[:45], y[:45])


@pytest.mark.parametrize(
    "dims",
    [
        {"recognition_dims": (0, 1), "duration_dims": [0, 1]},
        {"recognition_dims": np.array([0, 1]), "duration_dims": np.array([0, 1])},
        {"recognition_dims": [0, 1], "duration_dims": None},
    ],
)
def test_equal_recognition_and_duration_dims_however_written(data, dims):
    ref = _posterior(data, recognition_dims=(0, 1))
    rec = _posterior(data, **dims)
    np.testing.assert_array_equal(rec.log_evidence, ref.log_evidence)


def test_dims_spelled_out_equal_the_default(data):
    ref = _posterior(data)
    for dims in ({"duration_dims": (0, 1, 2)}, {"recognition_dims": [0, 1, 2]}):
        np.testing.assert_array_equal(_posterior(data, **dims).log_evidence, ref.log_evidence)
    # negative control: other duration dims do change the evidence
    assert not np.allclose(_posterior(data, duration_dims=(0,)).log_evidence, ref.log_evidence)


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"onset_dims": (5,)}, "onset_dims must be distinct dimension indices in \\[0, 3\\)"),
        ({"onset_dims": (-1,)}, "onset_dims"),
        ({"onset_dims": ()}, "onset_dims"),
        ({"recognition_dims": (0, 3)}, "recognition_dims .* got \\[0, 3\\]"),
        ({"duration_dims": (1, 1)}, "duration_dims"),
        ({"recognition_dims": (0.5,)}, "recognition_dims must be a sequence of dimension"),
        ({"n_durations": 2.5}, "n_durations must be an integer >= 2, got 2.5"),
        ({"onset_offsets": (0.0, np.nan)}, "onset_offsets must be None or a sequence of finite"),
    ],
)
def test_fit_refuses_dims_and_grids_the_data_cannot_have(data, params, match):
    demos, times = data
    model = IntentionModel(n_basis=6, **params)
    with pytest.raises(ValueError, match=match):
        model.fit(demos, times)
    assert not hasattr(model, "promps_")


def test_default_onset_dims_keep_the_dims_a_smaller_model_has():
    t = np.linspace(0, 1, 60)
    demos = {k: [np.c_[t * s, -t * s] for s in (0.9, 1.0, 1.1)] for k in ("a", "b")}
    demos["b"] = [-y for y in demos["b"]]
    model = IntentionModel(n_basis=5, noise=1e-4).fit(demos, dt=0.01)
    assert model._onset_dims(model.n_dims_) == [0, 1]


def _offset_data(rng, n=6):
    """Reaches whose start points vary around (0.3, -0.2, 0.5)."""
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(n):
            t, y = reach(np.asarray(g) * (1 + 0.03 * rng.standard_normal(3)), 0.8, 0.2, rng=rng)
            start = np.array([0.3, -0.2, 0.5]) + 0.01 * rng.standard_normal(3)
            demos[k].append(y + start)
            times[k].append(t)
    return demos, times


def test_an_unobserved_relative_dim_is_predicted_in_absolute_coordinates(tmp_path):
    rng = np.random.default_rng(5)
    demos, times = _offset_data(rng)
    model = IntentionModel(n_basis=8, noise=1e-5).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    y = y + np.array([0.3, -0.2, 0.5])
    n = 50
    full = model.predict(t[:n], y[:n])
    part = model.predict(t[:n], y[:n, :2], dims=[0, 1], task=full.task)
    # z was never observed: its start comes from the training start points
    starts = np.stack([d[0] for d in demos[full.task]])
    assert abs(part.goal_mean[2] - y[-1, 2]) < 0.02
    assert abs(part.goal_mean[2] - full.goal_mean[2]) < 0.02
    assert part.goal_cov[2, 2] >= starts[:, 2].var(ddof=1) * (1 - 1e-9)
    np.testing.assert_allclose(model.start_mean_[full.task], starts.mean(axis=0))
    loaded = load_model(save_model(model, tmp_path / "m.npz"))
    again = loaded.predict(t[:n], y[:n, :2], dims=[0, 1], task=full.task)
    np.testing.assert_array_equal(again.goal_mean, part.goal_mean)
    np.testing.assert_array_equal(again.cov, part.cov)
    mix = model.predict_mixture(t[:n], y[:n, :2], dims=[0, 1])
    assert abs(mix.goal_mean[2] - y[-1, 2]) < 0.03
    # a model without learned start points (a file written before them) refuses instead
    del model.start_mean_, model.start_cov_
    with pytest.raises(ValueError, match="no training start points"):
        model.predict(t[:n], y[:n, :2], dims=[0, 1])
    np.testing.assert_array_equal(model.predict(t[:n], y[:n]).goal_mean, full.goal_mean)


@pytest.fixture(scope="module")
def model(data):
    demos, times = data
    return IntentionModel(n_basis=8, noise=1e-5).fit(demos, times)


def test_online_refuses_a_stream_longer_than_the_batch_accepts(model):
    longest = model.longest_block()
    t = np.arange(0.0, longest + 0.05, 0.01)
    y = np.zeros((t.size, 3))
    online = IntentionPredictor(model)
    n_ok = int(np.sum(t - t[0] <= longest))
    for tk, yk in zip(t[:n_ok], y[:n_ok], strict=True):
        online.add(tk, yk)
    assert not online.accepts(t[n_ok])
    gram = online.stats().gram.copy()
    with pytest.raises(ValueError, match="longer than any training demonstration"):
        online.add(t[n_ok], y[n_ok])
    with pytest.raises(ValueError, match="longer than any training demonstration"):
        model.recognise(t[: n_ok + 1], y[: n_ok + 1])
    # nothing of the refused sample was added
    assert online.stats().n == n_ok
    np.testing.assert_array_equal(online.stats().gram, gram)
    rec = model.recognise(t[:n_ok], y[:n_ok])
    np.testing.assert_allclose(
        model.recognise_from_stats(online.stats()).log_evidence, rec.log_evidence, rtol=1e-9
    )


def test_online_refuses_settings_it_cannot_follow(data, model):
    demos, times = data
    with pytest.raises(ValueError, match="dims must be distinct indices in \\[0, 3\\)"):
        IntentionPredictor(model, dims=[0, 5])
    with pytest.raises(ValueError, match="dims must be distinct"):
        IntentionPredictor(model, dims=[1, 1])
    with pytest.raises(ValueError, match="valid methods"):
        IntentionPredictor(model, method="magic")
    onset_xy = IntentionModel(n_basis=6, noise=1e-5, onset_dims=(0, 1)).fit(demos, times)
    with pytest.raises(ValueError, match="onset detection needs the onset dims"):
        IntentionPredictor(onset_xy, dims=[2])
    shifted = IntentionModel(n_basis=6, noise=1e-5, onset_offsets=(-0.02, 0.0, 0.02))
    with pytest.raises(ValueError, match="onset_offsets=None"):
        IntentionPredictor(shifted.fit(demos, times))
