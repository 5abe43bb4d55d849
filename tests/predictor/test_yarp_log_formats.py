"""The YARP datadumper logs of the 2017 real-robot recordings, as the seed-data README defines them.

``data.log`` holds lines ``<seq> <unix time> <values...>``; the Cartesian controller's
``state:o`` carries ``x y z ax ay az theta`` (axis-angle orientation, unit axis) and
``cartesianEndEffectorWrench:o`` carries ``fx fy fz mx my mz |f| |m|``. The two logs of a
session are aligned by their time stamps: the wrench is interpolated onto the state stamps and
the recording trimmed to the interval both cover. Small synthetic port folders in ``tmp_path``;
the stamps are multiples of 0.25 s so that they are exact in the files and in binary.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from predictor.io import (
    RecordingFormatError,
    load_dataset,
    load_recordings,
    load_yarp_log,
    load_yarp_session,
)

T0 = 1_500_000_000.0
DT = 0.25


def _write_log(folder, stamps, values):
    folder.mkdir(parents=True, exist_ok=True)
    rows = [
        f"{i} {s:.6f} " + " ".join(f"{v:.17g}" for v in np.atleast_1d(row))
        for i, (s, row) in enumerate(zip(stamps, values, strict=True))
    ]
    (folder / "data.log").write_text("\n".join(rows) + "\n")
    (folder / "info.log").write_text("Type: Bottle;\n[1500000000.0] /port [connected]\n")
    return folder


def _state(n, axis=(0.0, 0.6, -0.8), angle=2.8):
    return np.column_stack(
        [
            np.linspace(-0.3, -0.2, n),
            np.full(n, -0.1),
            np.full(n, 0.1),
            np.tile([*axis, angle], (n, 1)),
        ]
    )


def _wrench(n, fx):
    return np.column_stack([np.full(n, fx), np.zeros((n, 5)), np.full(n, abs(fx)), np.zeros(n)])


def _stamps(n, start=0):
    return T0 + DT * (start + np.arange(n))


def test_log_of_any_width_is_read_as_seq_time_values(tmp_path):
    """Without ``n_values`` every line must have the first line's width; one value is enough."""
    folder = _write_log(tmp_path / "port", _stamps(4), np.arange(4.0)[:, None])
    stamps, values = load_yarp_log(folder)
    np.testing.assert_array_equal(stamps, _stamps(4))
    np.testing.assert_array_equal(values, np.arange(4.0)[:, None])
    # the data.log file itself may be passed as well
    stamps2, values2 = load_yarp_log(folder / "data.log")
    np.testing.assert_array_equal(stamps2, stamps)
    np.testing.assert_array_equal(values2, values)
    _write_log(tmp_path / "wide", _stamps(3), np.ones((3, 5)))
    assert load_yarp_log(tmp_path / "wide")[1].shape == (3, 5)


def test_lines_without_values_are_refused(tmp_path):
    (tmp_path / "port").mkdir()
    (tmp_path / "port" / "data.log").write_text(f"0 {T0:.6f}\n1 {T0 + DT:.6f}\n")
    with pytest.raises(
        RecordingFormatError, match=r"expected '<seq> <time> <values...>' lines, got 2 columns"
    ):
        load_yarp_log(tmp_path / "port")


def test_missing_data_log_is_a_format_error(tmp_path):
    (tmp_path / "state:o").mkdir()
    (tmp_path / "state:o" / "info.log").write_text("Type: Bottle;\n")
    with pytest.raises(RecordingFormatError, match=r"expected a YARP data.log in .*state:o"):
        load_yarp_log(tmp_path / "state:o")
    with pytest.raises(RecordingFormatError, match="expected a YARP data.log"):
        load_yarp_session(tmp_path / "state:o")


def test_state_lines_must_carry_seven_values(tmp_path):
    """``x y z ax ay az theta``: a state line with six values is refused (2 + 6 = 8 columns)."""
    _write_log(tmp_path / "state:o", _stamps(3), _state(3)[:, :6])
    with pytest.raises(RecordingFormatError, match="line 1: expected 9 columns, got 8"):
        load_yarp_session(tmp_path / "state:o")


def test_wrench_lines_must_carry_eight_values(tmp_path):
    _write_log(tmp_path / "state:o", _stamps(3), _state(3))
    _write_log(tmp_path / "w", _stamps(3), _wrench(3, 1.0)[:, :6])
    with pytest.raises(RecordingFormatError, match="line 1: expected 10 columns, got 8"):
        load_yarp_session(tmp_path / "state:o", tmp_path / "w")


