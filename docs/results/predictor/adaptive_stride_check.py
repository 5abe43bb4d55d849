r"""The adaptive duration grid with a coarser stride against the exhaustive one (issue 4 notes).

1. ``recorded``: leave-one-out on the recorded heights and FLT demonstrations (every
   demonstration held out once, 20 / 30 / 40 / 60 % of it observed), the largest task-posterior
   difference between ``grid_search = "exhaustive"`` and ``"adaptive"`` with
   ``adaptive_stride = S`` and the number of MAP changes, for the benchmark configuration
   (M = 16, noise 1e-5) and the heights agent's (M = 20, noise 3e-6).
2. ``simulated``: the same on full Heights-v3 / FLT-v3 demonstrations (validation seeds 50000..,
   30 per target, 10-90 % of the movement), with models fitted on ``collect_demos.py`` folders,
   and the largest relative difference of the posterior mean duration.
3. ``timing``: the ``bench_predictor.py`` case (K = 3, M = 16, 300 samples, 50 durations), the
   exhaustive grid and the adaptive one at strides 3, 5, 7, 10, 12, alternated call by call.

Usage::

    S=docs/results/predictor/adaptive_stride_check.py
    MUJOCO_GL=egl .venv/bin/python $S recorded --stride 7
    MUJOCO_GL=egl .venv/bin/python $S simulated --stride 7 \\
        --train results/v3/demos_heights results/v3/demos_FLT
    .venv/bin/python $S timing
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import csv
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from predictor.io import load_dataset
from predictor.recognition import IntentionModel

CONFIGS = {"bench": {"n_basis": 16, "noise": 1e-5}, "agent_heights": {"n_basis": 20, "noise": 3e-6}}


def _both(model: IntentionModel, t, y, stride: int):
    model.grid_search = "exhaustive"
    a = model.recognise(t, y)
    model.grid_search, model.adaptive_stride = "adaptive", stride
    b = model.recognise(t, y)
    model.grid_search = "exhaustive"
    return a, b


def recorded(seed_data: Path, stride: int) -> None:
    """Leave-one-out posterior differences on the recorded demonstrations."""
    for task_dir in ("heights", "FLT"):
        data = load_dataset(seed_data / task_dir)
        for name, cfg in CONFIGS.items():
            worst, flips, n = 0.0, 0, 0
            for k, recs in data.items():
                for i, test in enumerate(recs):
                    train = {
                        kk: [r for j, r in enumerate(vv) if not (kk == k and j == i)]
                        for kk, vv in data.items()
                    }
                    model = IntentionModel(**cfg).fit(
                        {kk: [r.position for r in vv] for kk, vv in train.items()},
                        times={kk: [r.time for r in vv] for kk, vv in train.items()},
                    )
                    for f in (0.2, 0.3, 0.4, 0.6):
                        m = max(3, int(round(f * len(test.time))))
                        a, b = _both(model, test.time[:m], test.position[:m], stride)
                        worst = max(worst, float(np.abs(a.posterior - b.posterior).max()))
                        flips += int(a.map_task != b.map_task)
                        n += 1
            print(
                f"{task_dir} {name} stride {stride}: max |dp| {worst:.2e}, MAP changes {flips}/{n}"
            )


def simulated(folders: list[Path], stride: int) -> None:
    """Posterior and duration differences on simulated validation demonstrations."""
    import gymnasium as gym

    import icub_collab_env  # noqa: F401

    for folder in folders:
        data = np.load(folder / "demos.npz")
        rows = list(csv.DictReader(open(folder / "index.csv")))
        env_id = __import__("json").loads((folder / "run.json").read_text())["env"]
        demos, times = {}, {}
        for r in rows:
            demos.setdefault(r["target"], []).append(data[f"hand_{r['i']}"])
            times.setdefault(r["target"], []).append(data[f"time_{r['i']}"])
        m_basis = 20 if "Heights" in env_id else 12
        model = IntentionModel(
            n_basis=m_basis, noise=3e-6, duration_method="bayes", onset_threshold=0.005,
            onset_prior=True, relative_to_start=True,
        ).fit(demos, times=times)  # fmt: skip
        env = gym.make(env_id)
        u = env.unwrapped
        worst = worst_t = 0.0
        flips = n = 0
        for i in range(90):
            _, info = env.reset(seed=50000 + i, options={"target": i % 3, "full_demo": True})
            p = u.human.plan_
            ts, ys = [0.0], [u.arm.palm_pos]
            while info["time"] < p.end_time + 0.1 - 1e-9:
                _, _, _, _, info = env.step(np.zeros(3, np.float32))
                ts.append(info["time"])
                ys.append(u.arm.palm_pos)
            ts, ys = np.array(ts), np.array(ys)
            for f in (0.1, 0.2, 0.3, 0.4, 0.6, 0.9):
                k = int(np.searchsorted(ts, p.dwell + f * p.duration + 1e-9))
                a, b = _both(model, ts[:k], ys[:k], stride)
                worst = max(worst, float(np.abs(a.posterior - b.posterior).max()))
                ta = a.durations[a.map_task].duration_mean
                worst_t = max(worst_t, abs(ta - b.durations[a.map_task].duration_mean) / ta)
                flips += int(a.map_task != b.map_task)
                n += 1
        print(
            f"{env_id} stride {stride}: max |dp| {worst:.2e}, max relative duration difference "
            f"{worst_t:.2e}, MAP changes {flips}/{n}"
        )


def timing(reps: int = 300) -> None:
    """Median ms of one full prediction per grid mode, alternated call by call."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "scripts"))
    from bench_predictor import make_data, reach

    rng = np.random.default_rng(0)
    demos, times = make_data(rng, 3, 10, 0.01)
    t_obs, y_obs = reach(demos["task0"][0][-1], 3.5, 0.3, 0.01, rng)
    t_obs, y_obs = t_obs[:300], y_obs[:300]
    model = IntentionModel(n_basis=16, noise=1e-5, n_durations=50).fit(demos, times)
    modes = [("exhaustive", 3)] + [("adaptive", s) for s in (3, 5, 7, 10, 12)]
    res: dict = {mode: [] for mode in modes}
    for _ in range(reps):
        for mode in modes:
            model.grid_search, model.adaptive_stride = mode
            t0 = time.perf_counter()
            model.predict(t_obs, y_obs)
            res[mode].append(time.perf_counter() - t0)
    for mode in modes:
        print(f"{mode[0]} stride {mode[1]}: {1000 * np.median(res[mode]):.2f} ms median")


def main(argv: list[str] | None = None) -> None:
    """Command line."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("check", choices=("recorded", "simulated", "timing"))
    ap.add_argument("--stride", type=int, default=7)
    ap.add_argument("--seed-data", type=Path, default=Path("../shared/seed-data"))
    ap.add_argument("--train", type=Path, nargs="+", help="collect_demos.py folders (simulated)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", DeprecationWarning)
    if args.check == "recorded":
        recorded(args.seed_data, args.stride)
    elif args.check == "simulated":
        simulated(args.train, args.stride)
    else:
        timing()


if __name__ == "__main__":
    main()
