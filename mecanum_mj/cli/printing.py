"""What the commands print: aligned tables on stdout, progress bars on stderr."""

from __future__ import annotations

import contextlib
import re
import sys
from collections.abc import Callable, Iterator, Sequence

from tqdm import tqdm

_NUMBER = re.compile(r"[+-]?\d+(\.\d*)?(e[+-]?\d+)?|-")

_BAR = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} {unit} [{elapsed}<{remaining}]"


def pct(value: float) -> str:
    """A fraction as a percentage, 7 characters wide."""
    return f"{100 * value:7.2f}"


def table(rows: Sequence[Sequence[str]], header: Sequence[str]) -> str:
    """``rows`` under ``header``, columns of numbers aligned right, of names left."""
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    # Columns of numbers align right (header too), columns of names left.
    numeric = [all(_NUMBER.fullmatch(str(r[i]).strip()) for r in rows) for i in range(len(header))]

    def fmt(cells: Sequence[str]) -> str:
        return "  ".join(str(c).rjust(w) if num else str(c).ljust(w)
                         for c, w, num in zip(cells, widths, numeric, strict=True))

    line = fmt(header)
    out = [line, "-" * len(line), *(fmt(r) for r in rows)]
    return "\n".join(out)


@contextlib.contextmanager
def progress_bar(label: str, total: float, shown: bool) -> Iterator[Callable[[float], None]]:
    """A progress bar over simulated time on stderr; yields the callback that advances it to
    a time [s]. Not shown for short runs, several runs (they get a run bar) or JSON output."""
    with tqdm(total=round(total, 3), desc=label, unit="sim s", file=sys.stderr, leave=False,
              bar_format=_BAR, disable=not shown) as bar:

        def advance(t: float) -> None:
            target = round(min(t, bar.total), 3)
            if target > bar.n:
                bar.update(target - bar.n)
                bar.n = target  # exactly: the sum of the increments may round past the total

        yield advance

