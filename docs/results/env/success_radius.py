#!/usr/bin/env python
"""How many recorded end points a success radius covers, and the recorded end-point scatter.

Over the recorded classes of ``../shared/seed-data/{heights,FLT}``: the share of the end points
within 3 cm and within 1 cm of their class mean end point (per class and pooled,
:func:`icub_collab_env.faithfulness.success_radius_coverage`), the per-axis end-point std (cm;
per class, and its range over the classes and axes) and the RMS 3-D distance of the end points
to their class mean (cm; per class and pooled). docs/env.md, "Success radius". Writes
``success_radius.json`` beside itself; a few seconds::

    .venv/bin/python docs/results/env/success_radius.py
"""

from __future__ import annotations

import json
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np

from icub_collab_env.faithfulness import RECORDED_TASKS, success_radius_coverage
from icub_collab_env.records import load_class

ROOT = Path(__file__).resolve().parents[3]
SEED_DATA = ROOT.parent / "shared" / "seed-data"


def main() -> dict:
    """Print and write the coverage and the scatter."""
    out: dict = {
        "coverage_3cm": success_radius_coverage(SEED_DATA, radius=0.03),
        "coverage_1cm": success_radius_coverage(SEED_DATA, radius=0.01),
    }
    std, rms, sq = {}, {}, []
    for task, (_, classes) in RECORDED_TASKS.items():
        for cls in classes:
            ends = np.array([t[-1] for t in load_class(SEED_DATA / task / cls)])
            dev = ends - ends.mean(axis=0)
            std[f"{task}/{cls}"] = np.round(ends.std(axis=0) * 100, 2).tolist()
            rms[f"{task}/{cls}"] = round(float(np.sqrt((dev**2).sum(axis=1).mean())) * 100, 2)
            sq.append((dev**2).sum(axis=1))
    axes = np.concatenate(list(std.values()))
    out["end_std_per_axis_cm"] = std
    out["end_std_per_axis_range_cm"] = [float(axes.min()), float(axes.max())]
    out["end_rms_3d_cm"] = rms
    out["end_rms_3d_all_cm"] = round(float(np.sqrt(np.concatenate(sq).mean())) * 100, 2)
    print(json.dumps(out, indent=1))
    Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
