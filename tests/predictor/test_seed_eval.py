"""scripts/seed_eval.py on synthetic recordings (no seed data needed)."""

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from synthetic_reaches import GOALS, reach

_SPEC = importlib.util.spec_from_file_location(
    "seed_eval", Path(__file__).resolve().parents[2] / "scripts" / "seed_eval.py"
)
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)


def recordings(rng, n=5):
    data = {}
    for k, g in GOALS.items():
        data[k] = []
        for _ in range(n):
            t, y = reach(np.asarray(g) * (1 + 0.05 * rng.standard_normal(3)),
                         np.exp(rng.normal(np.log(0.8), 0.1)), 0.2, rng=rng)  # fmt: skip
            data[k].append(SimpleNamespace(time=t, position=y, wrench=np.zeros((t.size, 6))))
    return data


def test_a_block_longer_than_every_training_recording_is_skipped():
    data = recordings(np.random.default_rng(0))
    t, y = reach(GOALS["a"], 2.0, 0.2, rng=np.random.default_rng(1))  # far longer than the rest
    data["a"].append(SimpleNamespace(time=t, position=y, wrench=np.zeros((t.size, 6))))
    rows = seed_eval.evaluate("synthetic", data, ["onset"], [0.3, 0.9], [])
    by = {r["observed"]: r for r in rows}
    # 90 % of the long test lasts longer than any other recording: skipped, not a crash
    assert by[0.9]["n_skipped_too_long"] == 1 and by[0.9]["n_tests"] == 15
    assert by[0.3]["n_skipped_too_long"] == 0 and by[0.3]["n_tests"] == 16
    assert by[0.3]["prediction"] == "map"


def test_bad_arguments_stop_before_any_work(tmp_path, capsys):
    import pytest

    for argv, match in [
        (["--observed", "1.5"], "--observed needs numbers in (0, 1]"),
        (["--window-s", "-0.5"], "--window-s needs numbers in (0, inf)"),
        (["--inner-folds", "1"], "--inner-folds must be >= 2"),
        (["--methods", "magic"], "unknown method 'magic'"),
    ]:
        # a missing data folder would fail later: the argument errors come first
        with pytest.raises(SystemExit) as exc:
            seed_eval.main(["--data", str(tmp_path / "none"), *argv])
        assert exc.value.code == 2
        assert match in capsys.readouterr().err


def write_dataset(folder, rng, n=4):
    """Synthetic recordings on disk, one sub-folder per task (the seed-data layout)."""
    from icub_collab_env.records import write_record

    for k, recs in recordings(rng, n).items():
        (folder / k).mkdir(parents=True)
        for j, r in enumerate(recs, 1):
            write_record(folder / k / f"record{j}.txt", r.time, r.position, r.wrench)
    return folder


def test_repeated_values_missing_folders_and_empty_protocols_stop_before_any_work(tmp_path, capsys):
    """Repeated methods or fractions doubled n_tests; a missing 2nd folder failed after the 1st."""
    import pytest

    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    for argv, match in [
        (["--methods", "onset,onset"], "--methods lists ['onset'] more than once"),
        (["--methods", ","], "--methods needs at least one"),
        (["--observed", "0.3,0.3"], "--observed needs distinct numbers"),
        (["--observed", "", "--window-s", ""], "no protocol to evaluate"),
        (["--data", f"{data},{tmp_path / 'none'}"], "missing path"),
        (["--data", f"{data},{data}"], "distinct names"),
        (["--hyper-from", str(tmp_path / "none")], "--hyper-from expects a folder"),
    ]:
        with pytest.raises(SystemExit) as exc:
            seed_eval.main(["--data", str(data), "--methods", "onset", *argv])
        assert exc.value.code == 2, argv
        err = capsys.readouterr()
        assert match in err.err, (argv, err.err)
        assert "leave-one-out" not in err.err  # no test was run


def test_a_limit_above_the_number_of_tests_and_the_saved_configuration(tmp_path):
    """--limit 1000 on 12 tests crashed (numpy choice without replacement)."""
    import json

    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    out = tmp_path / "rows.json"
    argv = ["--data", str(data), "--methods", "onset", "--observed", "0.3", "--window-s", ""]
    seed_eval.main([*argv, "--limit", "1000", "--json", str(out)])
    rows = json.loads(out.read_text())
    assert [r["n_tests"] for r in rows] == [12]
    meta = json.loads((tmp_path / "rows.config.json").read_text())
    assert meta["methods"] == ["onset"] and meta["observed"] == [0.3] and meta["limit"] == 1000
    assert meta["data"] == [str(data)] and meta["onset_params"]["n_basis"] == 12


