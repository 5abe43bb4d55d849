#!/usr/bin/env python
"""Was the OU noise of the declared v3 run chosen at the edge of its grid? Simulations only.

The declared v3 run of docs/predictor.md chose the Ornstein-Uhlenbeck noise on 10 simulated
demonstrations per target (``results/i4v3/simdemos/<Heights|FLT>``, written by the commands
given there) from {1e-6, 3e-6, 1e-5, 3e-5, 1e-4} m²: 1e-4, the upper edge, for both heights
members and 1e-6, the lower edge, for both FLT members. This script repeats that second
tuning stage (``predictor.tuning.tune_multi_task``, 5-fold log score of the first 30 % and the
first 0.5 s, M and the onset threshold of the first stage kept) on the same simulations with
the grid widened by one step or more on both sides, and prints and saves every score. The
recordings are not read. Writes ``ou_noise_grid_edges.json`` beside itself; about 10 seconds::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/ou_noise_grid_edges.py
"""

import json
import sys
from argparse import ArgumentParser, RawDescriptionHelpFormatter
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import seed_eval  # noqa: E402

from predictor.io import load_dataset  # noqa: E402
from predictor.tuning import tune_multi_task  # noqa: E402

NOISE = (3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3)
TAU = (0.05, 0.1, 0.2)
#: M and the onset threshold of the first stage, as chosen in the declared v3 run
FIRST_STAGE = {
    "Heights": ({"n_basis": 12, "onset_threshold": 0.01}, {"n_basis": 8}),
    "FLT": ({"n_basis": 16, "onset_threshold": 0.005}, {"n_basis": 8}),
}


def main():
    """Tune both phase models of both datasets on the widened grid."""
    out = {}
    for name, (onset, start) in FIRST_STAGE.items():
        data = dict(load_dataset(ROOT / "results" / "i4v3" / "simdemos" / name))
        demos = {k: [r.position for r in v] for k, v in data.items()}
        times = {k: [r.time for r in v] for k, v in data.items()}
        bases = {
            "onset": {**seed_eval.BEST_CANDIDATES[0], **onset},
            "start": {**seed_eval.PAPER, **start},
        }
        for member, base in bases.items():
            res = tune_multi_task(demos, times, base, {"noise": NOISE, "noise_time_constant": TAU})
            best = {k: res.best_params[k] for k in ("noise", "noise_time_constant")}
            print(f"{name} {member}: best {best}", flush=True)
            out[f"{name} {member}"] = {
                "best": best,
                "scores": [
                    {"noise": p["noise"], "tau": p["noise_time_constant"], "score": s}
                    for p, s in res.scores
                ],
            }
    (HERE / "ou_noise_grid_edges.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
