"""The 13-column ``record<k>.txt`` format, as the seed-data README and ``predictor.io`` define it.

Small synthetic files in ``tmp_path``: time in column 1, device-frame position in 2-4 (derived
from the root-frame hand position as ``(-(x + 0.3), -(y + 0.1), z - 0.1)``), wrench in 5-10
(a row whose six values are all exactly -1 is a placeholder), hand position in 11-13. A
malformed file raises :class:`~predictor.io.RecordingFormatError` naming the file, the line,
what was expected and what came.
"""

import numpy as np
import pytest

from predictor._files import replaced_atomically
from predictor.io import (
    RECORD_COLUMNS,
    Recording,
    RecordingFormatError,
    find_recordings,
    load_dataset,
    load_record,
    load_recordings,
    save_record,
)


def _table(n=8, t0=0.0, dt=0.01, seed=0):
    """A valid 13-column table: columns as in the seed-data README."""
    rng = np.random.default_rng(seed)
    t = t0 + dt * np.arange(n)
    hand = np.column_stack(
        [-0.26 - 0.002 * np.arange(n), -0.1 + 0.001 * np.arange(n), 0.05 + 0.003 * np.arange(n)]
    )
    device = np.column_stack([-(hand[:, 0] + 0.3), -(hand[:, 1] + 0.1), hand[:, 2] - 0.1])
    wrench = rng.normal(size=(n, 6))
    return np.column_stack([t, device, wrench, hand])


def _write(path, table):
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, table, fmt="%.17g")
    return path


def test_column_names_follow_the_readme():
    """13 columns: time, device x y z, force 3, moment 3, hand x y z (root frame)."""
    assert len(RECORD_COLUMNS) == 13
    assert RECORD_COLUMNS[0] == "time"
    assert RECORD_COLUMNS[4:10] == ("fx", "fy", "fz", "mx", "my", "mz")
    assert RECORD_COLUMNS[10:] == ("hand_x", "hand_y", "hand_z")


def test_time_origin_duration_and_source(tmp_path):
    """Time starts at 0 whatever the file's first stamp; the duration is last minus first."""
    table = _table(n=11, t0=3.5, dt=0.01)
    path = _write(tmp_path / "record4.txt", table)
    rec = load_record(path)
    assert rec.n_samples == 11
    assert rec.time[0] == 0.0
    np.testing.assert_allclose(rec.time, table[:, 0] - 3.5, atol=1e-12)
    assert rec.duration == pytest.approx(0.10, abs=1e-12)
    assert rec.source == str(path)
    assert rec.task is None
    np.testing.assert_array_equal(rec.position, table[:, 10:13])
    np.testing.assert_array_equal(rec.wrench, table[:, 4:10])


def test_task_labels(tmp_path):
    """``with_task`` returns a labelled copy; ``load_recordings(task=)`` labels every recording."""
    _write(tmp_path / "up" / "record0.txt", _table())
    rec = load_record(tmp_path / "up" / "record0.txt")
    labelled = rec.with_task("up")
    assert labelled.task == "up" and rec.task is None
    np.testing.assert_array_equal(labelled.position, rec.position)
    assert [r.task for r in load_recordings(tmp_path / "up", task="top")] == ["top"]


def test_recording_checks_the_orientation_shape():
    """An orientation must hold one (w, x, y, z) row per sample."""
    n = 3
    args = (np.arange(n) * 0.01, np.zeros((n, 3)), np.zeros((n, 6)), np.ones(n, bool))
    Recording(*args, orientation=np.tile([1.0, 0, 0, 0], (n, 1)))  # accepted
    with pytest.raises(ValueError, match=r"orientation: expected shape \(3, 4\), got \(3, 3\)"):
        Recording(*args, orientation=np.zeros((n, 3)))
    with pytest.raises(ValueError, match=r"orientation: expected shape \(3, 4\), got \(2, 4\)"):
        Recording(*args, orientation=np.zeros((2, 4)))


