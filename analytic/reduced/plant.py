"""A reduced-form vehicle stepped one control period at a time: the plant of a closed loop.

:func:`analytic.simulate` integrates a whole run for known torques. A controller in the loop
chooses the torques from the state it samples, so :class:`ReducedPlant` takes the same step
(:class:`analytic.reduced.stepper.ReducedStepper`: RK4, then the implicit Coulomb update)
with the torques held constant over the steps it is asked for (a zero-order hold). It
implements :class:`analytic.tracking.plant.Plant`. A memory form (``roller_memory``) steps
with its spin store (:class:`analytic.reduced.memory_stepper.MemoryStepper`).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_more_steps
from analytic.core.errors import ParameterError, check_positive
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm
from analytic.reduced.memory_stepper import MemoryStepper
from analytic.reduced.stepper import RECORD_ROWS, ReducedStepper, State, records_trajectory
from analytic.reduced.trajectory import Trajectory


class _Stepping(Protocol):
    """What the plant needs of a step (:class:`ReducedStepper`, :class:`MemoryStepper`)."""

    def start(self, q0: np.ndarray, qdot0: np.ndarray) -> Any: ...

    def held_forces(self, tau: np.ndarray) -> Any: ...

    def step(self, state: Any, f_start: Any, f_mid: Any, f_end: Any, time: float) -> Any: ...

    def record(self, rec: np.ndarray, k: int, state: Any, tau: np.ndarray) -> None: ...


class ReducedPlant:
    """One vehicle of a reduced form, advanced under held wheel torques.

    Held torques tau over n steps give the numbers of ``simulate(params, form, tau,
    t_end=n dt, dt=dt, q0=q0, qdot0=qdot0)`` bit for bit; its samples
    (:meth:`samples`) are a :class:`Trajectory` as ``simulate`` returns, wheel angles from 0.

    Args:
      params: The plant's vehicle (friction from its ``f``).
      form: Its reduced form.
      dt: Integration step h [s].
      q0: Initial pose (3,); qdot0: initial inertial velocity (3,).
    """

    def __init__(self, params: VehicleParams, form: str | ModelForm = "corrected", *,
                 dt: float = 1e-3, q0: npt.ArrayLike = (0.0, 0.0, 0.0),
                 qdot0: npt.ArrayLike = (0.0, 0.0, 0.0)) -> None:
        check_positive("dt", dt, "s")
        self.model: BodyModel = body_model(params, form)
        self.dt = float(dt)
        self._stepper: _Stepping = (
            MemoryStepper([self.model], self.dt) if self.model.memory is not None
            else ReducedStepper([self.model], self.dt))
        self.reset(q0, qdot0)

    @property
    def name(self) -> str:
        """The form's name."""
        return self.model.form.name

    def reset(self, q0: npt.ArrayLike = (0.0, 0.0, 0.0),
              qdot0: npt.ArrayLike = (0.0, 0.0, 0.0)) -> None:
        """Put the vehicle at pose q0 with inertial velocity qdot0, at t = 0, and forget the
        samples."""
        q = np.asarray(q0, dtype=float)
        qd = np.asarray(qdot0, dtype=float)
        for name, arr in (("q0", q), ("qdot0", qd)):
            if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                raise ParameterError(name, arr.tolist(), "must be 3 finite numbers")
        self._q0 = q.copy()
        self._state: State | np.ndarray = self._stepper.start(q[None], qd[None])
        self.steps = 0
        self._times: list[float] = []
        self._records: list[tuple[State | np.ndarray, np.ndarray]] = []
        self._held = np.zeros(NUM_WHEELS)

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self.steps * self.dt

    def _rows(self, start: int, stop: int) -> np.ndarray:
        """Rows start..stop of the state as floats, shape (stop - start,) (a memory form's
        state is an array (size, 1), the other forms' a tuple of floats)."""
        if isinstance(self._state, np.ndarray):
            return np.array(self._state[start:stop, 0], dtype=float)
        return np.array([float(x) for x in self._state[start:stop]])

    @property
    def q(self) -> np.ndarray:
        """Pose (x, y, theta), shape (3,)."""
        return self._rows(5, 8)

    @property
    def nu(self) -> np.ndarray:
        """Robot-frame velocity (u, v, w), shape (3,)."""
        return self._rows(0, 3)

    @property
    def qdot(self) -> np.ndarray:
        """Inertial velocity (xdot, ydot, thetadot), shape (3,)."""
        u, v, w, zx, zy = self._rows(0, 5)
        return np.array([zx * u - zy * v, zy * u + zx * v, w])

    @property
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot), shape (6,): what a controller measures."""
        return np.concatenate([self.q, self.qdot])

    def advance(self, tau: npt.ArrayLike, steps: int = 1) -> None:
        """Record a sample, then hold torques ``tau`` (4,) [N m] for ``steps`` integration
        steps.

        Raises:
          ParameterError: bad torques, or more than :data:`analytic.core.bounds.MAX_STEPS`
            steps since the last :meth:`reset`.
          SimulationError: the state became non-finite or diverged.
        """
        t = np.asarray(tau, dtype=float)
        if t.shape != (NUM_WHEELS,) or not np.all(np.isfinite(t)):
            raise ParameterError("tau", t.tolist(), "must be 4 finite wheel torques [N m]")
        check_more_steps("steps", self.steps, steps)
        self._times.append(self.t)
        self._records.append((self._state, t.copy()))
        self._held = t.copy()
        force = self._stepper.held_forces(t[None])
        state = self._state
        with np.errstate(over="ignore", invalid="ignore"):  # non-finite states are checked
            for _ in range(steps):
                state = self._stepper.step(state, force, force, force, (self.steps + 1) * self.dt)
                self.steps += 1
                self._state = state

    def samples(self) -> Trajectory:
        """The sample of every :meth:`advance` since :meth:`reset`, then the current state
        (the torques held last repeated there), as a squeezed :class:`Trajectory` (wheel
        angles from 0)."""
        records = [*self._records, (self._state, self._held)]
        rec = np.empty((RECORD_ROWS, len(records), 1))
        for k, (state, tau) in enumerate(records):
            self._stepper.record(rec, k, state, tau[:, None])
        return records_trajectory([self.model], self.dt, rec, self._q0[None],
                                  np.zeros((1, NUM_WHEELS)), np.array([*self._times, self.t]),
                                  squeeze=True)
