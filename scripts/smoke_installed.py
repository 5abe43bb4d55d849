"""Smallest real use of the installed packages, run from outside the checkout by `make wheel-check`.

It builds the iCub model from the installed `icub-models` package into a fresh cache, runs a
guided episode in which the person lets go, learns ProMPs from full guided demonstrations and
recognises the task of a new one. It fails if the installed wheel lacks a module or a file that
the code needs at run time.
"""

import os
import tempfile

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ["ICUB_COLLAB_CACHE"] = tempfile.mkdtemp(prefix="icub_collab_smoke_")

from typing import Any

import gymnasium as gym
import numpy as np

import icub_collab_env
import predictor
from predictor.recognition import IntentionModel

print("icub_collab_env", icub_collab_env.__version__, "from", icub_collab_env.__file__)
print("predictor", predictor.__version__, "from", predictor.__file__)

env = gym.make("icub_collab_env/FLT-v0")
sim: Any = env.unwrapped  # the ICubCollabEnv (its arm)
obs, info = env.reset(seed=0, options={"target": "left", "release_fraction": 0.4})
assert env.observation_space.contains(obs)
phases = set()
for _ in range(150):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    phases.add(info["phase"])
    assert np.all(np.isfinite(obs))
assert phases == {"guided", "autonomous"}, phases
print(f"episode ok: goal distance {info['goal_distance']:.3f} m after the release")

demos: dict[str, list[np.ndarray]] = {}
for task in ("front", "left", "top"):
    demos[task] = []
    for seed in range(3):
        env.reset(seed=10 + seed, options={"target": task, "full_demo": True})
        path = []
        for _ in range(140):
            env.step(np.zeros(3, dtype=np.float32))
            path.append(sim.arm.palm_pos.copy())
        demos[task].append(np.asarray(path))
model = IntentionModel(n_basis=8).fit(demos, dt=0.01)
env.reset(seed=99, options={"target": "top", "full_demo": True})
path = [sim.arm.palm_pos.copy()]
for _ in range(60):
    env.step(np.zeros(3, dtype=np.float32))
    path.append(sim.arm.palm_pos.copy())
times = 0.01 * np.arange(len(path))
rec = model.recognise(times, np.asarray(path))
print("recognised", rec.map_task, "with confidence", round(float(rec.confidence), 3))
env.close()
print("smoke test of the installed packages passed")
