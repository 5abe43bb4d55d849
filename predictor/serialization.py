"""Save and load learned models in a versioned, pickle-free ``.npz`` format.

Format ``predictor-model`` version 3: a NumPy ``.npz`` archive (loaded with
``allow_pickle=False``) holding

* ``meta``: a JSON string ``{"format": "predictor-model", "version": 3, "class": ...,
  "params": {...constructor arguments...}, "tasks": [...], "n_dims": D}``, and for an
  :class:`~predictor.recognition.IntentionModel`

  - ``"components"`` (the fitted units, ``IntentionModel.components_``),
    ``"component_tasks"`` and ``"component_log_weights"``;
  - ``"known_duration"``: null, or for a copy made by
    :meth:`~predictor.recognition.IntentionModel.with_known_duration` its
    ``duration_prior`` flag (true or false; the one-point ``grid`` holds the duration);
  - ``"settings"``: the evaluation settings that are class attributes rather than
    constructor arguments, ``{"grid_search": ..., "adaptive_stride": ...,
    "adaptive_margin": ...}``;

* for a :class:`~predictor.promp.ProMP`: ``weight_mean``, ``weight_cov``, ``noise``,
  ``durations``, ``onsets``, ``weights``, ``end_dwells`` (optional, zeros when absent) and
  ``quaternion_reference`` when set;
* for an :class:`~predictor.recognition.IntentionModel`: ``grid`` and, for unit number k
  of ``components`` (the task number k with one component per task), the ProMP arrays
  prefixed ``task{k}/``, its duration prior ``task{k}/prior`` (2 values for a
  log-normal prior, 6 for the joint onset/duration prior: mean 2, covariance 4) and its
  training demonstrations ``task{k}/train_y`` (concatenated), ``task{k}/train_t`` and
  ``task{k}/train_len`` (used by the ``model`` duration estimator), and (version 3) the
  mean ``task{k}/start_mean`` (D,) and covariance ``task{k}/start_cov`` (D, D) of the
  demonstrations' first samples (``start_mean_``, ``start_cov_``: with
  ``relative_to_start``, the start point of an onset dim that is not observed).

Older versions are read too, with the defaults for what they do not hold: version 2 files
(no ``"known_duration"``, no ``"settings"`` and no start points) load as ordinary models
with the class's ``grid_search``, ``adaptive_stride`` and ``adaptive_margin`` and refuse to
predict an unobserved relative dim; version 1 files (no
components either) have one unit per task, named as the task. A version 2 reader refuses
version 3 files (rather than silently dropping the known duration or the settings).

:func:`load_model` checks the whole file before it returns: a file that is not an ``.npz``
archive, a ``meta`` that is not the expected JSON object, unknown or invalid parameters,
missing, unexpected, non-finite or mis-shaped arrays, a covariance that is not positive
definite, a duration prior of the wrong size and ``tasks`` inconsistent with the
components are refused with a :class:`ValueError` naming the file, what was expected and
what was found. No partly loaded model is returned.
"""

from __future__ import annotations

import json
import math
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeGuard, cast

import numpy as np
from numpy.lib.npyio import NpzFile
from numpy.typing import NDArray

from ._files import replaced_atomically
from .duration import DURATION_METHODS, LogNormalPrior, OnsetDurationPrior
from .promp import ProMP
from .recognition import IntentionModel

__all__ = ["FORMAT", "READABLE_VERSIONS", "VERSION", "load_model", "save_model"]

FORMAT = "predictor-model"
VERSION = 3
#: Versions that load_model reads.
READABLE_VERSIONS = (1, 2, 3)

