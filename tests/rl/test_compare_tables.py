"""scripts/compare.py: the statistics over RL seeds and the cells of docs/results.md, recomputed.

Every mean, standard deviation, count and verdict of the generated tables is checked
against numpy on hand-made rows (a mutation audit of the script); no model is loaded.
"""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "compare_tables", Path(__file__).resolve().parents[2] / "scripts" / "compare.py"
)
compare = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(compare)

ENV = "icub_collab_env/Heights-v0"
RELEASES = (0.2, 0.4, 0.6)


def cell(values, nd=1):
    """Mean ± sample standard deviation of ``values`` as the tables print it."""
    v = np.asarray(values, dtype=float)
    return f"{v.mean():.{nd}f} ± {v.std(ddof=1):.{nd}f}" if v.size > 1 else f"{v.mean():.{nd}f}"


def rows(agent, success, goal, p90=None, latency=0.25, by_target=None, episodes=30):
    """Rows of one evaluation: one success rate and goal error per release."""
    out = []
    for i, rel in enumerate(RELEASES):
        out.append(
            {
                "env": ENV, "agent": agent, "release": rel, "episodes": episodes,
                "success_pct": success[i], "goal_err_median_mm": goal[i],
                "goal_err_p90_mm": (p90 or [3 * g for g in goal])[i],
                "latency_median_ms": latency + 0.01 * i * i,
                "success_by_target_pct": (by_target or {}).get(rel),
            }
        )  # fmt: skip
    return out


def run(algo, seed, success, goal, steps=1000, wall=10.0, latency=0.25, by_target=None):
    return {
        "config": {"algo": algo, "env": ENV, "seed": seed, "env_steps": steps,
                   "train_wall_s": wall},
        "rows": rows(algo, success, goal, latency=latency, by_target=by_target),
        "dir": Path(f"/nowhere/{algo}/seed{seed}"),
    }  # fmt: skip


def test_stat_is_the_mean_sample_std_and_count_of_the_known_values():
    """None (a missing value) is left out; one value has no spread; none gives nan."""
    vals = [40.0, None, 50.0, 75.0]
    m, s, n = compare._stat(vals)
    assert m == pytest.approx(np.mean([40, 50, 75])) and n == 3
    assert s == pytest.approx(np.std([40, 50, 75], ddof=1))
    assert compare._stat([12.5]) == (12.5, 0.0, 1)
    m, s, n = compare._stat([None])
    assert math.isnan(m) and math.isnan(s) and n == 0


def test_value_recovers_the_exact_rate_of_the_episodes():
    """A rate rounded to 0.1 is replaced by k / episodes; any other value is kept."""
    assert compare._value({"success_pct": 58.3, "episodes": 12}, "success_pct") == 100 * 7 / 12
    assert compare._value({"success_pct": 33.3, "episodes": 3}, "success_pct") == 100 / 3
    assert compare._value({"success_pct": 2.9, "episodes": 35}, "success_pct") == 100 / 35
    # 49 of 400 (12.25 %, printed 12.2): half-way rates are still recovered
    assert compare._value({"success_pct": 12.2, "episodes": 400}, "success_pct") == 12.25
    # 58.3 is no rate of 10 episodes (60 is 1.7 away), nor 14.35 of 7 (0.064 away): kept
    assert compare._value({"success_pct": 58.3, "episodes": 10}, "success_pct") == 58.3
    assert compare._value({"success_pct": 14.35, "episodes": 7}, "success_pct") == 14.35
    assert compare._value({"success_pct": None, "episodes": 10}, "success_pct") is None
    # other keys are never rounded to episode counts
    row = {"goal_err_median_mm": 33.3, "episodes": 3}
    assert compare._value(row, "goal_err_median_mm") == 33.3


