"""Long random-action runs (issue 3): no NaN, no MuJoCo instability warning, no memory drift."""

import resource

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import icub_collab_env

#: Every registered id: the human calibrations drive the guided phase differently.
ENV_IDS = [eid for eid, _, _ in icub_collab_env.ALL_ENV_IDS]


def warnings_raised(data):
    return {
        mujoco.mjtWarning(i).name: int(data.warning[i].number)
        for i in range(len(data.warning))
        if data.warning[i].number
    }


def run(env_id, n_steps, seed, scale=1.0):
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    n = env.action_space.shape[0]
    episodes = 0
    for _ in range(n_steps):
        obs, r, term, trunc, info = env.step(scale * rng.uniform(-1, 1, n))
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        assert not warnings_raised(env.unwrapped.data), warnings_raised(env.unwrapped.data)
        if term or trunc:
            episodes += 1
            env.reset(seed=int(rng.integers(2**31)))
    return env, episodes


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_no_instability_warning_short(env_id):
    run(env_id, 1500, seed=1, scale=2.0)


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_100k_random_steps_many_seeds(env_id):
    run(env_id, 5000, seed=0)  # warm up allocator and caches
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    _, episodes = run(env_id, 100_000, seed=7, scale=1.5)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert episodes >= 100
    assert rss1 - rss0 < 50_000  # kB: no drift in memory
