"""RL baselines (issue 6): wrappers, training pipeline, saved runs through the evaluation loop."""

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import icub_collab_env  # noqa: F401
from icub_collab_env.rl import ALGOS, RLPolicy, algo_class, evaluate_run, load_policy, wrap_env
from icub_collab_env.wrappers import (
    GoalConditionedWrapper,
    HistoryFeatures,
    HistoryWrapper,
)

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import train_rl  # noqa: E402

ENV = "icub_collab_env/Heights-v0"
ROW_KEYS = (
    "env",
    "agent",
    "release",
    "episodes",
    "success_pct",
    "goal_err_median_mm",
    "goal_err_p90_mm",
    "recognition_pct",
    "stall_pct",
)


def test_history_wrapper_passes_sb3_check_env():
    from stable_baselines3.common.env_checker import check_env

    env = HistoryWrapper(gym.make(ENV))
    check_env(env, warn=True)
    assert env.observation_space.shape == (31 + env.history.n_features,)


def test_goal_wrapper_passes_sb3_check_env():
    from stable_baselines3.common.env_checker import check_env

    env = GoalConditionedWrapper(gym.make(ENV))
    check_env(env, warn=True)


def test_gymnasium_check_env_on_wrappers():
    from gymnasium.utils.env_checker import check_env

    for env in (HistoryWrapper(gym.make(ENV)), GoalConditionedWrapper(gym.make(ENV))):
        check_env(env.unwrapped, skip_render_check=True)
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs)


def test_history_summary_freezes_at_release():
    env = HistoryWrapper(gym.make(ENV))
    obs, info = env.reset(seed=3, options={"release_fraction": 0.3, "target": "top"})
    k = env.history.window
    base = 31 + 6 * k
    released_at = None
    for _ in range(300):
        obs, _, _, _, info = env.step(np.zeros(3, np.float32))
        assert env.observation_space.contains(obs)
        if info["phase"] == "autonomous" and released_at is None:
            released_at = obs[base : base + 12].copy()
            assert released_at[0] == 1.0
            assert abs(released_at[7] - info["release_time"]) < 0.011
    assert released_at is not None
    # Frozen: displacement, velocity at release, release time, onset, peak speed, path length.
    frozen = [0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11]
    np.testing.assert_array_equal(obs[base : base + 12][frozen], released_at[frozen])
    assert obs[base + 8] > 1.0  # time since the release grows
    # The top target is above the start: the guided displacement points up.
    assert released_at[3] > 0.02


def test_history_features_from_raw_obs_match_the_wrapper():
    """The evaluation-time policy rebuilds exactly what the wrapper gave in training."""
    raw = gym.make(ENV)
    wrapped = HistoryWrapper(gym.make(ENV), window=4, stride=3)
    feats = HistoryFeatures(window=4, stride=3)
    opts = {"release_fraction": 0.4, "target": 1}
    o_raw, _ = raw.reset(seed=7, options=opts)
    o_w, _ = wrapped.reset(seed=7, options=opts)
    f = feats.reset(o_raw)
    rng = np.random.default_rng(0)
    for _ in range(150):
        np.testing.assert_array_equal(np.concatenate([o_raw, f]).astype(np.float32), o_w)
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        o_raw, *_ = raw.step(a)
        o_w, *_ = wrapped.step(a)
        f = feats.update(o_raw)


def test_history_features_reject_bad_sizes():
    with pytest.raises(ValueError, match="window and stride"):
        HistoryFeatures(window=0)