def test_per_release_groups_the_seeds_of_each_release():
    """Mean, sample std and count over the runs, per release (sorted, as floats)."""
    runs = [
        {"rows": [{"release": "0.4", "g": 1.0}, {"release": 0.2, "g": 4.0}]},
        {"rows": [{"release": 0.4, "g": 2.0}, {"release": 0.2, "g": None}]},
        {"rows": [{"release": 0.4, "g": 6.0}]},
    ]
    got = compare.per_release(runs, "g")
    assert list(got) == [0.2, 0.4]
    assert got[0.2] == (4.0, 0.0, 1)
    m, s, n = got[0.4]
    assert (m, n) == (3.0, 3) and s == pytest.approx(np.std([1, 2, 6], ddof=1))


def test_build_table_counts_each_promp_agent_once_and_every_rl_seed():
    """ProMP rows are one evaluation per agent; an algo's runs are its seeds; all releases."""
    promp = rows("promp", [50, 60, 70], [9, 8, 7]) + rows("hold", [0, 0, 10], [90, 80, 70])
    extra = run("ppo", 5, [1, 2, 3], [1, 1, 1])
    for rel in (0.8, 0.5, 0.3):  # releases of one seed only, listed out of order
        extra["rows"].append(dict(extra["rows"][0], release=rel))
    rl = {"ppo": [run("ppo", 0, [10, 20, 30], [50, 40, 30]), extra]}
    releases, stats = compare.build_table(rl, promp)
    assert releases == [0.2, 0.3, 0.4, 0.5, 0.6, 0.8]
    assert list(stats) == ["promp", "hold", "ppo"]
    assert stats["promp"]["success_pct"][0.4] == (60.0, 0.0, 1)
    assert stats["hold"]["goal_err_median_mm"][0.6] == (70.0, 0.0, 1)
    m, s, n = stats["ppo"]["success_pct"][0.2]
    assert (m, n) == (5.5, 2) and s == pytest.approx(np.std([10, 1], ddof=1))
    assert stats["ppo"]["success_pct"][0.8] == (1.0, 0.0, 1)
    lat = stats["ppo"]["latency_median_ms"][0.4]
    assert lat[0] == pytest.approx(0.26) and lat[2] == 2


def table(text, title):
    """Rows (cells) of the Markdown table under ``## title``."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"## {title}"))
    out = []
    for line in lines[start + 4 :]:
        if not line.startswith("|"):
            break
        out.append([c.strip() for c in line.strip().strip("|").split("|")])
    return {r[0]: r[1:] for r in out}


SUCCESS = {0: [40.0, 50.0, 70.0], 1: [60.0, 60.0, 90.0], 2: [20.0, 70.0, 80.0]}
GOAL = {0: [50.0, 40.0, 30.0], 1: [30.0, 35.0, 20.0], 2: [70.0, 45.0, 10.0]}


def results():
    by_target = {0.4: {"top": 100.0, "bottom": 0.0}}
    rl = {
        "ppo": [
            run("ppo", s, SUCCESS[s], GOAL[s], steps=1000 + s, wall=10.0 * (s + 1),
                latency=0.1 * (s + 1), by_target=by_target if s else None)
            for s in (0, 1, 2)
        ],
        "sac": [run("sac", 7, [90.0, 20.0, 10.0], [20.0, 60.0, 90.0], steps=500, wall=3.0)],
        # told the goal: better than every learnt policy, never "the best RL method"
        "sac_her": [run("sac_her", s, [100.0] * 3, [1.0] * 3) for s in (0, 1)],
    }  # fmt: skip
    promp = rows("promp", [60.0, 55.0, 90.0], [9.0, 8.0, 7.0], by_target=by_target)
    promp += rows("oracle", [100.0] * 3, [1.0] * 3, latency=0.75)
    cost = {"n_demos": 60, "per_task": 20, "demo_env_steps": 12345, "collect_wall_s": 1.5,
            "fit_wall_s": 0.25}  # fmt: skip
    return rl, promp, cost


def test_the_metric_tables_give_the_mean_and_std_over_seeds():
    """Success, median and p90 goal error cells: numpy's mean ± std over the RL seeds."""
    rl, promp, cost = results()
    text = compare.markdown(ENV, rl, promp, cost)
    success = table(text, "Success rate")
    assert success["PPO + history"][:2] == ["3", "30"]
    for i in range(3):
        assert success["PPO + history"][2 + i] == cell([SUCCESS[s][i] for s in (0, 1, 2)])
    assert success["SAC + history"] == ["1", "30", "90.0", "20.0", "10.0"]
    assert success["SAC + HER, told the goal (upper bound)"][:3] == ["2", "30", "100.0 ± 0.0"]
    assert success["ProMP agent"] == ["-", "30", "60.0", "55.0", "90.0"]
    assert success["oracle (told the goal)"][0] == "-"
    goal = table(text, "Goal error at the end, median")
    p90 = table(text, "Goal error at the end, 90th percentile")
    for i in range(3):
        assert goal["PPO + history"][2 + i] == cell([GOAL[s][i] for s in (0, 1, 2)])
        assert p90["PPO + history"][2 + i] == cell([3 * GOAL[s][i] for s in (0, 1, 2)])
    assert list(success) == [
        "ProMP agent", "PPO + history", "SAC + history", "SAC + HER, told the goal (upper bound)",
        "oracle (told the goal)",
    ]  # fmt: skip


