"""Calibration of the task posterior and MAP against mixture RMSE on simulated heights.

Leave-one-out over ``results/i4mix/sim_Heights-v3`` (``mixture_check.sh`` writes it) with the
single onset-aligned model at its fixed settings (M = 12, noise 1e-5), 30 % observed: the
recognition rate, the mean MAP probability and, by bins of the MAP probability, the share of
right MAP tasks and the mean remainder RMSE (mm) of the MAP and of the mixture prediction.

Usage::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/mixture_calibration.py

It also writes ``mixture_calibration.json`` beside itself.
"""

import json
import sys
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "scripts"))

import seed_eval  # noqa: E402

from predictor.io import load_dataset  # noqa: E402
from predictor.recognition import IntentionModel  # noqa: E402


def main() -> None:
    """Print the figures."""
    data = dict(load_dataset(ROOT / "results/i4mix/sim_Heights-v3"))
    tasks, res = list(data), []
    for task in tasks:
        for i in range(len(data[task])):
            out = {k: [r for j, r in enumerate(data[k]) if (k, j) != (task, i)] for k in tasks}
            demos = {k: [r.position for r in v] for k, v in out.items()}
            times = {k: [r.time for r in v] for k, v in out.items()}
            model = IntentionModel(n_basis=12, noise=1e-5).fit(demos, times)
            rec = data[task][i]
            n = int(round(0.3 * len(rec.time)))
            a = model.predict(rec.time[:n], rec.position[:n])
            b = model.predict_mixture(rec.time[:n], rec.position[:n])
            res.append((
                a.task == task, a.recognition.confidence,
                seed_eval.score(a, rec.time, rec.position, n)[0],
                seed_eval.score(b, rec.time, rec.position, n)[0],
            ))  # fmt: skip
    r = np.array(res, float)
    print(f"{len(r)} tests: recognition {100 * r[:, 0].mean():.1f} %, mean MAP probability "
          f"{r[:, 1].mean():.2f}, RMSE MAP {r[:, 2].mean():.1f} mm, "
          f"mixture {r[:, 3].mean():.1f}")  # fmt: skip
    out = {"data": "results/i4mix/sim_Heights-v3", "model": {"n_basis": 12, "noise": 1e-5},
           "observed": 0.3, "n_tests": len(r), "recognition_pct": 100 * r[:, 0].mean(),
           "map_probability_mean": r[:, 1].mean(), "rmse_map_mm": r[:, 2].mean(),
           "rmse_mixture_mm": r[:, 3].mean(), "bins": []}  # fmt: skip
    for lo, hi in ((0.0, 0.6), (0.6, 0.9), (0.9, 0.999), (0.999, 1.01)):
        s = (r[:, 1] >= lo) & (r[:, 1] < hi)
        if s.any():
            print(f"MAP probability [{lo}, {min(hi, 1.0)}): {s.sum()} tests, right "
                  f"{100 * r[s, 0].mean():.0f} %, RMSE MAP {r[s, 2].mean():.1f} mm, "
                  f"mixture {r[s, 3].mean():.1f}")  # fmt: skip
            out["bins"].append({
                "map_probability": [lo, min(hi, 1.0)], "n_tests": int(s.sum()),
                "right_pct": 100 * r[s, 0].mean(), "rmse_map_mm": r[s, 2].mean(),
                "rmse_mixture_mm": r[s, 3].mean(),
            })  # fmt: skip
    out = json.loads(json.dumps(out, default=float))
    (Path(__file__).with_suffix(".json")).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
