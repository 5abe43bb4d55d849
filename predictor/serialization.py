"""Save and load learned models in a versioned, pickle-free ``.npz`` format.

Format ``predictor-model`` version 2: a NumPy ``.npz`` archive (loaded with
``allow_pickle=False``) holding

* ``meta``: a JSON string ``{"format": "predictor-model", "version": 2, "class": ...,
  "params": {...constructor arguments...}, "tasks": [...], "n_dims": D}``, and for an
  :class:`~predictor.recognition.IntentionModel` ``"components"`` (the fitted units,
  ``IntentionModel.components_``), ``"component_tasks"`` and ``"component_log_weights"``;
* for a :class:`~predictor.promp.ProMP`: ``weight_mean``, ``weight_cov``, ``noise``,
  ``durations``, ``onsets``, ``weights``, ``end_dwells`` (optional, zeros when absent) and
  ``quaternion_reference`` when set;
* for an :class:`~predictor.recognition.IntentionModel`: ``grid`` and, for unit number k
  of ``components`` (the task number k with one component per task), the ProMP arrays
  prefixed ``task{k}/``, its duration prior ``task{k}/prior`` (2 values for a
  log-normal prior, 6 for the joint onset/duration prior: mean 2, covariance 4) and its
  training demonstrations ``task{k}/train_y`` (concatenated), ``task{k}/train_t`` and
  ``task{k}/train_len`` (used by the ``model`` duration estimator).

Version 1 files (no components: one unit per task, named as the task) are read too.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ._files import replaced_atomically
from .duration import LogNormalPrior, OnsetDurationPrior
from .promp import ProMP
from .recognition import IntentionModel

__all__ = ["FORMAT", "READABLE_VERSIONS", "VERSION", "load_model", "save_model"]

FORMAT = "predictor-model"
VERSION = 2
#: Versions that load_model reads.
READABLE_VERSIONS = (1, 2)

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


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, tuple):
        return list(v)
    if isinstance(v, np.generic):
        return v.item()
    return v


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


def _promp_from(arrays, params: dict, prefix: str = "") -> ProMP:
    p = ProMP(**params)
    p.weight_mean_ = np.array(arrays[f"{prefix}weight_mean"])
    p.weight_cov_ = np.array(arrays[f"{prefix}weight_cov"])
    p.weight_chol_ = np.linalg.cholesky(p.weight_cov_)
    p.noise_ = np.array(arrays[f"{prefix}noise"])
    p.durations_ = np.array(arrays[f"{prefix}durations"])
    p.onsets_ = np.array(arrays[f"{prefix}onsets"])
    p.weights_ = np.array(arrays[f"{prefix}weights"])
    key = f"{prefix}end_dwells"
    p.end_dwells_ = np.array(arrays[key]) if key in arrays else np.zeros_like(p.durations_)
    p.n_dims_ = p.noise_.shape[0]
    p.n_demos_ = p.weights_.shape[0]
    if f"{prefix}quaternion_reference" in arrays:
        p.quaternion_reference_ = np.array(arrays[f"{prefix}quaternion_reference"])
    return p


def save_model(model: ProMP | IntentionModel, path: str | Path) -> Path:
    """Save a fitted model.

    Parameters
    ----------
    model : ProMP or IntentionModel
        A fitted model.
    path : str or Path
        Destination; ``.npz`` is appended if missing.

    Returns
    -------
    path : Path
        The file written.
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    model._check_fitted()
    if isinstance(model, ProMP):
        params = {k: _jsonable(getattr(model, k)) for k in _PROMP_PARAMS}
        arrays = _promp_arrays(model)
        meta = {"class": "ProMP", "params": params, "tasks": [], "n_dims": model.n_dims_}
    elif isinstance(model, IntentionModel):
        params = {k: _jsonable(getattr(model, k)) for k in _MODEL_PARAMS}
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
        meta = {
            "class": "IntentionModel",
            "params": params,
            "tasks": list(model.tasks_),
            "n_dims": model.n_dims_,
            "components": list(model.components_),
            "component_tasks": [model.component_task_[u] for u in model.components_],
            "component_log_weights": [model.component_log_weight_[u] for u in model.components_],
        }
    else:
        raise TypeError(f"can save a ProMP or an IntentionModel, got {type(model).__name__}")
    meta.update({"format": FORMAT, "version": VERSION})
    # written whole or not at all (an error half way leaves any earlier file untouched)
    with replaced_atomically(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)
    return path


def load_model(path: str | Path) -> ProMP | IntentionModel:
    """Load a model written by :func:`save_model`.

    Parameters
    ----------
    path : str or Path
        An ``.npz`` file of format ``predictor-model``.

    Returns
    -------
    model : ProMP or IntentionModel

    Raises
    ------
    ValueError
        If the file is not a predictor model or has an unsupported version.
    """
    path = Path(path)
    try:
        arrays = np.load(path, allow_pickle=False)
        meta = json.loads(str(arrays["meta"]))
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"{path}: expected a {FORMAT} .npz file ({exc})") from exc
    if meta.get("format") != FORMAT:
        raise ValueError(f"{path}: expected format {FORMAT!r}, got {meta.get('format')!r}")
    if meta.get("version") not in READABLE_VERSIONS:
        raise ValueError(
            f"{path}: unsupported {FORMAT} version {meta.get('version')!r} "
            f"(supported: {', '.join(map(str, READABLE_VERSIONS))})"
        )
    params = meta["params"]
    if meta["class"] == "ProMP":
        return _promp_from(arrays, params)
    if meta["class"] != "IntentionModel":
        raise ValueError(f"{path}: unknown model class {meta['class']!r}")
    model = IntentionModel(**params)
    model.tasks_ = tuple(meta["tasks"])
    units = tuple(meta.get("components", model.tasks_))
    model.components_ = units
    model.component_task_ = dict(zip(units, meta.get("component_tasks", units), strict=True))
    model.component_log_weight_ = dict(
        zip(units, meta.get("component_log_weights", [0.0] * len(units)), strict=True)
    )
    model.n_dims_ = int(meta["n_dims"])
    model.grid_ = np.array(arrays["grid"])
    model.promps_, model.duration_priors_, model.train_ = {}, {}, {}
    model.end_dwell_ratio_ = {}
    pparams = {
        "n_basis": params["n_basis"],
        "width": params["width"],
        "layout": params["layout"],
        "prior_strength": params["prior_strength"],
    }
    for k, task in enumerate(units):
        model.promps_[task] = _promp_from(arrays, pparams, f"task{k}/")
        pr = np.array(arrays[f"task{k}/prior"])
        if pr.size == 6:
            model.duration_priors_[task] = OnsetDurationPrior(
                (float(pr[0]), float(pr[1])),
                ((float(pr[2]), float(pr[3])), (float(pr[4]), float(pr[5]))),
            )
        else:
            model.duration_priors_[task] = LogNormalPrior(float(pr[0]), float(pr[1]))
        pm = model.promps_[task]
        model.end_dwell_ratio_[task] = float(np.median(pm.end_dwells_ / pm.durations_))
        lens = np.array(arrays[f"task{k}/train_len"])
        cuts = np.cumsum(lens)[:-1]
        model.train_[task] = (
            np.split(np.array(arrays[f"task{k}/train_y"]), cuts),
            np.split(np.array(arrays[f"task{k}/train_t"]), cuts),
        )
    model._set_task_end_dwell_ratios()
    model._chol_cache = {}
    model._longest = None
    return model
