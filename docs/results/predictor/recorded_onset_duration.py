#!/usr/bin/env python
"""Correlation of the recorded waits and movement durations, in log, per class.

Per class of ``../shared/seed-data/{heights,FLT}``: the onset (wait) of each recording, the
first time the hand is 5 mm from its first sample (:func:`predictor.duration.detect_onset`, the
model's default ``onset_threshold``), and the duration after it, to the last sample; then the
correlation of (log wait, log duration) as the joint prior fits it
(:meth:`predictor.duration.OnsetDurationPrior.fit`: waits floored at 0.01 s). docs/predictor.md,
"Time modulation". Writes ``recorded_onset_duration.json`` beside itself; a few seconds::

    .venv/bin/python docs/results/predictor/recorded_onset_duration.py
"""

from __future__ import annotations

import json
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np

from predictor.duration import OnsetDurationPrior, detect_onset
from predictor.io import load_dataset

ROOT = Path(__file__).resolve().parents[3]
SEED_DATA = ROOT.parent / "shared" / "seed-data"
ONSET_M = 0.005


def main() -> list[dict]:
    """Print and write one row per class."""
    rows = []
    for dataset in ("heights", "FLT"):
        for task, recs in load_dataset(SEED_DATA / dataset).items():
            waits, durations = [], []
            for r in recs:
                t = r.time - r.time[0]
                on = detect_onset(t, r.position, ONSET_M)
                on = 0.0 if on is None or on >= t[-1] else on  # as IntentionModel.fit
                waits.append(on)
                durations.append(t[-1] - on)
            cov = np.array(OnsetDurationPrior.fit(waits, durations).cov)
            rows.append({
                "dataset": dataset, "task": task, "n": len(recs),
                "log_corr": round(float(cov[0, 1] / np.sqrt(cov[0, 0] * cov[1, 1])), 3),
            })  # fmt: skip
            print(rows[-1])
    Path(__file__).with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")
    return rows


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
