"""Shared fixtures of the agent tests (issue 5): a small fitted model per env."""

import numpy as np
import pytest

from icub_collab_env.faithfulness import simulate_demos
from predictor.recognition import IntentionModel

HEIGHTS = "icub_collab_env/Heights-v0"
FLT = "icub_collab_env/FLT-v0"
PARAMS = dict(
    n_basis=12,
    noise=1e-5,
    duration_method="bayes",
    onset_threshold=0.005,
    onset_prior=True,
    relative_to_start=True,
)


def fit_env_model(env_id: str, per_task: int, seed: int = 1000) -> IntentionModel:
    demos = simulate_demos(env_id, per_task, seed=seed)
    names = list(dict.fromkeys(d["target_name"] for d in demos))
    ys = {n: [d["hand"] for d in demos if d["target_name"] == n] for n in names}
    ts = {n: [d["time"] for d in demos if d["target_name"] == n] for n in names}
    return IntentionModel(**PARAMS).fit(ys, ts)


@pytest.fixture(scope="session")
def heights_model() -> IntentionModel:
    return fit_env_model(HEIGHTS, 8)


@pytest.fixture(scope="session")
def flt_model() -> IntentionModel:
    return fit_env_model(FLT, 8)


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(0)
