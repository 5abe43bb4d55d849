"""Reference agents for the ProMP agent's evaluation: oracle, hold, extrapolate, nearest.

All of them act like :class:`~predictor.agent.ProMPAgent`: zero actions while the person guides
the hand, then, from the release on (the contact flag drops), a Cartesian palm command in
[-1, 1] through the same action interface, with the stable-baselines3-style
``predict(obs, state=None, episode_start=None, deterministic=True)``.

- :class:`OracleAgent` knows the intended target: it is **the only agent that reads** ``info``
  (``info["target_position"]``, through :meth:`OracleAgent.observe_info`, which the evaluation
  loop calls only for agents with ``uses_info = True``). It makes a minimum-jerk reach to the
  target's goal point from the release state. It is the ceiling, not a competitor.
- :class:`HoldAgent` stops where the person let go.
- :class:`ExtrapolateAgent` continues the release velocity for a fixed horizon, then stops.
- :class:`ProMPTrueDurationAgent` is the ProMP agent told the person's true movement duration
  (it reads ``info`` too): the ceiling of the ProMP agent when the duration is known.
- :class:`NearestAgent` heads to the target whose direction from the hand is closest to the
  direction of motion at the release. It knows where the targets are (the scene layout, as
  the robot does) but not which one the person meant.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .agent import (
    ObsLayout,
    ProMPAgent,
    quat_error_world,
    saturate,
    sb3_predict,
    track_path,
)
from .duration import detect_onset

__all__ = [
    "REFERENCE_AGENTS",
    "ExtrapolateAgent",
    "HoldAgent",
    "NearestAgent",
    "OracleAgent",
    "ProMPTrueDurationAgent",
    "ReleaseAgent",
    "min_jerk_path",
]

#: Times (n,), positions (n, 3) and velocities (n, 3) of a planned path.
_TimedPath = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def min_jerk_path(
    start: NDArray[np.float64], goal: NDArray[np.float64], t0: float, duration: float, n: int = 100
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Minimum-jerk straight path from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : numpy.ndarray, shape (3,)
        End points (m).
    t0 : float
        Start time (s).
    duration : float
        Duration (s), > 0.
    n : int
        Number of samples.

    Returns
    -------
    times : numpy.ndarray, shape (n,)
    pos : numpy.ndarray, shape (n, 3)
    vel : numpy.ndarray, shape (n, 3)

    References
    ----------
    .. [1] T. Flash and N. Hogan, "The coordination of arm movements", J. Neurosci. 5, 1985.
    """
    tau = np.linspace(0.0, 1.0, n)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / duration
    delta = np.asarray(goal, float) - np.asarray(start, float)
    return t0 + tau * duration, start + s[:, None] * delta, ds[:, None] * delta


def reach_duration(distance: float, max_speed: float, speed_fraction: float = 0.8) -> float:
    """Duration (s) of a minimum-jerk reach whose peak speed is a fraction of the maximum.

    Parameters
    ----------
    distance : float
        Reach distance (m).
    max_speed : float
        Palm speed (m/s) of action 1.
    speed_fraction : float
        Peak speed as a fraction of ``max_speed``.

    Returns
    -------
    float
        ``max(0.3, 1.875 * distance / (speed_fraction * max_speed))``: the minimum-jerk peak
        speed is 1.875 distance / duration.
    """
    return max(0.3, 1.875 * distance / (speed_fraction * max_speed))


