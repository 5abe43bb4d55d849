#!/usr/bin/env python
"""The recorded people's rest after the reach: arrival to the end of the recording.

Per class of ``../shared/seed-data/{heights,FLT}``, over the recordings: the recording length,
the wait before the movement (the hand first 5 mm from its start), the movement (wait to the
arrival: the last time the hand is more than 1 cm from its final position) and the rest
(arrival to the last sample), their means and the standard deviations of the movement and
the rest, and the rest's mean share of the recording. A recording's length includes its
rest, so when the rest varies, the true length is a poor anchor for a phase that should end
with the movement (docs/predictor.md, "The declared members told the recorded durations").
Writes ``recorded_rest.json`` beside itself; seconds::

    .venv/bin/python docs/results/predictor/recorded_rest.py
"""

from __future__ import annotations

import json
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np

from predictor.io import load_dataset

ROOT = Path(__file__).resolve().parents[3]
SEED_DATA = ROOT.parent / "shared" / "seed-data"
ONSET_M, ARRIVAL_M = 0.005, 0.01


def phases(t: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Return the length, wait, movement and rest (s) of one recording."""
    moved = np.linalg.norm(y - y[0], axis=1) > ONSET_M
    onset = t[np.argmax(moved)] if moved.any() else t[-1]
    away = np.flatnonzero(np.linalg.norm(y - y[-1], axis=1) > ARRIVAL_M)
    arrival = t[min(away[-1] + 1, t.size - 1)] if away.size else t[0]
    return t[-1] - t[0], onset - t[0], arrival - onset, t[-1] - arrival


def main() -> list[dict]:
    """Print and write one row per class."""
    rows = []
    for dataset in ("heights", "FLT"):
        for task, recs in load_dataset(SEED_DATA / dataset).items():
            a = np.array([phases(r.time, r.position) for r in recs])
            rows.append({
                "dataset": dataset, "task": task, "n": len(recs),
                "length_mean_s": round(float(a[:, 0].mean()), 3),
                "wait_mean_s": round(float(a[:, 1].mean()), 3),
                "movement_mean_s": round(float(a[:, 2].mean()), 3),
                "movement_std_s": round(float(a[:, 2].std()), 3),
                "rest_mean_s": round(float(a[:, 3].mean()), 3),
                "rest_std_s": round(float(a[:, 3].std()), 3),
                "rest_share_mean": round(float((a[:, 3] / a[:, 0]).mean()), 3),
            })  # fmt: skip
            print(rows[-1])
    Path(__file__).with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")
    return rows


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
