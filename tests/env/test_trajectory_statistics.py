"""``records``: the summaries of a hand path (duration, path length, dwell, straightness), of a
set of paths, and their refusals of what is not a finite (n, 3) path."""

import numpy as np
import pytest

from icub_collab_env.records import (
    DWELL_THRESHOLD,
    dwell_end,
    path_shape,
    progress_times,
    summarise,
    trajectory_stats,
)


def test_stats_of_an_l_shaped_path():
    # 10 still samples, then 10 cm along x and 10 cm along z in 1 cm steps
    still = np.zeros((10, 3))
    leg1 = np.outer(np.arange(1, 11) * 0.01, [1.0, 0.0, 0.0])
    leg2 = np.array([0.1, 0.0, 0.0]) + np.outer(np.arange(1, 11) * 0.01, [0.0, 0.0, 1.0])
    hand = np.vstack([still, leg1, leg2])
    stats = trajectory_stats(hand, dt=0.01)
    assert stats["duration_s"] == pytest.approx(0.30)
    assert stats["path_length_m"] == pytest.approx(0.20)
    # the first sample farther than 5 mm from the start is the first of leg1 (1 cm)
    assert dwell_end(hand) == 10 and stats["dwell_s"] == pytest.approx(0.10)
    assert stats["straightness"] == pytest.approx(0.20 / np.hypot(0.1, 0.1))


def test_a_hand_that_never_leaves_its_start():
    hand = (
        np.full((5, 3), 0.2) + np.array([DWELL_THRESHOLD / 2, 0.0, 0.0]) * np.arange(5)[:, None] / 4
    )
    assert dwell_end(hand) is None
    stats = trajectory_stats(hand, dt=0.02)
    assert stats["dwell_s"] == pytest.approx(0.10)  # the whole recording
    assert stats["straightness"] == pytest.approx(1.0)
    assert np.isnan(trajectory_stats(np.zeros((4, 3)))["straightness"])  # no chord


def test_summarise_of_hand_made_trajectories():
    """``summarise``'s keys as documented: ranges per statistic, the mean end point and the
    end points' per-axis standard deviation averaged over the three axes."""
    line = np.outer(np.linspace(0.0, 1.0, 11), [0.1, 0.0, 0.0])
    trajs = [line, line * 2.0, line + np.array([0.0, 0.03, 0.0])]
    out = summarise(trajs, dt=0.01)
    assert out["n"] == 3.0
    assert out["path_length_m_min"] == pytest.approx(0.1)
    assert out["path_length_m_median"] == pytest.approx(0.1)
    assert out["path_length_m_max"] == pytest.approx(0.2)
    assert out["duration_s_median"] == pytest.approx(0.11)
    ends = np.array([[0.1, 0.0, 0.0], [0.2, 0.0, 0.0], [0.1, 0.03, 0.0]])
    for i, ax in enumerate("xyz"):
        assert out[f"end_mean_{ax}"] == pytest.approx(ends[:, i].mean())
    assert out["end_std_m"] == pytest.approx(np.mean(ends.std(axis=0)))
    assert out["end_std_m"] == pytest.approx((np.std([0.1, 0.2, 0.1]) + np.std([0, 0, 0.03])) / 3)


@pytest.mark.parametrize(
    "hand, message",
    [
        (np.zeros((5, 2)), r"shape \(n_samples >= 1, 3\), got shape \(5, 2\)"),
        (np.zeros(3), r"got shape \(3,\)"),
        (np.zeros((0, 3)), r"got shape \(0, 3\)"),
        (np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, np.inf]]), "finite.*got 2 NaN or infinite"),
    ],
)
def test_bad_hand_positions_are_refused(hand, message):
    """Every summary refuses what is not a finite (n, 3) path, naming what came."""
    for fn in (dwell_end, trajectory_stats, progress_times, path_shape):
        with pytest.raises(ValueError, match=message):
            fn(hand)
    with pytest.raises(ValueError, match=message):
        summarise([np.zeros((4, 3)), hand])


def test_summarise_refuses_no_trajectory():
    with pytest.raises(ValueError, match="at least one trajectory.*got none"):
        summarise(iter([]))
