"""Evaluation of sweep points: every model on the same torques, then the metrics.

Three steps, split so each runs where it is cheapest:

1. :func:`prepare` (in the calling process) builds every point's vehicle, contact model and
   scenario (invalid combinations are recorded, not run), and :func:`plan_batches` groups
   the valid points into batches of one contact-model structure.
2. :func:`point_batch` (on the workers) evaluates one batch whole: the contact model of its
   points in one ``mujoco.rollout`` (:func:`contact_batch`,
   :func:`mecanum_mj.sim.run_contact_batch`), their reduced-model forms in one vectorised
   :func:`analytic.reduced.integrate.simulate` call per (duration, torque knots) and the
   finite-roller model, when among the forms, in one batched call per vehicle and
   (duration, torque knots) (:func:`reduced_runs`,
   :func:`mecanum_mj.comparison.finite_roller_runs`).
3. :func:`score` (in the same worker batch) turns one point's tracks into the comparison
   metrics (:mod:`mecanum_mj.comparison`), so a batch comes back as finished rows.
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict
from collections.abc import Mapping, Sequence

import numpy as np

from analytic.core.errors import MecanumError, ParameterError
from analytic.core.profiles import TorqueProfile
from analytic.reduced.integrate import simulate
from analytic.reduced.trajectory import Trajectory
from mecanum_mj.comparison import (
    FINITE_ROLLERS,
    RECORD_DT,
    REDUCED_DT,
    finite_roller_runs,
    flat_metrics,
    score_tracks,
)
from mecanum_mj.records import Track, track_of
from mecanum_mj.sim import CONTACT, ContactResult, RunStatus, run_contact_batch, structure_key
from mecanum_mj.sweep.config import Point
from mecanum_mj.sweep.space import PointSetup, Value, resolve
from mecanum_mj.sweep.store import Outcome


@dataclasses.dataclass(frozen=True)
class Batch:
    """Points that share one contact-model structure, run in one rollout.

    Attributes:
      key: The shared :func:`~mecanum_mj.sim.structure_key`, as text.
      jobs: (point id, parameters) of each point; workers rebuild the setups from these.
    """

    key: str
    jobs: tuple[tuple[str, tuple[tuple[str, Value], ...]], ...]


@dataclasses.dataclass(frozen=True, eq=False)
class ContactOutcome:
    """One point's contact run as it comes back from a worker."""

    point_id: str
    result: ContactResult


def _status(exc: BaseException) -> RunStatus:
    return RunStatus.INVALID if isinstance(exc, ParameterError) else RunStatus.FAILED


def _message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def prepare(points: Sequence[Point]) -> tuple[dict[str, PointSetup], list[Outcome]]:
    """Build every point's setup; invalid combinations become ``invalid`` outcomes."""
    setups: dict[str, PointSetup] = {}
    invalid: list[Outcome] = []
    for p in points:
        try:
            setups[p.point_id] = resolve(p.mapping)
        except ParameterError as exc:
            invalid.append(Outcome(p.point_id, RunStatus.INVALID, _message(exc)))
    return setups, invalid


def plan_batches(points: Sequence[Point], setups: Mapping[str, PointSetup],
                 size: int) -> list[Batch]:
    """Group the valid points by structure and cut each group into batches of ``size``.

    The batches depend only on the points and ``size``, never on the worker count, so
    every point runs in the same batch whatever the parallelism. They are ordered by
    estimated cost, longest first.
    """
    groups: dict[tuple[object, ...], list[Point]] = defaultdict(list)
    for p in points:
        if p.point_id in setups:
            groups[_structure(setups[p.point_id])].append(p)
    batches = []
    for key, members in groups.items():
        for i in range(0, len(members), size):
            chunk = members[i:i + size]
            cost = sum(_cost(setups[p.point_id]) for p in chunk)
            batches.append((cost, Batch(repr(key), tuple((p.point_id, p.params)
                                                         for p in chunk))))
    # Longest first, so the last batches to finish are short ones (less idle tail).
    return [b for _, b in sorted(batches, key=lambda cb: -cb[0])]


def _structure(setup: PointSetup) -> tuple[object, ...]:
    return structure_key(setup.vehicle, setup.contact, setup.scenario)


def _cost(setup: PointSetup) -> float:
    """Rough cost of a contact run: steps x bodies (rollers dominate the body count)."""
    contact = setup.contact
    steps = (float(setup.scenario.duration) + contact.build.settle_time) / contact.solver.timestep
    return steps * (5 + 4 * setup.vehicle.n_rollers)


