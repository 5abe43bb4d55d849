#!/usr/bin/env python
"""Leave-one-out evaluation of intention prediction on recorded demonstrations.

For every demonstration of every task found under each ``--data`` folder (one sub-folder per
task, recordings at any depth), the models are fitted on all the other demonstrations and
given the first part of the left-out one: a fraction of its samples (``--observed``, the 2017
protocol, which leaks the unknown duration) or a fixed time window (``--window-s``, leak-free).
Each method reports the recognition rate, the RMSE of the predicted remainder (prediction and
truth each resampled to 50 points over their own remaining durations; Euclidean error per
point, in mm), the end-point error, the duration error and the median time per prediction.

``--prediction mixture`` scores the posterior-weighted mixture over tasks
(``predict_mixture``: the posterior mean of the continuation, which minimises the expected
squared error) instead of the MAP task's continuation; the recognition rate is still that of
the MAP task, and the 2017 baseline keeps its own single-task prediction.

A test is skipped at a protocol point where its block would cover the whole movement, or
would last longer than every training demonstration (the models refuse such a block); a row
counts the second kind in ``n_skipped_too_long``. A point where every test is skipped has no
row: the run says so on stderr and lists it under ``protocols_without_rows`` in the
``.config.json``.

Example::

    python scripts/seed_eval.py --data ../shared/seed-data/heights,../shared/seed-data/FLT
        --json results/seed_eval.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from predictor.baseline import Baseline2017
from predictor.ensemble import PooledModel
from predictor.evaluation import parse_number_list
from predictor.io import Recording, load_dataset, load_record
from predictor.recognition import IntentionModel, Prediction
from predictor.selection import SelectedModel, resample_span
from predictor.tuning import tune_multi_task, tune_single_task

#: The two phase models behind the project's methods: the onset-aligned, start-relative phase
#: with the joint onset/duration prior ("onset"), and the phase from the start of the recording
#: ("bayes"). "best" pools their task posteriors (logarithmic opinion pool, equal weights,
#: predictor.ensemble.PooledModel); "select" chooses one of them inside every leave-one-out
#: fold by cross-validation on the training demonstrations only
#: (predictor.selection.SelectedModel, score = mean log posterior of the true task).
BEST_CANDIDATES: list[dict[str, Any]] = [
    dict(n_basis=12, noise=1e-5, onset_threshold=0.005, onset_prior=True, relative_to_start=True),
    dict(n_basis=12, noise=1e-5, onset_threshold=None, onset_prior=False, relative_to_start=False),
]
#: The 2017 framework (phase from the start of the recording) with the named estimators.
PAPER: dict[str, Any] = dict(
    n_basis=12, noise=1e-5, onset_threshold=None, onset_prior=False, relative_to_start=False
)

METHODS = (
    "2017", "mean", "ml", "distance", "model", "bayes", "onset", "select", "best", "pool-cv",
    "onset-wrench",
)  # fmt: skip
#: Methods fed positions and the 6-D wrench (recognition from positions, duration from wrench).
WRENCH_METHODS = ("onset-wrench",)


CHOSEN: dict[str, list[str]] = {}
#: Protocol points of the last run with no row, every test skipped (written to .config.json).
NO_ROWS: list[dict] = []
INNER_FOLDS = 10
HYPER_SOURCE = "fixed (M = 12, noise 1e-5, onset 5 mm; chosen after looking at seed-data results)"

#: Grid searched on the --hyper-from demonstrations (never on the evaluated datasets).
TUNING_GRID: dict[str, tuple[float, ...]] = dict(
    n_basis=(8, 12, 16), noise=(1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4)
)
ONSET_GRID = (0.003, 0.005, 0.01)
TUNED_KEYS = ("n_basis", "noise", "onset_threshold")
#: Optional second tuning stage (--tau-grid): correlated (OU) observation noise.
TAU_GRID: tuple[float, ...] = ()
OU_NOISE_GRID = (1e-6, 3e-6, 1e-5, 3e-5, 1e-4)
#: The fixed choices above, restored by every ``main`` (which may be called more than once).
_FIXED = (INNER_FOLDS, HYPER_SOURCE, [dict(c) for c in BEST_CANDIDATES], dict(PAPER))


def tune_hyperparameters(folder: Path) -> str:
    """Choose M, the noise and the onset threshold on another dataset.

    A folder of class sub-folders (e.g. simulated demonstrations of the same targets written
    by ``scripts/collect_demos.py --wrench person``) is scored by the 5-fold cross-validated
    recognition log score (``predictor.tuning.tune_multi_task``); a single-class folder of
    ``record*.txt`` (e.g. ``traj1``) by the 5-fold predictive log-likelihood of the observed
    block (``tune_single_task``). Both score the first 30 % and the first 0.5 s. The two phase
    models are tuned separately. The module constants used by ``make_model`` are replaced;
    returns a description of the choice.
    """
    data = dict(load_dataset(folder)) if any(p.is_dir() for p in folder.iterdir()) else {}
    if TAU_GRID and len(data) < 2:
        raise SystemExit(
            f"--tau-grid needs a --hyper-from folder of at least two class sub-folders (the "
            f"multi-task log score tunes the OU noise), got {folder}"
        )
    onset_base = {k: v for k, v in BEST_CANDIDATES[0].items() if k not in TUNED_KEYS}
    start_base = {k: v for k, v in PAPER.items() if k not in ("n_basis", "noise")}
    onset_grid = {**TUNING_GRID, "onset_threshold": ONSET_GRID}
    if len(data) >= 2:
        demos = {k: [r.position for r in v] for k, v in data.items()}
        times = {k: [r.time for r in v] for k, v in data.items()}
        on = tune_multi_task(demos, times, onset_base, onset_grid)
        st = tune_multi_task(demos, times, start_base, TUNING_GRID)
        n_demos = sum(map(len, demos.values()))
        how = f"{n_demos} demonstrations of {len(demos)} classes, 5-fold log score"
    else:
        paths = sorted(folder.rglob("record*.txt"))
        if not paths:
            raise SystemExit(f"--hyper-from {folder}: no record*.txt files found")
        recs = [load_record(p) for p in paths]
        positions, stamps = [r.position for r in recs], [r.time for r in recs]
        on = tune_single_task(positions, stamps, onset_base, onset_grid)
        st = tune_single_task(positions, stamps, start_base, TUNING_GRID)
        how = f"{len(recs)} single-class demonstrations, 5-fold predictive likelihood"
    onset_params = {**BEST_CANDIDATES[0], **{k: on.best_params[k] for k in TUNED_KEYS}}
    start_params = {**PAPER, "n_basis": st.best_params["n_basis"], "noise": st.best_params["noise"]}
    if TAU_GRID:
        # second stage: Ornstein-Uhlenbeck noise, (noise, tau) on the same data, M and the
        # onset threshold kept from the first stage
        grid = {"noise": OU_NOISE_GRID, "noise_time_constant": TAU_GRID}
        onset_params = dict(tune_multi_task(demos, times, onset_params, grid).best_params)
        start_params = dict(tune_multi_task(demos, times, start_params, grid).best_params)
        how += "; then OU noise (noise, tau) with M and the threshold kept"
    BEST_CANDIDATES[:] = [onset_params, start_params]
    PAPER.update(start_params)
    pick = lambda p, keys: {k: p.get(k) for k in keys}  # noqa: E731
    keys = (*TUNED_KEYS, "noise_time_constant")
    return (
        f"chosen on {folder} ({how}): onset-aligned {pick(onset_params, keys)}, "
        f"from-start {pick(start_params, keys[:2] + keys[3:])}"
    )


Model = Baseline2017 | SelectedModel | IntentionModel | PooledModel
"""What :func:`make_model` builds: every model answers ``fit`` and ``predict``."""


def make_model(method: str) -> Model:
    if method == "2017":
        return Baseline2017(n_basis=5, noise=1e-5)
    if method == "select":
        return SelectedModel(BEST_CANDIDATES, n_folds=INNER_FOLDS, fractions=(0.3,), windows=(0.5,))
    if method == "onset":
        return IntentionModel(**BEST_CANDIDATES[0])
    if method == "onset-wrench":
        # positions decide the task, the wrench (dims 3-8) only the duration; the wrench
        # noise is set per fold from the training data in evaluate()
        return IntentionModel(
            **{
                **BEST_CANDIDATES[0],
                "recognition_dims": (0, 1, 2),
                "duration_dims": tuple(range(3, 9)),
            }
        )
    if method == "best":
        return PooledModel(BEST_CANDIDATES)
    if method == "pool-cv":
        return PooledModel(BEST_CANDIDATES, weights="cv", n_folds=INNER_FOLDS)
    if method in ("mean", "ml", "distance", "model", "bayes"):
        return IntentionModel(duration_method=method, **PAPER)
    raise ValueError(f"unknown method {method!r}; valid methods are {METHODS}")


def score(
    pred: Prediction, rec_time: NDArray[np.float64], rec_pos: NDArray[np.float64], n_obs: int
) -> tuple[float, float, float]:
    truth = resample_span(rec_time[n_obs - 1 :], rec_pos[n_obs - 1 :])
    guess = resample_span(pred.times, pred.mean[:, :3])
    err = np.linalg.norm(guess - truth, axis=1)
    rmse = float(np.sqrt(np.mean(err**2))) * 1000
    endpoint = float(err[-1]) * 1000
    true_dur = rec_time[-1] - rec_time[0]
    dur_err = abs((pred.end_time - rec_time[0]) - true_dur) / true_dur * 100
    return rmse, endpoint, dur_err


def protocols(observed: Sequence[float], windows: Sequence[float]) -> list[tuple[str, float]]:
    return [("fraction", p) for p in observed] + [("window", w) for w in windows]


def n_observed(rec: Recording, protocol: str, value: float) -> int | None:
    n = len(rec.time)
    if protocol == "fraction":
        k = int(round(value * n))
    else:
        k = int(np.searchsorted(rec.time - rec.time[0], value, side="right"))
    if k >= n - 1:
        return None  # the block would cover the whole movement: not a prediction
    return max(k, 2)


def predict(
    model: Model, t: NDArray[np.float64], y: NDArray[np.float64], mixture: bool
) -> tuple[Prediction, str]:
    """Return the scored prediction and the recognised (MAP) task.

    With ``mixture``, the mixture over tasks; otherwise, and for models without
    ``predict_mixture`` (the 2017 baseline), the MAP task's continuation.
    """
    if mixture and hasattr(model, "predict_mixture"):
        pred = model.predict_mixture(t, y)
        return pred, pred.recognition.map_task
    pred = model.predict(t, y)
    return pred, pred.task


def evaluate(
    name: str,
    data: Mapping[str, list[Recording]],
    methods: Sequence[str],
    observed: Sequence[float],
    windows: Sequence[float],
    limit: int | None = None,
    mixture: bool = False,
) -> list[dict[str, Any]]:
    tasks = list(data)
    items = [(k, i) for k in tasks for i in range(len(data[k]))]
    if limit and limit < len(items):  # a limit of at least every test evaluates them all
        rng = np.random.default_rng(0)
        items = [items[j] for j in sorted(rng.choice(len(items), limit, replace=False))]
    Key = tuple[str, str, float]  # (method, protocol, observed)
    acc: dict[Key, list[tuple[bool, float, float, float, float]]] = {}
    skipped: dict[Key, int] = {}
    covering: dict[Key, int] = {}
    chosen = CHOSEN
    for task, i in tqdm(items, desc=f"{name} leave-one-out", unit="test"):
        train = {
            k: [r.position for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks
        }
        times = {k: [r.time for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks}
        rec = data[task][i]
        # the longest training recording: a block lasting longer cannot be explained
        # (IntentionModel refuses it), so such a test is counted as skipped
        longest = max(t[-1] - t[0] for v in times.values() for t in v)
        for method in methods:
            model = make_model(method)
            obs = rec.position
            if method in WRENCH_METHODS:
                fit_demos = {
                    k: [np.c_[r.position, r.wrench] for j, r in enumerate(data[k])
                        if (k, j) != (task, i)]
                    for k in tasks
                }  # fmt: skip
                # wrench noise: its per-axis variance over the training samples (the recorded
                # wrench is close to noise); positions keep the method's noise
                wr = np.concatenate([y[:, 3:] for v in fit_demos.values() for y in v])
                wrench_model = cast(IntentionModel, model)
                pos_noise = np.broadcast_to(np.asarray(wrench_model.noise), (3,))
                wrench_model.noise = np.r_[pos_noise, wr.var(axis=0)]
                model.fit(fit_demos, times)
                obs = np.c_[rec.position, rec.wrench]
            else:
                model.fit(train, times)
            if method == "pool-cv":
                chosen.setdefault(name + " pool-cv weight of onset", []).append(
                    f"{cast(PooledModel, model).pool_weights_[0]:.2f}"
                )
            if method == "select":
                chosen.setdefault(name, []).append(
                    "onset"
                    if cast(SelectedModel, model).best_params_["onset_threshold"] is not None
                    else "start"
                )
            for proto, value in protocols(observed, windows):
                n_obs = n_observed(rec, proto, value)
                if n_obs is None:  # the block would be the whole movement
                    covering[(method, proto, value)] = covering.get((method, proto, value), 0) + 1
                    continue
                if rec.time[n_obs - 1] - rec.time[0] > longest:
                    skipped[(method, proto, value)] = skipped.get((method, proto, value), 0) + 1
                    continue
                t0 = time.perf_counter()
                pred, chosen_task = predict(model, rec.time[:n_obs], obs[:n_obs], mixture)
                ms = (time.perf_counter() - t0) * 1000
                rmse, endpoint, dur_err = score(pred, rec.time, rec.position, n_obs)
                acc.setdefault((method, proto, value), []).append(
                    (chosen_task == task, rmse, endpoint, dur_err, ms)
                )
    rows = []
    for (method, proto, value), res in acc.items():
        a = np.array(res, dtype=float)
        rows.append(
            {
                "dataset": name,
                "method": method,
                "protocol": proto,
                "observed": value,
                "n_tests": len(res),
                "n_skipped_too_long": skipped.get((method, proto, value), 0),
                "recognition_pct": round(100 * a[:, 0].mean(), 2),
                "rmse_mm": round(a[:, 1].mean(), 2),
                "rmse_median_mm": round(float(np.median(a[:, 1])), 2),
                "endpoint_mm": round(a[:, 2].mean(), 2),
                "endpoint_median_mm": round(float(np.median(a[:, 2])), 2),
                "duration_err_pct": round(a[:, 3].mean(), 2),
                "ms_per_prediction": round(float(np.median(a[:, 4])), 3),
                "hyperparameters": HYPER_SOURCE if method != "2017" else "2017 (M = 5, 1e-5)",
                "prediction": "mixture" if mixture and method != "2017" else "map",
            }
        )
    for method in methods:  # say which protocol points have no row, and why
        for proto, value in protocols(observed, windows):
            key = (method, proto, value)
            if key not in acc:
                NO_ROWS.append(
                    {
                        "dataset": name,
                        "method": method,
                        "protocol": proto,
                        "observed": value,
                        "n_skipped_whole_movement": covering.get(key, 0),
                        "n_skipped_too_long": skipped.get(key, 0),
                    }
                )
    return rows


def _restore_fixed_choices() -> None:
    """Undo an earlier run's --inner-folds and --hyper-from choices (same process)."""
    global INNER_FOLDS, HYPER_SOURCE
    INNER_FOLDS, HYPER_SOURCE = _FIXED[0], _FIXED[1]
    BEST_CANDIDATES[:] = [dict(c) for c in _FIXED[2]]
    PAPER.clear()
    PAPER.update(_FIXED[3])


