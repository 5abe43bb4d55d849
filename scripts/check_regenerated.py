#!/usr/bin/env python
"""Compare result JSON files regenerated from their commands with the committed ones.

Every committed figure comes from a seeded command (the docs name it), so a re-run must give
the same rows. This compares the row lists written by ``evaluate.py``, ``seed_eval.py`` and
the transfer check: rows are matched by their identity keys (env, agent, release, dataset,
method, protocol, observed) and every other field must be equal, except the timings
(latencies, milliseconds per prediction), which depend on the machine's load, and the model
path (a re-run into a scratch folder names another one). Rows that share their identity keys
are matched in the order of the files. Fields that only the regenerated rows have (a newer
script writes more) are named, not compared. A committed file that is not a row list is skipped; a
regenerated file that is not one (e.g. truncated) when the committed one is counts as a
difference. Exit status 1 when a file differs.

Example::

    python scripts/check_regenerated.py docs/results/agent/v2 results/regen/v2
    python scripts/check_regenerated.py docs/results/predictor/sim_FLT_singles.json new.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

IDENTITY = ("env", "agent", "release", "dataset", "method", "protocol", "observed", "prediction")
IGNORED = {
    "latency_median_ms",
    "latency_p99_ms",
    "latency_max_ms",
    "ms_per_prediction",
    "model",
    "note",
}


def _rows(path: Path) -> list[dict]:
    data = json.loads(path.read_text())
    if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
        raise ValueError(f"{path}: expected a JSON list of row objects, got {type(data).__name__}")
    return data


def _key(row: dict) -> tuple:
    key = dict(row)
    if "method" in key:
        # seed_eval.py rows written before its --prediction option are MAP predictions
        key.setdefault("prediction", "map")
    return tuple(key.get(k) for k in IDENTITY)


def _label(key: tuple) -> str:
    return ", ".join(f"{n}={v}" for n, v in zip(IDENTITY, key, strict=True) if v is not None)


def _matched(old: list[dict], new: list[dict]) -> tuple[list[tuple[dict, dict | None]], list]:
    """Pair each committed row with its regenerated row (None if missing), by identity keys.

    Rows sharing their keys are paired in the order of the files. Also returns the keys of the
    regenerated rows left unpaired (one entry per row).
    """
    by_key: dict[tuple, list[dict]] = {}
    for r in new:
        by_key.setdefault(_key(r), []).append(r)
    out = []
    for row in old:
        same = by_key.get(_key(row))
        out.append((row, same.pop(0) if same else None))
    return out, [k for k, rs in by_key.items() for _ in rs]


def compare_rows(old: list[dict], new: list[dict]) -> list[str]:
    """List the differences between two row lists (empty when they agree), one line each.

    Rows are matched by their identity keys; rows sharing them, in the order of the files.
    """
    pairs_, extra = _matched(old, new)
    diffs = []
    for row, other in pairs_:
        label = _label(_key(row))
        if other is None:
            diffs.append(f"row {label}: missing from the new file")
            continue
        for field, value in row.items():
            if field in IGNORED or field in IDENTITY:
                continue
            if other.get(field) != value:
                diffs.append(f"row {label}: {field} {value!r} -> {other.get(field)!r}")
    diffs += [f"row {_label(k)}: only in the new file" for k in extra]
    return diffs


def new_fields(old: list[dict], new: list[dict]) -> list[str]:
    """Name the fields that matched regenerated rows have and their committed rows lack.

    Rows are matched as in :func:`compare_rows`; identity keys and ignored fields are left out.
    """
    extra: set[str] = set()
    for row, other in _matched(old, new)[0]:
        if other is not None:
            extra |= set(other) - set(row) - IGNORED - set(IDENTITY)
    return sorted(extra)


def pairs(old: Path, new: Path) -> list[tuple[Path, Path]]:
    """Pair committed and regenerated files: two files, or same-named files of two folders.

    In folders, ``*.config.json``, ``model_*.json`` and ``*.episodes.json`` are skipped (the
    configurations name their own paths and times; episodes are the rows' raw material).
    """
    if old.is_file() and new.is_file():
        return [(old, new)]
    if old.is_dir() and new.is_dir():
        return [(f, new / f.name) for f in _row_files(old) if (new / f.name).is_file()]
    raise ValueError(f"expected two files or two folders, got {old} and {new}")


def _row_files(folder: Path) -> list[Path]:
    """Return the JSON files of a folder that :func:`pairs` compares."""
    return [
        f
        for f in sorted(folder.glob("*.json"))
        if not f.name.endswith((".config.json", ".episodes.json"))
        and not f.name.startswith("model_")
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("committed", type=Path, help="committed file or folder")
    ap.add_argument("regenerated", type=Path, help="regenerated file or folder")
    args = ap.parse_args(argv)
    try:
        todo = pairs(args.committed, args.regenerated)
    except ValueError as exc:
        ap.error(str(exc))
    if not todo:
        ap.error(f"no file of {args.committed} has a namesake in {args.regenerated}")
    if args.committed.is_dir():
        left = [
            f.name for f in _row_files(args.committed) if not (args.regenerated / f.name).exists()
        ]
        if left:  # a partial re-run: said, not counted as a difference
            print(f"not regenerated (no namesake in {args.regenerated}): {', '.join(left)}")
    failed = 0
    for old, new in todo:
        try:
            old_rows = _rows(old)
        except ValueError as exc:
            print(f"{old.name}: skipped ({exc})")
            continue
        try:
            new_rows = _rows(new)
        except ValueError as exc:  # the committed file has rows: the re-run must have them too
            print(f"{old.name}: the regenerated file is not a row list ({exc})")
            failed += 1
            continue
        diffs = compare_rows(old_rows, new_rows)
        print(f"{old.name}: {'identical' if not diffs else f'{len(diffs)} differences'}")
        for d in diffs:
            print(f"  {d}")
        extra = new_fields(old_rows, new_rows)
        if extra:
            print(f"  fields only in the regenerated rows (not compared): {', '.join(extra)}")
        failed += bool(diffs)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
