"""Bad input, leaks and mislabelled rows of the evaluation entry points (an audit's findings)."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import icub_collab_env  # noqa: F401
from predictor.evaluation import (
    evaluate,
    load_config,
    make_agent,
    parse_number_list,
    recognise_recordings,
)
from predictor.references import HoldAgent
from predictor.serialization import save_model

from .conftest import FLT, HEIGHTS

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts"
sys.path.insert(0, str(SCRIPTS))
import collect_demos  # noqa: E402
import evaluate as evaluate_script  # noqa: E402


def cli(script, *args):
    cmd = [sys.executable, str(SCRIPTS / script), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True)


def test_repeated_or_empty_lists_are_refused(tmp_path):
    """A repeated release fraction was pooled into one row of twice the (same) episodes."""
    with pytest.raises(ValueError, match=r"distinct numbers, got \[0.4\] more than once"):
        parse_number_list("0.4,0.3,0.4", "--release", 0.0, 1.0)
    env = gym.make(HEIGHTS)
    with pytest.raises(ValueError, match="distinct"):
        evaluate(env, {"hold": HoldAgent()}, [0.4, 0.4], 1)
    out = tmp_path / "e.json"
    for args, match in [
        (["--release", "0.4,0.4"], "distinct numbers"),
        (["--env", "heights,icub_collab_env/Heights-v3"], "more than once"),
        (["--env", ","], "--env needs at least one"),
        (["--agent", ","], "--agent needs at least one"),
    ]:
        res = cli("evaluate.py", "--agent", "hold", "--episodes", 1, *args, "--json", out)
        assert res.returncode == 2 and match in res.stderr, res.stderr
    assert not out.exists()


def test_a_model_of_another_task_layout_is_refused(heights_model):
    """A heights model (bottom, middle, top) on FLT (front, left, top) ran and scored 0 %."""
    env = gym.make(FLT)
    for name in ("promp", "promp_true_duration"):
        with pytest.raises(ValueError, match=r"model's tasks \['bottom', 'middle', 'top'\]"):
            make_agent(name, env, model=heights_model)
    make_agent("promp", gym.make(HEIGHTS), model=heights_model)  # the right layout is fine


def test_evaluation_seeds_of_training_demonstrations_are_refused(heights_model, tmp_path):
    """With --per-task 40 (seeds 0-119) the default --seed 100 re-ran training people."""
    model = tmp_path / "m.npz"
    save_model(heights_model, model)
    desc = {"features": ["position"], "data_seed": 0, "n_demos": dict.fromkeys("abc", 40)}
    desc["goal_points"] = dict.fromkeys(heights_model.tasks_, [-0.3, -0.1, 0.2])
    model.with_suffix(".json").write_text(json.dumps(desc))
    out = tmp_path / "e.json"
    args = ["--env", HEIGHTS, "--agent", "promp", "--model", model, "--release", "0.4"]
    res = cli("evaluate.py", *args, "--episodes", 30, "--seed", 100, "--json", out)
    assert res.returncode == 2 and "overlap the seeds 0..119" in res.stderr, res.stderr
    assert "--seed >= 120" in res.stderr and not out.exists()
    evaluate_script.check_seeds(model, 120, 30)  # after the demonstrations: fine
    evaluate_script.check_seeds(model.with_name("no_description.npz"), 0, 30)  # unknown: fine


def test_a_second_collection_into_the_same_folder_leaves_no_stale_record(tmp_path):
    """Records 3-4 of an earlier --per-task 4 run were fitted with a --per-task 2 run's."""
    out = tmp_path / "demos"
    collect_demos.collect(HEIGHTS, 4, 0, out, progress=False)
    summary = collect_demos.collect(HEIGHTS, 2, 500, out, progress=False)
    assert summary["n_demos"] == 6
    for target in ("bottom", "middle", "top"):
        assert sorted(p.name for p in (out / target).iterdir()) == ["record1.txt", "record2.txt"]
    # a folder of recordings this script did not write is refused, and left as it was
    foreign = tmp_path / "recorded"
    (foreign / "top").mkdir(parents=True)
    (foreign / "top" / "record1.txt").write_text("1 2 3\n")
    with pytest.raises(ValueError, match="not an earlier collect_demos.py run"):
        collect_demos.collect(HEIGHTS, 2, 0, foreign, progress=False)
    assert (foreign / "top" / "record1.txt").read_text() == "1 2 3\n"


