#!/usr/bin/env python
"""Where the full guided Sorting demonstrations end: distance and orientation error to the goal.

For ``Sorting-v0`` and ``Sorting-v1``, 20 full demonstrations per bin (front, left), seeds
0..39 (:func:`icub_collab_env.faithfulness.simulate_demos`, the person never lets go): per
demonstration the distance of the last palm position to the bin's goal and the angle of the
last palm orientation to the bin's drop gesture (``info["goal_distance"]`` and
``info["orientation_error"]`` of the env). Per version: how many end within the 3 cm success
radius, the largest distance, the median and largest orientation error (degrees) and how many
count as successes (3 cm and 20 degrees). docs/env.md, "v1 against the recorded ranges"
(Sorting-v1) and "v0 notes" (Sorting). Writes ``sorting_full_demos.json`` beside itself;
about 1 min::

    MUJOCO_GL=egl .venv/bin/python docs/results/env/sorting_full_demos.py
"""

from __future__ import annotations

import json
import os
import warnings
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
warnings.filterwarnings("ignore", category=DeprecationWarning)

import numpy as np  # noqa: E402

from icub_collab_env.faithfulness import simulate_demos  # noqa: E402
from icub_collab_env.robot import quat_angle  # noqa: E402
from icub_collab_env.tasks import TASKS  # noqa: E402

N_PER_TARGET, SEED = 20, 0
RADIUS_M, ANGLE_DEG = 0.03, 20.0


def main() -> dict:
    """Print and write one entry per version."""
    spec = TASKS["sorting"]
    out = {}
    for version in ("v0", "v1"):
        env_id = f"icub_collab_env/Sorting-{version}"
        demos = simulate_demos(env_id, N_PER_TARGET, seed=SEED)
        dist = np.array([
            np.linalg.norm(d["hand"][-1] - np.array(spec.goals[d["target_index"]]))
            for d in demos
        ])  # fmt: skip
        ori = np.degrees([
            quat_angle(d["quat"][-1], np.array(spec.goal_quats[d["target_index"]]))
            for d in demos
        ])  # fmt: skip
        out[env_id] = {
            "seeds": [int(demos[0]["seed"]), int(demos[-1]["seed"])],
            "n": len(demos),
            "within_3cm": int(np.sum(dist <= RADIUS_M)),
            "distance_max_cm": round(float(dist.max()) * 100, 2),
            "orientation_median_deg": round(float(np.median(ori)), 2),
            "orientation_max_deg": round(float(ori.max()), 2),
            "successes": int(np.sum((dist <= RADIUS_M) & (ori <= ANGLE_DEG))),
        }
        print(env_id, out[env_id])
    Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
