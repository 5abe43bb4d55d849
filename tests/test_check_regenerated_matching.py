"""scripts/check_regenerated.py: which files it pairs, which it refuses and what it says.

Complements tests/test_check_regenerated.py with the cases a mutation audit of the script
found unchecked: malformed row lists, a file against a folder either way, the files a folder
comparison leaves out, and the messages of skipped or unpaired files.
"""

import importlib.util
import json
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "check_regenerated_matching",
    Path(__file__).resolve().parents[1] / "scripts" / "check_regenerated.py",
)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)

ROW = {"env": "E", "agent": "promp", "release": 0.3, "episodes": 90, "success_pct": 80.0}


def write(path, data):
    path.write_text(json.dumps(data))
    return path


def test_a_row_list_is_a_list_of_objects_only(tmp_path):
    """An empty list is a row list; an object, even empty, or a list with a non-row is not."""
    assert check._rows(write(tmp_path / "a.json", [])) == []
    assert check._rows(write(tmp_path / "b.json", [ROW])) == [ROW]
    for name, data in [("c", {}), ("d", {"rows": [ROW]}), ("e", [ROW, 3]), ("f", [[ROW]])]:
        with pytest.raises(ValueError, match="expected a JSON list of row objects"):
            check._rows(write(tmp_path / f"{name}.json", data))


def test_a_file_is_never_paired_with_a_folder(tmp_path):
    """Two files or two folders; a file and a folder, in either order, are refused."""
    f = write(tmp_path / "a.json", [ROW])
    d = tmp_path / "dir"
    d.mkdir()
    write(d / "a.json", [ROW])
    assert check.pairs(f, f) == [(f, f)]
    for old, new in [(f, d), (d, f), (d, tmp_path / "missing"), (tmp_path / "missing", f)]:
        with pytest.raises(ValueError, match="expected two files or two folders"):
            check.pairs(old, new)


def test_folders_pair_same_named_row_files_in_name_order(tmp_path):
    """Configurations, episodes and model descriptions are left out; names sorted."""
    old, new = tmp_path / "old", tmp_path / "new"
    old.mkdir(), new.mkdir()
    names = ["z_eval.json", "model_heights.json", "eval.config.json", "eval.episodes.json",
             "b.json", "a.json", "only_old.json"]  # fmt: skip
    for name in names:
        write(old / name, [ROW])
        if name != "only_old.json":
            write(new / name, [ROW])
    assert [f.name for f in check._row_files(old)] == ["a.json", "b.json", "only_old.json",
                                                       "z_eval.json"]  # fmt: skip
    assert check.pairs(old, new) == [(old / n, new / n) for n in ("a.json", "b.json",
                                                                  "z_eval.json")]  # fmt: skip


def test_folders_without_a_common_file_are_an_argument_error(tmp_path, capsys):
    """Nothing to compare is not a success."""
    old, new = tmp_path / "old", tmp_path / "new"
    old.mkdir(), new.mkdir()
    write(old / "a.json", [ROW])
    write(new / "b.json", [ROW])
    with pytest.raises(SystemExit) as exc:
        check.main([str(old), str(new)])
    assert exc.value.code == 2 and "has a namesake" in capsys.readouterr().err


def test_a_committed_file_without_rows_is_named_as_skipped(tmp_path, capsys):
    """A committed configuration compared with anything: skipped, said, status 0."""
    cfg = write(tmp_path / "cfg.json", {"argv": []})
    new = write(tmp_path / "new.json", [ROW])
    assert check.main([str(cfg), str(new)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("cfg.json: skipped (") and "expected a JSON list" in out


def test_identity_keys_match_rows_and_are_not_compared_again():
    """A seed_eval row without "prediction" is a MAP row, whichever side lacks the key."""
    row = {"dataset": "h", "method": "onset", "protocol": "fraction", "observed": 0.3, "r": 1}
    assert check.compare_rows([dict(row, prediction="map")], [row]) == []
    assert check.compare_rows([row], [dict(row, prediction="map")]) == []


def test_only_timings_and_model_paths_may_differ(tmp_path):
    """Every non-identity field that is not a timing or a path is compared."""
    old = dict(ROW, latency_median_ms=1.0, model="a.npz", note="x", n_tests=5)
    same = dict(old, latency_median_ms=9.0, model="b.npz", note="y")
    assert check.compare_rows([old], [same]) == []
    assert check.compare_rows([old], [dict(same, n_tests=6)]) == [
        "row env=E, agent=promp, release=0.3: n_tests 5 -> 6"
    ]