def contact_batch(batch: Batch, setups: Mapping[str, PointSetup], *, nthread: int = 1
                  ) -> list[ContactOutcome]:
    """Run one batch's contact model in one rollout, the points in ``batch.jobs`` order.

    Args:
      batch: The points.
      setups: Point id -> setup, for (at least) every point of ``batch``.
      nthread: ``mujoco.rollout`` threads.

    Nothing a point does escapes: if the batched rollout itself fails, each point is run
    alone so that only the culprit is recorded as failed.
    """
    runs = [(setups[pid].vehicle, setups[pid].contact, setups[pid].scenario)
            for pid, _ in batch.jobs]
    try:
        results = run_contact_batch(runs, nthread=nthread, record_dt=RECORD_DT)
    except Exception:
        results = []
        for run in runs:
            try:
                results.extend(run_contact_batch([run], nthread=nthread, record_dt=RECORD_DT))
            except Exception as exc:
                results.append(ContactResult.failure(exc))
    return [ContactOutcome(pid, r) for (pid, _), r in zip(batch.jobs, results, strict=True)]


def point_batch(batch: Batch, *, models: Sequence[str], nthread: int = 1) -> list[Outcome]:
    """Evaluate one batch of points to its outcomes (a picklable worker function).

    Every point of the batch runs its contact model (:func:`contact_batch`), its reduced
    forms and finite-roller model (:func:`reduced_runs`, vectorised across the batch) and
    is scored (:func:`score`) here, so the caller can store each outcome as it arrives.
    The batch, not the worker that runs it, fixes every array operation, so the outcomes
    are the same whatever the number of workers.

    Args:
      batch: The points, by id and parameters (rebuilt here with
        :func:`~mecanum_mj.sweep.space.resolve`).
      models: The models compared with the contact model
        (:data:`~mecanum_mj.comparison.MODEL_NAMES`).
      nthread: ``mujoco.rollout`` threads for the contact batch.

    Returns:
      One outcome per point, in ``batch.jobs`` order, with every metric of
      :func:`point_metrics` (the caller keeps those it records).
    """
    setups = {pid: resolve(dict(params)) for pid, params in batch.jobs}
    contacts = contact_batch(batch, setups, nthread=nthread)
    reduced = reduced_runs(setups, models)
    return [score(setups[c.point_id], c, reduced[c.point_id]) for c in contacts]


def _decimation(n_steps: int) -> int:
    want = max(1, round(RECORD_DT / REDUCED_DT))
    return next(d for d in range(want, 0, -1) if n_steps % d == 0)


def _reduced_steps(setup: PointSetup) -> int:
    """Reduced-model steps of a run: its duration rounded to whole steps."""
    return max(1, round(float(setup.scenario.duration) / REDUCED_DT))


def _reduced_key(setup: PointSetup) -> tuple[int, tuple[float, ...]]:
    return (_reduced_steps(setup), tuple(float(t) for t in setup.scenario.torque.t))


def _tracks(traj: Trajectory, rows: Sequence[int], forms: Sequence[str]) -> dict[str, Track]:
    return {form: track_of(traj, row, form) for row, form in zip(rows, forms, strict=True)}


def _simulate(setups: Sequence[PointSetup], forms: Sequence[str]) -> Trajectory:
    scen = [s.scenario for s in setups for _ in forms]
    n_steps = _reduced_steps(setups[0])
    return simulate(
        [s.vehicle for s in setups for _ in forms], list(forms) * len(setups),
        TorqueProfile(scen[0].torque.t, np.stack([s.torque.tau for s in scen])),
        t_end=n_steps * REDUCED_DT, dt=REDUCED_DT,
        q0=np.stack([s.q0 for s in scen]), qdot0=np.stack([s.qdot0 for s in scen]),
        decimation=_decimation(n_steps),
    )