def test_success_per_target_at_the_middle_release():
    """Per target at 40 %: mean ± std over the seeds that report it."""
    rl, promp, cost = results()
    text = compare.markdown(ENV, rl, promp, cost)
    per = table(text, "Success per target at 40% release")
    assert per["PPO + history"] == ["100.0 ± 0.0", "0.0 ± 0.0"]  # seeds 1 and 2 report it
    assert per["ProMP agent"] == ["100.0", "0.0"]
    assert per["SAC + history"] == ["-", "-"]
    assert "| method | top | bottom |" in text


def test_the_cost_table_averages_the_seeds():
    """Env steps, training time and per-step latency: mean (± std) over the seeds."""
    rl, promp, cost = results()
    text = compare.markdown(ENV, rl, promp, cost)
    costs = table(text, "Cost")
    ppo = costs["PPO + history"]
    assert ppo[0] == "own interaction, seeds 0, 1, 2"
    assert ppo[1] == f"{round(np.mean([1000, 1001, 1002])):,}"
    assert ppo[2] == cell([10.0, 20.0, 30.0], 0)
    # per seed the median latency over its rows, then the mean ± std over the seeds
    lat = [np.median([0.1 * (s + 1) + 0.01 * i * i for i in range(3)]) for s in (0, 1, 2)]
    assert ppo[3] == cell(lat, 3)
    assert costs["SAC + history"][1:] == ["500", "3", "0.260"]
    promp_cost = costs["ProMP agent"]
    assert promp_cost[0] == "60 demonstrations (20 per target)"
    assert promp_cost[1] == "12,345 (the demonstrations)"
    assert promp_cost[2] == "1.8 (collect + fit)"
    assert promp_cost[3] == f"{np.mean([0.25, 0.26, 0.29]):.3f}"  # one evaluation: its rows


def findings(text):
    return [line for line in text.splitlines() if line.startswith("- ") and "release:" in line]


def test_findings_compare_the_promp_agent_with_the_best_learnt_policy():
    """Per release: the best mean without the goal (never SAC + HER), the verdict, the top run."""
    rl, promp, cost = results()
    lines = findings(compare.markdown(ENV, rl, promp, cost))
    assert len(lines) == 3
    # 20 %: SAC (90) beats PPO (40); ProMP 60: RL ahead; best single run SAC seed 7, 90 %
    assert "ProMP agent 60.0 % vs the best RL method without the goal (SAC + history" in lines[0]
    assert "90.0 %: RL ahead" in lines[0] and "SAC + history seed 7, 90.0 %" in lines[0]
    # 40 %: PPO mean 60.0 vs ProMP 55: RL ahead; the best single PPO run: seed 2, 70 %
    pm = np.mean([50.0, 60.0, 70.0])
    assert "55.0 % vs the best RL method without the goal (PPO + history, mean over " in lines[1]
    assert f"seeds) {pm:.1f} %: RL ahead" in lines[1] and "PPO + history seed 2, 70.0 %" in lines[1]
    # 60 %: PPO mean 80 vs ProMP 90: ProMP ahead
    assert "ProMP agent 90.0 %" in lines[2] and "80.0 %: ProMP ahead" in lines[2]
    rl["ppo"] = [run("ppo", 0, [55.0, 55.0, 90.0], [1.0] * 3)]
    rl["sac"] = [run("sac", 7, [10.0, 10.0, 10.0], [1.0] * 3)]
    tie = findings(compare.markdown(ENV, rl, promp, cost))
    assert [line.split(": ")[2].split(".")[0] for line in tie] == ["ProMP ahead", "tie", "tie"]


