"""RL baselines: bad input, train/eval consistency and stale run files (audit regressions)."""

import json
import shutil
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import evaluate_run, load_policy

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import train_rl  # noqa: E402

ENV = "icub_collab_env/Heights-v0"


def _hp(algo, tmp_path, **extra):
    """The committed YAML with sizes shrunk for a smoke run, plus ``extra`` keys."""
    hp = yaml.safe_load((ROOT / "scripts" / "hyperparams" / f"{algo}.yml").read_text())
    sec = dict(hp[ENV])
    sec.update(n_envs=2, n_steps=128, batch_size=128, n_epochs=1)
    sec.update(extra)
    path = tmp_path / f"{algo}_{len(list(tmp_path.glob('*.yml')))}.yml"
    path.write_text(yaml.safe_dump({ENV: sec}))
    return path


def _train(algo, tmp_path, out, *more, **extra):
    hp = _hp(algo, tmp_path, **extra)
    return train_rl.main(
        ["--algo", algo, "--timesteps", "256", "--seed", "0", "--hyperparams", str(hp),
         "--out", str(out), "--no-progress", "--no-tensorboard", *more]
    )  # fmt: skip


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ppo")
    _train("ppo", tmp, tmp / "run")
    return tmp / "run"


def test_evaluate_run_refuses_another_env(ppo_run):
    """A Heights-v0 model was evaluated on FLT-v0 or Heights-v3 without a word."""
    for other in ("icub_collab_env/FLT-v0", "icub_collab_env/Heights-v3"):
        with pytest.raises(ValueError, match="trained on 'icub_collab_env/Heights-v0'"):
            evaluate_run(ppo_run, other, episodes=1, releases=(0.3,))
    with pytest.raises(ValueError, match="trained on"):
        load_policy(ppo_run, env_id="icub_collab_env/FLT-v0")


def test_evaluate_script_takes_the_algo_from_the_run_and_refuses_another_env(
    ppo_run, tmp_path, capsys
):
    """evaluate.py --agent rl: no --algo needed; a run of another env is an argument error."""
    import evaluate as evaluate_script

    rows = evaluate_script.main(
        ["--agent", "rl", "--model", str(ppo_run), "--episodes", "1", "--release", "0.4",
         "--no-progress"]
    )  # fmt: skip
    assert rows[0]["agent"] == "rl" and rows[0]["episodes"] == 1
    with pytest.raises(SystemExit):
        evaluate_script.main(
            ["--agent", "rl", "--model", str(ppo_run), "--env", "icub_collab_env/FLT-v0",
             "--episodes", "1", "--release", "0.4", "--no-progress",
             "--json", str(tmp_path / "e.json")]
        )  # fmt: skip
    assert "trained on 'icub_collab_env/Heights-v0'" in capsys.readouterr().err
    assert not (tmp_path / "e.json").exists()
    with pytest.raises(SystemExit):
        evaluate_script.main(
            ["--agent", "rl", "--model", str(ppo_run), "--algo", "SAC", "--episodes", "1",
             "--release", "0.4", "--no-progress"]
        )  # fmt: skip
    assert "disagrees" in capsys.readouterr().err


def test_policy_names_an_observation_of_the_wrong_shape(ppo_run):
    """Sorting's 35-vector used to fail inside VecNormalize with a broadcasting error."""
    policy = load_policy(ppo_run)
    obs, _ = gym.make("icub_collab_env/Sorting-v0").reset(seed=0)
    with pytest.raises(ValueError, match=r"trained on observations of shape \(91,\).*\(35,\)"):
        policy.predict(obs)


def test_load_policy_names_the_missing_path(tmp_path):
    """A missing path was reported as '<parent>/model.zip'."""
    with pytest.raises(FileNotFoundError, match="nope.zip"):
        load_policy(tmp_path / "nope.zip")
    with pytest.raises(FileNotFoundError, match="model.zip"):
        load_policy(tmp_path)  # an existing folder without a model


