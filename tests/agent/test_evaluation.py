"""Evaluation loop, reference agents, scripts and the main job (issue 5)."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from predictor.evaluation import (
    ROW_KEYS,
    evaluate,
    make_agent,
    markdown_table,
    run_episode,
    summarise,
)
from predictor.io import load_record
from predictor.references import HoldAgent, NearestAgent, OracleAgent, min_jerk_path

from .conftest import FLT, HEIGHTS

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts"


class ZeroPolicy:
    """Anything with an SB3-style predict is an agent."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(3, np.float32), state


def test_loop_runs_any_object_with_predict():
    env = gym.make(FLT)
    res = run_episode(env, ZeroPolicy(), 0, {"target": 0, "release_fraction": 0.3}, "zero", 0.3)
    assert res.steps == env.spec.max_episode_steps
    assert res.chosen is None and res.recognised is None and not res.stalled
    assert len(res.latency_ms) == res.steps
    with pytest.raises(TypeError, match="predict"):
        run_episode(env, object(), 0)


def test_loop_runs_an_sb3_model():
    sb3 = pytest.importorskip("stable_baselines3")
    env = gym.make(FLT)
    model = sb3.PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0, device="cpu")
    res = run_episode(env, model, 1, {"target": 2, "release_fraction": 0.5}, "rl", 0.5)
    assert res.steps == env.spec.max_episode_steps and np.isfinite(res.goal_error_m)


def test_oracle_reaches_every_target_and_is_the_only_info_reader():
    env = gym.make(HEIGHTS)
    agents = {
        "oracle": make_agent("oracle", env),
        "hold": make_agent("hold", env),
        "extrapolate": make_agent("extrapolate", env),
        "nearest": make_agent("nearest", env),
    }
    assert [n for n, a in agents.items() if getattr(a, "uses_info", False)] == ["oracle"]
    results = evaluate(env, agents, [0.3], 3, seed=50)
    rows = {r["agent"]: r for r in summarise(results)}
    assert rows["oracle"]["success_pct"] == 100.0
    assert rows["oracle"]["goal_err_median_mm"] < 5
    assert rows["hold"]["success_pct"] == 0.0 and rows["hold"]["recognition_pct"] is None
    assert rows["nearest"]["recognition_pct"] is not None


def test_reference_agents_basic_behaviour():
    t, p, v = min_jerk_path(np.zeros(3), np.array([0.1, 0, 0]), 1.0, 0.5, n=51)
    assert t[0] == 1.0 and t[-1] == pytest.approx(1.5)
    np.testing.assert_allclose(p[-1], [0.1, 0, 0])
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-12)
    assert np.trapezoid(v[:, 0], t) == pytest.approx(0.1, rel=1e-3)
    obs = np.zeros(31)
    obs[26] = 0.0  # released
    assert not np.any(HoldAgent().act(obs))
    with pytest.raises(RuntimeError, match="observe_info"):
        OracleAgent().act(obs)
    with pytest.raises(ValueError, match="target"):
        NearestAgent({})


@pytest.mark.parametrize("name", ["hold", "extrapolate", "nearest"])
def test_reference_agents_predict_like_sb3(name):
    """A batch of one comes back as a batch of one, ``episode_start`` resets the agent, and a
    batch of two is refused with the agent's class named, as for the ProMP agent."""
    env = gym.make(HEIGHTS)
    agent = make_agent(name, env)
    obs, _ = env.reset(seed=0, options={"target": 0, "release_fraction": 0.3})
    single, state = agent.predict(obs, state="s")
    batch, _ = agent.predict(obs[None], episode_start=np.array([True]))
    assert state == "s" and single.shape == (3,) and batch.shape == (1, 3)
    assert single.dtype == batch.dtype == np.float32
    np.testing.assert_array_equal(batch[0], single)
    agent.phase, agent.release_time_ = "released", 1.0  # as after a release
    agent.predict(obs[None], episode_start=np.array([True]))
    assert agent.phase == "guided" and agent.release_time_ is None
    with pytest.raises(ValueError, match=f"{type(agent).__name__}.*batch of one.*got a batch of 2"):
        agent.predict(np.stack([obs, obs]))


def test_nearest_refuses_a_non_finite_motion():
    """NaN palm position or velocity made every alignment NaN: a KeyError(None) came out."""
    env = gym.make(HEIGHTS)
    agent = make_agent("nearest", env)
    obs, _ = env.reset(seed=0, options={"target": 0, "release_fraction": 0.3})
    agent.reset()
    agent.act(obs)  # remembers the start
    bad = np.array(obs, dtype=np.float64)
    bad[agent.layout.palm_vel] = np.nan
    with pytest.raises(ValueError, match="nearest needs a finite palm position and velocity"):
        agent.plan(bad, 1.0)