def test_her_compute_reward_matches_the_env_success_test():
    env = GoalConditionedWrapper(gym.make(ENV))
    obs, info = env.reset(seed=1, options={"release_fraction": 0.3})
    np.testing.assert_allclose(obs["desired_goal"], info["target_position"], atol=1e-6)
    seen = set()
    for _ in range(400):
        a = np.clip(20.0 * (obs["desired_goal"] - obs["achieved_goal"]), -1, 1)
        obs, reward, _, _, info = env.step(a.astype(np.float32))
        r = env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
        assert r == reward
        assert (r == 0.0) == info["is_success"]
        seen.add(bool(info["is_success"]))
    assert seen == {True, False}
    # Vectorised, as HerReplayBuffer calls it.
    ag = np.zeros((5, 3), np.float32)
    dg = np.zeros((5, 3), np.float32)
    dg[:, 0] = [0.0, 0.01, 0.029, 0.031, 0.2]
    np.testing.assert_array_equal(env.compute_reward(ag, dg, [{}] * 5), [0, 0, 0, -1, -1])
    dense = GoalConditionedWrapper(gym.make(ENV), reward_type="dense")
    np.testing.assert_allclose(dense.compute_reward(ag, dg, None), -dg[:, 0], rtol=1e-6)
    with pytest.raises(ValueError, match="reward_type"):
        GoalConditionedWrapper(gym.make(ENV), reward_type="shaped")


def test_unknown_variant_and_algo_raise():
    with pytest.raises(ValueError, match="variant"):
        wrap_env(gym.make(ENV), "memory")
    with pytest.raises(ValueError, match="algo"):
        algo_class("dqn")


def _small_hyperparams(algo, tmp_path):
    """The committed YAML with sizes shrunk for a smoke run."""
    hp = yaml.safe_load((ROOT / "scripts" / "hyperparams" / f"{algo}.yml").read_text())
    sec = dict(hp[ENV])
    if "n_steps" in sec:
        sec.update(n_envs=2, n_steps=128, batch_size=128, n_epochs=1)
    else:
        sec.update(learning_starts=510, buffer_size=5000, batch_size=64)
    path = tmp_path / f"{algo}.yml"
    path.write_text(yaml.safe_dump({ENV: sec}))
    return path, 512 if "n_steps" in sec else 600


@pytest.mark.parametrize("algo", list(ALGOS))
def test_smoke_train_save_load_evaluate(algo, tmp_path):
    hp, steps = _small_hyperparams(algo, tmp_path)
    out = tmp_path / "run"
    cfg = train_rl.main(
        [
            "--algo", algo, "--env", ENV, "--timesteps", str(steps), "--seed", "0",
            "--hyperparams", str(hp), "--out", str(out), "--no-progress", "--no-tensorboard",
        ]
    )  # fmt: skip
    for name in ("model.zip", "vecnormalize.pkl", "config.json"):
        assert (out / name).is_file()
    saved = json.loads((out / "config.json").read_text())
    assert saved == json.loads(json.dumps(cfg))
    assert saved["seed"] == 0 and saved["env_steps"] >= steps and saved["train_wall_s"] > 0
    assert saved["algo"] == algo and saved["variant"] == ALGOS[algo].variant
    policy = load_policy(out)
    assert isinstance(policy, RLPolicy)
    assert policy.uses_info == (algo == "sac_her")
    rows = evaluate_run(out, ENV, episodes=2, releases=(0.3,), json_out=tmp_path / "e.json")
    assert len(rows) == 1 and all(k in rows[0] for k in ROW_KEYS)
    assert rows[0]["episodes"] == 2 and rows[0]["recognition_pct"] is None
    assert (tmp_path / "e.episodes.json").is_file()


def test_training_is_deterministic(tmp_path):
    hp, _ = _small_hyperparams("ppo", tmp_path)
    acts = []
    for k in range(2):
        out = tmp_path / f"r{k}"
        train_rl.main(
            ["--algo", "ppo", "--timesteps", "512", "--seed", "3", "--hyperparams", str(hp),
             "--out", str(out), "--no-progress", "--no-tensorboard"]
        )  # fmt: skip
        policy = load_policy(out / "model.zip")
        env = gym.make(ENV)
        obs, _ = env.reset(seed=0, options={"release_fraction": 0.2})
        policy.reset()
        seq = []
        for _ in range(60):
            a, _ = policy.predict(obs)
            seq.append(a)
            obs, *_ = env.step(a)
        acts.append(np.array(seq))
    np.testing.assert_array_equal(acts[0], acts[1])