def test_order_labels_and_budgets():
    """Each method before its budget checks, which follow by step count (not by text)."""
    names = ["hold", "ppo@100000", "sac", "ppo", "ppo@5000", "custom", "promp"]
    want = ["promp", "ppo", "ppo@5000", "ppo@100000", "sac", "hold", "custom"]
    assert compare._order(names) == want
    assert compare._order(iter(names)) == want  # any iterable of names
    assert compare._budget("sac@200000") == 200000 and compare._budget("sac") == 0
    assert compare.label("sac@200000") == "SAC + history, 200,000 steps"
    assert compare.label("ppo_nohist") == "PPO, no history (lower bound)"
    assert compare.label("custom") == "custom"
    assert compare.colour("ppo@5000") == compare.COLOURS["ppo"]
    assert compare._fmt(float("nan"), 0.0, 0) == "-"
    assert compare._fmt(1.25, 0.5, 2, 2) == "1.25 ± 0.50" and compare._fmt(1.25, 0.5, 1) == "1.2"


def write_run(res, algo, seed, config=None, eval_rows=None, eval_seed=None):
    d = res / "Heights-v0" / algo / f"seed{seed}"
    d.mkdir(parents=True)
    cfg = {"algo": algo.split("@")[0], "env": ENV, "seed": seed, "env_steps": 1,
           "train_wall_s": 1.0} if config is None else config  # fmt: skip
    (d / "config.json").write_text(json.dumps(cfg))
    if eval_rows is not None:
        (d / "eval.json").write_text(json.dumps(eval_rows))
    if eval_seed is not None:
        (d / "eval.config.json").write_text(json.dumps({"seed": eval_seed}))
    return d


def test_load_rl_reads_evaluated_runs_of_known_algos_and_their_budget_checks(tmp_path):
    """Unevaluated seeds and folders of other methods are left out; budgets after the main."""
    res = tmp_path / "rl"
    r = rows("x", [1, 2, 3], [1, 2, 3])
    # made in reverse order: the order read is the sorted one, not the directory's
    write_run(res, "sac@200000", 0, eval_rows=r, eval_seed=100)
    write_run(res, "promp@1", 0, eval_rows=r)  # not an RL folder
    write_run(res, "ppo@5000", 0, eval_rows=r, eval_seed=100)
    write_run(res, "ppo", 2)  # trained, not evaluated
    write_run(res, "ppo", 1, eval_rows=r, eval_seed=100)
    write_run(res, "ppo", 0, eval_rows=r)  # no eval.config.json: its seed is unknown
    lost = res / "Heights-v0" / "ppo" / "seed3"  # an evaluation without its config.json
    lost.mkdir()
    (lost / "eval.json").write_text(json.dumps(r))
    loaded = compare.load_rl(res, ENV, eval_seed=100)
    assert list(loaded) == ["ppo", "ppo@5000", "sac@200000"]
    assert [x["config"]["seed"] for x in loaded["ppo"]] == [0, 1]
    assert loaded["ppo"][1]["rows"] == r and loaded["ppo"][1]["dir"].name == "seed1"
    assert compare.load_rl(res, ENV) == loaded  # without a ProMP seed: nothing to compare


