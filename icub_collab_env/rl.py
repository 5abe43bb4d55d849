"""Reinforcement-learning baselines: training env stacks and trained policies for evaluation.

:data:`ALGOS` names the issue-6 baselines. Each is an algorithm of stable-baselines3 (or
sb3-contrib) and an observation *variant* (:mod:`icub_collab_env.wrappers`):

============== ============= ========== ==========================================
algo           class         variant    role
============== ============= ========== ==========================================
``ppo``        PPO           history    main baseline (window + guided summary)
``sac``        SAC           history    off-policy baseline
``recurrent_ppo`` RecurrentPPO raw      LSTM on the raw observation
``sac_her``    SAC + HER     goal       upper bound: told the true goal point
``ppo_nohist`` PPO           raw        lower bound: no history
============== ============= ========== ==========================================

:func:`make_vec_env` builds the training stack (``gymnasium.make`` with its time limit, the
variant's wrapper, ``Monitor``, a vectorised env, ``VecNormalize``). :func:`load_policy` turns
a saved run (``model.zip``, ``vecnormalize.pkl``, ``config.json``) into an
:class:`RLPolicy`, an object with the SB3-style ``predict`` that takes the env's **raw**
observation, rebuilds the variant's features and normalisation itself, and can therefore be
run by ``predictor.evaluation.run_episode`` like the ProMP agent. The HER upper bound reads the
goal point from ``info`` (``uses_info = True``, as the oracle does).
"""

from __future__ import annotations

import json
import pickle
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from icub_collab_env.wrappers import (
    GoalConditionedWrapper,
    HistoryFeatures,
    HistoryWrapper,
    goal_observation,
)

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = [
    "ALGOS",
    "AlgoSpec",
    "RLPolicy",
    "VARIANTS",
    "algo_class",
    "evaluate_run",
    "load_hyperparams",
    "load_policy",
    "make_vec_env",
    "wrap_env",
]

#: Observation variants.
VARIANTS = ("history", "raw", "goal")


@dataclass(frozen=True)
class AlgoSpec:
    """An RL baseline: algorithm class, observation variant, policy class.

    Parameters
    ----------
    cls : str
        Class name in ``stable_baselines3`` or ``sb3_contrib``.
    variant : {"history", "raw", "goal"}
        Observation variant (:data:`VARIANTS`).
    policy : str
        SB3 policy name.
    her : bool
        Use ``HerReplayBuffer``.
    """

    cls: str
    variant: str
    policy: str
    her: bool = False


#: The baselines of issue 6.
ALGOS: dict[str, AlgoSpec] = {
    "ppo": AlgoSpec("PPO", "history", "MlpPolicy"),
    "sac": AlgoSpec("SAC", "history", "MlpPolicy"),
    "recurrent_ppo": AlgoSpec("RecurrentPPO", "raw", "MlpLstmPolicy"),
    "sac_her": AlgoSpec("SAC", "goal", "MultiInputPolicy", her=True),
    "ppo_nohist": AlgoSpec("PPO", "raw", "MlpPolicy"),
}


def _check_algo(algo: str) -> AlgoSpec:
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; expected one of {tuple(ALGOS)}")
    return ALGOS[algo]


def algo_class(algo: str) -> type[BaseAlgorithm]:
    """SB3 / sb3-contrib class of an algo name.

    Parameters
    ----------
    algo : str
        A key of :data:`ALGOS`.

    Returns
    -------
    type
    """
    spec = _check_algo(algo)
    if spec.cls == "RecurrentPPO":
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO
    import stable_baselines3 as sb3

    return getattr(sb3, spec.cls)


def wrap_env(env: gym.Env, variant: str, wrapper_kwargs: dict[str, Any] | None = None) -> gym.Env:
    """Apply a variant's observation wrapper.

    Parameters
    ----------
    env : gymnasium.Env
        An ``icub_collab_env`` env (with its time limit).
    variant : {"history", "raw", "goal"}
        Observation variant.
    wrapper_kwargs : dict, optional
        Arguments of :class:`HistoryWrapper` (``window``, ``stride``) or
        :class:`GoalConditionedWrapper` (``reward_type``).

    Returns
    -------
    gymnasium.Env
    """
    kw = dict(wrapper_kwargs or {})
    if variant == "history":
        return HistoryWrapper(env, **kw)
    if variant == "goal":
        return GoalConditionedWrapper(env, **kw)
    if variant == "raw":
        if kw:
            raise ValueError(f"variant 'raw' takes no wrapper_kwargs, got {kw}")
        return env
    raise ValueError(f"unknown variant {variant!r}; expected one of {VARIANTS}")


def _worker_id(env_id: str) -> str:
    """Env id with the ``module:`` prefix so that worker processes register the ids."""
    return env_id if ":" in env_id else f"icub_collab_env:{env_id}"


