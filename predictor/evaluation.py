"""Evaluation loop and metrics of agents that finish the human-initiated reach.

:func:`run_episode` runs one seeded episode with any object that has the stable-baselines3
``predict(obs, state=None, episode_start=None, deterministic=True)`` method (the ProMP agent,
the reference agents, an SB3 model). :func:`evaluate` runs seeded episodes per release fraction
(targets balanced: episode j aims at target ``j mod K``, seed ``seed + j``, the same seeds for
every agent and release fraction, so comparisons are paired) and :func:`summarise` turns them
into one row per agent and release fraction.

Only agents that declare ``uses_info = True`` (the oracle) are shown ``info``, through their
``observe_info(info)``; every other agent sees the observation only.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np

if TYPE_CHECKING:
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv

__all__ = [
    "EpisodeResult",
    "load_config",
    "load_sb3",
    "ROW_KEYS",
    "evaluate",
    "AGENTS",
    "make_agent",
    "make_env",
    "markdown_table",
    "parse_number_list",
    "recognise_recordings",
    "results_to_dicts",
    "run_episode",
    "task_spec",
    "summarise",
]

#: Keys every summary row has (the issue's schema), followed by the extras.
ROW_KEYS = (
    "env",
    "agent",
    "release",
    "episodes",
    "success_pct",
    "goal_err_median_mm",
    "goal_err_p90_mm",
    "recognition_pct",
    "stall_pct",
)


@dataclass
class EpisodeResult:
    """Outcome of one episode.

    Attributes
    ----------
    env, agent : str
        Env id and agent name.
    release : float
        Release fraction asked of the person.
    seed : int
        Seed of ``env.reset``.
    target, style : str
        Intended target and person style (from ``info``, for scoring only).
    success : bool
        ``info["is_success"]`` at the end of the episode.
    goal_error_m : float
        Palm-to-goal distance at the end (m).
    orientation_error_deg : float
        Orientation error at the end (degrees).
    chosen : str or None
        Target the agent executed (None when the agent has no notion of it).
    stalled : bool
        The agent stalled at the release.
    time_to_reach_s : float
        Time from the release until the palm first came within the success radius (NaN if
        never).
    release_time_s : float
        Release time (s since the start).
    steps : int
        Steps of the episode.
    latency_ms : list of float
        Wall time of every ``predict`` call (ms).
    actions : list of list of float, optional
        Actions, when recorded.
    path : list of list of float, optional
        Palm positions (from ``info``-free observations), when recorded.
    """

    env: str
    agent: str
    release: float
    seed: int
    target: str
    style: str
    success: bool
    goal_error_m: float
    orientation_error_deg: float
    chosen: str | None
    stalled: bool
    time_to_reach_s: float
    release_time_s: float
    steps: int
    latency_ms: list[float]
    actions: list[list[float]] | None = None
    path: list[list[float]] | None = None

    @property
    def recognised(self) -> bool | None:
        """Whether the chosen target is the intended one (None without a choice concept)."""
        return None if self.chosen is None and not self.stalled else self.chosen == self.target


def parse_number_list(
    text: str,
    option: str,
    low: float,
    high: float,
    open_low: bool = False,
    allow_empty: bool = False,
) -> list[float]:
    """Numbers from a comma-separated command-line value, each in ``[low, high]``.

    Parameters
    ----------
    text : str
        E.g. ``"0.2,0.3,0.4"``.
    option : str
        The option's name, for the error message (e.g. ``"--release"``).
    low, high : float
        Allowed range (``inf`` for no upper bound).
    open_low : bool
        Exclude ``low`` itself.
    allow_empty : bool
        Accept an empty value (no number).

    Returns
    -------
    list of float
        The numbers (at least one unless ``allow_empty``), all distinct.

    Raises
    ------
    ValueError
        Naming the option, the expected range and the value given; or a number given twice
        (it would count the same episodes or tests twice under one label).
    """
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError as exc:
        raise ValueError(f"{option} must be comma-separated numbers, got {text!r}") from exc
    span = f"{'(' if open_low else '['}{low:g}, {high:g}{')' if np.isinf(high) else ']'}"
    below = (lambda v: v <= low) if open_low else (lambda v: v < low)
    if (not vals and not allow_empty) or any(
        not np.isfinite(v) or below(v) or v > high for v in vals
    ):
        raise ValueError(f"{option} needs numbers in {span}, got {text!r}")
    twice = sorted({v for v in vals if vals.count(v) > 1})
    if twice:
        raise ValueError(f"{option} needs distinct numbers, got {twice} more than once in {text!r}")
    return vals


def task_spec(env: gym.Env) -> Any:
    """Scene layout (target names, goals) of an ``icub_collab_env`` env.

    Parameters
    ----------
    env : gymnasium.Env
        The env, wrapped or not.

    Returns
    -------
    icub_collab_env.tasks.TaskSpec
    """
    u = cast("ICubCollabEnv", env.unwrapped)
    spec = getattr(u, "task_spec", None)
    if spec is None:
        from icub_collab_env.tasks import TASKS

        spec = TASKS[u.task]
    return spec


def make_env(env_id: str, **kwargs: Any) -> gym.Env:
    """``gymnasium.make`` after registering the ``icub_collab_env`` ids.

    Parameters
    ----------
    env_id : str
        A registered id, e.g. ``"icub_collab_env/Heights-v0"``.
    **kwargs
        Passed to ``gymnasium.make``.

    Returns
    -------
    gymnasium.Env
    """
    import icub_collab_env  # noqa: F401  (registers the ids)

    return gym.make(env_id, **kwargs)


def run_episode(
    env: gym.Env,
    agent: Any,
    seed: int,
    options: dict[str, Any] | None = None,
    agent_name: str = "agent",
    release: float = float("nan"),
    record: bool = False,
) -> EpisodeResult:
    """Run one episode with an object that has an SB3-style ``predict``.

    Parameters
    ----------
    env : gymnasium.Env
        An ``icub_collab_env`` env (with its time limit).
    agent : object
        Has ``predict(obs, state=None, episode_start=None, deterministic=True)`` returning
        ``(action, state)``; ``reset()`` is called first when present. Agents with
        ``uses_info = True`` also get ``observe_info(info)`` after the reset and every step.
    seed : int
        Seed of ``env.reset``.
    options : dict, optional
        ``env.reset`` options (``target``, ``release_fraction``...).
    agent_name : str
        Name stored in the result.
    release : float
        Release fraction stored in the result.
    record : bool
        Keep the actions and the palm path.

    Returns
    -------
    EpisodeResult

    Raises
    ------
    TypeError
        If ``agent`` has no callable ``predict``.
    """
    if not callable(getattr(agent, "predict", None)):
        raise TypeError(
            f"agent must have an SB3-style predict(obs, state, episode_start, deterministic) "
            f"method, got {type(agent).__name__}"
        )
    from .agent import ObsLayout

    lay = ObsLayout.from_env(env)
    obs, info = env.reset(seed=seed, options=options)
    if callable(getattr(agent, "reset", None)):
        agent.reset()
    uses_info = bool(getattr(agent, "uses_info", False))
    if uses_info:
        agent.observe_info(info)
    radius = float(getattr(env.unwrapped, "success_radius", 0.03))
    state, start = None, True
    latency: list[float] = []
    actions, path = [], []
    t_reach, t_release, steps = float("nan"), float("nan"), 0
    while True:
        t0 = time.perf_counter()
        action, state = agent.predict(
            obs, state=state, episode_start=np.array([start]), deterministic=True
        )
        latency.append((time.perf_counter() - t0) * 1e3)
        start = False
        if record:
            actions.append(np.asarray(action, float).ravel().tolist())
            path.append(obs[lay.palm_pos].tolist())
        obs, _, terminated, truncated, info = env.step(np.asarray(action, np.float32).ravel())
        steps += 1
        if uses_info:
            agent.observe_info(info)
        if info["phase"] == "autonomous":
            if np.isnan(t_release):
                t_release = float(info["release_time"])
            if np.isnan(t_reach) and info["goal_distance"] <= radius:
                t_reach = float(info["time"]) - t_release
        if terminated or truncated:
            break
    if record:
        path.append(obs[lay.palm_pos].tolist())
    chosen = getattr(agent, "chosen_task", None)
    return EpisodeResult(
        env=str(env.spec.id) if env.spec is not None else "",
        agent=agent_name,
        release=float(release),
        seed=int(seed),
        target=str(info["target_name"]),
        style=str(info["style"]),
        success=bool(info["is_success"]),
        goal_error_m=float(info["goal_distance"]),
        orientation_error_deg=float(np.rad2deg(info["orientation_error"])),
        chosen=None if chosen is None else str(chosen),
        stalled=bool(getattr(agent, "stalled", False)),
        time_to_reach_s=t_reach,
        release_time_s=t_release,
        steps=steps,
        latency_ms=latency,
        actions=actions if record else None,
        path=path if record else None,
    )


def evaluate(
    env: gym.Env,
    agents: dict[str, Any],
    releases: Sequence[float],
    episodes: int,
    seed: int = 0,
    progress: bool = False,
    callback: Callable[[EpisodeResult], None] | None = None,
) -> list[EpisodeResult]:
    """Run every agent on the same seeded episodes at every release fraction.

    Parameters
    ----------
    env : gymnasium.Env
        The env (reused for all episodes).
    agents : dict of str to object
        Agents by name (each with an SB3-style ``predict``).
    releases : sequence of float
        Release fractions in [0, 1].
    episodes : int
        Episodes per agent and release fraction; episode j aims at target ``j mod K`` and
        uses seed ``seed + j``.
    seed : int
        Seed of the first episode.
    progress : bool
        Show a tqdm progress bar.
    callback : callable, optional
        Called with every result.

    Returns
    -------
    list of EpisodeResult
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    for r in releases:
        if not 0.0 <= float(r) <= 1.0:
            raise ValueError(f"release fractions must be in [0, 1], got {r}")
    if len({float(r) for r in releases}) != len(releases):
        # summarise() would pool the repeated fraction's (identical) episodes into one row
        raise ValueError(f"release fractions must be distinct, got {list(releases)}")
    n_targets = len(task_spec(env).target_names)
    jobs = [(name, r, j) for r in releases for j in range(episodes) for name in agents]
    it: Iterable = jobs
    if progress:
        from tqdm import tqdm

        env_name = (
            env.spec.id.split("/")[-1] if env.spec is not None else type(env.unwrapped).__name__
        )
        it = tqdm(jobs, desc=f"evaluate {env_name}", unit="ep")
    out = []
    for name, r, j in it:
        options = {"target": j % n_targets, "release_fraction": float(r)}
        res = run_episode(env, agents[name], seed + j, options, agent_name=name, release=r)
        out.append(res)
        if callback is not None:
            callback(res)
    return out


