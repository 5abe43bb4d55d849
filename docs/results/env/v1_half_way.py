#!/usr/bin/env python
"""When the v1 person covers half of the way: planned skewed phase and measured slow style.

Two figures of docs/env.md that use different clocks:

- planned: the normalised time ``tau`` at which the warped minimum-jerk phase of calibration v1
  (:func:`icub_collab_env.human.skewed_phase`) reaches 0.5, for each skew ``k`` of
  ``human.STYLES_V1`` (``1 - 0.5^(1/k)``; "Human model calibration", v1);
- measured: the median ``progress_50`` of :func:`icub_collab_env.records.progress_times` (half of
  the start-end chord, as a fraction of the movement time from the 5 mm onset to the last
  sample, which includes the 0.1 s settle) per target, over 20 full ``Heights-v1``
  demonstrations per target with the ``slow`` style (seeds 9000..9059), next to the same figure
  pooled over the recorded person the style stands for (rituraj), as in
  ``scripts/fit_human_v2.py`` ("v2", speed profile).

Writes ``v1_half_way.json`` beside itself; about 10 s::

    MUJOCO_GL=egl .venv/bin/python docs/results/env/v1_half_way.py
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
from scipy.optimize import brentq  # noqa: E402

from icub_collab_env.faithfulness import simulate_demos  # noqa: E402
from icub_collab_env.human import STYLES_V1, skewed_phase  # noqa: E402
from icub_collab_env.records import progress_times  # noqa: E402
from predictor.io import load_dataset  # noqa: E402

SEED_DATA = Path(__file__).resolve().parents[3].parent / "shared" / "seed-data"
STYLE, PERSON, N_PER_TARGET, SEED = "slow", "rituraj", 20, 9000


def main() -> dict:
    """Print and write the planned and the measured half-way times."""
    planned = {
        f"{name} (k={s.skew})": round(
            brentq(lambda t, k=s.skew: skewed_phase(t, k)[0] - 0.5, 0, 1), 4
        )
        for name, s in STYLES_V1.items()
        if s.skew != 1.0
    }
    demos = simulate_demos("icub_collab_env/Heights-v1", N_PER_TARGET, seed=SEED, style=STYLE)
    half = [progress_times(d["hand"])["progress_50"] for d in demos]
    measured = {
        name: round(
            float(
                np.median([h for h, d in zip(half, demos, strict=True) if d["target_name"] == name])
            ),
            4,
        )
        for name in dict.fromkeys(d["target_name"] for d in demos)
    }
    recorded = [
        progress_times(r.position)["progress_50"]
        for recs in load_dataset(SEED_DATA / "heights").values()
        for r in recs
        if Path(r.source).parent.name.split("_")[0] == PERSON
    ]
    out = {
        "planned_half_way_tau": planned,
        "measured_v1_slow_progress_50_median": measured,
        "recorded_progress_50_median": {PERSON: round(float(np.median(recorded)), 4)},
        "seeds": [SEED, SEED + len(demos) - 1],
    }
    print(json.dumps(out, indent=1))
    Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