def make_vec_env(
    env_id: str,
    algo: str,
    n_envs: int = 1,
    seed: int | None = 0,
    env_kwargs: dict[str, Any] | None = None,
    wrapper_kwargs: dict[str, Any] | None = None,
    normalize: dict[str, Any] | bool | None = None,
    vec_env: str = "dummy",
    monitor_dir: str | None = None,
) -> Any:
    """Vectorised training env of an algo: make, wrap, monitor, vectorise, normalise.

    Parameters
    ----------
    env_id : str
        Registered id, e.g. ``"icub_collab_env/Heights-v0"``.
    algo : str
        A key of :data:`ALGOS` (selects the observation variant).
    n_envs : int
        Parallel envs.
    seed : int or None
        Env ``i`` is reset first with ``seed + i``.
    env_kwargs : dict, optional
        Keyword arguments of ``gymnasium.make``.
    wrapper_kwargs : dict, optional
        Keyword arguments of the variant's wrapper.
    normalize : dict or bool, optional
        ``VecNormalize`` keyword arguments (``True``: its defaults; falsy: no normalisation).
    vec_env : {"dummy", "subproc"}
        Vectorisation.
    monitor_dir : str, optional
        Folder of the ``Monitor`` CSV files.

    Returns
    -------
    stable_baselines3.common.vec_env.VecEnv
    """
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    import icub_collab_env  # noqa: F401  (registers the ids)

    spec = _check_algo(algo)
    if vec_env not in ("dummy", "subproc"):
        raise ValueError(f"unknown vec_env {vec_env!r}; expected 'dummy' or 'subproc'")
    make_id = _worker_id(env_id) if vec_env == "subproc" else env_id
    venv = sb3_make_vec_env(
        make_id,
        n_envs=int(n_envs),
        seed=seed,
        env_kwargs=dict(env_kwargs or {}),
        monitor_dir=monitor_dir,
        monitor_kwargs={"info_keywords": ("is_success",)},
        # SB3 types wrapper_class as env -> env, although it passes wrapper_kwargs on
        wrapper_class=wrap_env,  # type: ignore[arg-type]
        wrapper_kwargs={"variant": spec.variant, "wrapper_kwargs": dict(wrapper_kwargs or {})},
        vec_env_cls=SubprocVecEnv if vec_env == "subproc" else DummyVecEnv,
    )
    if normalize:
        kw = {} if normalize is True else dict(normalize)
        if spec.variant == "goal":
            kw.setdefault("norm_obs_keys", ["observation", "achieved_goal", "desired_goal"])
        venv = VecNormalize(venv, **kw)
    return venv


def load_hyperparams(path: str | Path, env_id: str) -> dict[str, Any]:
    """Hyperparameters of an env id from a YAML file keyed by env id (rl-baselines3-zoo style).

    Parameters
    ----------
    path : str or Path
        YAML file; a top-level ``defaults`` section is merged under the env's section.
    env_id : str
        The env id.

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        If the file has no section for ``env_id``.
    """
    import yaml

    data = yaml.safe_load(Path(path).read_text()) or {}
    if env_id not in data:
        known = [k for k in data if "/" in k]
        raise ValueError(f"{path} has no section for {env_id!r}; sections: {known}")
    out = dict(data.get("defaults") or {})
    out.update(data[env_id] or {})
    return out


