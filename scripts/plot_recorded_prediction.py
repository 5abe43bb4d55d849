#!/usr/bin/env python
"""Figures of the predictor on the recorded 2017 demonstrations (README and docs/predictor.md).

1. ``prediction``: one held-out recorded demonstration, observed for its first ``--observed``
   fraction; the ProMPs (default ``IntentionModel`` settings) are learned from every other
   recorded demonstration of the dataset. Top row: each task's prior mean and +-2 sigma band
   over the phase (the paper's Fig. 5); bottom row: the observed samples, the predicted
   continuation of the recognised task with its +-2 sigma band, and the truth (Fig. 6-7).
2. ``accuracy``: recognition, duration error and remainder RMSE against the observed fraction,
   from JSON files written by ``scripts/seed_eval.py`` (Fig. 17), for the ``--methods`` in them.

Example::

    python scripts/plot_recorded_prediction.py --data ../shared/seed-data/heights --test top:3
        --out assets --accuracy docs/results/predictor/sim_heights_singles.json
        docs/results/predictor/v1sim_ou_heights_poolcv.json   (one command line)
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from predictor.io import load_dataset
from predictor.plotting import plot_accuracy, plot_prediction, plot_prior
from predictor.recognition import IntentionModel


def prediction_figure(data: Path, task: str, index: int, observed: float) -> Figure:
    """Leave one recorded demonstration out, fit the rest, predict it from its first part."""
    recs = load_dataset(data)
    if task not in recs:
        raise ValueError(f"unknown task {task!r}; the dataset has {sorted(recs)}")
    if not 0 <= index < len(recs[task]):
        raise ValueError(f"--test index must be in [0, {len(recs[task])}), got {index}")
    if not 0.0 < observed < 1.0:
        raise ValueError(f"--observed must be in (0, 1), got {observed}")
    test = recs[task].pop(index)
    model = IntentionModel().fit(
        {k: [r.position for r in v] for k, v in recs.items()},
        times={k: [r.time for r in v] for k, v in recs.items()},
    )
    n = max(2, int(round(observed * len(test.time))))
    pred = model.predict(test.time[:n], test.position[:n])
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    plot_prior(model.promps_, axes=axes[0])
    plot_prediction(pred, test.time[:n], test.position[:n], test.time, test.position,
                    axes=axes[1])  # fmt: skip
    for a in axes[0]:
        a.set_xlabel("phase z")
    for a in axes[1]:
        a.set_xlabel("time (s)")
    ok = "right" if pred.task == task else "wrong"
    fig.suptitle(
        f"{data.name}: held-out '{task}' demonstration {index} ({Path(test.source).parent.name}),"
        f" {observed:.0%} observed; recognised '{pred.task}' ({ok}); ProMPs learned from the"
        f" other {sum(len(v) for v in recs.values())} recordings",
        fontsize="medium",
    )
    fig.tight_layout()
    return fig


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=Path("../shared/seed-data/heights"))
    ap.add_argument("--test", default="top:0", help="TASK:INDEX of the held-out demonstration")
    ap.add_argument("--observed", type=float, default=0.4)
    ap.add_argument("--accuracy", type=Path, nargs="+", help="seed_eval.py JSON files")
    ap.add_argument("--methods", default="2017,bayes,pool-cv", help="methods to draw")
    ap.add_argument("--out", type=Path, default=Path("results/figures"))
    args = ap.parse_args(argv)
    task, _, index = args.test.partition(":")
    if not task or not (index or "0").isdigit():
        ap.error(f"--test expects TASK:INDEX with a non-negative integer index, got {args.test!r}")
    rows = []
    if args.accuracy:  # read before any figure is drawn or written
        keep = set(args.methods.split(","))
        try:
            rows = [
                r
                for f in args.accuracy
                for r in json.loads(f.read_text())
                if r["method"] in keep and r["protocol"] == "fraction"
            ]
        except (OSError, ValueError, TypeError, KeyError) as exc:
            ap.error(f"--accuracy expects JSON files of seed_eval.py rows: {exc}")
        if not rows:
            ap.error(f"no fraction-protocol rows of the methods {sorted(keep)} in {args.accuracy}")
    try:
        fig = prediction_figure(args.data, task, int(index or 0), args.observed)
    except ValueError as exc:
        ap.error(str(exc))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"predictor_{args.data.name}_prediction.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
    if rows:
        fig = plot_accuracy(rows, rows[0]["dataset"], "fraction")
        path = args.out / f"predictor_{rows[0]['dataset']}_accuracy.png"
        fig.savefig(path, dpi=110)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