def test_evaluate_run_uses_the_training_env_kwargs(tmp_path, monkeypatch):
    """env_kwargs of the YAML shaped the training env but not the evaluation env."""
    import predictor.evaluation as pe

    out = tmp_path / "run"
    _train("ppo", tmp_path, out, env_kwargs={"max_hand_speed": 0.1})
    made = []
    make_env = pe.make_env

    def spy(env_id, **kw):
        env = make_env(env_id, **kw)
        made.append(env.unwrapped.max_hand_speed)
        return env

    monkeypatch.setattr(pe, "make_env", spy)
    evaluate_run(out, ENV, episodes=1, releases=(0.3,), json_out=tmp_path / "e.json")
    assert made == [0.1]
    meta = json.loads((tmp_path / "e.config.json").read_text())
    assert meta["env_kwargs"] == {"max_hand_speed": 0.1}


def test_raw_policy_sees_the_training_observation(tmp_path):
    """The raw variant was cast to float32 before normalisation, unlike in training."""
    out = tmp_path / "run"
    _train("ppo_nohist", tmp_path, out)
    policy = load_policy(out)
    obs, _ = gym.make(ENV).reset(seed=4)
    obs[27] = 0.123456789123  # a time that float32 rounds
    train_view = policy.vecnormalize.normalize_obs(np.asarray(obs, np.float64)[None])
    np.testing.assert_array_equal(policy._transform(obs, True), train_view)


def test_retraining_a_folder_leaves_no_stale_files(tmp_path):
    """A new run in an old run's folder kept its eval.json and vecnormalize.pkl."""
    out = tmp_path / "run"
    _train("ppo", tmp_path, out, "--eval-episodes", "1", "--eval-release", "0.3")
    assert (out / "eval.json").is_file() and (out / "vecnormalize.pkl").is_file()
    saved = tmp_path / "old.pkl"
    shutil.copy(out / "vecnormalize.pkl", saved)
    _train("ppo", tmp_path, out, normalize=False)
    for name in ("eval.json", "eval.config.json", "eval.episodes.json", "vecnormalize.pkl"):
        assert not (out / name).exists(), name
    assert load_policy(out).vecnormalize is None
    # A stale statistics file (left by the old code) is refused, not applied.
    shutil.copy(saved, out / "vecnormalize.pkl")
    with pytest.raises(ValueError, match="stale"):
        load_policy(out)


@pytest.mark.parametrize(
    "args, match",
    [
        (["--timesteps", "nan"], "--timesteps"),
        (["--timesteps", "inf"], "--timesteps"),
        (["--seed", "-1"], "--seed"),
        (["--eval-seed", "-1", "--eval-episodes", "1"], "--eval-seed"),
        (["--hyperparams", "/nonexistent/ppo.yml"], "no such file"),
        (["--env", "icub_collab_env/Foo-v0"], "no section for 'icub_collab_env/Foo-v0'"),
    ],
)
def test_cli_rejects_bad_input_before_any_work(args, match, tmp_path, capsys):
    out = tmp_path / "run"
    hp = _hp("ppo", tmp_path)
    with pytest.raises(SystemExit) as exc:  # a short budget in case a check is missed
        train_rl.main(
            ["--algo", "ppo", "--out", str(out), "--no-progress", "--no-tensorboard",
             "--timesteps", "256", "--hyperparams", str(hp), *args]
        )  # fmt: skip
    assert exc.value.code == 2
    assert match in capsys.readouterr().err
    assert not out.exists()


def test_train_rejects_bad_input_before_any_work(tmp_path):
    """train() raised KeyError for an unknown algo and saved an untrained model for 0 steps."""
    out = tmp_path / "run"
    hp = _hp("ppo", tmp_path)

    def call(algo="ppo", timesteps=256, seed=0, hyperparams=hp, **kw):
        return train_rl.train(
            algo, ENV, timesteps, seed, hyperparams, out, progress=False, tensorboard=False, **kw
        )

    with pytest.raises(ValueError, match="unknown algo 'dqn'"):
        call(algo="dqn")
    for steps in (0, -5, float("nan")):
        with pytest.raises(ValueError, match="timesteps must be a finite number"):
            call(timesteps=steps)
    with pytest.raises(ValueError, match="n_timesteps of"):
        call(timesteps=None, hyperparams=_hp("ppo", tmp_path, n_timesteps=-1))
    with pytest.raises(ValueError, match="seed must be"):
        call(seed=-1)
    with pytest.raises(ValueError, match="eval_seed must be"):
        call(eval_seed=-1, eval_episodes=1)
    with pytest.raises(ValueError, match="eval_episodes must be"):
        call(eval_episodes=-1)
    assert not out.exists()