def test_repeated_time_stamp_is_refused_at_its_line(tmp_path):
    """Time stamps must increase strictly; the error names the offending file line and values.

    Blank lines are skipped but still counted, so the line number is the one in the file.
    """
    table = _table(n=5)
    table[3, 0] = table[2, 0]
    lines = [" ".join(f"{v:.17g}" for v in row) for row in table]
    path = tmp_path / "record0.txt"
    path.write_text("\n" + "\n".join(lines[:2]) + "\n\n" + "\n".join(lines[2:]) + "\n")
    # file lines: 1 blank, 2-3 rows 0-1, 4 blank, 5-7 rows 2-4: row 3 is on line 6
    with pytest.raises(
        RecordingFormatError,
        match=r"record0.txt, line 6: expected strictly increasing time stamps, got ",
    ):
        load_record(path)


def test_a_row_with_some_minus_ones_is_a_measurement(tmp_path):
    """Only a row whose six wrench values are *all* exactly -1 is a placeholder."""
    table = _table(n=6)
    table[2, 4:10] = [-1.0, -1.0, -1.0, -1.0, -1.0, 0.5]  # five -1 and one measured value
    table[3, 4:10] = -1.0  # placeholder
    rec = load_record(_write(tmp_path / "record0.txt", table))
    np.testing.assert_array_equal(rec.wrench_valid, [True, True, True, False, True, True])
    np.testing.assert_array_equal(rec.wrench[2], table[2, 4:10])
    np.testing.assert_allclose(rec.wrench[3], 0.5 * (table[2, 4:10] + table[4, 4:10]))


def test_a_recording_without_any_wrench_sample(tmp_path):
    """All rows placeholders: the wrench is zero and marked invalid everywhere (no NaN)."""
    table = _table(n=5)
    table[:, 4:10] = -1.0
    rec = load_record(_write(tmp_path / "record0.txt", table))
    assert not rec.wrench_valid.any()
    np.testing.assert_array_equal(rec.wrench, np.zeros((5, 6)))
    np.testing.assert_array_equal(rec.position, table[:, 10:13])


def test_saved_file_has_the_2017_columns(tmp_path):
    """``save_record`` writes the README layout: device columns derived from the hand position,
    -1 in all six wrench columns of the invalid rows, the hand position in columns 11-13."""
    table = _table(n=6)
    table[1, 4:10] = -1.0
    rec = load_record(_write(tmp_path / "in" / "record0.txt", table))
    out = save_record(tmp_path / "out" / "record0.txt", rec)
    raw = np.loadtxt(out)
    assert raw.shape == (6, 13)
    x, y, z = raw[:, 10], raw[:, 11], raw[:, 12]
    np.testing.assert_allclose(raw[:, 10:13], table[:, 10:13], rtol=1e-8, atol=0)
    np.testing.assert_allclose(raw[:, 1], -(x + 0.3), atol=1e-9)
    np.testing.assert_allclose(raw[:, 2], -(y + 0.1), atol=1e-9)
    np.testing.assert_allclose(raw[:, 3], z - 0.1, atol=1e-9)
    np.testing.assert_allclose(raw[:, 1:4], table[:, 1:4], atol=1e-9)
    np.testing.assert_array_equal(raw[1, 4:10], -1.0)
    np.testing.assert_allclose(raw[[0, 2, 3, 4, 5], 4:10], table[[0, 2, 3, 4, 5], 4:10], rtol=1e-8)
    np.testing.assert_allclose(raw[:, 0], table[:, 0], atol=1e-12)


def test_undecodable_bytes_are_a_format_error(tmp_path):
    path = tmp_path / "record0.txt"
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(RecordingFormatError, match="expected a text file, got undecodable bytes"):
        load_record(path)


def test_a_malformed_record_anywhere_stops_the_whole_dataset(tmp_path):
    """Nothing is half loaded: a bad file in the last task fails the whole ``load_dataset``."""
    _write(tmp_path / "a" / "record0.txt", _table())
    _write(tmp_path / "b" / "record0.txt", _table())
    (tmp_path / "b" / "record1.txt").write_text("0 " * 13 + "\n" + "0.01 " * 12 + "\n")
    with pytest.raises(RecordingFormatError, match=r"b/record1.txt, line 2: expected 13 columns"):
        load_dataset(tmp_path)


