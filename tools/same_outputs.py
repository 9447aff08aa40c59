"""Are two output folders the same run? Compares every ``summary.json`` and ``results.csv``
under two folders (written by two commits of this project, or two machines), value by value,
leaving out what only names how it was produced (versions, commit, platform, timings).

Prints one line per file: identical, or the largest absolute and relative difference and the
key where it occurs; exits 1 when any value differs by more than ``--rtol`` (default 0: the
same code on the same machine and versions gives the same bits).

    .venv/bin/python tools/same_outputs.py OLD_DIR NEW_DIR [--rtol R]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib
import sys
from collections.abc import Iterator
from typing import Any

from analytic.core.errors import ParameterError
from mecanum_mj.lifecycle import run_command

FILES = ("summary.json", "results.csv")
"""The files compared, wherever they lie under the two folders."""

RECORDED = ("provenance", "versions_id", "version_sets", "wall_s")
"""Keys (and CSV columns) that record how or where a run was made, not what it computed:
compared as present, not by value."""


def _leaves(value: Any, key: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted key, leaf) of a JSON value, skipping :data:`RECORDED` subtrees."""
    if isinstance(value, dict):
        for k, v in value.items():
            if k in RECORDED:
                continue
            yield from _leaves(v, f"{key}.{k}" if key else k)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _leaves(v, f"{key}[{i}]")
    else:
        yield key, value


def _rows(path: pathlib.Path) -> Iterator[tuple[str, Any]]:
    with path.open(newline="", encoding="utf-8") as fh:
        for i, row in enumerate(csv.DictReader(fh)):
            for k, v in row.items():
                if k in RECORDED:
                    continue
                try:
                    yield f"row {i}.{k}", float(v)
                except (TypeError, ValueError):
                    yield f"row {i}.{k}", v


def _values(path: pathlib.Path) -> dict[str, Any]:
    if path.suffix == ".csv":
        return dict(_rows(path))
    return dict(_leaves(json.loads(path.read_text(encoding="utf-8"))))


def compare_file(old: pathlib.Path, new: pathlib.Path) -> tuple[float, float, str]:
    """Largest absolute and relative difference of two files' values, and its key; keys in
    one file only, or unequal non-numbers, count as an infinite difference."""
    a, b = _values(old), _values(new)
    worst = (0.0, 0.0, "")
    for key in sorted(set(a) | set(b)):
        if key not in a or key not in b:
            return math.inf, math.inf, f"{key} (in one file only)"
        x, y = a[key], b[key]
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) \
                and not isinstance(x, bool) and not isinstance(y, bool):
            if math.isnan(x) and math.isnan(y):
                continue
            diff = abs(x - y)
            rel = diff / max(abs(x), abs(y)) if diff else 0.0
            if rel > worst[1] or (diff > worst[0] and not worst[1]):
                worst = (diff, rel, key)
        elif x != y:
            return math.inf, math.inf, f"{key} ({x!r} != {y!r})"
    return worst


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", type=pathlib.Path)
    parser.add_argument("new", type=pathlib.Path)
    parser.add_argument("--rtol", type=float, default=0.0,
                        help="largest relative difference accepted (default 0)")
    args = parser.parse_args(argv)

    def command() -> int:
        for name, folder in (("old", args.old), ("new", args.new)):
            if not folder.is_dir():
                raise ParameterError(name, str(folder), "must be an existing folder")
        if not (math.isfinite(args.rtol) and args.rtol >= 0):
            raise ParameterError("--rtol", args.rtol, "must be a finite number >= 0")
        found = sorted(p.relative_to(args.old) for name in FILES
                       for p in args.old.rglob(name))
        if not found:
            raise ParameterError("old", str(args.old), f"holds none of {', '.join(FILES)}")
        failed = 0
        for rel in found:
            if not (args.new / rel).is_file():
                print(f"{rel}: missing in {args.new}")
                failed += 1
                continue
            diff, ratio, key = compare_file(args.old / rel, args.new / rel)
            if diff == 0.0:
                print(f"{rel}: identical")
            else:
                print(f"{rel}: largest difference {diff:.3g} ({ratio:.3g} relative) at {key}")
                failed += ratio > args.rtol
        return 1 if failed else 0

    return run_command("same_outputs", command)


if __name__ == "__main__":
    sys.exit(main())