def _overlapping(folder: Path, folders: list[Path]) -> list[Path]:
    """Return the folders of ``folders`` that are ``folder``, lie inside it or hold it."""
    a = folder.resolve()
    out = []
    for f in folders:
        b = f.resolve()
        if a == b or a in b.parents or b in a.parents:
            out.append(f)
    return out


def main(argv: Sequence[str] | None = None) -> None:
    global INNER_FOLDS, HYPER_SOURCE, TAU_GRID
    _restore_fixed_choices()
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--data", required=True, help="dataset folder(s), comma separated (one sub-folder per task)"
    )
    ap.add_argument("--observed", default="0.2,0.3,0.4,0.5,0.7,0.9", help="observed fractions")
    ap.add_argument("--window-s", default="0.3,0.5,0.8", help="observed windows in seconds")
    ap.add_argument("--methods", default=",".join(METHODS), help=f"comma separated, from {METHODS}")
    ap.add_argument("--json", type=Path, help="write the rows to this JSON file")
    ap.add_argument("--inner-folds", type=int, default=INNER_FOLDS,
                    help="inner cross-validation folds of select and pool-cv")  # fmt: skip
    ap.add_argument("--plots", type=Path, help="write accuracy-curve figures (PNG) to this folder")
    ap.add_argument("--limit", type=int, help="evaluate only this many random tests per dataset")
    ap.add_argument("--hyper-from", type=Path,
                    help="choose M, noise and onset threshold on this folder of record*.txt "
                    "(e.g. ../shared/seed-data/traj1) instead of the fixed values")  # fmt: skip
    ap.add_argument("--prediction", choices=("map", "mixture"), default="map",
                    help="continuation scored: the MAP task's, or the mixture over tasks "
                    "weighted by their posterior")  # fmt: skip
    ap.add_argument("--tau-grid", default="",
                    help="with a multi-class --hyper-from: also tune OU noise over these "
                    "correlation times (s), e.g. 0.05,0.1,0.2")  # fmt: skip
    args = ap.parse_args(argv)
    CHOSEN.clear()  # the choices of this run only (main may be called more than once)
    NO_ROWS.clear()
    try:
        observed = parse_number_list(args.observed, "--observed", 0.0, 1.0, True, True)
        windows = parse_number_list(args.window_s, "--window-s", 0.0, np.inf, True, True)
        TAU_GRID = (
            tuple(parse_number_list(args.tau_grid, "--tau-grid", 0.0, np.inf, True))
            if args.tau_grid
            else ()
        )
    except ValueError as exc:
        ap.error(str(exc))
    if args.inner_folds < 2:
        ap.error(f"--inner-folds must be >= 2, got {args.inner_folds}")
    if args.limit is not None and args.limit < 1:
        ap.error(f"--limit must be >= 1, got {args.limit}")
    if not observed and not windows:
        ap.error("--observed and --window-s are both empty: no protocol to evaluate")
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    for m in methods:
        if m not in METHODS:
            ap.error(f"unknown method {m!r}; valid methods are {METHODS}")
    if not methods:
        ap.error(f"--methods needs at least one method from {METHODS}")
    twice = sorted({m for m in methods if methods.count(m) > 1})
    if twice:
        ap.error(f"--methods lists {twice} more than once (its tests would be counted twice)")
    folders = [Path(f.strip()) for f in args.data.split(",") if f.strip()]
    names = [f.name for f in folders]
    if not folders or len(set(names)) != len(names):
        # rows are labelled by the folder's name
        ap.error(f"--data needs folders with distinct names, got {args.data!r}")
    if TAU_GRID and args.hyper_from is None:
        ap.error("--tau-grid tunes the OU noise on the --hyper-from demonstrations: give both")
    if args.hyper_from is not None and not args.hyper_from.is_dir():
        ap.error(f"--hyper-from expects a folder of recordings, got {args.hyper_from}")
    overlap = [] if args.hyper_from is None else _overlapping(args.hyper_from, folders)
    if overlap:
        # the grid is searched on other demonstrations, never on the evaluated ones
        ap.error(
            f"--hyper-from {args.hyper_from} overlaps the evaluated --data folder(s) "
            f"{[str(f) for f in overlap]}: hyperparameters would be tuned on test demonstrations"
        )
    try:  # every dataset is read before any work
        datasets = {f.name: dict(load_dataset(f)) for f in folders}
    except ValueError as exc:
        ap.error(str(exc))
    INNER_FOLDS = args.inner_folds
    if args.hyper_from is not None:
        HYPER_SOURCE = tune_hyperparameters(args.hyper_from)
        print(HYPER_SOURCE)
    t_start = time.perf_counter()
    rows = []
    for name, data in datasets.items():
        rows += evaluate(
            name, data, methods, observed, windows, args.limit, args.prediction == "mixture"
        )
    cols = ("obs", "n", "rec%", "rmse", "med", "end", "dur%", "ms")
    hdr = f"{'dataset':8s} {'method':9s} {'protocol':8s} " + " ".join(f"{c:>6s}" for c in cols)
    print(hdr)
    for r in rows:
        print(
            f"{r['dataset']:8s} {r['method']:9s} {r['protocol']:8s} {r['observed']:5.2f} "
            f"{r['n_tests']:4d} "
            f"{r['recognition_pct']:6.1f} {r['rmse_mm']:6.1f} {r['rmse_median_mm']:6.1f} "
            f"{r['endpoint_mm']:6.1f} {r['duration_err_pct']:6.1f} {r['ms_per_prediction']:6.2f}"
        )
    for name, picks in CHOSEN.items():
        print(f"{name}: choice per fold { {p: picks.count(p) for p in sorted(set(picks))} }")
    for r in NO_ROWS:
        print(
            f"no row for {r['dataset']} {r['method']} {r['protocol']} {r['observed']:g}: every "
            f"test skipped ({r['n_skipped_whole_movement']} would observe the whole movement, "
            f"{r['n_skipped_too_long']} last longer than the longest training demonstration)",
            file=sys.stderr,
        )
    if args.plots:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from predictor.plotting import plot_accuracy

        args.plots.mkdir(parents=True, exist_ok=True)
        for name in sorted({r["dataset"] for r in rows}):
            for proto in sorted({r["protocol"] for r in rows if r["dataset"] == name}):
                fig = plot_accuracy(rows, name, proto)
                fig.savefig(args.plots / f"accuracy_{name}_{proto}.png", dpi=120)
                plt.close(fig)
        print(f"wrote figures to {args.plots}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1))
        meta = {
            "script": "seed_eval.py",
            "argv": sys.argv if argv is None else ["seed_eval.py", *argv],
            "data": [str(f) for f in folders],
            "methods": methods,
            "observed": observed,
            "window_s": windows,
            "prediction": args.prediction,
            "limit": args.limit,
            "limit_seed": 0,
            "inner_folds": INNER_FOLDS,
            "hyper_from": None if args.hyper_from is None else str(args.hyper_from),
            "hyperparameters": HYPER_SOURCE,
            "onset_params": BEST_CANDIDATES[0],
            "start_params": BEST_CANDIDATES[1],
            "paper_params": PAPER,
            # per dataset, what the inner cross-validation chose in the leave-one-out folds
            # (pool-cv: the pool weight of the onset-aligned member; select: the member)
            "choices_per_fold": {
                name: {p: picks.count(p) for p in sorted(set(picks))}
                for name, picks in CHOSEN.items()
            },
            # protocol points where every test was skipped, so no row was written
            "protocols_without_rows": NO_ROWS,
            "wall_s": round(time.perf_counter() - t_start, 2),
        }
        Path(f"{args.json.with_suffix('')}.config.json").write_text(
            json.dumps(meta, indent=1, default=str) + "\n"
        )
        print(f"wrote {len(rows)} rows to {args.json} (configuration: .config.json beside it)")


if __name__ == "__main__":
    main()