def test_the_inner_choices_per_fold_are_saved_with_the_configuration(tmp_path):
    """pool-cv's pool weight per leave-one-out fold: printed, and now kept in .config.json."""
    import json

    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    out = tmp_path / "rows.json"
    argv = ["--data", str(data), "--observed", "0.3", "--window-s", "", "--inner-folds", "2"]
    seed_eval.main([*argv, "--methods", "pool-cv", "--json", str(out)])
    seed_eval.main([*argv, "--methods", "onset", "--json", str(tmp_path / "again.json")])
    choices = json.loads((tmp_path / "rows.config.json").read_text())["choices_per_fold"]
    (name,) = choices
    assert name == f"{data.name} pool-cv weight of onset"
    assert sum(choices[name].values()) == 12  # one choice per test
    assert all(0.0 <= float(w) <= 1.0 for w in choices[name])
    # a later run in the same process keeps only its own choices (none for onset)
    assert json.loads((tmp_path / "again.config.json").read_text())["choices_per_fold"] == {}


def test_tau_grid_without_hyper_from_is_refused(tmp_path, capsys):
    """--tau-grid was silently ignored without --hyper-from (nothing to tune it on)."""
    import pytest

    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    with pytest.raises(SystemExit) as exc:
        seed_eval.main(["--data", str(data), "--methods", "onset", "--tau-grid", "0.1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--tau-grid tunes the OU noise on the --hyper-from demonstrations" in err
    assert "leave-one-out" not in err  # no test was run


def test_a_protocol_point_where_every_test_is_skipped_is_reported(tmp_path, capsys):
    """Such a point had no row and no word: it is now named on stderr and in .config.json.

    The synthetic reaches last 1-1.5 s: a 5 s window covers every one of them, while the
    0.3 s window and the 30 % fraction give rows (the negative control: not listed).
    """
    import json

    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    out = tmp_path / "rows.json"
    argv = ["--data", str(data), "--methods", "onset", "--observed", "0.3", "--window-s", "0.3,5"]
    seed_eval.main([*argv, "--json", str(out)])
    rows = json.loads(out.read_text())
    assert sorted((r["protocol"], r["observed"]) for r in rows) == [
        ("fraction", 0.3),
        ("window", 0.3),
    ]
    err = capsys.readouterr().err
    assert "no row for synth onset window 5: every test skipped (12 would observe" in err
    assert err.count("no row for") == 1  # the points with rows are not listed
    meta = json.loads((tmp_path / "rows.config.json").read_text())
    assert meta["protocols_without_rows"] == [
        {
            "dataset": "synth",
            "method": "onset",
            "protocol": "window",
            "observed": 5.0,
            "n_skipped_whole_movement": 12,
            "n_skipped_too_long": 0,
        }
    ]
    # a second run in the same process reports only its own points
    seed_eval.main([*argv[:-1], "0.3", "--json", str(tmp_path / "again.json")])
    assert json.loads((tmp_path / "again.config.json").read_text())["protocols_without_rows"] == []
    assert "no row for" not in capsys.readouterr().err


def test_a_point_skipped_for_blocks_longer_than_the_training_is_counted_as_such():
    """At 1.2 s every short reach (0.7 s) is covered and the one long reach outlasts the rest."""
    seed_eval.NO_ROWS.clear()
    rng = np.random.default_rng(0)
    data = {}
    for k, g in GOALS.items():  # three short reaches per task, and one long one for task a
        data[k] = []
        for dur in (0.5, 0.5, 0.5, 2.0) if k == "a" else (0.5, 0.5, 0.5):
            t, y = reach(np.asarray(g), dur, 0.2, rng=rng)
            data[k].append(SimpleNamespace(time=t, position=y, wrench=np.zeros((t.size, 6))))
    rows = seed_eval.evaluate("synthetic", data, ["onset"], [0.3], [1.2])
    assert [(r["protocol"], r["observed"], r["n_tests"]) for r in rows] == [("fraction", 0.3, 10)]
    (point,) = seed_eval.NO_ROWS  # the 30 % point has a row: not listed
    assert (point["protocol"], point["observed"]) == ("window", 1.2)
    assert point["n_skipped_whole_movement"] == 9 and point["n_skipped_too_long"] == 1
    seed_eval.NO_ROWS.clear()
