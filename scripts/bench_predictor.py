#!/usr/bin/env python
"""Benchmark one full prediction, one online update and the 2017 pipeline (single thread).

Synthetic K-task reaching data (minimum-jerk profiles with random goals, durations and waits)
of the sizes in issue 4: K = 3 tasks, 3 position dimensions, M basis functions, 300 observed
samples, a grid of J candidate durations. Reported times are medians over repetitions.

Two evaluations of the duration grid are timed: the default exhaustive one (every allowed
candidate, ``IntentionModel.grid_search = "exhaustive"``), which the top-level keys
``full_prediction_ms`` and ``online_update_ms`` report (``grid_search`` says so), and the
opt-in coarse-to-fine one (``"adaptive"``, keys ``*_adaptive_ms``), with the largest task
posterior difference between the two over prefixes of the observed block.

Example::

    python scripts/bench_predictor.py --json results/bench_predictor.json
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from functools import partial  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from tqdm import tqdm  # noqa: E402

from predictor.baseline import Baseline2017  # noqa: E402
from predictor.online import IntentionPredictor  # noqa: E402
from predictor.recognition import IntentionModel  # noqa: E402


def reach(
    goal: NDArray[np.float64], duration: float, onset: float, dt: float, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    t = np.arange(0.0, onset + duration, dt)
    s = np.clip((t - onset) / duration, 0, 1)
    prof = 10 * s**3 - 15 * s**4 + 6 * s**5
    return t, prof[:, None] * goal[None, :] + 2e-4 * rng.standard_normal((t.size, 3))


def make_data(
    rng: np.random.Generator, n_tasks: int, n_demos: int, dt: float
) -> tuple[dict[str, list[NDArray[np.float64]]], dict[str, list[NDArray[np.float64]]]]:
    demos: dict[str, list[NDArray[np.float64]]] = {}
    times: dict[str, list[NDArray[np.float64]]] = {}
    for k in range(n_tasks):
        g = rng.normal(0, 0.15, 3)
        demos[f"task{k}"], times[f"task{k}"] = [], []
        for _ in range(n_demos):
            t, y = reach(g * (1 + 0.05 * rng.standard_normal(3)), rng.uniform(2.5, 4.0),
                         rng.uniform(0.2, 0.4), dt, rng)  # fmt: skip
            demos[f"task{k}"].append(y)
            times[f"task{k}"].append(t)
    return demos, times


def median_ms(fn: Callable[[], object], reps: int) -> float:
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1000)
    return float(np.median(out))


def alternated_medians_ms(fns: Sequence[Callable[[], object]], reps: int) -> list[float]:
    """Medians of several functions timed in alternation (the machine load drifts)."""
    out: list[list[float]] = [[] for _ in fns]
    for _ in range(reps):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            out[i].append((time.perf_counter() - t0) * 1000)
    return [float(np.median(o)) for o in out]


def with_grid(
    model: IntentionModel, grid_search: str, fn: Callable[[], object]
) -> Callable[[], object]:
    def run() -> object:
        model.grid_search = grid_search
        return fn()

    return run


def recognise_from_state(model: IntentionModel, online: IntentionPredictor) -> object:
    """Recognition from the online predictor's current sufficient statistics."""
    return model.recognise_from_stats(online.stats())