def _wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return float(mid - half), float(mid + half)


def _r(x: float | np.floating | None, nd: int = 2) -> float | None:
    return None if x is None or not np.isfinite(x) else round(float(x), nd)


def summarise(results: Iterable[EpisodeResult]) -> list[dict[str, Any]]:
    """One row per (env, agent, release fraction).

    Parameters
    ----------
    results : iterable of EpisodeResult

    Returns
    -------
    list of dict
        Keys :data:`ROW_KEYS` plus ``success_ci95_pct`` (Wilson interval),
        ``goal_err_mean_mm``, ``orientation_err_median_deg``, ``time_to_reach_median_s``,
        ``latency_median_ms``, ``latency_p99_ms``, ``latency_max_ms``,
        ``success_by_target_pct``. ``recognition_pct`` is None for agents that do not choose a
        target (hold, extrapolate, SB3 policies).
    """
    groups: dict[tuple, list[EpisodeResult]] = {}
    for res in results:
        groups.setdefault((res.env, res.agent, res.release), []).append(res)
    rows = []
    for (env_id, agent, rel), rs in groups.items():
        n = len(rs)
        succ = np.array([r.success for r in rs])
        err = np.array([r.goal_error_m for r in rs]) * 1e3
        rec = [r.recognised for r in rs]
        rec_pct = None if all(v is None for v in rec) else 100.0 * np.mean([bool(v) for v in rec])
        lat = np.concatenate([np.asarray(r.latency_ms) for r in rs])
        ttr = np.array([r.time_to_reach_s for r in rs])
        lo, hi = _wilson(int(succ.sum()), n)
        by_target = {}
        for tgt in sorted({r.target for r in rs}):
            sel = [r.success for r in rs if r.target == tgt]
            by_target[tgt] = _r(100.0 * np.mean(sel), 1)
        rows.append(
            {
                "env": env_id,
                "agent": agent,
                "release": float(rel),
                "episodes": n,
                "success_pct": _r(100.0 * succ.mean(), 1),
                "goal_err_median_mm": _r(np.median(err), 1),
                "goal_err_p90_mm": _r(np.percentile(err, 90), 1),
                "recognition_pct": _r(rec_pct, 1) if rec_pct is not None else None,
                "stall_pct": _r(100.0 * np.mean([r.stalled for r in rs]), 1),
                "success_ci95_pct": [_r(100 * lo, 1), _r(100 * hi, 1)],
                "goal_err_mean_mm": _r(err.mean(), 1),
                "orientation_err_median_deg": _r(
                    np.median([r.orientation_error_deg for r in rs]), 1
                ),
                "time_to_reach_median_s": _r(np.nanmedian(ttr), 3)
                if np.isfinite(ttr).any()
                else None,
                "latency_median_ms": _r(np.median(lat), 4),
                "latency_p99_ms": _r(np.percentile(lat, 99), 3),
                "latency_max_ms": _r(lat.max(), 3),
                "success_by_target_pct": by_target,
            }
        )
    return rows


