"""One finite-roller vehicle advanced step by step under held wheel torques: the plant of a
closed loop."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_steps
from analytic.core.errors import ParameterError, is_integer
from analytic.core.forcing import Forcing
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.finite_rollers.contact import check_roller_phases
from analytic.finite_rollers.dynamics import Torques, kinematics
from analytic.finite_rollers.integrator import no_samples
from analytic.finite_rollers.model import RollerSpinStart, finite_roller_model
from analytic.finite_rollers.run import DEFAULT_DT, MAX_DT, start_integrator
from analytic.reduced.integrate import batch_vectors


class FiniteRollerPlant:
    """One finite-roller vehicle advanced step by step under held wheel torques (a
    zero-order hold): the model of :func:`simulate_finite_rollers` for a closed loop, whose
    torques depend on the state.

    Args:
      params: The vehicle.
      dt: Step [s], in (0, :data:`MAX_DT`]; hand-overs cut steps exactly, as in
        :func:`simulate_finite_rollers`.
      phases: Roller-ring phases per wheel (4,) [rad] (default in phase).
      roller_spin: Initial spin of the rollers off the floor.
    """

    def __init__(self, params: VehicleParams, *, dt: float = DEFAULT_DT,
                 phases: npt.ArrayLike | None = None,
                 roller_spin: RollerSpinStart = RollerSpinStart.HUB) -> None:
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= MAX_DT):
            raise ParameterError("dt", dt, f"must lie in (0, {MAX_DT:g}] s")
        if not isinstance(roller_spin, RollerSpinStart):
            raise ParameterError("roller_spin", roller_spin,
                                 f"must be one of {', '.join(str(m) for m in RollerSpinStart)}")
        self.model = finite_roller_model(params)
        self.dt = float(dt)
        self._phases = check_roller_phases(
            params, np.zeros(NUM_WHEELS) if phases is None else phases).reshape(1, NUM_WHEELS)
        self._roller_spin = roller_spin
        self.reset(np.zeros(3), np.zeros(3))

    def reset(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Put the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0, its
        wheel angles 0."""
        q = batch_vectors("q0", q0, 3).reshape(1, 3).astype(float)
        qd = batch_vectors("qdot0", qdot0, 3).reshape(1, 3).astype(float)
        self._integ = start_integrator(self.model, q, qd, np.zeros((1, NUM_WHEELS)), self._phases,
                             self._roller_spin, Forcing(None))
        self._steps = 0
        self.t = 0.0

    def advance(self, tau: npt.ArrayLike, steps: int) -> None:
        """Hold wheel torques ``tau`` (4,) [N m] for ``steps`` steps of ``dt``."""
        if not is_integer(steps) or steps < 0:
            raise ParameterError("steps", steps, "must be an integer >= 0")
        check_steps("steps", steps, steps * self.dt, self.dt)
        held = np.asarray(tau, dtype=float)
        if held.shape != (NUM_WHEELS,) or not np.all(np.isfinite(held)):
            raise ParameterError("tau", held, f"must be {NUM_WHEELS} finite torques [N m]")
        steps = int(steps)
        integ = self._integ
        integ.torques = Torques(Forcing(held), 1)  # held over the steps: a constant profile
        grid = np.ascontiguousarray(np.broadcast_to(held, (2 * steps + 1, 1, NUM_WHEELS)))
        integ.advance(self._steps, self._steps + steps, self.dt, grid, 0, no_samples())
        self._steps += steps
        for _ in range(steps):
            self.t += self.dt

    @property
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot) of G in {I}, shape (6,)."""
        st = self._integ.state
        th = float(st.pose[0, 2])
        c, s = math.cos(th), math.sin(th)
        u, v, w = (float(x) for x in st.nu[0])
        return np.array([*st.pose[0], c * u - s * v, s * u + c * v, w])

    @property
    def wheels(self) -> tuple[np.ndarray, np.ndarray]:
        """Wheel angles and speeds (4,) each [rad, rad/s]."""
        st = self._integ.state
        kin, _ = kinematics(self._integ.rollers.kernel, st.phi + self._integ.rollers.offset,
                            st.nu)
        return st.phi[0].copy(), kin.phidot[0].copy()