def test_decreasing_time_stamps_are_refused(tmp_path):
    stamps = _stamps(4)[[0, 1, 3, 2]]
    _write_log(tmp_path / "state:o", stamps, _state(4))
    with pytest.raises(RecordingFormatError, match="line 4: expected strictly increasing time"):
        load_yarp_session(tmp_path / "state:o")


def test_a_zero_axis_is_refused(tmp_path):
    """One zero axis among valid rows is enough to refuse the log (no silent NaN)."""
    state = _state(4)
    state[2, 3:6] = 0.0
    _write_log(tmp_path / "state:o", _stamps(4), state)
    with pytest.raises(
        RecordingFormatError, match="expected unit axis-angle axes, got a zero axis"
    ):
        load_yarp_session(tmp_path / "state:o")


def test_orientation_is_the_logged_rotation_as_a_unit_quaternion(tmp_path):
    """The quaternion (w, x, y, z) is the axis-angle rotation of the log; an axis that is not
    exactly unit (rounded in the log) is taken for its direction, the angle from theta."""
    axis = np.array([-0.039151, 0.601265, -0.79809])  # the README's fixed hand orientation
    angle = 2.851949
    state = _state(3, axis=tuple(1.01 * axis), angle=angle)  # 1 % too long
    _write_log(tmp_path / "state:o", _stamps(3), state)
    rec = load_yarp_session(tmp_path / "state:o")
    q = rec.orientation
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    expected = Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_quat()  # x y z w
    expected = np.r_[expected[3], expected[:3]]
    np.testing.assert_allclose(q, np.tile(expected, (3, 1)), atol=1e-12)
    np.testing.assert_allclose(expected, [0.1443, -0.0387, 0.5950, -0.7897], atol=1e-4)


def test_without_a_wrench_log_the_wrench_is_zero_and_invalid(tmp_path):
    _write_log(tmp_path / "state:o", _stamps(5), _state(5))
    rec = load_yarp_session(tmp_path / "state:o", task="left")
    assert rec.wrench_valid.dtype == np.bool_ and not rec.wrench_valid.any()
    np.testing.assert_array_equal(rec.wrench, np.zeros((5, 6)))
    assert rec.task == "left" and rec.source == str(tmp_path / "state:o")
    np.testing.assert_array_equal(rec.time, DT * np.arange(5))
    np.testing.assert_array_equal(rec.position, _state(5)[:, :3])


def test_wrench_is_interpolated_onto_the_state_stamps(tmp_path):
    """Force and moment (not the two norms) at the state stamps; valid flags are booleans."""
    n = 8
    _write_log(tmp_path / "state:o", _stamps(n), _state(n))
    w_stamps = _stamps(n) + 0.5 * DT  # the wrench log starts half a sample later
    w = np.column_stack([np.arange(n), 2 * np.arange(n), np.zeros((n, 4)), np.full((n, 2), 9.0)])
    _write_log(tmp_path / "w", w_stamps, w)
    rec = load_yarp_session(tmp_path / "state:o", tmp_path / "w")
    assert rec.n_samples == n - 1  # the first state sample lies before the wrench log
    assert rec.wrench_valid.dtype == np.bool_ and rec.wrench_valid.all()
    np.testing.assert_allclose(rec.wrench[:, 0], np.arange(n - 1) + 0.5, atol=1e-9)
    np.testing.assert_allclose(rec.wrench[:, 1], 2 * np.arange(n - 1) + 1.0, atol=1e-9)
    np.testing.assert_array_equal(rec.time, DT * np.arange(n - 1))


def test_an_overlap_of_two_samples_is_enough_and_one_is_not(tmp_path):
    """The recording is trimmed to the stamps both logs cover (bounds included); it needs two."""
    _write_log(tmp_path / "state:o", _stamps(10), _state(10))
    _write_log(tmp_path / "two", _stamps(2, start=8), _wrench(2, 1.0))  # covers stamps 8 and 9
    rec = load_yarp_session(tmp_path / "state:o", tmp_path / "two")
    assert rec.n_samples == 2
    np.testing.assert_array_equal(rec.position, _state(10)[8:, :3])
    _write_log(tmp_path / "one", _stamps(2, start=9), _wrench(2, 1.0))  # covers stamp 9 only
    with pytest.raises(RecordingFormatError, match="expected overlapping time stamps"):
        load_yarp_session(tmp_path / "state:o", tmp_path / "one")


