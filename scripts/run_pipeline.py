#!/usr/bin/env python
"""The main job: demonstrations -> ProMPs -> the agent against the references, table and figures.

On one env (``heights`` by default):

1. collect full guided demonstrations (``collect_demos.py``), ``--per-task`` per target;
2. fit one ProMP per target (``fit_promps.py``);
3. evaluate the ProMP agent and the reference agents (oracle, hold, extrapolate, nearest) on
   ``--episodes`` seeded episodes per release fraction (``evaluate.py``);
4. write the table (JSON and Markdown) and the figures: success rate and goal error against the
   release fraction per agent, and an example episode in the style of the 2017 paper
   (observed part, prior band, prediction, actual path, targets).

Everything goes to ``--out`` (default ``results/pipeline/``); the run's arguments, seeds and
timings are in ``pipeline.json``. Demonstrations use seeds ``seed, seed + 1, ...``; evaluation
episodes use seeds from ``seed + 10000`` on, so no test episode is a training one.

Example::

    python scripts/run_pipeline.py                      # default size, about 5 minutes on 2 cores
    python scripts/run_pipeline.py --env FLT --per-task 40 --episodes 90 --out results/flt
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import collect_demos
import evaluate as evaluate_script
import fit_promps

from icub_collab_env.tasks import TASKS
from predictor.evaluation import (
    load_config,
    make_env,
    markdown_table,
    results_to_dicts,
    run_episode,
    task_spec,
)

if TYPE_CHECKING:
    from predictor.agent import ProMPAgent
    from predictor.recognition import IntentionModel

#: Offset between the demonstration seeds and the evaluation seeds.
EVAL_SEED_OFFSET = 10_000


#: Colours of the agents in the figures.
COLOURS = {
    "promp": "tab:blue",
    "oracle": "black",
    "hold": "tab:gray",
    "extrapolate": "tab:orange",
    "nearest": "tab:green",
    "promp_true_duration": "tab:cyan",
    "rl": "tab:purple",
}


def plot_vs_release(rows: list[dict], path: Path) -> Path:
    """Success rate and goal error against the release fraction, one line per agent.

    Parameters
    ----------
    rows : list of dict
        Summary rows of one env (``predictor.evaluation.summarise``).
    path : pathlib.Path
        Output PNG.

    Returns
    -------
    pathlib.Path
    """
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    for a in agents:
        rs = sorted((r for r in rows if r["agent"] == a), key=lambda r: r["release"])
        x = [100 * r["release"] for r in rs]
        style = dict(color=COLOURS.get(a), marker="o", label=a, lw=2 if a == "promp" else 1.2)
        if a in ("oracle", "promp_true_duration"):
            style["ls"] = "--"  # ceilings: told the truth
        ax1.plot(x, [r["success_pct"] for r in rs], **style)
        med = np.array([r["goal_err_median_mm"] for r in rs])
        p90 = np.array([r["goal_err_p90_mm"] for r in rs])
        ax2.plot(x, np.maximum(med, 0.5), **style)
        ax2.fill_between(
            x, np.maximum(med, 0.5), np.maximum(p90, 0.5), color=style["color"], alpha=0.12
        )
    env = rows[0]["env"].split("/")[-1] if rows else ""
    ax1.set(xlabel="release (% of the movement)", ylabel="success (%)", ylim=(-3, 103))
    ax1.set_title(f"{env}: success (goal within 3 cm)", fontsize=10)
    ax2.set(xlabel="release (% of the movement)", ylabel="goal error (mm)", yscale="log")
    ax2.axhline(30, color="red", lw=0.8, ls=":")
    ax2.set_title("goal error: median (line) to 90th pct (below 0.5 mm drawn at 0.5)", fontsize=9)
    ax1.legend(fontsize=8, loc="lower right")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    n = rows[0]["episodes"] if rows else 0
    fig.suptitle(f"{n} seeded episodes per agent and release fraction", fontsize=9, y=0.995)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_example_episode(
    env_id: str,
    agent: ProMPAgent,
    model: IntentionModel,
    seed: int,
    path: Path,
    release: float = 0.4,
    target: int | str = "top",
) -> tuple[Path, dict]:
    """Run one ProMP-agent episode and plot it in the style of the 2017 paper.

    Per axis against time: the prior of the executed task (mean and 2 sigma band, time-scaled
    to the predicted duration), the observed (guided) part, the predicted continuation with its
    2 sigma band, the path the robot actually took, and the goal of every target. A fourth panel
    shows the x-z plane (side view) with the targets.

    Parameters
    ----------
    env_id : str
        Env id.
    agent : ProMPAgent
        The agent (its ``prediction_`` is read after the episode).
    model : IntentionModel
        The agent's model (for the prior).
    seed : int
        Episode seed.
    path : pathlib.Path
        Output PNG.
    release : float
        Release fraction.
    target : int or str
        Intended target.

    Returns
    -------
    path : pathlib.Path
    summary : dict
        Episode outcome.
    """
    import matplotlib.pyplot as plt

    env = make_env(env_id)
    res = run_episode(env, agent, seed, {"target": target, "release_fraction": release},
                      agent_name="promp", release=release, record=True)  # fmt: skip
    t_rel = agent.release_time_
    if t_rel is None:
        env.close()
        raise RuntimeError(
            f"{env_id} episode {seed} (release {release}) never released the hand: nothing to plot"
        )
    u: Any = env.unwrapped  # the ICubCollabEnv (its dt and success radius)
    spec = task_spec(env)
    dt = u.dt
    traj = np.array(res.path)
    t = np.arange(len(traj)) * dt
    guided = t <= t_rel + 1e-9
    fig = plt.figure(figsize=(11, 6.4))
    axes = [fig.add_subplot(2, 3, i + 1) for i in range(3)]
    side = fig.add_subplot(2, 3, 4)
    top = fig.add_subplot(2, 3, 5)
    bars = fig.add_subplot(2, 3, 6)
    pred = agent.prediction_
    task = agent.chosen_task
    if pred is not None:
        assert task is not None and agent.reference_ is not None  # they come with a prediction
        pm = model.promps_[pred.recognition.component(task)]
        z = np.linspace(0, 1, 100)
        prior = pm.mean_trajectory(z)[:, :3] + (traj[0] if model.relative_to_start else 0.0)
        psd = np.sqrt(np.maximum(np.diagonal(pm.cov_trajectory(z), axis1=1, axis2=2), 0))[:, :3]
        t_prior = pred.onset + z * (pred.end_time - pred.onset)
        pt = pred.times
        ref_t, ref_p = agent.reference_
        pmean = pred.mean[:, :3]
        psd2 = pred.std[:, :3]
    t_end = min(float(t[-1]), (pred.end_time if pred is not None else t_rel) + 1.0)
    lo = np.minimum(traj.min(axis=0), np.min(spec.goals, axis=0)) - 0.04
    hi = np.maximum(traj.max(axis=0), np.max(spec.goals, axis=0)) + 0.04
    for d, ax in enumerate(axes):
        if pred is not None:
            ax.fill_between(t_prior, prior[:, d] - 2 * psd[:, d], prior[:, d] + 2 * psd[:, d],
                            color="tab:gray", alpha=0.2, label="prior (2σ)")  # fmt: skip
            ax.plot(t_prior, prior[:, d], color="tab:gray", lw=1)
            ax.fill_between(pt, pmean[:, d] - 2 * psd2[:, d], pmean[:, d] + 2 * psd2[:, d],
                            color="tab:blue", alpha=0.2, label="prediction (2σ)")  # fmt: skip
            ax.plot(pt, pmean[:, d], color="tab:blue", lw=1.5, ls="--")
            ax.plot(ref_t, ref_p[:, d], color="tab:purple", lw=1, ls=":", label="tracked path")
        ax.plot(
            t[~guided], traj[~guided, d], color="tab:red", lw=1.5, label="robot (after release)"
        )
        ax.plot(t[guided], traj[guided, d], color="black", lw=2.5, label="observed (guided)")
        ax.axvline(t_rel, color="black", lw=0.7, ls=":")
        for name, g in zip(spec.target_names, spec.goals, strict=True):
            ax.axhline(g[d], color="tab:green" if name == res.target else "tab:olive",
                       lw=1.2 if name == res.target else 0.6, ls="-.")  # fmt: skip
        ax.set(xlabel="time (s)", ylabel=f"{'xyz'[d]} (m)", xlim=(0, t_end))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    for ax, (i, j), title in ((side, (0, 2), "side view (x-z)"), (top, (1, 2), "front view (y-z)")):
        if pred is not None:
            ax.plot(prior[:, i], prior[:, j], color="tab:gray", lw=1, label="prior mean")
            ax.plot(pmean[:, i], pmean[:, j], color="tab:blue", ls="--", label="prediction")
            ax.plot(ref_p[:, i], ref_p[:, j], color="tab:purple", ls=":", label="tracked path")
        ax.plot(traj[~guided, i], traj[~guided, j], color="tab:red", label="robot")
        ax.plot(traj[guided, i], traj[guided, j], color="black", lw=2.5, label="observed")
        for name, g in zip(spec.target_names, spec.goals, strict=True):
            circ = plt.Circle((g[i], g[j]), u.success_radius, fill=False,
                              color="tab:green" if name == res.target else "tab:olive")  # fmt: skip
            ax.add_patch(circ)
            ax.annotate(name, (g[i], g[j]), fontsize=8, ha="center", va="bottom")
        ax.set(xlabel=f"{'xyz'[i]} (m)", ylabel=f"{'xyz'[j]} (m)", title=title)
        ax.set(xlim=(lo[i], hi[i]), ylim=(lo[j], hi[j]))
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    if agent.recognition_ is not None:
        rec = agent.recognition_
        colours = ["tab:green" if k == res.target else "tab:olive" for k in rec.tasks]
        bars.bar(rec.tasks, rec.posterior, color=colours)
        bars.axhline(agent.threshold, color="black", lw=0.8, ls=":", label="commit threshold")
        bars.set(ylim=(0, 1.05), ylabel="task posterior at the release")
        bars.set_title("recognition (green: intended)", fontsize=10)
        bars.legend(fontsize=7, loc="upper left")
    for ax in (side, top):
        ax.xaxis.set_major_locator(plt.MaxNLocator(3))
        ax.tick_params(axis="x", labelrotation=30, labelsize=8)  # narrow axes: no overlap
    fig.suptitle(
        f"{env_id.split('/')[-1]}: person aims at '{res.target}' ({res.style}), lets go at "
        f"{100 * release:.0f} %; agent executes '{task}'; final goal error "
        f"{1000 * res.goal_error_m:.0f} mm ({'success' if res.success else 'failure'})",
        fontsize=10,
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    env.close()
    return path, {
        "seed": seed, "target": res.target, "chosen": task, "success": res.success,
        "goal_error_mm": round(1000 * res.goal_error_m, 1), "release": release,
    }  # fmt: skip


def record_video(
    env_id: str, agent: Any, seed: int, folder: Path, release: float, target: int | str
) -> Path:
    """Film one ProMP-agent episode through ``gymnasium.wrappers.RecordVideo`` (headless EGL).

    320 x 240 pixels, every step (100 fps). With software rendering (no GPU) this takes
    minutes, which is why it is off by default.

    Parameters
    ----------
    env_id : str
        Env id.
    agent : object
        The agent.
    seed : int
        Episode seed.
    folder : pathlib.Path
        Video folder.
    release : float
        Release fraction.
    target : int or str
        Intended target.

    Returns
    -------
    pathlib.Path
        The video file.
    """
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        make_env(env_id, render_mode="rgb_array", width=320, height=240),
        video_folder=str(folder),
        episode_trigger=lambda _: True,
        name_prefix="example",
        disable_logger=True,
    )
    run_episode(env, agent, seed, {"target": target, "release_fraction": release})
    env.close()
    return sorted(Path(folder).glob("example*.mp4"))[-1]


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--env", default="heights", help="env id or task name (heights, FLT, sorting)")
    ap.add_argument("--per-task", type=int, default=20, help="demonstrations per target")
    ap.add_argument(
        "--episodes", type=int, default=45, help="evaluation episodes per agent and release"
    )
    ap.add_argument("--release", default="0.2,0.3,0.4,0.5,0.6", help="release fractions")
    ap.add_argument("--agent", default="all", help="agents to evaluate (see evaluate.py)")
    ap.add_argument("--seed", type=int, default=0, help="base seed")
    ap.add_argument("--config", default=str(evaluate_script.DEFAULT_CONFIG), help="YAML config")
    ap.add_argument("--out", type=Path, default=Path("results/pipeline"), help="output folder")
    ap.add_argument("--no-figures", action="store_true", help="skip the figures")
    ap.add_argument(
        "--video",
        action="store_true",
        help="also film the example episode (RecordVideo, mp4; minutes without a GPU)",
    )
    ap.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = ap.parse_args(argv)
    try:
        env_id = collect_demos.resolve_env(args.env)
        agents = evaluate_script.parse_agents(args.agent)
        if "rl" in agents:
            raise ValueError(
                "--agent rl is not part of the pipeline (it trains no RL policy): evaluate a "
                "train_rl.py run with evaluate.py --agent rl --model RUN_FOLDER"
            )
        releases = evaluate_script.parse_releases(args.release)
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        collect_demos.check_per_task(args.per_task)
        config = load_config(args.config, env_id)
        if args.out.exists() and not args.out.is_dir():
            raise ValueError(f"--out expects a folder, got the file {args.out}")
        n_targets = len(TASKS[gym.spec(env_id).kwargs["task"]].target_names)
        if args.per_task * n_targets > EVAL_SEED_OFFSET:
            raise ValueError(
                f"--per-task {args.per_task} x {n_targets} targets needs more than the "
                f"{EVAL_SEED_OFFSET} demonstration seeds below the evaluation seeds "
                f"(seed + {EVAL_SEED_OFFSET} on): at most {EVAL_SEED_OFFSET // n_targets}"
            )
    except ValueError as exc:
        ap.error(str(exc))
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    progress = not args.no_progress
    timings: dict[str, float] = {}
    t_all = time.perf_counter()

    t0 = time.perf_counter()
    print(f"[1/4] collecting {args.per_task} demonstrations per target on {env_id}")
    collect_demos.collect(env_id, args.per_task, args.seed, out / "demos", progress=progress)
    timings["collect_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    print("[2/4] fitting one ProMP per target")
    model_path = out / "model.npz"
    fit_promps.fit(out / "demos", model_path, env_id, Path(args.config))
    timings["fit_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    print(
        f"[3/4] evaluating {', '.join(agents)}: {args.episodes} episodes x {len(releases)} releases"
    )
    eval_seed = args.seed + EVAL_SEED_OFFSET
    rows, episodes = evaluate_script.run(
        env_id, agents, str(model_path), args.episodes, releases, eval_seed, args.config,
        progress=progress,
    )  # fmt: skip
    timings["evaluate_s"] = time.perf_counter() - t0
    (out / "results.json").write_text(json.dumps(rows, indent=1) + "\n")
    (out / "results.episodes.json").write_text(json.dumps(results_to_dicts(episodes)) + "\n")
    table = markdown_table(rows)
    (out / "results.md").write_text(
        f"# {env_id}: ProMP agent against the references\n\n"
        f"{args.per_task} demonstrations per target, {args.episodes} episodes per agent and "
        f"release fraction, seeds {eval_seed}..{eval_seed + args.episodes - 1}.\n\n{table}"
    )

    figures = []
    if not args.no_figures:
        t0 = time.perf_counter()
        print("[4/4] figures")
        figures.append(plot_vs_release(rows, out / "success_goal_error_vs_release.png"))
        if "promp" in agents:
            from predictor.evaluation import make_agent
            from predictor.serialization import load_model

            model = load_model(model_path)
            cfg = evaluate_script.promp_config(load_config(args.config, env_id), model_path)
            env = make_env(env_id)
            kw = dict(cfg["agent"], features=cfg["features"])
            agent = make_agent("promp", env, model=model, agent_kwargs=kw)
            env.close()
            names = task_spec(env).target_names
            p, example = plot_example_episode(
                env_id,
                agent,
                cast("IntentionModel", model),  # fit_promps.py writes an IntentionModel
                eval_seed,
                out / "example_episode.png",
                0.4,
                names[-1],
            )
            figures.append(p)
            if args.video:
                figures.append(
                    record_video(env_id, agent, eval_seed, out / "video", 0.4, names[-1])
                )
        timings["figures_s"] = time.perf_counter() - t0
    timings["total_s"] = time.perf_counter() - t_all
    meta = {
        "script": "run_pipeline.py",
        "argv": sys.argv if argv is None else ["run_pipeline.py", *argv],
        "env": env_id,
        "per_task": args.per_task,
        "episodes": args.episodes,
        "releases": releases,
        "agents": agents,
        "seed": args.seed,
        "eval_seed": eval_seed,
        "config_file": str(args.config),
        "config": config,
        "timings_s": {k: round(v, 2) for k, v in timings.items()},
        "figures": [str(f) for f in figures],
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
    }
    (out / "pipeline.json").write_text(json.dumps(meta, indent=1) + "\n")
    print(table)
    print(f"done in {timings['total_s']:.0f} s; outputs in {out.resolve()}:")
    for name in sorted(p.name for p in out.iterdir()):
        print(f"  {out / name}")
    return meta


if __name__ == "__main__":
    main()
