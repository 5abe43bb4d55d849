r"""Diagnostic: how much a per-target Gaussian model of the release state tells on heights.

The kinematic state at the release (displacement from the start, velocity over the last 50 ms,
log time since the 5 mm onset, log onset time) of simulated full demonstrations, one Gaussian
per target (quadratic discriminant), trained on ``--n-train`` demonstrations per target (seeds
60000..) and scored on the validation demonstrations of docs/agent.md (seeds 50000.., 100 per
target) at 20 / 30 / 40 % of the movement. Two trainings:

- ``same fraction``: the training states taken at the test's own fraction of the movement.
  This leaks what the release fraction is, as the 2017 fraction protocol leaks the duration;
- ``all times``: the states of every 5th sample of each training demonstration after the
  onset, as a model for an unknown release time must be trained.

For comparison, the ProMP recognition on the same validation demonstrations is the ``base``
row of ``docs/results/agent/v3_variants/heights_v3_30demos_300val.json`` (30 per target).

Usage::

    MUJOCO_GL=egl .venv/bin/python docs/results/agent/release_state_classifier.py --n-train 30 \
        --json docs/results/agent/release_state_classifier.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from v3_variants import validation as simulate  # full demonstrations

FRACTIONS = (0.2, 0.3, 0.4)


def state(ts: np.ndarray, ys: np.ndarray, n: int) -> np.ndarray | None:
    """Release state after ``n`` samples; None before the onset."""
    y, t = ys[:n] - ys[0], ts[:n]
    moving = np.linalg.norm(y, axis=1) > 0.005
    if not moving.any():
        return None
    on = int(np.argmax(moving))
    k = max(n - 6, 0)
    vel = (y[-1] - y[k]) / (t[-1] - t[k])
    return np.r_[y[-1], vel, np.log(t[-1] - t[on] + 1e-2), np.log(t[on] + 1e-2)]


def at_fraction(demo: tuple, f: float) -> np.ndarray | None:
    """State at the fraction ``f`` of the movement (after the person's dwell)."""
    _, dwell, duration, ts, ys = demo
    return state(ts, ys, int(np.searchsorted(ts, dwell + f * duration + 1e-9)))


def fit(x: np.ndarray, labels: list[str]) -> dict:
    """Mean and Cholesky factor of the covariance of each class."""
    out = {}
    for c in sorted(set(labels)):
        xc = x[np.array(labels) == c]
        cov = np.cov(xc.T) + 1e-9 * np.eye(x.shape[1])
        out[c] = (xc.mean(axis=0), np.linalg.cholesky(cov))
    return out


def classify(model: dict, x: np.ndarray) -> np.ndarray:
    """Class of largest Gaussian log density for each row of ``x``."""
    ll = []
    for mean, chol in model.values():
        z = np.linalg.solve(chol, (x - mean).T)
        ll.append(-0.5 * (z * z).sum(axis=0) - np.log(np.diag(chol)).sum())
    return np.array(list(model))[np.argmax(ll, axis=0)]


def score(model: dict, val: list[tuple], f: float) -> float:
    """Share (%) of validation demonstrations whose target is recognised at fraction ``f``."""
    xs = [at_fraction(d, f) for d in val]
    ok = np.array([x is not None for x in xs])
    truth = np.array([d[0] for d in val])[ok]
    pred = classify(model, np.array([x for x in xs if x is not None]))
    return 100.0 * float(np.sum(pred == truth)) / len(val)  # not moving yet counts as wrong


def main(argv: list[str] | None = None) -> None:
    """Command line."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--env", default="icub_collab_env/Heights-v3")
    ap.add_argument("--n-train", type=int, default=30, help="training demonstrations per target")
    ap.add_argument("--n-val", type=int, default=100, help="validation demonstrations per target")
    ap.add_argument("--json", type=Path, help="also write the figures here")
    args = ap.parse_args(argv)
    train = simulate(args.env, args.n_train, seed0=60000)
    val = simulate(args.env, args.n_val)
    labels = [d[0] for d in train]
    rows = {"same fraction": [], "all times": []}
    for f in FRACTIONS:
        xs = [at_fraction(d, f) for d in train]
        keep = [i for i, x in enumerate(xs) if x is not None]
        model = fit(np.array([xs[i] for i in keep]), [labels[i] for i in keep])
        rows["same fraction"].append(score(model, val, f))
    xs, ls = [], []
    for tgt, _, _, ts, ys in train:
        for n in range(10, len(ts), 5):
            x = state(ts, ys, n)
            if x is not None:
                xs.append(x)
                ls.append(tgt)
    model = fit(np.array(xs), ls)
    rows["all times"] = [score(model, val, f) for f in FRACTIONS]
    for name, row in rows.items():
        print(f"{name:14s}", " / ".join(f"{v:.1f}" for v in row), "% at", FRACTIONS)
    if args.json:
        config = vars(args) | {"json": str(args.json), "train_seed0": 60000}
        pct = {k: [round(float(v), 2) for v in r] for k, r in rows.items()}
        out = {"config": config, "fractions": FRACTIONS, "recognition_pct": pct}
        args.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
