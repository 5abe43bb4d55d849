"""Readers of the 2017 file formats, on small synthetic files and on the seed data."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from predictor.io import (
    Recording,
    RecordingFormatError,
    find_recordings,
    load_dataset,
    load_record,
    load_recordings,
    load_yarp_session,
    save_record,
)


def _write_record(path, n=20, placeholder_rows=(), seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    hand = np.column_stack(
        [-0.26 - 0.001 * np.arange(n), np.full(n, -0.1), 0.05 + 0.002 * np.arange(n)]
    )
    wrench = rng.normal(size=(n, 6))
    wrench[list(placeholder_rows)] = -1.0
    device = np.column_stack([-(hand[:, 0] + 0.3), -(hand[:, 1] + 0.1), hand[:, 2] - 0.1])
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, np.column_stack([t + 3e-6, device, wrench, hand]))
    return t, hand, wrench


def test_record_columns_and_time_origin(tmp_path):
    t, hand, wrench = _write_record(tmp_path / "record0.txt")
    rec = load_record(tmp_path / "record0.txt", task="up")
    assert rec.time[0] == 0.0
    np.testing.assert_allclose(rec.time, t, atol=1e-12)
    np.testing.assert_allclose(rec.position, hand)
    np.testing.assert_allclose(rec.wrench, wrench)
    assert rec.wrench_valid.all() and rec.task == "up" and rec.orientation is None


def test_record_placeholders_are_marked_and_interpolated(tmp_path):
    _, _, wrench = _write_record(tmp_path / "record0.txt", placeholder_rows=(5,))
    rec = load_record(tmp_path / "record0.txt")
    assert not rec.wrench_valid[5] and rec.wrench_valid.sum() == 19
    np.testing.assert_allclose(rec.wrench[5], 0.5 * (wrench[4] + wrench[6]), rtol=1e-9)


def test_record_trailing_blank_line_is_ignored(tmp_path):
    _write_record(tmp_path / "record0.txt", n=10)
    with open(tmp_path / "record0.txt", "a") as f:
        f.write("\n\n")
    assert load_record(tmp_path / "record0.txt").n_samples == 10


def test_recording_arrays_are_read_only(tmp_path):
    _write_record(tmp_path / "record0.txt")
    rec = load_record(tmp_path / "record0.txt")
    with pytest.raises(ValueError):
        rec.position[0, 0] = 1.0


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("0 " * 13 + "\n" + "0.01 " * 12 + "\n", "expected 13 columns, got 12"),
        ("0 " * 13 + "\n" + "0.01 " * 12 + "abc\n", "expected numbers"),
        ("0 " * 13 + "\n" + "0.01 " * 12 + "nan\n", "expected finite numbers"),
        ("0 " * 13 + "\n", "expected at least 2 samples, got 1"),
        ("", "expected at least 2 samples, got 0"),
        ("0.02 " * 13 + "\n" + "0.01 " * 13 + "\n", "strictly increasing"),
        # the line is the file's line, blank lines counted
        ("0 " * 13 + "\n" + "0.01 " * 14 + "\n", r"line 2: expected 13 columns, got 14"),
        ("0 " * 13 + "\n\n" + "0.01 " * 3 + "\n", r"line 3: expected 13 columns, got 3"),
        ("0 " * 13 + "\n" + "0.01 " * 12 + "inf\n", r"line 2: expected finite numbers"),
        ("0 " * 12 + "x\n" + "0.01 " * 13 + "\n", r"line 1: expected numbers, got '0 0 .* x'"),
        ("\n \n\t\n", r"expected at least 2 samples, got 0 \(empty file\)"),
    ],
)
def test_malformed_record_raises_with_expected_and_got(tmp_path, content, message):
    path = tmp_path / "record0.txt"
    path.write_text(content)
    with pytest.raises(RecordingFormatError, match=message):
        load_record(path)


def test_missing_file_and_empty_folder(tmp_path):
    with pytest.raises(RecordingFormatError, match="missing path"):
        load_record(tmp_path / "record9.txt")
    with pytest.raises(RecordingFormatError, match="found none"):
        load_recordings(tmp_path)
    with pytest.raises(RecordingFormatError, match="found none"):
        load_dataset(tmp_path)


def test_a_folder_named_like_a_record_is_a_format_error(tmp_path):
    """A directory called record1.txt crashed with AttributeError ('NoneType' ... 'group')."""
    (tmp_path / "record1.txt").mkdir()
    with pytest.raises(RecordingFormatError, match="expected a state:o port folder"):
        load_recordings(tmp_path)


def test_save_record_round_trip(tmp_path):
    _write_record(tmp_path / "a" / "record0.txt", placeholder_rows=(3, 4))
    rec = load_record(tmp_path / "a" / "record0.txt")
    out = save_record(tmp_path / "b" / "record0.txt", rec)
    back = load_record(out)
    np.testing.assert_allclose(back.position, rec.position, atol=1e-9)
    np.testing.assert_allclose(back.time, rec.time, atol=1e-9)
    np.testing.assert_array_equal(back.wrench_valid, rec.wrench_valid)
    np.testing.assert_allclose(back.wrench, rec.wrench, atol=1e-7)
    raw = np.loadtxt(out)
    np.testing.assert_allclose(raw[:, 1], -(raw[:, 10] + 0.3), atol=1e-9)


def test_dataset_discovery_any_depth_and_numeric_order(tmp_path):
    for k in (0, 2, 10):
        _write_record(tmp_path / "up" / "alice" / "s1" / f"record{k}.txt", n=10 + k)
    _write_record(tmp_path / "down" / "record0.txt")
    (tmp_path / "down" / "notes.txt").write_text("not a record")
    paths = find_recordings(tmp_path / "up")
    assert [p.name for p in paths] == ["record0.txt", "record2.txt", "record10.txt"]
    data = load_dataset(tmp_path)
    assert list(data) == ["down", "up"]
    assert [r.n_samples for r in data["up"]] == [10, 12, 20]
    assert all(r.task == "up" for r in data["up"])
    with pytest.raises(RecordingFormatError, match=r"expected task folders \['left'\]"):
        load_dataset(tmp_path, tasks=["up", "left"])


def test_dataset_is_not_half_loaded(tmp_path):
    _write_record(tmp_path / "up" / "record0.txt")
    (tmp_path / "up" / "record1.txt").write_text("1 2 3\n4 5 6\n")
    with pytest.raises(RecordingFormatError, match="record1.txt, line 1"):
        load_dataset(tmp_path)


def _write_yarp(folder, stamps, values):
    folder.mkdir(parents=True)
    rows = [
        f"{i} {s:.6f} " + " ".join(f"{v:.9g}" for v in row)
        for i, (s, row) in enumerate(zip(stamps, values, strict=True))
    ]
    (folder / "data.log").write_text("\n".join(rows) + "\n")
    (folder / "info.log").write_text("Type: Bottle;\n[1500000000.0] /port [connected]\n")


def test_yarp_session_alignment_and_quaternion_hemisphere(tmp_path):
    n = 50
    t0 = 1_500_000_000.0
    stamps = t0 + 0.01 * np.arange(n)
    angles = np.linspace(2.9, 3.3, n)  # crosses pi: YARP flips the axis, the angle stays < pi
    rotvec = np.outer(angles, [0.0, 0.6, -0.8])
    rot = Rotation.from_rotvec(rotvec)
    rv = rot.as_rotvec()
    ang = np.linalg.norm(rv, axis=1)
    state = np.column_stack(
        [np.linspace(-0.3, -0.2, n), np.full(n, -0.1), np.full(n, 0.1), rv / ang[:, None], ang]
    )
    session = tmp_path / "task" / "s"
    _write_yarp(session / "state" / "state:o_00003", stamps, state)
    w_stamps = t0 + 0.03 + 0.01 * np.arange(n - 5)
    force = np.column_stack(
        [np.full(n - 5, 1.0), 2.0 * (w_stamps - t0), np.zeros((n - 5, 4)), np.ones((n - 5, 2))]
    )
    _write_yarp(
        session / "cartesianEndEffectorWrench" / "cartesianEndEffectorWrench:o_00003",
        w_stamps,
        force,
    )
    # another session's wrench must not be picked up
    _write_yarp(
        session / "cartesianEndEffectorWrench" / "cartesianEndEffectorWrench:o", w_stamps, force * 0
    )
    recs = load_recordings(tmp_path / "task")
    assert len(recs) == 1
    rec = recs[0]
    assert rec.time[0] == 0.0 and rec.n_samples == n - 3 - 2
    np.testing.assert_allclose(rec.wrench[:, 1], 2.0 * (stamps[3 : n - 2] - t0), atol=1e-5)
    q = rec.orientation
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0.99)  # no sign flips
    # the same rotations as written
    back = Rotation.from_quat(np.column_stack([q[:, 1:], q[:, 0]]))
    assert np.all((back.inv() * rot[3 : n - 2]).magnitude() < 1e-6)


def test_yarp_without_overlap_raises(tmp_path):
    _write_yarp(tmp_path / "state:o", [1.0, 2.0], np.tile([0, 0, 0, 1, 0, 0, 0.1], (2, 1)))
    _write_yarp(tmp_path / "w", [5.0, 6.0], np.zeros((2, 8)))
    with pytest.raises(RecordingFormatError, match="overlapping"):
        load_yarp_session(tmp_path / "state:o", tmp_path / "w")


def test_recording_shape_validation():
    with pytest.raises(ValueError, match=r"position: expected shape \(3, 3\)"):
        Recording(np.zeros(3), np.zeros((3, 2)), np.zeros((3, 6)), np.ones(3, bool))


@pytest.mark.seed_data
def test_seed_data_counts_match_its_readme(seed_data):
    heights = load_dataset(seed_data / "heights")
    flt = load_dataset(seed_data / "FLT")
    assert {k: len(v) for k, v in heights.items()} == {"bottom": 40, "middle": 40, "top": 42}
    assert {k: len(v) for k, v in flt.items()} == {"front": 20, "left": 20, "top": 20}
    lengths = [r.n_samples for v in flt.values() for r in v]
    assert min(lengths) == 56 and max(lengths) == 115
    valid = np.concatenate([r.wrench_valid for v in heights.values() for r in v])
    assert 0.005 < 1 - valid.mean() < 0.05  # about 1.6 % placeholders
    start = np.mean([r.position[0] for v in heights.values() for r in v], axis=0)
    np.testing.assert_allclose(start, [-0.264, -0.096, 0.051], atol=2e-3)


def test_dataset_refuses_an_empty_task_folder(tmp_path):
    """B11: a task folder without recordings raises, with or without ``tasks=``."""
    _write_record(tmp_path / "up" / "record0.txt")
    (tmp_path / "down" / "notes").mkdir(parents=True)
    (tmp_path / "down" / "notes" / "readme.txt").write_text("no recording here")
    for kwargs in ({}, {"tasks": ["up", "down"]}):
        with pytest.raises(RecordingFormatError, match=r"found none in \['down'\]"):
            load_dataset(tmp_path, **kwargs)
    assert list(load_dataset(tmp_path, tasks=["up"])) == ["up"]  # only the requested ones


def test_dataset_ignores_hidden_folders_without_recordings(tmp_path):
    _write_record(tmp_path / "up" / "record0.txt")
    (tmp_path / ".ipynb_checkpoints").mkdir()
    (tmp_path / "__pycache__").mkdir()
    (tmp_path / "index.csv").write_text("task,file\n")  # files beside the tasks are ignored
    assert list(load_dataset(tmp_path)) == ["up"]


def _yarp_state(n, x0=-0.3):
    return np.column_stack(
        [
            np.linspace(x0, x0 + 0.1, n),
            np.full(n, -0.1),
            np.full(n, 0.1),
            np.tile([0, 0.6, -0.8, 2.8], (n, 1)),
        ]
    )


def _yarp_wrench(n, fx):
    return np.column_stack([np.full(n, fx), np.zeros((n, 5)), np.full(n, abs(fx)), np.zeros(n)])


def test_yarp_flat_sessions_each_get_their_own_wrench(tmp_path):
    """B12: ``task/s{1,2}/{state:o, cartesianEndEffectorWrench:o}``: no session borrows another's
    wrench, even when the recordings have the same time stamps."""
    stamps = 1_500_000_000.0 + 0.01 * np.arange(20)
    for s, fx in (("s1", 1.0), ("s2", 2.0)):
        _write_yarp(tmp_path / "task" / s / "state:o", stamps, _yarp_state(20))
        _write_yarp(
            tmp_path / "task" / s / "cartesianEndEffectorWrench:o", stamps, _yarp_wrench(20, fx)
        )
    # a third session without a wrench log gets none (not a neighbour's)
    _write_yarp(tmp_path / "task" / "s3" / "state:o", stamps, _yarp_state(20))
    recs = load_recordings(tmp_path / "task")
    assert [r.source.split("/")[-2] for r in recs] == ["s1", "s2", "s3"]
    np.testing.assert_array_equal(recs[0].wrench[:, 0], 1.0)
    np.testing.assert_array_equal(recs[1].wrench[:, 0], 2.0)
    assert recs[0].wrench_valid.all() and recs[1].wrench_valid.all()
    assert not recs[2].wrench_valid.any()


def test_yarp_several_wrench_candidates_are_told_apart_by_time(tmp_path):
    t0 = 1_500_000_000.0
    session = tmp_path / "task" / "s"
    stamps = t0 + 0.01 * np.arange(20)
    _write_yarp(session / "state" / "state:o", stamps, _yarp_state(20))
    # two wrench port groups: one recorded at another time, one overlapping the state log
    _write_yarp(
        session / "old" / "cartesianEndEffectorWrench:o", stamps + 100.0, _yarp_wrench(20, 5.0)
    )
    _write_yarp(session / "new" / "cartesianEndEffectorWrench:o", stamps, _yarp_wrench(20, 3.0))
    (rec,) = load_recordings(tmp_path / "task")
    np.testing.assert_array_equal(rec.wrench[:, 0], 3.0)
    # both overlapping: ambiguous, refused
    _write_yarp(session / "again" / "cartesianEndEffectorWrench:o", stamps, _yarp_wrench(20, 4.0))
    with pytest.raises(RecordingFormatError, match="expected one wrench log overlapping .* got 2"):
        load_recordings(tmp_path / "task")