_PROMP_PARAMS = (
    "n_basis", "width", "layout", "ridge", "prior_strength", "noise", "min_noise",
    "quaternion_dims",
)  # fmt: skip
_MODEL_PARAMS = (
    "n_basis", "width", "layout", "prior_strength", "noise", "noise_inflation",
    "duration_method", "n_durations", "onset_threshold", "onset_dims", "max_dwell",
    "recognition_dims", "duration_dims", "point_estimate", "onset_prior", "relative_to_start",
    "onset_offsets", "noise_time_constant", "onset_evidence", "arrival_threshold",
    "n_components", "min_component_demos", "survival_evidence",
)  # fmt: skip
#: IntentionModel class attributes that change results and are saved (version 3).
_MODEL_SETTINGS = ("grid_search", "adaptive_stride", "adaptive_margin")
_PROMP_ARRAYS = ("weight_mean", "weight_cov", "noise", "durations", "onsets", "weights")
_UNIT_ARRAYS = ("prior", "train_y", "train_t", "train_len")
#: Keys of ``meta`` by class, with the version that requires them (None: always optional).
_META_KEYS: dict[str, dict[str, int | None]] = {
    "ProMP": {"format": 1, "version": 1, "class": 1, "params": 1, "n_dims": 1, "tasks": None},
    "IntentionModel": {
        "format": 1,
        "version": 1,
        "class": 1,
        "params": 1,
        "n_dims": 1,
        "tasks": 1,
        "components": 2,
        "component_tasks": 2,
        "component_log_weights": 2,
        "known_duration": 3,
        "settings": 3,
    },
}
#: Errors that reading a damaged archive can raise.
_READ_ERRORS = (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error)
#: Errors that reconstructing a model from damaged content can raise (besides ours).
_BUILD_ERRORS = (
    ValueError, TypeError, KeyError, IndexError, AttributeError, ZeroDivisionError,
    OverflowError, np.linalg.LinAlgError,
)  # fmt: skip


# ---------------------------------------------------------------------- value checks
# The guards type numpy scalars as the builtin they stand for (the checks only need truthiness).
def _is_int(v: object) -> TypeGuard[int]:
    return isinstance(v, int | np.integer) and not isinstance(v, bool | np.bool_)


def _is_real(v: object) -> TypeGuard[float]:
    return _is_int(v) or isinstance(v, float | np.floating)


def _positive(v: object) -> bool:
    return _is_real(v) and math.isfinite(v) and v > 0


def _non_negative(v: object) -> bool:
    return _is_real(v) and math.isfinite(v) and v >= 0


def _optional(check: Callable[[object], bool]) -> Callable[[object], bool]:
    return lambda v: v is None or check(v)


def _int_at_least(low: int) -> Callable[[object], bool]:
    return lambda v: _is_int(v) and v >= low


def _one_of(*choices: object) -> Callable[[object], bool]:
    return lambda v: isinstance(v, str) and v in choices


def _is_bool(v: object) -> bool:
    return isinstance(v, bool)


def _index_list(v: object) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(_is_int(d) and d >= 0 for d in v)


def _noise_value(check: Callable[[object], bool]) -> Callable[[object], bool]:
    return lambda v: v is None or check(v) or (isinstance(v, list) and all(map(check, v)))


def _int_list(v: object) -> bool:
    return isinstance(v, list) and all(_is_int(d) for d in v)


def _finite_list(v: object) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(_is_real(x) and math.isfinite(x) for x in v)