def results_to_dicts(results: Iterable[EpisodeResult]) -> list[dict[str, Any]]:
    """Per-episode records for JSON (latencies summarised, paths dropped).

    Parameters
    ----------
    results : iterable of EpisodeResult

    Returns
    -------
    list of dict
    """
    out = []
    for r in results:
        d = asdict(r)
        lat = np.asarray(d.pop("latency_ms"))
        d.pop("actions")
        d.pop("path")
        d["latency_median_ms"] = _r(np.median(lat), 4)
        d["time_to_reach_s"] = _r(d["time_to_reach_s"], 3)
        out.append(d)
    return out


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown table of summary rows.

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`summarise`.

    Returns
    -------
    str
    """

    def f(v: Any) -> str:
        return "-" if v is None else str(v)

    head = (
        "| env | agent | release | episodes | success % | goal err median mm | goal err p90 mm "
        "| recognition % | stall % | time to reach s | latency median ms |"
    )
    lines = [head, "|" + "---|" * 11]
    for r in rows:
        lines.append(
            f"| {r['env'].split('/')[-1]} | {r['agent']} | {r['release']:.2f} | {r['episodes']} "
            f"| {f(r['success_pct'])} | {f(r['goal_err_median_mm'])} | {f(r['goal_err_p90_mm'])} "
            f"| {f(r['recognition_pct'])} | {f(r['stall_pct'])} | {f(r['time_to_reach_median_s'])} "
            f"| {f(r['latency_median_ms'])} |"
        )
    return "\n".join(lines) + "\n"


#: Agent names understood by :func:`make_agent`.
AGENTS = ("promp", "oracle", "hold", "extrapolate", "nearest", "promp_true_duration", "rl")


def load_sb3(path: str, algo: str = "PPO") -> Any:
    """Load a stable-baselines3 (or sb3-contrib) model by algorithm name.

    Parameters
    ----------
    path : str
        The ``.zip`` saved by ``model.save``.
    algo : str
        Algorithm class name, e.g. ``"PPO"``, ``"SAC"``, ``"TD3"`` (case-insensitive), looked
        up in ``stable_baselines3`` then ``sb3_contrib``.

    Returns
    -------
    object
        The model; its ``predict`` is the SB3 one.

    Raises
    ------
    ImportError
        If stable-baselines3 is missing (install the ``rl`` extra).
    ValueError
        If no algorithm has that name.
    """
    try:
        import stable_baselines3 as sb3
    except ImportError as exc:  # pragma: no cover - the rl extra is installed in the venv
        raise ImportError(
            "--agent rl needs stable-baselines3: pip install 'icub-collab[rl]'"
        ) from exc
    modules = [sb3]
    try:
        import sb3_contrib

        modules.append(sb3_contrib)
    except ImportError:  # pragma: no cover
        pass
    for mod in modules:
        for name in dir(mod):
            if name.lower() == algo.lower() and isinstance(getattr(mod, name), type):
                return getattr(mod, name).load(path, device="cpu")
    raise ValueError(
        f"unknown SB3 algorithm {algo!r}; expected a class of stable_baselines3 or sb3_contrib"
    )


def make_agent(
    name: str,
    env: gym.Env,
    model: Any = None,
    agent_kwargs: dict[str, Any] | None = None,
    rl_path: str | None = None,
    rl_algo: str | None = None,
) -> Any:
    """Build an agent by name for an ``icub_collab_env`` env.

    Parameters
    ----------
    name : {"promp", "oracle", "hold", "extrapolate", "nearest", "promp_true_duration", "rl"}
        Agent name (``promp_true_duration``: the ProMP agent told the true duration, a
        ceiling that reads ``info``).
    env : gymnasium.Env
        The env (its ``max_hand_speed``, its observation layout, read with
        :meth:`~predictor.agent.ObsLayout.from_env`, and, for ``nearest``, its scene layout
        are used).
    model : IntentionModel, optional
        Needed by ``promp``.
    agent_kwargs : dict, optional
        Keyword arguments of the agent's class.
    rl_path : str, optional
        For ``rl``: a run folder saved by ``scripts/train_rl.py`` or its ``model.zip``
        (loaded with :func:`icub_collab_env.rl.load_policy`).
    rl_algo : str, optional
        For ``rl``: the run's algo name or SB3 class name, checked against its
        ``config.json`` (None: taken from it).

    Returns
    -------
    object
        An object with an SB3-style ``predict``.

    Raises
    ------
    ValueError
        For an unknown name, a missing model, a model whose tasks are not the env's
        targets, or an RL run trained on another env.
    """
    from .agent import ObsLayout, ProMPAgent
    from .references import (
        ExtrapolateAgent,
        HoldAgent,
        NearestAgent,
        OracleAgent,
        ProMPTrueDurationAgent,
    )

    kw = dict(agent_kwargs or {})
    u = cast("ICubCollabEnv", env.unwrapped)
    if name != "rl":
        kw.setdefault("max_hand_speed", float(u.max_hand_speed))
        # the observation indices from the env itself (ObsLayout's defaults are the fallback)
        kw.setdefault("layout", ObsLayout.from_env(env))
    if name in ("promp", "promp_true_duration"):
        if model is None:
            raise ValueError(f"agent {name!r} needs a fitted model (--model MODEL)")
        targets = list(task_spec(env).target_names)
        tasks = list(getattr(model, "tasks_", []))
        if sorted(tasks) != sorted(targets):
            env_id = env.spec.id if env.spec is not None else type(u).__name__
            raise ValueError(
                f"agent {name!r}: the model's tasks {tasks} are not the targets of {env_id} "
                f"{targets} (a model fitted on another task layout)"
            )
        kw.setdefault("max_hand_rot_speed", float(u.max_hand_rot_speed))
        if name == "promp_true_duration":
            return ProMPTrueDurationAgent(model, **kw)
        return ProMPAgent(model, **kw)
    if name == "oracle":
        kw.setdefault("max_hand_rot_speed", float(u.max_hand_rot_speed))
        return OracleAgent(**kw)
    if name == "hold":
        return HoldAgent(**kw)
    if name == "extrapolate":
        return ExtrapolateAgent(**kw)
    if name == "nearest":
        spec = task_spec(env)
        goals = dict(zip(spec.target_names, spec.goals, strict=True))
        return NearestAgent(goals, **kw)
    if name == "rl":
        if rl_path is None:
            raise ValueError(
                "agent 'rl' needs --model PATH: a run folder of scripts/train_rl.py "
                "or its model.zip"
            )
        # The policy was trained on wrapped (history) and normalised observations: the loader
        # rebuilds both from the raw observations that the loop passes to ``predict``.
        from icub_collab_env.rl import load_policy

        # refuses a policy trained on another env (its config.json names the env)
        return load_policy(rl_path, rl_algo, env_id=None if env.spec is None else env.spec.id)
    raise ValueError(f"unknown agent {name!r}; expected one of {AGENTS}")


def load_config(path: str | None, env_id: str) -> dict[str, Any]:
    """Read the YAML configuration of an env id (``scripts/configs/promp.yaml`` layout).

    Parameters
    ----------
    path : str or None
        YAML file keyed by env id; None gives an empty configuration.
    env_id : str
        The env id whose section is returned.

    Returns
    -------
    dict
        ``features``, ``model``, ``agent`` and ``references`` (missing keys filled with
        defaults: features ``["position"]``, empty dicts).

    Raises
    ------
    ValueError
        If the file is missing or has no section for ``env_id``.
    """
    cfg: dict[str, Any] = {}
    if path is not None:
        import yaml

        try:
            with open(path) as fh:
                data = yaml.safe_load(fh) or {}
        except OSError as exc:
            raise ValueError(
                f"expected a YAML config file keyed by env id, could not read {path} "
                f"({type(exc).__name__})"
            ) from exc
        if env_id not in data:
            known = [k for k in data if "/" in k]
            raise ValueError(f"{path} has no section for {env_id!r}; sections: {known}")
        cfg = dict(data[env_id])
    cfg.setdefault("features", ["position"])
    for key in ("model", "agent", "references"):
        cfg[key] = dict(cfg.get(key) or {})
    return cfg


def recognise_recordings(
    model: Any,
    dataset: Mapping[str, Sequence[Any]],
    fractions: Sequence[float],
    features: Sequence[str] = ("position",),
) -> list[dict[str, Any]]:
    """Recognition and end-point error of a model on recorded demonstrations (transfer check).

    Each recording of each task is observed up to a fraction of its samples (the 2017
    protocol: the first ``max(round(fraction * n), 2)`` of its ``n`` samples) and the model's
    MAP task and predicted end point are compared with the truth. A recording that this
    leaves with fewer than two samples to predict is skipped at that fraction and not
    counted in ``n_tests``.
    With a model fitted on env demonstrations and the recordings of ``../shared/seed-data``,
    this says whether the simulated person moves like the real ones.

    Parameters
    ----------
    model : IntentionModel
        A fitted model whose tasks are the dataset's task names.
    dataset : dict of str to sequence of predictor.io.Recording
        Recordings per task (``predictor.io.load_dataset``).
    fractions : sequence of float
        Observed fractions in (0, 1), distinct.
    features : sequence of str
        Model dimensions (``position`` and optionally ``wrench``).

    Returns
    -------
    list of dict
        Per fraction: ``observed``, ``n_tests``, ``recognition_pct``, ``endpoint_median_mm``
        and ``recognition_by_task_pct`` (the percentages and the median are None when no
        recording was tested at that fraction).

    Raises
    ------
    ValueError
        For tasks the model does not know, or fractions outside (0, 1) or repeated.
    """
    missing = [k for k in dataset if k not in model.tasks_]
    if missing:
        raise ValueError(f"tasks {missing} are not among the model's tasks {model.tasks_}")
    bad = [f for f in fractions if not 0.0 < float(f) < 1.0]
    if bad or len({float(f) for f in fractions}) != len(fractions):
        # 0 observes a 2-sample stub, 1 leaves nothing to predict (no test: empty rows)
        raise ValueError(
            f"observed fractions must be distinct and in (0, 1), got {list(fractions)}"
        )
    rows = []
    for frac in fractions:
        hits, ends = [], []
        by_task: dict[str, list[bool]] = {}
        for task, recs in dataset.items():
            for rec in recs:
                cols = [rec.position] + ([rec.wrench] if "wrench" in features else [])
                y = np.hstack(cols)
                n = max(int(round(frac * len(rec.time))), 2)
                if n >= len(rec.time) - 1:
                    continue
                pred = model.predict(rec.time[:n], y[:n])
                hits.append(pred.task == task)
                by_task.setdefault(task, []).append(pred.task == task)
                ends.append(float(np.linalg.norm(pred.goal_mean[:3] - rec.position[-1])))
        rows.append(
            {
                "observed": float(frac),
                "n_tests": len(hits),
                "recognition_pct": _r(100.0 * np.mean(hits), 1) if hits else None,
                "endpoint_median_mm": _r(1e3 * np.median(ends), 1) if ends else None,
                "recognition_by_task_pct": {
                    k: _r(100.0 * np.mean(v), 1) for k, v in by_task.items()
                },
            }
        )
    return rows
