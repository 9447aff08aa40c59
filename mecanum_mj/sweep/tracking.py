"""Evaluation of sweep points that are closed-loop tracking runs (``scenario.kind =
"track"``, :mod:`mecanum_mj.sweep.space`): each point runs its controller on the contact
model and on the sweep's reduced forms (:func:`mecanum_mj.tracking.run_tracking`), and its
metrics are ``<plant>.<TrackingMetrics field>`` (``saturated`` as 1.0 or 0.0).

Each point is one task of :func:`mecanum_mj.sweep.execute.run_tasks`: the contact model is
stepped in Python at the control rate, so there is no batched rollout to share.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from analytic.core.errors import MecanumError, ParameterError
from analytic.tracking.loop import TrackingMetrics
from mecanum_mj.sim import CONTACT, RunStatus
from mecanum_mj.sweep.grid import Point
from mecanum_mj.sweep.space import Value, resolve_point
from mecanum_mj.sweep.store import Outcome
from mecanum_mj.tracking import TrackSpec, run_tracking

TRACKING_FIELDS = tuple(f.name for f in dataclasses.fields(TrackingMetrics))
"""The metrics of each plant of a track point."""


def tracking_metric_names(forms: Sequence[str]) -> tuple[str, ...]:
    """``<plant>.<field>`` for the contact model and each form, :data:`TRACKING_FIELDS`
    order."""
    return tuple(f"{plant}.{key}" for plant in (CONTACT, *forms) for key in TRACKING_FIELDS)


@dataclasses.dataclass(frozen=True)
class TrackJob:
    """One track point as a picklable task: its id, parameters and plants."""

    point_id: str
    params: tuple[tuple[str, Value], ...]
    plants: tuple[str, ...]


def track_spec(params: dict[str, Value], plants: tuple[str, ...]) -> TrackSpec:
    """The run of a track point (a ParameterError for any other kind)."""
    spec = resolve_point(params, plants=plants)
    if not isinstance(spec, TrackSpec):
        raise ParameterError("scenario.kind", params.get("scenario.kind"), "must be 'track'")
    return spec


def jobs(points: Sequence[Point], forms: Sequence[str]) -> list[TrackJob]:
    """The tasks of the track points, on the contact model and ``forms``."""
    plants = (CONTACT, *forms)
    return [TrackJob(p.point_id, p.params, plants) for p in points]


def track_point(job: TrackJob, *, nthread: int = 1) -> Outcome:
    """Run one track point; a bad combination is ``invalid``, a failed run ``failed``
    (``nthread`` is unused: a stepped run takes one thread)."""
    del nthread
    try:
        spec = track_spec(dict(job.params), job.plants)
        result = run_tracking(spec)
    except ParameterError as exc:
        return Outcome(job.point_id, RunStatus.INVALID, f"{type(exc).__name__}: {exc}")
    except MecanumError as exc:
        return Outcome(job.point_id, RunStatus.FAILED, f"{type(exc).__name__}: {exc}")
    metrics = {f"{plant}.{key}": float(value) for plant, run in result.runs.items()
               for key, value in run.metrics.as_dict().items()}
    return Outcome(job.point_id, RunStatus.OK, "", metrics)


__all__ = ["TRACKING_FIELDS", "TrackJob", "jobs", "track_point", "track_spec",
           "tracking_metric_names"]
