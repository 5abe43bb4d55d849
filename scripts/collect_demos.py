#!/usr/bin/env python
"""Collect full guided demonstrations (the person never lets go) from an icub_collab_env env.

Writes, in the 2017 ``record<k>.txt`` 13-column layout that ``predictor.io.load_dataset``
reads (one sub-folder per target, k counted per target):

- ``<out>/<target>/record<k>.txt``: time; hand position in the haptic device frame; a wrench
  (columns 5-10, chosen with ``--wrench``); hand position in the iCub root frame. The wrench
  is ``sensor`` (default): the wrist wrench the robot senses (sensor
  ``wrist_force``/``wrist_torque``, what the agent observes: the person's wrench plus the
  hand's weight and inertia), or ``person``: the force and moment the person applies at the
  palm;
- ``<out>/demos.npz``: every demonstration's full state, both wrenches included
  (``time_<i>``, ``hand_<i>``, ``quat_<i>``, ``wrench_<i>``, ``human_wrench_<i>``,
  ``qpos_<i>``, ``qvel_<i>``, ``stop_point_<i>``, ``target_index_<i>``);
- ``<out>/index.csv``: i, target, k, style, seed, samples;
- ``<out>/run.json``: the command's arguments, env id, seed and wrench.

Collecting into a folder that holds an earlier collection (its ``run.json`` and
``index.csv``) first removes the files that collection wrote, so that no stale record of
another run is fitted with the new ones; a folder holding recordings that this script did not
write is refused.

The episodes are run by ``icub_collab_env.faithfulness.simulate_demos``: the targets one after
the other, ``--per-task`` demonstrations each, episode i with seed ``seed + i``.

Examples::

    python scripts/collect_demos.py --env heights --per-task 20 --out results/demos/heights
    # the person's wrench in the records, one folder per task
    for t in heights FLT sorting; do
        python scripts/collect_demos.py --env $t --per-task 20 --wrench person --out demos/$t
    done
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

import icub_collab_env
from icub_collab_env.faithfulness import simulate_demos
from icub_collab_env.records import write_record

#: Record columns 5-10 for --wrench: the key of the ``simulate_demos`` trace stored there.
WRENCH_SOURCES = {"sensor": "wrench", "person": "human_wrench"}

#: Short names accepted for --env: the latest version of each task's id (Heights-v3, FLT-v3:
#: the v2 human kept within the recorded ranges; Sorting-v3: the v2 human with the orientation
#: reference kept within its band). Earlier versions stay available by their full ids.
ALIASES = {task.lower(): env_id for env_id, task, _ in icub_collab_env.LATEST_ENV_IDS}


def resolve_env(name: str) -> str:
    """Env id from an id or a short task name (``heights``, ``flt``, ``sorting``: latest ids)."""
    ids = [e for e, _, _ in icub_collab_env.ALL_ENV_IDS]
    if name in ids:
        return name
    if name.lower() in ALIASES:
        return ALIASES[name.lower()]
    raise ValueError(f"unknown env {name!r}; expected one of {ids} or {sorted(ALIASES)}")


def check_per_task(per_task: int) -> None:
    """Raise ``ValueError`` unless ``per_task`` demonstrations per target can fit a ProMP."""
    if per_task < 2:
        raise ValueError(
            f"per_task must be >= 2 (a ProMP needs two demonstrations), got {per_task}"
        )


def clear_previous(out: Path) -> None:
    """Remove an earlier collection's files from ``out``; refuse recordings of anything else.

    ``fit_promps.py`` reads every ``record*.txt`` below the folder, so records left by an
    earlier, larger collection (or of another env) would be fitted with the new ones while
    ``run.json`` names only the new seed.
    """
    records = sorted(out.rglob("record*.txt")) if out.is_dir() else []
    marks = [out / n for n in ("run.json", "index.csv", "demos.npz") if (out / n).exists()]
    if not records and not marks:
        return
    run, index = out / "run.json", out / "index.csv"
    ours = False
    if run.is_file() and index.is_file():
        try:
            ours = json.loads(run.read_text()).get("script") == "collect_demos.py"
        except (ValueError, AttributeError):
            ours = False
    listed: set[Path] = set()
    if ours:
        with open(index, newline="") as fh:
            listed = {out / r["target"] / f"record{r['k']}.txt" for r in csv.DictReader(fh)}
    foreign = [p for p in records if p not in listed]
    if not ours or foreign:
        example = (foreign or records or marks)[0]
        raise ValueError(
            f"--out {out} already holds files that are not an earlier collect_demos.py run "
            f"(e.g. {example}); expected an empty or new folder, or one written by this script"
        )
    for p in listed:
        p.unlink(missing_ok=True)
    for p in marks:
        p.unlink()
    for sub in out.iterdir():
        if sub.is_dir() and not any(sub.iterdir()):
            sub.rmdir()


def collect(
    env_id: str,
    per_task: int,
    seed: int,
    out: Path,
    progress: bool = True,
    wrench: str = "sensor",
) -> dict:
    """Record the demonstrations and return a summary (also written to ``run.json``).

    ``wrench`` is ``"sensor"`` (the wrist sensor) or ``"person"`` (the person's wrench at the
    palm): what the records' columns 5-10 hold.
    """
    if wrench not in WRENCH_SOURCES:
        raise ValueError(f"wrench must be one of {sorted(WRENCH_SOURCES)}, got {wrench!r}")
    check_per_task(per_task)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out expects a folder, got the file {out}")
    clear_previous(out)
    t0 = time.perf_counter()
    demos = simulate_demos(env_id, per_task, seed=seed, progress=progress)
    out.mkdir(parents=True, exist_ok=True)
    counts: dict[str, int] = {}
    rows, arrays = [], {}
    for i, d in enumerate(demos):
        name = d["target_name"]
        k = counts[name] = counts.get(name, 0) + 1
        folder = out / name
        folder.mkdir(exist_ok=True)
        write_record(folder / f"record{k}.txt", d["time"], d["hand"], d[WRENCH_SOURCES[wrench]])
        rows.append([i, name, k, d["style"], d["seed"], len(d["time"])])
        for key in ("time", "hand", "quat", "wrench", "human_wrench", "qpos", "qvel"):
            arrays[f"{key}_{i}"] = d[key]
        arrays[f"stop_point_{i}"] = np.asarray(d["stop_point"])
        arrays[f"target_index_{i}"] = np.array(d["target_index"])
    np.savez_compressed(out / "demos.npz", **arrays)
    with open(out / "index.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["i", "target", "k", "style", "seed", "samples"])
        writer.writerows(rows)
    summary = {
        "script": "collect_demos.py",
        "env": env_id,
        "per_task": per_task,
        "seed": seed,
        "wrench": wrench,
        "targets": counts,
        "n_demos": len(demos),
        "wall_s": round(time.perf_counter() - t0, 2),
        "argv": sys.argv,
    }
    (out / "run.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--env", default="icub_collab_env/Heights-v0", help="env id or task name")
    ap.add_argument("--per-task", type=int, default=20, help="demonstrations per target")
    ap.add_argument("--seed", type=int, default=0, help="seed of the first demonstration")
    ap.add_argument(
        "--wrench",
        choices=sorted(WRENCH_SOURCES),
        default="sensor",
        help="record columns 5-10: the wrist sensor's wrench (sensor, default, what the agent "
        "observes) or the person's force and moment at the palm (person)",
    )
    ap.add_argument("--out", required=True, type=Path, help="output folder")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        env_id = resolve_env(args.env)
        summary = collect(
            env_id, args.per_task, args.seed, args.out, not args.no_progress, args.wrench
        )
    except ValueError as exc:
        ap.error(str(exc))
    print(
        f"{summary['n_demos']} demonstrations of {env_id} ({args.wrench} wrench) in {args.out} "
        f"({summary['wall_s']} s)"
    )
    return summary


if __name__ == "__main__":
    main()
