#!/usr/bin/env python
"""Failure analysis of the ProMP agent on FLT-v1 validation episodes (seeds 50000+).

Records the guided phase of every validation episode once (the agent's actions are ignored
while the person guides the hand, so the observations up to the release do not depend on the
agent), then replays a ProMP agent on them and reports, per failing episode, the intended and
the chosen target, the task posterior, the estimated duration under each task and the true
one (``info["movement_end_time"]`` + settle - onset), and the person's style.

Usage::

    python docs/results/agent/flt_v1_diagnose.py MODEL.npz [--episodes 300]
        [--release 0.2,0.3,0.4,0.5,0.6] [--agent-json '{"threshold": 0.9}'] [--out OUT.json]

Only validation seeds are used (50000+); never the test seeds.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from predictor.agent import ObsLayout, ProMPAgent
from predictor.duration import detect_onset
from predictor.evaluation import make_env, task_spec
from predictor.serialization import load_model

ENV = "icub_collab_env/FLT-v1"
SETTLE_S = 0.1


def record_blocks(episodes: int, releases: list[float], seed: int, cache: Path) -> list[dict]:
    """Observations of the guided phase (up to and including the first released one)."""
    if cache.is_file():
        blocks = pickle.loads(cache.read_bytes())
        key = {(b["seed"], b["release"]) for b in blocks}
        if all((seed + j, r) in key for r in releases for j in range(episodes)):
            return [b for b in blocks if b["release"] in releases and b["seed"] < seed + episodes]
    env = make_env(ENV)
    lay = ObsLayout.from_env(env)
    k = len(task_spec(env).target_names)
    blocks = []
    for r in releases:
        for j in range(episodes):
            obs, info = env.reset(seed=seed + j, options={"target": j % k, "release_fraction": r})
            seen = [obs]
            end = float(info["movement_end_time"])
            while obs[lay.contact] >= 0.5:
                obs, _, te, tr, info = env.step(np.zeros(3, np.float32))
                seen.append(obs)
                if te or tr:
                    break
            blocks.append(
                {
                    "seed": seed + j,
                    "release": r,
                    "target": str(info["target_name"]),
                    "style": str(info["style"]),
                    "end_time": end,
                    "obs": np.asarray(seen),
                }
            )
    env.close()
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_bytes(pickle.dumps(blocks))
    return blocks


def replay(agent: ProMPAgent, block: dict) -> ProMPAgent:
    """Feed the guided observations to the agent up to the release."""
    agent.reset()
    for obs in block["obs"]:
        agent.act(obs)
        if agent.phase != "guided":
            break
    return agent


def true_duration(model, block: dict, lay: ObsLayout) -> float:
    """Return the person's duration after the detected onset (as promp_true_duration)."""
    obs = block["obs"]
    t = obs[:-1, lay.time]
    y = obs[:-1, lay.palm_pos]
    onset = detect_onset(t - t[0], y, model.onset_threshold) or 0.0
    return block["end_time"] + SETTLE_S - t[0] - onset


def main() -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--release", default="0.2,0.3,0.4,0.5,0.6")
    ap.add_argument("--seed", type=int, default=50000)
    ap.add_argument("--agent-json", default="{}")
    ap.add_argument("--cache", default="results/flt_v1/val_blocks.pkl")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.seed < 50000:
        raise SystemExit("validation seeds only (50000+)")
    releases = [float(x) for x in args.release.split(",")]
    blocks = record_blocks(args.episodes, releases, args.seed, Path(args.cache))
    model = load_model(args.model)
    desc = json.loads(Path(args.model).with_suffix(".json").read_text())
    kw = {"end_point": "demos", "goal_points": desc["goal_points"], **json.loads(args.agent_json)}
    agent = ProMPAgent(model, **kw)
    lay = agent.layout
    rows = []
    for b in blocks:
        replay(agent, b)
        rec = agent.recognition_
        post = dict(zip(rec.tasks, np.round(rec.posterior, 4).tolist(), strict=True))
        durs = {k: round(float(v.duration_mean), 3) for k, v in rec.durations.items()}
        rows.append(
            {
                "seed": b["seed"],
                "release": b["release"],
                "target": b["target"],
                "style": b["style"],
                "chosen": agent.task_,
                "stalled": agent.stalled,
                "posterior": post,
                "duration": durs,
                "true_duration": round(true_duration(model, b, lay), 3),
                "n_guided": int(len(b["obs"]) - 1),
            }
        )
    for r in releases:
        rs = [x for x in rows if x["release"] == r]
        ok = sum(x["chosen"] == x["target"] for x in rs)
        print(f"release {r}: recognised {ok}/{len(rs)} = {100 * ok / len(rs):.1f} %")
    fails = [x for x in rows if x["chosen"] != x["target"]]
    print(f"{len(fails)} misrecognised")
    for x in fails:
        print(
            f"  s{x['seed']} r{x['release']} {x['style']:8s} {x['target']:5s}->{x['chosen']!s:5s} "
            f"post {x['posterior']} T {x['duration']} true {x['true_duration']} n {x['n_guided']}"
        )
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
