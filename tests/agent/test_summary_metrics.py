"""summarise() and EpisodeResult on hand-made episodes: every metric equals its definition."""

import math

import numpy as np
import pytest

from predictor.evaluation import EpisodeResult, results_to_dicts, summarise


def ep(**kw):
    base = dict(
        env="icub_collab_env/Heights-v0",
        agent="promp",
        release=0.4,
        seed=0,
        target="top",
        style="steady",
        success=True,
        goal_error_m=0.01,
        orientation_error_deg=0.0,
        chosen="top",
        stalled=False,
        time_to_reach_s=float("nan"),
        release_time_s=1.0,
        steps=10,
        latency_ms=[1.0],
    )
    base.update(kw)
    return EpisodeResult(**base)


def wilson(k, n, z=1.96):
    """Wilson score interval, written from its textbook form."""
    p = k / n
    centre = (2 * n * p + z**2) / (2 * (n + z**2))
    half = z * math.sqrt(n * p * (1 - p) + z**2 / 4) / (n + z**2)
    return centre - half, centre + half


SUCCESS = [True, True, False, True, False, False, False]
ERRORS_M = [0.004, 0.012, 0.051, 0.002, 0.120, 0.033, 0.009]
TARGETS = ["top", "middle", "bottom", "top", "middle", "bottom", "top"]
CHOSEN = ["top", "middle", None, "top", "top", None, "bottom"]
STALLED = [False, False, True, False, False, True, False]
TTR = [0.8, 1.6, float("nan"), 0.5, float("nan"), float("nan"), 0.9]
ORIENT = [1.0, 30.0, 2.0, 7.0, 3.0, 50.0, 4.0]
LATENCY = [[0.5, 0.7], [2.0], [0.1, 0.3, 9.0], [1.5], [0.2], [0.4, 0.6], [3.0]]


def episodes(agent="promp", release=0.4):
    return [
        ep(
            agent=agent,
            release=release,
            seed=j,
            success=SUCCESS[j],
            goal_error_m=ERRORS_M[j],
            target=TARGETS[j],
            chosen=CHOSEN[j],
            stalled=STALLED[j],
            time_to_reach_s=TTR[j],
            orientation_error_deg=ORIENT[j],
            latency_ms=LATENCY[j],
        )
        for j in range(7)
    ]


def test_summary_row_equals_the_definitions():
    (row,) = summarise(episodes())
    assert row["episodes"] == 7
    assert row["success_pct"] == round(100 * 3 / 7, 1)
    lo, hi = wilson(3, 7)
    assert row["success_ci95_pct"] == [round(100 * lo, 1), round(100 * hi, 1)]
    mm = np.array(ERRORS_M) * 1e3
    assert row["goal_err_median_mm"] == 12.0  # the 4th of 7 sorted values
    # the 90th percentile (linear interpolation between the 6th and 7th sorted values)
    s = np.sort(mm)
    p90 = s[5] + 0.4 * (s[6] - s[5])
    assert row["goal_err_p90_mm"] == pytest.approx(round(p90, 1))
    assert row["goal_err_mean_mm"] == round(mm.mean(), 1)
    # recognised: the chosen target is the intended one; a stalled episode is not recognised
    assert row["recognition_pct"] == round(100 * 3 / 7, 1)
    assert row["stall_pct"] == round(100 * 2 / 7, 1)
    assert row["orientation_err_median_deg"] == 4.0
    # time to reach: the median over the episodes that reached (NaN: never); mean 0.95
    assert row["time_to_reach_median_s"] == 0.85
    lat = np.concatenate(LATENCY)  # every call of every episode
    assert row["latency_median_ms"] == round(float(np.median(lat)), 4)
    assert row["latency_p99_ms"] == round(float(np.percentile(lat, 99)), 3)
    assert row["latency_max_ms"] == 9.0
    assert row["success_by_target_pct"] == {"bottom": 0.0, "middle": 50.0, "top": 66.7}


def test_wilson_interval_at_the_extremes_and_one_row_per_group():
    rows = summarise(
        [ep(success=True, seed=j) for j in range(5)]
        + [ep(agent="hold", success=False, chosen=None, seed=j) for j in range(5)]
        + [ep(release=0.6, success=j < 2, seed=j) for j in range(4)]
    )
    assert [(r["agent"], r["release"], r["episodes"]) for r in rows] == [
        ("promp", 0.4, 5),
        ("hold", 0.4, 5),
        ("promp", 0.6, 4),
    ]
    full, none, half = rows
    lo, _ = wilson(5, 5)
    assert full["success_ci95_pct"] == [round(100 * lo, 1), 100.0]
    _, hi = wilson(0, 5)
    assert none["success_ci95_pct"] == [0.0, round(100 * hi, 1)]
    lo, hi = wilson(2, 4)
    assert half["success_ci95_pct"] == [round(100 * lo, 1), round(100 * hi, 1)]
    assert 100 - half["success_ci95_pct"][1] == pytest.approx(half["success_ci95_pct"][0])
    # an agent without a notion of a target has no recognition rate, and no episode reached
    assert none["recognition_pct"] is None and none["success_pct"] == 0.0
    assert full["time_to_reach_median_s"] is None
    # a single episode has an interval too
    (one,) = summarise([ep(success=True)])
    lo, _ = wilson(1, 1)
    assert one["success_ci95_pct"] == [round(100 * lo, 1), 100.0] and one["success_pct"] == 100.0


def test_recognised_is_none_only_without_a_choice_concept():
    assert ep(chosen="top", target="top").recognised is True
    assert ep(chosen="middle", target="top").recognised is False
    assert ep(chosen=None, stalled=True).recognised is False  # a stall is a failed recognition
    assert ep(chosen=None, stalled=False).recognised is None  # hold, extrapolate, SB3


def test_episode_records_summarise_the_latencies():
    (d,) = results_to_dicts([ep(latency_ms=[1.0, 5.0, 2.0], time_to_reach_s=0.123456)])
    assert d["latency_median_ms"] == 2.0 and "latency_ms" not in d
    assert d["time_to_reach_s"] == 0.123
    assert "actions" not in d and "path" not in d
    (d,) = results_to_dicts([ep()])
    assert d["time_to_reach_s"] is None  # never reached: None in JSON, not NaN
