"""Gymnasium environments of the iCub arm guided by a human who lets go mid-reach.

Importing this package registers the environment ids in the ``icub_collab_env/`` namespace.
"""

__version__ = "0.1.0"

from gymnasium.envs.registration import register, registry

#: Registered v0 ids (first release): (id, task, max_episode_steps).
ENV_IDS: tuple[tuple[str, str, int], ...] = (
    ("icub_collab_env/Heights-v0", "heights", 500),
    ("icub_collab_env/FLT-v0", "FLT", 300),
    ("icub_collab_env/Sorting-v0", "sorting", 400),
)

#: Registered v1 ids (human calibration v1, see the env's Version History), same tasks and
#: limits: (id, task, max_episode_steps).
ENV_IDS_V1: tuple[tuple[str, str, int], ...] = tuple(
    (env_id.replace("-v0", "-v1"), task, steps) for env_id, task, steps in ENV_IDS
)

#: Registered v2 ids (human calibration v2: recorded path shapes and speed profiles), same
#: tasks and limits: (id, task, max_episode_steps).
ENV_IDS_V2: tuple[tuple[str, str, int], ...] = tuple(
    (env_id.replace("-v0", "-v2"), task, steps) for env_id, task, steps in ENV_IDS
)

#: Registered v3 ids (``human_calibration="v3"``), same tasks and limits: for heights and FLT
#: the v2 person kept within the recorded ranges; for sorting (no sorting person was recorded,
#: so its person is v2's) the orientation reference projected back onto its 0.5 rad band
#: instead of locked outside it (the env's Version History): (id, task, max_episode_steps).
ENV_IDS_V3: tuple[tuple[str, str, int], ...] = tuple(
    (env_id.replace("-v0", "-v3"), task, steps) for env_id, task, steps in ENV_IDS
)

#: The latest id of each task (what the short names ``heights``, ``FLT``, ``sorting`` mean).
LATEST_ENV_IDS: tuple[tuple[str, str, int], ...] = ENV_IDS_V3

#: Every registered id, v0, v1, v2 then v3.
ALL_ENV_IDS: tuple[tuple[str, str, int], ...] = ENV_IDS + ENV_IDS_V1 + ENV_IDS_V2 + ENV_IDS_V3

for _ids, _calibration in (
    (ENV_IDS, "v0"),
    (ENV_IDS_V1, "v1"),
    (ENV_IDS_V2, "v2"),
    (ENV_IDS_V3, "v3"),
):
    for _env_id, _task, _steps in _ids:
        if _env_id not in registry:
            _kwargs = {"task": _task}
            if _calibration != "v0":
                _kwargs["human_calibration"] = _calibration
            register(
                id=_env_id,
                entry_point="icub_collab_env.envs.collab_v0:ICubCollabEnv",
                max_episode_steps=_steps,
                kwargs=_kwargs,
            )
