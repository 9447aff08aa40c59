"""Run a sweep from its file to its folder: plan the points, run the models, store rows.

A sweep file (:mod:`mecanum_mj.sweep.config`) names the parameters to vary; every point
runs the MuJoCo contact model and the reduced-model forms on the same torques and records
the comparison metrics (:mod:`mecanum_mj.sweep.evaluate`). The points are grouped by model
structure into batches that spread over processes and threads
(:mod:`mecanum_mj.sweep.execute`); a worker runs a batch whole (its contact model in one
``mujoco.rollout``, its reduced forms and finite-roller model vectorised across it) and
sends back finished rows. Each row is durable as soon as it arrives
(:mod:`mecanum_mj.sweep.store`), so running the same sweep into the same folder again
resumes it, computing only the points it lacks; a point that fails is recorded with its
error. The manifest, every row (a version-set key) and the summary record what computed
them (:mod:`mecanum_mj.provenance`). At the end the folder gets ``summary.json`` and plots
(:mod:`mecanum_mj.sweep.report`).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib
import itertools
import os
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from analytic.core.errors import ParameterError
from mecanum_mj.files import claimed_folder
from mecanum_mj.lifecycle import default_workers
from mecanum_mj.model.params import ContactParams
from mecanum_mj.provenance import provenance
from mecanum_mj.sim import CONTACT, RunStatus
from mecanum_mj.sweep import evaluate as sweep_eval
from mecanum_mj.sweep import tracking as sweep_tracking
from mecanum_mj.sweep.config import (
    Point,
    SweepConfig,
    all_metric_names,
    load_config,
    select_metrics,
)
from mecanum_mj.sweep.execute import ExecPlan, run_tasks
from mecanum_mj.sweep.report import (
    PLOT_DIR,
    SUMMARY_FILE,
    plot_facets,
    plot_metrics,
    summarize,
    write_summary,
)
from mecanum_mj.sweep.space import PointSetup, is_track
from mecanum_mj.sweep.store import (
    RESULTS_FILE,
    VERSION_SETS_KEY,
    Outcome,
    ResultStore,
    StoredResults,
    read_results,
)
from mecanum_mj.sweep.tracking import track_spec


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` produced.

    Attributes:
      out_dir: The sweep folder.
      results: Path of ``results.csv``.
      summary: Path of ``summary.json``.
      plots: Paths of the PNG figures.
      counts: Points per status over the whole sweep (reused and new).
      computed: Points computed in this call.
      reused: Points found finished in the folder.
      wall_s: Wall time of this call up to the finished table [s] (the summary and the
        plots come after).
      first_failure: The row (column -> text) of the first point in sweep order that is
        not ok, or None when every point is.
    """

    out_dir: Path
    results: Path
    summary: Path
    plots: tuple[Path, ...]
    counts: dict[str, int]
    computed: int
    reused: int
    wall_s: float
    first_failure: Mapping[str, str] | None = None

    def describe(self) -> str:
        """Two lines for the terminal: where the table is, the counts, the time taken,
        and where the summary and the plots are."""
        counts = ", ".join(f"{n} {status}" for status, n in self.counts.items())
        return (f"{self.results}: {counts} ({self.computed} computed, {self.reused} reused, "
                f"{self.wall_s:.1f} s)\n"
                f"{self.summary}; {len(self.plots)} plots in {self.out_dir / PLOT_DIR}")

    def describe_failures(self) -> str:
        """One line on the points that are not ok (how many failed and were invalid, the
        first one's error, where the rows are), or "" when every point is ok."""
        if self.first_failure is None:
            return ""
        first = self.first_failure
        total = sum(self.counts.values())
        failed = self.counts.get(RunStatus.FAILED.value, 0)
        invalid = self.counts.get(RunStatus.INVALID.value, 0)
        return (f"{failed + invalid} of {total} points not ok ({failed} failed, {invalid} "
                f"invalid); first: point {first['index']} ({first['status']}): "
                f"{first['error']}; rows in {self.results} (column 'error')")


_CODE_PACKAGES = ("analytic", "mecanum_mj")