#: Per parameter: a check of the JSON value and what it must be.
_MODEL_CHECKS: dict[str, tuple[Callable[[object], bool], str]] = {
    "n_basis": (_int_at_least(2), "an integer >= 2"),
    "width": (_optional(_positive), "None or a positive finite number"),
    "layout": (_one_of("uniform", "2017"), "'uniform' or '2017'"),
    "prior_strength": (_positive, "a positive finite number"),
    "noise": (_noise_value(_positive), "None, a positive variance or a list of them"),
    "noise_inflation": (_positive, "a positive finite number"),
    "duration_method": (_one_of(*DURATION_METHODS), f"one of {DURATION_METHODS}"),
    "n_durations": (_int_at_least(2), "an integer >= 2"),
    "onset_threshold": (_optional(_positive), "None or a positive finite number"),
    "onset_dims": (_int_list, "a list of dimension indices"),
    "max_dwell": (_optional(_int_at_least(0)), "None or an integer >= 0"),
    "recognition_dims": (_optional(_index_list), "None or a list of dimension indices"),
    "duration_dims": (_optional(_index_list), "None or a list of dimension indices"),
    "point_estimate": (_one_of("mean", "map"), "'mean' or 'map'"),
    "onset_prior": (_is_bool, "true or false"),
    "relative_to_start": (_is_bool, "true or false"),
    "onset_offsets": (_optional(_finite_list), "None or a non-empty list of finite numbers"),
    "noise_time_constant": (_optional(_positive), "None or a positive finite number"),
    "onset_evidence": (_is_bool, "true or false"),
    "arrival_threshold": (_optional(_positive), "None or a positive finite number"),
    "n_components": (_int_at_least(1), "an integer >= 1"),
    "min_component_demos": (_int_at_least(2), "an integer >= 2"),
    "survival_evidence": (_is_bool, "true or false"),
}
_PROMP_CHECKS: dict[str, tuple[Callable[[object], bool], str]] = {
    "n_basis": _MODEL_CHECKS["n_basis"],
    "width": _MODEL_CHECKS["width"],
    "layout": _MODEL_CHECKS["layout"],
    "ridge": (_non_negative, "a finite number >= 0"),
    "prior_strength": _MODEL_CHECKS["prior_strength"],
    "noise": (_noise_value(_non_negative), "None, a variance >= 0 or a list of them"),
    "min_noise": (_non_negative, "a finite number >= 0"),
    "quaternion_dims": (_optional(_index_list), "None or 4 dimension indices"),
}
_SETTING_CHECKS: dict[str, tuple[Callable[[object], bool], str]] = {
    "grid_search": (_one_of("exhaustive", "adaptive"), "'exhaustive' or 'adaptive'"),
    "adaptive_stride": (_int_at_least(1), "an integer >= 1"),
    "adaptive_margin": (
        lambda v: _is_real(v) and not math.isnan(v) and v >= 0,
        "a number >= 0",
    ),
}


def _json_type(v: object) -> str:
    names = {dict: "object", list: "array", str: "string", bool: "boolean", type(None): "null"}
    return names.get(type(v), "number")


def _check_values(
    values: dict[str, Any], checks: dict[str, tuple[Callable[[object], bool], str]], what: str
) -> None:
    """Raise a ValueError naming the first entry of ``values`` its check refuses."""
    for name, value in values.items():
        check, expected = checks[name]
        if not check(value):
            raise ValueError(f"{what} {name!r}: expected {expected}, got {value!r}")


