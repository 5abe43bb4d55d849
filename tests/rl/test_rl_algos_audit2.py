"""icub_collab_env.rl: the table of baselines and the hyperparameter files (mutation audit, 2).

ALGOS against the table of the module docstring and of docs/rl.md, and against the committed
scripts/hyperparams/<algo>.yml.
"""

from pathlib import Path

import pytest

from icub_collab_env.rl import ALGOS, algo_class, load_hyperparams

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[2]
ENV = "icub_collab_env/Heights-v0"

# algo: (class, observation variant, SB3 policy, HerReplayBuffer), as documented.
TABLE = {
    "ppo": ("PPO", "history", "MlpPolicy", False),
    "sac": ("SAC", "history", "MlpPolicy", False),
    "recurrent_ppo": ("RecurrentPPO", "raw", "MlpLstmPolicy", False),
    "sac_her": ("SAC", "goal", "MultiInputPolicy", True),
    "ppo_nohist": ("PPO", "raw", "MlpPolicy", False),
}


def test_algos_are_the_documented_baselines():
    """Class, variant, policy and HER of every baseline (module docstring, docs/rl.md)."""
    got = {name: (s.cls, s.variant, s.policy, s.her) for name, s in ALGOS.items()}
    assert got == TABLE
    for name, (cls, *_) in TABLE.items():
        assert algo_class(name).__name__ == cls


@pytest.mark.parametrize("algo", list(TABLE))
def test_the_policy_of_an_algo_is_the_one_of_its_hyperparameter_file(algo):
    """The spec's policy (train_rl's fallback) is the one its YAML trains with."""
    hp = load_hyperparams(ROOT / "scripts" / "hyperparams" / f"{algo}.yml", ENV)
    assert hp["policy"] == ALGOS[algo].policy


def test_load_hyperparams_without_a_defaults_section(tmp_path):
    """The ``defaults`` section is optional: the env's section alone."""
    path = tmp_path / "hp.yml"
    path.write_text(f"{ENV}:\n  n_envs: 2\n  gamma: 0.9\nicub_collab_env/FLT-v0:\n")
    assert load_hyperparams(path, ENV) == {"n_envs": 2, "gamma": 0.9}
    assert load_hyperparams(path, "icub_collab_env/FLT-v0") == {}
