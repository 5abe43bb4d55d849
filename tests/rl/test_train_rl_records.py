"""scripts/train_rl.py: what a run records about itself (config.json), with SB3 stood in for.

The vectorised env and the algorithm are replaced by stand-ins that record how they were
built and report a known number of env steps, so the seed, the step counts, the timing and
the hyperparameters written to config.json are checked without training (a mutation audit).
"""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[2]
_SPEC = importlib.util.spec_from_file_location("train_rl_records", ROOT / "scripts" / "train_rl.py")
train_rl = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(train_rl)

ENV = "icub_collab_env/Heights-v0"


class Venv:
    def __init__(self, normalised):
        if normalised:
            self.obs_rms = object()
        self.closed = False

    def save(self, path):
        Path(path).write_text("statistics")

    def close(self):
        self.closed = True


@pytest.fixture()
def stand_ins(monkeypatch):
    """SB3 stand-ins: learning takes 4 ticks of 1 s and runs 12 steps more than asked."""
    calls = SimpleNamespace(venv=None, model=None, seeds=[])
    clock = SimpleNamespace(now=0.0)

    def tick():
        clock.now += 1.0
        return clock.now

    class Algo:
        def __init__(self, policy, venv, seed=None, policy_kwargs=None, **kwargs):
            self.args = dict(policy=policy, venv=venv, seed=seed, policy_kwargs=policy_kwargs)
            self.args.update(kwargs)
            self.num_timesteps = 0
            calls.model = self

        def learn(self, total_timesteps, callback=None, tb_log_name=None, progress_bar=False):
            self.total = total_timesteps
            clock.now += 3.0  # with the reading after it: 4 s of training
            self.num_timesteps = total_timesteps + 12

        def save(self, path):
            Path(path).write_text("weights")

    def make_vec_env(env_id, algo, n_envs=1, seed=0, normalize=None, **kwargs):
        calls.venv = Venv(bool(normalize))
        calls.venv.args = dict(env_id=env_id, algo=algo, n_envs=n_envs, seed=seed, **kwargs)
        return calls.venv

    monkeypatch.setattr(train_rl, "algo_class", lambda algo: Algo)
    monkeypatch.setattr(train_rl, "make_vec_env", make_vec_env)
    monkeypatch.setattr(train_rl, "time", SimpleNamespace(perf_counter=tick))
    monkeypatch.setattr(
        "stable_baselines3.common.utils.set_random_seed", lambda s: calls.seeds.append(s)
    )
    return calls


def hyperparams(tmp_path, **extra):
    sec = {"n_envs": 2, "n_timesteps": 300.0, "normalize": {"norm_obs": True}, "n_steps": "64",
           "batch_size": 32.0, "learning_rate": "3e-4", "wrapper_kwargs": {"window": 4},
           "policy_kwargs": {"net_arch": [8], "activation_fn": "tanh"}, **extra}  # fmt: skip
    path = tmp_path / "hp.yml"
    path.write_text(yaml.safe_dump({ENV: sec}))
    return path, sec


def test_config_records_the_seed_the_steps_and_the_time_of_the_run(tmp_path, stand_ins):
    """Seeded everywhere; steps asked and taken; 4 s of training; the hyperparameters read."""
    hp, sec = hyperparams(tmp_path)
    out = tmp_path / "run"
    cfg = train_rl.train("ppo", ENV, 250, 7, hp, out, progress=False, tensorboard=False)
    assert stand_ins.seeds == [7] and stand_ins.venv.args["seed"] == 7
    assert stand_ins.model.args["seed"] == 7 and stand_ins.model.total == 250
    assert stand_ins.venv.args["n_envs"] == 2 and stand_ins.venv.closed
    args = stand_ins.model.args
    assert (args["n_steps"], args["batch_size"], args["learning_rate"]) == (64, 32, 3e-4)
    assert isinstance(args["n_steps"], int) and isinstance(args["batch_size"], int)
    import torch.nn as nn

    assert args["policy_kwargs"] == {"net_arch": [8], "activation_fn": nn.Tanh}
    for key in ("n_envs", "n_timesteps", "normalize", "wrapper_kwargs"):
        assert key not in args  # read by the script, not the algorithm's
    saved = json.loads((out / "config.json").read_text())
    assert saved == cfg
    assert (saved["algo"], saved["env"], saved["seed"]) == ("ppo", ENV, 7)
    assert saved["timesteps_requested"] == 250 and isinstance(saved["timesteps_requested"], int)
    assert saved["env_steps"] == 262
    assert saved["train_wall_s"] == 4.0 and saved["steps_per_s"] == 65.5
    assert saved["hyperparams"] == sec and saved["wrapper_kwargs"] == {"window": 4}
    assert (out / "model.zip").is_file() and (out / "vecnormalize.pkl").is_file()


def test_the_steps_default_to_the_yaml_and_one_step_is_enough(tmp_path, stand_ins):
    """No --timesteps: the YAML's n_timesteps; a budget of exactly 1 step is accepted."""
    hp, _ = hyperparams(tmp_path)
    cfg = train_rl.train("ppo", ENV, None, 0, hp, tmp_path / "a", progress=False, tensorboard=False)
    assert cfg["timesteps_requested"] == 300 and stand_ins.model.total == 300
    cfg = train_rl.train("ppo", ENV, 1, 0, hp, tmp_path / "b", progress=False, tensorboard=False)
    assert cfg["timesteps_requested"] == 1


def test_a_retrained_folder_keeps_no_file_of_the_previous_run(tmp_path, stand_ins):
    """Its evaluation files go, and its statistics when the new run does not normalise."""
    hp, _ = hyperparams(tmp_path, normalize=None)
    train_rl.train("ppo", ENV, 10, 0, hp, tmp_path / "new", progress=False, tensorboard=False)
    assert not (tmp_path / "new" / "vecnormalize.pkl").exists()  # nothing to remove: fine
    out = tmp_path / "run"
    out.mkdir()
    for name in ("eval.json", "eval.config.json", "eval.episodes.json", "vecnormalize.pkl"):
        (out / name).write_text("old")
    (out / "notes.txt").write_text("mine")
    train_rl.train("ppo", ENV, 10, 0, hp, out, progress=False, tensorboard=False)
    assert sorted(p.name for p in out.iterdir()) == ["config.json", "model.zip", "notes.txt"]
