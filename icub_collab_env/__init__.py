"""Gymnasium environments of the iCub arm guided by a human who lets go mid-reach.

Importing this package registers the environment ids in the ``icub_collab_env/`` namespace.
"""

__version__ = "0.1.0"

from gymnasium.envs.registration import register, registry

#: Registered ids: (id, task, max_episode_steps).
ENV_IDS: tuple[tuple[str, str, int], ...] = (
    ("icub_collab_env/Heights-v0", "heights", 500),
    ("icub_collab_env/FLT-v0", "FLT", 300),
    ("icub_collab_env/Sorting-v0", "sorting", 400),
)

for _env_id, _task, _steps in ENV_IDS:
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point="icub_collab_env.envs.collab_v0:ICubCollabEnv",
            max_episode_steps=_steps,
            kwargs={"task": _task},
        )
