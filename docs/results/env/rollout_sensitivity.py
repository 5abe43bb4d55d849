"""How far a seeded rollout moves when its start state moves by 1e-13 rad.

Backs the tolerance of ``tests/env/test_versions.py`` (ROLLOUT_ATOL = 1e-7): the same two
seeded rollouts as ``rollout_arrays`` there, once as they are and once with every joint angle
moved by 1e-13 rad after the reset; prints the largest observation difference over the steps.
Run: ``MUJOCO_GL=egl python docs/results/env/rollout_sensitivity.py`` (seconds).
"""

import warnings

import gymnasium as gym
import mujoco
import numpy as np

import icub_collab_env  # noqa: F401  (registers the ids)

IDS = ["Heights-v3", "FLT-v3", "Sorting-v3", "Heights-v0"]


def rollout(env_id: str, seed: int, opts: dict | None, eps: float) -> np.ndarray:
    """Observations (n, obs_dim) of a seeded random-action rollout, start moved by ``eps``."""
    env = gym.make(f"icub_collab_env/{env_id}")
    obs, _ = env.reset(seed=seed, options=opts)
    if eps:
        u = env.unwrapped
        u.data.qpos[:] += eps
        mujoco.mj_forward(u.model, u.data)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(200):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, _, term, trunc, _ = env.step(a)
        out.append(obs)
        if term or trunc:
            break
    return np.array(out)


if __name__ == "__main__":
    warnings.simplefilter("ignore", DeprecationWarning)
    for env_id in IDS:
        for seed, opts in ((0, None), (7, {"full_demo": True})):
            a, b = rollout(env_id, seed, opts, 0.0), rollout(env_id, seed, opts, 1e-13)
            n = min(len(a), len(b))
            print(
                f"{env_id} seed {seed}: {n} steps, "
                f"largest difference {np.abs(a[:n] - b[:n]).max():.2e}"
            )