def test_make_agent_bad_names(heights_model):
    env = gym.make(HEIGHTS)
    with pytest.raises(ValueError, match="unknown agent"):
        make_agent("psychic", env)
    with pytest.raises(ValueError, match="model"):
        make_agent("promp", env)
    with pytest.raises(ValueError, match="rl"):
        make_agent("rl", env)
    with pytest.raises(ValueError, match="release"):
        evaluate(env, {"hold": HoldAgent()}, [1.5], 1)


def check_rows(rows, agents, releases, episodes):
    assert {(r["agent"], r["release"]) for r in rows} == {(a, x) for a in agents for x in releases}
    for r in rows:
        assert list(r)[: len(ROW_KEYS)] == list(ROW_KEYS)
        assert isinstance(r["env"], str) and r["env"].startswith("icub_collab_env/")
        assert r["episodes"] == episodes
        for key in ("success_pct", "stall_pct"):
            assert 0.0 <= r[key] <= 100.0
        assert r["goal_err_median_mm"] <= r["goal_err_p90_mm"]
        assert r["recognition_pct"] is None or 0.0 <= r["recognition_pct"] <= 100.0
        assert r["latency_median_ms"] >= 0.0
    json.dumps(rows)  # JSON-able


def test_evaluate_script_json_schema(tmp_path):
    demos, model = tmp_path / "demos", tmp_path / "model.npz"
    cmd = [sys.executable, str(SCRIPTS / "collect_demos.py"), "--env", "heights"]
    cmd += ["--per-task", "3", "--seed", "1", "--out", str(demos), "--no-progress"]
    subprocess.run(cmd, check=True, capture_output=True)
    # default --wrench sensor: record columns 5-10 hold the wrist sensor's wrench
    arrays = np.load(demos / "demos.npz")
    np.testing.assert_allclose(
        load_record(demos / "bottom" / "record1.txt").wrench, arrays["wrench_0"], atol=1e-5
    )
    assert json.loads((demos / "run.json").read_text())["wrench"] == "sensor"
    cmd = [sys.executable, str(SCRIPTS / "fit_promps.py"), str(demos), "--out", str(model)]
    subprocess.run(cmd + ["--env", "heights"], check=True, capture_output=True)  # a short name
    desc = json.loads(model.with_suffix(".json").read_text())
    assert desc["env"] == "icub_collab_env/Heights-v3"
    assert desc["tasks"] == ["bottom", "middle", "top"] and desc["data_seed"] == 1
    assert set(desc["goal_points"]) == {"bottom", "middle", "top"}
    out = tmp_path / "eval.json"
    cmd = [sys.executable, str(SCRIPTS / "evaluate.py"), "--env", "heights", "--agent"]
    cmd += ["promp,hold,oracle", "--model", str(model), "--episodes", "2", "--release", "0.4"]
    cmd += ["--seed", "20", "--json", str(out), "--no-progress"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    rows = json.loads(out.read_text())
    check_rows(rows, ["promp", "hold", "oracle"], [0.4], 2)
    meta = json.loads((tmp_path / "eval.config.json").read_text())
    assert meta["seed"] == 20 and meta["episodes"] == 2
    assert "icub_collab_env/Heights-v3" in meta["config"]  # short names: the latest version
    eps = json.loads((tmp_path / "eval.episodes.json").read_text())
    assert len(eps) == 6 and {"seed", "target", "success", "goal_error_m"} <= set(eps[0])
    assert "| promp |" in markdown_table(rows)


def test_bad_cli_arguments():
    cmd = [sys.executable, str(SCRIPTS / "evaluate.py"), "--agent", "psychic"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 2 and "unknown agent" in res.stderr
    cmd = [sys.executable, str(SCRIPTS / "evaluate.py"), "--release", "0.3,1.7"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 2 and "[0, 1]" in res.stderr


def test_bad_cli_arguments_stop_before_any_work(tmp_path):
    missing = str(tmp_path / "missing.npz")
    for script, args, match in [
        ("evaluate.py", ["--agent", "promp", "--model", missing], "--model expects an existing"),
        ("evaluate.py", ["--recordings", str(tmp_path), "--model", missing], "--model expects"),
        ("run_pipeline.py", ["--per-task", "1", "--out", str(tmp_path / "out")], "per_task"),
    ]:
        res = subprocess.run(
            [sys.executable, str(SCRIPTS / script), *args], capture_output=True, text=True
        )
        assert res.returncode == 2 and match in res.stderr, res.stderr
    assert not (tmp_path / "out").exists()  # the pipeline wrote nothing


def test_parse_number_list():
    from predictor.evaluation import parse_number_list

    assert parse_number_list("0.2, 0.3,", "--release", 0.0, 1.0) == [0.2, 0.3]
    assert parse_number_list("0,1", "--release", 0.0, 1.0) == [0.0, 1.0]
    for bad, match in [
        ("0.3,abc", "--release must be comma-separated numbers, got '0.3,abc'"),
        ("", r"--release needs numbers in \[0, 1\], got ''"),
        ("nan", r"needs numbers in \[0, 1\]"),
        ("1.01", r"needs numbers in \[0, 1\]"),
    ]:
        with pytest.raises(ValueError, match=match):
            parse_number_list(bad, "--release", 0.0, 1.0)
    with pytest.raises(ValueError, match=r"--window-s needs numbers in \(0, inf\), got '0'"):
        parse_number_list("0", "--window-s", 0.0, np.inf, open_low=True)
    assert parse_number_list("0.5,3", "--window-s", 0.0, np.inf, open_low=True) == [0.5, 3.0]
    assert parse_number_list("", "--window-s", 0.0, np.inf, allow_empty=True) == []


def run_pipeline(tmp_path, *extra):
    cmd = [sys.executable, str(SCRIPTS / "run_pipeline.py"), "--out", str(tmp_path / "p")]
    cmd += ["--no-progress", *extra]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return tmp_path / "p", res.stdout


def test_pipeline_tiny(tmp_path):
    out, stdout = run_pipeline(
        tmp_path, "--env", "FLT", "--per-task", "3", "--episodes", "3", "--release", "0.4"
    )
    for name in (
        "model.npz", "model.json", "results.json", "results.md", "pipeline.json",
        "success_goal_error_vs_release.png", "example_episode.png", "demos/run.json",
    ):  # fmt: skip
        assert (out / name).is_file(), name
    assert len(list((out / "demos" / "front").glob("record*.txt"))) == 3
    rows = json.loads((out / "results.json").read_text())
    agents = ["promp", "oracle", "hold", "extrapolate", "nearest", "promp_true_duration"]
    check_rows(rows, agents, [0.4], 3)
    meta = json.loads((out / "pipeline.json").read_text())
    assert meta["seed"] == 0 and meta["eval_seed"] == 10_000
    assert str(out.resolve()) in stdout
    # the resolved configuration is saved with the results (the YAML may change later)
    assert meta["config"]["agent"] and meta["config"]["model"]
    assert meta["config_file"].endswith("promp.yaml")


@pytest.mark.slow
def test_pipeline_default_size(tmp_path):
    out, _ = run_pipeline(tmp_path)
    meta = json.loads((out / "pipeline.json").read_text())
    assert meta["timings_s"]["total_s"] < 600
    rows = json.loads((out / "results.json").read_text())
    by = {(r["agent"], r["release"]): r for r in rows}
    assert by[("oracle", 0.4)]["success_pct"] == 100.0
    assert by[("promp", 0.6)]["success_pct"] >= 90.0


@pytest.mark.seed_data
def test_transfer_check_on_recordings(seed_data, flt_model):
    """Env-learned ProMPs score the recorded FLT demonstrations (issue 5's transfer check)."""
    from predictor.evaluation import recognise_recordings
    from predictor.io import load_dataset

    data = load_dataset(seed_data / "FLT")
    data = {k: v[:5] for k, v in data.items()}
    rows = recognise_recordings(flt_model, data, [0.4])
    assert rows[0]["n_tests"] == 15
    assert set(rows[0]["recognition_by_task_pct"]) == {"front", "left", "top"}
    # the figures are the model's own recognitions scored against the recorded task: a range
    # check (0-100 %) would pass a scoring that compared with the wrong task
    hits = {k: [] for k in data}
    for task, recs in data.items():
        for rec in recs:
            n = int(round(0.4 * len(rec.time)))
            hits[task].append(flt_model.recognise(rec.time[:n], rec.position[:n]).map_task == task)
    expected = 100.0 * np.mean([h for v in hits.values() for h in v])
    assert rows[0]["recognition_pct"] == pytest.approx(expected)
    for task, h in hits.items():
        assert rows[0]["recognition_by_task_pct"][task] == pytest.approx(100.0 * np.mean(h))
    with pytest.raises(ValueError, match="tasks"):
        recognise_recordings(flt_model, {"elsewhere": data["front"]}, [0.4])


def test_promp_yaml_sections_are_consistent():
    """Every env section builds an IntentionModel; list-valued noise matches the features."""
    import inspect

    import yaml

    from predictor.agent import ProMPAgent
    from predictor.evaluation import load_config
    from predictor.recognition import IntentionModel

    path = SCRIPTS / "configs" / "promp.yaml"
    widths = {"position": 3, "wrench": 6, "quat": 4}
    agent_params = set(inspect.signature(ProMPAgent).parameters)
    for env_id in (k for k in yaml.safe_load(path.read_text()) if "/" in k):
        cfg = load_config(str(path), env_id)
        IntentionModel(**cfg["model"])
        noise = cfg["model"].get("noise")
        if isinstance(noise, list):
            assert len(noise) == sum(widths[f] for f in cfg["features"]), env_id
        assert set(cfg["agent"]) <= agent_params, env_id
