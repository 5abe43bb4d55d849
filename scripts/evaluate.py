#!/usr/bin/env python
"""Evaluate agents that finish the human-initiated reach, over seeded episodes.

For every env, agent and release fraction, runs ``--episodes`` episodes (episode j aims at
target ``j mod K`` with seed ``seed + j``: the same episodes for every agent and release
fraction) and reports success rate, goal error (median, 90th percentile, mm), recognition
rate, stall rate, time to reach the goal and per-step agent latency.

Agents: ``promp`` (needs ``--model``, an npz from ``fit_promps.py``), the references
``oracle`` (told the true target: the ceiling), ``hold``, ``extrapolate``, ``nearest``, and
``promp_true_duration`` (the ProMP agent told the person's true duration: its ceiling); ``all``
is promp plus these five. ``rl`` loads a stable-baselines3 model:
``--agent rl --model RUN_FOLDER`` (its ``config.json`` names the algo and the env; a run is
evaluated on the env it was trained on, with the ``env_kwargs`` it was trained with).

Evaluation seeds that overlap the seeds of the demonstrations the ``--model`` was fitted on
(``data_seed`` and ``n_demos`` in its ``.json`` description) are refused: the same seed and
target give the same person, so such a test episode would be a training one. Envs, agents and
release fractions must each be listed once.

Writes ``--json OUT`` (a list of rows keyed env, agent, release, episodes, success_pct,
goal_err_median_mm, goal_err_p90_mm, recognition_pct, stall_pct, plus extras), and next to it
``OUT`` with ``.config.json`` (arguments, seed, resolved configuration) and ``.episodes.json``
(one record per episode).

Example::

    python scripts/evaluate.py --env icub_collab_env/Heights-v0 --agent all \
        --model results/models/heights.npz --episodes 60 --release 0.2,0.3,0.4,0.5,0.6 \
        --seed 100 --json results/eval/heights.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

os.environ.setdefault("MUJOCO_GL", "egl")

from predictor.evaluation import (
    AGENTS,
    evaluate,
    load_config,
    make_agent,
    make_env,
    markdown_table,
    parse_number_list,
    results_to_dicts,
    summarise,
)
from predictor.references import REFERENCE_AGENTS

if TYPE_CHECKING:
    import gymnasium as gym

    from predictor.promp import ProMP
    from predictor.recognition import IntentionModel

sys.path.insert(0, str(Path(__file__).resolve().parent))
from collect_demos import resolve_env

DEFAULT_CONFIG = Path(__file__).resolve().parent / "configs" / "promp.yaml"


def parse_agents(text: str) -> list[str]:
    """Agent names from a comma-separated list (``all`` expands to promp + references)."""
    names: list[str] = []
    for a in (x.strip() for x in text.split(",") if x.strip()):
        if a == "all":
            names += ["promp", *REFERENCE_AGENTS, "promp_true_duration"]
        elif a in AGENTS:
            names.append(a)
        else:
            raise ValueError(f"unknown agent {a!r}; expected {AGENTS} or 'all'")
    if not names:
        raise ValueError(f"--agent needs at least one name from {AGENTS} or 'all', got {text!r}")
    return list(dict.fromkeys(names))


def parse_envs(text: str) -> list[str]:
    """Env ids from a comma-separated list of ids or short names, at least one, distinct."""
    envs = [resolve_env(e.strip()) for e in text.split(",") if e.strip()]
    if not envs:
        raise ValueError(f"--env needs at least one env id or task name, got {text!r}")
    twice = sorted({e for e in envs if envs.count(e) > 1})
    if twice:
        raise ValueError(f"--env names {twice} more than once (after resolving short names)")
    return envs


def parse_releases(text: str) -> list[float]:
    """Release fractions from a comma-separated list, each in [0, 1], distinct."""
    return parse_number_list(text, "--release", 0.0, 1.0)


def model_description(model_path: str | Path) -> dict:
    """Read the ``.json`` description ``fit_promps.py`` writes beside a model (empty if none)."""
    side = Path(model_path).with_suffix(".json")
    return json.loads(side.read_text()) if side.is_file() else {}


def demo_seeds(model_path: str | Path) -> range | None:
    """Seeds of the demonstrations a model was fitted on, from its ``.json`` description.

    ``collect_demos.py`` runs demonstration ``i`` with seed ``seed + i``; ``fit_promps.py``
    stores that seed (``data_seed``) and the demonstrations per task (``n_demos``). None when
    the description does not say (e.g. a model fitted on recordings).
    """
    desc = model_description(model_path)
    seed, n = desc.get("data_seed"), desc.get("n_demos")
    if seed is None or not isinstance(n, dict):
        return None
    return range(int(seed), int(seed) + sum(int(v) for v in n.values()))


def check_seeds(model_path: str | Path, seed: int, episodes: int) -> None:
    """Raise ``ValueError`` if an evaluation seed is the seed of a training demonstration.

    The same seed and target give the same person (start, style, timing, stopping point), so
    such a test episode would be a training demonstration released early.
    """
    train = demo_seeds(model_path)
    if train is None:
        return
    test = range(seed, seed + episodes)
    if max(train.start, test.start) < min(train.stop, test.stop):
        raise ValueError(
            f"evaluation seeds {test.start}..{test.stop - 1} overlap the seeds "
            f"{train.start}..{train.stop - 1} of the demonstrations {model_path} was fitted on "
            f"(the same seed and target give the same person: a test episode would be a training "
            f"one); choose --seed >= {train.stop}"
        )


def promp_config(cfg: dict, model_path: str | Path) -> dict:
    """Complete ``cfg`` (in place) with the features and goal points of a fitted model.

    The model's ``.json`` description (written by ``fit_promps.py``) gives the features it was
    fitted on and, for ``end_point: demos``, the mean demonstrated end point per task.
    """
    desc = model_description(model_path)
    if desc.get("features"):
        cfg["features"] = list(desc["features"])
    if cfg["agent"].get("end_point") == "demos":
        if "goal_points" not in desc:
            raise ValueError(
                f"end_point 'demos' needs goal_points in {Path(model_path).with_suffix('.json')} "
                "(fit_promps.py)"
            )
        cfg["agent"]["goal_points"] = desc["goal_points"]
    return cfg


def build(
    env_id: str,
    agents: list[str],
    model_path: str | None,
    config: str | None = None,
    algo: str | None = None,
    seed: int | None = None,
    episodes: int = 0,
) -> tuple:
    """Make the env and the agents by name, after every check that needs no episode.

    With ``seed`` and a ProMP model, the evaluation seeds ``seed .. seed + episodes - 1`` are
    checked against the model's demonstration seeds (:func:`check_seeds`). With ``rl``, the
    env gets the ``env_kwargs`` the run was trained with (none for the committed runs).
    """
    cfg = load_config(config, env_id)
    model = None
    if "promp" in agents or "promp_true_duration" in agents:
        if model_path is None:
            raise ValueError("--agent promp needs --model MODEL.npz (from fit_promps.py)")
        from predictor.serialization import load_model

        model = load_model(model_path)
        promp_config(cfg, model_path)
        if seed is not None:
            check_seeds(model_path, seed, episodes)
    env_kwargs = {}
    if "rl" in agents and model_path is not None:
        from icub_collab_env.rl import run_env_kwargs

        env_kwargs = run_env_kwargs(model_path)
    env = make_env(env_id, **env_kwargs)
    try:
        built = _agents(env, agents, cfg, model, model_path, algo)
    except BaseException:
        env.close()
        raise
    return env, built


def _agents(
    env: gym.Env,
    agents: list[str],
    cfg: dict[str, Any],
    model: ProMP | IntentionModel | None,
    model_path: str | None,
    algo: str | None,
) -> dict[str, Any]:
    built = {}
    for name in agents:
        promp_like = name in ("promp", "promp_true_duration")
        kwargs = dict(cfg["agent"]) if promp_like else dict(cfg["references"].get(name, {}))
        if promp_like:
            kwargs.setdefault("features", cfg["features"])
        if name == "promp_true_duration":  # a reference: its own options as well
            kwargs.update(cfg["references"].get(name, {}))
        built[name] = make_agent(
            name, env, model=model, agent_kwargs=kwargs, rl_path=model_path, rl_algo=algo
        )
    return built


def run(
    env_id: str,
    agents: list[str],
    model_path: str | None,
    episodes: int,
    releases: list[float],
    seed: int,
    config: str | None = None,
    algo: str | None = None,
    progress: bool = True,
    built: tuple | None = None,
) -> tuple[list[dict], list]:
    """Evaluate the agents on one env; return the summary rows and the episode results.

    ``built`` is the output of :func:`build` for these arguments (built here when None).
    """
    if built is None:
        built = build(env_id, agents, model_path, config, algo, seed, episodes)
    env, named = built
    try:
        results = evaluate(env, named, releases, episodes, seed=seed, progress=progress)
    finally:
        env.close()
    return summarise(results), results


def machine() -> dict:
    """Python version, CPU count and platform of this run."""
    return {
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
    }


def transfer(
    args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str] | None = None
) -> list[dict]:
    """Score a model on recorded demonstrations (the ``--recordings`` mode)."""
    from predictor.evaluation import recognise_recordings
    from predictor.io import load_dataset
    from predictor.recognition import IntentionModel
    from predictor.serialization import load_model

    if not args.model:
        ap.error("--recordings needs --model MODEL.npz")
    if not Path(args.model).is_file():
        ap.error(f"--model expects an existing MODEL.npz, got {args.model}")
    folders = [f.strip() for f in args.recordings.split(",") if f.strip()]
    try:
        fractions = parse_releases(args.release)
        bad = [f for f in fractions if not 0.0 < f < 1.0]
        if bad:
            raise ValueError(
                f"--release with --recordings gives observed fractions, each in (0, 1), got {bad}"
            )
        if not folders or len(set(folders)) != len(folders):
            raise ValueError(f"--recordings needs distinct folders, got {args.recordings!r}")
        model = load_model(args.model)
        if not isinstance(model, IntentionModel):
            raise ValueError(
                f"--model {args.model}: --recordings needs an IntentionModel (one ProMP per "
                f"task, as fit_promps.py writes), got a {type(model).__name__}"
            )
        feats = model_description(args.model).get("features")
        datasets = {folder: load_dataset(folder) for folder in folders}
        for folder, data in datasets.items():
            missing = [k for k in data if k not in model.tasks_]
            if missing:
                raise ValueError(
                    f"{folder}: tasks {missing} are not among the model's tasks {model.tasks_}"
                )
    except ValueError as exc:
        ap.error(str(exc))
    t0 = time.perf_counter()
    rows = []
    for folder, data in datasets.items():
        for r in recognise_recordings(model, data, fractions, feats or ("position",)):
            rows.append({"dataset": str(folder), "model": args.model, **r})
    for r in rows:
        print(
            f"{r['dataset']}: observed {r['observed']:.2f}, {r['n_tests']} tests, recognition "
            f"{r['recognition_pct']} %, end point {r['endpoint_median_mm']} mm (median)"
        )
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
        meta = {
            "script": "evaluate.py",
            "mode": "recordings",
            "argv": sys.argv if argv is None else ["evaluate.py", *argv],
            "recordings": folders,
            "model": args.model,
            "features": list(feats or ("position",)),
            "observed": fractions,
            "wall_s": round(time.perf_counter() - t0, 2),
            "machine": machine(),
        }
        side = Path(f"{args.json.with_suffix('')}.config.json")
        side.write_text(json.dumps(meta, indent=1) + "\n")
    return rows


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--env",
        default="icub_collab_env/Heights-v0",
        help="env id(s) or task names, comma separated",
    )
    ap.add_argument("--agent", default="all", help=f"comma separated, from {AGENTS} or 'all'")
    ap.add_argument(
        "--model",
        help="ProMP model (.npz) for promp; for rl a train_rl.py run folder or its model.zip",
    )
    ap.add_argument(
        "--algo",
        default=None,
        help="for --agent rl: the run's algo or SB3 class, checked against its config.json "
        "(default: taken from it)",
    )
    ap.add_argument("--episodes", type=int, default=30, help="episodes per agent and release")
    ap.add_argument("--release", default="0.2,0.3,0.4,0.5,0.6", help="release fractions")
    ap.add_argument("--seed", type=int, default=100, help="seed of the first episode")
    ap.add_argument("--config", default=str(DEFAULT_CONFIG), help="YAML config keyed by env id")
    ap.add_argument("--json", type=Path, help="write the summary rows here")
    ap.add_argument(
        "--recordings",
        help="transfer check: score --model on recorded demonstrations instead of env episodes "
        "(a folder with one sub-folder per task, e.g. ../shared/seed-data/heights); --release "
        "gives the observed fractions",
    )
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if args.recordings:
        return transfer(args, ap, argv)
    built: dict[str, tuple] = {}
    try:
        envs = parse_envs(args.env)
        agents = parse_agents(args.agent)
        releases = parse_releases(args.release)
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        if args.model and not Path(args.model).exists():
            raise ValueError(f"--model expects an existing file or folder, got {args.model}")
        # every env's model, configuration and agents, checked before any episode runs
        for env_id in envs:
            built[env_id] = build(
                env_id, agents, args.model, args.config, args.algo, args.seed, args.episodes
            )
    except ValueError as exc:
        for env, _ in built.values():
            env.close()
        ap.error(str(exc))
    t0 = time.perf_counter()
    rows, episodes = [], []
    for env_id in envs:
        r, e = run(
            env_id, agents, args.model, args.episodes, releases, args.seed, args.config,
            args.algo, not args.no_progress, built=built[env_id],
        )  # fmt: skip
        rows += r
        episodes += e
    wall = time.perf_counter() - t0
    print(markdown_table(rows))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
        meta = {
            "script": "evaluate.py",
            "argv": sys.argv if argv is None else ["evaluate.py", *argv],
            "envs": envs,
            "agents": agents,
            "model": args.model,
            "episodes": args.episodes,
            "releases": releases,
            "seed": args.seed,
            "config": {e: load_config(args.config, e) for e in envs},
            "wall_s": round(wall, 2),
            "machine": machine(),
        }
        base = args.json.with_suffix("")
        Path(f"{base}.config.json").write_text(json.dumps(meta, indent=1) + "\n")
        Path(f"{base}.episodes.json").write_text(
            json.dumps(results_to_dicts(episodes), indent=0) + "\n"
        )
        print(f"wrote {len(rows)} rows to {args.json} ({wall:.1f} s)")
    return rows


if __name__ == "__main__":
    main()