def test_policy_runs_in_the_shared_evaluation_loop(tmp_path):
    """predictor.evaluation.run_episode drives an RLPolicy like the ProMP agent."""
    from predictor.evaluation import run_episode

    hp, _ = _small_hyperparams("recurrent_ppo", tmp_path)
    out = tmp_path / "run"
    train_rl.main(
        ["--algo", "recurrent_ppo", "--timesteps", "256", "--seed", "0", "--hyperparams",
         str(hp), "--out", str(out), "--no-progress", "--no-tensorboard"]
    )  # fmt: skip
    policy = load_policy(out)
    env = gym.make(ENV)
    a = run_episode(env, policy, seed=5, options={"release_fraction": 0.4, "target": 0})
    b = run_episode(env, policy, seed=5, options={"release_fraction": 0.4, "target": 0})
    assert a.steps == 500 and a.goal_error_m == b.goal_error_m  # state reset between episodes


def test_load_policy_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_policy(tmp_path)


def _fake_rows(agent, success):
    return [
        {
            "env": ENV, "agent": agent, "release": rel, "episodes": 6, "success_pct": success,
            "goal_err_median_mm": 10.0 + i, "goal_err_p90_mm": 30.0, "recognition_pct": None,
            "stall_pct": 0.0, "latency_median_ms": 0.2,
        }
        for i, rel in enumerate((0.2, 0.4))
    ]  # fmt: skip


def test_compare_writes_tables_and_figures(tmp_path):
    import compare

    res = tmp_path / "rl"
    for seed, succ in ((0, 40.0), (1, 60.0)):
        run = res / "Heights-v0" / "ppo" / f"seed{seed}"
        run.mkdir(parents=True)
        (run / "config.json").write_text(
            json.dumps({"seed": seed, "env_steps": 1000, "train_wall_s": 2.0})
        )
        (run / "eval.json").write_text(json.dumps(_fake_rows("ppo", succ)))
    extra = res / "Heights-v0" / "ppo@5000" / "seed0"
    extra.mkdir(parents=True)
    (extra / "config.json").write_text(
        json.dumps({"seed": 0, "env_steps": 5000, "train_wall_s": 9})
    )
    (extra / "eval.json").write_text(json.dumps(_fake_rows("ppo", 70.0)))
    pr = res / "Heights-v0" / "promp"
    pr.mkdir(parents=True)
    (pr / "eval.json").write_text(json.dumps(_fake_rows("promp", 90.0) + _fake_rows("hold", 0.0)))
    (pr / "cost.json").write_text(
        json.dumps({"n_demos": 60, "per_task": 20, "demo_env_steps": 9000})
    )
    out = tmp_path / "results.md"
    text = compare.main(
        ["--results", str(res), "--out", str(out), "--assets", str(tmp_path / "assets")]
    )
    assert out.read_text() == text
    assert "| PPO + history | 2 | 6 | 50.0 ± 14.1 |" in text
    assert "| ProMP agent | - | 6 | 90.0 |" in text
    assert "ProMP ahead" in text
    assert "| PPO + history, 5,000 steps | 1 | 6 | 70.0 |" in text
    for name in ("rl_success.png", "rl_goal_error.png", "rl_cost.png"):
        assert (tmp_path / "assets" / name).stat().st_size > 1000


def test_evaluate_script_hook(tmp_path):
    """scripts/evaluate.py --agent rl evaluates a saved run exactly as evaluate_run does."""
    import evaluate as evaluate_script

    hp, _ = _small_hyperparams("ppo", tmp_path)
    out = tmp_path / "run"
    train_rl.main(
        ["--algo", "ppo", "--timesteps", "256", "--seed", "0", "--hyperparams", str(hp),
         "--out", str(out), "--no-progress", "--no-tensorboard"]
    )  # fmt: skip
    rows = evaluate_script.main(
        ["--agent", "rl", "--model", str(out), "--algo", "PPO", "--episodes", "2",
         "--release", "0.4", "--no-progress", "--json", str(tmp_path / "ev.json")]
    )  # fmt: skip
    direct = evaluate_run(out, ENV, episodes=2, releases=(0.4,))
    assert rows[0]["agent"] == "rl"
    for key in ("success_pct", "goal_err_median_mm", "goal_err_p90_mm"):
        assert rows[0][key] == direct[0][key]
    with pytest.raises(ValueError, match="disagrees"):
        load_policy(out, algo="SAC")