class RLPolicy:
    """A trained SB3 model behind an SB3-style ``predict`` on the env's raw observations.

    It rebuilds the observation the model was trained on (history features, or the goal dict
    for the HER upper bound), applies the frozen ``VecNormalize`` statistics, and calls the
    model's ``predict`` (LSTM state passed through for RecurrentPPO).

    Parameters
    ----------
    model : stable_baselines3.common.base_class.BaseAlgorithm
        The trained model.
    variant : {"history", "raw", "goal"}
        Observation variant it was trained on.
    wrapper_kwargs : dict, optional
        Arguments of the variant's wrapper.
    vecnormalize : VecNormalize, optional
        Normalisation statistics (``training`` is switched off).
    name : str
        Name of the policy.
    """

    def __init__(
        self,
        model: Any,
        variant: str,
        wrapper_kwargs: dict[str, Any] | None = None,
        vecnormalize: Any = None,
        name: str = "rl",
    ):
        if variant not in VARIANTS:
            raise ValueError(f"unknown variant {variant!r}; expected one of {VARIANTS}")
        self.model = model
        self.variant = variant
        self.wrapper_kwargs = dict(wrapper_kwargs or {})
        self.vecnormalize = vecnormalize
        if vecnormalize is not None:
            vecnormalize.training = False
        self.name = name
        self.uses_info = variant == "goal"
        self._history = HistoryFeatures(**self.wrapper_kwargs) if variant == "history" else None
        self._goal: NDArray[np.float64] | None = None
        self._fresh = True
        self.chosen_task = None
        self.stalled = False

    def reset(self) -> None:
        """Forget the episode (the next observation starts a new one)."""
        self._fresh = True
        self._goal = None

    def observe_info(self, info: dict[str, Any]) -> None:
        """Read the true goal point (HER upper bound only).

        Parameters
        ----------
        info : dict
            The env's ``info``.
        """
        self._goal = np.asarray(info["target_position"], dtype=np.float64)

    def _transform(self, obs: NDArray, start: bool) -> Any:
        if self.variant == "history":
            history = cast(HistoryFeatures, self._history)  # made for the history variant
            feats = history.reset(obs) if start else history.update(obs)
            out: Any = np.concatenate([obs, feats]).astype(np.float32)
        elif self.variant == "goal":
            if self._goal is None:
                raise RuntimeError("the HER policy needs observe_info(info) before predict")
            space = self.model.observation_space
            out = goal_observation(obs, self._goal, space)
        else:
            # As in training: the raw observation in the dtype of the env's space (float64),
            # normalised before the policy casts it to float32.
            out = np.asarray(obs, dtype=self.model.observation_space.dtype)
        space = self.model.observation_space
        got = out["observation"].shape if isinstance(out, dict) else out.shape
        want = space["observation"].shape if isinstance(out, dict) else space.shape
        if got != want:
            raise ValueError(
                f"the {self.name} policy was trained on observations of shape {want} "
                f"({self.variant} variant), got {got} from a raw observation of shape "
                f"{np.shape(obs)}: is it evaluated on another env than it was trained on?"
            )
        if isinstance(out, dict):
            out = {k: v[None] for k, v in out.items()}
        else:
            out = out[None]
        if self.vecnormalize is not None:
            out = self.vecnormalize.normalize_obs(out)
        return out

    def predict(
        self,
        obs: NDArray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """Return the action for a raw observation.

        Parameters
        ----------
        obs : numpy.ndarray, shape (31,) or (35,)
            The env's raw observation.
        state : object, optional
            Recurrent state returned by the previous call (RecurrentPPO).
        episode_start : bool, optional
            True on the first step of an episode.
        deterministic : bool
            Deterministic action.

        Returns
        -------
        action : numpy.ndarray, shape (3,)
        state : object
        """
        start = self._fresh or bool(np.any(episode_start))
        self._fresh = False
        x = self._transform(np.asarray(obs, dtype=np.float64), start)
        action, state = self.model.predict(
            x, state=state, episode_start=np.array([start]), deterministic=deterministic
        )
        return np.asarray(action, dtype=np.float32).reshape(-1), state


def _run_files(path: str | Path) -> tuple[Path, Path, Path]:
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(
            f"no run folder or SB3 model at {p}: expected a run folder of scripts/train_rl.py "
            "or its model.zip"
        )
    run = p if p.is_dir() else p.parent
    model = p if p.is_file() else run / "model.zip"
    return run, model, run / "config.json"


def run_env_kwargs(path: str | Path) -> dict[str, Any]:
    """Return the env arguments a run of ``scripts/train_rl.py`` was trained with.

    Parameters
    ----------
    path : str or Path
        Run folder or its ``model.zip``.

    Returns
    -------
    dict
        The ``env_kwargs`` of the run's hyperparameters (``config.json``); empty when the
        run has none (every committed run) or no ``config.json``.
    """
    cfg_path = _run_files(path)[2]
    cfg = json.loads(cfg_path.read_text()) if cfg_path.is_file() else {}
    return dict((cfg.get("hyperparams") or {}).get("env_kwargs") or {})


def load_policy(path: str | Path, algo: str | None = None, env_id: str | None = None) -> RLPolicy:
    """Load a run saved by ``scripts/train_rl.py`` as an :class:`RLPolicy`.

    Parameters
    ----------
    path : str or Path
        The run folder, or its ``model.zip`` (``config.json`` and ``vecnormalize.pkl`` are
        read next to it).
    algo : str, optional
        Algo name (a key of :data:`ALGOS`) when ``config.json`` is absent; otherwise it must
        be the config's algo name or its class name (``"PPO"`` for ``ppo_nohist``), so that
        ``scripts/evaluate.py --agent rl --model RUN --algo PPO`` works.
    env_id : str, optional
        The env the policy will act in; it must be the config's ``env`` (a policy trained on
        one env is not evaluated on another, other versions included).

    Returns
    -------
    RLPolicy

    Raises
    ------
    FileNotFoundError
        If the path or the model file is missing.
    ValueError
        If the algo is unknown or disagrees with the config, if ``env_id`` is not the env the
        run was trained on, or if the run folder holds a ``vecnormalize.pkl`` although its
        config trained without normalisation (a stale file of another run).
    """
    run, model_path, cfg_path = _run_files(path)
    if not model_path.is_file():
        raise FileNotFoundError(f"no SB3 model at {model_path}")
    cfg: dict[str, Any] = json.loads(cfg_path.read_text()) if cfg_path.is_file() else {}
    name = cfg.get("algo", algo)
    if name is None:
        raise ValueError(f"{cfg_path} is missing; give algo= (one of {tuple(ALGOS)})")
    spec = _check_algo(name)
    if algo is not None and cfg and algo.lower() not in (name, spec.cls.lower()):
        raise ValueError(
            f"algo {algo!r} disagrees with {cfg_path} (algo {name!r}, class {spec.cls})"
        )
    if env_id is not None and "env" in cfg and cfg["env"] != env_id:
        raise ValueError(
            f"the run {run} was trained on {cfg['env']!r} ({cfg_path}), not on {env_id!r}: "
            "evaluate it on the env it was trained on"
        )
    load_kw: dict[str, Any] = {}
    if spec.her:
        # HerReplayBuffer needs an env at load time (a small buffer: nothing is trained).
        from stable_baselines3.common.vec_env import DummyVecEnv

        import icub_collab_env  # noqa: F401  (registers the ids)

        her_env = cfg.get("env", env_id or "icub_collab_env/Heights-v0")
        wkw = cfg.get("wrapper_kwargs")
        load_kw["env"] = DummyVecEnv([lambda: wrap_env(gym.make(her_env), "goal", wkw)])
        load_kw["custom_objects"] = {"buffer_size": 2000}
    model = algo_class(name).load(str(model_path), device="cpu", **load_kw)
    vn = None
    vn_path = run / "vecnormalize.pkl"
    if vn_path.is_file() and "hyperparams" in cfg and not cfg["hyperparams"].get("normalize"):
        raise ValueError(
            f"{vn_path} is stale: {cfg_path} trained without normalisation (normalize: "
            f"{cfg['hyperparams'].get('normalize')!r}); delete the file or retrain"
        )
    if vn_path.is_file():
        with open(vn_path, "rb") as fh:
            vn = pickle.load(fh)
        vn.training = False
        vn.norm_reward = False
    return RLPolicy(model, spec.variant, cfg.get("wrapper_kwargs"), vn, name=name)


def evaluate_run(
    path: str | Path,
    env_id: str,
    episodes: int = 30,
    releases: tuple[float, ...] = (0.2, 0.3, 0.4, 0.5, 0.6),
    seed: int = 100,
    json_out: str | Path | None = None,
    progress: bool = False,
    name: str | None = None,
) -> list[dict[str, Any]]:
    """Evaluate a saved run with the evaluation loop of the ProMP agent.

    Same episodes as ``scripts/evaluate.py`` (episode j aims at target ``j mod K`` with seed
    ``seed + j``, at every release fraction), deterministic actions, a separate env made with
    the ``env_kwargs`` the run was trained with (from its ``config.json``; none for the
    committed runs).

    Parameters
    ----------
    path : str or Path
        Run folder or model file (:func:`load_policy`).
    env_id : str
        Env id.
    episodes : int
        Episodes per release fraction.
    releases : tuple of float
        Release fractions.
    seed : int
        Seed of the first episode (``scripts/evaluate.py`` default: 100).
    json_out : str or Path, optional
        Write the summary rows here, and ``.config.json`` / ``.episodes.json`` next to it.
    progress : bool
        Progress bar.
    name : str, optional
        Agent name in the rows (default: the algo).

    Returns
    -------
    list of dict
        Summary rows of ``predictor.evaluation.summarise``.

    Raises
    ------
    ValueError
        If the run was trained on another env than ``env_id`` (:func:`load_policy`).
    """
    from predictor.evaluation import evaluate, make_env, results_to_dicts, summarise

    policy = load_policy(path, env_id=env_id)
    agent = name or policy.name
    env_kwargs = run_env_kwargs(path)
    env = make_env(env_id, **env_kwargs)
    t0 = time.perf_counter()
    results = evaluate(env, {agent: policy}, list(releases), episodes, seed=seed, progress=progress)
    wall = time.perf_counter() - t0
    env.close()
    rows = summarise(results)
    if json_out is not None:
        out = Path(json_out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(rows, indent=1) + "\n")
        base = out.with_suffix("")
        meta = {
            "function": "icub_collab_env.rl.evaluate_run",
            "model": str(path),
            "env": env_id,
            "env_kwargs": env_kwargs,
            "agent": agent,
            "episodes": episodes,
            "releases": list(releases),
            "seed": seed,
            "deterministic": True,
            "wall_s": round(wall, 2),
        }
        Path(f"{base}.config.json").write_text(json.dumps(meta, indent=1) + "\n")
        Path(f"{base}.episodes.json").write_text(
            json.dumps(results_to_dicts(results), indent=0) + "\n"
        )
    return rows
