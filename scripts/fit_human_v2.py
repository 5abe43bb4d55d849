#!/usr/bin/env python
"""Fit the speed profiles of the scripted person's styles (calibration v2) to the recordings.

Each style stands for one recorded person (heights: ``fast`` oriane, ``steady`` vassilis,
``careful`` thomas, ``slow`` rituraj; FLT: ``brisk``, both sessions). For each style the script
simulates full guided demonstrations in the v2 env with candidate Beta(a, b) profiles
(:func:`icub_collab_env.human.beta_phase`) and keeps the one whose median times to cover 10, 50
and 90 % of the way (:func:`icub_collab_env.records.progress_times`, as fractions of the
movement time) and median initial dwell (as a fraction of the median movement time: a gentle
start delays the 5 mm onset) are closest to the person's; then it rescales the style's median
movement duration so that the median movement time matches too, and re-checks the best
candidates at that duration. The path shapes are not fitted here: they are the class means of
:func:`icub_collab_env.records.path_shape` (``--shapes`` prints them).

Example::

    python scripts/fit_human_v2.py --data ../shared/seed-data --json results/human_v2_fit.json
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import argparse
import dataclasses
import itertools
import json
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

import icub_collab_env  # noqa: F401
from icub_collab_env.faithfulness import simulate_demos
from icub_collab_env.records import path_shape, progress_times, trajectory_stats
from predictor.io import load_dataset

if TYPE_CHECKING:
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv

#: The recorded person each style stands for: (task, env id, person prefix or None for all).
PEOPLE = {
    "fast": ("heights", "icub_collab_env/Heights-v2", "oriane"),
    "steady": ("heights", "icub_collab_env/Heights-v2", "vassilis"),
    "careful": ("heights", "icub_collab_env/Heights-v2", "thomas"),
    "slow": ("heights", "icub_collab_env/Heights-v2", "rituraj"),
    "brisk": ("FLT", "icub_collab_env/FLT-v2", None),
}
KEYS = ("progress_10", "progress_50", "progress_90")


def person_of(source: str) -> str:
    """Person name of a heights recording (its folder ``<person>_<label>``)."""
    return Path(source).parent.name.split("_")[0]


def recorded_targets(data: Path, task: str, person: str | None) -> dict:
    """Median progress times (pooled) and median movement time per class of one person."""
    rows, movement = [], {}
    for cls, recs in load_dataset(data / task).items():
        mine = [r for r in recs if person is None or person_of(r.source) == person]
        feats = [_features(r.position) for r in mine]
        rows += feats
        movement[cls] = float(np.median([f["movement_s"] for f in feats]))
    return {
        "n": len(rows),
        **{k: float(np.median([f[k] for f in rows])) for k in KEYS + ("dwell_s",)},
        "movement_s": movement,
        "movement_s_all": float(np.median([f["movement_s"] for f in rows])),
    }


def _features(hand: NDArray[np.float64]) -> dict:
    return {**progress_times(hand), "dwell_s": trajectory_stats(hand)["dwell_s"]}


def simulated(env: gym.Env, env_id: str, style: str, n: int, seed: int) -> dict:
    demos = simulate_demos(env_id, n, seed=seed, style=style, env=env)
    names = cast("ICubCollabEnv", env.unwrapped).task_spec.target_names
    feats = [_features(d["hand"]) for d in demos]
    by_class = [d["target_name"] for d in demos]
    movement = {
        cls: float(
            np.median([f["movement_s"] for f, c in zip(feats, by_class, strict=True) if c == cls])
        )
        for cls in names
    }
    return {
        **{k: float(np.median([f[k] for f in feats])) for k in KEYS + ("dwell_s",)},
        "movement_s": movement,
    }


def loss(sim: dict, rec: dict) -> float:
    """Squared differences of the progress fractions and of the dwell / movement time."""
    dwell = (sim["dwell_s"] - rec["dwell_s"]) / rec["movement_s_all"]
    return float(sum((sim[k] - rec[k]) ** 2 for k in KEYS) + dwell**2)


def with_style(env: gym.Env, style: str, **changes: Any) -> None:
    """Replace one style of the env's person (on a copy of the style table)."""
    human = cast("ICubCollabEnv", env.unwrapped).human
    human.styles = dict(human.styles)
    human.styles[style] = dataclasses.replace(human.styles[style], **changes)


