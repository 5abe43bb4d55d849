"""Observation wrappers for reinforcement-learning baselines (issue 6).

The intended target is never observed: it lives in the guided part of the movement, which a
memoryless policy no longer sees after the person lets go. Three views of the same env (same
actions, release distribution, reward and success test):

- :class:`HistoryWrapper`: the raw observation plus a fixed-length window of the recent palm
  positions and velocities plus a summary of the guided part, frozen at the release (the
  palm displacement and velocity at the release, the release time, the onset time, the peak
  guided speed and the guided path length). A feed-forward policy can read the intent from it.
- no wrapper: the raw observation, the no-history lower bound (and the input of RecurrentPPO,
  whose LSTM has to build its own memory).
- :class:`GoalConditionedWrapper`: a ``GoalEnv``-style dict observation whose
  ``desired_goal`` is the **true** goal point of the intended target, read from the env's
  ``info``. It is an upper bound (the policy is told what the others must infer), trained with
  hindsight experience replay.

:class:`HistoryFeatures` computes the history features from the raw observations alone, so the
evaluation loop (which only passes raw observations to ``predict``) can rebuild exactly what
the policy saw in training (:mod:`icub_collab_env.rl`).
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING, Any, SupportsFloat, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv

__all__ = ["GoalConditionedWrapper", "HistoryFeatures", "HistoryWrapper"]

#: Indices of the raw v0 observation (the Observation Space table of ``ICubCollabEnv``).
PALM_POS = slice(14, 17)
PALM_VEL = slice(17, 20)
CONTACT = 26
TIME = 27

#: Displacement of the palm from its start (m) that marks the onset of the guided movement.
ONSET_THRESHOLD = 0.005

_POS_MAX = 1.5  # m, palm displacement bound (the palm box is 0.95 x 0.9 x 1.0 m)
_VEL_MAX = 5.0  # m/s, as the env's palm velocity bound
_TIME_MAX = 60.0  # s, as the env's time bound
_PATH_MAX = 10.0  # m


class HistoryFeatures:
    """Stateful history features of one episode, computed from raw observations.

    Features, in order (``n_features = 6 * window + 12``):

    ============================  =====  =========================================
    feature                       size   meaning
    ============================  =====  =========================================
    window of palm displacements  3 k    palm minus its position at the reset (m),
                                         now, ``stride`` steps ago, ... (k samples)
    window of palm velocities     3 k    palm velocity (m/s) at the same steps
    released                      1      1 once the contact flag has dropped
    displacement at release       3      palm displacement at the last guided step
    velocity at release           3      palm velocity at the last guided step
    release time                  1      time of the last guided step (s)
    time since release            1      0 while guided (s)
    onset time                    1      first time the displacement exceeds 5 mm
                                         (the current time before that) (s)
    peak guided speed             1      largest palm speed while guided (m/s)
    guided path length            1      palm path length while guided (m)
    ============================  =====  =========================================

    While the person guides, the release entries track the current step; at the release they
    freeze, so after it the policy still sees where the person was heading and how fast.

    Parameters
    ----------
    window : int
        Number of samples k in the window.
    stride : int
        Steps between window samples (10 ms each).
    """

    def __init__(self, window: int = 8, stride: int = 5):
        if int(window) < 1 or int(stride) < 1:
            raise ValueError(f"window and stride must be >= 1, got {window}, {stride}")
        self.window = int(window)
        self.stride = int(stride)
        self._buf: deque[NDArray[np.float64]] = deque(maxlen=(self.window - 1) * self.stride + 1)
        self._start = np.zeros(3)
        self._summary = np.zeros(12)

    @property
    def n_features(self) -> int:
        """Length of the feature vector."""
        return 6 * self.window + 12

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lower and upper bounds of the features (they are clipped to them).

        Returns
        -------
        low, high : numpy.ndarray, shape (n_features,)
        """
        k = self.window
        high = np.concatenate(
            [
                np.full(3 * k, _POS_MAX),
                np.full(3 * k, _VEL_MAX),
                [1.0],
                np.full(3, _POS_MAX),
                np.full(3, _VEL_MAX),
                [_TIME_MAX, _TIME_MAX, _TIME_MAX, _VEL_MAX * np.sqrt(3), _PATH_MAX],
            ]
        )
        low = -high
        low[6 * k] = 0.0
        low[6 * k + 7 :] = 0.0
        return low, high

    def reset(self, obs: ArrayLike) -> NDArray[np.float64]:
        """Start an episode from its first raw observation.

        Parameters
        ----------
        obs : numpy.ndarray, shape (31,) or (35,)
            Raw observation returned by ``env.reset``.

        Returns
        -------
        numpy.ndarray, shape (n_features,)
        """
        obs = np.asarray(obs, dtype=np.float64)
        self._start = obs[PALM_POS].copy()
        self._buf.clear()
        self._prev = obs[PALM_POS].copy()
        t = float(obs[TIME])
        # released, disp(3), vel(3), t_release, t_since, onset, peak speed, path length
        self._summary = np.zeros(12)
        self._summary[7] = t
        self._summary[9] = t
        self._onset = False
        self._released = bool(obs[CONTACT] < 0.5)
        self._summary[0] = float(self._released)
        entry = np.concatenate([np.zeros(3), obs[PALM_VEL]])
        for _ in range(self._buf.maxlen or 1):
            self._buf.append(entry)
        return self._features(obs)

    def update(self, obs: ArrayLike) -> NDArray[np.float64]:
        """Add the raw observation of a step.

        Parameters
        ----------
        obs : numpy.ndarray, shape (31,) or (35,)
            Raw observation returned by ``env.step``.

        Returns
        -------
        numpy.ndarray, shape (n_features,)
        """
        obs = np.asarray(obs, dtype=np.float64)
        pos, vel, t = obs[PALM_POS], obs[PALM_VEL], float(obs[TIME])
        disp = pos - self._start
        self._buf.append(np.concatenate([disp, vel]))
        s = self._summary
        if not self._released and obs[CONTACT] < 0.5:
            self._released = True
            s[0] = 1.0
        if self._released:
            s[8] = t - s[7]
        else:
            s[1:4] = disp
            s[4:7] = vel
            s[7] = t
            if not self._onset and np.linalg.norm(disp) > ONSET_THRESHOLD:
                self._onset = True
                s[9] = t
            s[10] = max(s[10], float(np.linalg.norm(vel)))
            s[11] += float(np.linalg.norm(pos - self._prev))
        if not self._onset:
            s[9] = t
        self._prev = pos.copy()
        return self._features(obs)

    def _features(self, obs: NDArray[np.float64]) -> NDArray[np.float64]:
        idx = range(len(self._buf) - 1, -1, -self.stride)
        samples = np.array([self._buf[i] for i in idx][: self.window])
        out = np.concatenate([samples[:, :3].ravel(), samples[:, 3:].ravel(), self._summary])
        low, high = self.bounds()
        return np.clip(out, low, high)


class HistoryWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Raw observation followed by :class:`HistoryFeatures` (float32).

    It records its constructor arguments (as Gymnasium's wrappers do), so the wrapped env's
    ``spec`` recreates it: ``gym.make(wrapped.spec)``.

    Parameters
    ----------
    env : gymnasium.Env
        An ``icub_collab_env`` env.
    window : int
        Samples in the window of recent palm displacements and velocities.
    stride : int
        Steps between window samples.
    """

    def __init__(self, env: gym.Env, window: int = 8, stride: int = 5):
        gym.utils.RecordConstructorArgs.__init__(self, window=window, stride=stride)
        gym.Wrapper.__init__(self, env)
        self.history = HistoryFeatures(window, stride)
        base = cast(spaces.Box, env.observation_space)
        lo, hi = self.history.bounds()
        self.observation_space = spaces.Box(
            np.concatenate([base.low, lo]).astype(np.float32),
            np.concatenate([base.high, hi]).astype(np.float32),
            dtype=np.float32,
        )

    def _obs(self, obs: NDArray[np.float64], feats: NDArray[np.float64]) -> NDArray[np.float32]:
        out = np.concatenate([obs, feats]).astype(np.float32)
        space = cast(spaces.Box, self.observation_space)  # set by __init__
        return np.clip(out, space.low, space.high)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset the env and the history.

        Parameters
        ----------
        seed : int, optional
            Seed of the env.
        options : dict, optional
            Reset options of the env.

        Returns
        -------
        observation, info
        """
        obs, info = self.env.reset(seed=seed, options=options)
        return self._obs(obs, self.history.reset(obs)), info

    def step(
        self, action: Any
    ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env and extend the history.

        Parameters
        ----------
        action : array-like, shape (3,) or (6,)
            The env's action.

        Returns
        -------
        observation, reward, terminated, truncated, info
        """
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._obs(obs, self.history.update(obs)), reward, terminated, truncated, info


class GoalConditionedWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """``GoalEnv``-style dict observation told the true goal: the HER upper bound.

    ``observation`` is the raw observation (float32), ``achieved_goal`` the palm position and
    ``desired_goal`` the intended target's goal point, ``info["target_position"]``: ground
    truth the other agents never see. The reward is recomputed by :meth:`compute_reward` so
    that hindsight relabelling is consistent with it:

    - ``"sparse"``: ``-1`` while the palm is farther than ``success_radius`` from the goal,
      else ``0``, so a step's reward is ``0`` exactly when ``info["is_success"]`` is true
      (the env's success test);
    - ``"dense"``: ``-distance`` (the env's ``reward_distance`` with weight 1, here also during
      the guided phase).

    It records its constructor arguments (as Gymnasium's wrappers do), so the wrapped env's
    ``spec`` recreates it: ``gym.make(wrapped.spec)``.

    Parameters
    ----------
    env : gymnasium.Env
        An ``icub_collab_env`` env of a position-only task (``heights``, ``FLT``).
    reward_type : {"sparse", "dense"}
        Reward of :meth:`compute_reward`.

    Raises
    ------
    ValueError
        For an unknown ``reward_type``, or an env whose task has an orientation goal
        (``sorting``): its success also needs the hand orientation, which the goal does not
        carry, so the sparse reward could not be ``0`` exactly when ``is_success`` is.
    """

    REWARD_TYPES = ("sparse", "dense")

    def __init__(self, env: gym.Env, reward_type: str = "sparse"):
        gym.utils.RecordConstructorArgs.__init__(self, reward_type=reward_type)
        gym.Wrapper.__init__(self, env)
        if reward_type not in self.REWARD_TYPES:
            raise ValueError(
                f"unknown reward_type {reward_type!r}; expected one of {self.REWARD_TYPES}"
            )
        unwrapped = cast("ICubCollabEnv", env.unwrapped)
        spec = getattr(unwrapped, "task_spec", None)
        if spec is not None and spec.use_orientation:
            raise ValueError(
                "GoalConditionedWrapper expects an env of a position-only task (heights, FLT), "
                f"got task {unwrapped.task!r}: its success also needs the hand orientation, "
                "which the position goal does not carry, so the sparse reward could not be 0 "
                "exactly when info['is_success'] is"
            )
        self.reward_type = reward_type
        self.success_radius = float(unwrapped.success_radius)
        base = cast(spaces.Box, env.observation_space)
        lo, hi = base.low[PALM_POS].astype(np.float32), base.high[PALM_POS].astype(np.float32)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(
                    base.low.astype(np.float32), base.high.astype(np.float32), dtype=np.float32
                ),
                "achieved_goal": spaces.Box(lo, hi, dtype=np.float32),
                "desired_goal": spaces.Box(lo, hi, dtype=np.float32),
            }
        )

    def _obs(self, obs: NDArray[np.float64], info: dict[str, Any]) -> dict[str, NDArray]:
        space = cast(spaces.Dict, self.observation_space)  # set by __init__
        return goal_observation(obs, info["target_position"], space)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[np.float32]], dict[str, Any]]:
        """Reset the env.

        Parameters
        ----------
        seed : int, optional
            Seed of the env.
        options : dict, optional
            Reset options of the env.

        Returns
        -------
        observation, info
        """
        obs, info = self.env.reset(seed=seed, options=options)
        return self._obs(obs, info), info

    def step(
        self, action: Any
    ) -> tuple[dict[str, NDArray[np.float32]], float, bool, bool, dict[str, Any]]:
        """Step the env; the reward is :meth:`compute_reward` of the new state.

        Parameters
        ----------
        action : array-like, shape (3,)
            The env's action.

        Returns
        -------
        observation, reward, terminated, truncated, info
        """
        obs, _, terminated, truncated, info = self.env.step(action)
        o = self._obs(obs, info)
        reward = float(self.compute_reward(o["achieved_goal"], o["desired_goal"], info))
        return o, reward, terminated, truncated, info

    def compute_reward(
        self, achieved_goal: NDArray, desired_goal: NDArray, info: Any
    ) -> NDArray[np.float32]:
        """Reward of reaching ``achieved_goal`` when ``desired_goal`` is wanted (vectorised).

        Parameters
        ----------
        achieved_goal, desired_goal : array-like, shape (3,) or (n, 3)
            Palm positions and goal points (m).
        info : dict or array of dict
            Unused (the reward depends on the goals only).

        Returns
        -------
        numpy.ndarray of float32, shape () or (n,)
        """
        d = np.linalg.norm(np.asarray(achieved_goal) - np.asarray(desired_goal), axis=-1)
        if self.reward_type == "sparse":
            return -(d > self.success_radius).astype(np.float32)
        return (-d).astype(np.float32)


def goal_observation(
    obs: NDArray[np.floating], goal: NDArray[np.floating], space: spaces.Dict
) -> dict[str, NDArray[np.float32]]:
    """Build the dict observation of :class:`GoalConditionedWrapper` (raw obs and a goal).

    Parameters
    ----------
    obs : numpy.ndarray, shape (31,) or (35,)
        Raw observation.
    goal : array-like, shape (3,)
        Goal point (m).
    space : gymnasium.spaces.Dict
        The wrapper's observation space (for the bounds).

    Returns
    -------
    dict of numpy.ndarray
    """
    obs = np.asarray(obs, dtype=np.float32)
    out = {
        "observation": obs,
        "achieved_goal": obs[PALM_POS].copy(),
        "desired_goal": np.asarray(goal, dtype=np.float32),
    }
    clipped = {}
    for k, v in out.items():
        box = cast(spaces.Box, space[k])
        clipped[k] = np.clip(v, box.low, box.high)
    return clipped