def test_pipeline_refuses_rl_before_any_work(tmp_path):
    """--agent rl crashed after the collection and the fit (no RL policy is trained there)."""
    out = tmp_path / "p"
    res = cli("run_pipeline.py", "--agent", "rl", "--per-task", 2, "--out", out, "--no-progress")
    assert res.returncode == 2 and "--agent rl is not part of the pipeline" in res.stderr
    assert not out.exists()


def test_transfer_check_fractions_folders_and_its_configuration(tmp_path, heights_model):
    """Observed fraction 1 gave rows of 0 tests (recognition None), 0 a 2-sample stub."""
    for bad in ([1.0], [0.0], [0.4, 0.4]):
        with pytest.raises(ValueError, match=r"distinct and in \(0, 1\)"):
            recognise_recordings(heights_model, {}, bad)
    demos, model = tmp_path / "demos", tmp_path / "model.npz"
    collect_demos.collect(HEIGHTS, 2, 0, demos, progress=False)
    save_model(heights_model, model)
    out = tmp_path / "t.json"
    for args, match in [
        (["--release", "0.4,1"], "each in (0, 1), got [1.0]"),
        (["--recordings", f"{demos},{demos}"], "distinct folders"),
        (["--recordings", tmp_path / "missing"], "missing path"),
    ]:
        res = cli("evaluate.py", "--recordings", demos, "--model", model, *args, "--json", out)
        assert res.returncode == 2 and match in res.stderr, res.stderr
    assert not out.exists()
    res = cli(
        "evaluate.py", "--recordings", demos, "--model", model, "--release", 0.4, "--json", out
    )
    assert res.returncode == 0, res.stderr
    rows = json.loads(out.read_text())
    assert [r["n_tests"] for r in rows] == [6]
    meta = json.loads((tmp_path / "t.config.json").read_text())
    assert meta["mode"] == "recordings" and meta["observed"] == [0.4]
    assert meta["recordings"] == [str(demos)] and meta["model"] == str(model)


def test_transfer_check_refuses_a_single_promp(tmp_path, heights_model):
    """A single ProMP file crashed the --recordings mode with an AttributeError traceback."""
    demos, model = tmp_path / "demos", tmp_path / "promp.npz"
    collect_demos.collect(HEIGHTS, 2, 0, demos, progress=False)
    save_model(heights_model.promps_["top"], model)
    res = cli("evaluate.py", "--recordings", demos, "--model", model, "--release", 0.4)
    assert res.returncode == 2, res.stderr
    assert "needs an IntentionModel" in res.stderr and "got a ProMP" in res.stderr


def test_progress_label_of_an_env_built_without_gym_make():
    """evaluate(progress=True) read env.spec.id, None for an env not made by gym.make."""
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv

    env = gym.wrappers.TimeLimit(ICubCollabEnv(task="heights"), 5)
    assert env.spec is None
    (res,) = evaluate(env, {"hold": HoldAgent()}, [0.5], 1, progress=True)
    assert res.agent == "hold"


def test_a_missing_config_file_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="expected a YAML config file.*could not read"):
        load_config(str(tmp_path / "none.yaml"), HEIGHTS)


def test_plot_recorded_prediction_bad_input_is_an_argument_error(tmp_path, capsys):
    """``--test top:abc`` raised int()'s bare ValueError, after creating the output folder; an
    ``--accuracy`` file without fraction-protocol rows is refused before the first figure."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "plot_recorded_prediction", SCRIPTS / "plot_recorded_prediction.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "figures"
    window_only = tmp_path / "window.json"  # the accuracy figure draws the fraction protocol
    row = {"dataset": "heights", "method": "bayes", "protocol": "window", "observed": 0.5,
           "recognition_pct": 70.0, "rmse_mm": 30.0, "duration_err_pct": 20.0}  # fmt: skip
    window_only.write_text(json.dumps([row]))
    for argv, match in [
        (["--test", "top:abc"], "--test expects TASK:INDEX"),
        (["--accuracy", str(tmp_path / "none.json")], "none.json"),
        (["--accuracy", str(window_only)], "no fraction-protocol rows of the methods"),
        (["--data", str(tmp_path / "none")], "missing path"),
    ]:
        with pytest.raises(SystemExit) as exc:
            mod.main([*argv, "--out", str(out)])
        assert exc.value.code == 2 and match in capsys.readouterr().err
    assert not out.exists()
