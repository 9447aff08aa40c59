"""Held-out errors of a fitted form: each held-out run replayed on the fitted vehicle from
its measured start, scored with the comparison's own metrics (the headline of
:func:`mecanum_mj.comparison.metrics.form_metrics`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from analytic.fit import FitResult, RunData, simulate_runs
from mecanum_mj.comparison.metrics import (
    MOTION_THRESHOLDS,
    FormMetrics,
    form_metrics,
    path_length,
)
from mecanum_mj.records import Track


def data_track(run: RunData) -> Track:
    """A logged run as a :class:`Track` named ``"data"``; velocities measured, or else the
    pose's central differences."""
    qdot = run.qdot if run.qdot is not None else np.gradient(run.q, run.t, axis=0)
    phidot = run.phidot if run.phidot is not None else np.zeros_like(run.tau)
    return Track(name="data", t=run.t, q=run.q, qdot=qdot, phi=np.zeros_like(run.tau),
                 phidot=phidot, tau=run.tau)


def predicted_tracks(result: FitResult, runs: Sequence[RunData], *,
                     dt: float = 1e-3) -> list[Track]:
    """The fitted form's replay of each run from its measured start, as Tracks named after
    the form (one batch)."""
    predictions = simulate_runs(runs, [(result.params, result.fitted_form)], dt=dt)[0]
    return [Track(name=result.form.name, t=run.t, q=p.q, qdot=p.qdot,
                  phi=np.zeros_like(run.tau), phidot=p.phidot, tau=run.tau)
            for run, p in zip(runs, predictions, strict=True)]


def holdout_errors(result: FitResult, runs: Sequence[RunData], *,
                   dt: float = 1e-3) -> list[FormMetrics]:
    """The fitted form's errors on each run (held out of the fit), against the data.

    A run without measured velocities is scored on its final pose alone. A run's headline
    counts the motions it makes (planar beyond
    ``MOTION_THRESHOLDS["path"]``, yaw beyond ``MOTION_THRESHOLDS["turn"]``, as the
    comparison does for a run outside Table 2). Yaw is judged on the heading's range, not
    on the summed increments of
    :func:`~mecanum_mj.comparison.metrics.turned_angle`: those count measurement noise as
    turning (0.5 degrees per sample over 50 samples sum to about 0.5 rad), which would
    score a straight run's yaw rate against a scale of its noise.
    """
    out = []
    for run, track in zip(runs, predicted_tracks(result, runs, dt=dt), strict=True):
        ref = data_track(run)
        yaw = float(np.ptp(ref.q[:, 2])) >= MOTION_THRESHOLDS["turn"]
        planar = path_length(ref) >= MOTION_THRESHOLDS["path"] or not yaw
        metrics = form_metrics(result.form.name, ref, track, planar=planar, yaw=yaw)
        if run.qdot is None:
            # No measured velocity: differentiated pose noise is no reference, so the
            # headline counts the final pose only.
            parts = ([metrics.final_position_error_rel] if planar else []) + (
                [metrics.final_heading_error_rel] if yaw else [])
            metrics = dataclasses.replace(metrics, headline=max(parts))
        out.append(metrics)
    return out