def code_hash() -> str:
    """SHA-256 of the source of the packages that compute a row (``analytic`` and
    ``mecanum_mj``), so a sweep folder is not silently resumed by different models."""
    digest = hashlib.sha256()
    for package in _CODE_PACKAGES:
        root = Path(importlib.import_module(package).__file__ or "").parent
        for path in sorted(root.rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def execute(
    config: SweepConfig,
    points: Sequence[Point],
    store: ResultStore,
    plan: ExecPlan,
    *,
    setups: Mapping[str, PointSetup],
    invalid: Sequence[Outcome],
    metrics: Sequence[str],
    progress: bool,
) -> int:
    """Run the given points and write each row as it arrives; returns the count.

    Invalid points are recorded first (they need no simulation). The valid points go to
    the workers in batches (:func:`mecanum_mj.sweep.evaluate.point_batch`: contact,
    reduced and finite-roller runs of a batch together), each batch coming back as
    finished rows, so the table and the progress bar grow from the first batch on. Track
    points (:mod:`mecanum_mj.sweep.tracking`) follow, one task each.

    Args:
      config: The sweep.
      points: The points to compute (those the folder lacks).
      store: The open results table.
      plan: Cores and scheduler.
      setups: Point id -> setup of every valid non-track point (at least those of
        ``points``; :func:`mecanum_mj.sweep.evaluate.prepare`).
      invalid: The outcomes of the invalid non-track points (those not in ``points``
        are skipped).
      metrics: The metrics to keep.
      progress: Show the progress bar.
    """
    bar = tqdm(total=config.n_points, initial=config.n_points - len(points), unit="pt",
               file=sys.stderr, disable=not progress, desc=config.name, dynamic_ncols=True)
    by_id = {p.point_id: p for p in points}
    done = 0

    def record(outcome: Outcome) -> None:
        nonlocal done
        point = by_id[outcome.point_id]
        kept = {k: v for k, v in outcome.metrics.items() if k in metrics}
        store.write(point.index, dict(point.varied),
                    dataclasses.replace(outcome, metrics=kept))
        done += 1
        bar.update(1)

    try:
        tracked = [p for p in points if is_track(p.mapping)]
        compared = [p for p in points if not is_track(p.mapping)]
        for outcome in invalid:
            if outcome.point_id in by_id:
                record(outcome)
        batches = sweep_eval.plan_batches(compared, setups, config.batch)
        evaluate = functools.partial(sweep_eval.point_batch, models=config.forms)
        with run_tasks(evaluate, batches, plan) as stream:
            for _, outcomes in stream:
                for outcome in outcomes:
                    record(outcome)
        with run_tasks(sweep_tracking.track_point,
                       sweep_tracking.jobs(tracked, config.forms), plan) as tracks:
            for _, outcome in tracks:
                record(outcome)
    finally:
        bar.close()
    return done


def common_contact(setups: Iterable[PointSetup], tracked: Iterable[Point]
                   ) -> ContactParams | None:
    """The contact settings every valid point runs, or None when they differ (a swept
    ``contact.*`` key, a track point's step shortened to its control period) or no point
    is valid.

    Args:
      setups: The setups of the valid comparison points.
      tracked: The track points (their contact model is their
        :class:`~mecanum_mj.tracking.TrackSpec`'s; invalid ones are skipped).
    """
    contacts: list[ContactParams] = []
    for contact in itertools.chain((s.contact for s in setups), _track_contacts(tracked)):
        if contact not in contacts:
            contacts.append(contact)
            if len(contacts) > 1:
                return None
    return contacts[0] if contacts else None


def _track_contacts(points: Iterable[Point]) -> Iterator[ContactParams]:
    for point in points:
        try:
            # The plants do not change the contact model: the contact plant alone.
            yield track_spec(point.mapping, (CONTACT,)).contact
        except ParameterError:
            continue


def run_sweep(
    path_or_config: str | os.PathLike[str] | SweepConfig,
    out_dir: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    force: bool = False,
    report: bool = True,
    out_name: str = "out_dir",
) -> SweepResult:
    """Run (or resume) a sweep into ``out_dir``.

    Args:
      path_or_config: A sweep TOML file or a validated :class:`SweepConfig`.
      out_dir: Results folder; finished points found there are not recomputed.
      workers: Cores to use (default: all this process may use).
      scheduler: None for the local process pool; ``"local"`` for a Dask
        ``LocalCluster`` of ``workers`` processes; else a Dask scheduler address
        (``tcp://host:8786``). Dask is the optional extra ``mecanum-mj[cluster]``.
      progress: Show a progress bar with the time left on stderr.
      force: Resume into a folder that holds a different sweep (reusing only points whose
        parameters are unchanged) or rows computed by a different version of the code
        (kept), or with other numerical versions (mecanum-mj, mujoco, numpy, scipy:
        recomputed).
      report: Write ``summary.json`` and the plots (skip for timing the work alone).
      out_name: How messages name ``out_dir`` (the command line's ``--out``).

    Returns:
      The paths written and the counts of ok / failed / invalid points.

    Raises:
      ParameterError: for an invalid sweep file or scheduler address (before any work and
        before any file is written), a folder that cannot be written, is in use by another
        run (:class:`~mecanum_mj.files.FolderLock`) or holds another sweep, rows of other
        code or rows of other numerical versions, without ``force``.
      SimulationError: when a worker process dies (finished points stay saved).
    """
    start = time.perf_counter()
    config = (path_or_config if isinstance(path_or_config, SweepConfig)
              else load_config(path_or_config))
    plan = ExecPlan(default_workers() if workers is None else workers, scheduler)
    plan.check()
    points = config.points()
    metrics = select_metrics(config.metrics, all_metric_names(config.forms))
    with claimed_folder(out_dir, out_name) as out:
        return _run_claimed(config, out, plan, points, metrics, start=start,
                            progress=progress, force=force, report=report)


def _run_claimed(config: SweepConfig, out: Path, plan: ExecPlan, points: Sequence[Point],
                 metrics: Sequence[str], *, start: float, progress: bool, force: bool,
                 report: bool) -> SweepResult:
    """:func:`run_sweep` in its claimed (locked) folder."""
    tracked = [p for p in points if is_track(p.mapping)]
    setups, invalid = sweep_eval.prepare([p for p in points if not is_track(p.mapping)])
    record = provenance(common_contact(setups.values(), tracked))
    with ResultStore(out, name=config.name, source_hash=config.source_hash,
                     columns=[*config.swept_keys, *metrics],
                     planned=[p.point_id for p in points], code_hash=code_hash(),
                     provenance=record, force=force) as store:
        found = StoredResults(store.columns, tuple(store.done.values()),
                              os.fspath(out / RESULTS_FILE))
        for metric in metrics:
            found.column(metric)  # a row that is not numbers stops the sweep before work
        reused = len(store.done)
        todo = [p for p in points if p.point_id not in store.done]
        computed = execute(config, todo, store, plan, setups=setups, invalid=invalid,
                           metrics=metrics, progress=progress)
        store.sort()
        counts = {s.value: 0 for s in RunStatus}
        for row in store.done.values():
            counts[row["status"]] += 1
        first_failure = next((row for row in sorted(store.done.values(),
                                                    key=lambda r: int(r["index"]))
                              if row["status"] != RunStatus.OK.value), None)
        version_sets = dict(store.version_sets)
    wall = time.perf_counter() - start
    if not report:
        return SweepResult(out, out / RESULTS_FILE, out / SUMMARY_FILE, (), counts,
                           computed, reused, wall, first_failure)
    results = read_results(out)
    extra: dict[str, Any] = {
        "name": config.name, "source_hash": config.source_hash,
        "swept": list(config.swept_keys), "forms": list(config.forms),
        "last_run": {"computed": computed, "reused": reused, "wall_s": wall,
                     "workers": plan.workers, "scheduler": plan.scheduler},
        "provenance": record,
        # Each row's versions_id column is a key of this table.
        VERSION_SETS_KEY: version_sets,
    }
    summary = summarize(results, config.swept_keys, metrics, extra)
    summary_path = write_summary(out, summary)
    plots = plot_metrics(results, config.swept_keys, metrics, out,
                         grid_keys=[a.key for a in config.axes])
    for spec in config.plots:
        plots.append(plot_facets(results, metric=spec.metric, x=spec.x, hue=spec.hue,
                                 panel=spec.panel, path=out / PLOT_DIR / spec.file,
                                 title=spec.title))
    return SweepResult(out, out / RESULTS_FILE, summary_path, tuple(plots), counts,
                       computed, reused, wall, first_failure)