def _jsonable(v: object) -> object:
    """Return ``v`` with NumPy arrays, NumPy scalars and tuples as JSON types (recursively)."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, tuple | list):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


# ---------------------------------------------------------------------- saving
def _promp_arrays(p: ProMP, prefix: str = "") -> dict[str, np.ndarray]:
    out = {
        f"{prefix}weight_mean": p.weight_mean_,
        f"{prefix}weight_cov": p.weight_cov_,
        f"{prefix}noise": p.noise_,
        f"{prefix}durations": p.durations_,
        f"{prefix}onsets": p.onsets_,
        f"{prefix}weights": p.weights_,
        f"{prefix}end_dwells": getattr(p, "end_dwells_", np.zeros_like(p.durations_)),
    }
    if getattr(p, "quaternion_reference_", None) is not None:
        out[f"{prefix}quaternion_reference"] = p.quaternion_reference_
    return out


def save_model(model: ProMP | IntentionModel, path: str | Path) -> Path:
    """Save a fitted model.

    Parameters
    ----------
    model : ProMP or IntentionModel
        A fitted model. An :class:`~predictor.recognition.IntentionModel` keeps its known
        duration (a :meth:`~predictor.recognition.IntentionModel.with_known_duration`
        copy) and its ``grid_search``, ``adaptive_stride`` and ``adaptive_margin``.
    path : str or Path
        Destination; ``.npz`` is appended if missing.

    Returns
    -------
    path : Path
        The file written.

    Raises
    ------
    TypeError
        If ``model`` is not a ProMP or an IntentionModel (subclasses included: the format
        does not hold what a subclass adds).
    NotFittedError
        If ``model`` is not fitted.
    ValueError
        If a parameter, or ``grid_search``, ``adaptive_stride`` or ``adaptive_margin``, has
        a value that :func:`load_model` refuses (nothing is written).
    """
    if type(model) not in (ProMP, IntentionModel):
        raise TypeError(
            "can save a ProMP or an IntentionModel (not a subclass, whose added state the "
            f"format does not hold), got {type(model).__name__}"
        )
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    model._check_fitted()
    if isinstance(model, ProMP):
        params = {k: _jsonable(getattr(model, k)) for k in _PROMP_PARAMS}
        _check_values(params, _PROMP_CHECKS, "ProMP parameter")
        arrays = _promp_arrays(model)
        meta = {"class": "ProMP", "params": params, "tasks": [], "n_dims": model.n_dims_}
    else:
        params = {k: _jsonable(getattr(model, k)) for k in _MODEL_PARAMS}
        _check_values(params, _MODEL_CHECKS, "IntentionModel parameter")
        settings = {k: _jsonable(getattr(model, k)) for k in _MODEL_SETTINGS}
        _check_values(settings, _SETTING_CHECKS, "IntentionModel setting")
        known = model.__dict__.get("_known_duration")
        arrays = {"grid": model.grid_}
        for k, task in enumerate(model.components_):
            arrays.update(_promp_arrays(model.promps_[task], f"task{k}/"))
            prior = model.duration_priors_[task]
            if isinstance(prior, OnsetDurationPrior):
                arrays[f"task{k}/prior"] = np.r_[prior.mean, np.ravel(prior.cov)]
            else:
                arrays[f"task{k}/prior"] = np.array([prior.mu, prior.sigma])
            ys, ts = model.train_[task]
            arrays[f"task{k}/train_y"] = np.concatenate(ys)
            arrays[f"task{k}/train_t"] = np.concatenate(ts)
            arrays[f"task{k}/train_len"] = np.array([len(y) for y in ys])
            arrays[f"task{k}/start_mean"] = model.start_mean_[task]
            arrays[f"task{k}/start_cov"] = model.start_cov_[task]
        meta = {
            "class": "IntentionModel",
            "params": params,
            "tasks": list(model.tasks_),
            "n_dims": model.n_dims_,
            "components": list(model.components_),
            "component_tasks": [model.component_task_[u] for u in model.components_],
            "component_log_weights": [model.component_log_weight_[u] for u in model.components_],
            "known_duration": None if known is None else bool(known),
            "settings": settings,
        }
    meta.update({"format": FORMAT, "version": VERSION})
    # written whole or not at all (an error half way leaves any earlier file untouched)
    with replaced_atomically(path) as tmp, open(tmp, "wb") as fh:
        # mypy matches **arrays against savez's allow_pickle too (no key is named that)
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]
    return path


# ---------------------------------------------------------------------- loading
def _read_archive(path: Path) -> dict[str, np.ndarray]:
    """Return every array of the ``.npz`` file at ``path``; a ValueError names the file."""
    expected = f"{path}: expected a {FORMAT} .npz file (a zip archive of arrays)"
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError as exc:
        raise ValueError(f"{expected}, could not open it ({type(exc).__name__}: {exc})") from exc
    if not head:
        raise ValueError(f"{expected}, got an empty file")
    if head.startswith(b"\x93NUMPY"):
        raise ValueError(f"{expected}, got a single .npy array")
    if not head.startswith(b"PK"):
        raise ValueError(f"{expected}, got a file that is not a zip archive (starts {head!r})")
    try:
        loaded = np.load(path, allow_pickle=False)
    except _READ_ERRORS as exc:
        raise ValueError(f"{expected}, could not read it ({type(exc).__name__}: {exc})") from exc
    if not isinstance(loaded, NpzFile):
        raise ValueError(f"{expected}, got a single .npy array of shape {np.shape(loaded)}")
    arrays = {}
    with loaded:
        for name in loaded.files:
            try:
                arrays[name] = loaded[name]
            except _READ_ERRORS as exc:
                raise ValueError(
                    f"{expected}, could not read its array {name!r} ({type(exc).__name__}: {exc})"
                ) from exc
    return arrays


def _read_meta(arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """Return the decoded ``meta`` JSON object, with its format and version checked."""
    if "meta" not in arrays:
        raise ValueError(
            f"expected a {FORMAT} file with a 'meta' array, found arrays {sorted(arrays)}"
        )
    raw = arrays["meta"]
    if raw.ndim != 0 or raw.dtype.kind != "U":
        raise ValueError(
            f"meta: expected a JSON string, got an array of dtype {raw.dtype}, shape {raw.shape}"
        )
    try:
        meta = json.loads(str(raw))
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"meta: expected a {FORMAT} JSON object, got invalid JSON ({exc})"
        ) from exc
    if not isinstance(meta, dict):
        raise ValueError(f"meta: expected a JSON object, got a JSON {_json_type(meta)}")
    if meta.get("format") != FORMAT:
        raise ValueError(f"expected format {FORMAT!r}, got {meta.get('format')!r}")
    version = meta.get("version")
    if not _is_int(version) or version not in READABLE_VERSIONS:
        raise ValueError(
            f"unsupported {FORMAT} version {version!r} "
            f"(supported: {', '.join(map(str, READABLE_VERSIONS))})"
        )
    cls = meta.get("class")
    if not isinstance(cls, str) or cls not in _META_KEYS:
        raise ValueError(f"meta 'class': expected one of {sorted(_META_KEYS)}, got {cls!r}")
    keys = _META_KEYS[cls]
    # the keys of a version are required from it on (and read when an older file has them)
    missing = [k for k, v in keys.items() if v is not None and v <= version and k not in meta]
    unknown = sorted(set(meta) - set(keys))
    if missing or unknown:
        raise ValueError(
            f"meta of a version {version} {cls}: "
            + (f"missing keys {missing}" if missing else "")
            + ("; " if missing and unknown else "")
            + (f"unknown keys {unknown}" if unknown else "")
            + f" (expected {sorted(k for k, v in keys.items() if v is None or v <= version)}"
            + ", and those of a later version)"
        )
    if not isinstance(meta["params"], dict):
        raise ValueError(
            f"meta 'params': expected a JSON object, got a JSON {_json_type(meta['params'])}"
        )
    if not _int_at_least(1)(meta["n_dims"]):
        raise ValueError(f"meta 'n_dims': expected an integer >= 1, got {meta['n_dims']!r}")
    return meta


def _checked_params(
    params: dict[str, Any], checks: dict[str, tuple[Callable[[object], bool], str]], cls: str
) -> dict[str, Any]:
    unknown = sorted(set(params) - set(checks))
    if unknown:
        raise ValueError(
            f"meta 'params': unknown {cls} parameters {unknown} (expected some of {list(checks)})"
        )
    _check_values(params, checks, f"{cls} parameter")
    return dict(params)


def _array(
    arrays: dict[str, np.ndarray],
    name: str,
    shape: tuple[int | str, ...],
    sizes: dict[str, int],
    integer: bool = False,
    hint: str = "",
) -> NDArray:
    """Return array ``name`` (a copy) of the given shape, with finite real values.

    ``shape`` holds numbers or the names of sizes, which the first array that has them
    sets in ``sizes`` and the next ones must match.
    """
    if name not in arrays:
        raise ValueError(f"missing array {name!r}")
    a = arrays[name]
    kinds = "iu" if integer else "iuf"
    if a.dtype.kind not in kinds:
        kind = "integers" if integer else "real numbers"
        raise ValueError(f"array {name!r}: expected {kind}, got dtype {a.dtype}")
    want = tuple(sizes.get(s, s) if isinstance(s, str) else s for s in shape)
    ok = a.ndim == len(shape) and all(
        isinstance(w, str) or n == w for n, w in zip(a.shape, want, strict=False)
    )
    if not ok:
        shown = ", ".join(map(str, want)) + ("," if len(want) == 1 else "")
        raise ValueError(f"array {name!r}: expected shape ({shown}){hint}, got {a.shape}")
    for n, s in zip(a.shape, shape, strict=True):
        if isinstance(s, str):
            sizes[s] = n
    a = np.array(a, dtype=np.int64 if integer else float)
    bad = ~np.isfinite(a)
    if bad.any():
        raise ValueError(
            f"array {name!r}: expected finite values, got {int(bad.sum())} NaN or infinite "
            f"of {a.size}"
        )
    return a


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _positive_definite(a: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """Return the Cholesky factor of ``a``, which must be symmetric positive definite."""
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    _require(
        np.allclose(a, a.T, rtol=1e-10, atol=1e-12 * scale),
        f"array {name!r}: expected a symmetric covariance, got max |C - C^T| "
        f"{float(np.max(np.abs(a - a.T))):.3g}",
    )
    try:
        return cast("NDArray[np.float64]", np.linalg.cholesky(a))
    except np.linalg.LinAlgError:
        low = float(np.linalg.eigvalsh(a).min())
        raise ValueError(
            f"array {name!r}: expected a positive definite covariance, got smallest "
            f"eigenvalue {low:.3g}"
        ) from None


def _promp_from(
    arrays: dict[str, np.ndarray], params: dict, n_dims: int, prefix: str = ""
) -> tuple[ProMP, set[str]]:
    """Return a validated ProMP from the arrays prefixed ``prefix``, and the names used."""
    p = ProMP(**params)
    m = p.basis.n_basis
    size = m * n_dims
    sizes: dict[str, int] = {}
    hint = f" (n_basis {m} x n_dims {n_dims})"
    p.weight_mean_ = _array(arrays, f"{prefix}weight_mean", (size,), sizes, hint=hint)
    p.weight_cov_ = _array(arrays, f"{prefix}weight_cov", (size, size), sizes, hint=hint)
    p.weight_chol_ = _positive_definite(p.weight_cov_, f"{prefix}weight_cov")
    p.noise_ = _array(arrays, f"{prefix}noise", (n_dims,), sizes, hint=f" (n_dims {n_dims})")
    _require(
        bool(np.all(p.noise_ >= 0)),
        f"array {prefix + 'noise'!r}: expected variances >= 0, got {p.noise_}",
    )
    p.weights_ = _array(arrays, f"{prefix}weights", ("N", size), sizes, hint=hint)
    _require(
        sizes["N"] >= 2,
        f"array {prefix + 'weights'!r}: expected at least 2 demonstrations, got {sizes['N']}",
    )
    p.durations_ = _array(arrays, f"{prefix}durations", ("N",), sizes)
    _require(
        bool(np.all(p.durations_ > 0)),
        f"array {prefix + 'durations'!r}: expected durations > 0, got {p.durations_}",
    )
    p.onsets_ = _array(arrays, f"{prefix}onsets", ("N",), sizes)
    _require(
        bool(np.all(p.onsets_ >= 0)),
        f"array {prefix + 'onsets'!r}: expected onsets >= 0, got {p.onsets_}",
    )
    used = {prefix + k for k in _PROMP_ARRAYS}
    key = f"{prefix}end_dwells"
    if key in arrays:
        p.end_dwells_ = _array(arrays, key, ("N",), sizes)
        _require(
            bool(np.all(p.end_dwells_ >= 0)),
            f"array {key!r}: expected end dwells >= 0, got {p.end_dwells_}",
        )
        used.add(key)
    else:
        p.end_dwells_ = np.zeros_like(p.durations_)
    p.n_dims_ = n_dims
    p.n_demos_ = sizes["N"]
    if p.quaternion_dims is not None:
        p._quat_idx(n_dims)
    key = f"{prefix}quaternion_reference"
    if key in arrays:
        p.quaternion_reference_ = _array(arrays, key, (4,), sizes)
        used.add(key)
    return p, used


def _prior_from(
    pr: NDArray[np.float64], name: str, joint: bool
) -> LogNormalPrior | OnsetDurationPrior:
    """Return the duration prior stored as ``pr`` (2 values, or 6 when ``joint``)."""
    size = 6 if joint else 2
    _require(
        pr.shape == (size,),
        f"array {name!r}: expected {size} values (the model's "
        + (
            "joint onset/duration prior: mean 2, covariance 4"
            if joint
            else "log-normal prior: mu, sigma"
        )
        + f"), got shape {pr.shape}",
    )
    if not joint:
        _require(pr[1] > 0, f"array {name!r}: expected sigma > 0, got {pr[1]}")
        return LogNormalPrior(float(pr[0]), float(pr[1]))
    _positive_definite(pr[2:].reshape(2, 2), name)
    return OnsetDurationPrior(
        (float(pr[0]), float(pr[1])),
        ((float(pr[2]), float(pr[3])), (float(pr[4]), float(pr[5]))),
    )


def _names(meta: dict[str, Any], key: str) -> list[str]:
    value = meta.get(key)
    _require(
        isinstance(value, list) and len(value) > 0 and all(isinstance(v, str) for v in value),
        f"meta {key!r}: expected a non-empty list of names, got {value!r}",
    )
    return cast("list[str]", value)


def _model_from(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> IntentionModel:
    """Return a validated IntentionModel from the arrays and the checked ``meta``."""
    params = _checked_params(meta["params"], _MODEL_CHECKS, "IntentionModel")
    n_dims = int(meta["n_dims"])
    tasks = _names(meta, "tasks")
    _require(len(set(tasks)) == len(tasks), f"meta 'tasks': expected distinct names, got {tasks}")
    if "components" in meta:
        units = _names(meta, "components")
        unit_tasks = _names(meta, "component_tasks")
        log_w = meta.get("component_log_weights", [0.0] * len(units))
    else:
        units, unit_tasks, log_w = list(tasks), list(tasks), [0.0] * len(tasks)
    _require(
        len(set(units)) == len(units), f"meta 'components': expected distinct names, got {units}"
    )
    _require(
        len(unit_tasks) == len(units),
        f"meta 'component_tasks': expected one task per component ({len(units)}), "
        f"got {len(unit_tasks)}",
    )
    _require(
        isinstance(log_w, list)
        and len(log_w) == len(units)
        and all(_is_real(v) and math.isfinite(v) and v <= 0 for v in log_w),
        f"meta 'component_log_weights': expected {len(units)} finite log weights <= 0, "
        f"got {log_w!r}",
    )
    _require(
        sorted(set(unit_tasks)) == sorted(tasks),
        f"meta 'tasks': expected the tasks of the components {sorted(set(unit_tasks))}, "
        f"got {tasks}",
    )
    for task in tasks:
        total = math.fsum(math.exp(w) for w, t in zip(log_w, unit_tasks, strict=True) if t == task)
        _require(
            abs(total - 1.0) < 1e-6,
            f"meta 'component_log_weights': expected the shares of task {task!r}'s components "
            f"to sum to 1, got {total:.6g}",
        )
    known = meta.get("known_duration")
    _require(
        known is None or isinstance(known, bool),
        f"meta 'known_duration': expected null, true or false, got {known!r}",
    )
    settings = meta.get("settings", {})
    _require(
        isinstance(settings, dict) and set(settings) <= set(_MODEL_SETTINGS),
        f"meta 'settings': expected a JSON object with keys among {list(_MODEL_SETTINGS)}, "
        f"got {settings!r}",
    )
    _check_values(settings, _SETTING_CHECKS, "IntentionModel setting")

    model = IntentionModel(**params)
    model.n_dims_ = n_dims
    try:
        model._check_noise()
    except ValueError as exc:
        raise ValueError(f"IntentionModel parameter 'noise': {exc}") from exc
    try:
        model._check_dim_params()  # the onset, recognition and duration dims, as fit does
    except ValueError as exc:
        raise ValueError(f"IntentionModel parameter: {exc}") from exc
    sizes: dict[str, int] = {}
    grid = _array(arrays, "grid", ("G",), sizes)
    _require(
        sizes["G"] >= 1 and bool(np.all(grid > 0)) and bool(np.all(np.diff(grid) > 0)),
        f"array 'grid': expected increasing durations > 0, got {grid}",
    )
    _require(
        known is None or grid.size == 1,
        f"array 'grid': expected the one known duration of a with_known_duration copy, "
        f"got {grid.size} values",
    )
    joint = model.onset_threshold is not None and bool(model.onset_prior)
    pparams = {k: getattr(model, k) for k in ("n_basis", "width", "layout", "prior_strength")}
    promps, priors, train, ratios = {}, {}, {}, {}
    start_mean, start_cov = {}, {}
    has_starts = int(meta["version"]) >= 3
    used = {"meta", "grid"}
    for k, unit in enumerate(units):
        pre = f"task{k}/"
        pm, names = _promp_from(arrays, pparams, n_dims, pre)
        used |= names | {pre + a for a in _UNIT_ARRAYS}
        promps[unit] = pm
        priors[unit] = _prior_from(_array(arrays, pre + "prior", ("S",), {}), pre + "prior", joint)
        unit_sizes: dict[str, int] = {}
        lens = _array(arrays, pre + "train_len", ("L",), unit_sizes, integer=True)
        _require(
            lens.size == pm.n_demos_ and bool(np.all(lens >= 1)),
            f"array {pre + 'train_len'!r}: expected the lengths (>= 1) of the {pm.n_demos_} "
            f"training demonstrations, got {lens}",
        )
        train_sizes = {"n": int(lens.sum())}
        ty = _array(arrays, pre + "train_y", ("n", n_dims), train_sizes)
        tt = _array(arrays, pre + "train_t", ("n",), train_sizes)
        cuts = np.cumsum(lens)[:-1]
        ys, ts = np.split(ty, cuts), np.split(tt, cuts)
        for i, t in enumerate(ts):
            _require(
                bool(np.all(np.diff(t) > 0)),
                f"array {pre + 'train_t'!r}: expected increasing times in demonstration {i}",
            )
        train[unit] = (ys, ts)
        ratios[unit] = float(np.median(pm.end_dwells_ / pm.durations_))
        if has_starts:
            start_mean[unit] = _array(arrays, pre + "start_mean", (n_dims,), {})
            cov = _array(arrays, pre + "start_cov", (n_dims, n_dims), {})
            _require(
                bool(np.allclose(cov, cov.T)) and float(np.linalg.eigvalsh(cov)[0]) >= -1e-12,
                f"array {pre + 'start_cov'!r}: expected a symmetric positive semi-definite "
                "covariance",
            )
            start_cov[unit] = cov
            used |= {pre + "start_mean", pre + "start_cov"}
    unexpected = sorted(set(arrays) - used)
    _require(
        not unexpected,
        f"unexpected arrays {unexpected} (meta lists {len(units)} units: {units})",
    )

    model.tasks_ = tuple(tasks)
    model.components_ = tuple(units)
    model.component_task_ = dict(zip(units, unit_tasks, strict=True))
    model.component_log_weight_ = {u: float(w) for u, w in zip(units, log_w, strict=True)}
    model.grid_ = grid
    model.promps_, model.duration_priors_, model.train_ = promps, priors, train
    model.end_dwell_ratio_ = ratios
    if has_starts:
        model.start_mean_, model.start_cov_ = start_mean, start_cov
    model._set_task_end_dwell_ratios()
    model._chol_cache = {}
    model._longest = None
    if known is not None:
        model._known_duration = known
    for name, value in settings.items():
        if value != getattr(IntentionModel, name):
            setattr(model, name, value)
    return model


def _from_arrays(arrays: dict[str, np.ndarray]) -> ProMP | IntentionModel:
    meta = _read_meta(arrays)
    if meta["class"] == "IntentionModel":
        return _model_from(arrays, meta)
    params = _checked_params(meta["params"], _PROMP_CHECKS, "ProMP")
    noise = params.get("noise")
    n_dims = int(meta["n_dims"])
    _require(
        not isinstance(noise, list) or len(noise) in (1, n_dims),
        f"ProMP parameter 'noise': expected one variance or {n_dims}, got {len(noise or [])}",
    )
    p, used = _promp_from(arrays, params, n_dims)
    unexpected = sorted(set(arrays) - used - {"meta"})
    _require(not unexpected, f"unexpected arrays {unexpected} in a ProMP file")
    return p


def load_model(path: str | Path) -> ProMP | IntentionModel:
    """Load a model written by :func:`save_model`.

    Parameters
    ----------
    path : str or Path
        An ``.npz`` file of format ``predictor-model``.

    Returns
    -------
    model : ProMP or IntentionModel
        The fitted model; with its known duration and its ``grid_search``,
        ``adaptive_stride`` and ``adaptive_margin`` for an IntentionModel of a version 3
        file (an older file gets the class defaults).

    Raises
    ------
    ValueError
        If the file cannot be read, is not a predictor model, has an unsupported version or
        any invalid content (see the module docstring). The message names the file, what
        was expected and what was found; no partly loaded model is returned.
    """
    path = Path(path)
    arrays = _read_archive(path)
    try:
        return _from_arrays(arrays)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc
    except _BUILD_ERRORS as exc:
        raise ValueError(f"{path}: invalid {FORMAT} file ({type(exc).__name__}: {exc})") from exc
