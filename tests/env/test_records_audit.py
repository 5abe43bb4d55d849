"""Mutation audit of ``icub_collab_env.records``: what the path summaries compute at the edges
their docstrings state (the progress clipped to [0, 1] in the path shape, the default 0.01 s
period, single-sample paths, the 1e-9 m chord of the straightness, the progress fractions at
the ends of the movement time)."""

import numpy as np
import pytest

from icub_collab_env.records import (
    dwell_end,
    path_shape,
    progress_times,
    summarise,
    trajectory_stats,
)


def test_path_shape_clips_the_progress_of_an_overshoot_to_the_end():
    """The progress u is clipped to [0, 1] before the harmonics are evaluated: samples beyond the
    end point (u > 1) lying on the start-end line carry no deviation, so a bump of 1 cm in y on
    the way out, then an overshoot of 4 cm along the line and back, is recovered exactly."""
    chord = np.array([0.2, 0.0, 0.0])
    u = np.linspace(0.0, 1.0, 101)
    out = u[:, None] * chord + 0.01 * np.sin(np.pi * u)[:, None] * [0.0, 1.0, 0.0]
    over = np.concatenate([np.linspace(1.0, 1.2, 21)[1:], np.linspace(1.2, 1.0, 21)[1:]])
    hand = np.vstack([out, over[:, None] * chord])
    np.testing.assert_allclose(path_shape(hand), [[0.0, 0.01, 0.0], [0.0, 0.0, 0.0]], atol=1e-12)


def test_the_summaries_default_to_the_100_hz_of_the_records_and_the_env():
    """Without ``dt`` the summaries take the 0.01 s sampling period of the 2017 records and of
    the env: 30 samples last 0.3 s, a 10-sample dwell 0.1 s, a 19-sample movement 0.19 s."""
    hand = np.zeros((30, 3))
    hand[10:, 0] = np.linspace(0.01, 0.2, 20)
    stats = trajectory_stats(hand)
    assert stats["duration_s"] == pytest.approx(0.30) and stats["dwell_s"] == pytest.approx(0.10)
    assert progress_times(hand)["movement_s"] == pytest.approx(0.19)
    out = summarise([hand])
    assert out["duration_s_max"] == pytest.approx(0.30) and out["dwell_s_min"] == pytest.approx(0.1)


def test_a_single_sample_is_a_path():
    """Every summary takes a path of ``n_samples >= 1``: one sample lasts one period, has no
    length, never leaves its start (its dwell is the whole recording) and has no chord."""
    one = np.array([[0.1, 0.2, 0.3]])
    assert dwell_end(one) is None
    stats = trajectory_stats(one, dt=0.01)
    assert stats["duration_s"] == pytest.approx(0.01) and stats["path_length_m"] == 0.0
    assert stats["dwell_s"] == pytest.approx(0.01) and np.isnan(stats["straightness"])
    assert progress_times(one)["movement_s"] == 0.0
    np.testing.assert_array_equal(path_shape(one), np.zeros((2, 3)))
    out = summarise([one])
    assert out["n"] == 1.0 and out["end_std_m"] == 0.0 and out["end_mean_y"] == 0.2


def test_straightness_is_undefined_only_within_1e_9_m_of_the_start():
    """Straightness is NaN when the hand ends within 1e-9 m of where it started, and the path
    length over the start-end distance otherwise, however short that distance."""
    for end, defined in ((0.5e-9, False), (1e-9, False), (1.2e-9, True)):
        hand = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [end, 0.0, 0.0]])
        straightness = trajectory_stats(hand)["straightness"]
        if defined:
            assert straightness == pytest.approx((0.02 - end) / end)
        else:
            assert np.isnan(straightness)


def test_progress_fractions_at_the_ends_of_the_movement_time():
    """``progress_times`` reports fractions of the movement time (from the 5 mm onset to the
    last sample) in [0, 1]: a level the hand reaches before the onset is at 0, a level first
    reached at the last sample of a one-sample movement at 1, and every level a hand that comes
    back to its start never reaches is at 1."""
    # a 2.05 cm reach in 1 mm steps (1.5 to 20.5 mm) after 10 still samples: the onset (5.5 mm)
    # is sample 14, after 10 % of the way (2.5 mm, sample 11); half-way is sample 19 (10.5 mm);
    # the last sample is 29
    steps = np.arange(1, 21) * 0.001 + 0.0005
    short = np.vstack([np.zeros((10, 3)), np.outer(steps, [1.0, 0.0, 0.0])])
    out = progress_times(short)
    assert out["movement_s"] == pytest.approx(0.15)
    assert out["progress_10"] == 0.0 and out["progress_50"] == pytest.approx(5 / 15)
    # the hand leaves its start at the last but one sample (40 % of the way): a one-sample
    # movement, over which 50 and 90 % are reached at its end
    late = np.zeros((10, 3))
    late[8:, 0] = [0.04, 0.1]
    out = progress_times(late)
    assert out["movement_s"] == pytest.approx(0.01)
    assert [out[f"progress_{q}"] for q in (10, 50, 90)] == [0.0, 1.0, 1.0]
    # 10 cm in 13 equal steps from the first sample: the progress is measured from the start
    # (not from a later sample); the onset is sample 1, 10, 50 and 90 % of the way are first
    # covered at samples 2, 7 and 12, so 1, 6 and 11 of the 12 samples after the onset
    steady = np.outer(np.linspace(0.0, 0.1, 14), [0.0, 0.0, 1.0])
    out = progress_times(steady)
    assert [out[f"progress_{q}"] for q in (10, 50, 90)] == pytest.approx([1 / 12, 6 / 12, 11 / 12])
    # out by 2 cm and back to the very start: no chord, no level is ever reached
    back = np.zeros((30, 3))
    back[5:20, 0] = 0.02
    out = progress_times(back)
    assert out["movement_s"] == pytest.approx(0.24)
    assert [out[f"progress_{q}"] for q in (10, 50, 90)] == [1.0, 1.0, 1.0]


def test_a_hand_that_never_leaves_its_dwell_reaches_no_level():
    """Docstring: 1 when a level is never reached. A hand that stays still (no chord, so no
    progress) reached none, and got 0 for every level (its movement time is empty)."""
    out = progress_times(np.zeros((30, 3)))
    assert out["movement_s"] == 0.0
    assert [out[f"progress_{q}"] for q in (10, 50, 90)] == [1.0, 1.0, 1.0]
