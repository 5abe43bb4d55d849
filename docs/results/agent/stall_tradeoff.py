#!/usr/bin/env python
r"""Stall or go: the calibrated commit rule in the env, on validation episodes only.

The ProMP agent of the v3 test (``scripts/configs/promp.yaml``, the model fitted on the 30
demonstrations per target of ``docs/results/agent/v3/reproduce.sh``) commits at the release
to the most probable target whatever its probability (``undecided: commit``). With
``undecided: stall`` it holds the hand instead when no target has passed the threshold (0.9),
so that a person can take over rather than the robot finishing a wrong reach. Three agents on
the same validation episodes (seeds 50000.., disjoint from the test seeds 10000..):

* ``commit``: the test configuration;
* ``stall``: ``undecided: stall`` with the model's posterior;
* ``stall calibrated``: the same with a posterior temperature fitted by cross-validation on
  the 30 training demonstrations per target (:func:`predictor.calibration.fit_temperature`).

Per agent and release: success, stall and wrong-target rates (a wrong target: the agent
executed a target other than the person's). Writes ``stall_tradeoff_<env>.json`` beside
itself; about 15 minutes (Heights-v3) and 8 (FLT-v3), side by side on two cores::

    MUJOCO_GL=egl OMP_NUM_THREADS=1 .venv/bin/python docs/results/agent/stall_tradeoff.py \
        --env icub_collab_env/Heights-v3 --demos results/v3/demos_heights
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import evaluate as evaluate_script  # noqa: E402
import fit_promps  # noqa: E402

from predictor.calibration import fit_temperature  # noqa: E402
from predictor.evaluation import evaluate, load_config, make_agent, make_env  # noqa: E402
from predictor.io import load_dataset  # noqa: E402
from predictor.serialization import load_model  # noqa: E402

CONFIG = ROOT / "scripts" / "configs" / "promp.yaml"
RELEASES = (0.2, 0.3, 0.4, 0.5, 0.6)


def main(argv=None):
    """Fit, calibrate, evaluate the three agents and write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="icub_collab_env/Heights-v3")
    ap.add_argument("--demos", type=Path, default=ROOT / "results" / "v3" / "demos_heights")
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=50000)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "stall")
    args = ap.parse_args(argv)
    name = args.env.split("/")[-1]
    model_path = args.out / f"model_{name}.npz"
    desc = fit_promps.fit(args.demos, model_path, args.env, CONFIG)
    model = load_model(model_path)
    cfg = evaluate_script.promp_config(load_config(str(CONFIG), args.env), model_path)
    # the demonstrations exactly as fit_promps.fit read them
    dataset = load_dataset(args.demos)
    demos = {k: [fit_promps.features_of(r, cfg["features"]) for r in v] for k, v in dataset.items()}
    times = {k: [r.time for r in v] for k, v in dataset.items()}
    beta = fit_temperature(cfg["model"], demos, times)
    print(f"{name}: temperature {beta:.4g} from {desc['n_demos']} demonstrations", flush=True)
    env = make_env(args.env)
    base = dict(cfg["agent"])
    agents = {
        "commit": make_agent("promp", env, model, base),
        "stall": make_agent("promp", env, model, {**base, "undecided": "stall"}),
        "stall calibrated": make_agent(
            "promp", env, model, {**base, "undecided": "stall", "temperature": beta}
        ),
    }
    results = evaluate(env, agents, RELEASES, args.episodes, args.seed, progress=True)
    rows = []
    for agent in agents:
        for r in RELEASES:
            res = [x for x in results if x.agent == agent and x.release == r]
            n = len(res)
            wrong = sum(x.chosen is not None and x.chosen != x.target for x in res)
            rows.append(
                {
                    "env": args.env,
                    "agent": agent,
                    "release": r,
                    "episodes": n,
                    "success_pct": round(100 * np.mean([x.success for x in res]), 1),
                    "stall_pct": round(100 * np.mean([x.stalled for x in res]), 1),
                    "wrong_target_pct": round(100 * wrong / n, 1),
                }
            )
            print(
                f"{agent:17s} release {r:.1f}: success {rows[-1]['success_pct']:5.1f} %, "
                f"stall {rows[-1]['stall_pct']:5.1f} %, wrong {rows[-1]['wrong_target_pct']:5.1f} %"
            )
    out = {
        "rows": rows,
        "temperature": beta,
        "threshold": base.get("threshold", 0.9),
        "seed": args.seed,
        "demos": str(args.demos),
        "model_params": cfg["model"],
    }
    (HERE / f"stall_tradeoff_{name}.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
