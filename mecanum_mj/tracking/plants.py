"""The plants a tracking controller can drive, by name, all of the one protocol
:class:`analytic.tracking.plant.Plant`: a reduced form
(:class:`analytic.reduced.plant.ReducedPlant`), the rigid finite-roller model
(:class:`analytic.finite_rollers.FiniteRollerPlant`, its roller rings in the contact model's
phases) or the MuJoCo contact model stepped here (:class:`ContactPlant`).

A plant starts at a pose and velocity, reports the state a controller measures
(x, y, theta, xdot, ydot, thetadot of G in {I}, theta continuous), records a sample and
holds wheel torques for a number of physics steps of ``dt`` at each advance (a zero-order
hold); its samples become a :class:`~mecanum_mj.records.Track` (:func:`plant_track`).

The contact plant reuses the contact model's settled start
(:func:`mecanum_mj.sim.initial_data`), its warning scope and per-interval checks
(:func:`mecanum_mj.sim.checks.check_data`) and the conversion of recorded MuJoCo states
(:func:`mecanum_mj.sim.contact_runs`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_more_steps
from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.core.samples import Samples
from analytic.finite_rollers import DEFAULT_DT as FINITE_ROLLERS_DT
from analytic.finite_rollers import MODEL_NAME as FINITE_ROLLERS
from analytic.finite_rollers import FiniteRollerPlant
from analytic.reduced.forms import FORMS
from analytic.reduced.plant import ReducedPlant
from analytic.tracking.plant import Plant, PlantSamples
from mecanum_mj.model.geometry import wheel_geometry
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.records import Track, quat_yaw, track_of
from mecanum_mj.sim.checks import check_data, mujoco_warnings
from mecanum_mj.sim.index import STATE, model_index
from mecanum_mj.sim.record import CONTACT, ContactRun, contact_runs, world_yaw_rate
from mecanum_mj.sim.start import initial_data

REDUCED_DT = 1e-3
"""Largest integration step of a reduced-form plant [s] (the step of
:func:`analytic.tracking.loop.run_closed_loop`); it is shortened so that a control period is a
whole number of steps."""

PLANT_NAMES = (CONTACT, FINITE_ROLLERS, *FORMS)
"""Plants by name: the contact model, the rigid finite-roller model and every reduced
form."""
DEFAULT_PLANTS = PLANT_NAMES
"""The plants a tracking run drives unless told: all of them (the compiled finite-roller model
costs far less per simulated second than the contact model)."""


class ContactPlant:
    """The MuJoCo contact model as a :class:`~analytic.tracking.plant.Plant`, stepped in
    this process.

    Each :meth:`advance` records the MuJoCo state, then is one ``mj_step(model, data,
    steps)`` under the held torques, inside :func:`~mecanum_mj.sim.checks.mujoco_warnings`,
    then :func:`~mecanum_mj.sim.checks.check_data` (warnings, NaN, divergence, tipping).

    Args:
      params: The vehicle; contact: the contact-model settings (dt is their timestep).
    """

    def __init__(self, params: VehicleParams, contact: ContactParams) -> None:
        if not isinstance(contact, ContactParams):
            raise ParameterError("contact", type(contact).__name__, "must be a ContactParams")
        self.name = CONTACT
        self.params = params
        self.contact = contact
        self.dt = contact.solver.timestep
        self.model = compiled_model(params, contact)
        self._idx = model_index(self.model, params)
        self._nstate = mujoco.mj_stateSize(self.model, STATE)
        self.data: mujoco.MjData | None = None
        self._yaw = 0.0
        self._states: list[np.ndarray] = []
        self._tau: list[np.ndarray] = []
        self._steps_taken = 0

    def reset(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Settle the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0
        (:func:`~mecanum_mj.sim.start.initial_data`) and forget the samples."""
        self.data = initial_data(self.params, self.contact, q0, qdot0, model=self.model)
        self._yaw = float(np.asarray(q0, dtype=float)[2])
        self._states, self._tau = [], []
        self._steps_taken = 0

    def _data(self) -> mujoco.MjData:
        if self.data is None:
            raise ParameterError("plant", CONTACT, "call reset() first")
        return self.data

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return float(self._data().time)

    @property
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot) of G in {I}, shape (6,), theta continuous."""
        d = self._data()
        quat = np.array(d.qpos[3:7])
        yaw = float(quat_yaw(quat))
        # Continuous heading: the wrapped yaw moved by less than pi since the last look.
        self._yaw += math.remainder(yaw - self._yaw, 2.0 * math.pi)
        rate = float(world_yaw_rate(quat, np.array(d.qvel[3:6])))
        return np.array([d.qpos[0], d.qpos[1], self._yaw, d.qvel[0], d.qvel[1], rate])

    def advance(self, tau: npt.ArrayLike, steps: int) -> None:
        """Record a sample, then hold torques ``tau`` (4,) [N m] for ``steps`` physics steps.

        Raises:
          ParameterError: more than :data:`analytic.core.bounds.MAX_STEPS` steps since
            :meth:`reset`, refused before the first.
          SimulationError: a MuJoCo warning, NaN, divergence or tip-over in the period.
        """
        d = self._data()
        check_more_steps("steps", self._steps_taken, steps)
        self._steps_taken += steps
        held = np.array(tau, dtype=float)
        self._record(held)
        t0 = d.time
        d.ctrl[self._idx.actuator] = held
        with mujoco_warnings():
            mujoco.mj_step(self.model, d, steps)
        check_data(self.model, d, f"in the control period from t={t0:.6g} to {d.time:.6g} s")

    def _record(self, tau: np.ndarray) -> None:
        state = np.zeros(self._nstate)
        mujoco.mj_getState(self.model, self._data(), state, STATE)
        self._states.append(state)
        self._tau.append(tau)

    def samples(self) -> ContactRun:
        """The sample of every :meth:`advance` since :meth:`reset`, then the current state
        (the torques held last repeated there), as a :class:`~mecanum_mj.sim.ContactRun`
        (evenly spaced: the loop advances one control period at a time).

        Raises:
          ParameterError: no advance yet (a run needs >= 2 samples).
        """
        if not self._states:
            raise ParameterError("samples", 1, "a track needs >= 2 samples (advance first)")
        current = np.zeros(self._nstate)
        mujoco.mj_getState(self.model, self._data(), current, STATE)
        states = np.array([*self._states, current])[None]
        every = round((states[0, 1, 0] - states[0, 0, 0]) / self.dt)  # time first
        tau = np.array([*self._tau, self._tau[-1]])[None]
        return contact_runs(self._idx, states, tau, timestep=self.dt, every=max(1, every))[0]


AnyPlant = ReducedPlant | FiniteRollerPlant | ContactPlant
"""The plants :func:`make_plant` builds, each a :class:`~analytic.tracking.plant.Plant`."""


def plant_track(samples: PlantSamples, name: str) -> Track:
    """A plant's samples (:meth:`~analytic.tracking.plant.Plant.samples`) as a
    :class:`Track` named ``name``: a contact run is one already, an ``analytic`` plant's
    :class:`~analytic.core.samples.Samples` become one (:func:`~mecanum_mj.records.track_of`).

    Raises:
      ParameterError: samples of another type.
    """
    if isinstance(samples, Track):
        return samples
    if isinstance(samples, Samples):
        return track_of(samples, 0, name)
    raise ParameterError("samples", type(samples).__name__, "must be a Track or Samples")


def make_plant(name: str, params: VehicleParams, *, contact: ContactParams | None = None,
               control_period: float = 0.005) -> AnyPlant:
    """The plant named ``name`` (:data:`PLANT_NAMES`): the contact model, the rigid
    finite-roller model with the contact model's roller phases
    (``wheel_geometry(params, contact).phases``) and its rollers off the floor starting
    with their hubs, as the contact model's do, or a reduced form.

    Args:
      name: ``"contact"``, ``"finite_rollers"`` or a reduced form.
      params: The vehicle.
      contact: Contact-model settings (default: the ``reference`` preset).
      control_period: The controller's period [s]: it sets a reduced plant's step
        (:func:`reduced_dt`).
    """
    contact = contact if contact is not None else ContactParams.preset("reference")
    if name == CONTACT:
        return ContactPlant(params, contact)
    dt = plant_dt(name, contact, control_period)
    if name == FINITE_ROLLERS:
        return FiniteRollerPlant(params, dt=dt, phases=wheel_geometry(params, contact).phases)
    return ReducedPlant(params, name, dt=dt)


def plant_dt(name: str, contact: ContactParams, control_period: float) -> float:
    """The physics step [s] of the plant named ``name`` under a control period T [s]: the
    contact model's timestep; for ``finite_rollers`` T / ceil(T / h) with h its default
    step (:data:`analytic.finite_rollers.DEFAULT_DT`), T itself when shorter; for a reduced
    form :func:`reduced_dt`.

    Raises:
      ParameterError: an unknown plant name.
    """
    if name == CONTACT:
        return contact.solver.timestep
    if name == FINITE_ROLLERS:
        return control_period / math.ceil(control_period / FINITE_ROLLERS_DT - 1e-9)
    if name not in FORMS:
        raise ParameterError("plant", name, f"must be one of {', '.join(PLANT_NAMES)}")
    return reduced_dt(control_period)


def max_plant_dt(name: str, contact: ContactParams) -> float:
    """The largest physics step [s] the plant named ``name`` takes under any control
    period (:func:`plant_dt`): what a run's length costs it at the least."""
    if name == CONTACT:
        return contact.solver.timestep
    return FINITE_ROLLERS_DT if name == FINITE_ROLLERS else REDUCED_DT


def reduced_dt(control_period: float) -> float:
    """A reduced plant's step for a control period T [s]: T / ceil(T / h) with h =
    :data:`REDUCED_DT`, the largest step <= h that divides T; h itself when T < h (a control
    rate above the reduced plants' physics rate 1 / h = 1 kHz, which the runner rejects)."""
    if control_period < REDUCED_DT:
        return REDUCED_DT
    return control_period / math.ceil(control_period / REDUCED_DT - 1e-9)


__all__ = ["DEFAULT_PLANTS", "PLANT_NAMES", "REDUCED_DT", "AnyPlant", "ContactPlant", "Plant",
           "make_plant", "max_plant_dt", "plant_dt", "plant_track", "reduced_dt"]
