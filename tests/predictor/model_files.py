"""Helpers of the model-file tests: copies of a saved model file with its content edited.

A model file (format ``predictor-model``) is an npz archive holding a JSON ``meta`` string and
the fitted arrays; these helpers decode it, apply an edit and write the damaged copy.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

#: The small IntentionModel configuration the model-file tests fit and save.
CFG = {"n_basis": 6, "noise": 1e-4, "n_durations": 15}


def rewrite(
    src: Path,
    dst: Path,
    meta: Callable[[dict], object] | None = None,
    arrays: Callable[[dict], None] | None = None,
) -> Path:
    """Write a copy of the model file ``src`` to ``dst`` with its meta and arrays edited.

    ``meta`` receives the decoded meta dict and edits it in place (or returns a replacement);
    ``arrays`` edits the dict of the other arrays in place.
    """
    raw = dict(np.load(src, allow_pickle=False))
    decoded = json.loads(str(raw.pop("meta")))
    if meta is not None:
        replaced = meta(decoded)
        decoded = decoded if replaced is None else replaced
    if arrays is not None:
        arrays(raw)
    np.savez(dst, meta=np.array(json.dumps(decoded)), **raw)
    return dst


def set_meta(key: str, value: object) -> Callable[[dict], None]:
    """An edit of the meta dict that sets ``key`` to ``value``."""
    return lambda m: m.__setitem__(key, value)


def edit_array(key: str, fn: Callable[[np.ndarray], np.ndarray]) -> Callable[[dict], None]:
    """An edit of the arrays that replaces the array ``key`` by ``fn`` of a copy of it."""
    return lambda a: a.__setitem__(key, fn(np.array(a[key])))


def assert_refused(
    saved: Path,
    dst: Path,
    meta: Callable[[dict], object] | None,
    arrays: Callable[[dict], None] | None,
    pattern: str,
) -> None:
    """Check that ``load_model`` refuses the damaged copy of ``saved`` with a ValueError whose
    message starts with the file's path and, after it, matches ``pattern``."""
    from predictor.serialization import load_model

    path = rewrite(saved, dst, meta, arrays)
    with pytest.raises(ValueError) as err:
        load_model(path)
    message = str(err.value)
    assert message.startswith(f"{path}: "), message
    assert re.search(pattern, message[len(f"{path}: ") :]), message
