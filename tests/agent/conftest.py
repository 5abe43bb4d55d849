"""Shared fixtures of the agent tests (issue 5): a small fitted model per env."""

import numpy as np
import pytest

from icub_collab_env.faithfulness import simulate_demos
from predictor.agent import ObsLayout
from predictor.recognition import IntentionModel

HEIGHTS = "icub_collab_env/Heights-v0"


# the v0 observation's fields at other indices, to test that an agent reads through its layout
MOVED_LAYOUT = ObsLayout(
    palm_pos=slice(0, 3),
    palm_vel=slice(3, 6),
    wrench=slice(6, 12),
    contact=12,
    time=13,
    palm_quat=slice(31, 35),
)


def to_moved_layout(obs: np.ndarray) -> np.ndarray:
    """The same observation with its fields at MOVED_LAYOUT's indices."""
    lay, moved = ObsLayout(), MOVED_LAYOUT
    out = np.zeros(lay.size)
    out[moved.palm_pos], out[moved.palm_vel] = obs[lay.palm_pos], obs[lay.palm_vel]
    out[moved.wrench], out[moved.contact] = obs[lay.wrench], obs[lay.contact]
    out[moved.time] = obs[lay.time]
    return out


def reach_obs(k: int, contact: float = 1.0, size: int | None = None) -> np.ndarray:
    """Observation k of a guided reach upward at 0.2 m/s, sampled at 100 Hz (v0 layout;
    ``size`` 35 adds the identity palm quaternion)."""
    lay = ObsLayout()
    obs = np.zeros(lay.size if size is None else size)
    obs[lay.time] = 0.01 * k
    obs[lay.palm_pos] = [-0.26, -0.10, 0.05 + 2e-3 * k]
    obs[lay.contact] = contact
    if obs.shape[0] == lay.size_with_quat:
        obs[lay.palm_quat] = [1.0, 0.0, 0.0, 0.0]
    return obs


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


def wrench_release_step(agent, forces: list[np.ndarray]) -> int | None:
    """Reset ``agent``, then feed reach_obs samples whose wrist force follows ``forces`` (the
    contact flag stays 1); the sample at which the agent left the guided phase, or None."""
    lay = ObsLayout()
    agent.reset()
    for k, force in enumerate(forces):
        obs = reach_obs(k)
        obs[lay.wrench][:3] = force
        agent.act(obs)
        if agent.phase != "guided":
            return k
    return None
