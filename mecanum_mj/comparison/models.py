"""The models a comparison can set beside the contact model, run by name on one time grid.

A model name is either a reduced-model form (:data:`analytic.reduced.forms.FORMS`, run by
:func:`analytic.simulate` at :data:`REDUCED_DT`) or :data:`FINITE_ROLLERS`, the rigid
finite-roller model (:func:`analytic.simulate_finite_rollers`) with the contact model's own
roller phases (:attr:`mecanum_mj.model.geometry.WheelGeometry.phases`) and the vehicle's
handedness. :func:`model_tracks` is the one place that knows how to run a name.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.finite_rollers import DEFAULT_DT as FINITE_ROLLERS_DT
from analytic.finite_rollers import (
    MODEL_NAME,
    FiniteRollerRun,
    RollerSpinStart,
    simulate_finite_rollers,
)
from analytic.reduced.forms import FORMS, ModelForm
from analytic.reduced.integrate import simulate, vehicle_list
from mecanum_mj.model.geometry import wheel_geometry
from mecanum_mj.model.params import ContactParams
from mecanum_mj.records import Track, resample, track_of
from mecanum_mj.scenarios import Scenario

FINITE_ROLLERS = MODEL_NAME
"""Name of the rigid finite-roller model, the comparisons' exact reference."""

MODEL_NAMES: tuple[str, ...] = (*FORMS, FINITE_ROLLERS)
"""Every model name a comparison accepts beside the contact model."""

RECORD_DT = 0.01
"""Recording interval of a comparison [s]: every model's track is sampled on this grid."""
REDUCED_DT = 1e-3
"""Step of the reduced model's RK4 [s]; its integration error is far below the model errors
measured here (RK4 at 1 ms on these time scales is accurate to about 1e-9 relative)."""


def check_models(models: Sequence[str], where: str = "forms") -> tuple[str, ...]:
    """``models`` as a tuple, each one of :data:`MODEL_NAMES`, none twice, at least one.

    Raises:
      ParameterError: an unknown or repeated name, or none (names ``where``).
    """
    models = tuple(models)
    if not models:
        raise ParameterError(where, list(models),
                             f"needs at least one of {', '.join(MODEL_NAMES)}")
    for name in models:
        if name not in MODEL_NAMES:
            raise ParameterError(where, name, f"must be one of {', '.join(MODEL_NAMES)}")
    if len(set(models)) != len(models):
        raise ParameterError(where, list(models), "names a model twice")
    return models


@dataclasses.dataclass(frozen=True, eq=False)
class ModelRuns:
    """Models run on one grid.

    Attributes:
      tracks: Model name -> :class:`Track` on the grid, in the order asked for.
      finite_rollers: The finite-roller run (energy books, roller state) when
        :data:`FINITE_ROLLERS` was asked for, else None.
    """

    tracks: dict[str, Track]
    finite_rollers: FiniteRollerRun | None


def _record_step(grid: np.ndarray) -> float:
    return float(grid[1] - grid[0]) if grid.size > 1 else REDUCED_DT


def reduced_tracks(
    params: VehicleParams,
    scenario: Scenario,
    forms: Sequence[str | ModelForm],
    grid: np.ndarray,
    *,
    names: Sequence[str] | None = None,
    progress: Callable[[float], None] | None = None,
) -> dict[str, Track]:
    """All ``forms`` of the reduced model on ``scenario`` in one batched call, sampled on
    ``grid`` (a multiple of :data:`REDUCED_DT`; shape (T,), from 0)."""
    decimation = max(1, round(_record_step(grid) / REDUCED_DT))
    traj = simulate(params, list(forms), scenario.torque, t_end=float(grid[-1]), dt=REDUCED_DT,
                    q0=scenario.q0, qdot0=scenario.qdot0, decimation=decimation,
                    progress=progress)
    names = list(names) if names is not None else [
        f if isinstance(f, str) else _form_label(f) for f in forms]
    out = {}
    for i, name in enumerate(names):
        tr = track_of(traj, i, name)
        out[name] = tr if np.array_equal(traj.t, grid) else resample(tr, grid)
    return out


def _form_label(form: ModelForm) -> str:
    for name, preset in FORMS.items():
        if preset == form:
            return name
    return "custom"