def adaptive_difference(
    model: IntentionModel, t_obs: NDArray[np.float64], y_obs: NDArray[np.float64]
) -> tuple[float, bool]:
    """Largest task posterior difference, adaptive against exhaustive grid, over prefixes."""
    worst, same_map = 0.0, True
    for n in range(10, t_obs.size + 1, 10):
        model.grid_search = "exhaustive"
        a = model.recognise(t_obs[:n], y_obs[:n])
        model.grid_search = "adaptive"
        b = model.recognise(t_obs[:n], y_obs[:n])
        worst = max(worst, float(np.abs(a.posterior - b.posterior).max()))
        same_map &= a.map_task == b.map_task
    model.grid_search = "exhaustive"
    return worst, bool(same_map)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--tasks", type=int, default=3)
    ap.add_argument("--basis", type=int, nargs="+", default=[12, 16], help="basis sizes to time")
    ap.add_argument("--observed", type=int, default=300, help="observed samples")
    ap.add_argument("--durations", type=int, default=50, help="candidate durations in the grid")
    ap.add_argument("--reps", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    dt = 0.01
    n_test = int(np.arange(0.0, 0.3 + 3.5, dt).size)  # samples of the test reach below
    limits = [
        ("--tasks", args.tasks, 1, None),
        ("--basis", min(args.basis), 2, None),
        ("--durations", args.durations, 2, None),
        ("--observed", args.observed, 2, n_test),
        ("--reps", args.reps, 1, args.observed),  # the online updates time the last reps samples
    ]
    for flag, value, lo, hi in limits:
        if value < lo or (hi is not None and value > hi):
            span = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
            ap.error(f"{flag} must be {span}, got {value}")
    demos, times = make_data(rng, args.tasks, 10, dt)
    t_obs, y_obs = reach(demos["task0"][0][-1], 3.5, 0.3, dt, rng)
    t_obs, y_obs = t_obs[: args.observed], y_obs[: args.observed]
    results: dict[str, Any] = {
        "tasks": args.tasks,
        "dims": 3,
        "observed_samples": int(t_obs.size),
        "duration_candidates": args.durations,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpu_count": os.cpu_count(),
        "threads": 1,
        "grid_search": "exhaustive",
        "by_basis": {},
    }
    base = Baseline2017().fit(demos, times)
    baseline_ms = median_ms(lambda: base.predict(t_obs, y_obs), max(20, args.reps // 4))
    for m in tqdm(args.basis, desc="basis sizes"):
        model = IntentionModel(n_basis=m, noise=1e-5, n_durations=args.durations).fit(demos, times)
        model.predict(t_obs, y_obs)
        full, full_ad = alternated_medians_ms(
            [
                with_grid(model, g, partial(model.predict, t_obs, y_obs))
                for g in ("exhaustive", "adaptive")
            ],
            args.reps,
        )
        rec, rec_ad = alternated_medians_ms(
            [
                with_grid(model, g, partial(model.recognise, t_obs, y_obs))
                for g in ("exhaustive", "adaptive")
            ],
            args.reps,
        )
        model.grid_search = "exhaustive"
        diff, same_map = adaptive_difference(model, t_obs, y_obs)
        online = IntentionPredictor(model)
        for tk, yk in zip(t_obs[: -args.reps], y_obs[: -args.reps], strict=True):
            online.add(tk, yk)
        upd = []
        for tk, yk in zip(t_obs[-args.reps :], y_obs[-args.reps :], strict=True):
            t0 = time.perf_counter()
            online.add(tk, yk)
            upd.append((time.perf_counter() - t0) * 1000)
        state_ms, state_ad = alternated_medians_ms(
            [
                with_grid(model, g, partial(recognise_from_state, model, online))
                for g in ("exhaustive", "adaptive")
            ],
            args.reps,
        )
        model.grid_search = "exhaustive"
        results["by_basis"][str(m)] = {
            "full_prediction_ms": full,
            "recognition_ms": rec,
            "online_update_ms": float(np.median(upd)),
            "online_recognition_from_stats_ms": state_ms,
            "full_prediction_adaptive_ms": full_ad,
            "recognition_adaptive_ms": rec_ad,
            "online_recognition_from_stats_adaptive_ms": state_ad,
            "adaptive_max_posterior_difference": diff,
            "adaptive_same_map_task": same_map,
        }
    main_m = str(max(args.basis))
    main = results["by_basis"][main_m]
    results.update(
        {
            "n_basis": int(main_m),
            "full_prediction_ms": results["by_basis"][main_m]["full_prediction_ms"],
            "full_prediction_adaptive_ms": main["full_prediction_adaptive_ms"],
            "online_update_ms": results["by_basis"][main_m]["online_update_ms"],
            "baseline_2017_ms": baseline_ms,
        }
    )
    results["speedup_vs_2017"] = baseline_ms / results["full_prediction_ms"]
    print(json.dumps(results, indent=1))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
