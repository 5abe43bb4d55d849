"""Benchmark: single-threaded env steps per second, side by side with a Gymnasium MuJoCo env.

Example::

    MUJOCO_GL=egl .venv/bin/python scripts/bench_env.py --json results/bench_env.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import mujoco
import numpy as np
from tqdm import tqdm

import icub_collab_env
from icub_collab_env import model as icub_model


def steps_per_second(env_id: str, n_steps: int, seed: int, desc: str) -> float:
    """Time ``n_steps`` random-action steps (resets included) and return steps per second."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    t0 = time.perf_counter()
    for a in tqdm(actions, desc=desc, unit="step", mininterval=0.5, leave=False):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    rate = n_steps / (time.perf_counter() - t0)
    env.close()
    return rate


def build_times() -> tuple[float, float]:
    """Model load times (s), warm and cold, in a fresh cache directory (the cold build first)."""
    tmp = tempfile.mkdtemp(prefix="icub_cache_")
    old = os.environ.get("ICUB_COLLAB_CACHE")
    os.environ["ICUB_COLLAB_CACHE"] = tmp
    try:
        _, cold = icub_model.timed_load()
        _, warm = icub_model.timed_load()
    finally:
        if old is None:
            del os.environ["ICUB_COLLAB_CACHE"]
        else:
            os.environ["ICUB_COLLAB_CACHE"] = old
        shutil.rmtree(tmp, ignore_errors=True)
    return warm, cold


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="icub_collab_env/Heights-v0", help="env id to time")
    parser.add_argument("--reference", default="Pusher-v5", help="Gymnasium MuJoCo reference env")
    parser.add_argument("--steps", type=int, default=20000, help="steps per env")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()
    if args.steps < 1:
        parser.error(f"--steps must be >= 1, got {args.steps}")

    warm, cold = build_times()
    rate = steps_per_second(args.env, args.steps, args.seed, args.env)
    ref = steps_per_second(args.reference, args.steps, args.seed, args.reference)
    result = {
        "env_id": args.env,
        "env_steps_per_s": round(rate, 1),
        "reference_env": args.reference,
        "reference_steps_per_s": round(ref, 1),
        "ratio": round(rate / ref, 3),
        "model_build_s": round(warm, 4),
        "model_build_cold_s": round(cold, 3),
        "steps": args.steps,
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(),
            "mujoco": mujoco.__version__,
            "gymnasium": gym.__version__,
            "icub_collab_env": icub_collab_env.__version__,
            "numpy": np.__version__,
        },
    }
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()
