"""The results folder of a sweep: a CSV table written row by row (flushed and fsync'd, so
a killed sweep loses no finished point) and a manifest that ties the folder to one sweep
and records what computed its rows.

Folder layout::

    sweep.json     manifest: sweep name, hashes of the sweep file and of the code, column
                   names, the provenance of the last run (:func:`mecanum_mj.provenance.provenance`)
                   and the table of version sets its rows were computed with
    results.csv    one row per finished point: point_id, index, status, error,
                   versions_id (a key of the manifest's version sets), the swept
                   parameters, the kept metrics

A version set is what rows may share and never mix across: the versions of the package and
of the numerical libraries (:func:`mecanum_mj.provenance.numerical_versions`). Its entry in
the manifest lists, beside those versions, every run that wrote into the folder under them
(the full versions, git commit, code hash, Python and platform), so rows mixed on purpose
(``force`` over another code hash) stay traceable. The key depends on the versions alone,
so the same code on the same libraries writes the same table, byte for byte, whatever the
commit or the machine.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

from analytic.core.errors import ParameterError
from mecanum_mj.files import atomic_path, read_input, write_json
from mecanum_mj.provenance import numerical_versions
from mecanum_mj.sim import RunStatus

RESULTS_FILE = "results.csv"
MANIFEST_FILE = "sweep.json"
ID_COLUMNS = ("point_id", "index", "status", "error")
"""The columns every results table has (tables written before provenance lack the next)."""
VERSIONS_COLUMN = "versions_id"
"""The column of each row's version set, a key of the manifest's ``version_sets``."""
VERSION_SETS_KEY = "version_sets"
"""The manifest's (and the summary's) table of version sets, by :data:`VERSIONS_COLUMN`."""
CONTEXT_KEY = "contact"
"""The key of a provenance record that describes the run's settings, not its versions."""


def run_record(record: Mapping[str, Any], code_hash: str) -> dict[str, Any]:
    """What a run computes rows with: a :func:`~mecanum_mj.provenance.provenance` record
    without its contact settings (the rows' parameters say those), with the code hash."""
    return {**{k: v for k, v in record.items() if k != CONTEXT_KEY}, "code_hash": code_hash}


