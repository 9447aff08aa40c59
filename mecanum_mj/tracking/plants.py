"""The plants a tracking controller can drive, one interface for all: a reduced form
(:class:`analytic.reduced.plant.ReducedPlant`), the rigid finite-roller model
(:class:`analytic.finite_rollers.FiniteRollerPlant`) or the MuJoCo contact model stepped
here.

A plant starts at a pose and velocity, reports the state a controller measures
(x, y, theta, xdot, ydot, thetadot of G in {I}, theta continuous), holds wheel torques for a
number of physics steps of ``dt`` (a zero-order hold), and records a sample whenever the
runner asks, which becomes a :class:`~mecanum_mj.records.Track` at the end.

The contact plant reuses the contact model's settled start
(:func:`mecanum_mj.sim.initial_data`), its warning scope and per-interval checks
(:func:`mecanum_mj.sim.checks.check_data`) and the conversion of recorded MuJoCo states
(:func:`mecanum_mj.sim.contact_runs`).
"""

from __future__ import annotations

import abc
import math

import mujoco
import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_more_steps
from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.finite_rollers import DEFAULT_DT as FINITE_ROLLERS_DT
from analytic.finite_rollers import MODEL_NAME as FINITE_ROLLERS
from analytic.finite_rollers import FiniteRollerPlant
from analytic.reduced.forms import FORMS
from analytic.reduced.kinematics import inverse_kinematics
from analytic.reduced.plant import ReducedPlant
from mecanum_mj.model.geometry import wheel_geometry
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.records import Track, quat_yaw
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
DEFAULT_PLANTS = (CONTACT, *FORMS)
"""The plants a tracking run drives unless told: the contact model and every reduced form
(``finite_rollers`` on request: it costs about as much as the contact model's reference
preset per simulated second)."""


