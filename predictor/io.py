"""Readers and writers for the demonstration files of the 2017 iCub ProMP software.

Two formats are supported:

``record<k>.txt``
    Plain text, one sample per line, 13 space-separated columns, no header: time (s), hand
    position in the haptic-device frame (3, m), wrench at the left end effector (force 3 N,
    moment 3 N m), hand (palm frame) position in the iCub root frame (3, m). Rows whose six
    wrench values are exactly -1 are placeholders (no force sample arrived in that cycle).
    Blank lines are ignored.

YARP datadumper logs
    One folder per recording session and port, each holding ``data.log`` (lines
    ``<seq> <unix time> <values...>``) and ``info.log``. The Cartesian controller's
    ``state:o`` carries ``x y z ax ay az theta`` (root-frame position and axis-angle
    orientation); ``cartesianEndEffectorWrench:o`` carries ``fx fy fz mx my mz |f| |m|``. The
    two logs of a session are aligned by their time stamps. A session folder holds its port
    folders directly (``task/s1/{state:o, cartesianEndEffectorWrench:o}``) or one folder per
    port group (``s/state/state:o_N``, ``s/cartesianEndEffectorWrench/...:o_N``).

Every reader validates its input completely before returning: a malformed file raises
:class:`RecordingFormatError` (a :class:`ValueError`) naming the file, the line and what was
expected, and nothing is returned half loaded.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from ._files import replaced_atomically

__all__ = [
    "RECORD_COLUMNS",
    "Recording",
    "RecordingFormatError",
    "find_recordings",
    "load_dataset",
    "load_record",
    "load_recordings",
    "load_yarp_log",
    "load_yarp_session",
    "save_record",
]

#: Column names of the 13-column ``record<k>.txt`` layout, in file order.
RECORD_COLUMNS: tuple[str, ...] = (
    "time",
    "device_x",
    "device_y",
    "device_z",
    "fx",
    "fy",
    "fz",
    "mx",
    "my",
    "mz",
    "hand_x",
    "hand_y",
    "hand_z",
)
_N_RECORD_COLUMNS = len(RECORD_COLUMNS)
_WRENCH_PLACEHOLDER = -1.0
_STATE_VALUES = 7  # x y z ax ay az theta
_WRENCH_VALUES = 8  # fx fy fz mx my mz |f| |m|
_RECORD_RE = re.compile(r"^record(\d+)\.txt$")
_STATE_DIR_RE = re.compile(r"^state:o(_\d+)?$")
_WRENCH_DIR_RE = re.compile(r"^cartesianEndEffectorWrench:o(_\d+)?$")


def _describe(path: Path) -> str:
    """Name what is at ``path`` for error messages: a missing path, a folder or a file."""
    if path.is_dir():
        return f"the folder {path}"
    if path.exists():
        return f"the file {path}"
    return f"missing path {path}"


class RecordingFormatError(ValueError):
    """A demonstration file or folder does not have the expected format."""


@dataclass(frozen=True)
class Recording:
    """One recorded demonstration: hand trajectory, wrench and optional orientation.

    Parameters
    ----------
    time : ndarray, shape (n_samples,)
        Time stamps in s, finite and strictly increasing (the readers shift them to start
        at 0; a recording built directly may start elsewhere).
    position : ndarray, shape (n_samples, 3)
        Hand (palm frame) position in the iCub root frame (x backward, y right, z up), in m.
    wrench : ndarray, shape (n_samples, 6)
        Force (N) and moment (N m) at the end effector. Placeholder samples are filled by
        linear interpolation between the valid neighbours (zeros when no sample is valid).
    wrench_valid : ndarray of bool, shape (n_samples,)
        True where the wrench was measured, False where it was filled in.
    orientation : ndarray, shape (n_samples, 4), optional
        Hand orientation as unit quaternions ``(w, x, y, z)``, sign-consistent along the
        recording (each in the hemisphere of its predecessor). None when not recorded.
    source : str
        Where the recording came from (file or folder path).
    task : str, optional
        Name of the task (class) the recording belongs to, when known.
    """

    time: NDArray[np.float64]
    position: NDArray[np.float64]
    wrench: NDArray[np.float64]
    wrench_valid: NDArray[np.bool_]
    orientation: NDArray[np.float64] | None = None
    source: str = ""
    task: str | None = None

    def __post_init__(self) -> None:
        n = len(self.time)
        shapes = {
            "time": (self.time.shape, (n,)),
            "position": (self.position.shape, (n, 3)),
            "wrench": (self.wrench.shape, (n, 6)),
            "wrench_valid": (self.wrench_valid.shape, (n,)),
        }
        if self.orientation is not None:
            shapes["orientation"] = (self.orientation.shape, (n, 4))
        for name, (got, expected) in shapes.items():
            if got != expected:
                raise ValueError(f"Recording.{name}: expected shape {expected}, got {got}")
        if not np.all(np.isfinite(self.time)):
            bad = int(np.flatnonzero(~np.isfinite(self.time))[0])
            raise ValueError(
                f"Recording.time: expected finite values, got {self.time[bad]} at sample {bad}"
            )
        steps = np.diff(self.time)
        if np.any(steps <= 0):
            bad = int(np.flatnonzero(steps <= 0)[0])
            raise ValueError(
                "Recording.time: expected strictly increasing time stamps, got "
                f"{float(self.time[bad])} then {float(self.time[bad + 1])} "
                f"at samples {bad}, {bad + 1}"
            )
        for name in ("time", "position", "wrench", "wrench_valid", "orientation"):
            value = getattr(self, name)
            if value is not None:
                value.setflags(write=False)

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return len(self.time)

    @property
    def duration(self) -> float:
        """Time between the first and the last sample, in s."""
        return float(self.time[-1] - self.time[0])

    def with_task(self, task: str | None) -> Recording:
        """Return a copy labelled with ``task``."""
        return replace(self, task=task)


def _parse_numeric_lines(
    path: Path, n_fields: int | None, skip_blank: bool = True
) -> tuple[NDArray[np.float64], list[int]]:
    """Parse a whitespace-separated numeric text file into a 2-D array.

    Parameters
    ----------
    path : Path
        File to read.
    n_fields : int or None
        Required number of fields on each line; None accepts any count as long as every
        line has the same count as the first.
    skip_blank : bool
        Ignore empty lines.

    Returns
    -------
    values : ndarray, shape (n_lines, n_fields)
    line_numbers : list of int
        1-based line number of each row, for error messages.
    """
    try:
        text = path.read_text()
    except UnicodeDecodeError as exc:
        raise RecordingFormatError(f"{path}: expected a text file, got undecodable bytes") from exc
    rows: list[list[float]] = []
    line_numbers: list[int] = []
    expected = n_fields
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields and skip_blank:
            continue
        if expected is None:
            expected = len(fields)
        if len(fields) != expected:
            raise RecordingFormatError(
                f"{path}, line {number}: expected {expected} columns, got {len(fields)}"
            )
        try:
            values = [float(f) for f in fields]
        except ValueError as exc:
            raise RecordingFormatError(
                f"{path}, line {number}: expected numbers, got {line.strip()!r}"
            ) from exc
        if not all(np.isfinite(values)):
            raise RecordingFormatError(
                f"{path}, line {number}: expected finite numbers, got {line.strip()!r}"
            )
        rows.append(values)
        line_numbers.append(number)
    if len(rows) < 2:
        raise RecordingFormatError(
            f"{path}: expected at least 2 samples, got {len(rows)}"
            + (" (empty file)" if not rows else "")
        )
    return np.asarray(rows, dtype=np.float64), line_numbers


def _check_increasing(path: Path, time: NDArray[np.float64], line_numbers: list[int]) -> None:
    steps = np.diff(time)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise RecordingFormatError(
            f"{path}, line {line_numbers[i]}: expected strictly increasing time stamps, "
            f"got {float(time[i])!r} after {float(time[i - 1])!r}"
        )


def _fill_placeholders(
    wrench: NDArray[np.float64], valid: NDArray[np.bool_], time: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Replace invalid wrench rows by linear interpolation in time between valid rows."""
    if valid.all():
        return wrench
    if not valid.any():
        return np.zeros_like(wrench)
    filled = wrench.copy()
    for j in range(wrench.shape[1]):
        filled[~valid, j] = np.interp(time[~valid], time[valid], wrench[valid, j])
    return filled


