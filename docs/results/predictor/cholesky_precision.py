#!/usr/bin/env python
"""Whether single precision could speed up the grid search's batched Cholesky: no.

The exhaustive duration grid factorises one 49 x 49 augmented matrix (3 M + 1, M = 16) per
(task, candidate) pair, 3 x 50 = 150 at the benchmark's sizes (``cholesky_floor.py`` times
the pieces in float64). This script times ``np.linalg.cholesky`` on the same kind of batch in
float64 and in float32 (LAPACK ``dpotrf`` / ``spotrf`` through NumPy's gufunc), and reports
the largest difference of the log determinants, the quantity the marginal likelihood needs.

Medians over repetitions, single thread. Writes ``cholesky_precision.json`` beside itself::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/cholesky_precision.py
"""

import os
from argparse import ArgumentParser, RawDescriptionHelpFormatter

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import platform  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from cholesky_floor import median_ms  # noqa: E402  (the sibling script, 300 repetitions)

PAIRS, P = 150, 49


def main():
    """Time both precisions and write the JSON."""
    rng = np.random.default_rng(0)
    x = rng.standard_normal((PAIRS, P, 2 * P))
    a64 = x @ np.swapaxes(x, 1, 2) / (2 * P) + np.eye(P)  # as in cholesky_floor.py
    a32 = a64.astype(np.float32)

    def logdet(c):
        return 2.0 * np.log(np.diagonal(c, axis1=-2, axis2=-1).astype(np.float64)).sum(-1)

    res = {
        "pairs": PAIRS,
        "augmented_size": P,
        "cholesky_float64_ms": median_ms(lambda: np.linalg.cholesky(a64)),
        "cholesky_float32_ms": median_ms(lambda: np.linalg.cholesky(a32)),
        "logdet_max_abs_difference": float(
            np.abs(logdet(np.linalg.cholesky(a64)) - logdet(np.linalg.cholesky(a32))).max()
        ),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpu_count": os.cpu_count(),
        "threads": 1,
    }
    res["float32_over_float64"] = res["cholesky_float32_ms"] / res["cholesky_float64_ms"]
    print(json.dumps(res, indent=1))
    Path(__file__).with_suffix(".json").write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
