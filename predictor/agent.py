"""The ProMP agent that finishes a reach the person started and then let go.

While the person guides the hand, :class:`ProMPAgent` feeds an
:class:`~predictor.online.IntentionPredictor` with every observed sample (hand position and the
observation's time stamp; optionally the wrist wrench and the hand orientation). When the
person lets go (the contact flag drops, or, optionally, the wrench says so), it commits to the
recognised task, or stalls when the predictor is still undecided and the agent is configured to
stall, and tracks the predicted continuation of the movement, time-scaled by the estimated
duration and started from the hand's current state, through the env's Cartesian action (the
same interface an RL policy uses): a proportional controller on the predicted path with the
path's velocity as feed-forward, saturated into [-1, 1].

The agent reads only the observation. It never receives ``info`` and so never sees the intended
target; the evaluation loop (:mod:`predictor.evaluation`) checks it with poisoned ``info``.

References
----------
.. [1] O. Dermy et al., "Prediction of intention during interaction with iCub with
   Probabilistic Movement Primitives", Frontiers in Robotics and AI 4:45, 2017.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .online import UNDECIDED, IntentionPredictor
from .quaternion import quat_error_world
from .recognition import IntentionModel, Prediction, Recognition

__all__ = [
    "END_POINTS",
    "FEATURES",
    "RELEASE_DETECTORS",
    "UNDECIDED_POLICIES",
    "ObsLayout",
    "ProMPAgent",
    "saturate",
    "sb3_predict",
    "track_path",
]

#: Observed quantities the agent can feed to the predictor, in model-dimension order.
FEATURES = ("position", "wrench", "quat")
#: What the agent does at the release when the predictor has not committed.
UNDECIDED_POLICIES = ("commit", "stall")
#: Where the executed continuation ends.
END_POINTS = ("predicted", "demos")
#: How the agent detects the release.
RELEASE_DETECTORS = ("contact", "wrench")


@dataclass(frozen=True)
class ObsLayout:
    """Named indices of the ``icub_collab_env`` v0 observation (its Observation Space table).

    The defaults are the rows of the table in the docstring of
    ``icub_collab_env.envs.collab_v0.ICubCollabEnv``:

    ============  ======  ===========================================
    field         index   row of the env's table
    ============  ======  ===========================================
    palm_pos      14-16   palm position (root frame, m)
    palm_vel      17-19   palm linear velocity (m/s)
    wrench        20-25   wrist force (N) and torque (N m)
    contact       26      contact flag (skin contact of the person)
    time          27      time since the start (s)
    palm_quat     31-34   palm quaternion w x y z (``sorting`` only)
    ============  ======  ===========================================

    These defaults are the fallback for plain arrays; with an env at hand, build the layout
    from the env's own named slices with :meth:`from_env` (the agents built by
    :func:`predictor.evaluation.make_agent` and the evaluation loop do). ``tests/agent`` checks
    the defaults against the env's internal state and against ``from_env``, so a change of the
    env's layout fails a test instead of silently feeding the wrong numbers.

    Parameters
    ----------
    palm_pos, palm_vel, wrench, palm_quat : slice
        Slices of the observation vector.
    contact, time : int
        Indices of the contact flag and of the time stamp.
    size : int
        Observation length without the orientation (31).
    size_with_quat : int
        Observation length with the palm quaternion (35, ``sorting``).
    """

    palm_pos: slice = field(default_factory=lambda: slice(14, 17))
    palm_vel: slice = field(default_factory=lambda: slice(17, 20))
    wrench: slice = field(default_factory=lambda: slice(20, 26))
    contact: int = 26
    time: int = 27
    palm_quat: slice = field(default_factory=lambda: slice(31, 35))
    size: int = 31
    size_with_quat: int = 35

    @classmethod
    def from_env(cls, env: Any) -> ObsLayout:
        """Layout read from an env's ``obs_slices`` (``icub_collab_env`` v0).

        Parameters
        ----------
        env : gymnasium.Env
            The env, wrapped or not (its ``unwrapped`` env must have ``obs_slices``, a mapping
            of field name to slice of the observation vector). Wrappers must pass the
            observation through unchanged.

        Returns
        -------
        ObsLayout
            ``palm_pos``, ``palm_vel``, ``wrench``, ``contact``, ``time`` and the sizes from the
            env; ``palm_quat`` too when the env observes it (``sorting``), otherwise the four
            elements after the observation, as in the defaults.

        Raises
        ------
        TypeError
            If the env has no ``obs_slices``.
        ValueError
            If a wrapper changed the observation's shape.
        """
        u = getattr(env, "unwrapped", env)
        slices = getattr(u, "obs_slices", None)
        if slices is None:
            raise TypeError(
                f"{type(u).__name__} has no obs_slices; use ObsLayout() for the v0 defaults"
            )
        size = max(sl.stop for name, sl in slices.items() if name != "palm_quat")
        quat = slices.get("palm_quat", slice(size, size + 4))
        space = getattr(env, "observation_space", None)
        n_obs = quat.stop if "palm_quat" in slices else size
        if space is not None and tuple(space.shape) != (n_obs,):
            raise ValueError(
                f"the env's observation has shape {space.shape}, but obs_slices describes "
                f"({n_obs},): a wrapper changed the observation"
            )
        return cls(
            palm_pos=slices["palm_pos"],
            palm_vel=slices["palm_vel"],
            wrench=slices["wrench"],
            contact=slices["contact"].start,
            time=slices["time"].start,
            palm_quat=quat,
            size=size,
            size_with_quat=quat.stop,
        )

    def check(self, obs: NDArray[np.float64]) -> bool:
        """Validate an observation's shape and say whether it carries the palm quaternion.

        Parameters
        ----------
        obs : numpy.ndarray, shape (31,) or (35,)
            One observation.

        Returns
        -------
        bool
            True for the 35-element layout (with the quaternion).

        Raises
        ------
        ValueError
            If the observation has another shape or is not finite.
        """
        if obs.shape not in ((self.size,), (self.size_with_quat,)):
            raise ValueError(
                f"expected one observation of shape ({self.size},) or ({self.size_with_quat},) "
                f"(icub_collab_env v0), got {obs.shape}"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError("the observation contains NaN or inf")
        return obs.shape[0] == self.size_with_quat


def _normalise(q: NDArray[np.float64]) -> NDArray[np.float64]:
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    return q / np.maximum(n, 1e-12)


def saturate(cmd: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scale a command into [-1, 1] without turning its direction.

    Parameters
    ----------
    cmd : numpy.ndarray, shape (n,)
        Command in action units.

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``cmd`` divided by its largest absolute component when that exceeds 1.
    """
    peak = float(np.max(np.abs(cmd))) if cmd.size else 0.0
    return cmd / peak if peak > 1.0 else cmd


