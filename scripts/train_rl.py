#!/usr/bin/env python
"""Train a stable-baselines3 baseline on an ``icub_collab_env`` env (rl-baselines3-zoo style).

Algos (``icub_collab_env.rl.ALGOS``): ``ppo`` and ``sac`` with the history wrapper,
``recurrent_ppo`` (LSTM on the raw observation), ``sac_her`` (the upper bound told the true
goal, hindsight experience replay), ``ppo_nohist`` (the lower bound, raw observation).
Hyperparameters come from ``scripts/hyperparams/<algo>.yml``, keyed by env id.

The run folder (``--out``, default ``runs/rl/<env>/<algo>_s<seed>``) gets ``model.zip``,
``vecnormalize.pkl``, ``config.json`` (arguments, resolved hyperparameters, seed, wall-clock
training time, env steps, versions) and, with ``--eval-episodes N``, ``eval.json`` (the
evaluation loop of the ProMP agent: episode j aims at target ``j mod K`` with seed
``--eval-seed + j`` at every release fraction, deterministic, on a separate env).
Tensorboard logs go to ``runs/tb/``. Once the new model is saved, the files a previous run
left in the folder and this run does not rewrite (its ``eval*.json``, and its
``vecnormalize.pkl`` when this run does not normalise) are removed.

Example::

    python scripts/train_rl.py --algo ppo --env icub_collab_env/Heights-v0 \
        --timesteps 300000 --seed 0 --eval-episodes 30
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from icub_collab_env.rl import (
    ALGOS,
    _check_algo,
    algo_class,
    evaluate_run,
    load_hyperparams,
    make_vec_env,
)
from predictor.evaluation import parse_number_list

ROOT = Path(__file__).resolve().parents[1]
HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams"
#: Keys of the YAML consumed here; everything else goes to the algorithm's constructor.
OWN_KEYS = (
    "n_envs",
    "n_timesteps",
    "policy",
    "normalize",
    "wrapper_kwargs",
    "env_kwargs",
    "vec_env",
)


def _activation(name: str) -> Any:
    import torch.nn as nn

    table = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}
    if name not in table:
        raise ValueError(f"unknown activation_fn {name!r}; expected one of {tuple(table)}")
    return table[name]


class TqdmCallback:
    """Factory of an SB3 callback that shows a tqdm progress bar of the env steps."""

    def __new__(cls, total: int) -> Any:  # noqa: D102
        from stable_baselines3.common.callbacks import BaseCallback
        from tqdm import tqdm

        class _Bar(BaseCallback):
            def _on_training_start(self) -> None:
                self.bar = tqdm(total=total, unit="step", desc="train", mininterval=2.0)

            def _on_step(self) -> bool:
                self.bar.update(self.training_env.num_envs)
                return True

            def _on_training_end(self) -> None:
                self.bar.close()

        return _Bar()


def train(
    algo: str,
    env_id: str,
    timesteps: int | None,
    seed: int,
    hyperparams: Path | None = None,
    out: Path | None = None,
    progress: bool = True,
    eval_episodes: int = 0,
    eval_seed: int = 100,
    eval_releases: tuple[float, ...] = (0.2, 0.3, 0.4, 0.5, 0.6),
    tensorboard: bool = True,
    argv: list[str] | None = None,
) -> dict[str, Any]:
    """Train, save and optionally evaluate one run; return its config.

    Raises
    ------
    ValueError
        Before any work, for an unknown algo, an env without a hyperparameter section, a
        number of steps that is not finite and >= 1 (``timesteps`` or the YAML's
        ``n_timesteps``), a negative seed, evaluation seed or number of evaluation episodes.
    """
    import stable_baselines3
    import torch
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.utils import set_random_seed

    spec = _check_algo(algo)
    for key, val in (("seed", seed), ("eval_seed", eval_seed), ("eval_episodes", eval_episodes)):
        if int(val) != val or val < 0:
            raise ValueError(f"{key} must be an integer >= 0, got {val!r}")
    hp_file = Path(hyperparams) if hyperparams else HYPERPARAMS / f"{algo}.yml"
    hp = load_hyperparams(hp_file, env_id)
    resolved = json.loads(json.dumps(hp))  # plain copy for the config
    steps = float(timesteps if timesteps is not None else float(hp.get("n_timesteps", 1e5)))
    if not (np.isfinite(steps) and steps >= 1):
        src = "timesteps" if timesteps is not None else f"n_timesteps of {hp_file}"
        raise ValueError(f"{src} must be a finite number of env steps >= 1, got {steps}")
    n_timesteps = int(steps)
    torch.set_num_threads(1)
    short = env_id.split("/")[-1]
    out = Path(out) if out else ROOT / "runs" / "rl" / short / f"{algo}_s{seed}"
    out.mkdir(parents=True, exist_ok=True)

    set_random_seed(seed)
    venv = make_vec_env(
        env_id,
        algo,
        n_envs=int(hp.get("n_envs", 1)),
        seed=seed,
        env_kwargs=hp.get("env_kwargs"),
        wrapper_kwargs=hp.get("wrapper_kwargs"),
        normalize=hp.get("normalize"),
        vec_env=hp.get("vec_env", "dummy"),
    )
    kwargs = {k: v for k, v in hp.items() if k not in OWN_KEYS}
    pk = dict(kwargs.pop("policy_kwargs", {}) or {})
    if "activation_fn" in pk:
        pk["activation_fn"] = _activation(pk["activation_fn"])
    if spec.her:
        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = dict(kwargs.get("replay_buffer_kwargs") or {})
    for key in ("learning_rate", "buffer_size", "learning_starts", "batch_size"):
        if isinstance(kwargs.get(key), str):
            kwargs[key] = float(kwargs[key])
    for key in ("buffer_size", "learning_starts", "batch_size", "n_steps"):
        if key in kwargs:
            kwargs[key] = int(kwargs[key])
    tb = str(ROOT / "runs" / "tb" / short) if tensorboard else None
    model = algo_class(algo)(
        hp.get("policy", spec.policy),
        venv,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=tb,
        policy_kwargs=pk or None,
        **kwargs,
    )
    callbacks = [TqdmCallback(n_timesteps)] if progress else []
    t0 = time.perf_counter()
    model.learn(
        total_timesteps=n_timesteps,
        callback=callbacks or None,
        tb_log_name=f"{algo}_s{seed}",
        progress_bar=False,
    )
    wall = time.perf_counter() - t0
    model.save(out / "model.zip")
    if hasattr(venv, "obs_rms"):
        venv.save(str(out / "vecnormalize.pkl"))
    else:
        (out / "vecnormalize.pkl").unlink(missing_ok=True)  # a previous run's statistics
    # A previous run's evaluation in this folder does not describe the new model.
    for name in ("eval.json", "eval.config.json", "eval.episodes.json"):
        (out / name).unlink(missing_ok=True)
    venv.close()
    config = {
        "script": "train_rl.py",
        "argv": argv if argv is not None else sys.argv,
        "algo": algo,
        "class": spec.cls,
        "variant": spec.variant,
        "policy": hp.get("policy", spec.policy),
        "env": env_id,
        "seed": seed,
        "timesteps_requested": n_timesteps,
        "env_steps": int(model.num_timesteps),
        "train_wall_s": round(wall, 1),
        "steps_per_s": round(model.num_timesteps / wall, 1),
        "hyperparams_file": str(
            hp_file.relative_to(ROOT) if hp_file.is_relative_to(ROOT) else hp_file
        ),
        "hyperparams": resolved,
        "wrapper_kwargs": hp.get("wrapper_kwargs") or {},
        "versions": {
            "python": platform.python_version(),
            "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__,
            "numpy": np.__version__,
        },
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
        "torch_threads": torch.get_num_threads(),
    }
    (out / "config.json").write_text(json.dumps(config, indent=1) + "\n")
    print(f"trained {algo} on {env_id}: {model.num_timesteps} steps in {wall:.0f} s -> {out}")
    if eval_episodes > 0:
        rows = evaluate_run(
            out,
            env_id,
            episodes=eval_episodes,
            releases=eval_releases,
            seed=eval_seed,
            json_out=out / "eval.json",
            progress=progress,
        )
        for r in rows:
            print(
                f"  release {r['release']:.1f}: success {r['success_pct']} %, goal error "
                f"median {r['goal_err_median_mm']} mm, p90 {r['goal_err_p90_mm']} mm"
            )
    return config


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--algo", required=True, choices=tuple(ALGOS))
    ap.add_argument("--env", default="icub_collab_env/Heights-v0", help="registered env id")
    ap.add_argument("--timesteps", type=float, help="env steps (default: n_timesteps of YAML)")
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    ap.add_argument("--hyperparams", type=Path, help="YAML keyed by env id")
    ap.add_argument("--out", type=Path, help="run folder")
    ap.add_argument("--eval-episodes", type=int, default=0, help="episodes per release after")
    ap.add_argument("--eval-seed", type=int, default=100, help="seed of the first eval episode")
    ap.add_argument("--eval-release", default="0.2,0.3,0.4,0.5,0.6", help="release fractions")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--no-tensorboard", action="store_true", help="no tensorboard logs")
    args = ap.parse_args(argv)
    if args.timesteps is not None and not (np.isfinite(args.timesteps) and args.timesteps >= 1):
        ap.error(f"--timesteps must be a finite number >= 1, got {args.timesteps}")
    if args.eval_episodes < 0:
        ap.error(f"--eval-episodes must be >= 0, got {args.eval_episodes}")
    if args.seed < 0:
        ap.error(f"--seed must be >= 0, got {args.seed}")
    if args.eval_seed < 0:
        ap.error(f"--eval-seed must be >= 0, got {args.eval_seed}")
    if args.hyperparams is not None and not args.hyperparams.is_file():
        ap.error(f"--hyperparams {args.hyperparams}: no such file (a YAML keyed by env id)")
    try:
        load_hyperparams(args.hyperparams or HYPERPARAMS / f"{args.algo}.yml", args.env)
    except ValueError as exc:
        ap.error(str(exc))
    try:
        rel = tuple(parse_number_list(args.eval_release, "--eval-release", 0.0, 1.0))
    except ValueError as exc:
        ap.error(str(exc))
    return train(
        args.algo,
        args.env,
        None if args.timesteps is None else int(args.timesteps),
        args.seed,
        args.hyperparams,
        args.out,
        progress=not args.no_progress,
        eval_episodes=args.eval_episodes,
        eval_seed=args.eval_seed,
        eval_releases=rel,
        tensorboard=not args.no_tensorboard,
        argv=sys.argv if argv is None else ["train_rl.py", *argv],
    )


if __name__ == "__main__":
    main()