class ReleaseAgent:
    """Base class: zero actions while guided; :meth:`plan` at the release; then :meth:`command`.

    Parameters
    ----------
    max_hand_speed : float
        Palm speed (m/s) of action 1: the env's ``max_hand_speed``.
    gain : float
        Proportional gain (1/s) of the path tracking.
    layout : ObsLayout, optional
        Observation layout (default the env's v0 layout).
    """

    #: Whether the evaluation loop passes ``info`` to :meth:`observe_info`.
    uses_info = False

    def __init__(
        self, max_hand_speed: float = 0.5, gain: float = 10.0, layout: ObsLayout | None = None
    ) -> None:
        if not max_hand_speed > 0 or not gain > 0:
            raise ValueError(
                f"max_hand_speed and gain must be > 0, got {max_hand_speed!r}, {gain!r}"
            )
        self.max_hand_speed = float(max_hand_speed)
        self.gain = float(gain)
        self.layout = ObsLayout() if layout is None else layout
        self.reset()

    def reset(self) -> None:
        """Forget the current episode."""
        self.phase = "guided"
        self.release_time_: float | None = None
        self.task_: str | None = None
        self._path: _TimedPath | None = None

    @property
    def chosen_task(self) -> str | None:
        """Target the agent heads to (None if it does not choose one)."""
        return self.task_

    @property
    def stalled(self) -> bool:
        """Reference agents never stall."""
        return False

    def plan(self, obs: NDArray[np.float64], t: float) -> None:
        """Decide what to do at the release (override)."""

    def command(self, obs: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """Palm command (3,) in [-1, 1] after the release (default: follow the planned path)."""
        if self._path is None:
            return np.zeros(3)
        cmd, _ = track_path(
            *self._path, t, obs[self.layout.palm_pos], self.gain, self.max_hand_speed
        )
        return cmd

    def act(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Return the action for one observation.

        Parameters
        ----------
        obs : array-like, shape (31,) or (35,)
            The env's observation.

        Returns
        -------
        numpy.ndarray of float32, shape (3,) or (6,)
        """
        obs = np.asarray(obs, dtype=np.float64)
        n_act = 6 if self.layout.check(obs) else 3
        t = float(obs[self.layout.time])
        action = np.zeros(n_act)
        if self.phase == "guided":
            if obs[self.layout.contact] >= 0.5:
                return action.astype(np.float32)
            self.phase = "autonomous"
            self.release_time_ = t
            self.plan(obs, t)
        action[:3] = self.command(obs, t)
        if n_act == 6:
            action[3:] = self.orientation_command(obs, t)
        return action.astype(np.float32)

    def orientation_command(self, obs: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """Palm angular velocity command (3,) in [-1, 1] after the release (default: hold)."""
        return np.zeros(3)

    def predict(
        self,
        observation: ArrayLike,
        state: Any = None,
        episode_start: ArrayLike | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """Stable-baselines3-style policy call (see :meth:`predictor.agent.ProMPAgent.predict`).

        Parameters
        ----------
        observation : array-like, shape (31,) / (35,) or (1, 31) / (1, 35)
            One observation.
        state : any
            Returned unchanged.
        episode_start : array-like of bool, optional
            Reset before acting when true.
        deterministic : bool
            Ignored.

        Returns
        -------
        action : numpy.ndarray of float32
        state : any
        """
        return sb3_predict(self, observation, state, episode_start)


class HoldAgent(ReleaseAgent):
    """Stop at the release: the palm reference stays where the person left the hand."""

    def command(self, obs: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """Zero velocity command."""
        return np.zeros(3)


class ExtrapolateAgent(ReleaseAgent):
    """Continue the release velocity for ``horizon`` seconds, then stop.

    Parameters
    ----------
    horizon : float
        How long (s) the release velocity is kept.
    **kwargs
        See :class:`ReleaseAgent`.
    """

    def __init__(self, horizon: float = 0.5, **kwargs: Any) -> None:
        if not horizon >= 0:
            raise ValueError(f"horizon must be >= 0 s, got {horizon!r}")
        self.horizon = float(horizon)
        super().__init__(**kwargs)

    def plan(self, obs: NDArray[np.float64], t: float) -> None:
        """Store the release position and velocity as a straight constant-speed path."""
        p0 = obs[self.layout.palm_pos].copy()
        v0 = obs[self.layout.palm_vel].copy()
        # the commanded speed is limited by the action range
        speed = float(np.linalg.norm(v0))
        if speed > self.max_hand_speed:
            v0 *= self.max_hand_speed / speed
        times = np.array([t, t + self.horizon, t + self.horizon + 1e-3])
        pos = np.stack([p0, p0 + v0 * self.horizon, p0 + v0 * self.horizon])
        vel = np.stack([v0, v0, np.zeros(3)])
        self._path = (times, pos, vel)


class OracleAgent(ReleaseAgent):
    """Knows the intended target: minimum-jerk reach to its goal point from the release state.

    The only agent that reads ``info`` (``info["target_position"]``, the goal the env scores
    against, ``info["target_name"]`` and, for ``sorting``, ``info["target_quat"]``, toward which
    it turns the palm). It is a ceiling for the others, not a competitor.

    Parameters
    ----------
    speed_fraction : float
        Peak speed of the reach as a fraction of ``max_hand_speed``.
    rot_gain : float
        Proportional gain (1/s) on the error to the goal orientation (``sorting`` only).
    max_hand_rot_speed : float
        Palm angular speed (rad/s) of action 1: the env's ``max_hand_rot_speed``.
    **kwargs
        See :class:`ReleaseAgent`.
    """

    uses_info = True

    def __init__(
        self,
        speed_fraction: float = 0.8,
        rot_gain: float = 5.0,
        max_hand_rot_speed: float = 2.0,
        **kwargs: Any,
    ) -> None:
        self.speed_fraction = float(speed_fraction)
        self.rot_gain = float(rot_gain)
        self.max_hand_rot_speed = float(max_hand_rot_speed)
        self._goal: NDArray[np.float64] | None = None
        self._goal_quat: NDArray[np.float64] | None = None
        self._goal_name: str | None = None
        super().__init__(**kwargs)

    def orientation_command(self, obs: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """Turn the palm toward the true goal orientation (``sorting``)."""
        if self._goal_quat is None:
            return np.zeros(3)
        err = quat_error_world(self._goal_quat, obs[self.layout.palm_quat])
        return saturate(self.rot_gain * err / self.max_hand_rot_speed)

    def observe_info(self, info: Mapping[str, Any]) -> None:
        """Read the true target from ``info`` (called by the evaluation loop).

        Parameters
        ----------
        info : mapping
            The env's ``info`` after ``reset`` or ``step``.
        """
        self._goal = np.asarray(info["target_position"], dtype=float).copy()
        self._goal_name = str(info["target_name"])
        if "target_quat" in info:
            self._goal_quat = np.asarray(info["target_quat"], dtype=float).copy()

    def plan(self, obs: NDArray[np.float64], t: float) -> None:
        """Plan the minimum-jerk reach to the true goal."""
        if self._goal is None:
            raise RuntimeError("OracleAgent needs observe_info(info) before the release")
        p0 = obs[self.layout.palm_pos].copy()
        dur = reach_duration(
            float(np.linalg.norm(self._goal - p0)), self.max_hand_speed, self.speed_fraction
        )
        self._path = min_jerk_path(p0, self._goal, t, dur)
        self.task_ = self._goal_name


class NearestAgent(ReleaseAgent):
    """Head to the target closest to the direction of motion at the release.

    Parameters
    ----------
    targets : mapping of str to array-like of shape (3,)
        Goal point of every target (the scene layout; for the env,
        ``icub_collab_env.tasks.TASKS[task]`` names and goals).
    speed_fraction : float
        Peak speed of the reach as a fraction of ``max_hand_speed``.
    min_speed : float
        Below this release speed (m/s) the direction is the displacement since the start.
    **kwargs
        See :class:`ReleaseAgent`.
    """

    def __init__(
        self,
        targets: Mapping[str, ArrayLike],
        speed_fraction: float = 0.8,
        min_speed: float = 0.02,
        **kwargs: Any,
    ) -> None:
        if len(targets) == 0:
            raise ValueError("targets must name at least one target, got none")
        self.targets = {k: np.asarray(v, dtype=float).reshape(3) for k, v in targets.items()}
        self.speed_fraction = float(speed_fraction)
        self.min_speed = float(min_speed)
        super().__init__(**kwargs)

    def reset(self) -> None:
        """Forget the current episode."""
        super().reset()
        self._start: NDArray[np.float64] | None = None

    def act(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Return the action for one observation (remembers the start point)."""
        obs = np.asarray(obs, dtype=np.float64)
        if self._start is None:
            self.layout.check(obs)
            self._start = obs[self.layout.palm_pos].copy()
        return super().act(obs)

    def plan(self, obs: NDArray[np.float64], t: float) -> None:
        """Pick the target best aligned with the motion and plan a minimum-jerk reach."""
        p0 = obs[self.layout.palm_pos].copy()
        v = obs[self.layout.palm_vel].copy()
        if np.linalg.norm(v) < self.min_speed:
            v = p0 - cast("NDArray[np.float64]", self._start)  # set by act before it plans
        best: str | None = None
        best_cos = -np.inf
        for name, goal in self.targets.items():
            d = goal - p0
            c = float(d @ v) / max(float(np.linalg.norm(d) * np.linalg.norm(v)), 1e-12)
            if c > best_cos:
                best, best_cos = name, c
        if best is None:  # every alignment is NaN
            raise ValueError(
                "nearest needs a finite palm position and velocity to align the motion with the "
                f"targets, got position {p0} and motion direction {v}"
            )
        goal = self.targets[best]
        dur = reach_duration(
            float(np.linalg.norm(goal - p0)), self.max_hand_speed, self.speed_fraction
        )
        self._path = min_jerk_path(p0, goal, t, dur)
        self.task_ = best


#: Names of the reference agents, in table order.
REFERENCE_AGENTS = ("oracle", "hold", "extrapolate", "nearest")


class ProMPTrueDurationAgent(ProMPAgent):
    """The ProMP agent told the true movement duration: a ceiling, not a competitor.

    Identical to :class:`~predictor.agent.ProMPAgent` except at the release, where the task is
    recognised and the continuation predicted with the duration fixed to the person's actual
    one (from ``info["movement_end_time"]``, the end of the person's planned movement, plus
    the settling time the demonstrations were recorded with, minus the detected onset) instead
    of the estimated one. It reads ``info`` (``uses_info = True``), like the oracle, and shows
    how much of the ProMP agent's gap to the oracle is the duration estimate. The model is told
    the duration by :meth:`~predictor.recognition.IntentionModel.with_known_duration`; by
    default the tasks are then compared by their likelihood at it alone (``duration_prior``
    adds the density of the duration under each task's prior, which lowers this reference on
    the v3 envs, docs/agent.md, "The true-duration reference with the duration prior"). For a
    model whose duration ends at the arrival (``arrival_threshold``), the onset-to-end time is
    turned into that duration for the intended target (``info["target_name"]``) by
    :meth:`~predictor.recognition.IntentionModel.duration_of_span`.

    Parameters
    ----------
    model : IntentionModel
        The fitted model.
    settle_s : float
        Time (s) the demonstrations go on after the planned movement ends
        (``icub_collab_env.faithfulness.SETTLE_S``).
    duration_prior : bool
        Compare the tasks by ``p(y | T, task) p(T | task)`` instead of ``p(y | T, task)``.
    **kwargs
        See :class:`~predictor.agent.ProMPAgent`.
    """

    uses_info = True

    def __init__(
        self, model: Any, settle_s: float = 0.1, duration_prior: bool = False, **kwargs: Any
    ) -> None:
        self.settle_s = float(settle_s)
        self.duration_prior = bool(duration_prior)
        self._end_time: float | None = None
        self._target: str | None = None
        super().__init__(model, **kwargs)

    def observe_info(self, info: Mapping[str, Any]) -> None:
        """Read the end time of the person's planned movement.

        Parameters
        ----------
        info : mapping
            The env's ``info``.
        """
        self._end_time = float(info["movement_end_time"])
        self._target = info.get("target_name")

    def _decide(self) -> tuple[str | None, Any]:
        if self._end_time is None:
            raise RuntimeError("ProMPTrueDurationAgent needs observe_info(info) before the release")
        t = np.asarray(self._times)
        y = np.asarray(self._samples)
        m = self.model
        onset = 0.0
        if m.onset_threshold is not None:
            od = [d for d in m.onset_dims if d < y.shape[1]]
            found = detect_onset(t - t[0], y[:, od], m.onset_threshold)
            onset = 0.0 if found is None else found
        total = m.duration_of_span(self._target, self._end_time + self.settle_s - t[0] - onset)
        true = max(total, float(t[-1] - t[0] - onset), 0.05)
        told = m.with_known_duration(true, duration_prior=self.duration_prior)
        pred = told.predict(t, y, n_points=self.n_points)
        self.recognition_ = pred.recognition
        return pred.task, pred