def versions_id(versions: Mapping[str, str]) -> str:
    """12-hex-digit key of a version set, the SHA-256 of the canonical JSON of its
    :func:`~mecanum_mj.provenance.numerical_versions`."""
    text = json.dumps(versions, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def version_differences(old: Mapping[str, str], new: Mapping[str, str]) -> str:
    """``"mujoco 3.3.0 (now 3.3.7), numpy ..."`` for the packages whose versions differ
    between two :func:`~mecanum_mj.provenance.numerical_versions` maps ("" when none)."""
    return ", ".join(f"{p} {old.get(p, 'unknown')} (now {new.get(p, 'unknown')})"
                     for p in new if old.get(p) != new[p])


@dataclasses.dataclass(frozen=True)
class Outcome:
    """The recorded result of one point.

    Attributes:
      point_id: The point's stable key (:func:`mecanum_mj.sweep.config.point_hash`).
      status: ok, failed or invalid.
      error: The error message when not ok, else ``""``.
      metrics: Metric name -> value; empty when not ok.
    """

    point_id: str
    status: RunStatus
    error: str = ""
    metrics: Mapping[str, float] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", RunStatus(self.status))
        if self.status is RunStatus.OK and self.error:
            raise ParameterError("error", self.error, "an ok point carries no error")


def _format(value: object) -> str:
    if isinstance(value, float):
        return repr(value)  # shortest text that round-trips exactly
    return str(value)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _read_rows(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """Header and complete rows of a results table; a torn last line is dropped.

    Raises:
      ParameterError: the file is not a results table of a sweep (binary, an unknown
        status, an index that is not an integer): names the file, the line and the column.
    """
    text = read_input(path, "results")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as exc:
        raise ParameterError("results", os.fspath(path), f"is not a CSV table ({exc})") from None
    if not rows:
        return [], []
    header, body = rows[0], rows[1:]
    missing = [c for c in ID_COLUMNS if c not in header]
    if missing:
        raise ParameterError("results", os.fspath(path),
                             f"is not a sweep's results table (no column {missing[0]!r})")
    statuses = {s.value for s in RunStatus}
    full = []
    for line, r in enumerate(body, start=2):
        if len(r) != len(header):
            continue
        row = dict(zip(header, r, strict=True))
        if row["status"] not in statuses:
            raise ParameterError(f"{path}:{line} status", row["status"],
                                 f"must be one of {sorted(statuses)}")
        if not row["index"].isdigit():
            raise ParameterError(f"{path}:{line} index", row["index"],
                                 "must be an integer >= 0")
        full.append(row)
    return header, full


def _read_manifest(path: Path) -> dict[str, object]:
    """The manifest of a sweep folder.

    Raises:
      ParameterError: it is not a JSON object (names the file and what is wrong).
    """
    text = read_input(path, "manifest")
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise ParameterError("manifest", os.fspath(path), f"is not valid JSON ({exc}); remove "
                             "it to start the sweep afresh") from None
    if not isinstance(data, dict):
        raise ParameterError("manifest", os.fspath(path), f"must be a JSON object, not "
                             f"{type(data).__name__}; remove it to start the sweep afresh")
    return data


@dataclasses.dataclass(frozen=True)
class StoredResults:
    """A results table read back: header and rows as text, keyed by point id."""

    columns: tuple[str, ...]
    rows: tuple[dict[str, str], ...]
    path: str = ""

    def column(self, name: str) -> list[float]:
        """A numeric column as floats (NaN where empty).

        Raises:
          ParameterError: a cell that is not a number (names the file, the row and column).
        """
        values = []
        for r in self.rows:
            cell = r[name]
            try:
                values.append(float(cell) if cell != "" else math.nan)
            except ValueError:
                raise ParameterError(f"{self.path} point {r['index']} {name}", cell,
                                     "must be a number") from None
        return values


def read_results(out_dir: str | os.PathLike[str]) -> StoredResults:
    """Read ``results.csv`` of a sweep folder (complete rows only)."""
    path = Path(out_dir) / RESULTS_FILE
    header, rows = _read_rows(path)
    return StoredResults(tuple(header), tuple(rows), os.fspath(path))


class ResultStore:
    """Append-only results table with resume.

    Opening a folder that holds results of the same sweep keeps every complete row whose
    point is still planned; opening one of a different sweep (another source hash) raises
    unless ``force`` is given, in which case rows of points with identical parameters
    (same point id, so the same physics) and the same columns are kept. Rows computed
    with other numerical versions (:func:`~mecanum_mj.provenance.numerical_versions`: the
    package, mujoco, numpy, scipy) are never mixed with new ones: opening such a folder
    raises, and with ``force`` those rows are dropped (so recomputed). Every row written
    records the version set of this run (:data:`VERSIONS_COLUMN`).

    Args:
      out_dir: The sweep folder (created if missing).
      name: Sweep name, for the manifest.
      source_hash: Hash of the sweep file.
      columns: Columns after the id columns: swept parameters then metrics.
      planned: Point ids of the sweep; rows of other points are dropped.
      code_hash: Hash of the code that computes the rows ("" to not check it).
      provenance: What computes the rows now (:func:`mecanum_mj.provenance.provenance`
        of the sweep's contact settings); recorded in the manifest.
      force: Resume into a folder that holds a different sweep, or rows computed by
        different code (kept), or with different numerical versions (recomputed).

    Raises:
      ParameterError: ``out_dir`` holds a different sweep, rows of different code, or
        rows of other numerical versions (naming each package that differs), and
        ``force`` is not set.
    """

    def __init__(
        self,
        out_dir: str | os.PathLike[str],
        *,
        name: str,
        source_hash: str,
        columns: Sequence[str],
        planned: Sequence[str],
        code_hash: str = "",
        provenance: Mapping[str, Any] | None = None,
        force: bool = False,
    ) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.columns = (*ID_COLUMNS, VERSIONS_COLUMN, *columns)
        self.provenance: dict[str, Any] = dict(provenance or {})
        numerical = numerical_versions(self.provenance)
        self.versions_id = versions_id(numerical)
        old_sets: dict[str, Any] = {}
        manifest_path = self.out_dir / MANIFEST_FILE
        results_path = self.out_dir / RESULTS_FILE
        self._created = not manifest_path.exists() and not results_path.exists()
        if manifest_path.exists():
            old = _read_manifest(manifest_path)
            if old.get("source_hash") != source_hash and not force:
                raise ParameterError(
                    "out_dir", os.fspath(self.out_dir),
                    f"holds results of another sweep ({old.get('name')!r}, hash "
                    f"{str(old.get('source_hash'))[:12]}); choose another folder or pass "
                    "--force to reuse the points whose parameters are unchanged",
                )
            if code_hash and old.get("code_hash", code_hash) != code_hash and not force:
                raise ParameterError(
                    "out_dir", os.fspath(self.out_dir),
                    "holds rows computed by a different version of the models (code hash "
                    f"{str(old.get('code_hash'))[:12]}, now {code_hash[:12]}); choose "
                    "another folder, or pass --force to mix them",
                )
            stored = old.get("provenance")
            differ = version_differences(
                numerical_versions(stored if isinstance(stored, dict) else {}), numerical)
            if differ and not force:
                raise ParameterError(
                    "out_dir", os.fspath(self.out_dir),
                    f"holds rows computed with other numerical versions: {differ}; choose "
                    "another folder, or pass --force to recompute them",
                )
            sets = old.get(VERSION_SETS_KEY)
            old_sets = sets if isinstance(sets, dict) else {}
        kept: dict[str, dict[str, str]] = {}
        if results_path.exists():
            header, rows = _read_rows(results_path)
            wanted = set(planned)
            if set(self.columns) <= set(header):
                for row in rows:
                    row_set = old_sets.get(row[VERSIONS_COLUMN])
                    if row["point_id"] in wanted and isinstance(row_set, dict) \
                            and numerical_versions(row_set) == numerical:
                        kept[row["point_id"]] = row
        self.done: dict[str, dict[str, str]] = kept
        self.version_sets: dict[str, Any] = {
            key: old_sets[key] for key in sorted({r[VERSIONS_COLUMN] for r in kept.values()})}
        entry = self.version_sets.setdefault(self.versions_id,
                                             {"versions": numerical, "runs": []})
        runs = entry.get("runs")
        runs = list(runs) if isinstance(runs, list) else []
        run = run_record(self.provenance, code_hash)
        entry["runs"] = runs if run in runs else [*runs, run]
        self._rewrite(results_path, list(kept.values()))
        manifest = {"name": name, "source_hash": source_hash, "code_hash": code_hash,
                    "columns": list(self.columns), "provenance": self.provenance,
                    VERSION_SETS_KEY: self.version_sets}
        write_json(manifest_path, manifest)
        self._fh: TextIO = open(results_path, "a", encoding="utf-8", newline="")
        self._writer = csv.writer(self._fh, lineterminator="\n")

    def _rewrite(self, path: Path, rows: list[dict[str, str]]) -> None:
        with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(self.columns)
            for row in rows:
                writer.writerow([row[c] for c in self.columns])
            fh.flush()
            os.fsync(fh.fileno())
        _fsync_dir(self.out_dir)

    def write(self, index: int, varied: Mapping[str, object], outcome: Outcome) -> None:
        """Append one point's row and make it durable (flush + fsync) before returning."""
        values: dict[str, object] = {
            "point_id": outcome.point_id,
            "index": index,
            "status": outcome.status.value,
            "error": outcome.error.replace("\n", " "),
            VERSIONS_COLUMN: self.versions_id,
            **varied,
            **outcome.metrics,
        }
        row = [_format(values.get(c, "")) for c in self.columns]
        self._writer.writerow(row)
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.done[outcome.point_id] = dict(zip(self.columns, row, strict=True))

    def sort(self) -> None:
        """Rewrite the table in sweep order (by ``index``) instead of completion order, so
        a finished sweep's file is the same however it was run. Atomic (a kill leaves the
        old or the new file, both complete)."""
        self._fh.close()
        path = self.out_dir / RESULTS_FILE
        rows = sorted(self.done.values(), key=lambda r: int(r["index"]))
        self._rewrite(path, rows)
        self._fh = open(path, "a", encoding="utf-8", newline="")
        self._writer = csv.writer(self._fh, lineterminator="\n")

    def close(self) -> None:
        """Close the table."""
        self._fh.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        self.close()
        if exc_type is not None and self._created and not self.done:
            # Nothing was recorded: leave the folder as it was found.
            for name in (RESULTS_FILE, MANIFEST_FILE):
                (self.out_dir / name).unlink(missing_ok=True)
