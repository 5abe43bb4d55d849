"""Documented behaviour of the history features and the goal-conditioned wrapper, with the
documented numbers written out (not read back from the module), on synthetic raw observations.

Raw observation rows (the Observation Space table of ``ICubCollabEnv``): palm position 14-16,
palm velocity 17-19, contact flag 26, time 27.
"""

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401  (registers the ids)
from icub_collab_env.wrappers import GoalConditionedWrapper, HistoryFeatures

POS, VEL, CONTACT, TIME = slice(14, 17), slice(17, 20), 26, 27
START = np.array([0.0, -0.1, 0.05])  # x 0, so a 5 mm x step is exactly 0.005


def raw(disp=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), t=0.0, contact=1.0):
    """A raw 31-vector with the palm ``disp`` (m) from ``START``."""
    obs = np.zeros(31)
    obs[POS] = START + np.asarray(disp, dtype=float)
    obs[VEL] = vel
    obs[CONTACT] = contact
    obs[TIME] = t
    return obs


def test_onset_is_the_first_guided_time_beyond_5_mm():
    """Feature table and docs/rl.md: the onset time is the first time the displacement exceeds
    5 mm (the current time before that)."""
    feats = HistoryFeatures(window=1, stride=1)
    onset = 6 + 9
    feats.reset(raw())
    for k, d in enumerate([0.002, 0.0049, 0.0051, 0.008, 0.012, 0.02], start=1):
        out = feats.update(raw(disp=(d, 0.0, 0.0), t=0.01 * k))
        want = 0.01 * k if d <= 0.0051 else 0.03
        assert out[onset] == pytest.approx(want), f"displacement {d} m"


def test_a_displacement_of_exactly_5_mm_is_not_the_onset():
    """The onset is the first time the displacement *exceeds* 5 mm."""
    feats = HistoryFeatures(window=1, stride=1)
    onset = 6 + 9
    feats.reset(raw())
    out = feats.update(raw(disp=(0.005, 0.0, 0.0), t=0.01))
    assert np.linalg.norm(out[:3]) == 0.005 and out[onset] == pytest.approx(0.01)
    out = feats.update(raw(disp=(0.005, 0.0, 0.0), t=0.02))
    assert out[onset] == pytest.approx(0.02)  # still the current time
    out = feats.update(raw(disp=(0.0051, 0.0, 0.0), t=0.03))
    out = feats.update(raw(disp=(0.0051, 0.0, 0.0), t=0.04))
    assert out[onset] == pytest.approx(0.03)


@pytest.mark.parametrize("target", [0, 1, 2])
def test_goal_conditioned_reset_passes_the_reset_options_to_the_env(target):
    """reset(options=...) are the env's reset options: the chosen target is the desired goal."""
    env = GoalConditionedWrapper(gym.make("icub_collab_env/Heights-v3"))
    opts = {"target": target, "release_fraction": 0.3}
    obs, info = env.reset(seed=5, options=opts)
    raw_obs, raw_info = gym.make("icub_collab_env/Heights-v3").reset(seed=5, options=opts)
    assert info["target_index"] == raw_info["target_index"] == target
    np.testing.assert_array_equal(
        obs["desired_goal"], raw_info["target_position"].astype(np.float32)
    )
    np.testing.assert_array_equal(obs["observation"], raw_obs.astype(np.float32))


def test_default_history_features_sample_now_and_every_50_ms_back_to_350_ms():
    """docs/rl.md: with the default window=8, stride=5, the window holds the palm displacement
    and velocity now and 50, 100, ..., 350 ms ago (steps of 10 ms)."""
    feats = HistoryFeatures()
    assert (feats.window, feats.stride, feats.n_features) == (8, 5, 60)
    disp = [(0.001 * k, 0.0, 0.0) for k in range(60)]
    vel = [(0.0, 0.01 * k, 0.0) for k in range(60)]
    out = feats.reset(raw(disp[0], vel[0]))
    for k in range(1, 60):
        out = feats.update(raw(disp[k], vel[k], t=0.01 * k))
    back = [59 - 5 * j for j in range(8)]  # now, 50 ms ago, ..., 350 ms ago
    np.testing.assert_allclose(out[:24], np.ravel([disp[i] for i in back]), atol=1e-12)
    np.testing.assert_allclose(out[24:48], np.ravel([vel[i] for i in back]), atol=1e-12)


@pytest.mark.parametrize("stride", [0, -5])
def test_a_stride_below_one_is_refused_when_the_features_are_built(stride):
    """Bad input is refused where it is given, with a message naming it (not at the first
    reset, where a zero stride would only fail inside ``range``)."""
    with pytest.raises(ValueError, match=rf"window and stride must be >= 1, got 8, {stride}"):
        HistoryFeatures(window=8, stride=stride)
