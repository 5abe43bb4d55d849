"""scripts/evaluate.py: its argument parsers, the seed-overlap guard and what it builds.

The guard is checked against its definition (a test episode seed is refused exactly when it
is the seed of a demonstration of the model) over every small seed range; the agents and the
loop are replaced by stand-ins so that no env is stepped (a mutation audit of the script).
"""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from predictor.references import REFERENCE_AGENTS

from .conftest import HEIGHTS

_SPEC = importlib.util.spec_from_file_location(
    "evaluate_guards", Path(__file__).resolve().parents[2] / "scripts" / "evaluate.py"
)
evaluate_script = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(evaluate_script)


def described(tmp_path, name="m.npz", **desc):
    """A model path whose ``.json`` description holds ``desc`` (the file itself is not read)."""
    model = tmp_path / name
    model.with_suffix(".json").write_text(json.dumps(desc))
    return model


def test_demo_seeds_cover_every_demonstration_of_the_description(tmp_path):
    """collect_demos runs demonstration i with seed + i: seed .. seed + total - 1."""
    model = described(tmp_path, data_seed=5, n_demos={"a": 3, "b": 4, "c": 0})
    assert evaluate_script.demo_seeds(model) == range(5, 12)
    assert evaluate_script.demo_seeds(described(tmp_path, "z.npz", data_seed=0,
                                                n_demos={"a": 2})) == range(0, 2)  # fmt: skip
    # unknown: no description, no seed (recordings), or no per-task counts
    assert evaluate_script.demo_seeds(tmp_path / "none.npz") is None
    assert evaluate_script.demo_seeds(described(tmp_path, "r.npz", n_demos={"a": 2})) is None
    assert evaluate_script.demo_seeds(described(tmp_path, "n.npz", data_seed=3, n_demos=6)) is None


def test_check_seeds_refuses_exactly_the_overlapping_seed_ranges(tmp_path):
    """Every seed range of up to 14 episodes from 0..14 against demonstrations 5..11."""
    model = described(tmp_path, data_seed=5, n_demos={"a": 3, "b": 4})
    train = set(range(5, 12))
    for seed in range(15):
        for episodes in range(1, 15):
            overlap = bool(train & set(range(seed, seed + episodes)))
            if overlap:
                with pytest.raises(ValueError) as exc:
                    evaluate_script.check_seeds(model, seed, episodes)
                msg = str(exc.value)
                assert f"evaluation seeds {seed}..{seed + episodes - 1}" in msg
                assert "overlap the seeds 5..11" in msg and "choose --seed >= 12" in msg
            else:
                evaluate_script.check_seeds(model, seed, episodes)
    evaluate_script.check_seeds(tmp_path / "none.npz", 5, 10)  # nothing known: no refusal


def test_promp_config_takes_the_features_and_goal_points_of_the_model(tmp_path):
    """The description's features replace the YAML's; end_point demos needs goal points."""
    goals = {"top": [0.1, 0.2, 0.3]}
    model = described(tmp_path, features=["position", "wrench"], goal_points=goals)
    cfg = {"features": ["position"], "agent": {"end_point": "demos"}}
    out = evaluate_script.promp_config(cfg, model)
    assert out is cfg and cfg["features"] == ["position", "wrench"]
    assert cfg["agent"]["goal_points"] == goals
    cfg = {"features": ["position"], "agent": {"end_point": "predicted"}}
    evaluate_script.promp_config(cfg, described(tmp_path, "e.npz", features=[]))
    assert cfg == {"features": ["position"], "agent": {"end_point": "predicted"}}
    with pytest.raises(ValueError, match="end_point 'demos' needs goal_points"):
        evaluate_script.promp_config(
            {"features": [], "agent": {"end_point": "demos"}}, described(tmp_path, "g.npz")
        )