def load_record(path: str | Path, task: str | None = None) -> Recording:
    """Read a 2017 ``record<k>.txt`` file.

    Parameters
    ----------
    path : str or Path
        The file.
    task : str, optional
        Task label to attach.

    Returns
    -------
    Recording
        Hand position from columns 11-13 (root frame), wrench from columns 5-10 with the
        placeholder rows (all six exactly -1) marked invalid and interpolated, time from
        column 1 shifted to start at 0. No orientation.

    Raises
    ------
    RecordingFormatError
        If the file is missing, has rows with other than 13 columns, non-numbers,
        non-finite values, fewer than two samples or time stamps that do not increase.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingFormatError(f"expected a record<k>.txt file, got {_describe(path)}")
    data, line_numbers = _parse_numeric_lines(path, _N_RECORD_COLUMNS)
    time = data[:, 0]
    _check_increasing(path, time, line_numbers)
    wrench = data[:, 4:10]
    valid = ~np.all(wrench == _WRENCH_PLACEHOLDER, axis=1)
    return Recording(
        time=time - time[0],
        position=data[:, 10:13].copy(),
        wrench=_fill_placeholders(wrench, valid, time),
        wrench_valid=valid,
        orientation=None,
        source=str(path),
        task=task,
    )


def save_record(path: str | Path, recording: Recording) -> Path:
    """Write a recording in the 13-column ``record<k>.txt`` layout.

    The device columns are derived from the hand position as the 2017 software did,
    ``(-(x + 0.3), -(y + 0.1), z - 0.1)``; wrench rows marked invalid are written as the -1
    placeholder. The file is written to a temporary name and renamed, so that a failure
    never leaves a half-written file.

    Parameters
    ----------
    path : str or Path
        Destination file; its folder is created if needed.
    recording : Recording
        What to write.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    pos = recording.position
    device = np.column_stack([-(pos[:, 0] + 0.3), -(pos[:, 1] + 0.1), pos[:, 2] - 0.1])
    wrench = np.where(recording.wrench_valid[:, None], recording.wrench, _WRENCH_PLACEHOLDER)
    table = np.column_stack([recording.time, device, wrench, pos])
    with replaced_atomically(path) as tmp:
        np.savetxt(tmp, table, fmt="%.9g", delimiter=" ")
    return path


