"""Save/load keeps the whole model state, and damaged files are refused clearly.

Audit items B6 (a known duration and the grid-search settings survive a round trip;
``save_model`` refuses other objects with a TypeError) and B7 (``load_model`` raises a
ValueError naming the file, what it expected and what it found, and never returns a partly
loaded model).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from model_files import CFG, assert_refused, edit_array, rewrite, set_meta
from synthetic_reaches import GOALS, dataset, reach

from predictor.ensemble import PooledModel
from predictor.promp import NotFittedError, ProMP
from predictor.recognition import IntentionModel
from predictor.serialization import VERSION, load_model, save_model


@pytest.fixture(scope="module")
def model() -> IntentionModel:
    demos, times = dataset(np.random.default_rng(0), n=4)
    return IntentionModel(**CFG).fit(demos, times)


@pytest.fixture(scope="module")
def block() -> tuple[np.ndarray, np.ndarray]:
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=np.random.default_rng(1))
    return t[:45], y[:45]


@pytest.fixture
def saved(model, tmp_path) -> Path:
    return save_model(model, tmp_path / "model.npz")


def assert_same_predictions(a: IntentionModel, b: IntentionModel, block) -> None:
    """Exactly the same log evidences, posteriors, durations and predicted means."""
    t, y = block
    ra, rb = a.recognise(t, y), b.recognise(t, y)
    np.testing.assert_array_equal(ra.log_evidence, rb.log_evidence)
    np.testing.assert_array_equal(ra.posterior, rb.posterior)
    pa, pb = a.predict(t, y), b.predict(t, y)
    assert pa.end_time == pb.end_time
    np.testing.assert_array_equal(pa.mean, pb.mean)
    np.testing.assert_array_equal(pa.cov, pb.cov)


def _drop(key: str) -> Callable[[dict], None]:
    def drop(meta: dict) -> None:
        del meta[key]

    return drop


# ---------------------------------------------------------------------- B6: state kept
@pytest.mark.parametrize("duration_prior", [True, False])
def test_known_duration_round_trip(model, block, tmp_path, duration_prior):
    told = model.with_known_duration(0.8, duration_prior=duration_prior)
    loaded = load_model(save_model(told, tmp_path / "told.npz"))
    assert loaded.__dict__["_known_duration"] is duration_prior
    np.testing.assert_array_equal(loaded.grid_, [0.8])
    assert_same_predictions(told, loaded, block)
    # the loaded copy refits into an ordinary model, as the original does
    assert "_known_duration" not in load_model(save_model(model, tmp_path / "m.npz")).__dict__


def test_known_duration_prior_term_survives(model, block, tmp_path):
    """With the prior, the evidence keeps log p(T | task): it differs from without it."""
    t, y = block
    with_prior = load_model(save_model(model.with_known_duration(0.8), tmp_path / "a.npz"))
    without = model.with_known_duration(0.8, duration_prior=False)
    gap = with_prior.recognise(t, y).log_evidence - without.recognise(t, y).log_evidence
    assert np.max(np.abs(gap)) > 1e-3


def test_grid_search_settings_round_trip(model, block, tmp_path):
    demos, times = dataset(np.random.default_rng(0), n=4)
    tuned = IntentionModel(**CFG).fit(demos, times)
    tuned.grid_search, tuned.adaptive_stride, tuned.adaptive_margin = "adaptive", 2, 1.5
    loaded = load_model(save_model(tuned, tmp_path / "tuned.npz"))
    assert (loaded.grid_search, loaded.adaptive_stride, loaded.adaptive_margin) == (
        "adaptive",
        2,
        1.5,
    )
    assert_same_predictions(tuned, loaded, block)
    # the settings matter here: the exhaustive grid (what a lost setting gives) differs
    t, y = block
    assert not np.allclose(
        model.recognise(t, y).log_evidence, loaded.recognise(t, y).log_evidence, rtol=0, atol=1e-5
    )
    # class defaults are not turned into instance settings
    plain = load_model(save_model(model, tmp_path / "plain.npz"))
    assert not {"grid_search", "adaptive_stride", "adaptive_margin"} & set(plain.__dict__)


def test_version_2_file_loads_with_defaults(model, block, saved, tmp_path):
    def as_version_2(meta):
        assert meta["version"] == VERSION == 3
        meta["version"] = 2
        del meta["known_duration"], meta["settings"]

    def no_starts(arrays):
        for name in [a for a in arrays if a.endswith(("/start_mean", "/start_cov"))]:
            del arrays[name]

    old = load_model(rewrite(saved, tmp_path / "v2.npz", as_version_2, no_starts))
    assert "_known_duration" not in old.__dict__ and old.grid_search == "exhaustive"
    assert "start_mean_" not in old.__dict__  # (an unobserved relative dim is refused)
    assert_same_predictions(model, old, block)
    with pytest.raises(ValueError, match="missing array 'task0/start_mean'"):
        load_model(rewrite(saved, tmp_path / "v3.npz", None, no_starts))


def test_version_3_keys_are_required(saved, tmp_path):
    path = rewrite(saved, tmp_path / "bad.npz", _drop("settings"))
    with pytest.raises(ValueError, match=r"missing keys \['settings'\]"):
        load_model(path)


def test_save_refuses_other_objects_with_a_type_error(tmp_path):
    with pytest.raises(TypeError, match="can save a ProMP or an IntentionModel .*got PooledModel"):
        save_model(PooledModel([CFG]), tmp_path / "pool.npz")  # checked before fitted-ness

    class Sub(IntentionModel):
        pass

    with pytest.raises(TypeError, match="got Sub"):
        save_model(Sub(), tmp_path / "sub.npz")
    with pytest.raises(NotFittedError):
        save_model(IntentionModel(), tmp_path / "unfitted.npz")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "attr, value, pattern",
    [("grid_search", "coarse", "setting 'grid_search': expected 'exhaustive' or 'adaptive'"),
     ("adaptive_stride", 0, "setting 'adaptive_stride': expected an integer >= 1, got 0"),
     ("onset_prior", 1, "parameter 'onset_prior': expected true or false, got 1")],
)  # fmt: skip
def test_save_refuses_what_load_would_refuse(tmp_path, attr, value, pattern):
    demos, times = dataset(np.random.default_rng(0), n=4)
    bad = IntentionModel(**CFG).fit(demos, times)
    setattr(bad, attr, value)
    with pytest.raises(ValueError, match=pattern):
        save_model(bad, tmp_path / "bad.npz")
    assert not list(tmp_path.iterdir())


def test_numpy_valued_parameters_round_trip(block, tmp_path):
    demos, times = dataset(np.random.default_rng(0), n=4)
    model = IntentionModel(**CFG, recognition_dims=[np.int64(0), np.int64(1)]).fit(demos, times)
    model.noise = np.full(3, 1e-4)
    model.adaptive_margin = np.float64(5.0)
    loaded = load_model(save_model(model, tmp_path / "np.npz"))
    assert loaded.recognition_dims == [0, 1] and loaded.noise == [1e-4] * 3
    assert_same_predictions(model, loaded, block)


# ---------------------------------------------------------------------- B7: damaged files


def _param(key: str, value: object) -> Callable[[dict], None]:
    return lambda m: m["params"].__setitem__(key, value)


def _asymmetric(c: np.ndarray) -> np.ndarray:
    c = c.copy()
    c[0, 1] += 0.1 * np.abs(c).max()
    return c


def _log_weights(m: dict) -> None:
    m["component_log_weights"] = [-0.5] * len(m["components"])


# name -> (meta edit, arrays edit, pattern the message must hold)
DAMAGED = {
    "meta without class": (_drop("class"), None, r"'class': expected one of .*got None"),
    "meta a JSON list": (lambda m: [1, 2], None, "expected a JSON object, got a JSON array"),
    "meta without params": (_drop("params"), None, r"missing keys \['params'\]"),
    "unknown meta key": (set_meta("extra", 1), None, r"unknown keys \['extra'\]"),
    "unknown param": (_param("bogus", 1), None, r"unknown IntentionModel parameters \['bogus'\]"),
    "bad param": (_param("duration_method", "foo"), None, "'duration_method': expected one of"),
    "bad bool param": (_param("onset_prior", 1), None, "'onset_prior': expected true or false"),
    "noise param length": (_param("noise", [1e-4] * 2), None, "'noise'.*got shape \\(2,\\)"),
    "dims out of range": (
        _param("recognition_dims", [0, 7]),
        None,
        r"parameter: recognition_dims must be distinct dimension indices in \[0, 3\) .*\[0, 7\]",
    ),
    "n_dims wrong": (
        set_meta("n_dims", 2),
        None,
        r"expected shape \(12,\) \(n_basis 6 x n_dims 2\)",
    ),
    "tasks short": (
        lambda m: m.__setitem__("tasks", m["tasks"][:2]),
        None,
        r"'tasks': expected the tasks of the components \['a', 'b', 'c'\], got \['a', 'b'\]",
    ),
    "components short": (
        lambda m: m.update(
            components=m["components"][:2],
            component_tasks=m["component_tasks"][:2],
            component_log_weights=m["component_log_weights"][:2],
            tasks=m["tasks"][:2],
        ),
        None,
        r"unexpected arrays \['task2/.*meta lists 2 units",
    ),
    "component tasks length": (
        lambda m: m.update(component_tasks=m["component_tasks"][:-1]),
        None,
        r"expected one task per component \(3\), got 2",
    ),
    "log weights": (_log_weights, None, "expected the shares of task 'a'.*sum to 1"),
    "known duration type": (
        set_meta("known_duration", "yes"),
        None,
        "expected null, true or false",
    ),
    "known duration grid": (set_meta("known_duration", True), None, "one known duration.*got 15"),
    "bad setting": (
        lambda m: m["settings"].__setitem__("grid_search", "coarse"),
        None,
        "'grid_search': expected 'exhaustive' or 'adaptive', got 'coarse'",
    ),
    "missing grid": (None, lambda a: a.pop("grid"), "missing array 'grid'"),
    "missing cov": (None, lambda a: a.pop("task1/weight_cov"), "missing array 'task1/weight_cov'"),
    "non-PD cov": (
        None,
        edit_array("task0/weight_cov", np.negative),
        "'task0/weight_cov': expected a positive definite covariance, got smallest eigenvalue",
    ),
    "asymmetric cov": (
        None,
        edit_array("task1/weight_cov", _asymmetric),
        "'task1/weight_cov': expected a symmetric covariance",
    ),
    "short mean": (
        None,
        edit_array("task0/weight_mean", lambda w: w[:5]),
        r"'task0/weight_mean': expected shape \(18,\) \(n_basis 6 x n_dims 3\), got \(5,\)",
    ),
    "NaN mean": (
        None,
        edit_array("task0/weight_mean", lambda w: w * np.nan),
        "'task0/weight_mean': expected finite values, got 18 NaN or infinite of 18",
    ),
    "inf grid": (
        None,
        edit_array("grid", lambda g: np.r_[g[:-1], np.inf]),
        "'grid': expected finite values, got 1 NaN",
    ),
    "unsorted grid": (None, edit_array("grid", lambda g: g[::-1]), "'grid': expected increasing"),
    "NaN train": (
        None,
        edit_array(
            "task2/train_y", lambda y: np.where(np.arange(y.shape[0])[:, None] == 3, np.nan, y)
        ),
        "'task2/train_y': expected finite values, got 3 NaN",
    ),
    "train lengths": (
        None,
        edit_array("task0/train_len", lambda n: n + 1),
        r"'task0/train_y': expected shape \(\d+, 3\), got",
    ),
    "prior 3 values": (
        None,
        edit_array("task0/prior", lambda p: p[:3]),
        r"'task0/prior': expected 6 values \(the model's joint onset/duration prior.*got shape",
    ),
    "prior 2 values": (
        None,
        edit_array("task1/prior", lambda p: p[:2]),
        r"'task1/prior': expected 6 values .*got shape \(2,\)",
    ),
    "prior cov": (
        None,
        edit_array("task0/prior", lambda p: np.r_[p[:2], -1.0, 0.0, 0.0, 1.0]),
        "'task0/prior': expected a positive definite covariance",
    ),
    "noise length": (
        None,
        edit_array("task0/noise", lambda v: v[:2]),
        r"'task0/noise': expected shape \(3,\) \(n_dims 3\), got \(2,\)",
    ),
    "negative durations": (
        None,
        edit_array("task1/durations", np.negative),
        "'task1/durations': expected durations > 0",
    ),
    "weights rows": (
        None,
        edit_array("task0/weights", lambda w: w[:-1]),
        r"'task0/durations': expected shape \(3,\), got \(4,\)",
    ),
    "integer lengths": (
        None,
        edit_array("task0/train_len", lambda n: n.astype(float)),
        "'task0/train_len': expected integers, got dtype float64",
    ),
    "extra array": (None, lambda a: a.__setitem__("task9/prior", np.zeros(2)), "unexpected arr"),
}


@pytest.mark.parametrize("case", list(DAMAGED))
def test_damaged_file_is_refused(saved, tmp_path, case):
    assert_refused(saved, tmp_path / "damaged.npz", *DAMAGED[case])


@pytest.mark.parametrize(
    "content, pattern",
    [(lambda raw: raw[: len(raw) // 2], "could not read it .BadZipFile"),
     (lambda raw: b"", "got an empty file"),
     (lambda raw: b"hello, not a model", "not a zip archive .starts b'hello, n'"),
     (lambda raw: raw[:30] + b"\0" * 40 + raw[70:], "could not read"),
     (lambda raw: b"\x93NUMPY" + raw, "got a single .npy array")],
    ids=["truncated", "empty", "text", "corrupt", "npy"],
)  # fmt: skip
def test_unreadable_file_is_refused(saved, tmp_path, content, pattern):
    path = tmp_path / "bad.npz"
    path.write_bytes(content(saved.read_bytes()))
    with pytest.raises(ValueError, match=re.escape(str(path)) + ": expected a predictor-model"):
        load_model(path)
    with pytest.raises(ValueError, match=pattern):
        load_model(path)


@pytest.mark.parametrize(
    "meta_array, pattern",
    [(np.array(1), "meta: expected a JSON string, got an array of dtype int64"),
     (np.array("not json"), "got invalid JSON"),
     (np.array(json.dumps({"format": "other"})), "expected format 'predictor-model', got 'other'"),
     (np.array(json.dumps({"format": "predictor-model", "version": True})),
      "unsupported predictor-model version True")],
    ids=["not a string", "not JSON", "other format", "boolean version"],
)  # fmt: skip
def test_bad_meta_is_refused(saved, tmp_path, meta_array, pattern):
    raw = dict(np.load(saved, allow_pickle=False))
    raw["meta"] = meta_array
    np.savez(tmp_path / "bad.npz", **raw)
    with pytest.raises(ValueError, match=pattern):
        load_model(tmp_path / "bad.npz")
    del raw["meta"]
    np.savez(tmp_path / "no_meta.npz", **raw)
    with pytest.raises(ValueError, match="with a 'meta' array, found arrays"):
        load_model(tmp_path / "no_meta.npz")


def test_damaged_promp_file_is_refused(tmp_path):
    rng = np.random.default_rng(3)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    path = save_model(ProMP(n_basis=5).fit(demos), tmp_path / "p.npz")
    cases = {
        "cov": (
            None,
            edit_array("weight_cov", np.negative),
            "'weight_cov': expected a positive def",
        ),
        "nan": (None, edit_array("noise", lambda v: v * np.nan), "'noise': expected finite values"),
        "param": (_param("ridge", -1.0), None, "'ridge': expected a finite number >= 0"),
        "noise param": (_param("noise", [1.0, 2.0]), None, "'noise': expected one variance or 1"),
        "shape": (
            None,
            edit_array("weights", lambda w: w[:, :3]),
            r"'weights': expected shape \(N, 5\)",
        ),
    }
    for meta, arrays, pattern in cases.values():
        bad = rewrite(path, tmp_path / "bad.npz", meta, arrays)
        with pytest.raises(ValueError, match=re.escape(str(bad)) + ": .*" + pattern):
            load_model(bad)


def test_failed_load_changes_nothing(tmp_path):
    """A file refused late (after valid settings) leaves the class defaults as they were."""
    demos, times = dataset(np.random.default_rng(0), n=4)
    tuned = IntentionModel(**CFG).fit(demos, times)
    tuned.grid_search, tuned.adaptive_stride = "adaptive", 5
    path = save_model(tuned, tmp_path / "tuned.npz")
    bad = rewrite(
        path, tmp_path / "bad.npz", arrays=edit_array("task2/weight_mean", lambda w: w[:1])
    )
    with pytest.raises(ValueError, match="task2/weight_mean"):
        load_model(bad)
    assert (IntentionModel.grid_search, IntentionModel.adaptive_stride) == ("exhaustive", 3)
    assert load_model(path).adaptive_stride == 5  # the intact file still loads
