"""File helpers shared by the writers: a file is either written whole or not at all."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replaced_atomically(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``, moved onto ``path`` when the block succeeds.

    The caller writes the temporary file; only a block that finishes without an exception
    replaces ``path`` (``os.replace``, atomic on POSIX within a file system), so an error or
    an interruption half way leaves any earlier file at ``path`` untouched and no partial
    file behind. The folder of ``path`` is created if needed.

    Parameters
    ----------
    path : str or Path
        The file to write.

    Yields
    ------
    Path
        The temporary file to write (``.<name>.<pid>.tmp`` in the same folder).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