def test_parse_agents_expands_all_and_keeps_each_name_once():
    """all = promp, the references and promp_true_duration; first occurrence kept."""
    every = ["promp", *REFERENCE_AGENTS, "promp_true_duration"]
    assert evaluate_script.parse_agents("all") == every
    assert evaluate_script.parse_agents(" hold , all,hold") == [
        "hold", *[a for a in every if a != "hold"],
    ]  # fmt: skip
    assert evaluate_script.parse_agents("rl") == ["rl"]
    with pytest.raises(ValueError, match="unknown agent 'psychic'"):
        evaluate_script.parse_agents("hold,psychic")
    with pytest.raises(ValueError, match="at least one name"):
        evaluate_script.parse_agents(" , ")


def test_parse_envs_and_releases():
    """Short names resolve to the latest ids, each env once; releases in [0, 1], distinct."""
    assert evaluate_script.parse_envs("heights, FLT") == [
        "icub_collab_env/Heights-v3", "icub_collab_env/FLT-v3",
    ]  # fmt: skip
    assert evaluate_script.parse_envs(HEIGHTS) == [HEIGHTS]
    with pytest.raises(ValueError, match="more than once"):
        evaluate_script.parse_envs("flt,icub_collab_env/FLT-v3")
    with pytest.raises(ValueError) as exc:  # every repeated env, sorted
        evaluate_script.parse_envs("sorting,heights,flt,Heights,FLT,Sorting")
    assert (
        "['icub_collab_env/FLT-v3', 'icub_collab_env/Heights-v3', 'icub_collab_env/Sorting-v3']"
        in str(exc.value)
    )
    with pytest.raises(ValueError, match="at least one"):
        evaluate_script.parse_envs(",")
    assert evaluate_script.parse_releases("0, 0.5,1") == [0.0, 0.5, 1.0]
    for bad in ("1.5", "0.3,0.3", "-0.1"):
        with pytest.raises(ValueError):
            evaluate_script.parse_releases(bad)


class Env:
    closed = 0

    def close(self):
        Env.closed += 1


@pytest.fixture()
def stand_ins(monkeypatch):
    """No env, model or agent is built: the script's calls are recorded instead."""
    calls = SimpleNamespace(agents=[], envs=[], models=[])

    def make_agent(name, env, model=None, agent_kwargs=None, rl_path=None, rl_algo=None):
        calls.agents.append((name, model, dict(agent_kwargs), rl_path, rl_algo))
        return name

    def make_env(env_id, **kwargs):
        calls.envs.append((env_id, kwargs))
        return Env()

    def load_model(path):
        calls.models.append(str(path))
        return "MODEL"

    monkeypatch.setattr(evaluate_script, "make_agent", make_agent)
    monkeypatch.setattr(evaluate_script, "make_env", make_env)
    monkeypatch.setattr("predictor.serialization.load_model", load_model)
    Env.closed = 0
    return calls


def test_build_checks_the_seeds_before_making_the_env(tmp_path, stand_ins):
    """Overlapping seeds are refused before any env exists; no seed, no check."""
    model = described(tmp_path, data_seed=0, n_demos={"a": 40}, goal_points={"a": [0, 0, 0]})
    with pytest.raises(ValueError, match="overlap the seeds 0..39"):
        evaluate_script.build(HEIGHTS, ["promp"], str(model), None, seed=39, episodes=1)
    assert stand_ins.envs == []
    evaluate_script.build(HEIGHTS, ["promp"], str(model), None, seed=40, episodes=5)
    evaluate_script.build(HEIGHTS, ["promp_true_duration"], str(model), None)
    assert [e for e, _ in stand_ins.envs] == [HEIGHTS, HEIGHTS]
    with pytest.raises(ValueError, match="seeds 0..39"):
        evaluate_script.build(
            HEIGHTS, ["promp_true_duration"], str(model), None, seed=0, episodes=1
        )
    with pytest.raises(ValueError, match="needs --model"):
        evaluate_script.build(HEIGHTS, ["hold", "promp"], None, None)


