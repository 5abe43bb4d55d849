"""Model files (format ``predictor-model``): bit-exact round trips, older versions, bad values.

``save_model`` then ``load_model`` must give back every fitted array bit for bit and every
parameter as it was; version 1 and 2 files load with the defaults for what they do not hold;
the keys of a version are required from that version on; and a parameter value outside what
the format allows is refused with a ValueError naming the file, the parameter and the value.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from model_files import CFG, rewrite
from synthetic_reaches import GOALS, dataset, reach

from predictor.duration import OnsetDurationPrior
from predictor.promp import ProMP
from predictor.recognition import IntentionModel
from predictor.serialization import load_model, save_model

PROMP_ARRAYS = ("weight_mean_", "weight_cov_", "noise_", "durations_", "onsets_", "weights_")


@pytest.fixture(scope="module")
def demos():
    return dataset(np.random.default_rng(0), n=4)


@pytest.fixture(scope="module")
def model(demos) -> IntentionModel:
    return IntentionModel(**CFG).fit(*demos)


def _assert_same_array(a, b, name):
    assert type(a) is type(b), name
    assert a.dtype == b.dtype and a.shape == b.shape, name
    np.testing.assert_array_equal(a, b, err_msg=name)


def _assert_same_promp(a: ProMP, b: ProMP, params=("n_basis", "width", "layout", "prior_strength")):
    for name in PROMP_ARRAYS + ("end_dwells_",):
        _assert_same_array(getattr(a, name), getattr(b, name), name)
    assert (a.n_dims_, a.n_demos_) == (b.n_dims_, b.n_demos_)
    for name in params:
        assert getattr(a, name) == getattr(b, name), name


def _assert_same_model(a: IntentionModel, b: IntentionModel):
    assert a.tasks_ == b.tasks_ and a.components_ == b.components_
    assert a.component_task_ == b.component_task_
    assert a.component_log_weight_ == b.component_log_weight_
    _assert_same_array(a.grid_, b.grid_, "grid_")
    assert a.n_dims_ == b.n_dims_
    assert a.end_dwell_ratio_ == b.end_dwell_ratio_  # per unit and, pooled, per task
    for unit in a.components_:
        _assert_same_promp(a.promps_[unit], b.promps_[unit])
        pa, pb = a.duration_priors_[unit], b.duration_priors_[unit]
        assert type(pa) is type(pb)
        if isinstance(pa, OnsetDurationPrior):
            np.testing.assert_array_equal(pa.mean, pb.mean)
            np.testing.assert_array_equal(pa.cov, pb.cov)
        else:
            assert (pa.mu, pa.sigma) == (pb.mu, pb.sigma)
        (ya, ta), (yb, tb) = a.train_[unit], b.train_[unit]
        assert len(ya) == len(yb)
        for i in range(len(ya)):
            _assert_same_array(ya[i], yb[i], f"train y {unit} {i}")
            _assert_same_array(ta[i], tb[i], f"train t {unit} {i}")
        assert a.end_dwell_ratio_[unit] == b.end_dwell_ratio_[unit]
        _assert_same_array(a.start_mean_[unit], b.start_mean_[unit], "start_mean_")
        _assert_same_array(a.start_cov_[unit], b.start_cov_[unit], "start_cov_")


def _block():
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=np.random.default_rng(1))
    return t[:45], y[:45]


def _assert_same_predictions(a: IntentionModel, b: IntentionModel):
    t, y = _block()
    np.testing.assert_array_equal(a.recognise(t, y).log_evidence, b.recognise(t, y).log_evidence)
    pa, pb = a.predict(t, y), b.predict(t, y)
    assert pa.task == pb.task and pa.end_time == pb.end_time
    np.testing.assert_array_equal(pa.mean, pb.mean)
    np.testing.assert_array_equal(pa.cov, pb.cov)


# ---------------------------------------------------------------------- bit-exact round trips
def test_intention_model_round_trip_is_bit_exact(model, tmp_path):
    loaded = load_model(save_model(model, tmp_path / "m.npz"))
    assert type(loaded) is IntentionModel
    _assert_same_model(model, loaded)
    for name in ("onset_threshold", "n_components", "duration_method", "noise"):
        assert getattr(loaded, name) == getattr(model, name), name
    assert list(loaded.onset_dims) == list(model.onset_dims)  # a JSON list for a tuple
    _assert_same_predictions(model, loaded)
    # saving the loaded model again gives the same arrays
    again = dict(np.load(save_model(loaded, tmp_path / "again.npz"), allow_pickle=False))
    first = dict(np.load(tmp_path / "m.npz", allow_pickle=False))
    assert sorted(again) == sorted(first)
    for name in first:
        np.testing.assert_array_equal(again[name], first[name], err_msg=name)


def test_model_with_several_components_and_a_log_normal_prior(demos, tmp_path):
    """Several units per task (their log weights kept), the 2-value log-normal prior and
    the end dwells measured with an arrival threshold."""
    cfg = dict(CFG, n_components=2, min_component_demos=2, onset_threshold=None,
               arrival_threshold=0.005)  # fmt: skip
    model = IntentionModel(**cfg).fit(*demos)
    assert len(model.components_) > len(model.tasks_)
    assert any(np.any(model.promps_[u].end_dwells_ > 0) for u in model.components_)
    loaded = load_model(save_model(model, tmp_path / "mix.npz"))
    _assert_same_model(model, loaded)
    _assert_same_predictions(model, loaded)


def test_promp_round_trip_is_bit_exact_with_quaternion_dims(tmp_path):
    """A ProMP with quaternion dims keeps its hemisphere reference; boundary values of ridge
    and min_noise (0, allowed by the format, given as integers) survive."""
    rng = np.random.default_rng(4)
    base = np.array([0.1443, -0.0387, 0.5950, -0.7897])
    demos = []
    for _ in range(4):
        s = np.linspace(0, 1, 40)[:, None]
        q = base + 0.05 * s * rng.standard_normal(4)
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        demos.append(np.hstack([0.1 * s * (1 + 0.1 * rng.standard_normal()), q]))
    p = ProMP(n_basis=5, quaternion_dims=[1, 2, 3, 4], ridge=0, min_noise=0).fit(demos)
    q = load_model(save_model(p, tmp_path / "p.npz"))
    assert type(q) is ProMP
    _assert_same_promp(p, q, params=("n_basis", "width", "layout", "ridge", "prior_strength",
                                     "noise", "min_noise", "quaternion_dims"))  # fmt: skip
    _assert_same_array(p.quaternion_reference_, q.quaternion_reference_, "quaternion_reference_")
    z = np.linspace(0, 1, 7)
    np.testing.assert_array_equal(q.mean_trajectory(z), p.mean_trajectory(z))
    np.testing.assert_array_equal(q.cov_trajectory(z), p.cov_trajectory(z))


def test_model_of_a_single_task_round_trip(demos, tmp_path):
    only = ({"a": demos[0]["a"]}, {"a": demos[1]["a"]})
    model = IntentionModel(**CFG).fit(*only)
    loaded = load_model(save_model(model, tmp_path / "one.npz"))
    assert loaded.tasks_ == ("a",)
    _assert_same_model(model, loaded)


def test_boundary_parameter_values_load(demos, tmp_path):
    """The smallest values the format allows load back unchanged."""
    cfg = dict(CFG, n_basis=2, n_durations=2, max_dwell=0, recognition_dims=[0],
               duration_dims=[2], onset_offsets=[0.0], min_component_demos=2)  # fmt: skip
    model = IntentionModel(**cfg).fit(*demos)
    model.adaptive_stride, model.adaptive_margin = 1, 0.0
    loaded = load_model(save_model(model, tmp_path / "edge.npz"))
    for name, value in cfg.items():
        assert getattr(loaded, name) == value, name
    assert (loaded.adaptive_stride, loaded.adaptive_margin) == (1, 0.0)
    _assert_same_model(model, loaded)


# ---------------------------------------------------------------------- older versions
def _as_version_1(meta):
    meta["version"] = 1
    for key in ("components", "component_tasks", "component_log_weights", "known_duration",
                "settings"):  # fmt: skip
        del meta[key]


def _no_starts(arrays):
    for name in [a for a in arrays if a.endswith(("/start_mean", "/start_cov"))]:
        del arrays[name]


def test_version_1_file_has_one_unit_per_task(model, tmp_path):
    """Version 1 files have no components: unit k is task k, named as the task."""
    path = rewrite(save_model(model, tmp_path / "m.npz"), tmp_path / "v1.npz", _as_version_1,
                    _no_starts)  # fmt: skip
    old = load_model(path)
    assert old.tasks_ == model.tasks_ and old.components_ == model.tasks_
    assert old.component_task_ == {t: t for t in model.tasks_}
    assert old.component_log_weight_ == {t: 0.0 for t in model.tasks_}
    assert "start_mean_" not in old.__dict__
    for task in model.tasks_:
        _assert_same_promp(model.promps_[task], old.promps_[task])
    _assert_same_predictions(model, old)


@pytest.mark.parametrize(
    ("version", "key"),
    [(1, "params"), (1, "n_dims"), (1, "tasks"), (2, "components"), (2, "component_tasks"),
     (2, "component_log_weights"), (3, "known_duration"), (3, "settings")],
)  # fmt: skip
def test_keys_of_a_version_are_required_from_it_on(model, tmp_path, version, key):
    def edit(meta):
        if version == 1:
            _as_version_1(meta)
        elif version == 2:
            meta["version"] = 2
            del meta["known_duration"], meta["settings"]
        del meta[key]

    path = rewrite(save_model(model, tmp_path / "m.npz"), tmp_path / "bad.npz", edit,
                    _no_starts if version < 3 else None)  # fmt: skip
    with pytest.raises(ValueError, match=re.escape(f"missing keys ['{key}']")):
        load_model(path)


def test_promp_files_do_not_need_tasks(tmp_path):
    """``tasks`` is optional in a ProMP file; ``params`` and ``n_dims`` are not."""
    rng = np.random.default_rng(5)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    path = save_model(ProMP(n_basis=5).fit(demos), tmp_path / "p.npz")
    loaded = load_model(rewrite(path, tmp_path / "nt.npz", lambda m: m.__delitem__("tasks")))
    assert loaded.n_dims_ == 1
    for key in ("params", "n_dims"):
        with pytest.raises(ValueError, match=re.escape(f"missing keys ['{key}']")):
            load_model(rewrite(path, tmp_path / "bad.npz", lambda m, k=key: m.__delitem__(k)))


# ---------------------------------------------------------------------- parameter values
BAD_PARAMS = [
    ("n_basis", 1), ("n_basis", 6.0), ("n_basis", True),
    ("width", 0), ("width", -1.0), ("width", "wide"),
    ("layout", "random"),
    ("prior_strength", 0), ("prior_strength", float("inf")),
    ("noise", 0.0), ("noise", [1e-4, 1e-4, 0.0]), ("noise", {}), ("noise", "x"),
    ("noise_inflation", 0.0),
    ("duration_method", "guess"),
    ("n_durations", 1), ("n_durations", 15.5),
    ("onset_threshold", 0.0),
    ("onset_dims", [0, 1.5]), ("onset_dims", [0.5]), ("onset_dims", "012"), ("onset_dims", {}),
    ("max_dwell", -1), ("max_dwell", 2.5),
    ("recognition_dims", []), ("recognition_dims", [0, -1]), ("recognition_dims", [0.5]),
    ("recognition_dims", [True]), ("recognition_dims", "01"),
    ("duration_dims", [-2]),
    ("point_estimate", "median"),
    ("onset_prior", 1), ("relative_to_start", None), ("onset_evidence", "no"),
    ("survival_evidence", 0),
    ("onset_offsets", []), ("onset_offsets", [0.0, float("nan")]), ("onset_offsets", ["a"]),
    ("onset_offsets", 0.1), ("onset_offsets", [float("inf")]),
    ("noise_time_constant", 0.0),
    ("arrival_threshold", -0.01),
    ("n_components", 0), ("n_components", True),
    ("min_component_demos", 1),
]  # fmt: skip


@pytest.mark.parametrize(("name", "value"), BAD_PARAMS, ids=[f"{n}={v!r}" for n, v in BAD_PARAMS])
def test_invalid_parameter_is_refused_by_name(model, tmp_path, name, value):
    """The message names the file and the parameter (what was expected, what was found)."""
    saved = save_model(model, tmp_path / "m.npz")
    path = rewrite(saved, tmp_path / "bad.npz", lambda m: m["params"].__setitem__(name, value))
    with pytest.raises(ValueError) as err:
        load_model(path)
    message = str(err.value)
    assert message.startswith(f"{path}: "), message
    assert f"parameter '{name}': expected" in message, message
    assert f"got {value!r}" in message, message


BAD_SETTINGS = [("adaptive_stride", 0), ("adaptive_stride", 1.5), ("adaptive_margin", -0.5),
                ("adaptive_margin", float("nan")), ("adaptive_margin", "wide")]  # fmt: skip


@pytest.mark.parametrize(("name", "value"), BAD_SETTINGS)
def test_invalid_setting_is_refused_by_name(model, tmp_path, name, value):
    saved = save_model(model, tmp_path / "m.npz")
    path = rewrite(saved, tmp_path / "bad.npz", lambda m: m["settings"].__setitem__(name, value))
    with pytest.raises(ValueError, match=re.escape(f"setting '{name}': expected")):
        load_model(path)


BAD_PROMP_PARAMS = [("ridge", -1e-6), ("ridge", float("nan")), ("min_noise", -1.0),
                    ("noise", -1.0), ("noise", [1e-4, -1e-4]), ("quaternion_dims", [])]  # fmt: skip


@pytest.mark.parametrize(("name", "value"), BAD_PROMP_PARAMS)
def test_invalid_promp_parameter_is_refused_by_name(tmp_path, name, value):
    rng = np.random.default_rng(6)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    saved = save_model(ProMP(n_basis=5).fit(demos), tmp_path / "p.npz")
    path = rewrite(saved, tmp_path / "bad.npz", lambda m: m["params"].__setitem__(name, value))
    with pytest.raises(ValueError, match=re.escape(f"ProMP parameter '{name}': expected")):
        load_model(path)