def test_check_run_accepts_agreeing_files_and_names_each_disagreement(tmp_path):
    """A run agrees with its folder's algo (budget suffix removed), the env and the eval seed."""
    res = tmp_path / "rl"
    d = write_run(res, "sac@200000", 0, eval_rows=[], eval_seed=100)
    good = {"algo": "sac", "env": ENV}
    compare._check_run(d, "sac@200000", ENV, good, [{"env": ENV}, {}], 100)
    compare._check_run(d, "sac@200000", ENV, {}, [{}], None)  # nothing said: nothing refused
    with pytest.raises(ValueError, match="is a run of 'ppo', expected 'sac'"):
        compare._check_run(d, "sac@200000", ENV, {"algo": "ppo"}, [{}], 100)
    with pytest.raises(ValueError, match="trained on 'icub_collab_env/FLT-v0'"):
        compare._check_run(d, "sac", ENV, {"env": "icub_collab_env/FLT-v0"}, [{}], 100)
    with pytest.raises(ValueError, match="has rows of"):
        compare._check_run(d, "sac", ENV, good, [{"env": ENV}, {"env": "other"}], 100)
    with pytest.raises(ValueError, match="from seed 100, the ProMP agent's from seed 101"):
        compare._check_run(d, "sac", ENV, good, [{}], 101)


def test_load_promp_and_the_cost_record(tmp_path):
    """ProMP rows and cost as written; the cost record sums the demonstrations' samples."""
    res = tmp_path / "rl"
    assert compare.load_promp(res, ENV)[0] == []
    pr = res / "Heights-v0" / "promp"
    pr.mkdir(parents=True)
    r = rows("promp", [1, 2, 3], [1, 2, 3])
    (pr / "eval.json").write_text(json.dumps(r))
    (pr / "cost.json").write_text(json.dumps({"n_demos": 6}))
    got, cost = compare.load_promp(res, ENV)
    assert got == r and cost["n_demos"] == 6
    assert cost["_eval_config"] == str(pr / "eval.config.json")
    demos, model = tmp_path / "demos", tmp_path / "m.npz"
    demos.mkdir()
    run_json = {"n_demos": 3, "per_task": 1, "seed": 40, "wall_s": 2.5}
    (demos / "run.json").write_text(json.dumps(run_json))
    model.with_suffix(".json").write_text(json.dumps({"wall_s": 0.75}))
    arrays = {f"time_{i}": np.zeros(10 + i) for i in range(3)}
    np.savez(demos / "demos.npz", **arrays, hand_0=np.zeros((99, 3)))
    rec = compare.promp_cost_record(demos, model)
    assert (rec["demos"], rec["model"]) == (str(demos), str(model))
    assert rec["demo_env_steps"] == 10 + 11 + 12
    assert (rec["n_demos"], rec["per_task"], rec["demo_seed"]) == (3, 1, 40)
    assert (rec["collect_wall_s"], rec["fit_wall_s"]) == (2.5, 0.75)


def test_the_command_line_of_the_promp_evaluation_is_quoted(tmp_path):
    """Its argv (eval.config.json) and the demonstrations of the cost record; no rows, no line."""
    rl, promp, cost = results()
    meta = tmp_path / "eval.config.json"
    meta.write_text(json.dumps({"argv": ["scripts/evaluate.py", "--seed", "100"]}))
    cost = {**cost, "demo_seed": 3, "_eval_config": str(meta)}
    text = compare.markdown(ENV, rl, promp, cost)
    assert (
        "ProMP agent and references: `scripts/evaluate.py --seed 100`, on a model fitted on 60 "
        "demonstrations (`collect_demos.py --per-task 20 --seed 3`, then `fit_promps.py`)."
    ) in text
    assert "ProMP agent and references" not in compare.markdown(ENV, rl, [], cost)


def test_every_table_is_well_formed_markdown():
    """A blank line before each heading; as many delimiter cells as header cells."""
    rl, promp, cost = results()
    rl["ppo"][1]["rows"] = [dict(r, episodes=6) for r in rl["ppo"][1]["rows"]]
    rl["ppo"] = [rl["ppo"][0], rl["ppo"][1]]  # seeds of 30, then 6 episodes
    lines = compare.markdown(ENV, rl, promp, cost).splitlines()
    heads = 0
    for i, line in enumerate(lines):
        if line.startswith("## "):
            assert lines[i - 1] == "" and lines[i + 1] == "", line
        if line.startswith("| method |"):
            heads += 1
            cells = line.count("|") - 1
            assert lines[i + 1] == "|" + "---|" * cells, line
            for row in lines[i + 2 :]:
                if not row.startswith("|"):
                    break
                assert row.count("|") - 1 == cells, row
    assert heads == 5  # three metrics, success per target, cost
    success = table("\n".join(lines), "Success rate")
    assert success["PPO + history"][:2] == ["2", "6, 30"]  # every count, in order


