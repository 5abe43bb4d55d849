"""scripts/run_pipeline.py: demonstration and evaluation seeds never meet, and are recorded.

The collection, the fit and the evaluation are replaced by stand-ins that record their
arguments, so the seeds the pipeline hands out are checked without running an episode.
"""

import importlib.util
import json
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))  # run_pipeline imports collect_demos, evaluate, fit_promps
_SPEC = importlib.util.spec_from_file_location("run_pipeline_seeds", SCRIPTS / "run_pipeline.py")
run_pipeline = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(run_pipeline)


class Stop(Exception):
    """Raised by the stand-in collection: the argument checks have passed."""


@pytest.fixture()
def stand_ins(monkeypatch):
    calls = {}

    def collect(env_id, per_task, seed, out, progress=True):
        calls["collect"] = (env_id, per_task, seed)
        if calls.get("stop"):
            raise Stop

    def fit(data, out, env_id, config):
        calls["fit"] = (Path(data), Path(out), env_id)

    def run(env_id, agents, model, episodes, releases, seed, config, progress=True):
        calls["run"] = (env_id, agents, model, episodes, releases, seed)
        rows = [{"env": env_id, "agent": a, "release": r, "episodes": episodes,
                 "success_pct": 50.0, "goal_err_median_mm": 1.0, "goal_err_p90_mm": 2.0,
                 "recognition_pct": None, "stall_pct": 0.0, "latency_median_ms": 0.1}
                for a in agents for r in releases]  # fmt: skip
        return rows, []

    monkeypatch.setattr(run_pipeline.collect_demos, "collect", collect)
    monkeypatch.setattr(run_pipeline.fit_promps, "fit", fit)
    monkeypatch.setattr(run_pipeline.evaluate_script, "run", run)
    monkeypatch.setattr(run_pipeline, "markdown_table", lambda rows: f"{len(rows)} rows")
    return calls


def test_demonstration_seeds_must_stay_below_the_evaluation_seeds(tmp_path, stand_ins, capsys):
    """2 targets x 5000 demonstrations use seeds 0..9999: accepted; 5001 per target: refused."""
    stand_ins["stop"] = True
    args = ["--env", "sorting", "--out", str(tmp_path / "p"), "--no-progress", "--no-figures"]
    with pytest.raises(Stop):
        run_pipeline.main([*args, "--per-task", "5000"])
    assert stand_ins["collect"][1:] == (5000, 0)
    stand_ins.clear()
    with pytest.raises(SystemExit) as exc:
        run_pipeline.main([*args, "--per-task", "5001"])
    assert exc.value.code == 2 and "collect" not in stand_ins
    err = capsys.readouterr().err
    assert "--per-task 5001 x 2 targets" in err and "at most 5000" in err


def test_the_evaluation_starts_10000_seeds_after_the_demonstrations(tmp_path, stand_ins):
    """Seeds seed.. for the demonstrations, seed + 10000.. for the episodes, as recorded."""
    out = tmp_path / "p"
    meta = run_pipeline.main(
        ["--env", "heights", "--per-task", "3", "--episodes", "4", "--release", "0.3,0.5",
         "--agent", "hold,oracle", "--seed", "7", "--out", str(out), "--no-progress",
         "--no-figures"]
    )  # fmt: skip
    env = "icub_collab_env/Heights-v3"
    assert stand_ins["collect"] == (env, 3, 7)
    assert stand_ins["fit"] == (out / "demos", out / "model.npz", env)
    assert stand_ins["run"] == (env, ["hold", "oracle"], str(out / "model.npz"), 4,
                                [0.3, 0.5], 10_007)  # fmt: skip
    assert meta["eval_seed"] == 10_007 and meta["seed"] == 7 and meta["env"] == env
    assert (meta["per_task"], meta["episodes"], meta["releases"]) == (3, 4, [0.3, 0.5])
    assert json.loads((out / "pipeline.json").read_text()) == meta
    assert len(json.loads((out / "results.json").read_text())) == 4
    text = (out / "results.md").read_text()
    assert "3 demonstrations per target, 4 episodes" in text and "seeds 10007..10010" in text
    assert text.endswith("4 rows")


def test_each_step_is_timed_from_its_own_start(tmp_path, stand_ins, monkeypatch):
    """On a clock advancing 1 s per reading, every step lasts 1 s, the whole run 7 s."""
    from types import SimpleNamespace

    clock = SimpleNamespace(now=0.0)

    def tick():
        clock.now += 1.0
        return clock.now

    monkeypatch.setattr(run_pipeline, "time", SimpleNamespace(perf_counter=tick))
    meta = run_pipeline.main(
        ["--env", "heights", "--per-task", "2", "--episodes", "1", "--agent", "hold",
         "--out", str(tmp_path / "p"), "--no-progress", "--no-figures"]
    )  # fmt: skip
    assert meta["timings_s"] == {"collect_s": 1.0, "fit_s": 1.0, "evaluate_s": 1.0, "total_s": 7.0}


def test_example_episode_without_a_release_is_refused_and_closes_its_env(tmp_path, monkeypatch):
    """An agent that saw no release has nothing to plot: a clear error, no file, env closed."""
    from types import SimpleNamespace

    made = []

    class Env:
        closed = False

        def close(self):
            self.closed = True

    def make_env(env_id):
        made.append(Env())
        return made[-1]

    monkeypatch.setattr(run_pipeline, "make_env", make_env)
    monkeypatch.setattr(run_pipeline, "run_episode", lambda *a, **k: SimpleNamespace(path=[]))
    agent = SimpleNamespace(release_time_=None)
    path = tmp_path / "example.png"
    with pytest.raises(RuntimeError, match="episode 3 .*never released the hand"):
        run_pipeline.plot_example_episode("icub_collab_env/Heights-v3", agent, None, 3, path)
    assert made[0].closed and not path.exists()
