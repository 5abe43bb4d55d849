"""scripts/seed_eval.py: hyperparameters are never chosen on the evaluated demonstrations.

``--hyper-from`` must not be (or hold, or lie in) a ``--data`` folder, and a run's choices
(``--hyper-from``, ``--inner-folds``) do not carry over to a later ``main`` in the same
process. The tuning itself is replaced by a stand-in: nothing is tuned here.
"""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_seed_eval import write_dataset

_SPEC = importlib.util.spec_from_file_location(
    "seed_eval_isolation", Path(__file__).resolve().parents[2] / "scripts" / "seed_eval.py"
)
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)

ARGS = ["--methods", "onset", "--observed", "0.3", "--window-s", ""]
#: The fixed choices, as the script starts (before any run of this file changed them).
FIXED = (seed_eval.HYPER_SOURCE, [dict(c) for c in seed_eval.BEST_CANDIDATES])


def fake_tuning(monkeypatch, tuned_on):
    """Record the folder that would be tuned on and change the choices as tuning does."""

    def tune(folder):
        tuned_on.append(Path(folder))
        seed_eval.BEST_CANDIDATES[0] = {**seed_eval.BEST_CANDIDATES[0], "n_basis": 8}
        seed_eval.PAPER.update(n_basis=16)
        return f"chosen on {folder} (stand-in)"

    monkeypatch.setattr(seed_eval, "tune_hyperparameters", tune)


@pytest.mark.parametrize("where", ["same", "task_folder", "parent"])
def test_hyper_from_an_evaluated_dataset_is_refused_before_any_tuning(
    tmp_path, monkeypatch, capsys, where
):
    """The evaluated folder, one of its task folders or a folder holding it: refused."""
    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    other = write_dataset(tmp_path / "other", np.random.default_rng(1))
    hyper = {"same": data, "task_folder": data / "a", "parent": tmp_path}[where]
    tuned_on = []
    fake_tuning(monkeypatch, tuned_on)
    with pytest.raises(SystemExit) as exc:
        seed_eval.main(["--data", f"{other},{data}", "--hyper-from", str(hyper), *ARGS])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--hyper-from" in err and "evaluated" in err
    assert tuned_on == [] and "leave-one-out" not in err


def test_hyper_from_another_folder_is_tuned_on_and_recorded(tmp_path, monkeypatch):
    """A separate folder is the one tuned on; the rows and the configuration name it."""
    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    sim = write_dataset(tmp_path / "sim", np.random.default_rng(1))
    tuned_on = []
    fake_tuning(monkeypatch, tuned_on)
    out = tmp_path / "rows.json"
    seed_eval.main(["--data", str(data), "--hyper-from", str(sim), *ARGS, "--json", str(out)])
    assert tuned_on == [sim]
    (row,) = json.loads(out.read_text())
    assert row["hyperparameters"] == f"chosen on {sim} (stand-in)"
    meta = json.loads((tmp_path / "rows.config.json").read_text())
    assert meta["hyper_from"] == str(sim) and meta["onset_params"]["n_basis"] == 8


def test_a_later_run_in_the_same_process_starts_from_the_fixed_choices(tmp_path, monkeypatch):
    """After a run with --hyper-from and --inner-folds 2, the defaults hold again."""
    data = write_dataset(tmp_path / "synth", np.random.default_rng(0))
    sim = write_dataset(tmp_path / "sim", np.random.default_rng(1))
    fixed = FIXED
    fake_tuning(monkeypatch, [])
    first = ["--data", str(data), "--hyper-from", str(sim), "--inner-folds", "2", *ARGS]
    seed_eval.main([*first, "--json", str(tmp_path / "a.json")])
    seed_eval.main(["--data", str(data), *ARGS, "--json", str(tmp_path / "b.json")])
    meta = json.loads((tmp_path / "b.config.json").read_text())
    assert meta["inner_folds"] == 10 and meta["hyper_from"] is None
    assert meta["hyperparameters"] == fixed[0]
    assert [meta["onset_params"], meta["start_params"]] == fixed[1]
    assert meta["paper_params"] == fixed[1][1]
    (row,) = json.loads((tmp_path / "b.json").read_text())
    assert row["hyperparameters"] == fixed[0]


def stub_tuning(monkeypatch, calls):
    """Tuning that picks the last grid value of every parameter and records its inputs."""

    def tune(kind):
        def run(demos, times, base, grid):
            calls.append((kind, demos, times, dict(base), {k: tuple(v) for k, v in grid.items()}))
            return SimpleNamespace(best_params={**base, **{k: v[-1] for k, v in grid.items()}})

        return run

    monkeypatch.setattr(seed_eval, "tune_multi_task", tune("multi"))
    monkeypatch.setattr(seed_eval, "tune_single_task", tune("single"))
    monkeypatch.setattr(seed_eval, "TAU_GRID", ())
    monkeypatch.setattr(seed_eval, "BEST_CANDIDATES", [dict(c) for c in FIXED[1]])
    monkeypatch.setattr(seed_eval, "PAPER", dict(FIXED[1][1]))