def fit_style(
    style: str,
    data: Path,
    a_grid: Sequence[float],
    b_grid: Sequence[float],
    n: int,
    seed: int,
    progress: bool,
) -> dict:
    task, env_id, person = PEOPLE[style]
    rec = recorded_targets(data, task, person)
    env = gym.make(env_id)
    sim: Any = env.unwrapped  # the ICubCollabEnv (its scripted human)
    base = sim.human.styles[style]
    cands = list(itertools.product(a_grid, b_grid))
    it = tqdm(cands, desc=style, disable=not progress)
    scores = []
    for a, b in it:
        with_style(env, style, profile=(float(a), float(b)))
        scores.append((loss(simulated(env, env_id, style, n, seed), rec), a, b))
    scores.sort()
    # rescale the median movement duration so that the movement time matches, at the best
    with_style(env, style, profile=(float(scores[0][1]), float(scores[0][2])))
    sim = simulated(env, env_id, style, n, seed)
    logs = [np.log(rec["movement_s"][c] / sim["movement_s"][c]) for c in rec["movement_s"]]
    ratio = float(np.exp(np.mean(logs)))
    movement = round(base.movement_s * ratio, 3)
    rescored = []
    for _, a, b in scores[:5]:
        with_style(env, style, profile=(float(a), float(b)), movement_s=movement)
        s = simulated(env, env_id, style, n, seed)
        rescored.append((loss(s, rec), a, b, s))
    rescored.sort(key=lambda r: r[0])
    best = rescored[0]
    env.close()
    return {
        "style": style,
        "person": person or "all FLT sessions",
        "recorded": rec,
        "profile": [float(best[1]), float(best[2])],
        "movement_s": movement,
        "movement_s_v1": base.movement_s,
        "loss": best[0],
        "simulated": best[3],
        "grid": [{"a": a, "b": b, "loss": v} for v, a, b in scores],
    }


def class_shapes(data: Path) -> dict:
    out = {}
    for task in ("heights", "FLT"):
        for cls, recs in load_dataset(data / task).items():
            c = np.array([path_shape(r.position) for r in recs])
            out[f"{task}/{cls}"] = {
                "path_mean": np.round(c.mean(0), 4).tolist(),
                "path_std": np.round(c.std(0, ddof=1), 4).tolist(),
            }
    return out


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=Path("../shared/seed-data"))
    ap.add_argument("--styles", nargs="+", default=list(PEOPLE))
    ap.add_argument("--a", type=float, nargs="+", default=[2.0, 2.5, 3.0, 3.5, 4.0, 5.0])
    ap.add_argument("--b", type=float, nargs="+", default=[2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0])
    ap.add_argument("--n", type=int, default=4, help="demonstrations per target and candidate")
    ap.add_argument("--seed", type=int, default=9000)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    result: dict[str, Any] = {"args": {k: str(v) for k, v in vars(args).items()}, "styles": {}}
    for style in args.styles:
        fit = fit_style(style, args.data, args.a, args.b, args.n, args.seed, not args.no_progress)
        result["styles"][style] = fit
        print(
            f"{style:8s} profile={tuple(fit['profile'])} movement_s={fit['movement_s']} "
            f"loss={fit['loss']:.4f} recorded="
            + " ".join(f"{k[-2:]}:{fit['recorded'][k]:.2f}" for k in KEYS)
            + " simulated="
            + " ".join(f"{k[-2:]}:{fit['simulated'][k]:.2f}" for k in KEYS)
            + f" dwell rec/sim {fit['recorded']['dwell_s']:.2f}/{fit['simulated']['dwell_s']:.2f}"
        )
    result["path_shapes"] = class_shapes(args.data)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
