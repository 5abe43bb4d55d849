#!/usr/bin/env python
"""Spread of the FLT path lengths, recorded and simulated by FLT-v1 on the three seed blocks.

Per FLT class: the standard deviation (cm, ``ddof=1``) of the path lengths
(:func:`icub_collab_env.records.trajectory_stats`) of the recorded demonstrations and of 20
simulated full demonstrations per target of ``FLT-v1`` on each seed block 0, 1000 and 2000
(:func:`icub_collab_env.faithfulness.simulate_demos`, the demonstrations of
``faithfulness_v1_seed{0,1000,2000}.json``: the script checks that their path-length min and
max are those of the JSON), with the min and max. docs/env.md, "v1 against the recorded
ranges", FLT. Writes ``flt_path_length_std.json`` beside itself; about 10 s::

    MUJOCO_GL=egl .venv/bin/python docs/results/env/flt_path_length_std.py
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

from icub_collab_env.faithfulness import RECORDED_TASKS, simulate_demos  # noqa: E402
from icub_collab_env.records import load_class, trajectory_stats  # noqa: E402

HERE = Path(__file__).resolve().parent
SEED_DATA = HERE.parents[2].parent / "shared" / "seed-data"
SEEDS, N_PER_TARGET = (0, 1000, 2000), 20


def spread(paths: np.ndarray) -> dict[str, float]:
    """Std (ddof=1), min and max of path lengths (m), in cm."""
    return {
        "std_cm": round(float(paths.std(ddof=1)) * 100, 3),
        "min_cm": round(float(paths.min()) * 100, 2),
        "max_cm": round(float(paths.max()) * 100, 2),
    }


def main() -> dict:
    """Print and write the recorded and the simulated spread per class."""
    _, classes = RECORDED_TASKS["FLT"]
    out: dict = {"recorded": {}, "simulated": {}}
    for cls in classes:
        paths = [trajectory_stats(t)["path_length_m"] for t in load_class(SEED_DATA / "FLT" / cls)]
        out["recorded"][cls] = spread(np.array(paths))
    for seed in SEEDS:
        demos = simulate_demos("icub_collab_env/FLT-v1", N_PER_TARGET, seed=seed)
        ref = json.loads((HERE / f"faithfulness_v1_seed{seed}.json").read_text())["demos"]["FLT"]
        block = {}
        for idx, cls in enumerate(classes):
            paths = np.array([
                trajectory_stats(d["hand"])["path_length_m"]
                for d in demos if d["target_index"] == idx
            ])  # fmt: skip
            sim = ref[cls]["simulated"]
            same = np.allclose(
                [paths.min(), paths.max()], [sim["path_length_m_min"], sim["path_length_m_max"]]
            )
            block[cls] = {**spread(paths), "same_demos_as_faithfulness_json": bool(same)}
        out["simulated"][f"seed{seed}"] = block
    print(json.dumps(out, indent=1))
    Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
