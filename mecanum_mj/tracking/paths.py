"""The desired paths a tracking run can name: ``tour``, ``circle``, ``figure_eight``, or a
CSV file of ``t,x,y,theta`` (:func:`analytic.tracking.paths.read_path_csv`)."""

from __future__ import annotations

import enum
import os
from pathlib import Path

from analytic.core.errors import ParameterError
from analytic.tracking.paths import (
    CirclePath,
    DesiredPath,
    FigureEightPath,
    read_path_csv,
    tour_path,
)


class PathName(enum.StrEnum):
    """The built-in desired paths of :mod:`analytic.tracking.paths`, with their defaults."""

    TOUR = "tour"
    """The seed's tour: ten rest-to-rest minimum-jerk legs with stops, 25 s."""
    CIRCLE = "circle"
    """A 0.3 m circle driven while the body turns half a revolution, 9.5 s."""
    FIGURE_EIGHT = "figure_eight"
    """A 1 m lemniscate with the heading swinging +-0.5 rad, 11.5 s."""


PATH_NAMES = tuple(p.value for p in PathName)
"""Names :func:`desired_path` accepts besides a CSV file."""


def desired_path(spec: str) -> DesiredPath:
    """The desired path named ``spec`` (:data:`PATH_NAMES`), or read from the CSV file
    ``spec``.

    Raises:
      ParameterError: neither a built-in name nor an existing file (the message lists the
        names), not a regular file, or a CSV with a bad header or row (file, line and
        column).
    """
    if spec in PATH_NAMES:
        name = PathName(spec)
        if name is PathName.TOUR:
            return tour_path()
        return CirclePath() if name is PathName.CIRCLE else FigureEightPath()
    if not os.path.lexists(spec):  # what exists is read, or refused as not a regular file
        raise ParameterError("path", spec, f"must be one of {', '.join(PATH_NAMES)} or a CSV "
                             "file of t,x,y,theta")
    return read_path_csv(spec)


def path_label(spec: str) -> str:
    """A short name for files and tables: the built-in name or the CSV file's stem (letters,
    digits, ``_`` and ``-``)."""
    if spec in PATH_NAMES:
        return spec
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in Path(spec).stem) or "csv"
