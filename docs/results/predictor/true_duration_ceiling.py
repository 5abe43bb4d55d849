#!/usr/bin/env python
"""How much of the recorded-data gap is the duration estimate? The declared model told T.

Issue 4 says of heights that "the duration estimate is what limits" and quotes, for an
independent Bayesian treatment, 76 % / 28 mm at 30 % observed and 81 % / 20 mm when told the
true duration, against targets of 80 % / 25 mm. This script measures the same ceiling for the
project's declared model: leave-one-out on ``../shared/seed-data``, each member of the
declared v3 run of docs/predictor.md (hyperparameters chosen on simulated demonstrations,
parsed from ``v3sim_ou_<dataset>_poolcv.json``) is run twice on every observed block,

* ``estimated``: as declared, the duration marginalised over the grid (for heights, where
  the inner cross-validation gave the onset-aligned member weight 0 in every fold, the
  ``ou start`` rows reproduce the declared ``pool-cv`` figures exactly);
* ``true``: the model told the held-out recording's own duration (its length from the
  first sample for the from-start member; from the onset, detected on the whole recording,
  to the end for the onset-aligned one) by
  :meth:`~predictor.recognition.IntentionModel.with_known_duration`: each task's evidence is
  ``p(y | T, task) p(T | task)``;
* ``true, likelihood only``: the same duration with the prior term dropped
  (``duration_prior=False``: the tasks compared by ``p(y | T, task)`` alone), as the env's
  true-duration reference (``predictor.references.ProMPTrueDurationAgent``) does by default.

Scored with ``scripts/seed_eval.py``'s own functions (observed blocks, remainder RMSE on 50
resampled points, endpoint and duration errors). Nothing is tuned here; the true duration is
the leak, on purpose: it is a ceiling, not a method. Writes ``true_duration_ceiling.json``
beside itself; about a minute on one core::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/true_duration_ceiling.py
"""

from __future__ import annotations

import importlib.util
import json
import platform
import sys
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np
from tqdm import tqdm

from predictor.duration import detect_onset
from predictor.io import load_dataset
from predictor.recognition import IntentionModel

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DATA = ROOT / ".." / "shared" / "seed-data"
OBSERVED = (0.2, 0.3, 0.4, 0.5, 0.7, 0.9)
WINDOWS = (0.3, 0.5, 0.8)

sys.path.insert(0, str(HERE))
from online_commit import declared_ou  # noqa: E402

_SPEC = importlib.util.spec_from_file_location("seed_eval", ROOT / "scripts" / "seed_eval.py")
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)


def true_duration(model: IntentionModel, rec, n_obs: int) -> float:
    """Return the held-out recording's duration in the model's convention.

    From the first sample for a from-start model; from the onset to the end for an
    onset-aligned one, the onset detected on the whole recording (the same threshold crossing
    the model finds in the observed block once the hand has moved; before that, the true
    wait, which the block does not show yet).
    """
    t, y = rec.time - rec.time[0], rec.position
    onset = 0.0
    if model.onset_threshold is not None:
        od = [d for d in model.onset_dims if d < y.shape[1]]
        found = detect_onset(t, y[:, od], model.onset_threshold)
        onset = 0.0 if found is None else found
    return max(float(t[-1]) - onset, float(t[n_obs - 1]) - onset, 0.05)


def run(dataset: str, name: str, cfg: dict) -> list[dict]:
    """Rows of one declared member on one dataset, estimated and true duration."""
    data = dict(load_dataset(DATA / dataset))
    items = [(k, i) for k in data for i in range(len(data[k]))]
    acc: dict[tuple, list] = {}
    for task, i in tqdm(items, desc=f"{dataset} {name}", leave=False):
        train = {k: [r for j, r in enumerate(v) if (k, j) != (task, i)] for k, v in data.items()}
        model = IntentionModel(**cfg).fit(
            {k: [r.position for r in v] for k, v in train.items()},
            times={k: [r.time for r in v] for k, v in train.items()},
        )
        longest = max(r.time[-1] - r.time[0] for v in train.values() for r in v)
        rec = data[task][i]
        for proto, value in seed_eval.protocols(OBSERVED, WINDOWS):
            n_obs = seed_eval.n_observed(rec, proto, value)
            if n_obs is None or rec.time[n_obs - 1] - rec.time[0] > longest:
                continue
            t, y = rec.time[:n_obs], rec.position[:n_obs]
            dur = true_duration(model, rec, n_obs)
            for told, m in (
                ("estimated", model),
                ("true", model.with_known_duration(dur)),
                ("true, likelihood only", model.with_known_duration(dur, duration_prior=False)),
            ):
                pred = m.predict(t, y)
                rmse, endpoint, dur_err = seed_eval.score(pred, rec.time, rec.position, n_obs)
                acc.setdefault((told, proto, value), []).append(
                    (pred.task == task, rmse, endpoint, dur_err)
                )
    rows = []
    for (told, proto, value), res in acc.items():
        a = np.array(res, dtype=float)
        rows.append(
            {
                "dataset": dataset, "member": name, "duration": told, "protocol": proto,
                "observed": value, "n_tests": len(res),
                "recognition_pct": round(100 * a[:, 0].mean(), 2),
                "rmse_mm": round(a[:, 1].mean(), 2),
                "endpoint_mm": round(a[:, 2].mean(), 2),
                "duration_err_pct": round(a[:, 3].mean(), 2),
            }
        )  # fmt: skip
    return rows


def main() -> None:
    """Run every member of both datasets and write the JSON."""
    rows, members = [], {}
    for dataset in ("heights", "FLT"):
        for name, cfg in declared_ou(dataset).items():
            members[f"{dataset} {name}"] = cfg
            rows += run(dataset, name, cfg)
    for r in rows:
        print(
            f"{r['dataset']:8s} {r['member']:9s} {r['duration']:21s} {r['protocol']:8s} "
            f"{r['observed']:4.2f} n={r['n_tests']:3d} {r['recognition_pct']:6.1f} % "
            f"{r['rmse_mm']:6.1f} mm  duration error {r['duration_err_pct']:5.1f} %"
        )
    out = {
        "script": "docs/results/predictor/true_duration_ceiling.py",
        "members": members,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "rows": rows,
    }
    (HERE / "true_duration_ceiling.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
