"""Record seeded kinesthetic-teaching demonstrations (full guided reaches) from the env.

For each task, writes ``<out>/<task>/record<k>.txt`` in the 2017 13-column layout (time; hand
position in the haptic device frame; the person's force and moment at the palm; hand position in
the iCub root frame), ``<out>/<task>/index.csv`` (k, target, style, seed, samples) and
``<out>/<task>/demos.npz`` with the full state of every demonstration. With ``--layout classes``
the records go to ``<out>/<task>/<target>/sim/record<k>.txt`` instead, the folder layout of the
recorded seed data, so that the same loader reads both.

Example::

    MUJOCO_GL=egl .venv/bin/python scripts/record_demos.py --out results/demos --n 20
"""

from __future__ import annotations

import argparse
import csv
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

import icub_collab_env
from icub_collab_env.faithfulness import simulate_demos
from icub_collab_env.records import write_record

TASK_IDS = {task: env_id for env_id, task, _ in icub_collab_env.ENV_IDS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument(
        "--tasks", nargs="+", default=sorted(TASK_IDS), choices=sorted(TASK_IDS), help="tasks"
    )
    parser.add_argument("--n", type=int, default=20, help="demonstrations per target")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first demonstration")
    parser.add_argument(
        "--layout",
        choices=("flat", "classes"),
        default="flat",
        help="flat: <task>/record<k>.txt; classes: <task>/<target>/sim/record<k>.txt",
    )
    args = parser.parse_args()
    if args.n < 1:
        parser.error(f"--n must be >= 1, got {args.n}")
    for task in args.tasks:
        folder = Path(args.out) / task
        folder.mkdir(parents=True, exist_ok=True)
        demos = simulate_demos(TASK_IDS[task], args.n, seed=args.seed, progress=True)
        rows = []
        arrays: dict[str, np.ndarray] = {}
        for k, d in enumerate(demos, start=1):
            if args.layout == "classes":
                path = folder / d["target_name"] / "sim" / f"record{k}.txt"
                path.parent.mkdir(parents=True, exist_ok=True)
            else:
                path = folder / f"record{k}.txt"
            write_record(path, d["time"], d["hand"], d["human_wrench"])
            rows.append([k, d["target_name"], d["style"], d["seed"], len(d["time"])])
            for key in ("time", "hand", "quat", "wrench", "human_wrench", "qpos", "qvel"):
                arrays[f"{key}_{k}"] = d[key]
            arrays[f"stop_point_{k}"] = d["stop_point"]
            arrays[f"target_index_{k}"] = np.array(d["target_index"])
        np.savez_compressed(folder / "demos.npz", **arrays)
        with open(folder / "index.csv", "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(["k", "target", "style", "seed", "samples"])
            writer.writerows(rows)
        print(f"{task}: {len(demos)} demonstrations in {folder}")


if __name__ == "__main__":
    main()
