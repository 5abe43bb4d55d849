#!/usr/bin/env python
"""Side-by-side comparison of the RL baselines with the ProMP agent (issue 6).

Reads the committed results and writes ``docs/results.md`` and the figures
``assets/rl_success.png``, ``assets/rl_goal_error.png`` and ``assets/rl_cost.png``:

- RL: ``<results>/<env>/<algo>/seed<S>/config.json`` (written by ``train_rl.py``: seed, env
  steps, wall-clock training time) and ``eval.json`` (summary rows of the shared evaluation
  loop, the same episodes as ``scripts/evaluate.py``);
- ProMP and the reference agents: ``<results>/<env>/promp/eval.json`` (rows of
  ``scripts/evaluate.py --agent all``) and ``promp/cost.json`` (demonstrations used, their env
  steps, collection and fitting time).

Per method and release fraction: success rate (mean and spread over the training seeds),
goal error median and 90th percentile (mean over seeds of the per-seed statistic), and the
cost. Nothing is recomputed from models; the command only re-reads the JSONs, so it
regenerates the committed tables and figures exactly::

    python scripts/compare.py
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: Display order and labels of the methods.
METHODS = {
    "promp": "ProMP agent",
    "ppo": "PPO + history",
    "sac": "SAC + history",
    "recurrent_ppo": "RecurrentPPO (LSTM)",
    "ppo_nohist": "PPO, no history (lower bound)",
    "sac_her": "SAC + HER, told the goal (upper bound)",
    "oracle": "oracle (told the goal)",
    "nearest": "nearest",
    "extrapolate": "extrapolate",
    "hold": "hold",
    "promp_true_duration": "ProMP told the true duration (ceiling)",
}
RL = ("ppo", "sac", "recurrent_ppo", "ppo_nohist", "sac_her")
COLOURS = {
    "promp": "tab:blue",
    "ppo": "tab:red",
    "sac": "tab:purple",
    "recurrent_ppo": "tab:brown",
    "ppo_nohist": "tab:pink",
    "sac_her": "tab:olive",
    "oracle": "black",
    "nearest": "tab:green",
    "extrapolate": "tab:orange",
    "hold": "tab:gray",
    "promp_true_duration": "tab:cyan",
}


def _check_run(run: Path, algo: str, env: str, config: dict, rows: list, eval_seed: Any) -> None:
    """Refuse a run whose files disagree with the folder it sits in or with the ProMP episodes."""
    want = algo.split("@")[0]
    if config.get("algo", want) != want:
        raise ValueError(f"{run}/config.json is a run of {config['algo']!r}, expected {want!r}")
    if config.get("env", env) != env:
        raise ValueError(f"{run}/config.json was trained on {config['env']!r}, expected {env!r}")
    envs = {r.get("env", env) for r in rows}
    if envs != {env}:
        raise ValueError(f"{run}/eval.json has rows of {sorted(envs)}, expected {env!r}")
    meta = run / "eval.config.json"
    seed = json.loads(meta.read_text()).get("seed") if meta.is_file() else None
    if eval_seed is not None and seed is not None and seed != eval_seed:
        raise ValueError(
            f"{meta} evaluated episodes from seed {seed}, the ProMP agent's from seed "
            f"{eval_seed}: not the same episodes"
        )


def load_rl(
    results: Path, env: str, eval_seed: int | None = None
) -> dict[str, list[dict[str, Any]]]:
    """Load the evaluated runs per algo (``config``, ``rows`` and ``dir`` of every seed).

    A run whose config names another algo or env than its folder, whose rows are of another
    env, or whose ``eval.config.json`` seed is not ``eval_seed`` (the ProMP evaluation's)
    raises ``ValueError``.
    """
    out: dict[str, list[dict[str, Any]]] = {}
    base = results / env.split("/")[-1]
    # <algo>/ holds the main budget; <algo>@<steps>/ a budget check of the same method.
    extra = sorted(p.name for p in base.glob("*@*") if p.name.split("@")[0] in RL)
    for algo in [*RL, *extra]:
        for run in sorted((base / algo).glob("seed*")):
            cfg, ev = run / "config.json", run / "eval.json"
            if cfg.is_file() and ev.is_file():
                rows = json.loads(ev.read_text())
                config = json.loads(cfg.read_text())
                _check_run(run, algo, env, config, rows, eval_seed)
                out.setdefault(algo, []).append({"config": config, "rows": rows, "dir": run})
    return out


def load_promp(results: Path, env: str) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Rows of ``evaluate.py --agent all`` and the ProMP cost record (empty when absent)."""
    base = results / env.split("/")[-1] / "promp"
    rows = json.loads((base / "eval.json").read_text()) if (base / "eval.json").is_file() else []
    cost = json.loads((base / "cost.json").read_text()) if (base / "cost.json").is_file() else {}
    cost["_eval_config"] = str(base / "eval.config.json")
    return rows, cost


def _stat(vals: list[float | None]) -> tuple[float, float, int]:
    v = np.array([x for x in vals if x is not None], dtype=float)
    if v.size == 0:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0, int(v.size)


def _value(row: dict[str, Any], key: str) -> float | None:
    """Return a row's value; the success rate as the exact fraction of its episodes.

    ``eval.json`` rounds percentages to 0.1; averaging the rounded rates of several seeds
    would be off by up to 0.05 (e.g. 58.4 for 58.33), so the success count is recovered first
    (exact: the rates of ``episodes`` episodes are more than 0.1 apart).
    """
    v = row[key]
    if key == "success_pct" and v is not None:
        n = int(row["episodes"])
        exact = 100.0 * round(float(v) * n / 100.0) / n
        if abs(exact - float(v)) <= 0.05 + 1e-9:  # a rate of n episodes rounded to 0.1
            return exact
    return v


def per_release(runs: list[dict[str, Any]], key: str) -> dict[float, tuple[float, float, int]]:
    """Mean, standard deviation over seeds, and number of seeds of a row key per release."""
    by: dict[float, list] = {}
    for run in runs:
        for r in run["rows"]:
            by.setdefault(float(r["release"]), []).append(_value(r, key))
    return {rel: _stat(v) for rel, v in sorted(by.items())}


def _fmt(m: float, s: float, n: int, nd: int = 1) -> str:
    if not np.isfinite(m):
        return "-"
    return f"{m:.{nd}f} ± {s:.{nd}f}" if n > 1 else f"{m:.{nd}f}"


def build_table(
    rl: dict[str, list[dict[str, Any]]], promp_rows: list[dict[str, Any]]
) -> tuple[list[float], dict[str, dict[str, dict[float, tuple[float, float, int]]]]]:
    """Statistics per method, metric and release (ProMP rows count as one 'seed')."""
    stats: dict[str, dict[str, dict[float, tuple[float, float, int]]]] = {}
    keys = ("success_pct", "goal_err_median_mm", "goal_err_p90_mm", "latency_median_ms")
    agents = list(dict.fromkeys(r["agent"] for r in promp_rows))
    for agent in agents:
        runs = [{"rows": [r for r in promp_rows if r["agent"] == agent]}]
        stats[agent] = {k: per_release(runs, k) for k in keys}
    for algo, runs in rl.items():
        stats[algo] = {k: per_release(runs, k) for k in keys}
    releases = sorted({rel for s in stats.values() for rel in s["success_pct"]})
    return releases, stats


def _order(names: Any) -> list[str]:
    names = list(names)
    out = []
    for m in METHODS:
        out += [m] if m in names else []
        out += sorted((n for n in names if n.startswith(m + "@")), key=_budget)
    return out + [m for m in names if m not in out]


def _budget(name: str) -> int:
    return int(name.split("@")[1]) if "@" in name else 0


def label(name: str) -> str:
    """Display name of a method (``algo@steps``: the budget check of ``algo``)."""
    if "@" in name:
        algo, steps = name.split("@")
        return f"{METHODS.get(algo, algo)}, {int(steps):,} steps"
    return METHODS.get(name, name)


def colour(name: str) -> str | None:
    """Plot colour of a method."""
    return COLOURS.get(name.split("@")[0])


def markdown(
    env: str,
    rl: dict[str, list[dict[str, Any]]],
    promp_rows: list[dict[str, Any]],
    promp_cost: dict[str, Any],
    figure_dir: str = "../assets",
) -> str:
    """Write the text of ``docs/results.md`` (figures linked from ``figure_dir``)."""
    releases, stats = build_table(rl, promp_rows)
    lines = [
        "# Results: RL baselines against the ProMP agent",
        "",
        "Generated by `python scripts/compare.py` from the committed JSONs in `docs/results/rl/`"
        " (do not edit by hand; the method, budgets and caveats are in `docs/rl.md`).",
        "",
        f"Env `{env}`. Every agent runs the same evaluation loop "
        "(`predictor.evaluation.evaluate`, as `scripts/evaluate.py`): at each release fraction, "
        "the same seeded episodes (episode j aims at target j mod 3 with seed 100 + j), "
        "deterministic actions, an env separate from training. RL cells give the mean ± "
        "standard deviation over training seeds of the per-seed statistic; the ProMP agent "
        "and the references are deterministic given the episodes (one evaluation).",
        "",
    ]
    meta = Path(promp_cost.get("_eval_config", ""))
    if promp_rows and meta.is_file():
        argv = json.loads(meta.read_text()).get("argv", [])
        lines += [
            "ProMP agent and references: `" + " ".join(str(a) for a in argv) + "`, on a model "
            f"fitted on {promp_cost.get('n_demos', '?')} demonstrations "
            f"(`collect_demos.py --per-task {promp_cost.get('per_task', '?')} --seed "
            f"{promp_cost.get('demo_seed', '?')}`, then `fit_promps.py`).",
            "",
        ]
    n_eps: dict[str, Any] = {}
    for r in promp_rows:
        n_eps.setdefault(r["agent"], set()).add(r["episodes"])
    for algo, runs in rl.items():
        n_eps[algo] = {r["episodes"] for run in runs for r in run["rows"]}
    n_eps = {k: ", ".join(str(n) for n in sorted(v)) for k, v in n_eps.items()}
    methods = _order(stats)
    for key, title, nd in (
        ("success_pct", "Success rate (%, final palm within 3 cm of the goal)", 1),
        ("goal_err_median_mm", "Goal error at the end, median (mm)", 1),
        ("goal_err_p90_mm", "Goal error at the end, 90th percentile (mm)", 1),
    ):
        lines += [f"## {title}", ""]
        head = "| method | seeds | episodes / release | " + " | ".join(
            f"{r:.0%} release" for r in releases
        )
        lines += [head + " |", "|" + "---|" * (3 + len(releases))]
        for m in methods:
            s = stats[m][key]
            seeds = str(len(rl[m])) if m in rl else "-"
            cells = [_fmt(*s[r], nd=nd) if r in s else "-" for r in releases]
            lines.append(
                f"| {label(m)} | {seeds} | {n_eps.get(m, '-')} | " + " | ".join(cells) + " |"
            )
        lines.append("")
    # Success per target at the middle release: shows which targets a policy has learnt.
    rel_t = 0.4 if 0.4 in releases else (releases[len(releases) // 2] if releases else None)
    targets: list[str] = []
    for r in promp_rows + [x for runs in rl.values() for run in runs for x in run["rows"]]:
        for t in r.get("success_by_target_pct") or {}:
            if t not in targets:
                targets.append(t)
    if rel_t is not None and targets:
        lines += [
            f"## Success per target at {rel_t:.0%} release (%)",
            "",
            "| method | " + " | ".join(targets) + " |",
            "|" + "---|" * (1 + len(targets)),
        ]
        for m in methods:
            if m in rl:
                runs_rows = [run["rows"] for run in rl[m]]
            else:
                runs_rows = [[r for r in promp_rows if r["agent"] == m]]
            cells = []
            for t in targets:
                vals = [
                    (r.get("success_by_target_pct") or {}).get(t)
                    for rows in runs_rows
                    for r in rows
                    if float(r["release"]) == rel_t
                ]
                cells.append(_fmt(*_stat(vals)))
            lines.append(f"| {label(m)} | " + " | ".join(cells) + " |")
        lines.append("")
    # Cost table.
    lines += [
        "## Cost",
        "",
        "| method | training data | env steps (per seed) | wall-clock training (per seed) "
        "(s) | inference per step, median (ms) |",
        "|---|---|---|---|---|",
    ]
    if promp_rows:
        lat = _stat([r["latency_median_ms"] for r in promp_rows if r["agent"] == "promp"])
        demos = promp_cost.get("n_demos", "-")
        steps = promp_cost.get("demo_env_steps", "-")
        steps = f"{steps:,}" if isinstance(steps, int) else steps  # no cost.json: "-"
        wall = promp_cost.get("collect_wall_s", 0.0) + promp_cost.get("fit_wall_s", 0.0)
        lines.append(
            f"| {METHODS['promp']} | {demos} demonstrations ({promp_cost.get('per_task', '-')} per"
            f" target) | {steps} (the demonstrations) | {wall:.1f} (collect + fit) | "
            f"{_fmt(lat[0], 0, 1, 3)} |"
        )
    for algo in _order(rl):
        runs = rl[algo]
        steps = _stat([r["config"]["env_steps"] for r in runs])
        wall = _stat([r["config"]["train_wall_s"] for r in runs])
        lat = _stat([np.median([x["latency_median_ms"] for x in r["rows"]]) for r in runs])
        seeds = ", ".join(str(r["config"]["seed"]) for r in runs)
        lines.append(
            f"| {label(algo)} | own interaction, seeds {seeds}"
            f" | {int(round(steps[0])):,} | {_fmt(wall[0], wall[1], wall[2], 0)} | "
            f"{_fmt(lat[0], lat[1], lat[2], 3)} |"
        )
    lines += [
        "",
        "Wall-clock times are on this machine (2 CPU cores shared with other jobs, one torch "
        "thread); inference is the wall time of one `predict` call inside the evaluation loop.",
        "",
    ]
    # Findings, computed from the numbers.
    if "promp" in stats and rl:
        lines += ["## Findings (computed)", ""]
        learned = [a for a in rl if not a.startswith("sac_her")]
        for rel in releases if learned else ():  # SAC + HER alone (told the goal): none
            have = [a for a in learned if rel in stats[a]["success_pct"]]
            lacking = None  # a side without a row: said, never a "nan %" verdict
            if rel not in stats["promp"]["success_pct"]:
                lacking = "ProMP"
            elif not have:
                lacking = "RL"
            if lacking:
                lines.append(f"- {rel:.0%} release: not compared (no {lacking} row).")
                continue
            pm = stats["promp"]["success_pct"][rel][0]
            best = max(have, key=lambda a: stats[a]["success_pct"][rel][0])
            bm = stats[best]["success_pct"][rel][0]
            top = max(
                (r["success_pct"], a, run["config"]["seed"])
                for a in learned
                for run in rl[a]
                for r in run["rows"]
                if float(r["release"]) == rel
            )
            verdict = "ProMP ahead" if pm > bm else ("tie" if pm == bm else "RL ahead")
            lines.append(
                f"- {rel:.0%} release: ProMP agent {pm:.1f} % vs the best RL method without the "
                f"goal ({label(best)}, mean over seeds) {bm:.1f} %: {verdict}. Best single "
                f"RL run: {label(top[1])} seed {top[2]}, {top[0]:.1f} %."
            )
        lines.append("")
    lines += [
        "## Figures",
        "",
        f"![success]({figure_dir}/rl_success.png)",
        "",
        f"![goal error]({figure_dir}/rl_goal_error.png)",
        "",
        f"![cost]({figure_dir}/rl_cost.png)",
        "",
    ]
    return "\n".join(lines)


def figures(
    rl: dict[str, list[dict[str, Any]]],
    promp_rows: list[dict[str, Any]],
    promp_cost: dict[str, Any],
    assets: Path,
) -> list[Path]:
    """Success and goal error against the release fraction, and success against cost."""
    import matplotlib.pyplot as plt

    releases, stats = build_table(rl, promp_rows)
    paths = []
    for key, ylabel, fname in (
        ("success_pct", "success (%)", "rl_success.png"),
        ("goal_err_median_mm", "goal error, median (mm)", "rl_goal_error.png"),
    ):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for m in _order(stats):
            s = stats[m][key]
            x = np.array(sorted(s))
            y = np.array([s[r][0] for r in x])
            e = np.array([s[r][1] for r in x])
            is_rl = m.split("@")[0] in RL
            style = ("--" if "@" in m else "-") if is_rl or m == "promp" else ":"
            ax.plot(x, y, style, marker="o", ms=3, color=colour(m), label=label(m))
            if is_rl and np.any(e > 0):
                ax.fill_between(x, y - e, y + e, color=colour(m), alpha=0.15)
        ax.set_xlabel("release fraction of the movement")
        ax.set_ylabel(ylabel)
        if key == "goal_err_median_mm":
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        p = assets / fname
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)
    # Success at the middle release against the training cost.
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    rel = 0.4 if 0.4 in releases else (releases[len(releases) // 2] if releases else 0.4)
    for algo, runs in rl.items():
        for r in runs:
            row = [x for x in r["rows"] if float(x["release"]) == rel]
            if row:
                ax.scatter(
                    r["config"]["env_steps"], row[0]["success_pct"], color=colour(algo),
                    label=label(algo) if r is runs[0] else None,
                )  # fmt: skip
    pr = [x for x in promp_rows if x["agent"] == "promp" and float(x["release"]) == rel]
    if pr and promp_cost.get("demo_env_steps"):
        ax.scatter(
            promp_cost["demo_env_steps"], pr[0]["success_pct"], marker="*", s=160,
            color=COLOURS["promp"], label=f"ProMP agent ({promp_cost.get('n_demos')} demos)",
        )  # fmt: skip
    ax.set_xscale("log")
    ax.set_xlabel("env steps used (RL: training per seed; ProMP: its demonstrations)")
    ax.set_ylabel(f"success at {rel:.0%} release (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    p = assets / "rl_cost.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


def promp_cost_record(demos: Path, model: Path) -> dict[str, Any]:
    """Cost of the ProMP agent: demonstrations, their env steps, collection and fit time."""
    run = json.loads((demos / "run.json").read_text())
    fit = json.loads(model.with_suffix(".json").read_text())
    data = np.load(demos / "demos.npz", allow_pickle=True)
    steps = sum(len(data[k]) for k in data.files if k.startswith("time_"))
    return {
        "demos": str(demos),
        "model": str(model),
        "n_demos": int(run["n_demos"]),
        "per_task": int(run["per_task"]),
        "demo_seed": int(run["seed"]),
        "demo_env_steps": int(steps),
        "collect_wall_s": float(run["wall_s"]),
        "fit_wall_s": float(fit["wall_s"]),
    }


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--env", default="icub_collab_env/Heights-v0", help="env id")
    ap.add_argument("--results", type=Path, default=ROOT / "docs" / "results" / "rl")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "results.md")
    ap.add_argument("--assets", type=Path, default=ROOT / "assets")
    ap.add_argument("--no-figures", action="store_true", help="tables only")
    ap.add_argument(
        "--record-promp-cost",
        nargs=2,
        metavar=("DEMOS", "MODEL"),
        type=Path,
        help="write <results>/<env>/promp/cost.json from collect_demos/fit_promps outputs, exit",
    )
    args = ap.parse_args(argv)
    if args.record_promp_cost:
        rec = promp_cost_record(*args.record_promp_cost)
        out = args.results / args.env.split("/")[-1] / "promp" / "cost.json"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(rec, indent=1) + "\n")
        print(f"wrote {out}")
        return ""
    promp_rows, promp_cost = load_promp(args.results, args.env)
    meta = Path(promp_cost["_eval_config"])
    eval_seed = json.loads(meta.read_text()).get("seed") if meta.is_file() else None
    try:
        rl = load_rl(args.results, args.env, eval_seed)
    except ValueError as exc:
        ap.error(str(exc))
    if not rl and not promp_rows:
        ap.error(f"no results under {args.results} for {args.env}")
    rel = os.path.relpath(args.assets.resolve(), args.out.resolve().parent)
    text = markdown(args.env, rl, promp_rows, promp_cost, Path(rel).as_posix())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out}")
    if not args.no_figures:
        args.assets.mkdir(parents=True, exist_ok=True)
        for p in figures(rl, promp_rows, promp_cost, args.assets):
            print(f"wrote {p}")
    return text


if __name__ == "__main__":
    main()
