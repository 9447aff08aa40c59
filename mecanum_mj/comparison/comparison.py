"""Drive the contact model, the reduced model and the rigid finite-roller model with the same
wheel torques and measure where, and by how much, each approximation is wrong.

All models start from the same parameter object and initial state; the contact model's
chassis pose is reduced to (x, y, theta) of the geometric centre G; every track is put on the
contact model's recording grid. The metrics (:class:`FormMetrics`) are pairwise, three ways
when the finite-roller model is compared:

- each model against the contact model (what a MuJoCo user sees; :attr:`Comparison.metrics`);
- each reduced form against the finite-roller model (the modelling error of the reduced
  equations) and the contact model against it (the soft-contact artefact;
  :attr:`Comparison.metrics_vs_finite_rollers`).

The error budget runs the printed Lin & Shih form and then switches the corrections on one at
a time, so each erratum and each neglected effect gets its share, against both references.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.finite_rollers import FiniteRollerRun
from analytic.reduced.forms import ModelForm, get_form
from mecanum_mj.comparison.directions import DirectionCheck, direction_check
from mecanum_mj.comparison.energy_summary import energy_summary
from mecanum_mj.comparison.metrics import (
    METRIC_FIELDS,
    FormMetrics,
    flat_metrics,
    form_metrics,
    metrics_against,
    motions,
    path_length,
    turned_angle,
    velocity_turn_deg,
)
from mecanum_mj.comparison.models import (
    FINITE_ROLLERS,
    RECORD_DT,
    REDUCED_DT,
    ModelRuns,
    check_models,
    model_tracks,
    reduced_tracks,
)
from mecanum_mj.model.params import ContactParams
from mecanum_mj.provenance import provenance
from mecanum_mj.records import Track, pose_errors
from mecanum_mj.scenarios import Scenario
from mecanum_mj.sim import CONTACT, ContactRun, RunSoFar, record_times, simulate_contact

__all__ = ["BUDGET_STEPS", "DEFAULT_FORMS", "RECORD_DT", "REDUCED_DT", "Comparison",
           "ComparisonSoFar", "TrackScores", "compare", "finite_roller_errors", "reduced_tracks",
           "score_tracks", "vs_finite_rollers"]

DEFAULT_FORMS = ("lin_shih", "corrected", "corrected_rollers", "roller_memory", FINITE_ROLLERS)
"""Models compared with the contact model by default: the reduced model as printed,
corrected, corrected plus rollers, and the rigid finite-roller model (the reference of the
three-way comparison)."""

BUDGET_STEPS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("lin_shih", {}),
    ("+ exact yaw inertia (erratum 2)", {"yaw_inertia": "exact"}),
    ("+ gyroscopic term (erratum 3)", {"gyroscopic": True}),
    ("+ centre-of-mass sign (erratum 5)", {"com_convention": "physical"}),
    ("+ roller spin inertia, all rollers", {"roller_inertia": True, "roller_spin": "all"}),
    ("+ finite-roller kinematics", {"roller_kinematics": True}),
    ("corrected_rollers + roller store", {"roller_kinematics": False, "roller_spin": "memory",
                                          "store_compartments": 5}),
    ("+ re-entry at the sweep ends", {"sweep_ends": True}),
    ("+ lever-jump loss", {"lever_loss": True}),
    ("+ force factor 1/kappa (roller_memory)", {"roller_kinematics": True}),
)
"""The error budget: each step switches one more correction on, starting from the printed
form. The fourth step is the ``corrected`` form, the fifth ``corrected_rollers``; the last
adds the finite-roller kinematic correction, which ``corrected_rollers`` leaves out. The
roller-memory steps follow from ``corrected_rollers``: the spin store of the rollers off the
floor (re-entering to the sweep-mean spin), re-entry at the sweep ends' rows, the lever-jump
loss, and the force factor 1/kappa, which makes ``roller_memory``
(docs/roller_memory.md)."""


def vs_finite_rollers(name: str) -> str:
    """The name of model ``name``'s pose errors against the finite-roller model."""
    return f"{name}_vs_{FINITE_ROLLERS}"


def finite_roller_errors(tracks: Mapping[str, Track]) -> dict[str, dict[str, np.ndarray]]:
    """Every track's pose errors (``dpos`` [m], ``dtheta`` [rad]) against the finite-roller
    track, on its times, under :func:`vs_finite_rollers` of its name, in the order of
    ``tracks``; none when :data:`FINITE_ROLLERS` is not among them."""
    if FINITE_ROLLERS not in tracks:
        return {}
    exact = tracks[FINITE_ROLLERS]
    return {vs_finite_rollers(name): _pose_series(exact, tr) for name, tr in tracks.items()
            if name != FINITE_ROLLERS}


