"""``HistoryFeatures`` bounds against the env's observation bounds (the wrapper's docstring:
the features are clipped to ``bounds()``, so a bound below what the env can report would hide
it from the policy)."""

import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv
from icub_collab_env.wrappers import HistoryFeatures, HistoryWrapper


def test_peak_guided_speed_is_not_clipped_below_the_largest_observable_speed():
    env = ICubCollabEnv(task="heights")
    sl = env.obs_slices
    vel_high = env.observation_space.high[sl["palm_vel"]]
    features = HistoryFeatures(window=2, stride=1)
    low, high = features.bounds()
    peak = 6 * features.window + 10  # the peak guided speed entry (feature table)
    assert high[peak] == pytest.approx(np.linalg.norm(vel_high)) and low[peak] == 0.0
    obs, _ = env.reset(seed=0, options={"full_demo": True})
    features.reset(obs)
    fast = obs.copy()
    fast[sl["palm_vel"]] = 0.8 * vel_high  # every axis within its bound, 6.9 m/s in all
    fast[sl["time"]] = 0.01
    out = features.update(fast)
    assert out[peak] == pytest.approx(np.linalg.norm(fast[sl["palm_vel"]]))
    assert np.all((low <= out) & (out <= high))


def test_onset_time_is_the_current_time_until_the_palm_moves_from_the_first_observation():
    """Feature table: onset time is "the current time before" the 5 mm onset, and the release
    time tracks the current step while guided, from the first observation on."""
    env = ICubCollabEnv(task="heights")
    sl = env.obs_slices
    obs, _ = env.reset(seed=0, options={"full_demo": True})
    features = HistoryFeatures(window=2, stride=1)
    k = 6 * features.window
    late = obs.copy()
    late[sl["time"]] = 0.5  # a history started from a later observation of the episode
    out = features.reset(late)
    assert out[k] == 0.0  # not released
    assert (out[k + 7], out[k + 8], out[k + 9]) == (0.5, 0.0, 0.5)
    late[sl["time"]] = 0.51
    out = features.update(late)
    assert (out[k + 7], out[k + 8], out[k + 9]) == (0.51, 0.0, 0.51)


def test_default_history_is_docs_rl_md_window_8_stride_5_with_the_envs_velocity_bound():
    """docs/rl.md: 60 numbers appended to the raw 31-vector with the default window=8,
    stride=5; the velocity entries are bounded like the env's palm velocity."""
    env = ICubCollabEnv(task="heights")
    wrapped = HistoryWrapper(env)
    assert (wrapped.history.window, wrapped.history.stride) == (8, 5)
    assert HistoryFeatures().n_features == 60 and wrapped.observation_space.shape == (91,)
    low, high = HistoryFeatures().bounds()
    vel_high = env.observation_space.high[env.obs_slices["palm_vel"]]
    k = 8  # feature table: 3k displacements, 3k velocities, released, 3 + 3 at the release
    window_vel, release_vel = slice(3 * k, 6 * k), slice(6 * k + 4, 6 * k + 7)
    np.testing.assert_array_equal(high[window_vel], np.tile(vel_high, k))
    np.testing.assert_array_equal(low[window_vel], -np.tile(vel_high, k))
    np.testing.assert_array_equal(high[release_vel], vel_high)


def test_time_features_are_bounded_like_the_envs_time():
    """The release time, the time since the release and the onset time are bounded by the
    env's time bound, as the velocity entries are by its palm velocity bound: not below it (a
    reachable time would be clipped) and not above it (a looser box than the env's)."""
    env = ICubCollabEnv(task="heights")
    t_high = float(env.observation_space.high[env.obs_slices["time"]][0])
    features = HistoryFeatures(window=2, stride=1)
    low, high = features.bounds()
    k = 6 * features.window  # feature table: then released, 3 + 3 at the release, 3 times
    times = slice(k + 7, k + 10)
    np.testing.assert_array_equal(high[times], [t_high] * 3)
    np.testing.assert_array_equal(low[times], [0.0] * 3)
    obs, _ = env.reset(seed=0, options={"full_demo": True})
    features.reset(obs)
    last = obs.copy()
    last[env.obs_slices["time"]] = t_high  # the latest time the env can report
    out = features.update(last)
    assert out[k + 7] == t_high and out[k + 9] == t_high  # guided: both track the current time
