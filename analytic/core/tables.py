"""The one reader of numeric CSV tables with a time column (torque profiles, desired paths).

One set of rules for every such file (:func:`read_time_table`):

- the file is a regular file of UTF-8 text, with or without a byte-order mark
  (:func:`analytic.core.inputs.read_input`);
- blank lines and lines starting with ``#`` are skipped;
- the first line left is the header: it names every required column once, in any order
  (other columns are ignored);
- every cell of a required column is a finite number; the times increase strictly, by at
  least :data:`MIN_TIME_STEP`;
- at most :data:`analytic.core.bounds.MAX_SAMPLES` rows.

Every message names the file, the line and the column (``path.csv:3 column 2 (x)``).
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from collections.abc import Sequence

import numpy as np

from analytic.core.bounds import MAX_SAMPLES
from analytic.core.errors import ParameterError, check_work
from analytic.core.inputs import read_input

MIN_TIME_STEP = 1e-6
"""Smallest step between two times of a table [s]: a tenth of the finest physics step of
any model (the contact model's smallest timestep, 1e-5 s), so no model can resolve samples
closer than that; closer samples make a spline through them overflow (its third derivative
goes as 1 / h^3)."""


@dataclasses.dataclass(frozen=True, eq=False)
class TimeTable:
    """The rows of a CSV table with a time column.

    Attributes:
      path: The file, as given.
      columns: The required columns, the time first.
      values: The numbers, shape (K, C), columns in the order of ``columns``.
      lines: The file's line (1-based) of each row, shape (K,).
      positions: The file's column (1-based) of each of ``columns``, shape (C,).
    """

    path: str
    columns: tuple[str, ...]
    values: np.ndarray
    lines: np.ndarray
    positions: tuple[int, ...]

    def where(self, row: int, column: str) -> str:
        """``file:line column k (name)`` of a cell, for messages."""
        return _cell(self.path, int(self.lines[row]), self.positions[self.columns.index(column)],
                     column)


def _cell(path: str, line: int, position: int, column: str) -> str:
    return f"{path}:{line} column {position} ({column})"


def read_time_table(path: str | os.PathLike[str], columns: Sequence[str], *, what: str,
                    min_rows: int = 1) -> TimeTable:
    """Read the CSV table ``path`` with the required ``columns`` (the time [s] first) under
    the rules of the module doc.

    Args:
      path: The file.
      columns: The required header names, the time column first.
      what: What the file is, for messages about the whole file (``csv``, ``path``).
      min_rows: Fewest data rows accepted.

    Raises:
      ParameterError: the file cannot be read or is not UTF-8 text, a header without a
        required column, a cell that is not a finite number, times that do not increase by
        at least :data:`MIN_TIME_STEP`, too few or too many rows; names the file, the line
        and the column.
    """
    name = os.fspath(path)
    columns = tuple(columns)
    text = read_input(name, what)
    kept = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    need = ",".join(columns)
    if not kept:
        raise ParameterError(what, name, f"is empty; needs a header {need}")
    check_work(what, name, len(kept) - 1, MAX_SAMPLES, "rows")
    try:
        rows = list(csv.reader([line for _, line in kept]))
    except csv.Error as exc:
        raise ParameterError(what, name, f"is not a CSV table ({exc})") from None
    header_line, header = kept[0][0], [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    doubled = sorted({c for c in columns if header.count(c) > 1})
    if missing or doubled:
        problem = (f"is missing column(s) {', '.join(missing)}" if missing
                   else f"names column(s) {', '.join(doubled)} twice")
        raise ParameterError(f"{name}:{header_line} header", ",".join(header),
                             f"{problem}; needs {need}")
    index = [header.index(c) for c in columns]
    values = np.empty((len(rows) - 1, len(columns)))
    for k, ((line, _), row) in enumerate(zip(kept[1:], rows[1:], strict=True)):
        if len(row) > len(header):
            raise ParameterError(f"{name}:{line}", ",".join(row),
                                 f"has {len(row)} cells, the header {len(header)}")
        for j, (i, column) in enumerate(zip(index, columns, strict=True)):
            cell = row[i].strip() if i < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise ParameterError(_cell(name, line, i + 1, column), cell or "(empty)",
                                     "must be a finite number")
            values[k, j] = value
        if k and not values[k, 0] - values[k - 1, 0] >= MIN_TIME_STEP:
            previous = values[k - 1, 0]
            rule = ("times must increase strictly" if values[k, 0] <= previous else
                    f"times must increase by at least {MIN_TIME_STEP:g} s, the finest step a "
                    "model resolves")
            raise ParameterError(_cell(name, line, index[0] + 1, columns[0]), row[index[0]],
                                 f"{rule} (previous {float(previous)!r} s)")
    if values.shape[0] < min_rows:
        raise ParameterError(what, name, f"has {values.shape[0]} data row(s); needs at least "
                             f"{min_rows}" + (" (a header but no samples)" if not
                                             values.shape[0] else ""))
    return TimeTable(path=name, columns=columns, values=values,
                     lines=np.array([line for line, _ in kept[1:]]),
                     positions=tuple(i + 1 for i in index))


__all__ = ["MIN_TIME_STEP", "TimeTable", "read_time_table"]