def load_yarp_log(
    folder: str | Path, n_values: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Read one YARP datadumper port folder (its ``data.log``).

    Parameters
    ----------
    folder : str or Path
        Folder holding ``data.log`` (or the ``data.log`` file itself).
    n_values : int, optional
        Required number of values after the sequence number and time stamp.

    Returns
    -------
    stamps : ndarray, shape (n_messages,)
        Unix time stamps, strictly increasing.
    values : ndarray, shape (n_messages, n_values)

    Raises
    ------
    RecordingFormatError
        If ``data.log`` is missing or malformed (ragged rows, non-numbers, decreasing time
        stamps, fewer than two messages).
    """
    folder = Path(folder)
    log = folder if folder.name == "data.log" else folder / "data.log"
    if not log.is_file():
        raise RecordingFormatError(f"expected a YARP data.log in {folder}, found none")
    width = None if n_values is None else n_values + 2
    data, line_numbers = _parse_numeric_lines(log, width)
    if data.shape[1] < 3:
        raise RecordingFormatError(
            f"{log}: expected '<seq> <time> <values...>' lines, got {data.shape[1]} columns"
        )
    stamps = data[:, 1]
    _check_increasing(log, stamps, line_numbers)
    return stamps, data[:, 2:]


def _axis_angle_to_quaternion(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Convert rows ``(ax, ay, az, theta)`` to sign-consistent ``(w, x, y, z)`` quaternions."""
    axis = values[:, :3]
    norm = np.linalg.norm(axis, axis=1, keepdims=True)
    if np.any(norm < 1e-9):
        raise RecordingFormatError("expected unit axis-angle axes, got a zero axis")
    rotvec = axis / norm * values[:, 3:4]
    xyzw = Rotation.from_rotvec(rotvec).as_quat()
    quat = np.column_stack([xyzw[:, 3], xyzw[:, :3]])
    # Hemisphere alignment: the axis flips when the angle crosses pi; q and -q are the same
    # rotation, so keep each quaternion on the side of its predecessor.
    for i in range(1, len(quat)):
        if quat[i] @ quat[i - 1] < 0:
            quat[i] = -quat[i]
    return quat


def load_yarp_session(
    state_dir: str | Path, wrench_dir: str | Path | None = None, task: str | None = None
) -> Recording:
    """Read one recording session of the real-robot YARP logs.

    Parameters
    ----------
    state_dir : str or Path
        Folder of the Cartesian controller's ``state:o`` port (``x y z ax ay az theta``).
    wrench_dir : str or Path, optional
        Folder of ``cartesianEndEffectorWrench:o`` (``fx fy fz mx my mz |f| |m|``). Its
        samples are linearly interpolated onto the state time stamps; the recording is
        trimmed to the interval that both logs cover. Without it the wrench is zero and
        marked invalid.
    task : str, optional
        Task label to attach.

    Returns
    -------
    Recording
        Time from the state stamps (shifted to start at 0), position, wrench and orientation
        quaternions.

    Raises
    ------
    RecordingFormatError
        If a log is malformed or the two logs do not overlap in time.
    """
    stamps, state = load_yarp_log(state_dir, _STATE_VALUES)
    orientation = _axis_angle_to_quaternion(state[:, 3:7])
    position = state[:, :3]
    n = len(stamps)
    if wrench_dir is None:
        wrench = np.zeros((n, 6))
        valid = np.zeros(n, dtype=bool)
    else:
        w_stamps, w_values = load_yarp_log(wrench_dir, _WRENCH_VALUES)
        keep = (stamps >= w_stamps[0]) & (stamps <= w_stamps[-1])
        if keep.sum() < 2:
            raise RecordingFormatError(
                f"expected overlapping time stamps in {state_dir} and {wrench_dir}, "
                f"got state [{stamps[0]:.3f}, {stamps[-1]:.3f}] and wrench "
                f"[{w_stamps[0]:.3f}, {w_stamps[-1]:.3f}]"
            )
        stamps, position, orientation = stamps[keep], position[keep], orientation[keep]
        wrench = np.column_stack([np.interp(stamps, w_stamps, w_values[:, j]) for j in range(6)])
        valid = np.ones(len(stamps), dtype=bool)
    return Recording(
        time=stamps - stamps[0],
        position=np.ascontiguousarray(position),
        wrench=wrench,
        wrench_valid=valid,
        orientation=orientation,
        source=str(state_dir),
        task=task,
    )


def _record_sort_key(path: Path) -> tuple:
    match = _RECORD_RE.match(path.name)
    return (str(path.parent), int(match.group(1)) if match else -1, path.name)


def _is_port_dir(path: Path, pattern: re.Pattern[str]) -> bool:
    return bool(pattern.match(path.name)) and (path / "data.log").is_file()


def _find_wrench_dir(state_dir: Path) -> Path | None:
    """Find the wrench port folder of the same session as ``state_dir``, if any.

    Two layouts are searched, in this order:

    * flat: the session folder holds its ports, ``session/{state:o, cartesianEndEffector
      Wrench:o}``: the siblings of ``state_dir``;
    * nested: one folder per port group, ``session/state/state:o_N`` and
      ``session/cartesianEndEffectorWrench/cartesianEndEffectorWrench:o_N``; folders that
      hold a ``state:o`` port of their own (another flat session) are not searched.

    The wrench port must carry the same numeric suffix (``_N``) as the state port. When
    several candidates remain at the first level that has any, the one whose time range
    overlaps the state log is taken; none or several overlapping raise.

    Raises
    ------
    RecordingFormatError
        If ``state_dir`` is not named like a ``state:o`` port folder, or several wrench logs
        could belong to the session and their time ranges do not single one out.
    """
    state_match = _STATE_DIR_RE.match(state_dir.name)
    if state_match is None:
        raise RecordingFormatError(f"expected a state:o port folder, got {state_dir}")
    suffix = state_match.group(1) or ""

    def matches(path: Path) -> bool:
        if not _is_port_dir(path, _WRENCH_DIR_RE):
            return False
        match = _WRENCH_DIR_RE.match(path.name)
        assert match is not None  # _is_port_dir matched the name
        return (match.group(1) or "") == suffix

    def holds_state(folder: Path) -> bool:
        return any(_is_port_dir(p, _STATE_DIR_RE) for p in folder.glob("state:o*"))

    session = state_dir.parent
    candidates = sorted(p for p in session.glob("*") if matches(p))
    if not candidates:
        candidates = sorted(
            p
            for p in session.parent.glob("*/*")
            if p.parent != session and matches(p) and not holds_state(p.parent)
        )
    if len(candidates) <= 1:
        return candidates[0] if candidates else None
    stamps, _ = load_yarp_log(state_dir, _STATE_VALUES)
    overlapping = []
    for candidate in candidates:
        w_stamps, _ = load_yarp_log(candidate, _WRENCH_VALUES)
        if np.count_nonzero((stamps >= w_stamps[0]) & (stamps <= w_stamps[-1])) >= 2:
            overlapping.append(candidate)
    if len(overlapping) != 1:
        raise RecordingFormatError(
            f"expected one wrench log overlapping the state log {state_dir} in time "
            f"[{stamps[0]:.3f}, {stamps[-1]:.3f}], got {len(overlapping)} among the candidates "
            f"{[str(c) for c in candidates]}; pass wrench_dir to load_yarp_session explicitly"
        )
    return overlapping[0]


def find_recordings(folder: str | Path) -> list[Path]:
    """List the recordings below ``folder``, at any depth, in a deterministic order.

    Parameters
    ----------
    folder : str or Path
        Folder to search.

    Returns
    -------
    list of Path
        ``record<k>.txt`` files (sorted by folder, then by k) followed by YARP ``state:o``
        port folders (sorted by path).
    """
    folder = Path(folder)
    records = sorted(
        (p for p in folder.rglob("*.txt") if _RECORD_RE.match(p.name)), key=_record_sort_key
    )
    states = sorted(
        p.parent for p in folder.rglob("data.log") if _STATE_DIR_RE.match(p.parent.name)
    )
    return records + states


def load_recordings(folder: str | Path, task: str | None = None) -> list[Recording]:
    """Load every recording found below ``folder`` (see :func:`find_recordings`).

    Parameters
    ----------
    folder : str or Path
        Folder to search, at any depth.
    task : str, optional
        Task label to attach to every recording.

    Returns
    -------
    list of Recording

    Raises
    ------
    RecordingFormatError
        If the folder does not exist, holds no recording, any recording is malformed, or
        several wrench logs could belong to a YARP session and their time ranges do not
        single one out (nothing is returned in that case).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise RecordingFormatError(f"expected a folder of recordings, got {_describe(folder)}")
    paths = find_recordings(folder)
    if not paths:
        raise RecordingFormatError(
            f"expected record<k>.txt files or YARP state:o folders below {folder}, found none"
        )
    out = []
    for path in paths:
        if path.is_dir():
            out.append(load_yarp_session(path, _find_wrench_dir(path), task=task))
        else:
            out.append(load_record(path, task=task))
    return out


def load_dataset(
    root: str | Path, tasks: Iterable[str] | None = None
) -> dict[str, list[Recording]]:
    """Load a dataset laid out as one sub-folder per task.

    Parameters
    ----------
    root : str or Path
        Folder whose immediate sub-folders are the tasks (for example
        ``seed-data/heights`` with ``bottom``, ``middle``, ``top``); the recordings of a task
        may lie at any depth below its folder.
    tasks : iterable of str, optional
        Load only these tasks (in this order); by default every sub-folder, sorted by name,
        except hidden ones (``.name``) and ``__pycache__`` that hold no recording.

    Returns
    -------
    dict of str to list of Recording
        Recordings per task, each labelled with its task.

    Raises
    ------
    RecordingFormatError
        If ``root`` is missing or has no task folder, a requested task is absent, a task
        folder holds no recording, or any file is malformed.
    """
    root = Path(root)
    if not root.is_dir():
        raise RecordingFormatError(f"expected a dataset folder, got {_describe(root)}")
    # hidden folders (.git, .ipynb_checkpoints, ...) are task folders only if they hold
    # recordings; every other sub-folder is a task folder and must hold one
    folders = {
        p.name: p
        for p in root.iterdir()
        if p.is_dir() and (not _is_hidden(p) or find_recordings(p))
    }
    if tasks is None:
        names = sorted(folders)
        if not names:
            raise RecordingFormatError(
                f"expected one sub-folder per task with recordings below {root}, found none"
            )
    else:
        names = list(tasks)
        missing = [t for t in names if t not in folders]
        if missing:
            raise RecordingFormatError(
                f"expected task folders {missing} below {root}, found only {sorted(folders)}"
            )
    # every task folder checked before anything is loaded
    empty = [name for name in names if not find_recordings(folders[name])]
    if empty:
        raise RecordingFormatError(
            f"expected record<k>.txt files or YARP state:o folders below every task folder of "
            f"{root}, found none in {empty}"
        )
    return {name: load_recordings(folders[name], task=name) for name in names}


def _is_hidden(folder: Path) -> bool:
    """Whether a folder is hidden (``.name``) or ``__pycache__``."""
    return folder.name.startswith(".") or folder.name == "__pycache__"