def reduced_runs(setups: Mapping[str, PointSetup], models: Sequence[str]
                 ) -> dict[str, dict[str, Track] | MecanumError]:
    """Every point's tracks of the compared models (reduced forms and ``finite_rollers``),
    one per model.

    All points with the same duration (in whole steps of :data:`REDUCED_DT`) and
    torque-knot times (e.g. all Table 2 modes) and all their reduced forms go into one
    batched ``simulate`` call. If that call fails (one point diverging stops a batch), its
    points are rerun one by one so only the culprit fails. The finite-roller model batches
    the points of one roller count the same way, whatever their other vehicle parameters,
    on the :data:`RECORD_DT` grid.

    Returns:
      point id -> {form: Track}, or the error of a point whose run failed.
    """
    reduced = [f for f in models if f != FINITE_ROLLERS]
    out = _reduced_form_runs(setups, reduced) if reduced else {pid: {} for pid in setups}
    if FINITE_ROLLERS in models:
        ok = {pid: setups[pid] for pid, tracks in out.items()
              if not isinstance(tracks, MecanumError)}
        for pid, result in _finite_roller_runs(ok).items():
            tracks = out[pid]
            if isinstance(result, MecanumError) or isinstance(tracks, MecanumError):
                out[pid] = result if isinstance(result, MecanumError) else tracks
            else:
                tracks[FINITE_ROLLERS] = result
    return {pid: tracks if isinstance(tracks, MecanumError) else {m: tracks[m] for m in models}
            for pid, tracks in out.items()}


def _finite_roller_runs(setups: Mapping[str, PointSetup]) -> dict[str, Track | MecanumError]:
    """The finite-roller track of every point on the :data:`RECORD_DT` grid: one batched
    call per roller count and (duration, torque knots), over all the vehicles of those
    points; a failed batch is rerun point by point."""
    groups: dict[tuple[object, ...], list[str]] = defaultdict(list)
    for pid, setup in setups.items():
        groups[(setup.vehicle.n_rollers, *_reduced_key(setup))].append(pid)
    out: dict[str, Track | MecanumError] = {}
    for ids in groups.values():
        grid = RECORD_DT * np.arange(max(1, round(float(setups[ids[0]].scenario.duration)
                                                  / RECORD_DT)) + 1)
        try:
            tracks, _ = finite_roller_runs(
                [setups[i].vehicle for i in ids],
                [(setups[i].contact, setups[i].scenario) for i in ids], grid)
            out.update(zip(ids, tracks, strict=True))
        except MecanumError:
            for pid in ids:
                try:
                    out[pid] = finite_roller_runs(
                        setups[pid].vehicle, [(setups[pid].contact, setups[pid].scenario)],
                        grid)[0][0]
                except MecanumError as exc:
                    out[pid] = exc
    return out


def _reduced_form_runs(setups: Mapping[str, PointSetup], forms: Sequence[str]
                       ) -> dict[str, dict[str, Track] | MecanumError]:
    groups: dict[tuple[float, tuple[float, ...]], list[str]] = defaultdict(list)
    for pid, setup in setups.items():
        groups[_reduced_key(setup)].append(pid)
    out: dict[str, dict[str, Track] | MecanumError] = {}
    for ids in groups.values():
        try:
            traj = _simulate([setups[i] for i in ids], forms)
        except MecanumError:
            for pid in ids:
                try:
                    out[pid] = _tracks(_simulate([setups[pid]], forms), range(len(forms)),
                                       forms)
                except MecanumError as exc:
                    out[pid] = exc
            continue
        for j, pid in enumerate(ids):
            out[pid] = _tracks(traj, range(j * len(forms), (j + 1) * len(forms)), forms)
    return out


def point_metrics(setup: PointSetup, contact: Track, reduced: Mapping[str, Track]
                  ) -> dict[str, float]:
    """The metrics of one point (:func:`mecanum_mj.comparison.metric_names`) from its tracks,
    as a single comparison computes them (:func:`mecanum_mj.comparison.score_tracks`,
    flattened by :func:`mecanum_mj.comparison.flat_metrics`, without the error budget):
    against the contact model, and against the finite-roller model when it is among the
    tracks."""
    scores = score_tracks(setup.scenario, setup.vehicle, {CONTACT: contact, **reduced})
    return flat_metrics(scores.metrics, scores.directions,
                        vs_finite_rollers=scores.vs_finite_rollers or None)


def score(setup: PointSetup, contact: ContactOutcome,
          reduced: Mapping[str, Track] | MecanumError) -> Outcome:
    """The outcome of one point from its contact run and its reduced runs."""
    pid = contact.point_id
    if contact.result.run is None:
        return Outcome(pid, contact.result.status,
                       contact.result.error or "contact model produced no track")
    if isinstance(reduced, MecanumError):
        return Outcome(pid, _status(reduced), _message(reduced))
    try:
        metrics = point_metrics(setup, contact.result.run.track(), reduced)
    except MecanumError as exc:
        return Outcome(pid, _status(exc), _message(exc))
    return Outcome(pid, RunStatus.OK, "", metrics)