def _rows(agent, success, episodes=6, env=ENV):
    return [
        {"env": env, "agent": agent, "release": rel, "episodes": episodes,
         "success_pct": success, "goal_err_median_mm": 10.0, "goal_err_p90_mm": 30.0,
         "recognition_pct": None, "stall_pct": 0.0, "latency_median_ms": 0.2}
        for rel in (0.2, 0.4)
    ]  # fmt: skip


def _fake_results(res, runs):
    for algo, seed, cfg, rows, eval_seed in runs:
        d = res / "Heights-v0" / algo / f"seed{seed}"
        d.mkdir(parents=True)
        cfg = {"algo": algo.split("@")[0], "env": ENV, "seed": seed, "env_steps": 1000,
               "train_wall_s": 2.0, **cfg}  # fmt: skip
        (d / "config.json").write_text(json.dumps(cfg))
        (d / "eval.json").write_text(json.dumps(rows))
        (d / "eval.config.json").write_text(json.dumps({"seed": eval_seed}))
    pr = res / "Heights-v0" / "promp"
    pr.mkdir(parents=True)
    (pr / "eval.json").write_text(json.dumps(_rows("promp", 50.0)))
    (pr / "eval.config.json").write_text(json.dumps({"seed": 100, "argv": []}))
    (pr / "cost.json").write_text(json.dumps({"n_demos": 60, "per_task": 20}))


@pytest.mark.parametrize(
    "run, match",
    [
        (("sac", 0, {"env": "icub_collab_env/FLT-v0"}, _rows("sac", 90.0), 100), "trained on"),
        (("sac", 0, {}, _rows("sac", 90.0, env="icub_collab_env/FLT-v0"), 100), "rows of"),
        (("sac", 0, {"algo": "ppo"}, _rows("ppo", 90.0), 100), "is a run of 'ppo'"),
        (("sac", 0, {}, _rows("sac", 90.0), 500), "seed 500"),
    ],
)
def test_compare_refuses_runs_that_disagree(run, match, tmp_path, capsys):
    """compare.py mixed an FLT run, a run of another algo or other episodes into a table."""
    import compare

    res = tmp_path / "rl"
    _fake_results(res, [("ppo", 0, {}, _rows("ppo", 40.0), 100), run])
    with pytest.raises(SystemExit):
        compare.main(["--results", str(res), "--out", str(tmp_path / "r.md"), "--no-figures"])
    assert match in capsys.readouterr().err
    assert not (tmp_path / "r.md").exists()


def test_compare_shows_every_episode_count(tmp_path):
    """The episodes column showed the first seed's count only."""
    import compare

    res = tmp_path / "rl"
    _fake_results(
        res,
        [("ppo", 0, {}, _rows("ppo", 40.0), 100), ("ppo", 1, {}, _rows("ppo", 60.0, 3), 100)],
    )
    text = compare.main(["--results", str(res), "--out", str(tmp_path / "r.md"), "--no-figures"])
    assert "| PPO + history | 2 | 3, 6 | 50.0 ± 14.1 |" in text


def test_compare_without_a_promp_cost_record(tmp_path):
    """ProMP rows without promp/cost.json crashed on formatting '-' with ','."""
    import compare

    pr = tmp_path / "rl" / "Heights-v0" / "promp"
    pr.mkdir(parents=True)
    (pr / "eval.json").write_text(json.dumps(_rows("promp", 50.0)))
    text = compare.main(
        ["--results", str(tmp_path / "rl"), "--out", str(tmp_path / "r.md"), "--no-figures"]
    )
    assert "| ProMP agent | - demonstrations (- per target) | - (the demonstrations) |" in text


def test_compare_averages_exact_success_rates():
    """The seeds' rates were averaged as eval.json rounds them: 58.4 for 17 + 18 of 60."""
    import compare

    runs = [{"rows": [{"release": 0.3, "episodes": 30, "success_pct": p}]} for p in (56.7, 60.0)]
    mean, _, n = compare.per_release(runs, "success_pct")[0.3]
    assert n == 2 and mean == pytest.approx(100 * 35 / 60) and f"{mean:.1f}" == "58.3"
    goal = compare.per_release(
        [
            {"rows": [{"release": 0.3, "episodes": 30, "goal_err_median_mm": g}]}
            for g in (1.25, 2.0)
        ],
        "goal_err_median_mm",
    )
    assert goal[0.3][0] == pytest.approx(1.625)  # other keys as they are
