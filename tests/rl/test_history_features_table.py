"""``HistoryFeatures`` against its documented feature table, on synthetic raw observations.

The raw observations are built by hand (palm position and velocity, contact flag, time at the
rows of the Observation Space table), so every feature can be computed independently from the
table in the class docstring: the window of displacements and velocities (now, ``stride``
steps ago, ...), the release flag, what the palm did at the last guided step, the release and
onset times, the peak guided speed and the guided path length.
"""

import numpy as np
import pytest

from icub_collab_env.wrappers import ONSET_THRESHOLD, HistoryFeatures

DT = 0.01
POS, VEL, CONTACT, TIME = slice(14, 17), slice(17, 20), 26, 27


def episode(n=60, release=35, seed=0):
    """Raw observations of a synthetic episode: a wandering palm released at step ``release``."""
    rng = np.random.default_rng(seed)
    start = np.array([-0.26, -0.1, 0.05])
    # still for 6 steps (below the onset threshold), then moving 1-4 mm per step
    steps = np.vstack([rng.uniform(-2e-4, 2e-4, (6, 3)), rng.uniform(0.001, 0.004, (n - 6, 3))])
    pos = start + np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
    vel = rng.normal(0.0, 0.3, (n + 1, 3))
    obs = np.zeros((n + 1, 31))
    obs[:, POS], obs[:, VEL] = pos, vel
    obs[:, TIME] = DT * np.arange(n + 1)
    obs[:, CONTACT] = (np.arange(n + 1) < release).astype(float)
    return obs


def expected_features(obs, k, window, stride):
    """The documented features after the observation ``k`` (0: the reset one)."""
    pos, vel = obs[:, POS], obs[:, VEL]
    disp = pos - pos[0]
    samples = []
    for j in range(window):
        i = max(k - j * stride, 0)
        # before the episode's start the window holds the reset entry: zero displacement
        samples.append((disp[i] if k - j * stride > 0 else np.zeros(3), vel[i]))
    guided = [i for i in range(k + 1) if obs[i, CONTACT] >= 0.5]
    released = len(guided) < k + 1
    last = guided[-1] if guided else 0
    t = obs[k, TIME]
    moved = [i for i in range(1, k + 1) if i <= last and np.linalg.norm(disp[i]) > ONSET_THRESHOLD]
    onset = obs[moved[0], TIME] if moved else t
    peak = max([np.linalg.norm(vel[i]) for i in range(1, last + 1)], default=0.0)
    path = sum(np.linalg.norm(pos[i] - pos[i - 1]) for i in range(1, last + 1))
    return np.concatenate(
        [
            np.ravel([s[0] for s in samples]),
            np.ravel([s[1] for s in samples]),
            [float(released)],
            disp[last] if last else np.zeros(3),
            vel[last] if last else np.zeros(3),
            [obs[last, TIME], t - obs[last, TIME] if released else 0.0, onset, peak, path],
        ]
    )


@pytest.mark.parametrize("window, stride", [(8, 5), (4, 3), (3, 1)])
def test_features_follow_the_documented_table(window, stride):
    obs = episode()
    feats = HistoryFeatures(window=window, stride=stride)
    assert feats.n_features == 6 * window + 12
    got = [feats.reset(obs[0])] + [feats.update(o) for o in obs[1:]]
    for k, f in enumerate(got):
        assert f.shape == (feats.n_features,)
        np.testing.assert_allclose(f, expected_features(obs, k, window, stride), atol=1e-12,
                                   err_msg=f"step {k}")  # fmt: skip


def test_release_entries_freeze_at_the_last_guided_step():
    obs = episode(release=35)
    feats = HistoryFeatures(window=2, stride=1)
    feats.reset(obs[0])
    out = [feats.update(o) for o in obs[1:]]
    base = 12
    at_release = out[34][base:]  # observation 35 is the first without contact
    assert at_release[0] == 1.0 and out[33][base] == 0.0
    assert at_release[7] == pytest.approx(obs[34, TIME])  # the last guided step
    for f in out[35:]:
        np.testing.assert_array_equal(f[base:][[0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11]],
                                      at_release[[0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11]])  # fmt: skip
    assert out[-1][base + 8] == pytest.approx(obs[-1, TIME] - obs[34, TIME])


def test_onset_is_the_first_time_beyond_5_mm():
    obs = episode()
    feats = HistoryFeatures(window=1, stride=1)
    feats.reset(obs[0])
    disp = np.linalg.norm(obs[:, POS] - obs[0, POS], axis=1)
    first = int(np.argmax(disp > ONSET_THRESHOLD))
    for k, o in enumerate(obs[1:], start=1):
        onset = feats.update(o)[6 + 9]
        assert onset == pytest.approx(obs[min(k, first), TIME])


def test_reset_of_an_already_released_episode():
    obs = episode()
    obs[:, CONTACT] = 0.0  # released from the start (release_time 0)
    feats = HistoryFeatures(window=2, stride=2)
    f = feats.reset(obs[0])
    assert f[12] == 1.0
    for o in obs[1:5]:
        f = feats.update(o)
    assert f[12] == 1.0 and f[12 + 8] == pytest.approx(obs[4, TIME])
    assert f[12 + 11] == 0.0 and f[12 + 10] == 0.0  # nothing guided


def test_features_are_clipped_to_their_bounds():
    feats = HistoryFeatures(window=2, stride=1)
    low, high = feats.bounds()
    assert low[12] == 0.0 and high[12] == 1.0
    assert np.all(low[12 + 7 :] == 0.0) and np.all(low[:12] < 0.0)
    obs = episode(n=10, release=5)
    feats.reset(obs[0])
    far = obs[1].copy()
    far[POS] += 10.0  # 10 m away, 1 km/s
    far[VEL] = 1000.0
    f = feats.update(far)
    np.testing.assert_array_equal(f, np.clip(f, low, high))
    assert np.all(f[:3] == high[:3]) and np.all(f[6:9] == high[6:9])
