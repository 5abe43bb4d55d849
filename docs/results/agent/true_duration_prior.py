#!/usr/bin/env python
"""The true-duration reference with the duration prior, on the v3 test episodes.

``promp_true_duration`` (``predictor.references.ProMPTrueDurationAgent``) tells the ProMP
agent the person's true duration at the release and, by default, compares the tasks by their
likelihood at that duration alone, ``p(y | T, task)``. Bayes' rule given T would also weigh
the density of T under each task's duration prior, ``p(T | task)``
(``IntentionModel.with_known_duration(T, duration_prior=True)``). This script runs that
variant (``references: promp_true_duration: {duration_prior: true}`` added to the v3 sections
of ``scripts/configs/promp.yaml``) on the same 300 seeded test episodes per release as
``v3/eval300_*.json``, with the same models, and writes ``v3/true_duration_prior_<task>.json``
(and its ``.config.json``) for docs/agent.md. It then replays the 100 first FLT-v3 ``front``
episodes at 20 % release up to the release and counts those in which the model's onset
detection has found the onset by then, with the reference's successes in each group
(``v3/true_duration_prior_onsets.json``): before the onset the reference's duration includes
the wait. About 7 minutes on 2 cores::

    MUJOCO_GL=egl OMP_NUM_THREADS=1 .venv/bin/python docs/results/agent/true_duration_prior.py
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[3]
OUT = ROOT / "results" / "true_duration_prior"
ENVS = {"heights": "icub_collab_env/Heights-v3", "FLT": "icub_collab_env/FLT-v3"}


def run(task: str, config: Path) -> None:
    """Evaluate the reference with the prior on one env and copy the JSON into the docs."""
    out = OUT / f"true_duration_prior_{task}.json"
    # paths relative to the checkout, so that the saved configuration is the command to rerun
    cmd = [
        sys.executable, "scripts/evaluate.py", "--env", ENVS[task],
        "--agent", "promp_true_duration", "--model", f"results/v3/model_{task}.npz",
        "--episodes", "300", "--release", "0.2,0.3,0.4,0.5,0.6", "--seed", "10000",
        "--config", str(config.relative_to(ROOT)), "--json", str(out.relative_to(ROOT)),
        "--no-progress",
    ]  # fmt: skip
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    subprocess.run(cmd, check=True, cwd=ROOT, env=env)
    for suffix in (".json", ".config.json"):
        shutil.copy(f"{out.with_suffix('')}{suffix}", ROOT / "docs/results/agent/v3")


def onset_check(n: int = 100) -> dict:
    """Front episodes at 20 % release on FLT-v3: onset found at the release, and successes."""
    import gymnasium as gym
    import numpy as np

    import icub_collab_env  # noqa: F401
    from predictor.agent import ObsLayout
    from predictor.duration import detect_onset
    from predictor.serialization import load_model

    model = load_model(ROOT / "results/v3/model_FLT.npz")
    episodes = json.loads((OUT / "true_duration_prior_FLT.episodes.json").read_text())
    rows = [e for e in episodes if e["release"] == 0.2 and e["target"] == "front"][:n]
    env = gym.make(ENVS["FLT"])
    lay = ObsLayout.from_env(env)
    out = {"found": [0, 0], "not found": [0, 0]}
    for e in rows:
        obs, info = env.reset(seed=e["seed"], options={"target": "front", "release_fraction": 0.2})
        ts, ys = [], []
        while info["contact"]:
            ts.append(obs[lay.time])
            ys.append(obs[lay.palm_pos])
            obs, *_, info = env.step(np.zeros(env.action_space.shape))
        t, y = np.array(ts), np.array(ys)
        found = detect_onset(t - t[0], y, model.onset_threshold) is not None
        key = "found" if found else "not found"
        out[key][0] += 1
        out[key][1] += int(e["success"])
    env.close()
    return {k: {"episodes": v[0], "reference_successes": v[1]} for k, v in out.items()}


def main() -> None:
    """Write the configuration with the prior, then run both envs side by side."""
    OUT.mkdir(parents=True, exist_ok=True)
    cfg = yaml.safe_load((ROOT / "scripts/configs/promp.yaml").read_text())
    for env_id in ENVS.values():
        cfg[env_id].setdefault("references", {})["promp_true_duration"] = {"duration_prior": True}
    config = OUT / "promp_with_duration_prior.yaml"
    config.write_text(yaml.safe_dump({k: cfg[k] for k in ENVS.values()}, sort_keys=False))
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda task: run(task, config), ENVS))
    check = {"release": 0.2, "target": "front", "onset_at_release": onset_check()}
    print(check)
    (ROOT / "docs/results/agent/v3/true_duration_prior_onsets.json").write_text(
        json.dumps(check, indent=1) + "\n"
    )


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