@dataclasses.dataclass(frozen=True, eq=False)
class ComparisonSoFar:
    """A comparison while its contact model runs (:func:`compare`'s ``observe``).

    Attributes:
      compared: Model name -> its whole :class:`Track` on the recording grid (these models
        run first).
      contact_run: The contact model's samples so far, shape (m, ...) of each field.
    """

    compared: dict[str, Track]
    contact_run: ContactRun

    @property
    def tracks(self) -> dict[str, Track]:
        """Track name -> track, the contact model's (so far) first, as
        :attr:`Comparison.tracks`."""
        return {CONTACT: self.contact_run.track(), **self.compared}


@dataclasses.dataclass(frozen=True, eq=False)
class Comparison:
    """All models on one scenario.

    Attributes:
      scenario: The scenario run.
      params: The vehicle as run (with the scenario's friction).
      contact: The contact-model numerics.
      tracks: Track name -> :class:`Track` on one time grid, the contact model first.
      contact_run: The contact model's full record (roller angles, contacts).
      metrics: Model name -> :class:`FormMetrics` against the contact model.
      budget: (step label, :class:`FormMetrics` against the contact model) for each step of
        :data:`BUDGET_STEPS`.
      directions: Track name -> :class:`DirectionCheck` (mode scenarios only).
      errors: Series name -> pose error series on the grid (``dpos`` [m], ``dtheta``
        [rad]): each model's against the contact model under its name, and with the
        finite-roller model compared, the contact model's and each reduced form's against
        it under ``"<model>_vs_finite_rollers"``.
      metrics_vs_finite_rollers: Model name (``contact`` first, then each reduced form) ->
        :class:`FormMetrics` against the finite-roller model; empty when it is not compared.
      budget_vs_finite_rollers: The budget's steps against the finite-roller model (empty
        when it is not compared or there is no budget).
      finite_rollers: The finite-roller run (its energy books), when compared.
    """

    scenario: Scenario
    params: VehicleParams
    contact: ContactParams
    tracks: dict[str, Track]
    contact_run: ContactRun
    metrics: dict[str, FormMetrics]
    budget: tuple[tuple[str, FormMetrics], ...]
    directions: dict[str, DirectionCheck]
    errors: dict[str, dict[str, np.ndarray]]
    metrics_vs_finite_rollers: dict[str, FormMetrics] = dataclasses.field(default_factory=dict)
    budget_vs_finite_rollers: tuple[tuple[str, FormMetrics], ...] = ()
    finite_rollers: FiniteRollerRun | None = None

    @property
    def motions(self) -> tuple[bool, bool]:
        """(planar, yaw): the motions this run's headline errors are about
        (:func:`~mecanum_mj.comparison.metrics.motions`)."""
        return motions(self.scenario, self.tracks[CONTACT])

    def energy(self) -> dict[str, dict[str, Any]]:
        """The energy books of the models that keep them (the summary's ``"energy"``,
        :func:`~mecanum_mj.comparison.energy_summary.energy_summary`)."""
        exact = self.finite_rollers
        return energy_summary(self.contact_run.energy, None if exact is None else exact.energy)

    def metrics_dict(self) -> dict[str, float]:
        """Every metric flat (:func:`~mecanum_mj.comparison.metrics.flat_metrics`), budget
        included."""
        return flat_metrics(self.metrics, self.directions, self.budget,
                            self.metrics_vs_finite_rollers)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary: scenario, per model the final pose and velocity, the
        metrics against the contact model and against the finite-roller model, the budget,
        the direction checks and the energy books (schema in docs/summary_json.md)."""
        models = {}
        for name, tr in self.tracks.items():
            models[name] = {
                "final_q": [float(v) for v in tr.q[-1]],
                "final_qdot": [float(v) for v in tr.qdot[-1]],
                "path_length_m": path_length(tr),
                "turned_angle_rad": turned_angle(tr),
                "velocity_turn_deg": velocity_turn_deg(tr),
            }
        cr = self.contact_run
        if cr.contacts is None or cr.max_roller_contacts is None:
            raise ParameterError("contact_run", "a rollout run",
                                 "a summary needs a stepped run with its contact counts")
        out = {
            "scenario": self.scenario.as_dict(),
            "t_end_s": float(self.tracks[CONTACT].t[-1]),
            "models": models,
            "metrics": _metric_table(self.metrics),
            "budget": _budget_rows(self.budget),
            "directions": {name: dataclasses.asdict(d) for name, d in self.directions.items()},
            "contact_diagnostics": {
                "min_contacts_per_wheel": int(cr.contacts.min()),
                "max_contacts_per_roller": int(cr.max_roller_contacts.max()),
                "fraction_samples_wheel_airborne": cr.airborne_fraction(),
                "timestep_s": float(cr.timestep),
            },
        }
        if self.metrics_vs_finite_rollers:
            out["metrics_vs_finite_rollers"] = _metric_table(self.metrics_vs_finite_rollers)
            out["budget_vs_finite_rollers"] = _budget_rows(self.budget_vs_finite_rollers)
        energy = self.energy()
        if energy:
            out["energy"] = energy
        out["provenance"] = provenance(self.contact)
        return out


def _metric_table(metrics: dict[str, FormMetrics]) -> dict[str, dict[str, float]]:
    return {name: {k: getattr(m, k) for k in METRIC_FIELDS} for name, m in metrics.items()}


def _budget_rows(budget: Sequence[tuple[str, FormMetrics]]) -> list[dict[str, Any]]:
    return [{"step": label, "headline": m.headline,
             "final_position_error_rel": m.final_position_error_rel,
             "final_velocity_error_rel": m.final_velocity_error_rel,
             "final_heading_error_rel": m.final_heading_error_rel,
             "final_yaw_rate_error_rel": m.final_yaw_rate_error_rel}
            for label, m in budget]


@dataclasses.dataclass(frozen=True, eq=False)
class TrackScores:
    """The metrics of several models' tracks of one scenario (:func:`score_tracks`).

    Attributes:
      planar, yaw: The motions the headline errors are about (:func:`motions`).
      metrics: Model name -> :class:`FormMetrics` against the contact model.
      vs_finite_rollers: Model name -> :class:`FormMetrics` against the finite-roller model
        (the contact model first); empty when it is not among the tracks.
      directions: Model name -> :class:`DirectionCheck` (mode scenarios only).
    """

    planar: bool
    yaw: bool
    metrics: dict[str, FormMetrics]
    vs_finite_rollers: dict[str, FormMetrics]
    directions: dict[str, DirectionCheck]


def score_tracks(scenario: Scenario, vehicle: VehicleParams,
                 tracks: Mapping[str, Track]) -> TrackScores:
    """Score ``tracks`` (model name -> track on one grid, :data:`CONTACT` first) of
    ``scenario`` run on ``vehicle``: every model against the contact model, against the
    finite-roller model when it is among them, and the Table 2 direction checks. What a
    comparison (:func:`compare`) and a sweep point report."""
    planar, yaw = motions(scenario, tracks[CONTACT])
    metrics = metrics_against(CONTACT, tracks, planar=planar, yaw=yaw)
    vs_finite = (metrics_against(FINITE_ROLLERS, tracks, planar=planar, yaw=yaw)
                 if FINITE_ROLLERS in tracks else {})
    directions = {}
    for name, track in tracks.items():
        check = direction_check(track, scenario, vehicle)
        if check is not None:
            directions[name] = check
    return TrackScores(planar=planar, yaw=yaw, metrics=metrics, vs_finite_rollers=vs_finite,
                       directions=directions)


def budget_forms() -> list[tuple[str, ModelForm]]:
    """(label, form) of every step of :data:`BUDGET_STEPS`, each cumulative on the last."""
    form = get_form("lin_shih")
    out = []
    for label, change in BUDGET_STEPS:
        form = dataclasses.replace(form, **change)
        out.append((label, form))
    return out


def compare(
    params: VehicleParams,
    contact: ContactParams | None,
    scenario: Scenario,
    *,
    models: Sequence[str] = DEFAULT_FORMS,
    record_dt: float = RECORD_DT,
    budget: bool = True,
    run: Callable[..., ContactRun] = simulate_contact,
    progress: Callable[[float], None] | None = None,
    observe: Callable[[float, Callable[[], ComparisonSoFar]], None] | None = None,
) -> Comparison:
    """Run ``scenario`` on the contact model and on each model of ``models``; measure.

    Args:
      params: The vehicle (the scenario's wheel friction, if it has one, replaces ``f``).
      contact: Contact-model numerics (None: defaults).
      scenario: What to run.
      models: Models to compare (:data:`~mecanum_mj.comparison.models.MODEL_NAMES`: reduced
        forms and ``finite_rollers``); with ``finite_rollers`` among them, the comparison
        is three-way.
      record_dt: Recording interval of all models [s]; a multiple of 1 ms.
      budget: Also run the error-budget forms (:data:`BUDGET_STEPS`).
      run: The contact-model runner (``simulate_contact``'s signature).
      progress: Called as the work advances with the simulated time done [s], counting
        the contact model's run then the reduced models' (so it ends at twice the duration);
        with ``observe``, the compared models' run first.
      observe: Streams the comparison as the contact model computes it: the compared
        models run first, on the grid the contact run will have
        (:func:`~mecanum_mj.sim.record_times`), then the contact model, which calls this
        after each recorded sample with its time [s] and a function building the
        :class:`ComparisonSoFar` (``run`` gets it as its ``observe``). The results are
        those of a run without it.

    Returns:
      The :class:`Comparison`.
    """
    models = check_models(models)
    steps = record_dt / REDUCED_DT
    if not (record_dt > 0 and abs(steps - round(steps)) < 1e-9):
        raise ParameterError("record_dt", record_dt, "must be a positive multiple of 0.001 s")
    contact = contact or ContactParams()
    vehicle = scenario.vehicle(params)
    labelled = [(f"budget/{label}", form) for label, form in budget_forms()] if budget else []

    def run_models(grid: np.ndarray, offset: float) -> ModelRuns:
        # One batched reduced-model call for the compared forms and the budget's steps.
        return model_tracks(vehicle, contact, scenario, models, grid, extra_forms=labelled,
                            progress=None if progress is None else
                            (lambda t: progress(offset + t)))

    def run_contact(offset: float, **streaming: Any) -> ContactRun:
        return run(vehicle, contact, scenario.torque, scenario.duration, record_dt=record_dt,
                   q0=scenario.q0, qdot0=scenario.qdot0,
                   progress=progress if progress is None or not offset else
                   (lambda t: progress(offset + t)), **streaming)

    if observe is None:
        crun = run_contact(0.0)
        runs = run_models(crun.t, scenario.duration)
    else:
        runs = run_models(record_times(contact, scenario.duration, record_dt), 0.0)
        first = {name: runs.tracks[name] for name in models}

        def observe_contact(t: float, so_far: RunSoFar) -> None:
            observe(t, lambda: ComparisonSoFar(compared=first, contact_run=so_far()))

        crun = run_contact(scenario.duration, observe=observe_contact)
        if not np.array_equal(crun.t, record_times(contact, scenario.duration, record_dt)):
            raise ParameterError("run", run, "recorded times other than record_times'; "
                                 "the compared models ran on those")
    ref = crun.track()
    compared = {name: runs.tracks[name] for name in models}
    tracks = {CONTACT: ref, **compared}
    scores = score_tracks(scenario, vehicle, tracks)
    planar, yaw = scores.planar, scores.yaw
    steps_of = [(label.removeprefix("budget/"), runs.tracks[label]) for label, _ in labelled]
    budget_rows = [(label, form_metrics(label, ref, tr, planar=planar, yaw=yaw))
                   for label, tr in steps_of]
    errors = {name: _pose_series(ref, tr) for name, tr in compared.items()}
    budget_finite: list[tuple[str, FormMetrics]] = []
    if FINITE_ROLLERS in tracks:
        exact = tracks[FINITE_ROLLERS]
        budget_finite = [(label, form_metrics(label, exact, tr, planar=planar, yaw=yaw))
                         for label, tr in steps_of]
    errors.update(finite_roller_errors(tracks))
    return Comparison(scenario=scenario, params=vehicle, contact=contact, tracks=tracks,
                      contact_run=crun, metrics=scores.metrics, budget=tuple(budget_rows),
                      directions=scores.directions, errors=errors,
                      metrics_vs_finite_rollers=scores.vs_finite_rollers,
                      budget_vs_finite_rollers=tuple(budget_finite),
                      finite_rollers=runs.finite_rollers)


def _pose_series(reference: Track, track: Track) -> dict[str, np.ndarray]:
    return {k: v for k, v in pose_errors(reference, track).items() if k in ("dpos", "dtheta")}
