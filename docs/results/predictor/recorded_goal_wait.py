#!/usr/bin/env python
"""The recorded people's wait at the goal as the arrival model sees it.

``IntentionModel(arrival_threshold=a)`` runs T from the onset to the arrival (the first time
the hand is within ``a`` of its final position) and adds the task's median wait after the
arrival as a fraction of T (``end_dwell_ratio_``). Here, fitted on every recording of
``../shared/seed-data/{heights,FLT}``, for a = 5 mm and 1 cm (the FLT-v1 agent's 1 cm): that
median ratio per task (docs/predictor.md, "Arrival"). Writes ``recorded_goal_wait.json`` beside
itself; seconds::

    .venv/bin/python docs/results/predictor/recorded_goal_wait.py
"""

from __future__ import annotations

import json
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

from predictor.io import load_dataset
from predictor.recognition import IntentionModel

ROOT = Path(__file__).resolve().parents[3]
SEED_DATA = ROOT.parent / "shared" / "seed-data"
THRESHOLDS_M = (0.005, 0.01)


def main() -> dict:
    """Print and write the median wait-to-duration ratio per dataset, threshold and task."""
    out: dict = {}
    for dataset in ("heights", "FLT"):
        data = load_dataset(SEED_DATA / dataset)
        demos = {k: [r.position for r in v] for k, v in data.items()}
        times = {k: [r.time for r in v] for k, v in data.items()}
        for a in THRESHOLDS_M:
            model = IntentionModel(n_basis=8, noise=1e-5, arrival_threshold=a).fit(demos, times)
            ratios = {k: round(100 * v, 1) for k, v in model.end_dwell_ratio_.items()}
            out.setdefault(dataset, {})[f"{a * 1000:g} mm"] = ratios
            print(dataset, f"{a * 1000:g} mm", ratios, "(% of T)")
    (Path(__file__).with_suffix(".json")).write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