class Plant(abc.ABC):
    """A vehicle advanced under held wheel torques.

    Attributes:
      name: The plant's name (:data:`PLANT_NAMES`).
      dt: Physics step [s].
    """

    name: str
    dt: float
    _steps_taken: int = 0

    def _count_steps(self, steps: int) -> None:
        """Refuse, before they are taken, ``steps`` more physics steps that would pass
        :data:`analytic.core.bounds.MAX_STEPS` since :meth:`start` (every advance calls it)."""
        check_more_steps("steps", self._steps_taken, steps)
        self._steps_taken += steps

    @abc.abstractmethod
    def start(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Put the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0 and
        forget the recorded samples."""

    @property
    @abc.abstractmethod
    def t(self) -> float:
        """Simulated time [s]."""

    @property
    @abc.abstractmethod
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot) of G in {I}, shape (6,), theta continuous."""

    @abc.abstractmethod
    def advance(self, tau: np.ndarray, steps: int) -> None:
        """Hold torques ``tau`` (4,) [N m] for ``steps`` physics steps."""

    @abc.abstractmethod
    def record(self, tau: np.ndarray) -> None:
        """Record the current state, with the torques ``tau`` (4,) applied from it on."""

    @abc.abstractmethod
    def track(self) -> Track:
        """The recorded samples as a :class:`Track` named :attr:`name`."""


class _AnalyticPlant(Plant):
    """A :class:`Plant` over a pure-numpy plant of ``analytic`` (``reset``, ``t``,
    ``state``, ``advance``), its samples kept here."""

    _plant: ReducedPlant | FiniteRollerPlant
    _samples: list[tuple[np.ndarray, ...]]

    def start(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        self._plant.reset(q0, qdot0)
        self._samples = []
        self._steps_taken = 0

    @property
    def t(self) -> float:
        return self._plant.t

    @property
    def state(self) -> np.ndarray:
        return self._plant.state

    def advance(self, tau: np.ndarray, steps: int) -> None:
        self._count_steps(steps)
        self._plant.advance(tau, steps)


class ReducedFormPlant(_AnalyticPlant):
    """A reduced form (:class:`analytic.reduced.plant.ReducedPlant`) as a :class:`Plant`.

    Wheel angles are not part of the reduced state: the track's phidot = J(theta) qdot
    (Eq. 1) and phi its trapezoidal integral from 0.

    Args:
      params: The vehicle; form: one of :data:`analytic.reduced.forms.FORMS`; dt: step [s].
    """

    def __init__(self, params: VehicleParams, form: str, *, dt: float = REDUCED_DT) -> None:
        if form not in FORMS:
            raise ParameterError("plant", form, f"must be one of {', '.join(PLANT_NAMES)}")
        self.name = form
        self.params = params
        self.dt = float(dt)
        self._plant = ReducedPlant(params, form, dt=self.dt)
        self._samples = []

    def record(self, tau: np.ndarray) -> None:
        self._samples.append((np.array(self.t), self.state, np.array(tau, dtype=float)))

    def track(self) -> Track:
        t = np.array([s[0] for s in self._samples])
        state = np.array([s[1] for s in self._samples])
        tau = np.array([s[2] for s in self._samples])
        phidot = inverse_kinematics(self.params, state[:, 2], state[:, 3:])
        phi = np.zeros_like(phidot)
        phi[1:] = np.cumsum(0.5 * (phidot[1:] + phidot[:-1]) * np.diff(t)[:, None], axis=0)
        return Track(name=self.name, t=t, q=state[:, :3], qdot=state[:, 3:], phi=phi,
                     phidot=phidot, tau=tau)


class ContactPlant(Plant):
    """The MuJoCo contact model as a :class:`Plant`, stepped in this process.

    Each :meth:`advance` is one ``mj_step(model, data, steps)`` under the held torques,
    inside :func:`~mecanum_mj.sim.checks.mujoco_warnings`, then
    :func:`~mecanum_mj.sim.checks.check_data` (warnings, NaN, divergence, tipping).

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

    def start(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        self.data = initial_data(self.params, self.contact, q0, qdot0, model=self.model)
        self._yaw = float(np.asarray(q0, dtype=float)[2])
        self._states, self._tau = [], []
        self._steps_taken = 0

    def _data(self) -> mujoco.MjData:
        if self.data is None:
            raise ParameterError("plant", CONTACT, "call start() first")
        return self.data

    @property
    def t(self) -> float:
        return float(self._data().time)

    @property
    def state(self) -> np.ndarray:
        d = self._data()
        quat = np.array(d.qpos[3:7])
        yaw = float(quat_yaw(quat))
        # Continuous heading: the wrapped yaw moved by less than pi since the last look.
        self._yaw += math.remainder(yaw - self._yaw, 2.0 * math.pi)
        rate = float(world_yaw_rate(quat, np.array(d.qvel[3:6])))
        return np.array([d.qpos[0], d.qpos[1], self._yaw, d.qvel[0], d.qvel[1], rate])

    def advance(self, tau: np.ndarray, steps: int) -> None:
        d = self._data()
        self._count_steps(steps)
        t0 = d.time
        d.ctrl[self._idx.actuator] = tau
        with mujoco_warnings():
            mujoco.mj_step(self.model, d, steps)
        check_data(self.model, d, f"in the control period from t={t0:.6g} to {d.time:.6g} s")

    def record(self, tau: np.ndarray) -> None:
        state = np.zeros(self._nstate)
        mujoco.mj_getState(self.model, self._data(), state, STATE)
        self._states.append(state)
        self._tau.append(np.array(tau, dtype=float))

    def track(self) -> ContactRun:
        """The recorded samples as a :class:`~mecanum_mj.sim.ContactRun` (evenly spaced:
        the runner records once per control period)."""
        if len(self._states) < 2:
            raise ParameterError("samples", len(self._states), "a track needs >= 2 samples")
        states = np.array(self._states)[None]
        every = round((self._states[1][0] - self._states[0][0]) / self.dt)  # time first
        return contact_runs(self._idx, states, np.array(self._tau)[None], timestep=self.dt,
                            every=max(1, every))[0]


class FiniteRollersPlant(_AnalyticPlant):
    """The rigid finite-roller model as a :class:`Plant`, its roller rings in the contact
    model's phases (``wheel_geometry(params, contact).phases``) and its rollers off the floor
    starting with their hubs, as the contact model's do.

    Args:
      params: The vehicle; contact: the contact-model settings it shares the roller phases
      with; dt: step [s].
    """

    def __init__(self, params: VehicleParams, contact: ContactParams, *, dt: float) -> None:
        self.name = FINITE_ROLLERS
        self.params = params
        self.dt = float(dt)
        self._finite = FiniteRollerPlant(params, dt=self.dt,
                                         phases=wheel_geometry(params, contact).phases)
        self._plant = self._finite
        self._samples = []

    def record(self, tau: np.ndarray) -> None:
        phi, phidot = self._finite.wheels
        self._samples.append((np.array(self.t), self.state, np.array(tau, dtype=float), phi,
                              phidot))

    def track(self) -> Track:
        t, state, tau, phi, phidot = (np.array([s[i] for s in self._samples])
                                      for i in range(5))
        return Track(name=self.name, t=t, q=state[:, :3], qdot=state[:, 3:], phi=phi,
                     phidot=phidot, tau=tau)


def make_plant(name: str, params: VehicleParams, *, contact: ContactParams | None = None,
               control_period: float = 0.005) -> Plant:
    """The plant named ``name`` (:data:`PLANT_NAMES`).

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
        return FiniteRollersPlant(params, contact, dt=dt)
    return ReducedFormPlant(params, name, dt=dt)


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


__all__ = ["DEFAULT_PLANTS", "PLANT_NAMES", "REDUCED_DT", "ContactPlant",
           "FiniteRollersPlant", "Plant", "ReducedFormPlant",
           "make_plant", "max_plant_dt", "plant_dt", "reduced_dt"]