@pytest.mark.parametrize(
    "releases, shown", [((0.2, 0.3, 0.5, 0.6), 0.5), ((0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8), 0.4)]
)
def test_success_per_target_is_shown_at_40_percent_or_else_the_middle_release(releases, shown):
    """40 % release when evaluated, otherwise the middle one of the releases."""
    by = {"top": 100.0}
    promp = [
        {"env": ENV, "agent": "promp", "release": r, "episodes": 30, "success_pct": 50.0,
         "goal_err_median_mm": 1.0, "goal_err_p90_mm": 2.0, "latency_median_ms": 0.1,
         "success_by_target_pct": {"top": 100.0 * (r == shown)}}
        for r in releases
    ]  # fmt: skip
    text = compare.markdown(ENV, {}, promp, {})
    assert f"## Success per target at {shown:.0%} release (%)" in text
    per = table(text, f"Success per target at {shown:.0%} release")
    assert per["ProMP agent"] == [f"{by['top']:.1f}"]
    # no cost record: nothing is made up
    costs = table(text, "Cost")
    assert costs["ProMP agent"][:3] == [
        "- demonstrations (- per target)", "- (the demonstrations)", "0.0 (collect + fit)",
    ]  # fmt: skip


def test_findings_need_both_sides_and_skip_methods_told_the_goal():
    """No findings without ProMP rows or RL runs; none against SAC + HER alone."""
    rl, promp, cost = results()
    assert "Findings" not in compare.markdown(ENV, rl, [], cost)
    assert "Findings" not in compare.markdown(ENV, {}, promp, cost)
    plain = [{k: v for k, v in r.items() if k != "success_by_target_pct"} for r in promp]
    assert "Success per target" not in compare.markdown(ENV, {}, plain, cost)
    text = compare.markdown(ENV, {"sac_her": rl["sac_her"]}, promp, cost)
    assert "## Findings (computed)" in text and findings(text) == []
    text = compare.markdown(ENV, rl, promp, cost, figure_dir="figs")
    assert "## Findings (computed)" in text
    for name in ("rl_success", "rl_goal_error", "rl_cost"):
        assert f"](figs/{name}.png)" in text


def test_the_best_learnt_policy_is_chosen_among_those_evaluated_at_the_release():
    """A method without rows at a release is never the best there, even against 0 %."""
    rl, promp, cost = results()
    for r in rl["ppo"]:
        r["rows"].append(dict(r["rows"][0], release=0.8, success_pct=0.0))
    promp.append(dict(promp[0], release=0.8, success_pct=0.0))
    line = findings(compare.markdown(ENV, rl, promp, cost))[-1]
    assert line.startswith("- 80% release: ProMP agent 0.0 % vs the best RL method without")
    assert "(PPO + history, mean over seeds) 0.0 %: tie" in line


def test_a_release_one_side_lacks_is_said_not_compared():
    """A release without a ProMP row printed 'ProMP agent nan % ... RL ahead'."""
    rl, promp, cost = results()
    for r in rl["ppo"]:
        r["rows"].append(dict(r["rows"][0], release=0.8, success_pct=50.0))
    promp.append(dict(promp[0], release=0.9, success_pct=50.0))
    lines = findings(compare.markdown(ENV, rl, promp, cost))
    assert lines[-2:] == [
        "- 80% release: not compared (no ProMP row).",
        "- 90% release: not compared (no RL row).",
    ]
    assert not any("nan" in line for line in lines)
    assert len(lines) == 5 and all("ProMP agent" in line for line in lines[:3])