def test_the_overlapping_wrench_log_is_chosen_whatever_its_name(tmp_path):
    """Among several wrench port groups of a session, the one overlapping the state log in time
    (at least two state stamps, bounds included) is taken, even when it sorts last."""
    session = tmp_path / "task" / "s"
    _write_log(session / "state" / "state:o", _stamps(10), _state(10))
    _write_log(session / "a" / "cartesianEndEffectorWrench:o", _stamps(10, 100), _wrench(10, 5.0))
    _write_log(session / "c" / "cartesianEndEffectorWrench:o", _stamps(2, 8), _wrench(2, 3.0))
    (rec,) = load_recordings(tmp_path / "task")
    np.testing.assert_array_equal(rec.wrench[:, 0], 3.0)
    _write_log(session / "b" / "cartesianEndEffectorWrench:o", _stamps(2, 9), _wrench(2, 4.0))
    (rec,) = load_recordings(tmp_path / "task", task="up")
    assert rec.task == "up"
    # c covers state stamps 8 and 9 exactly; b only stamp 9; a none
    assert rec.n_samples == 2
    np.testing.assert_array_equal(rec.wrench[:, 0], 3.0)


def test_a_wrench_port_without_data_log_is_not_a_wrench_log(tmp_path):
    """A port folder holding only ``info.log`` (connected, nothing received) is ignored."""
    session = tmp_path / "task" / "s1"
    _write_log(session / "state:o", _stamps(5), _state(5))
    (session / "cartesianEndEffectorWrench:o").mkdir()
    (session / "cartesianEndEffectorWrench:o" / "info.log").write_text("Type: Bottle;\n")
    (rec,) = load_recordings(tmp_path / "task")
    assert rec.n_samples == 5 and not rec.wrench_valid.any()


def test_missing_folders_are_named(tmp_path):
    with pytest.raises(RecordingFormatError, match="expected a folder of recordings, got missing"):
        load_recordings(tmp_path / "nowhere")
    with pytest.raises(RecordingFormatError, match="expected a dataset folder, got missing path"):
        load_dataset(tmp_path / "nowhere")


def test_a_hidden_folder_with_recordings_is_a_task(tmp_path):
    """Hidden folders are skipped only when they hold no recording."""
    _write_log(tmp_path / "up" / "s" / "state:o", _stamps(3), _state(3))
    _write_log(tmp_path / ".aside" / "s" / "state:o", _stamps(4), _state(4))
    data = load_dataset(tmp_path)
    assert list(data) == [".aside", "up"]
    assert [r.n_samples for r in data[".aside"]] == [4]


def test_port_folders_are_named_exactly(tmp_path):
    """Only ``state:o`` and ``state:o_<N>`` are state ports (``cartesianEndEffectorWrench:o``
    likewise): copies such as ``state:o_old`` or ``...:o.bak`` are not read."""
    session = tmp_path / "task" / "s1"
    _write_log(session / "state:o", _stamps(5), _state(5))
    for name in ("state:o_old", "state:o_", "state:o.bak"):
        _write_log(session / name, _stamps(3), _state(3))
    _write_log(session / "cartesianEndEffectorWrench:o.bak", _stamps(5), _wrench(5, 7.0))
    _write_log(session / "cartesianEndEffectorWrench:o_1x", _stamps(5), _wrench(5, 8.0))
    (rec,) = load_recordings(tmp_path / "task")
    assert rec.source == str(session / "state:o")
    assert not rec.wrench_valid.any()  # neither wrench copy is taken


def test_flat_sessions_with_numbered_ports_keep_their_own_wrench(tmp_path):
    """``task/s{1,2}/state:o_00001``: the session without a wrench log does not borrow the
    other session's ``cartesianEndEffectorWrench:o_00001``."""
    _write_log(tmp_path / "task" / "s1" / "state:o_00001", _stamps(5), _state(5))
    _write_log(
        tmp_path / "task" / "s1" / "cartesianEndEffectorWrench:o_00001", _stamps(5), _wrench(5, 2.0)
    )
    _write_log(tmp_path / "task" / "s2" / "state:o_00001", _stamps(5), _state(5))
    first, second = load_recordings(tmp_path / "task")
    np.testing.assert_array_equal(first.wrench[:, 0], 2.0)
    assert first.wrench_valid.all() and not second.wrench_valid.any()