def track_path(
    ref_t: NDArray[np.float64],
    ref_pos: NDArray[np.float64],
    ref_vel: NDArray[np.float64],
    t: float,
    palm: NDArray[np.float64],
    gain: float,
    max_speed: float,
) -> tuple[NDArray[np.float64], int]:
    """Cartesian action that follows a timed path: feed-forward velocity plus P on position.

    Parameters
    ----------
    ref_t : numpy.ndarray, shape (n,)
        Increasing time stamps of the path (s, the observation's clock).
    ref_pos, ref_vel : numpy.ndarray, shape (n, 3)
        Path positions (m) and velocities (m/s).
    t : float
        Current time (s).
    palm : numpy.ndarray, shape (3,)
        Measured palm position (m).
    gain : float
        Proportional gain (1/s).
    max_speed : float
        Speed (m/s) of action 1.

    Returns
    -------
    action : numpy.ndarray, shape (3,)
        ``(v_ref(t) + gain * (p_ref(t) - palm)) / max_speed`` saturated into [-1, 1]; after the
        path's end the reference is its last point with zero velocity.
    index : int
        End of the path segment that holds ``t``: the first path point after ``t`` (at least 1,
        so 1 before the path starts and ``k + 1`` at ``t = ref_t[k]``), or the last point
        (``n - 1``) from the path's end on or for a one-point path.
    """
    n = len(ref_t)
    if t >= ref_t[-1] or n == 1:
        p_des, v_ff, i = ref_pos[-1], np.zeros(3), n - 1
    else:
        i = int(np.searchsorted(ref_t, t, side="right"))
        i = min(max(i, 1), n - 1)
        w = (t - ref_t[i - 1]) / (ref_t[i] - ref_t[i - 1])
        w = min(max(w, 0.0), 1.0)
        p_des = (1 - w) * ref_pos[i - 1] + w * ref_pos[i]
        v_ff = (1 - w) * ref_vel[i - 1] + w * ref_vel[i]
    return saturate((v_ff + gain * (p_des - palm)) / max_speed), i


