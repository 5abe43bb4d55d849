"""scripts/bench_predictor.py: its timing and grid-agreement helpers on a stand-in clock.

The functions are timed on a clock that they advance by known amounts, so the medians are
known exactly (a mutation audit of the script).
"""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "bench_helpers", Path(__file__).resolve().parents[2] / "scripts" / "bench_predictor.py"
)
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


@pytest.fixture()
def clock(monkeypatch):
    state = SimpleNamespace(now=50.0)
    monkeypatch.setattr(bench, "time", SimpleNamespace(perf_counter=lambda: state.now))
    return state


def costing(clock, seconds, log=None, name=None):
    """A function that lasts ``seconds[k]`` on the clock at its k-th call."""
    calls = iter(seconds)

    def fn():
        clock.now += next(calls)
        if log is not None:
            log.append(name)

    return fn


def test_median_ms_is_the_median_call_time_in_milliseconds(clock):
    """Calls of 1, 5, 2, 9 and 3 ms: a median of 3 ms (not the mean, 4 ms)."""
    fn = costing(clock, [0.001, 0.005, 0.002, 0.009, 0.003])
    assert bench.median_ms(fn, 5) == pytest.approx(3.0)
    fn = costing(clock, [0.001, 0.004])
    assert bench.median_ms(fn, 2) == pytest.approx(2.5)


def test_alternated_medians_time_the_functions_in_turn(clock):
    """f, g, f, g, ...: each its own median, in the order of the functions."""
    log = []
    f = costing(clock, [0.010, 0.030, 0.020], log, "f")
    g = costing(clock, [0.001, 0.001, 0.007], log, "g")
    assert bench.alternated_medians_ms([f, g], 3) == pytest.approx([20.0, 1.0])
    assert log == ["f", "g"] * 3


class GridModel:
    """Recognition whose adaptive posterior departs from the exhaustive one on some prefixes."""

    def __init__(self, gaps, flips=()):
        self.gaps, self.flips, self.grid_search, self.seen = gaps, set(flips), "adaptive", []

    def recognise(self, t, y):
        n = len(t)
        self.seen.append((self.grid_search, n))
        gap = self.gaps.get(n, 0.0) if self.grid_search == "adaptive" else 0.0
        p = np.array([0.6 - gap, 0.3 + gap, 0.1])
        flip = self.grid_search == "adaptive" and n in self.flips
        return SimpleNamespace(posterior=p, map_task="b" if flip else "a")


def test_adaptive_difference_is_the_largest_gap_over_every_tenth_prefix():
    """Prefixes of 10, 20, ... samples up to the whole block; the grid is left exhaustive."""
    t, y = np.arange(40) * 0.01, np.zeros((40, 3))
    model = GridModel({20: 0.05, 30: 0.125, 40: 0.01})
    worst, same = bench.adaptive_difference(model, t, y)
    assert worst == pytest.approx(0.125) and same is True
    assert model.seen == [(g, n) for n in (10, 20, 30, 40) for g in ("exhaustive", "adaptive")]
    assert model.grid_search == "exhaustive"
    model = GridModel({}, flips={40})
    assert bench.adaptive_difference(model, t, y) == (0.0, False)
    model = GridModel({}, flips={10})
    assert bench.adaptive_difference(model, t[:39], y[:39])[1] is False
    assert [n for g, n in model.seen if g == "adaptive"] == [10, 20, 30]


def test_every_reported_time_is_one_tick_on_a_clock_that_ticks_per_reading(monkeypatch, capsys):
    """A clock advancing 1 ms per reading: each timed call lasts 1 ms, the speedup is 1."""
    state = SimpleNamespace(now=0.0)

    def tick():
        state.now += 0.001
        return state.now

    monkeypatch.setattr(bench, "time", SimpleNamespace(perf_counter=tick))
    argv = ["--observed", "40", "--durations", "4", "--reps", "3"]
    bench.main(["--basis", "5", "4", *argv])

    res = json.loads(capsys.readouterr().out)
    row = res["by_basis"]["5"]
    timed = [k for k in row if k.endswith("_ms")]
    assert len(timed) == 7
    for key in timed:
        assert row[key] == pytest.approx(1.0), key
    assert res["baseline_2017_ms"] == pytest.approx(1.0)
    assert res["speedup_vs_2017"] == pytest.approx(1.0)
    assert res["n_basis"] == 5 and res["full_prediction_ms"] == row["full_prediction_ms"]
    bench.main(["--tasks", "1", "--basis", "4", *argv])  # one task is a valid benchmark
    assert json.loads(capsys.readouterr().out)["tasks"] == 1