def finite_roller_runs(params: VehicleParams | Sequence[VehicleParams],
                       setups: Sequence[tuple[ContactParams, Scenario]],
                       grid: np.ndarray) -> tuple[list[Track], FiniteRollerRun]:
    """The finite-roller model on B scenarios in one batched call, each as a
    :class:`Track` on ``grid`` (shape (T,), uniform from 0), and the batch's run.

    The rollers are the contact model's: its roller phases (``wheel_geometry(params,
    contact).phases``, one contact setting per scenario) and ``params.handedness``; each run
    starts as the contact model does (:mod:`mecanum_mj.sim.start`): wheels at phi = 0, the
    floor rollers rolling without slip and the others turning with their hubs
    (:attr:`RollerSpinStart.HUB`). The step is the largest divisor of the grid step not above
    :data:`analytic.finite_rollers.DEFAULT_DT` (e.g. 10 ms / 3), so every grid time is a step
    time.

    Args:
      params: The vehicle all scenarios share, or one per scenario (sharing their roller
        count: :func:`analytic.finite_rollers.simulate_finite_rollers`).
      setups: (contact settings, scenario) of each run; the scenarios' torque profiles must
        share their knot times (e.g. Table 2 modes).
      grid: Sample times [s].

    Raises:
      ParameterError: scenarios whose torque knots differ, or a bad vehicle or step.
    """
    if not setups:
        raise ParameterError("setups", [], "needs at least one (contact, scenario)")
    scenarios = [sc for _, sc in setups]
    vehicles = vehicle_list(params)
    if len(vehicles) == 1:
        vehicles = vehicles * len(setups)
    if len(vehicles) != len(setups):
        raise ParameterError("params", len(vehicles),
                             f"must give 1 vehicle or one per setup ({len(setups)})")
    knots = scenarios[0].torque.t
    for sc in scenarios[1:]:
        if not np.array_equal(sc.torque.t, knots):
            raise ParameterError("setups", sc.name, "torque profiles of one batch must share "
                                 "their knot times")
    record = _record_step(grid)
    per_sample = max(1, math.ceil(record / FINITE_ROLLERS_DT - 1e-9))
    samples = max(1, round(float(grid[-1]) / record))
    torque = TorqueProfile(knots, np.stack([sc.torque.tau for sc in scenarios]))
    run = simulate_finite_rollers(
        vehicles, torque, t_end=samples * record, dt=record / per_sample,
        q0=np.stack([sc.q0 for sc in scenarios]),
        qdot0=np.stack([sc.qdot0 for sc in scenarios]),
        phases=np.array([wheel_geometry(vehicle, contact).phases
                         for vehicle, (contact, _) in zip(vehicles, setups, strict=True)]),
        roller_spin=RollerSpinStart.HUB, decimation=per_sample, batch=len(setups))
    traj = run.trajectory
    # The run's times are the grid's to rounding (k dt decimation against k record).
    same = traj.t.shape == grid.shape and np.allclose(traj.t, grid, rtol=0, atol=1e-9)
    tracks = []
    for row in range(len(setups)):
        track = track_of(traj, row, FINITE_ROLLERS)
        tracks.append(dataclasses.replace(track, t=grid) if same else resample(track, grid))
    return tracks, run


def finite_roller_run(params: VehicleParams, contact: ContactParams, scenario: Scenario,
                      grid: np.ndarray) -> tuple[Track, FiniteRollerRun]:
    """:func:`finite_roller_runs` of one scenario: its track and its run, whose energy books
    (shape (T,)) and roller state drop the batch axis (its trajectory keeps a batch of one)."""
    tracks, run = finite_roller_runs(params, [(contact, scenario)], grid)
    return tracks[0], _single(run)


def _single(run: FiniteRollerRun) -> FiniteRollerRun:
    books = run.energy
    energy = dataclasses.replace(books, **{f.name: getattr(books, f.name)[0]
                                           for f in dataclasses.fields(books)})
    return dataclasses.replace(run, energy=energy, roller_spin=run.roller_spin[0],
                               contact_roller=run.contact_roller[0],
                               handovers=run.handovers[0],
                               boundary_impulses=run.boundary_impulses[0])


def model_tracks(
    params: VehicleParams,
    contact: ContactParams,
    scenario: Scenario,
    models: Sequence[str],
    grid: np.ndarray,
    *,
    extra_forms: Sequence[tuple[str, ModelForm]] = (),
    progress: Callable[[float], None] | None = None,
) -> ModelRuns:
    """Every model of ``models`` (:data:`MODEL_NAMES`) on ``scenario``, on ``grid``.

    The reduced forms, with ``extra_forms`` (name, form) appended, go into one batched
    :func:`reduced_tracks` call; :data:`FINITE_ROLLERS` into :func:`finite_roller_run`.

    Args:
      params: The vehicle as run.
      contact: The contact-model settings whose roller phases the finite-roller model takes.
      scenario: What to run.
      models: Model names, checked by :func:`check_models`.
      grid: Sample times, shape (T,) [s], uniform from 0.
      extra_forms: Further reduced forms to run in the same batch, by name.
      progress: Called with the reduced models' simulated time done [s].

    Returns:
      :class:`ModelRuns` with ``models`` then the ``extra_forms`` names as its tracks.
    """
    models = check_models(models)
    forms = [m for m in models if m != FINITE_ROLLERS]
    tracks: dict[str, Track] = {}
    if forms or extra_forms:
        tracks = reduced_tracks(params, scenario, [*forms, *(f for _, f in extra_forms)], grid,
                                names=[*forms, *(n for n, _ in extra_forms)],
                                progress=progress)
    run = None
    if FINITE_ROLLERS in models:
        tracks[FINITE_ROLLERS], run = finite_roller_run(params, contact, scenario, grid)
    order = [*models, *(n for n, _ in extra_forms)]
    return ModelRuns(tracks={name: tracks[name] for name in order}, finite_rollers=run)
