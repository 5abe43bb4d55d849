"""Damaged model files are refused whole, with a message naming what was expected and found.

Complements ``test_serialization_errors.py`` (whose table covers other damages): the meta
object's types, the names and log weights of the units, the value ranges of the stored
arrays (grid, durations, onsets, end dwells, noise, training lengths and times, start
covariances), the duration priors, and the pickle-free promise (object arrays are refused).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from model_files import CFG, assert_refused, edit_array, rewrite, set_meta
from synthetic_reaches import dataset

from predictor.promp import ProMP
from predictor.recognition import IntentionModel
from predictor.serialization import load_model, save_model


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> Path:
    demos, times = dataset(np.random.default_rng(0), n=4)
    model = IntentionModel(**CFG).fit(demos, times)
    return save_model(model, tmp_path_factory.mktemp("model") / "model.npz")


@pytest.fixture(scope="module")
def saved_promp(tmp_path_factory) -> Path:
    rng = np.random.default_rng(3)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    return save_model(ProMP(n_basis=5).fit(demos), tmp_path_factory.mktemp("promp") / "p.npz")


def _at(index, value) -> Callable[[np.ndarray], np.ndarray]:
    def put(a: np.ndarray) -> np.ndarray:
        a[index] = value
        return a

    return put


def _first_demo_only(a: dict) -> None:
    for name in ("weights", "durations", "onsets", "end_dwells"):
        a[f"task0/{name}"] = a[f"task0/{name}"][:1]


def _merge_first_two_lengths(lens: np.ndarray) -> np.ndarray:
    return np.r_[lens[0] + lens[1], lens[2:]]


def _zero_first_length(lens: np.ndarray) -> np.ndarray:
    return np.r_[0, lens[0] + lens[1], lens[2:]]


def _repeat_time_in_demo_1(a: dict) -> None:
    t = np.array(a["task0/train_t"])
    start = int(a["task0/train_len"][0])
    t[start + 2] = t[start + 1]
    a["task0/train_t"] = t


def _asymmetric(c: np.ndarray) -> np.ndarray:
    c[0, 1] += 0.5 * np.abs(c).max()
    return c


# name -> (meta edit, arrays edit, pattern the message must hold after "<path>: ")
DAMAGED = {
    "class a number": (
        set_meta("class", 5),
        None,
        r"meta 'class': expected one of \['Inten.*got 5$",
    ),
    "class unknown": (
        set_meta("class", "Other"),
        None,
        r"meta 'class': expected one of .*'Other'$",
    ),
    "class a list": (
        set_meta("class", ["ProMP"]),
        None,
        r"meta 'class': expected .*got \['ProMP'\]",
    ),
    "params a list": (
        set_meta("params", []),
        None,
        "meta 'params': expected a JSON object, got a JSON array",
    ),  # fmt: skip
    "n_dims zero": (set_meta("n_dims", 0), None, "meta 'n_dims': expected an integer >= 1, got 0"),
    "n_dims a string": (set_meta("n_dims", "3"), None, "meta 'n_dims': expected an integer >= 1"),
    "tasks a string": (
        set_meta("tasks", "abc"),
        None,
        "meta 'tasks': expected a non-empty list of names, got 'abc'",
    ),  # fmt: skip
    "tasks empty": (set_meta("tasks", []), None, r"meta 'tasks': expected a non-empty list"),
    "tasks not names": (
        set_meta("tasks", ["a", 2, "c"]),
        None,
        r"meta 'tasks': expected a non-empty",
    ),
    "components repeated": (
        set_meta("components", ["a", "a", "c"]),
        None,
        r"meta 'components': expected distinct names, got \['a', 'a', 'c'\]",
    ),
    "positive log weight": (
        set_meta("component_log_weights", [0.0, 0.0, 1e-9]),
        None,
        "meta 'component_log_weights': expected 3 finite log weights <= 0",
    ),
    "log weights an object": (
        set_meta("component_log_weights", {"a": 0.0, "b": 0.0, "c": 0.0}),
        None,
        "meta 'component_log_weights': expected 3 finite log weights <= 0",
    ),
    "log weights strings": (
        set_meta("component_log_weights", ["0", "0", "0"]),
        None,
        "meta 'component_log_weights': expected 3 finite log weights <= 0",
    ),
    "settings a list": (set_meta("settings", []), None, "meta 'settings': expected a JSON object"),
    "settings unknown key": (
        lambda m: m["settings"].__setitem__("speed", 1),
        None,
        r"meta 'settings': expected a JSON object with keys among \['grid_search'",
    ),
    "mean with an extra axis": (
        None,
        edit_array("task0/weight_mean", lambda w: w[:, None]),
        r"'task0/weight_mean': expected shape \(18,\) \(n_basis 6 x n_dims 3\), got \(18, 1\)",
    ),
    "cov shape": (
        None,
        edit_array("task1/weight_cov", lambda c: c[:-1, :-1]),
        r"'task1/weight_cov': expected shape \(18, 18\) \(n_basis 6 x n_dims 3\), got \(17, 17\)",
    ),
    "weights columns": (
        None,
        edit_array("task2/weights", lambda w: w[:, :-1]),
        r"'task2/weights': expected shape \(N, 18\) \(n_basis 6 x n_dims 3\), got \(4, 17\)",
    ),
    "negative noise": (
        None,
        edit_array("task0/noise", _at(1, -1e-4)),
        "'task0/noise': expected variances >= 0",
    ),
    "one demonstration": (
        None,
        _first_demo_only,
        "'task0/weights': expected at least 2 demonstrations, got 1",
    ),
    "zero duration": (
        None,
        edit_array("task1/durations", _at(0, 0.0)),
        "'task1/durations': expected durations > 0",
    ),
    "one negative duration": (
        None,
        edit_array("task1/durations", _at(2, -0.5)),
        "'task1/durations': expected durations > 0",
    ),
    "negative onset": (
        None,
        edit_array("task0/onsets", _at(1, -0.01)),
        "'task0/onsets': expected onsets >= 0",
    ),
    "negative end dwell": (
        None,
        edit_array("task2/end_dwells", _at(3, -0.01)),
        "'task2/end_dwells': expected end dwells >= 0",
    ),
    "empty grid": (
        None,
        edit_array("grid", lambda g: g[:0]),
        "'grid': expected increasing durations",
    ),
    "zero in grid": (
        None,
        edit_array("grid", _at(0, 0.0)),
        "'grid': expected increasing durations",
    ),
    "negative in grid": (
        None,
        edit_array("grid", _at(0, -1e-3)),
        "'grid': expected increasing durations > 0",
    ),
    "repeated grid value": (
        None,
        edit_array("grid", lambda g: np.r_[g[:1], g[:-1]]),
        "'grid': expected increasing durations > 0",
    ),
    "train lengths merged": (
        None,
        edit_array("task0/train_len", _merge_first_two_lengths),
        r"'task0/train_len': expected the lengths \(>= 1\) of the 4 training demonstrations",
    ),
    "train length zero": (
        None,
        edit_array("task1/train_len", _zero_first_length),
        r"'task1/train_len': expected the lengths \(>= 1\) of the 4 training demonstrations",
    ),
    "train times repeated": (
        None,
        _repeat_time_in_demo_1,
        "'task0/train_t': expected increasing times in demonstration 1",
    ),
    "start cov negative": (
        None,
        edit_array("task0/start_cov", np.negative),
        "'task0/start_cov': expected a symmetric positive semi-definite covariance",
    ),
    "start cov one negative eigenvalue": (
        None,
        edit_array("task1/start_cov", lambda c: np.diag([-1e-3, 1e-3, 1e-3])),
        "'task1/start_cov': expected a symmetric positive semi-definite covariance",
    ),
    "start cov asymmetric": (
        None,
        edit_array("task2/start_cov", _asymmetric),
        "'task2/start_cov': expected a symmetric positive semi-definite covariance",
    ),
}


@pytest.mark.parametrize("case", list(DAMAGED))
def test_damaged_file_is_refused(saved, tmp_path, case):
    assert_refused(saved, tmp_path / "damaged.npz", *DAMAGED[case])


def test_non_positive_definite_cov_reports_its_smallest_eigenvalue(saved, tmp_path):
    cov = np.array(np.load(saved)["task0/weight_cov"])
    low = float(np.linalg.eigvalsh(-cov).min())
    path = rewrite(saved, tmp_path / "bad.npz", arrays=edit_array("task0/weight_cov", np.negative))
    with pytest.raises(ValueError, match=re.escape(f"smallest eigenvalue {low:.3g}")):
        load_model(path)


def test_arrays_are_read_as_float64_and_int64(saved, tmp_path):
    """Arrays stored with other real or integer dtypes are read as float64 (int64 lengths)."""

    def narrow(a: dict) -> None:
        a["grid"] = a["grid"].astype(np.float32)
        a["task0/durations"] = a["task0/durations"].astype(np.float32)
        a["task0/train_len"] = a["task0/train_len"].astype(np.int32)

    model = load_model(rewrite(saved, tmp_path / "narrow.npz", arrays=narrow))
    assert model.grid_.dtype == np.float64
    assert model.promps_["a"].durations_.dtype == np.float64
    np.testing.assert_array_equal(model.grid_, np.load(saved)["grid"].astype(np.float32))
    assert all(len(y) > 0 for y in model.train_["a"][0])


def test_object_arrays_are_refused_without_unpickling(saved, tmp_path):
    """The format is pickle-free: an object array in the archive is refused, never unpickled."""
    raw = dict(np.load(saved, allow_pickle=False))
    raw["task0/noise"] = np.array([{"not": "numbers"}, None, 1.0], dtype=object)
    np.savez(tmp_path / "pickled.npz", **raw)  # savez pickles object arrays
    with pytest.raises(ValueError, match=r"could not read its array 'task0/noise'"):
        load_model(tmp_path / "pickled.npz")


def test_complex_arrays_are_refused(saved, tmp_path):
    path = rewrite(saved, tmp_path / "bad.npz", arrays=edit_array("grid", lambda g: g + 0j))
    with pytest.raises(ValueError, match="array 'grid': expected real numbers, got dtype complex"):
        load_model(path)


def test_a_file_starting_with_p_is_not_taken_for_a_zip(tmp_path):
    path = tmp_path / "model.npz"
    path.write_bytes(b"Pickled model, not a zip archive")
    with pytest.raises(
        ValueError, match=r"got a file that is not a zip archive \(starts b'Pickled "
    ):
        load_model(path)


def test_meta_must_be_a_single_string(saved, tmp_path):
    raw = dict(np.load(saved, allow_pickle=False))
    raw["meta"] = np.array([str(raw["meta"])])  # the right JSON, in a 1-element array
    np.savez(tmp_path / "bad.npz", **raw)
    with pytest.raises(ValueError, match=r"meta: expected a JSON string, got an array of dtype"):
        load_model(tmp_path / "bad.npz")


# ---------------------------------------------------------------------- ProMP files
def test_promp_file_values(saved_promp, tmp_path):
    """End dwells are optional (zeros), a zero noise variance is allowed; an extra array, a
    negative noise and out-of-range quaternion dims are refused."""
    p = load_model(rewrite(saved_promp, tmp_path / "a.npz", arrays=lambda a: a.pop("end_dwells")))
    np.testing.assert_array_equal(p.end_dwells_, np.zeros(3))
    p = load_model(
        rewrite(saved_promp, tmp_path / "b.npz", arrays=edit_array("noise", lambda v: 0 * v))
    )
    np.testing.assert_array_equal(p.noise_, [0.0])
    cases = {
        "extra": (
            None,
            lambda a: a.__setitem__("bogus", np.zeros(2)),
            r"unexpected arrays "
            r"\['bogus'\] in a ProMP file",
        ),  # fmt: skip
        "noise": (
            None,
            edit_array("noise", lambda v: -v - 1.0),
            "'noise': expected variances >= 0",
        ),
        "quaternion dims": (
            lambda m: m["params"].__setitem__("quaternion_dims", [0, 1, 2, 3]),
            None,
            r"quaternion_dims must be 4 column indices in \[0, 1\)",
        ),
    }
    for meta, arrays, pattern in cases.values():
        bad = rewrite(saved_promp, tmp_path / "bad.npz", meta, arrays)
        with pytest.raises(ValueError, match=re.escape(str(bad)) + ": .*" + pattern):
            load_model(bad)


@pytest.mark.parametrize("key", ["params", "n_dims"])
def test_version_1_promp_file_needs_params_and_n_dims(saved_promp, tmp_path, key):
    def edit(meta):
        meta["version"] = 1
        del meta[key]

    with pytest.raises(ValueError, match=re.escape(f"missing keys ['{key}']")):
        load_model(rewrite(saved_promp, tmp_path / "old.npz", edit))


def test_promp_noise_lists_and_two_demonstrations(tmp_path):
    """A ProMP of two demonstrations loads; a noise list holds one variance or one per dim."""
    rng = np.random.default_rng(7)
    demos = [np.c_[np.linspace(0, 1, 30), np.linspace(0, 2, 30)] * (1 + 0.1 * rng.standard_normal())
             for _ in range(2)]  # fmt: skip
    for noise in ([1e-4], [1e-4, 2e-4]):
        p = ProMP(n_basis=4, noise=noise).fit(demos)
        q = load_model(save_model(p, tmp_path / "p.npz"))
        assert q.noise == noise and q.n_demos_ == 2
        np.testing.assert_array_equal(q.noise_, p.noise_)
    one = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(2)]
    q = load_model(save_model(ProMP(n_basis=4, noise=[1e-4]).fit(one), tmp_path / "one.npz"))
    assert q.noise == [1e-4]


def test_save_refuses_an_invalid_promp_parameter(tmp_path):
    rng = np.random.default_rng(8)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    p = ProMP(n_basis=5).fit(demos)
    p.ridge = -1.0
    with pytest.raises(ValueError, match="ProMP parameter 'ridge': expected a finite number >= 0"):
        save_model(p, tmp_path / "p.npz")
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------- log-normal priors
@pytest.fixture(scope="module")
def saved_log_normal(tmp_path_factory) -> Path:
    demos, times = dataset(np.random.default_rng(0), n=4)
    model = IntentionModel(**CFG, onset_prior=False).fit(demos, times)
    return save_model(model, tmp_path_factory.mktemp("lognormal") / "model.npz")


@pytest.mark.parametrize("sigma", [0.0, -0.2])
def test_log_normal_prior_needs_a_positive_sigma(saved_log_normal, tmp_path, sigma):
    path = rewrite(
        saved_log_normal, tmp_path / "bad.npz", arrays=edit_array("task1/prior", _at(1, sigma))
    )
    with pytest.raises(ValueError, match=f"'task1/prior': expected sigma > 0, got {sigma}"):
        load_model(path)


def test_log_normal_prior_with_an_onset_threshold(saved_log_normal, tmp_path):
    """With an onset threshold but no onset prior the prior is log-normal: 2 values."""
    model = load_model(saved_log_normal)
    assert model.onset_threshold is not None and model.onset_prior is False
    longer = edit_array("task0/prior", lambda p: np.r_[p, 0.1, 0.0, 0.0, 0.1])
    six = rewrite(saved_log_normal, tmp_path / "six.npz", arrays=longer)
    with pytest.raises(ValueError, match=r"'task0/prior': expected 2 values \(the model's "
                       r"log-normal prior: mu, sigma\), got shape \(6,\)"):  # fmt: skip
        load_model(six)
