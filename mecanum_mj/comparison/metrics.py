"""One model's errors against a reference model over one run, and their flat
``"<model>.<metric>"`` form shared by summaries, tables and sweeps.

Two references: the contact model (what a MuJoCo user sees; ``"<model>.<metric>"``) and the
rigid finite-roller model (the exact answer; ``"<model>.vs_finite_rollers.<metric>"``)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from mecanum_mj.comparison.directions import DirectionCheck
from mecanum_mj.comparison.models import FINITE_ROLLERS
from mecanum_mj.records import Track, pose_errors, resample
from mecanum_mj.scenarios import Scenario
from mecanum_mj.sim import CONTACT


@dataclasses.dataclass(frozen=True)
class FormMetrics:
    """Errors of one reduced-model form against the contact model over one run.

    Relative errors divide by the contact model's own scale of the quantity: the path length
    for position, the total turned angle for heading, the peak speed for velocity and the
    peak yaw rate for yaw rate (each floored, so a run without that motion does not divide
    by zero: see :data:`SCALE_FLOORS`). Signed ratios compare magnitudes: > 0 means the
    reduced model goes further or faster than the contact model.

    Attributes:
      form: Form name.
      final_position_error: |p_reduced - p_contact| at the end [m].
      final_position_error_rel: The same over the contact path length.
      final_heading_error: theta_reduced - theta_contact at the end [rad].
      final_heading_error_rel: |final heading error| over the contact's turned angle.
      final_velocity_error: |v_reduced - v_contact| at the end [m/s].
      final_velocity_error_rel: The same over the contact's peak speed.
      final_yaw_rate_error: thetadot_reduced - thetadot_contact at the end [rad/s].
      final_yaw_rate_error_rel: |final yaw-rate error| over the contact's peak yaw rate.
      max_position_error: Largest |p_reduced - p_contact| over the run [m].
      max_heading_error: Largest |theta_reduced - theta_contact| over the run [rad].
      rms_position_error: Root-mean-square position error over the run [m].
      distance_ratio: Reduced path length over contact path length, minus 1.
      turn_ratio: Reduced turned angle over contact turned angle, minus 1.
      headline: The run's one-number error: the largest of the final pose and final
        velocity relative errors of the motions the run is about (:func:`motions`):
        planar (position, velocity), yaw (heading, yaw rate) or both.
    """

    form: str
    final_position_error: float
    final_position_error_rel: float
    final_heading_error: float
    final_heading_error_rel: float
    final_velocity_error: float
    final_velocity_error_rel: float
    final_yaw_rate_error: float
    final_yaw_rate_error_rel: float
    max_position_error: float
    max_heading_error: float
    rms_position_error: float
    distance_ratio: float
    turn_ratio: float
    headline: float


SCALE_FLOORS = {"path": 1e-3, "turn": 1e-3, "speed": 1e-3, "yaw_rate": 1e-3}
"""Floors of the relative-error scales [m, rad, m/s, rad/s]: a millimetre, a milliradian."""

MOTION_THRESHOLDS = {"path": 0.01, "turn": 0.1}
"""A run outside Table 2's modes is about planar motion when the contact vehicle travels at
least 1 cm, and about yaw when it turns at least 0.1 rad (6 degrees): below those, a
relative error divides by a scale too small to mean anything (a straight run's heading
drift over its few milliradians of turning)."""


def motions(scenario: Scenario, contact: Track) -> tuple[bool, bool]:
    """(planar, yaw): which motions a run's relative errors are about.

    A Table 2 mode is about the motion it names (a translation planar, a rotation yaw);
    any other run about each motion the contact vehicle makes beyond
    :data:`MOTION_THRESHOLDS` (planar if it makes neither).
    """
    if scenario.mode is not None:
        rotation = scenario.mode.yaw != 0
        return (not rotation, rotation)
    planar = path_length(contact) >= MOTION_THRESHOLDS["path"]
    yaw = turned_angle(contact) >= MOTION_THRESHOLDS["turn"]
    return (planar or not yaw, yaw)


def form_metrics(form: str, reference: Track, track: Track, *, planar: bool = True,
                 yaw: bool = False) -> FormMetrics:
    """Errors of ``track`` against ``reference`` (see :class:`FormMetrics`); the headline
    counts the planar and/or yaw errors (:func:`motions` says which a run is about)."""
    other = resample(track, reference.t)
    err = pose_errors(reference, other)
    dv = np.hypot(other.qdot[:, 0] - reference.qdot[:, 0], other.qdot[:, 1] - reference.qdot[:, 1])
    path = max(path_length(reference), SCALE_FLOORS["path"])
    turn = max(turned_angle(reference), SCALE_FLOORS["turn"])
    speed = max(float(np.max(np.hypot(reference.qdot[:, 0], reference.qdot[:, 1]))),
                SCALE_FLOORS["speed"])
    yaw_rate = max(float(np.max(np.abs(reference.qdot[:, 2]))), SCALE_FLOORS["yaw_rate"])
    dwdot = err["dthetadot"]
    position_rel = float(err["dpos"][-1] / path)
    velocity_rel = float(dv[-1] / speed)
    heading_rel = float(abs(err["dtheta"][-1]) / turn)
    yaw_rate_rel = float(abs(dwdot[-1]) / yaw_rate)
    parts = ([position_rel, velocity_rel] if planar else []) + (
        [heading_rel, yaw_rate_rel] if yaw else [])
    return FormMetrics(
        form=form,
        final_position_error=float(err["dpos"][-1]),
        final_position_error_rel=position_rel,
        final_heading_error=float(err["dtheta"][-1]),
        final_heading_error_rel=heading_rel,
        final_velocity_error=float(dv[-1]),
        final_velocity_error_rel=velocity_rel,
        final_yaw_rate_error=float(dwdot[-1]),
        final_yaw_rate_error_rel=yaw_rate_rel,
        max_position_error=float(np.max(err["dpos"])),
        max_heading_error=float(np.max(np.abs(err["dtheta"]))),
        rms_position_error=float(np.sqrt(np.mean(err["dpos"] ** 2))),
        distance_ratio=float(path_length(other) / path - 1.0) if path > SCALE_FLOORS["path"]
        else 0.0,
        turn_ratio=float(turned_angle(other) / turn - 1.0) if turn > SCALE_FLOORS["turn"]
        else 0.0,
        headline=max(parts) if parts else 0.0,
    )


def path_length(track: Track) -> float:
    """Length of the planar path of G [m]."""
    return float(np.sum(np.hypot(np.diff(track.q[:, 0]), np.diff(track.q[:, 1]))))


def turned_angle(track: Track) -> float:
    """Total angle turned, counting both senses [rad]."""
    return float(np.sum(np.abs(np.diff(track.q[:, 2]))))


def velocity_turn_deg(track: Track) -> float | None:
    """Angle from the first to the last planar velocity in {I} [deg], counter-clockwise
    positive (None when either is below 1 mm/s): how far a coasting vehicle's velocity
    turned (erratum 3 of docs/errata.md)."""
    v0, v1 = track.qdot[0, :2], track.qdot[-1, :2]
    if min(np.hypot(*v0), np.hypot(*v1)) < 1e-3:
        return None
    cross = v0[0] * v1[1] - v0[1] * v1[0]
    return float(math.degrees(math.atan2(cross, float(v0 @ v1))))


def _slug(label: str) -> str:
    out = "".join(c if c.isalnum() else "_" for c in label.lower())
    return "_".join(p for p in out.split("_") if p)


METRIC_FIELDS = tuple(f.name for f in dataclasses.fields(FormMetrics) if f.name != "form")
"""The :class:`FormMetrics` fields every form records, in order."""


VS_FINITE_ROLLERS = f"vs_{FINITE_ROLLERS}"
"""Middle part of the flat names of errors against the finite-roller model."""


def metrics_against(reference: str, tracks: Mapping[str, Track], *, planar: bool = True,
                    yaw: bool = False) -> dict[str, FormMetrics]:
    """Errors of every track but ``reference`` against ``tracks[reference]``
    (:func:`form_metrics`), in the order of ``tracks``."""
    ref = tracks[reference]
    return {name: form_metrics(name, ref, track, planar=planar, yaw=yaw)
            for name, track in tracks.items() if name != reference}


def metric_names(forms: Sequence[str]) -> tuple[str, ...]:
    """Every metric :func:`flat_metrics` gives a run without a budget, in a fixed order:
    ``<form>.<FormMetrics field>`` for each form (against the contact model); with
    :data:`~mecanum_mj.comparison.models.FINITE_ROLLERS` among the forms,
    ``<model>.vs_finite_rollers.<field>`` for the contact model and each other form; then
    ``<model>.direction_ok`` (1.0 when the model moves the way Table 2 names; mode
    scenarios only) for the contact model and each form."""
    names = [f"{form}.{key}" for form in forms for key in METRIC_FIELDS]
    if FINITE_ROLLERS in forms:
        names += [f"{model}.{VS_FINITE_ROLLERS}.{key}"
                  for model in (CONTACT, *forms) if model != FINITE_ROLLERS
                  for key in METRIC_FIELDS]
    names += [f"{model}.direction_ok" for model in (CONTACT, *forms)]
    return tuple(names)


def flat_metrics(metrics: Mapping[str, FormMetrics], directions: Mapping[str, DirectionCheck],
                 budget: Iterable[tuple[str, FormMetrics]] = (),
                 vs_finite_rollers: Mapping[str, FormMetrics] | None = None
                 ) -> dict[str, float]:
    """Every metric as ``"<form>.<metric>"`` -> float (:data:`METRIC_FIELDS`), then
    ``"<model>.vs_finite_rollers.<metric>"`` for the errors against the finite-roller model,
    then ``"budget.<step>"`` -> the step's headline, then ``"<model>.direction_ok"``."""
    out: dict[str, float] = {}
    for name, m in metrics.items():
        for key in METRIC_FIELDS:
            out[f"{name}.{key}"] = float(getattr(m, key))
    for name, m in (vs_finite_rollers or {}).items():
        for key in METRIC_FIELDS:
            out[f"{name}.{VS_FINITE_ROLLERS}.{key}"] = float(getattr(m, key))
    for label, m in budget:
        out[f"budget.{_slug(label)}"] = m.headline
    for name, d in directions.items():
        out[f"{name}.direction_ok"] = float(d.passed)
    return out
