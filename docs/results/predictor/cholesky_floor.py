#!/usr/bin/env python
"""The floor of the exhaustive duration grid: what its two irreducible pieces cost alone.

At the benchmark's sizes (``scripts/bench_predictor.py``: K = 3 tasks, 3 dimensions, M = 16,
300 samples, 50 candidate durations) the exhaustive grid search factorises one augmented
matrix ``[[H, g], [g^T, s]]`` of size 3 M + 1 = 49 per (task, candidate) pair, and evaluates the
normalised basis at every sample for every candidate. This script times those two pieces on
their own, outside the predictor, with the ways NumPy/SciPy offer:

* the batched LAPACK Cholesky of all pairs (the gufunc behind ``np.linalg.cholesky``, what
  ``predictor._linalg.cholesky`` calls), in one batch and in the predictor's cache-sized
  chunks; a Python loop over ``scipy.linalg.lapack.dpotrf``; a two-block factorisation built
  from batched NumPy products;
* the basis at the post-onset samples for every candidate, and their Gram matrices.

In the benchmark's block the candidates shorter than the elapsed movement are ruled out
first (``sizes``); the pieces are timed at that count. ``floor_ms`` adds the fastest
factorisation, the basis values and the Gram matrices: the time the exhaustive full
prediction cannot go below with these calls.

Medians over repetitions, single thread. Writes ``cholesky_floor.json`` beside itself::

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/predictor/cholesky_floor.py
"""

import os
from argparse import ArgumentParser, RawDescriptionHelpFormatter

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.linalg.lapack import dpotrf  # noqa: E402

from predictor._linalg import cholesky  # noqa: E402
from predictor.basis import RBFBasis  # noqa: E402
from predictor.marginal import _CHUNK_BYTES  # noqa: E402

K, D, M, J = 3, 3, 16, 50
P = D * M + 1
REPS = 300


def median_ms(fn, reps=REPS):
    """Median wall time of ``fn()`` in ms."""
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return float(np.median(out)) * 1000


def benchmark_block():
    """Return the allowed candidate durations and post-onset times of the benchmark's block."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "scripts"))
    from bench_predictor import make_data, reach

    from predictor.recognition import IntentionModel

    rng = np.random.default_rng(0)  # as bench_predictor.main
    demos, times = make_data(rng, K, 10, 0.01)
    t_obs, y_obs = reach(demos["task0"][0][-1], 3.5, 0.3, 0.01, rng)
    model = IntentionModel(n_basis=M, noise=1e-5, n_durations=J).fit(demos, times)
    t = t_obs[:300] - t_obs[0]
    on = model.recognise(t_obs[:300], y_obs[:300]).durations["task0"].onset
    return model.grid_[model.grid_ >= t[-1] - on], t[t > on] - on


def main():
    """Time the pieces and write the JSON."""
    grid, dt = benchmark_block()
    n_cand = grid.size
    n_pairs = K * n_cand
    rng = np.random.default_rng(0)
    x = rng.standard_normal((n_pairs, P, 2 * P))
    aug = x @ np.swapaxes(x, 1, 2) / (2 * P) + np.eye(P)
    out = np.empty_like(aug)
    chunk = _CHUNK_BYTES // (8 * P * P)  # the predictor's chunks (predictor.marginal)

    def chunked():
        for a in range(0, aug.shape[0], chunk):
            cholesky(aug[a : a + chunk], out=out[a : a + chunk])

    def lapack_loop():
        for i in range(aug.shape[0]):
            dpotrf(aug[i], lower=1, clean=0)

    def two_blocks(b=P // 2):
        l11 = np.linalg.cholesky(aug[:, :b, :b])
        l21 = aug[:, b:, :b] @ np.swapaxes(np.linalg.inv(l11), 1, 2)
        s = aug[:, b:, b:] - l21 @ np.swapaxes(l21, 1, 2)
        return l11, l21, np.linalg.cholesky(s)

    ref = np.linalg.cholesky(aug)
    assert np.allclose(two_blocks()[2], ref[:, P // 2 :, P // 2 :])
    basis = RBFBasis(M)
    phit = np.empty((n_cand, M, dt.size))

    def basis_values():
        basis.transposed(np.minimum(dt[None] / grid[:, None], 1.0), out=phit)

    def gram():
        return phit @ np.swapaxes(phit, 1, 2)

    basis_values()
    res = {
        "sizes": {
            "grid_candidates": J,
            "pairs": n_pairs,
            "candidates": n_cand,
            "augmented_size": P,
            "samples_after_onset": int(dt.size),
        },
        "cholesky_one_batch_ms": median_ms(lambda: cholesky(aug, out=out)),
        "cholesky_chunked_ms": median_ms(chunked),
        "dpotrf_python_loop_ms": median_ms(lapack_loop),
        "two_block_numpy_ms": median_ms(two_blocks),
        "basis_values_ms": median_ms(basis_values),
        "gram_matrices_ms": median_ms(gram),
    }
    fastest = min(res[k] for k in res if k.startswith(("cholesky", "dpotrf", "two_block")))
    res["floor_ms"] = fastest + res["basis_values_ms"] + res["gram_matrices_ms"]
    res |= {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpu_count": os.cpu_count(),
        "threads": 1,
    }
    print(json.dumps(res, indent=1))
    Path(__file__).with_suffix(".json").write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    # no options: --help shows what the script does instead of running it
    ArgumentParser(description=__doc__, formatter_class=RawDescriptionHelpFormatter).parse_args()
    main()