def test_build_gives_each_agent_its_own_options(tmp_path, stand_ins):
    """ProMP agents: the agent section and the model's features and goal points; references:
    their own section; the true-duration ceiling: both."""
    goals = {"top": [0.1, 0.2, 0.3]}
    model = described(tmp_path, data_seed=0, n_demos={"top": 2}, features=["position"],
                      goal_points=goals)  # fmt: skip
    import yaml

    sections = yaml.safe_load(Path(evaluate_script.DEFAULT_CONFIG).read_text())
    section = dict(sections[HEIGHTS])
    section["references"] = {**section["references"], "promp_true_duration": {"gain": 3.0}}
    config = tmp_path / "config.yaml"
    config.write_text(yaml.safe_dump({HEIGHTS: section}))
    env, built = evaluate_script.build(
        HEIGHTS, ["promp", "hold", "oracle", "promp_true_duration"], str(model), str(config),
        seed=2, episodes=3,
    )  # fmt: skip
    assert list(built) == ["promp", "hold", "oracle", "promp_true_duration"]
    cfg = evaluate_script.load_config(str(config), HEIGHTS)
    by = {name: (m, kw) for name, m, kw, _, _ in stand_ins.agents}
    m, kw = by["promp"]
    assert m == "MODEL" and stand_ins.models == [str(model)]
    assert kw == {**cfg["agent"], "goal_points": goals, "features": ["position"]}
    assert by["hold"][1] == cfg["references"].get("hold", {})
    assert by["oracle"][1] == cfg["references"]["oracle"]
    ceiling = {**cfg["agent"], "goal_points": goals, "features": ["position"]}
    ceiling.update(gain=3.0)  # its own section's options on top of the agent's
    assert by["promp_true_duration"][1] == ceiling
    assert Env.closed == 0  # handed over open


def test_build_closes_the_env_when_an_agent_cannot_be_made(tmp_path, stand_ins, monkeypatch):
    """An agent error after the env was made does not leak the env."""

    def refuse(*args, **kwargs):
        raise ValueError("no such agent here")

    monkeypatch.setattr(evaluate_script, "make_agent", refuse)
    with pytest.raises(ValueError, match="no such agent here"):
        evaluate_script.build(HEIGHTS, ["hold"], None, None)
    assert Env.closed == 1


def test_run_evaluates_the_built_agents_and_closes_the_env(monkeypatch):
    """run hands the episodes, releases and seed to the loop, summarises, closes the env."""
    seen = []

    def loop(env, named, releases, episodes, seed=0, progress=True):
        seen.append((env, named, releases, episodes, seed, progress))
        return ["episode results"]

    monkeypatch.setattr(evaluate_script, "evaluate", loop)
    monkeypatch.setattr(evaluate_script, "summarise", lambda res: [{"rows of": res}])
    env = Env()
    Env.closed = 0
    rows, res = evaluate_script.run(
        HEIGHTS, ["hold"], None, 7, [0.3, 0.5], 123, progress=False, built=(env, {"hold": 1})
    )
    assert seen == [(env, {"hold": 1}, [0.3, 0.5], 7, 123, False)]
    assert rows == [{"rows of": ["episode results"]}] and res == ["episode results"]
    assert Env.closed == 1

    def broken(*args, **kwargs):
        raise RuntimeError("episode failed")

    monkeypatch.setattr(evaluate_script, "evaluate", broken)
    with pytest.raises(RuntimeError):
        evaluate_script.run(HEIGHTS, ["hold"], None, 1, [0.3], 0, built=(env, {}))
    assert Env.closed == 2


