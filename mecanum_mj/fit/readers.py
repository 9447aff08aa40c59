"""The logs ``mecanum-mj fit`` reads: this project's run folders (any recorded model) and
CSV files ``t,tau1..tau4,x,y,theta[,phidot1..phidot4]``."""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from analytic.core.errors import ParameterError
from analytic.fit import RunData
from mecanum_mj.files import read_input
from mecanum_mj.outputs import RUN_ARRAYS, load_arrays

CSV_COLUMNS = ("t", "tau1", "tau2", "tau3", "tau4", "x", "y", "theta")
"""The columns a CSV log needs, in this order: time [s], wheel torques [N m], pose [m, m,
rad]."""

SPEED_COLUMNS = ("phidot1", "phidot2", "phidot3", "phidot4")
"""The optional wheel-speed columns after them [rad/s]."""


def read_csv_log(path: str | os.PathLike[str]) -> RunData:
    """A CSV log as a :class:`RunData` (named after the file).

    Raises:
      ParameterError: a missing column, a cell that is not a number or is empty (line and
        column named), a gap in time, or too few rows.
    """
    text = read_input(path, "DATA")
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise ParameterError("DATA", os.fspath(path), "is empty; a CSV log needs a header "
                             f"{','.join(CSV_COLUMNS)}[,{','.join(SPEED_COLUMNS)}]")
    header = [h.strip() for h in rows[0]]
    want = list(CSV_COLUMNS) + (list(SPEED_COLUMNS) if len(header) > len(CSV_COLUMNS) else [])
    if header != want:
        raise ParameterError("DATA", os.fspath(path), f"has the header {','.join(header)}; a "
                             f"CSV log needs {','.join(CSV_COLUMNS)}, optionally followed by "
                             f"{','.join(SPEED_COLUMNS)}")
    values = np.empty((len(rows) - 1, len(want)))
    for i, row in enumerate(rows[1:]):
        if len(row) != len(want):
            raise ParameterError("DATA", f"{path}:{i + 2}", f"has {len(row)} cells; every row "
                                 f"needs {len(want)} ({','.join(want)})")
        for j, cell in enumerate(row):
            try:
                values[i, j] = float(cell)
            except ValueError:
                raise ParameterError("DATA", f"{path}:{i + 2}", f"column {want[j]} holds "
                                     f"{cell!r}, not a number (a gap in the log?)") from None
    phidot = values[:, 8:12] if len(want) > len(CSV_COLUMNS) else None
    return RunData(name=Path(path).stem, t=values[:, 0], tau=values[:, 1:5], q=values[:, 5:8],
                   phidot=phidot)


def read_run_folder(path: str | os.PathLike[str], track: str) -> RunData:
    """The ``track`` model of a run folder's ``run.npz`` as a :class:`RunData` (named after
    the folder), with its wheel speeds and initial velocity.

    Raises:
      ParameterError: not a run folder, or it has no such track (the message lists them).
    """
    tracks, _, _, _, _ = load_arrays(path)
    if track not in tracks:
        raise ParameterError("--track", track, f"is not recorded in {path} (it holds "
                             f"{', '.join(tracks)})")
    tr = tracks[track]
    return RunData(name=Path(path).name, t=tr.t, tau=tr.tau, q=tr.q, phidot=tr.phidot,
                   qdot0=tr.qdot[0], qdot=tr.qdot)


def data_paths(paths: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The logs named by DATA arguments: files, run folders, and the run folders inside a
    folder that holds several (a ``modes`` output), in name order.

    Raises:
      ParameterError: a path that is none of these.
    """
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir() and not (p / RUN_ARRAYS).is_file():
            inner = sorted(q for q in p.iterdir() if (q / RUN_ARRAYS).is_file())
            if not inner:
                raise ParameterError("DATA", os.fspath(p), f"is a folder without {RUN_ARRAYS} "
                                     "or run folders; give run folders or CSV logs")
            out.extend(inner)
        else:
            out.append(p)
    return out


def read_logs(paths: Sequence[str | os.PathLike[str]], *, track: str = "contact",
              ) -> list[RunData]:
    """Every log of DATA arguments (:func:`data_paths`): run folders by
    :func:`read_run_folder`, other files as CSV logs (:func:`read_csv_log`)."""
    runs = []
    for p in data_paths(paths):
        runs.append(read_run_folder(p, track) if p.is_dir() else read_csv_log(p))
    return runs
