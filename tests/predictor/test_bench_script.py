"""scripts/bench_predictor.py: the JSON keys of issue 4 and its argument checks."""

import importlib.util
import json
import math
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "bench_predictor", Path(__file__).resolve().parents[2] / "scripts" / "bench_predictor.py"
)
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_small_run_writes_the_issue_keys(tmp_path, capsys):
    out = tmp_path / "bench.json"
    argv = ["--basis", "4", "--observed", "60", "--durations", "8", "--reps", "5"]
    bench.main([*argv, "--json", str(out)])
    res = json.loads(out.read_text())
    for key in ("full_prediction_ms", "online_update_ms", "baseline_2017_ms", "speedup_vs_2017"):
        assert math.isfinite(res[key]) and res[key] > 0, key
    assert res["n_basis"] == 4 and res["observed_samples"] == 60
    assert res["duration_candidates"] == 8 and res["tasks"] == 3
    # the coarse-to-fine grid agrees with the exhaustive one on this block
    row = res["by_basis"]["4"]
    assert row["adaptive_same_map_task"] is True
    assert 0.0 <= row["adaptive_max_posterior_difference"] < 1e-6
    assert res == json.loads(capsys.readouterr().out)  # printed and written alike


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--reps", "0"], "--reps must be in [1, 300]"),  # a median of nothing is NaN
        (["--reps", "301"], "--reps must be in [1, 300]"),  # more updates than samples
        (["--observed", "0"], "--observed must be in [2, 380]"),
        (["--observed", "500"], "--observed must be in [2, 380]"),  # longer than the reach
        (["--basis", "1", "8"], "--basis must be >= 2"),
        (["--durations", "1"], "--durations must be >= 2"),
    ],
)
def test_bad_arguments_stop_before_any_work(argv, match, capsys):
    with pytest.raises(SystemExit) as exc:
        bench.main(argv)
    assert exc.value.code == 2 and match in capsys.readouterr().err
