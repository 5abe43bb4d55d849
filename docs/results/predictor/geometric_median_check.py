#!/usr/bin/env python
"""A Bayes decision for the remainder RMSE, on simulated heights demonstrations only.

``seed_eval.py`` scores each test by the RMSE of its predicted remainder (prediction and
truth resampled to 50 points) and averages over the tests. Under the task posterior ``w`` and
the tasks' continuations ``g_k``, the point that minimises the expected per-test RMSE is the
weighted geometric median of the ``g_k`` (a per-test RMSE is a Euclidean norm of the 150
resampled coordinates), not the MAP continuation nor the posterior mean. This leave-one-out
over ``results/i4mix/sim_Heights-v3`` (written by ``mixture_check.sh``: Heights-v3, 20 per
target, seed 8000) with the from-start OU model of the declared heights run (M = 8, noise
1e-4, tau 0.2 s) compares, at 20 / 30 / 40 % observed: the MAP, the posterior mean, the
geometric median (Weiszfeld iterations), the geometric median under a sharpened posterior
(``w ** beta``, renormalised) and, as a reference, the true task's continuation. Nothing is
run on the recordings. Writes ``geometric_median_check.json`` beside itself; seconds::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/geometric_median_check.py
"""

from __future__ import annotations

import importlib.util
import json
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np

from predictor.io import load_dataset
from predictor.recognition import IntentionModel
from predictor.selection import resample_span

ROOT = Path(__file__).resolve().parents[3]
_SPEC = importlib.util.spec_from_file_location("seed_eval", ROOT / "scripts" / "seed_eval.py")
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)

DATA = "results/i4mix/sim_Heights-v3"
MODEL = {"n_basis": 8, "noise": 1e-4, "noise_time_constant": 0.2}
FRACTIONS = (0.2, 0.3, 0.4)
BETAS = (2.0, 4.0)


def geometric_median(points: np.ndarray, weights: np.ndarray, iters: int = 200) -> np.ndarray:
    """Weighted geometric median of the rows of ``points`` (Weiszfeld), from the weighted mean."""
    x = weights @ points
    for _ in range(iters):
        c = weights / np.maximum(np.linalg.norm(points - x, axis=1), 1e-12)
        nxt = c @ points / c.sum()
        if np.linalg.norm(nxt - x) < 1e-10:
            return nxt
        x = nxt
    return x


def rmse_mm(guess: np.ndarray, truth: np.ndarray) -> float:
    """Remainder RMSE (mm) of flattened (50, 3) resampled paths, as ``seed_eval.score``."""
    return float(np.sqrt(np.mean(((guess - truth).reshape(-1, 3) ** 2).sum(axis=1)))) * 1000


def main() -> dict:
    """Run the leave-one-out, print and write the summary rows."""
    data = load_dataset(ROOT / DATA)
    tasks = list(data)
    rows: dict[float, list[dict]] = {f: [] for f in FRACTIONS}
    for task in tasks:
        for i, rec in enumerate(data[task]):
            keep = {
                k: [(j, r) for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks
            }
            model = IntentionModel(**MODEL).fit(
                {k: [r.position for _, r in v] for k, v in keep.items()},
                {k: [r.time for _, r in v] for k, v in keep.items()},
            )
            for frac in FRACTIONS:
                n = seed_eval.n_observed(rec, "fraction", frac)
                t, y = rec.time[:n], rec.position[:n]
                truth = resample_span(rec.time[n - 1 :], rec.position[n - 1 :]).ravel()
                preds = [model.predict(t, y, task=k) for k in tasks]
                g = np.array([resample_span(p.times, p.mean[:, :3]).ravel() for p in preds])
                w = preds[0].recognition.posterior
                row = {
                    "map": rmse_mm(g[np.argmax(w)], truth),
                    "posterior_mean": rmse_mm(w @ g, truth),
                    "geometric_median": rmse_mm(geometric_median(g, w), truth),
                    "true_task": rmse_mm(g[tasks.index(task)], truth),
                    "right": tasks[int(np.argmax(w))] == task,
                }
                for beta in BETAS:
                    wb = np.exp(beta * np.log(np.maximum(w, 1e-300)))
                    row[f"geometric_median_beta{beta:g}"] = rmse_mm(
                        geometric_median(g, wb / wb.sum()), truth
                    )
                rows[frac].append(row)
    out = {"data": DATA, "model": MODEL, "fractions": list(FRACTIONS), "rows": []}
    for frac, rs in rows.items():
        right = 100 * float(np.mean([r["right"] for r in rs]))
        summary = {"observed": frac, "n_tests": len(rs), "recognition_pct": round(right, 2)}
        for key in (k for k in rs[0] if k != "right"):
            summary[f"rmse_{key}_mm"] = round(float(np.mean([r[key] for r in rs])), 2)
        out["rows"].append(summary)
        print(summary)
    Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