def test_only_record_k_files_are_recordings(tmp_path):
    """``record<k>.txt`` with a number k; other text files beside them are ignored."""
    _write(tmp_path / "record3.txt", _table())
    for name in ("record.txt", "recordA.txt", "record3b.txt", "notes.txt", "myrecord1.txt"):
        (tmp_path / name).write_text("not a record\n")
    assert [p.name for p in find_recordings(tmp_path)] == ["record3.txt"]
    assert len(load_recordings(tmp_path)) == 1


def test_writers_create_missing_folders_and_leave_no_temporary_file(tmp_path):
    """``save_record`` creates the folders of its path (any depth) and leaves only the file."""
    rec = load_record(_write(tmp_path / "in" / "record0.txt", _table()))
    out = save_record(tmp_path / "out" / "a" / "b" / "record0.txt", rec)
    assert out.is_file() and sorted(p.name for p in out.parent.iterdir()) == ["record0.txt"]
    np.testing.assert_allclose(load_record(out).position, rec.position, rtol=1e-8)


def test_the_temporary_file_is_hidden_beside_the_target(tmp_path):
    """``replaced_atomically`` writes ``.<name>.<pid>.tmp`` in the target's folder."""
    import os

    target = tmp_path / "deep" / "er" / "file.txt"
    with replaced_atomically(target) as tmp:
        assert tmp == target.parent / f".file.txt.{os.getpid()}.tmp"
        tmp.write_text("whole")
    assert target.read_text() == "whole"
    assert sorted(p.name for p in target.parent.iterdir()) == ["file.txt"]


def test_time_stamp_error_shows_the_numbers_as_written(tmp_path):
    """The stamps in the message read as numbers ("got 0.02 after 0.02"), not as NumPy
    reprs ("np.float64(0.02)", what NumPy 2 prints for ``{value!r}``)."""
    table = _table(n=4)
    table[2, 0] = table[1, 0]  # 0.01 twice
    path = _write(tmp_path / "record0.txt", table)
    with pytest.raises(RecordingFormatError) as err:
        load_record(path)
    assert str(err.value).endswith("line 3: expected strictly increasing time stamps, got 0.01 "
                                   "after 0.01"), str(err.value)  # fmt: skip


def test_a_path_of_the_wrong_kind_is_named_as_what_it_is(tmp_path):
    """A folder given as a record file (or a file given as a folder) is reported as that
    folder or file, not as a missing path."""
    folder = tmp_path / "record0.txt"
    folder.mkdir()
    with pytest.raises(RecordingFormatError, match=r"record<k>.txt file, got the folder .*"):
        load_record(folder)
    path = _write(tmp_path / "top" / "record1.txt", _table())
    with pytest.raises(RecordingFormatError, match=r"folder of recordings, got the file .*"):
        load_recordings(path)
    with pytest.raises(RecordingFormatError, match=r"dataset folder, got the file .*"):
        load_dataset(path)
    with pytest.raises(RecordingFormatError, match=r"dataset folder, got missing path .*"):
        load_dataset(tmp_path / "absent")


def test_recording_refuses_time_stamps_that_do_not_increase_or_are_not_finite():
    """A Recording built directly checks its clock as the readers do: finite, strictly
    increasing; it need not start at 0."""
    n = 4
    rest = (np.zeros((n, 3)), np.zeros((n, 6)), np.ones(n, bool))
    Recording(2.5 + np.arange(n) * 0.01, *rest)  # accepted
    with pytest.raises(ValueError, match=r"increasing.*got 0\.01 then 0\.01 at samples 1, 2"):
        Recording(np.array([0.0, 0.01, 0.01, 0.02]), *rest)
    with pytest.raises(ValueError, match=r"strictly increasing.*got 0\.02 then 0\.01"):
        Recording(np.array([0.0, 0.02, 0.01, 0.03]), *rest)
    with pytest.raises(ValueError, match=r"expected finite values, got nan at sample 3"):
        Recording(np.array([0.0, 0.01, 0.02, np.nan]), *rest)
