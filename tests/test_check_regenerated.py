"""scripts/check_regenerated.py: a re-run's rows against the committed ones."""

import importlib.util
import json
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "check_regenerated", Path(__file__).resolve().parents[1] / "scripts" / "check_regenerated.py"
)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)

ROW = {"env": "E", "agent": "promp", "release": 0.3, "episodes": 90, "success_pct": 80.0,
       "latency_median_ms": 0.01, "model": "results/v3/model.npz"}  # fmt: skip


def write(path, rows):
    path.write_text(json.dumps(rows))
    return path


def test_timings_and_model_path_do_not_count(tmp_path):
    new = dict(ROW, latency_median_ms=0.5, model="results/regen/v3/model.npz")
    other = dict(ROW, release=0.4)
    old_f = write(tmp_path / "old.json", [ROW, other])
    new_f = write(tmp_path / "new.json", [other, new])  # order does not matter either
    assert check.main([str(old_f), str(new_f)]) == 0


def test_a_changed_figure_a_missing_row_and_an_extra_row_are_reported(tmp_path, capsys):
    diffs = check.compare_rows([ROW], [dict(ROW, success_pct=76.7)])
    assert diffs == ["row env=E, agent=promp, release=0.3: success_pct 80.0 -> 76.7"]
    diffs = check.compare_rows([ROW], [dict(ROW, release=0.4)])
    assert len(diffs) == 2 and "missing" in diffs[0] and "only in the new" in diffs[1]
    old_dir, new_dir = tmp_path / "old", tmp_path / "new"
    old_dir.mkdir(), new_dir.mkdir()
    write(old_dir / "eval.json", [ROW])
    write(new_dir / "eval.json", [dict(ROW, episodes=45)])
    write(old_dir / "eval.config.json", {"argv": []})  # configurations are skipped
    write(new_dir / "eval.config.json", {"argv": ["x"]})
    assert check.main([str(old_dir), str(new_dir)]) == 1
    out = capsys.readouterr().out
    assert "eval.json: 1 differences" in out and "episodes 90 -> 45" in out
    assert "config" not in out


def test_bad_arguments(tmp_path):
    f = write(tmp_path / "a.json", [ROW])
    with pytest.raises(SystemExit) as exc:
        check.main([str(f), str(tmp_path)])  # a file and a folder
    assert exc.value.code == 2
    with pytest.raises(ValueError, match="expected a JSON list of row objects, got dict"):
        check._rows(write(tmp_path / "b.json", {"rows": []}))


def test_a_truncated_regenerated_file_fails(tmp_path, capsys):
    """It was 'skipped' with exit status 0: a half-written re-run passed the check."""
    old_f = write(tmp_path / "old.json", [ROW])
    new_f = tmp_path / "new.json"
    new_f.write_text(json.dumps([ROW])[:25])
    assert check.main([str(old_f), str(new_f)]) == 1
    assert "not a row list" in capsys.readouterr().out
    # a committed file that is not a row list is still skipped
    cfg = write(tmp_path / "cfg.json", {"argv": []})
    assert check.main([str(cfg), str(new_f)]) == 0


def test_rows_sharing_their_identity_keys_are_matched_in_order(tmp_path):
    """Such a file (docs/results/predictor/recorded_rest.json) differed from itself."""
    rows = [{"dataset": "heights", "task": t, "n": n} for t, n in (("bottom", 40), ("top", 42))]
    assert check.compare_rows(rows, rows) == []
    f = write(tmp_path / "rest.json", rows)
    assert check.main([str(f), str(f)]) == 0
    # a repeated row of the regenerated file no longer hides behind the one that matches
    dup = [dict(ROW, success_pct=70.0), ROW]
    diffs = check.compare_rows([ROW], dup)
    assert diffs == [
        "row env=E, agent=promp, release=0.3: success_pct 80.0 -> 70.0",
        "row env=E, agent=promp, release=0.3: only in the new file",
    ]
    assert len(check.compare_rows([ROW], [ROW, ROW])) == 1


def test_a_partial_rerun_names_the_files_it_did_not_regenerate(tmp_path, capsys):
    old_dir, new_dir = tmp_path / "old", tmp_path / "new"
    old_dir.mkdir(), new_dir.mkdir()
    write(old_dir / "eval_a.json", [ROW])
    write(old_dir / "eval_b.json", [ROW])
    write(old_dir / "eval_b.config.json", {"argv": []})  # not a row file
    write(new_dir / "eval_a.json", [ROW])
    assert check.main([str(old_dir), str(new_dir)]) == 0  # said, not a difference
    out = capsys.readouterr().out
    assert f"not regenerated (no namesake in {new_dir}): eval_b.json" in out
    assert "eval_a.json: identical" in out


def test_seed_eval_rows_from_before_the_prediction_option_are_map_rows():
    """The v1 declared run's rows have no "prediction" key; a re-run writes "map"."""
    old = {"dataset": "heights", "method": "pool-cv", "protocol": "fraction", "observed": 0.3,
           "recognition_pct": 77.05}  # fmt: skip
    assert check.compare_rows([old], [dict(old, prediction="map")]) == []
    diffs = check.compare_rows([old], [dict(old, prediction="mixture")])
    assert len(diffs) == 2 and "missing" in diffs[0] and "only in the new" in diffs[1]


def test_fields_only_in_the_regenerated_rows_are_named_not_compared(tmp_path, capsys):
    """They were passed over in silence; a newer script may write more, so they do not fail."""
    new = dict(ROW, n_skipped_too_long=0, latency_p99_ms=0.2)  # a timing stays unnamed
    other = dict(ROW, release=0.4)
    assert check.new_fields([ROW, other], [other, new]) == ["n_skipped_too_long"]
    assert check.new_fields([ROW], [ROW]) == []  # negative control
    assert check.new_fields([ROW], [dict(ROW, release=0.4, extra=1)]) == []  # unmatched row
    old_f = write(tmp_path / "old.json", [ROW, other])
    new_f = write(tmp_path / "new.json", [other, new])
    assert check.main([str(old_f), str(new_f)]) == 0
    out = capsys.readouterr().out
    assert "old.json: identical" in out
    assert "fields only in the regenerated rows (not compared): n_skipped_too_long" in out