class _ActingPolicy(Protocol):
    def reset(self) -> None: ...

    def act(self, obs: NDArray[np.float64]) -> NDArray[np.float32]: ...


def sb3_predict(
    policy: _ActingPolicy,
    observation: ArrayLike,
    state: Any = None,
    episode_start: ArrayLike | None = None,
) -> tuple[NDArray[np.float32], Any]:
    """Stable-baselines3-style ``predict`` for a policy with ``reset()`` and ``act(obs)``.

    Parameters
    ----------
    policy : object with ``reset()`` and ``act(obs) -> action``
        A single-env agent (:class:`ProMPAgent`, the reference agents).
    observation : array-like, shape (n_obs,) or (1, n_obs)
        One observation, or a batch of one (as from a ``VecEnv``).
    state : any
        Returned unchanged (the agents have no recurrent state).
    episode_start : array-like of bool, optional
        When its first entry is true, the policy resets before acting.

    Returns
    -------
    action : numpy.ndarray of float32, shape (n_act,) or (1, n_act)
        Same batch layout as the observation.
    state : any
        ``state``, unchanged.

    Raises
    ------
    ValueError
        For a batch of more than one observation.
    """
    obs = np.asarray(observation, dtype=np.float64)
    batched = obs.ndim == 2
    if batched:
        if obs.shape[0] != 1:
            raise ValueError(
                f"{type(policy).__name__} drives one env: expected a batch of one observation, "
                f"got a batch of {obs.shape[0]}"
            )
        obs = obs[0]
    if episode_start is not None and bool(np.asarray(episode_start).ravel()[0]):
        policy.reset()
    action = policy.act(obs)
    return (action[None] if batched else action), state


