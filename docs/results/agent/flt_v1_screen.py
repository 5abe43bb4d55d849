#!/usr/bin/env python
"""Screen ProMP-agent variants on FLT-v1 validation episodes by recognition alone.

On FLT-v1 the ProMP agent succeeds exactly when it executes the intended target (every
failure of the current configuration on the validation episodes is a recognition error), so
the recognition at the release, replayed offline on the recorded guided phases of the
validation episodes (``flt_v1_diagnose.py``), ranks variants in seconds. The chosen variants
are then confirmed with full episodes (``scripts/evaluate.py``) in ``flt_v1_validate.sh``.

Usage::

    python docs/results/agent/flt_v1_screen.py DEMOS VARIANTS.json --out SCREEN.json

``VARIANTS.json`` is a list of ``{"name": ..., "model": {overrides}, "agent": {overrides}}``
applied on top of the FLT-v1 section of ``scripts/configs/promp.yaml``. Validation seeds only.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "scripts"))

from fit_promps import fit  # noqa: E402
from flt_v1_diagnose import ENV, record_blocks, replay  # noqa: E402

from predictor.agent import ProMPAgent  # noqa: E402
from predictor.serialization import load_model  # noqa: E402


def main() -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("demos")
    ap.add_argument("variants")
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--release", default="0.2,0.3,0.4,0.5,0.6")
    ap.add_argument("--seed", type=int, default=50000)
    ap.add_argument("--cache", default="results/flt_v1/val_blocks.pkl")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    if args.seed < 50000:
        raise SystemExit("validation seeds only (50000+)")
    releases = [float(x) for x in args.release.split(",")]
    blocks = record_blocks(args.episodes, releases, args.seed, Path(args.cache))
    base = yaml.safe_load((ROOT / "scripts/configs/promp.yaml").read_text())[ENV]
    out = Path(args.out)
    rows = json.loads(out.read_text()) if out.is_file() else []
    done = {r["variant"] for r in rows}
    for var in json.loads(Path(args.variants).read_text()):
        if var["name"] in done:
            continue
        t0 = time.perf_counter()
        cfg = {
            "features": var.get("features", base["features"]),
            "model": {**base["model"], **var.get("model", {})},
            "agent": {**base["agent"], **var.get("agent", {})},
        }
        with tempfile.TemporaryDirectory() as tmp:
            cpath = Path(tmp) / "config.yaml"
            cpath.write_text(yaml.safe_dump({ENV: cfg}))
            desc = fit(Path(args.demos), Path(tmp) / "model.npz", ENV, cpath)
            model = load_model(Path(tmp) / "model.npz")
        kw = dict(cfg["agent"])
        agent = ProMPAgent(model, goal_points=desc["goal_points"], features=cfg["features"], **kw)
        ok = {r: [] for r in releases}
        for b in blocks:
            replay(agent, b)
            ok[b["release"]].append(agent.task_ == b["target"])
        rec = {str(r): round(100 * float(np.mean(v)), 1) for r, v in ok.items()}
        row = {
            "variant": var["name"],
            "features": var.get("features", base["features"]),
            "model": var.get("model", {}),
            "agent": var.get("agent", {}),
            "recognition_pct": rec,
            "mean_pct": round(float(np.mean(list(rec.values()))), 2),
            "episodes_per_release": args.episodes,
        }
        rows.append(row)
        out.write_text(json.dumps(rows, indent=1))
        print(f"{var['name']:32s} {rec} mean {row['mean_pct']} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
