#!/usr/bin/env python
"""What a recogniser sees early: direction and covered share of the path, recorded vs v1/v2.

Medians per heights class over the recorded demonstrations and over 20 simulated full
demonstrations per target (seeds 7000..) of Heights-v1 and Heights-v2: the direction of the
displacement from the start (degrees above the horizontal backward axis, atan2(dz, -dx)) and the
share of the path length covered, at 20, 30 and 40 % of the recording. Printed as a markdown
table (docs/env.md, "v2"). About 20 s.

    MUJOCO_GL=egl .venv/bin/python docs/results/env/early_features.py
"""

import os
import warnings
from argparse import ArgumentParser, RawDescriptionHelpFormatter

os.environ.setdefault("MUJOCO_GL", "egl")
warnings.filterwarnings("ignore", category=DeprecationWarning)

import numpy as np  # noqa: E402

from icub_collab_env.faithfulness import simulate_demos  # noqa: E402
from predictor.io import load_dataset  # noqa: E402

FRACTIONS = (0.2, 0.3, 0.4)


def features(hand):
    """Direction (degrees) and covered path share at each fraction of one recording."""
    d = hand - hand[0]
    path = np.concatenate([[0.0], np.linalg.norm(np.diff(hand, axis=0), axis=1).cumsum()])
    out = {}
    for f in FRACTIONS:
        n = int(round(f * len(hand))) - 1
        out[f"dir{f}"] = np.degrees(np.arctan2(d[n, 2], -d[n, 0]))
        out[f"cov{f}"] = path[n] / path[-1]
    return out


def medians(trajs):
    """Median of each feature over trajectories."""
    fs = [features(np.asarray(t)) for t in trajs]
    return {k: float(np.median([f[k] for f in fs])) for k in fs[0]}


def main():
    """Print the table."""
    recorded = load_dataset("../shared/seed-data/heights")
    rec = {k: medians([r.position for r in v]) for k, v in recorded.items()}
    sim = {}
    for ver in ("v1", "v2"):
        demos = simulate_demos(f"icub_collab_env/Heights-{ver}", 20, seed=7000)
        sim[ver] = {k: medians([d["hand"] for d in demos if d["target_name"] == k]) for k in rec}
    print(
        "| class | direction at 20 / 30 / 40 % of the recording, rec | v1 | v2 "
        "| share of the path covered at 30 %, rec | v1 | v2 |"
    )
    print("|---|---|---|---|---|---|---|")
    for k in rec:
        columns = (rec[k], sim["v1"][k], sim["v2"][k])
        dirs = [" / ".join(f"{m[f'dir{f}']:.0f}" for f in FRACTIONS) for m in columns]
        covs = [f"{m['cov0.3']:.2f}" for m in columns]
        print(f"| heights/{k} | " + " | ".join(dirs + covs) + " |")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