class ProMPAgent:
    """Finish the human-initiated reach with the ProMP of the recognised task.

    Parameters
    ----------
    model : IntentionModel
        A fitted model whose tasks are the env's target names and whose dimensions are the
        ``features`` in order (3 per position, 6 for the wrench, 4 for the quaternion).
    threshold : float
        Task posterior the predictor needs to commit (see
        :class:`~predictor.online.IntentionPredictor`).
    undecided : {"commit", "stall"}
        At the release, with no task past ``threshold``: ``"commit"`` goes with the most
        probable task anyway; ``"stall"`` holds the hand where the person left it. A
        guidance that outlasts every training demonstration (the model's
        :meth:`~predictor.recognition.IntentionModel.longest_block`) leaves no duration to
        match: the agent stops feeding the predictor then and stalls at the release with
        either policy.
    features : sequence of {"position", "wrench", "quat"}
        Observed quantities fed to the predictor, in the model's dimension order.
    gain : float
        Proportional gain (1/s) on the position error to the predicted path.
    rot_gain : float
        Proportional gain (1/s) on the orientation error (6-D actions only).
    max_hand_speed : float
        Palm speed (m/s) of action 1: the env's ``max_hand_speed``.
    max_hand_rot_speed : float
        Palm angular speed (rad/s) of action 1: the env's ``max_hand_rot_speed``.
    n_points : int
        Points of the predicted continuation.
    recognise_every : int
        Run the recognition every this many guided samples (every sample is still added to
        the sufficient statistics); the last guided sample is always recognised. 1 recognises
        at every step, which costs about 2 ms per step with the default model.
    sticky : bool
        Passed to the predictor: keep an early decision (True) or decide on the latest
        posterior at the release (False).
    release : {"contact", "wrench"}
        Release detection: the contact flag (skin), or the wrist force alone (as the 2017
        robot could do without skin), see ``force_on`` and ``force_off``.
    force_on, force_off : float
        Wrench detector: the person holds once the wrist force has moved more than
        ``force_on`` N from its first value, and has let go when it stays within ``force_off``
        N of it for ``off_steps`` steps.
    off_steps : int
        Consecutive quiet steps of the wrench detector.
    duration_scale : float
        Multiplies the predicted remaining time (1 keeps the ProMP's time modulation).
    end_point : {"predicted", "demos"}
        Where the executed continuation ends: at the ProMP's predicted end point (the
        conditioned posterior's goal, i.e. where this person would have stopped), or at the
        mean end point of the task's demonstrations (``goal_points``): the targets are fixed
        objects, and the demonstrations show where they are. With ``"demos"`` the predicted
        path is bent toward that point along a minimum-jerk ramp (a via-point at phase 1).
    goal_points : mapping of str to array-like of shape (3,), optional
        Mean demonstrated end point (root frame, m) per task; needed by ``end_point="demos"``
        (``scripts/fit_promps.py`` stores them in the model's ``.json`` description).
    layout : ObsLayout, optional
        Observation layout (default the env's v0 layout).
    temperature : float
        Posterior temperature of the predictor's commit rule (see
        :class:`~predictor.online.IntentionPredictor` and
        :func:`predictor.calibration.fit_temperature`); with ``undecided="stall"`` it sets
        how often the agent stalls instead of going for an uncertain target.

    Attributes
    ----------
    phase : {"guided", "tracking", "stalled"}
        Current phase of the agent.
    task_ : str or None
        The task executed after the release (None before it and when stalled).
    prediction_ : Prediction or None
        The continuation computed at the release.
    release_time_ : float or None
        Time (s, the observation's clock) at which the release was detected.
    recognition_ : Recognition or None
        Task posterior at the release.

    Examples
    --------
    >>> agent = ProMPAgent(model)  # doctest: +SKIP
    >>> obs, info = env.reset(seed=0)  # doctest: +SKIP
    >>> agent.reset()  # doctest: +SKIP
    >>> action, _ = agent.predict(obs, deterministic=True)  # doctest: +SKIP
    """

    def __init__(
        self,
        model: IntentionModel,
        threshold: float = 0.9,
        undecided: str = "commit",
        features: Sequence[str] = ("position",),
        gain: float = 10.0,
        rot_gain: float = 5.0,
        max_hand_speed: float = 0.5,
        max_hand_rot_speed: float = 2.0,
        n_points: int = 100,
        recognise_every: int = 10,
        sticky: bool = False,
        release: str = "contact",
        force_on: float = 1.0,
        force_off: float = 0.3,
        off_steps: int = 5,
        duration_scale: float = 1.0,
        end_point: str = "predicted",
        goal_points: Mapping[str, ArrayLike] | None = None,
        layout: ObsLayout | None = None,
        temperature: float = 1.0,
    ) -> None:
        if undecided not in UNDECIDED_POLICIES:
            raise ValueError(f"undecided must be one of {UNDECIDED_POLICIES}, got {undecided!r}")
        if release not in RELEASE_DETECTORS:
            raise ValueError(f"release must be one of {RELEASE_DETECTORS}, got {release!r}")
        features = tuple(features)
        bad = [f for f in features if f not in FEATURES]
        if bad or not features or features[0] != "position" or len(set(features)) != len(features):
            raise ValueError(
                f"features must start with 'position' and be distinct names from {FEATURES}, "
                f"got {features}"
            )
        widths = {"position": 3, "wrench": 6, "quat": 4}
        n_dims = sum(widths[f] for f in features)
        if not isinstance(model, IntentionModel):
            raise TypeError(f"model must be a fitted IntentionModel, got {type(model).__name__}")
        model._check_fitted()
        if model.n_dims_ != n_dims:
            raise ValueError(
                f"features {features} give {n_dims} dimensions but the model has {model.n_dims_}"
            )
        for name, value in (("gain", gain), ("max_hand_speed", max_hand_speed)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if int(recognise_every) < 1 or int(n_points) < 2:
            raise ValueError(
                f"recognise_every must be >= 1 and n_points >= 2, got {recognise_every}, {n_points}"
            )
        if end_point not in END_POINTS:
            raise ValueError(f"end_point must be one of {END_POINTS}, got {end_point!r}")
        if end_point == "demos":
            missing = [k for k in model.tasks_ if goal_points is None or k not in goal_points]
            if missing:
                raise ValueError(
                    f"end_point='demos' needs goal_points for every task; missing {missing}"
                )
        if not duration_scale > 0:
            raise ValueError(f"duration_scale must be > 0, got {duration_scale!r}")
        self.model = model
        self.threshold = float(threshold)
        self.undecided = undecided
        self.features = features
        self.gain = float(gain)
        self.rot_gain = float(rot_gain)
        self.max_hand_speed = float(max_hand_speed)
        self.max_hand_rot_speed = float(max_hand_rot_speed)
        self.n_points = int(n_points)
        self.recognise_every = int(recognise_every)
        self.sticky = bool(sticky)
        self.release = release
        self.force_on = float(force_on)
        self.force_off = float(force_off)
        self.off_steps = int(off_steps)
        self.duration_scale = float(duration_scale)
        self.end_point = end_point
        self.goal_points = (
            None
            if goal_points is None
            else {k: np.asarray(v, dtype=float).reshape(3) for k, v in goal_points.items()}
        )
        self.layout = ObsLayout() if layout is None else layout
        offsets, start = {}, 0
        for f in features:
            offsets[f] = slice(start, start + widths[f])
            start += widths[f]
        self._offsets = offsets
        self.predictor = IntentionPredictor(
            model, threshold=self.threshold, sticky=self.sticky, temperature=temperature
        )
        self.temperature = self.predictor.temperature
        self.reset()

    # ------------------------------------------------------------------ episode
    def reset(self) -> None:
        """Forget the current episode (call after ``env.reset``)."""
        self.predictor.reset()
        self.phase = "guided"
        self.task_: str | None = None
        self.prediction_: Prediction | None = None
        self.recognition_: Recognition | None = None
        self.release_time_: float | None = None
        self._n_guided = 0
        self._too_long = False
        self._last_t = -np.inf
        self._f0: NDArray[np.float64] | None = None
        self._armed = False
        self._quiet = 0
        self._ref_t: NDArray[np.float64] | None = None
        self._times: list[float] = []
        self._samples: list[NDArray[np.float64]] = []

    def _sample(self, obs: NDArray[np.float64]) -> NDArray[np.float64]:
        lay = self.layout
        parts = []
        for f in self.features:
            if f == "position":
                parts.append(obs[lay.palm_pos])
            elif f == "wrench":
                parts.append(obs[lay.wrench])
            else:
                if obs.shape[0] < lay.size_with_quat:
                    raise ValueError("feature 'quat' needs the 35-element observation (sorting)")
                parts.append(obs[lay.palm_quat])
        return np.concatenate(parts)

    def _released(self, obs: NDArray[np.float64]) -> bool:
        lay = self.layout
        if self.release == "contact":
            return obs[lay.contact] < 0.5
        force = obs[lay.wrench][:3]
        if self._f0 is None:
            self._f0 = force.copy()
        dev = float(np.linalg.norm(force - self._f0))
        if not self._armed:
            self._armed = dev > self.force_on
            return False
        self._quiet = self._quiet + 1 if dev < self.force_off else 0
        return self._quiet >= self.off_steps

    def act(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Return the action for one observation.

        Parameters
        ----------
        obs : array-like, shape (31,) or (35,)
            The env's observation (see :class:`ObsLayout`).

        Returns
        -------
        numpy.ndarray of float32, shape (3,) or (6,)
            Palm velocity command in [-1, 1] (plus the angular velocity command for the
            35-element observation). Zero while the person guides the hand.
        """
        obs = np.asarray(obs, dtype=np.float64)
        has_quat = self.layout.check(obs)
        n_act = 6 if has_quat else 3
        t = float(obs[self.layout.time])
        if self.phase == "guided":
            released = self._released(obs)
            if t > self._last_t:
                self._last_t = t
                y = self._sample(obs)
                self._times.append(t)
                self._samples.append(y)
                self._n_guided += 1
                if self._too_long or not self.predictor.accepts(t):
                    self._too_long = True  # longer than any demonstration: stall (_decide)
                elif released or self._n_guided % self.recognise_every == 0:
                    state = self.predictor.update(t, y)
                    self.recognition_ = state.recognition
                else:
                    self.predictor.add(t, y)
            elif released and not self._too_long:
                # a release that repeats the last time stamp: the last guided sample may have
                # been only added, so recognise now (the last guided sample is always recognised)
                self.recognition_ = self.predictor.recognise().recognition
            if not released:
                return np.zeros(n_act, dtype=np.float32)
            self._on_release(obs, t)
        if self.phase == "stalled":
            return np.zeros(n_act, dtype=np.float32)
        return self._track(obs, t, n_act)

    def _decide(self) -> tuple[str | None, Prediction | None]:
        """Task to execute and its predicted continuation at the release (None: stall)."""
        if self._too_long:
            return None, None
        if self.recognition_ is None:  # released before the first sample was recognised
            self.recognition_ = self.model.recognise_from_stats(
                self.predictor.stats(), self.predictor.dims
            )
        decision = self.predictor.decision
        if decision == UNDECIDED:
            if self.undecided == "stall":
                return None, None
            decision = self.recognition_.map_task
        return decision, self.predictor.predict(self.n_points, task=decision)

    def _on_release(self, obs: NDArray[np.float64], t: float) -> None:
        self.release_time_ = t
        decision, pred = self._decide()
        if decision is None:
            self.phase = "stalled"
            return
        assert pred is not None  # _decide predicts whenever it decides
        self.task_ = decision
        self.prediction_ = pred
        times = np.asarray(pred.times, dtype=float)
        mean = np.asarray(pred.mean, dtype=float)
        # the continuation starts from the hand's current state: the gap between the predicted
        # and the measured state at the release fades out linearly along the continuation
        span = max(float(times[-1] - times[0]), 1e-9)
        fade = 1.0 - (times - times[0]) / span
        pos = mean[:, self._offsets["position"]]
        pos = pos + fade[:, None] * (obs[self.layout.palm_pos] - pos[0])
        if self.end_point == "demos":
            tau = 1.0 - fade
            ramp = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
            # __init__ checked that end_point="demos" comes with goal_points
            goal_points = cast("dict[str, NDArray[np.float64]]", self.goal_points)
            pos = pos + ramp[:, None] * (goal_points[decision] - pos[-1])
        # time-scaled by the estimated duration; duration_scale stretches the remaining time
        ref_t = t + (times - times[0]) * self.duration_scale
        self._ref_t = ref_t
        self._ref_pos = pos
        if len(ref_t) > 1 and ref_t[-1] > ref_t[0]:
            self._ref_vel = np.gradient(pos, ref_t, axis=0)
        else:  # no time left (a told duration that ends at the release): hold the last point
            self._ref_vel = np.zeros_like(pos)
        self._ref_vel[-1] = 0.0
        if "quat" in self._offsets:
            q = _normalise(mean[:, self._offsets["quat"]])
            # hemisphere consistency along the path
            for i in range(1, len(q)):
                if q[i] @ q[i - 1] < 0:
                    q[i] = -q[i]
            self._ref_quat: NDArray[np.float64] | None = q
        else:
            self._ref_quat = None
        self.phase = "tracking"

    def _track(self, obs: NDArray[np.float64], t: float, n_act: int) -> NDArray[np.float32]:
        lay = self.layout
        assert self._ref_t is not None  # planned by _on_release before the tracking phase
        action = np.zeros(n_act)
        action[:3], i = track_path(
            self._ref_t,
            self._ref_pos,
            self._ref_vel,
            t,
            obs[lay.palm_pos],
            self.gain,
            self.max_hand_speed,
        )
        if n_act == 6 and self._ref_quat is not None:
            q_des = self._ref_quat[i]
            omega = self.rot_gain * quat_error_world(q_des, obs[lay.palm_quat])
            action[3:] = saturate(omega / self.max_hand_rot_speed)
        return action.astype(np.float32)

    # ------------------------------------------------------------------ SB3 interface
    def predict(
        self,
        observation: ArrayLike,
        state: Any = None,
        episode_start: ArrayLike | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """Stable-baselines3-style policy call.

        Parameters
        ----------
        observation : array-like, shape (31,) / (35,) or (1, 31) / (1, 35)
            One observation (a batch of one is accepted, as from a ``VecEnv``).
        state : any
            Unused (no recurrent state); returned unchanged.
        episode_start : array-like of bool, optional
            When true (for the single env), the agent resets before acting.
        deterministic : bool
            Ignored: the agent is deterministic.

        Returns
        -------
        action : numpy.ndarray of float32, shape (3,) / (6,) or (1, 3) / (1, 6)
            Same batch layout as the observation.
        state : any
            ``state``, unchanged.
        """
        return sb3_predict(self, observation, state, episode_start)

    # ------------------------------------------------------------------ diagnostics
    @property
    def reference_(self) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """The tracked path after the release: times (n,) and positions (n, 3), or None."""
        if self._ref_t is None:
            return None
        return self._ref_t.copy(), self._ref_pos.copy()

    @property
    def stalled(self) -> bool:
        """Whether the agent stalled at the release.

        It stalls when undecided with ``undecided="stall"``, and after a guidance longer than
        the model's longest block.
        """
        return self.phase == "stalled"

    @property
    def chosen_task(self) -> str | None:
        """Task the agent executes (None before the release and when stalled)."""
        return self.task_