def test_tuning_on_a_folder_of_classes_uses_its_recordings_only(tmp_path, monkeypatch):
    """Both phase models tuned on the folder's classes; the module's choices replaced."""
    from predictor.io import load_dataset

    sim = write_dataset(tmp_path / "sim", np.random.default_rng(1))
    (sim / "run.json").write_text("{}")  # a collect_demos.py folder has files beside its classes
    calls = []
    stub_tuning(monkeypatch, calls)
    text = seed_eval.tune_hyperparameters(sim)
    want = load_dataset(sim)
    assert [c[0] for c in calls] == ["multi", "multi"]
    for _, demos, times, _, _ in calls:
        assert list(demos) == list(want)
        for k, recs in want.items():
            assert len(demos[k]) == len(recs)
            for y, t, r in zip(demos[k], times[k], recs, strict=True):
                np.testing.assert_array_equal(y, r.position)
                np.testing.assert_array_equal(t, r.time)
    (_, _, _, onset_base, onset_grid), (_, _, _, start_base, start_grid) = calls
    tuned = set(seed_eval.TUNED_KEYS)
    assert onset_base == {k: v for k, v in FIXED[1][0].items() if k not in tuned}
    assert onset_grid == {**seed_eval.TUNING_GRID, "onset_threshold": seed_eval.ONSET_GRID}
    assert start_base == {k: v for k, v in FIXED[1][1].items() if k not in ("n_basis", "noise")}
    assert start_grid == seed_eval.TUNING_GRID
    onset, start = seed_eval.BEST_CANDIDATES
    assert (onset["n_basis"], onset["noise"], onset["onset_threshold"]) == (16, 1e-4, 0.01)
    assert onset["relative_to_start"] and onset["onset_prior"]
    assert (start["n_basis"], start["noise"], start["onset_threshold"]) == (16, 1e-4, None)
    assert seed_eval.PAPER == start
    assert text.startswith(f"chosen on {sim} (12 demonstrations of 3 classes, 5-fold log score)")
    assert "'n_basis': 16, 'noise': 0.0001, 'onset_threshold': 0.01" in text


def test_tuning_on_a_single_class_folder_and_the_ou_stage(tmp_path, monkeypatch):
    """record*.txt of one class: the single-task score; the OU stage needs two classes."""
    import shutil

    from predictor.io import load_dataset, load_record

    sim = write_dataset(tmp_path / "sim", np.random.default_rng(1))
    calls = []
    stub_tuning(monkeypatch, calls)
    one = tmp_path / "one"  # one class folder, below it the recordings
    shutil.copytree(sim / "b", one / "b" / "deeper")
    monkeypatch.setattr(seed_eval, "TAU_GRID", (0.05, 0.2))
    for folder in (sim / "b", one):  # the OU stage was silently left out here: now refused
        with pytest.raises(SystemExit, match="--tau-grid needs a --hyper-from folder of at least"):
            seed_eval.tune_hyperparameters(folder)
        assert calls == []  # before any tuning
    monkeypatch.setattr(seed_eval, "TAU_GRID", ())
    for folder in (sim / "b", one):
        calls.clear()
        text = seed_eval.tune_hyperparameters(folder)
        assert [c[0] for c in calls] == ["single", "single"]
        paths = sorted(folder.rglob("record*.txt"))
        assert len(paths) == 4 and "4 single-class demonstrations" in text
        for _, positions, stamps, _, _ in calls:  # both phase models, the same recordings
            for y, t, p in zip(positions, stamps, paths, strict=True):
                np.testing.assert_array_equal(y, load_record(p).position)
                np.testing.assert_array_equal(t, load_record(p).time)
        assert "noise_time_constant" not in seed_eval.BEST_CANDIDATES[0]  # no OU stage
    shutil.rmtree(sim / "c")  # two classes: the multi-task score and the OU stage
    monkeypatch.setattr(seed_eval, "TAU_GRID", (0.05, 0.2))
    calls.clear()
    text = seed_eval.tune_hyperparameters(sim)
    assert [c[0] for c in calls] == ["multi"] * 4
    assert "8 demonstrations of 2 classes" in text
    two = load_dataset(sim)
    for _, demos, times, base, grid in calls[2:]:
        assert [len(v) for v in demos.values()] == [len(v) for v in times.values()] == [4, 4]
        for k, recs in two.items():
            for y, t, r in zip(demos[k], times[k], recs, strict=True):
                np.testing.assert_array_equal(y, r.position)
                np.testing.assert_array_equal(t, r.time)
        assert grid == {"noise": seed_eval.OU_NOISE_GRID, "noise_time_constant": (0.05, 0.2)}
        assert base["n_basis"] == 16  # kept from the first stage
    onset, start = seed_eval.BEST_CANDIDATES
    assert onset["noise_time_constant"] == start["noise_time_constant"] == 0.2
    assert onset["onset_threshold"] == 0.01 and start["onset_threshold"] is None
    assert "then OU noise" in text and "'noise_time_constant': 0.2" in text
    (tmp_path / "empty").mkdir()
    monkeypatch.setattr(seed_eval, "TAU_GRID", ())
    with pytest.raises(SystemExit, match="no record"):
        seed_eval.tune_hyperparameters(tmp_path / "empty")
