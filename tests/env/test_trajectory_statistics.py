"""``records.trajectory_stats`` on a hand-made path: duration, path length, dwell, straightness."""

import numpy as np
import pytest

from icub_collab_env.records import DWELL_THRESHOLD, dwell_end, trajectory_stats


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
