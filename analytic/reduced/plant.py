"""A reduced-form vehicle stepped one control period at a time: the plant of a closed loop.

:func:`analytic.simulate` integrates a whole run for known torques. A controller in the loop
chooses the torques from the state it samples, so :class:`ReducedPlant` steps the same
integrator (the RK4 step of :mod:`analytic.reduced.rk4` on the state (u, v, w, z_x, z_y, x, y,
theta, s_u, s_v), then the implicit Coulomb update of :mod:`analytic.core.friction`) with the
torques held constant over the steps it is asked for (a zero-order hold).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_more_steps
from analytic.core.coefficients import nonzero_terms
from analytic.core.errors import ParameterError, SimulationError, check_positive
from analytic.core.friction import FrictionSystem, friction_update
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm
from analytic.reduced.integrate import _quadratic_coefficients
from analytic.reduced.rk4 import make_stepper


class ReducedPlant:
    """One vehicle of a reduced form, advanced under held wheel torques.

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
        Q = _quadratic_coefficients(self.model)[None]
        self._step = make_stepper(self.dt, nonzero_terms(Q))
        m = self.model
        self._friction = None
        if np.any(m.friction > 0):
            self._friction = FrictionSystem(J=m.J[None], M=m.M[None], G=m.G[None], A=m.A[None],
                                            P=m.P[None], null=m.null[None],
                                            limit=m.friction[None])
        self.reset(q0, qdot0)

    def reset(self, q0: npt.ArrayLike = (0.0, 0.0, 0.0),
              qdot0: npt.ArrayLike = (0.0, 0.0, 0.0)) -> None:
        """Put the vehicle at pose q0 with inertial velocity qdot0, at t = 0."""
        q = np.asarray(q0, dtype=float)
        qd = np.asarray(qdot0, dtype=float)
        for name, arr in (("q0", q), ("qdot0", qd)):
            if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                raise ParameterError(name, arr.tolist(), "must be 3 finite numbers")
        c, s = math.cos(q[2]), math.sin(q[2])
        self._state: tuple[float, ...] = (
            c * qd[0] + s * qd[1], -s * qd[0] + c * qd[1], float(qd[2]), c, s,
            float(q[0]), float(q[1]), float(q[2]), 0.0, 0.0)
        self.steps = 0

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self.steps * self.dt

    @property
    def q(self) -> np.ndarray:
        """Pose (x, y, theta), shape (3,)."""
        return np.array(self._state[5:8])

    @property
    def nu(self) -> np.ndarray:
        """Robot-frame velocity (u, v, w), shape (3,)."""
        return np.array(self._state[0:3])

    @property
    def qdot(self) -> np.ndarray:
        """Inertial velocity (xdot, ydot, thetadot), shape (3,)."""
        u, v, w, zx, zy = self._state[0:5]
        return np.array([zx * u - zy * v, zy * u + zx * v, w])

    @property
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot), shape (6,): what a controller measures."""
        return np.concatenate([self.q, self.qdot])

    def advance(self, tau: npt.ArrayLike, steps: int = 1) -> None:
        """Hold torques ``tau`` (4,) [N m] for ``steps`` integration steps.

        Raises:
          ParameterError: bad torques, or more than :data:`analytic.core.bounds.MAX_STEPS`
            steps since the last :meth:`reset`.
        """
        t = np.asarray(tau, dtype=float)
        if t.shape != (NUM_WHEELS,) or not np.all(np.isfinite(t)):
            raise ParameterError("tau", t.tolist(), "must be 4 finite wheel torques [N m]")
        check_more_steps("steps", self.steps, steps)
        force = (self.model.G @ t).tolist()
        state = self._state
        for _ in range(steps):
            new = self._step(state, force, force, force)
            self.steps += 1
            if self._friction is not None:
                before = state
                nu, _ = friction_update(self._friction, np.array([new[0:3]]), self.dt,
                                        time=self.t)
                at_rest = all(v == 0.0 for v in before[0:3]) and not np.any(nu)
                new = (*(float(v) for v in nu[0]), *(before[3:] if at_rest else new[3:]))
            if not all(math.isfinite(v) and abs(v) < 1e6 for v in new[0:3]):
                raise SimulationError(f"reduced plant ({self.model.form.name}) diverged at "
                                      f"t = {self.t:.6g} s: nu = {list(new[0:3])}")
            state = new
        self._state = state
