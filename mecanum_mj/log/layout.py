"""The named layout of one model's row at one logged step: which numbers sit where.

A row is a flat tuple of floats (the writer's hot path reads plain tuples), laid out as

====== ===== =========================================================
field  width content
====== ===== =========================================================
q      3     x, y [m] and theta [rad] of G in {I}
qdot   3     xdot, ydot [m/s] and thetadot [rad/s]
phi    4     wheel angles [rad], wheels in the seed's order 1..4
phidot 4     wheel speeds [rad/s]
tau    4     wheel torques [N m]
pos    3     full 3-D position of G [m] (contact model only)
quat   4     full chassis orientation (w, x, y, z) (contact model only)
====== ===== =========================================================

A planar model's row stops after ``tau`` (:data:`PLANAR_WIDTH` numbers); a 3-D one has all
(:data:`FULL_WIDTH`). Whoever builds rows uses :meth:`RowLayout.row` or
:meth:`RowLayout.rows`, whoever reads them the slices and indices below, never bare numbers.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from analytic.core.params import NUM_WHEELS


@dataclasses.dataclass(frozen=True)
class RowLayout:
    """Fields of a row in order, each a name and a width; names give slices.

    Attributes:
      fields: (name, width) pairs in row order.
      columns: Name of each column, for messages (``q`` and ``qdot`` are split into
        x, y, theta and xdot, ydot, thetadot; other fields repeat their name).
      optional: Trailing fields a row may omit all together (a planar model's pose).
    """

    fields: tuple[tuple[str, int], ...]
    columns: tuple[str, ...]
    optional: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if len(self.columns) != self.width:
            raise ValueError(f"{len(self.columns)} column names for {self.width} columns")
        if tuple(self.names[-len(self.optional):]) != self.optional and self.optional:
            raise ValueError("the optional fields must come last")

    @property
    def names(self) -> tuple[str, ...]:
        """Field names in row order."""
        return tuple(name for name, _ in self.fields)

    @property
    def width(self) -> int:
        """Numbers in a full row."""
        return sum(width for _, width in self.fields)

    @property
    def required_width(self) -> int:
        """Numbers in a row without the optional fields."""
        return self.width - sum(width for name, width in self.fields if name in self.optional)

    def __getitem__(self, name: str) -> slice:
        """The slice of field ``name`` in a row."""
        start = 0
        for field, width in self.fields:
            if field == name:
                return slice(start, start + width)
            start += width
        raise KeyError(f"no field {name!r} in the row; fields are {self.names}")

    def row(self, source: Any) -> tuple[float, ...]:
        """One row from an object with the fields as attributes (e.g. ``ModelState``).

        Optional fields are taken when every one of them is present (not None).

        Raises:
          ValueError: only some of the optional fields are given.
        """
        return tuple(float(v) for part in self._parts(source) for v in part)

    def rows(self, source: Any) -> list[tuple[float, ...]]:
        """The rows of an object whose fields are arrays of shape (T, width) (e.g. a
        ``Track``), one per sample."""
        parts = [np.asarray(p, dtype=float).reshape(-1, w) for p, w in
                 zip(self._parts(source), (w for _, w in self.fields), strict=False)]
        return [tuple(row) for row in np.hstack(parts).tolist()]

    def _parts(self, source: Any) -> list[Any]:
        values = {name: getattr(source, name) for name in self.names}
        given = [values[name] is not None for name in self.optional]
        if any(given) and not all(given):
            raise ValueError(f"give all of {self.optional} or none")
        return [values[name] for name in self.names
                if name not in self.optional or all(given)]


ROW = RowLayout(
    fields=(("q", 3), ("qdot", 3), ("phi", NUM_WHEELS), ("phidot", NUM_WHEELS),
            ("tau", NUM_WHEELS), ("pos", 3), ("quat", 4)),
    columns=("x", "y", "theta", "xdot", "ydot", "thetadot", *(("phi",) * NUM_WHEELS),
             *(("phidot",) * NUM_WHEELS), *(("tau",) * NUM_WHEELS), "pos", "pos", "pos",
             "quat", "quat", "quat", "quat"),
    optional=("pos", "quat"),
)
"""The row layout of the MCAP writer."""

Q, QDOT, PHI, PHIDOT, TAU, POS, QUAT = (ROW[name] for name in ROW.names)
"""Slices of the fields in a row."""
POSE3D = slice(POS.start, QUAT.stop)
"""Slice of the 3-D pose (pos then quat) in a full row."""
PLANAR_STATE = slice(Q.start, QDOT.stop)
"""Slice of the planar pose and velocity (q then qdot) in a row."""
WHEELS = slice(PHI.start, TAU.stop)
"""Slice of the wheel signals (phi, phidot then tau) in a row."""
X, Y, THETA = range(Q.start, Q.stop)
XDOT, YDOT, THETADOT = range(QDOT.start, QDOT.stop)
"""Indices of the planar pose and velocity components in a row."""
PLANAR_WIDTH = ROW.required_width
"""Numbers in a planar model's row (q, qdot, phi, phidot, tau)."""
FULL_WIDTH = ROW.width
"""Numbers in a 3-D model's row (with pos and quat)."""

__all__ = [
    "FULL_WIDTH",
    "PHI",
    "PHIDOT",
    "PLANAR_STATE",
    "PLANAR_WIDTH",
    "POS",
    "POSE3D",
    "QDOT",
    "QUAT",
    "ROW",
    "TAU",
    "THETA",
    "THETADOT",
    "WHEELS",
    "XDOT",
    "YDOT",
    "Q",
    "RowLayout",
    "X",
    "Y",
]
