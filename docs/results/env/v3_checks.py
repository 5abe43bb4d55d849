"""The measurements behind calibration v3 (docs/env.md, "v3"; icub_collab_env/human.py).

1. ``margins``: on full demonstrations of the v2 person (seeds 0.., 20 per target), the path
   length and the 5 mm onset of the followed hand against those of the person's planned path
   (``ScriptedHuman.desired`` sampled at the same times): what ``V3_PATH_MARGIN_M`` and
   ``V3_DWELL_MARGIN_S`` cover.
2. ``acceptance``: on 600 plans per task (seeds 0..599, full demonstrations), how often v3
   keeps v2's first draw: the path (same stopping point), the timing (same dwell and duration)
   and the whole plan.

Usage::

    MUJOCO_GL=egl .venv/bin/python docs/results/env/v3_checks.py margins
    MUJOCO_GL=egl .venv/bin/python docs/results/env/v3_checks.py acceptance
"""

from __future__ import annotations

import argparse
import warnings

import gymnasium as gym
import numpy as np

import icub_collab_env  # noqa: F401  (registers the ids)
from icub_collab_env.faithfulness import SETTLE_S
from icub_collab_env.records import trajectory_stats


def margins(n_per_target: int = 20) -> None:
    """Print the followed-minus-planned path length and onset per target."""
    for env_id in ("icub_collab_env/Heights-v2", "icub_collab_env/FLT-v2"):
        env = gym.make(env_id)
        u = env.unwrapped
        res: dict[int, list] = {}
        for i in range(3 * n_per_target):
            target = i % 3
            _, info = env.reset(seed=i, options={"target": target, "full_demo": True})
            hand, des = [u.arm.palm_pos], [u.human.desired(0.0)[0]]
            end = info["movement_end_time"] + SETTLE_S
            while info["time"] < end - 1e-9:
                _, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
                hand.append(u.arm.palm_pos)
                des.append(u.human.desired(info["time"])[0])
            a, b = trajectory_stats(np.array(hand)), trajectory_stats(np.array(des))
            res.setdefault(target, []).append(
                (a["path_length_m"] - b["path_length_m"], a["dwell_s"] - b["dwell_s"])
            )
        for target, rows in res.items():
            r = np.array(rows)
            print(
                f"{env_id} target {target}: path followed - planned mean {1e3 * r[:, 0].mean():.1f}"
                f" mm, range {1e3 * r[:, 0].min():.1f} to {1e3 * r[:, 0].max():.1f} mm; onset "
                f"followed - planned {1e3 * r[:, 1].min():.0f} to {1e3 * r[:, 1].max():.0f} ms"
            )


def acceptance(n_plans: int = 600) -> None:
    """Print how often v3 keeps v2's first draws per target."""
    for task in ("Heights", "FLT"):
        e2, e3 = gym.make(f"icub_collab_env/{task}-v2"), gym.make(f"icub_collab_env/{task}-v3")
        kept: dict[str, list] = {}
        for seed in range(n_plans):
            _, info = e2.reset(seed=seed, options={"full_demo": True})
            e3.reset(seed=seed, options={"full_demo": True})
            p2, p3 = e2.unwrapped.human.plan_, e3.unwrapped.human.plan_
            path = np.array_equal(p2.stop, p3.stop)
            timing = p2.dwell == p3.dwell and p2.duration == p3.duration
            kept.setdefault(info["target_name"], []).append((path, timing))
        for name, rows in kept.items():
            r = np.array(rows)
            whole = 100 * (r[:, 0] & r[:, 1]).mean()
            print(
                f"{task} {name}: {len(r)} plans, path kept {100 * r[:, 0].mean():.1f} %, timing "
                f"kept {100 * r[:, 1].mean():.1f} %, whole plan {whole:.1f} %"
            )


def main(argv: list[str] | None = None) -> None:
    """Command line."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("check", choices=("margins", "acceptance"))
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", DeprecationWarning)
    margins() if args.check == "margins" else acceptance()


if __name__ == "__main__":
    main()
