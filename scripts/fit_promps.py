#!/usr/bin/env python
"""Learn one ProMP per task from a folder of demonstrations and save the model.

DIR holds one sub-folder per task (target) with ``record<k>.txt`` files or YARP logs at any
depth, as written by ``scripts/collect_demos.py`` or as in ``../shared/seed-data/heights``.
The model (``predictor.serialization`` npz format) is written to MODEL, and its description
(features, tasks, hyperparameters, data, seed) to ``MODEL`` with the suffix ``.json``.

Example::

    python scripts/fit_promps.py results/demos/heights --out results/models/heights.npz
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from predictor.evaluation import load_config
from predictor.io import Recording, load_dataset
from predictor.recognition import IntentionModel
from predictor.serialization import save_model

sys.path.insert(0, str(Path(__file__).resolve().parent))
from collect_demos import resolve_env

DEFAULT_CONFIG = Path(__file__).resolve().parent / "configs" / "promp.yaml"


def features_of(rec: Recording, features: Sequence[str]) -> np.ndarray:
    """Columns of one recording in the order of ``features``."""
    parts = []
    for f in features:
        if f == "position":
            parts.append(rec.position)
        elif f == "wrench":
            parts.append(rec.wrench)
        elif f == "quat":
            if rec.orientation is None:
                raise ValueError(f"feature 'quat' needs orientations; {rec.source} has none")
            parts.append(rec.orientation)
        else:
            raise ValueError(f"unknown feature {f!r}; expected position, wrench or quat")
    return np.hstack(parts)


def from_npz(data: Path, features: Sequence[str]) -> tuple[dict, dict]:
    """Demonstrations per target from ``demos.npz`` and ``index.csv`` of ``collect_demos.py``."""
    import csv

    arrays = np.load(data / "demos.npz")
    keys = {"position": "hand", "wrench": "wrench", "quat": "quat"}
    demos: dict[str, list] = {}
    times: dict[str, list] = {}
    with open(data / "index.csv") as fh:
        for row in csv.DictReader(fh):
            i, target = row["i"], row["target"]
            cols = [arrays[f"{keys[f]}_{i}"] for f in features]
            demos.setdefault(target, []).append(np.hstack(cols))
            times.setdefault(target, []).append(arrays[f"time_{i}"])
    return demos, times


def fit(data: Path, out: Path, env_id: str | None = None, config: Path | None = None) -> dict:
    """Fit and save the model; return its description."""
    data, out = Path(data), Path(out)
    run = data / "run.json"
    meta = json.loads(run.read_text()) if run.is_file() else {}
    env_id = env_id or meta.get("env") or "icub_collab_env/Heights-v0"
    cfg = load_config(str(config) if config else None, env_id)
    t0 = time.perf_counter()
    if "quat" in cfg["features"] and (data / "demos.npz").is_file():
        # the 13-column records carry no orientation: read collect_demos.py's full states
        demos, times = from_npz(data, cfg["features"])
    else:
        dataset = load_dataset(data)
        demos = {k: [features_of(r, cfg["features"]) for r in v] for k, v in dataset.items()}
        times = {k: [r.time for r in v] for k, v in dataset.items()}
    model = IntentionModel(**cfg["model"]).fit(demos, times)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_model(model, out)
    desc = {
        "script": "fit_promps.py",
        "model": str(out),
        "data": str(data),
        "env": env_id,
        "features": list(cfg["features"]),
        "tasks": list(model.tasks_),
        "n_demos": {k: len(v) for k, v in demos.items()},
        # mean demonstrated end point per task (root frame, m): ProMPAgent(end_point="demos")
        "goal_points": {
            k: np.mean([y[-1, :3] for y in v], axis=0).tolist() for k, v in demos.items()
        },
        "model_params": cfg["model"],
        "data_seed": meta.get("seed"),
        "wall_s": round(time.perf_counter() - t0, 3),
        "argv": sys.argv,
    }
    out.with_suffix(".json").write_text(json.dumps(desc, indent=1) + "\n")
    return desc


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("data", type=Path, help="folder with one sub-folder per task")
    ap.add_argument("--out", required=True, type=Path, help="model file (.npz)")
    ap.add_argument(
        "--env",
        help="env id or task name whose config section to use (default: from DIR/run.json)",
    )
    ap.add_argument(
        "--config", type=Path, default=DEFAULT_CONFIG, help="YAML config keyed by env id"
    )
    args = ap.parse_args(argv)
    try:
        env_id = None if args.env is None else resolve_env(args.env)
        desc = fit(args.data, args.out, env_id, args.config)
    except ValueError as exc:
        ap.error(str(exc))
    n = sum(desc["n_demos"].values())
    tasks = ", ".join(desc["tasks"])
    print(f"fitted {len(desc['tasks'])} ProMPs ({tasks}) on {n} demos -> {args.out}")
    return desc


if __name__ == "__main__":
    main()