def test_an_rl_run_is_evaluated_on_the_env_it_was_trained_on(tmp_path, stand_ins):
    """--agent rl: the env gets the run's env_kwargs (config.json); other agents none."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_text(json.dumps({"hyperparams": {"env_kwargs": {"k": 7}}}))
    evaluate_script.build(HEIGHTS, ["rl"], str(run), None, algo="PPO")
    evaluate_script.build(HEIGHTS, ["hold"], str(run), None)
    evaluate_script.build(HEIGHTS, ["rl"], None, None)
    assert stand_ins.envs == [(HEIGHTS, {"k": 7}), (HEIGHTS, {}), (HEIGHTS, {})]
    name, _, _, path, algo = stand_ins.agents[0]
    assert (name, path, algo) == ("rl", str(run), "PPO")


def small_model(tmp_path, tasks=("bottom", "top")):
    """A two-task model saved with a description naming its features."""
    import numpy as np

    from predictor.recognition import IntentionModel
    from predictor.serialization import save_model

    t = np.linspace(0.0, 1.0, 30)
    s = (t**2)[:, None]
    demos = {k: [s * [0.1, 0.0, 0.1 * j + g] for g in (0.1, 0.12)] for j, k in enumerate(tasks)}
    model = IntentionModel(n_basis=4, noise=1e-4).fit(demos, {k: [t, t] for k in tasks})
    path = tmp_path / "m.npz"
    save_model(model, path)
    path.with_suffix(".json").write_text(json.dumps({"features": ["position", "wrench"]}))
    return path


def recordings(folder, tasks):
    import numpy as np

    from icub_collab_env.records import write_record

    for k in tasks:
        (folder / k).mkdir(parents=True)
        t = np.arange(20) * 0.01
        write_record(folder / k / "record1.txt", t, np.zeros((20, 3)), np.zeros((20, 6)))
    return folder


def test_the_transfer_check_scores_the_models_own_features_on_its_own_tasks(
    tmp_path, monkeypatch, capsys
):
    """Rows per folder with the model's features; recordings of an unknown task refused."""
    import argparse

    seen = []

    def score(model, data, fractions, features):
        seen.append((sorted(data), list(fractions), list(features)))
        return [{"observed": f, "n_tests": 2, "recognition_pct": 50.0, "endpoint_median_mm": 1.0}
                for f in fractions]  # fmt: skip

    monkeypatch.setattr("predictor.evaluation.recognise_recordings", score)
    model = small_model(tmp_path)
    a, b = recordings(tmp_path / "a", ["top"]), recordings(tmp_path / "b", ["bottom", "top"])
    out = tmp_path / "t.json"
    args = argparse.Namespace(model=str(model), recordings=f"{a},{b}", release="0.3,0.6", json=out)
    rows = evaluate_script.transfer(args, argparse.ArgumentParser(), ["--x"])
    assert seen == [(["top"], [0.3, 0.6], ["position", "wrench"]),
                    (["bottom", "top"], [0.3, 0.6], ["position", "wrench"])]  # fmt: skip
    assert [(r["dataset"], r["model"], r["observed"]) for r in rows] == [
        (str(a), str(model), 0.3), (str(a), str(model), 0.6),
        (str(b), str(model), 0.3), (str(b), str(model), 0.6),
    ]  # fmt: skip
    assert json.loads(out.read_text()) == rows
    meta = json.loads((tmp_path / "t.config.json").read_text())
    assert meta["features"] == ["position", "wrench"] and meta["observed"] == [0.3, 0.6]
    assert (meta["script"], meta["mode"], meta["model"]) == (
        "evaluate.py",
        "recordings",
        str(model),
    )
    assert meta["recordings"] == [str(a), str(b)] and meta["argv"] == ["evaluate.py", "--x"]
    capsys.readouterr()
    c = recordings(tmp_path / "c", ["top", "shelf"])
    args.recordings = str(c)
    with pytest.raises(SystemExit):
        evaluate_script.transfer(args, argparse.ArgumentParser(), [])
    assert "tasks ['shelf'] are not among the model's tasks" in capsys.readouterr().err
