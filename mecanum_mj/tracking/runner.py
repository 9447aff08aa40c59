"""A tracking run: one controller, designed on one reduced form, closing the loop around
each of several plants (:mod:`mecanum_mj.tracking.plants`) over a desired path.

Per control period T = 1 / control_rate the runner samples the plant's state, asks the
controller for its torque (``controller.torque(k T, state)``: the controller adds its
noise, evaluates its law and limits the torque), records the sample and holds the torque
for the period's T / dt physics steps (a zero-order hold). Every plant starts on the path's
start pose at rest. The metrics (:func:`analytic.tracking.loop.tracking_metrics`) compare the
recorded poses at the K + 1 sample times with the desired poses there.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping

import numpy as np

from analytic.core.bounds import MAX_SAMPLES, check_samples, check_steps
from analytic.core.errors import ParameterError, check_positive
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.finite_rollers import MODEL_NAME as FINITE_ROLLERS
from analytic.reduced.forms import FORMS
from analytic.reduced.kinematics import inverse_kinematics
from analytic.tracking.control import (
    AdaptiveGains,
    ComputedTorqueGains,
    Controller,
    ControllerKind,
    ControllerLog,
    LoopSettings,
    make_controller,
)
from analytic.tracking.loop import TrackingMetrics, run_loop
from analytic.tracking.paths import DesiredPath
from mecanum_mj.model.params import ContactParams, ContactPreset
from mecanum_mj.provenance import provenance
from mecanum_mj.records import Track
from mecanum_mj.scenarios import TOUR_FRICTION
from mecanum_mj.tracking.paths import desired_path, path_label
from mecanum_mj.tracking.plants import (
    DEFAULT_PLANTS,
    PLANT_NAMES,
    AnyPlant,
    make_plant,
    max_plant_dt,
    plant_dt,
    plant_track,
)

DESIRED = "desired"
"""Track name of the desired path."""

DEFAULT_PARAMS = VehicleParams().replace(f=(TOUR_FRICTION,) * NUM_WHEELS)
"""The vehicle of a tracking run: the defaults with the tour's wheel friction
(:data:`mecanum_mj.scenarios.TOUR_FRICTION`, 2.6 N), which the designs compensate."""

def _contact_default() -> ContactParams:
    return ContactParams.preset(ContactPreset.REFERENCE)


def contact_for(preset: ContactPreset | str, loop: LoopSettings,
                **fields: object) -> ContactParams:
    """The contact preset ``preset`` (fields changed by ``fields``, named flat) with its
    timestep shortened, where needed, to the largest step that divides the control period T
    (the ``fast`` preset's 2 ms into T = 5 ms gives 5/3 ms); ``reference`` (0.25 ms) divides
    every rate that is a divisor of 4 kHz unchanged. A period shorter than the step, or a
    timestep given in ``fields``, is kept, so the run reports the control rate above the
    physics rate or a period that is not a whole number of steps.
    """
    base = ContactParams.preset(preset, **fields)
    if "timestep" in fields:
        return base
    dt, period = base.solver.timestep, loop.period
    if period < dt:
        return base
    steps = math.ceil(period / dt - 1e-6)
    if abs(steps * dt - period) <= 1e-9 * period:
        return base
    return dataclasses.replace(base, solver=dataclasses.replace(base.solver,
                                                                timestep=period / steps))


@dataclasses.dataclass(frozen=True)
class TrackSpec:
    """What a tracking run does: path, controller, design, loop and plants.

    Attributes:
      path: A built-in path name (:data:`~mecanum_mj.tracking.paths.PATH_NAMES`) or a CSV file.
      controller: The control law (:class:`analytic.tracking.control.ControllerKind` or its value).
      design_form: The reduced form the law is designed on (:data:`analytic.reduced.forms.FORMS`).
      plants: The plants to run it on (:data:`~mecanum_mj.tracking.plants.PLANT_NAMES`;
        default :data:`~mecanum_mj.tracking.plants.DEFAULT_PLANTS`).
      loop: Control rate [Hz], torque limit [N m] and sensor noise.
      gains: The law's gains (None: its defaults; none for feed-forward).
      params: The vehicle of the design and of every plant.
      contact: The contact model's settings (default: the ``reference`` preset).
      t_end: Length of the run [s]; None for the path's duration.

    Raises:
      ParameterError: a bad field, or a run beyond the bounds of :mod:`analytic.core.bounds`,
        refused before anything is allocated (:meth:`check_work`).
    """

    path: str = "tour"
    controller: ControllerKind | str = ControllerKind.COMPUTED_TORQUE
    design_form: str = "corrected_rollers"
    plants: tuple[str, ...] = DEFAULT_PLANTS
    loop: LoopSettings = dataclasses.field(default_factory=LoopSettings)
    gains: ComputedTorqueGains | AdaptiveGains | None = None
    params: VehicleParams = DEFAULT_PARAMS
    contact: ContactParams = dataclasses.field(default_factory=_contact_default)
    t_end: float | None = None
    desired: DesiredPath = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "controller", ControllerKind.parse(self.controller))
        if self.design_form not in FORMS:
            raise ParameterError("design_form", self.design_form,
                                 f"must be one of {', '.join(FORMS)}")
        plants = tuple(self.plants)
        if not plants or len(set(plants)) != len(plants):
            raise ParameterError("plants", list(plants), "name at least one plant, each once")
        for p in plants:
            if p not in PLANT_NAMES:
                raise ParameterError("plants", p, f"must be among {', '.join(PLANT_NAMES)}")
        object.__setattr__(self, "plants", plants)
        if self.t_end is not None:
            check_positive("t_end", self.t_end, "s")
        object.__setattr__(self, "desired", desired_path(self.path))
        self.check_work()
        self.make_controller()  # checks the gains against the kind

    def check_work(self) -> None:
        """Refuse a run beyond :mod:`analytic.core.bounds`, in this order, each naming its
        field and the valid range:

        1. its length (``t_end``, or the ``path`` when it sets the length): each plant's
           steps at its largest physics step (:func:`~mecanum_mj.tracking.plants.max_plant_dt`)
           at most :data:`~analytic.core.bounds.MAX_STEPS`;
        2. the control rate: at least one control period in the run, at most
           :data:`~analytic.core.bounds.MAX_SAMPLES` samples in it and at most each plant's
           physics rate, its period a whole number of the plant's steps;
        3. the path's own length (longer than a run given ``t_end``): its samples at the
           control rate (the controller's table of desired poses) at most
           :data:`~analytic.core.bounds.MAX_SAMPLES`;
        4. each plant's steps as run: K = ceil(duration / T) periods of T / dt steps.
        """
        duration, rate, period = self.duration, self.loop.control_rate, self.loop.period
        blame, value = ("t_end", self.t_end) if self.t_end is not None else ("path", self.path)
        for plant in self.plants:
            check_steps(blame, value, duration, max_plant_dt(plant, self.contact))
        # finite_rollers steps at the control period when it is shorter than its own step.
        physics = {p: 1.0 / max_plant_dt(p, self.contact) for p in self.plants
                   if p != FINITE_ROLLERS}
        top, why = MAX_SAMPLES / duration, f"at most {MAX_SAMPLES:.3g} samples"
        for p, r in physics.items():
            if r < top:
                top, why = r, f"at most the physics rate of {p}"
        # 1e-9 relative: the rounding the runner allows in counting periods and substeps.
        if not (1.0 / duration <= rate * (1 + 1e-9) and rate <= top * (1 + 1e-9)):
            raise ParameterError("control_rate", rate,
                                 f"must lie in [{1.0 / duration:.6g}, {top:.6g}] Hz for a "
                                 f"{duration:g} s run: at least one control period in it, "
                                 f"{why}")
        check_samples("path", self.path, self.desired.duration, rate)
        periods = max(1, math.ceil(duration / period - 1e-9))
        for plant in self.plants:
            dt = plant_dt(plant, self.contact, period)
            self.loop.substeps(dt)  # a period that is not a whole number of steps
            check_steps(blame, value, periods * period, dt)

    @property
    def name(self) -> str:
        """The path's short name (file names, tables)."""
        return path_label(self.path)

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return self.desired.duration if self.t_end is None else float(self.t_end)

    def make_controller(self) -> Controller:
        """A fresh controller of this spec."""
        return make_controller(self.controller, self.desired, params=self.params,
                               design_form=self.design_form, loop=self.loop, gains=self.gains)

    def metadata(self) -> dict[str, str]:
        """The run as str -> str (MCAP metadata)."""
        noise = self.loop.noise
        return {"name": self.name, "kind": "track", "path": self.path,
                "controller": ControllerKind.parse(self.controller).value,
                "design_form": self.design_form, "plants": ",".join(self.plants),
                "control_rate_Hz": f"{self.loop.control_rate:g}",
                "torque_limit_Nm": f"{self.loop.torque_limit:g}",
                "noise_std": " ".join(f"{s:g}" for s in noise.std),
                "noise_seed": str(noise.seed), "duration_s": f"{self.duration:g}",
                "description": self.description}

    @property
    def description(self) -> str:
        """One line for plot titles."""
        kind = ControllerKind.parse(self.controller).value
        return (f"{self.name}: {kind} designed on {self.design_form}, "
                f"{self.loop.control_rate:g} Hz, |tau| <= {self.loop.torque_limit:g} N m")


@dataclasses.dataclass(frozen=True, eq=False)
class PlantRun:
    """One plant's closed-loop run.

    Attributes:
      track: The plant's samples, one per control period (a ContactRun for the contact
        model), K + 1 of them.
      metrics: Tracking metrics against the desired path at the sample times.
      log: The controller's log (measured state, commands, torques, estimates).
    """

    track: Track
    metrics: TrackingMetrics
    log: ControllerLog


@dataclasses.dataclass(frozen=True, eq=False)
class TrackResult:
    """A tracking run on every plant of its spec.

    Attributes:
      spec: What was run.
      desired: The desired path on the sample times, as a :class:`Track` named
        :data:`DESIRED` (wheel speeds from Eq. 1, zero torque).
      runs: Plant name -> its run, in the spec's order.
    """

    spec: TrackSpec
    desired: Track
    runs: Mapping[str, PlantRun]

    def summary(self) -> dict[str, object]:
        """``summary.json``: the spec, ``"tracking"`` (plant -> metrics) and the
        ``"provenance"`` of the run (:func:`mecanum_mj.provenance.provenance`)."""
        return {"scenario": self.spec.metadata(),
                "tracking": {n: r.metrics.as_dict() for n, r in self.runs.items()},
                "provenance": provenance(self.spec.contact)}


def run_plant(controller: Controller, plant: AnyPlant, *, t_end: float,
              progress: Callable[[float], None] | None = None) -> PlantRun:
    """Close ``controller``'s loop around ``plant`` for ``t_end`` seconds
    (:func:`analytic.tracking.loop.run_loop`, from the path's pose and velocity at t = 0).

    Raises:
      ParameterError: a control rate above the plant's physics rate, or a period that is
        not a whole number of its steps.
      SimulationError: the plant failed (MuJoCo warning, NaN, divergence, tip-over).
    """
    run = run_loop(controller, plant, t_end=t_end, progress=progress)
    return PlantRun(track=plant_track(run.samples, plant.name), metrics=run.metrics,
                    log=run.log)


def desired_track(path: DesiredPath, t: np.ndarray, params: VehicleParams) -> Track:
    """The desired path at times ``t`` (T,) as a :class:`Track` named :data:`DESIRED`."""
    d = path.sample(t)
    phidot = inverse_kinematics(params, d.q[:, 2], d.qdot)
    phi = np.zeros_like(phidot)
    phi[1:] = np.cumsum(0.5 * (phidot[1:] + phidot[:-1]) * np.diff(d.t)[:, None], axis=0)
    return Track(name=DESIRED, t=d.t, q=d.q, qdot=d.qdot, phi=phi, phidot=phidot,
                 tau=np.zeros((t.size, NUM_WHEELS)))


def run_tracking(spec: TrackSpec, *,
                 progress: Callable[[str, float], None] | None = None) -> TrackResult:
    """Run ``spec``'s controller on each of its plants.

    Args:
      spec: The run.
      progress: Called with (plant name, simulated time [s]) about every
        :data:`analytic.tracking.loop.PROGRESS_INTERVAL` of each plant's run.
    """
    runs: dict[str, PlantRun] = {}
    for name in spec.plants:
        plant = make_plant(name, spec.params, contact=spec.contact,
                           control_period=spec.loop.period)
        report = None if progress is None else (lambda t, n=name: progress(n, t))
        runs[name] = run_plant(spec.make_controller(), plant, t_end=spec.duration,
                               progress=report)
    t = next(iter(runs.values())).track.t
    return TrackResult(spec=spec, desired=desired_track(spec.desired, t, spec.params),
                       runs=runs)


__all__ = ["DEFAULT_PARAMS", "DESIRED", "PlantRun", "TrackResult", "TrackSpec",
           "contact_for", "desired_track", "run_plant", "run_tracking"]
