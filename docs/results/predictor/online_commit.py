#!/usr/bin/env python
"""Does the online commit rule stall rather than commit to the wrong task? Recorded data.

``IntentionPredictor`` (issue 4, item 8) declares a task once its posterior reaches a
threshold and otherwise reports "undecided", so that a robot can wait instead of executing the
wrong task; by default the decision then sticks. This script measures it on the recorded
demonstrations of ``../shared/seed-data``: leave-one-out, every held-out recording streamed
one sample at a time through the predictor, for every threshold in ``THRESHOLDS``:

* ``committed_pct``: recordings on which it committed before the end;
* ``wrong_pct``: recordings on which it committed to a task other than the true one;
* ``commit_fraction_median``: median share of the recording seen when it committed.

Configurations (``IntentionModel`` settings, none chosen on the recordings):

* ``noise=None``: white noise at each ProMP's residual variance (the constructor default
  before 2026-12-13, sixth session), otherwise the constructor defaults;
* ``white 1e-5``: the constructor defaults since then, which are the onset-aligned
  white-noise model of ``scripts/seed_eval.py`` (M = 12, noise 1e-5, 5 mm onset) and the
  agent's defaults in ``scripts/configs/promp.yaml``;
* ``ou onset`` and ``ou start``: the two correlated-noise (Ornstein-Uhlenbeck) members of the
  declared v3 run of docs/predictor.md, with the hyperparameters chosen on simulated
  demonstrations, read from ``v3sim_ou_<dataset>_poolcv.json``.

Each configuration is also run ``calibrated``: in every leave-one-out fold a posterior
temperature is fitted on the training recordings only
(:func:`predictor.calibration.fit_temperature`, 5 inner folds, observed fractions 0.1-0.9)
and the commit rule compares the tempered probability with the threshold
(``IntentionPredictor(temperature=...)``); ``temperature_median`` is the median over folds.

A decision that sticks is the first sample whose MAP probability reaches the threshold
(``IntentionPredictor(sticky=True)``); the script records the task log evidences at every
sample once and applies every threshold and temperature to them. The (dataset,
configuration) runs go to two worker processes. Writes ``online_commit.json`` beside itself;
about 15 minutes on two cores::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/online_commit.py
"""

import ast
import json
import os
import platform
import re
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from tqdm import tqdm

from predictor.calibration import fit_temperature, tempered_posterior
from predictor.io import load_dataset
from predictor.online import IntentionPredictor
from predictor.recognition import IntentionModel

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[2] / ".." / "shared" / "seed-data"
THRESHOLDS = (0.9, 0.95, 0.99)
WHITE = dict(n_basis=12, noise=1e-5, onset_threshold=0.005)
START = dict(onset_threshold=None, onset_prior=False, relative_to_start=False)


def declared_ou(dataset: str) -> dict[str, dict]:
    """Return the OU members of the declared v3 run, parsed from its JSON."""
    name = {"heights": "Heights", "FLT": "FLT"}[dataset]
    rows = json.loads((HERE / f"v3sim_ou_{name}_poolcv.json").read_text())
    text = rows[0]["hyperparameters"]
    onset, start = (ast.literal_eval(m) for m in re.findall(r"\{[^}]*\}", text))
    return {"ou onset": onset, "ou start": {**start, **START}}


def traces(cfg: dict, data: dict) -> list[tuple]:
    """Per held-out recording: true task, MAP tasks, log evidences, fold temperature."""
    out = []
    items = [(k, i) for k in data for i in range(len(data[k]))]
    for task, i in tqdm(items, desc=str(cfg), leave=False):
        train = {k: [r for j, r in enumerate(v) if (k, j) != (task, i)] for k, v in data.items()}
        demos = {k: [r.position for r in v] for k, v in train.items()}
        times = {k: [r.time for r in v] for k, v in train.items()}
        model = IntentionModel(**cfg).fit(demos, times=times)
        beta = fit_temperature(cfg, demos, times)
        online = IntentionPredictor(model, threshold=1.0)
        rec = data[task][i]
        maps, evs = [], []
        for t, y in zip(rec.time, rec.position, strict=True):
            r = online.update(t, y).recognition
            maps.append(r.map_task)
            evs.append(r.log_evidence)
        out.append((task, maps, np.array(evs), beta))
    return out


def summarise(tr, threshold: float, calibrated: bool) -> dict:
    """Commit, wrong-commit rates and the median share seen at the commit."""
    committed = wrong = 0
    shares = []
    for task, maps, evs, beta in tr:
        conf = tempered_posterior(evs, beta if calibrated else 1.0).max(axis=1)
        hit = np.flatnonzero(conf >= threshold)
        if hit.size:
            committed += 1
            wrong += maps[hit[0]] != task
            shares.append((hit[0] + 1) / conf.size)
    n = len(tr)
    return {
        "threshold": threshold,
        "calibrated": calibrated,
        "temperature_median": float(np.median([b for *_, b in tr])) if calibrated else 1.0,
        "n_tests": n,
        "committed_pct": round(100 * committed / n, 1),
        "wrong_pct": round(100 * wrong / n, 1),
        "commit_fraction_median": round(float(np.median(shares)), 3) if shares else None,
    }


def run(job: tuple[str, str, dict]) -> list[dict]:
    """All rows of one (dataset, configuration)."""
    dataset, name, cfg = job
    tr = traces(cfg, dict(load_dataset(DATA / dataset)))
    return [
        {"dataset": dataset, "config": name, "settings": cfg, **summarise(tr, thr, cal)}
        for cal in (False, True)
        for thr in THRESHOLDS
    ]


def main():
    """Run every configuration on both datasets and write the JSON."""
    jobs = [
        (dataset, name, cfg)
        for dataset in ("heights", "FLT")
        for name, cfg in {
            "noise=None": {"noise": None},
            "white 1e-5": WHITE,
            **declared_ou(dataset),
        }.items()
    ]
    with ProcessPoolExecutor(max_workers=2) as pool:
        rows = [row for rows in pool.map(run, jobs) for row in rows]
    for row in rows:
        print(
            f"{row['dataset']:8s} {row['config']:11s} "
            f"{'calibrated' if row['calibrated'] else 'plain':10s} thr {row['threshold']:.2f}: "
            f"committed {row['committed_pct']:5.1f} %, wrong {row['wrong_pct']:5.1f} %, "
            f"at {row['commit_fraction_median']}, temperature {row['temperature_median']:.3g}"
        )
    meta = {"python": platform.python_version(), "numpy": np.__version__,
            "cpu_count": os.cpu_count()}  # fmt: skip
    (HERE / "online_commit.json").write_text(json.dumps({"rows": rows, **meta}, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
