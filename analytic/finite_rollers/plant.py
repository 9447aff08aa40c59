"""One finite-roller vehicle advanced step by step under held wheel torques: the plant of a
closed loop (:class:`analytic.tracking.plant.Plant`)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_more_steps
from analytic.core.errors import ParameterError
from analytic.core.forcing import Forcing
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.samples import Samples
from analytic.finite_rollers.contact import check_roller_phases
from analytic.finite_rollers.dynamics import Torques, kinematics
from analytic.finite_rollers.integrator import no_samples
from analytic.finite_rollers.model import MODEL_NAME, RollerSpinStart, finite_roller_model
from analytic.finite_rollers.run import DEFAULT_DT, MAX_DT, start_integrator
from analytic.reduced.integrate import batch_vectors


class FiniteRollerPlant:
    """One finite-roller vehicle advanced step by step under held wheel torques (a
    zero-order hold): the model of :func:`simulate_finite_rollers` for a closed loop, whose
    torques depend on the state.

    Its samples (:meth:`samples`) are squeezed :class:`~analytic.core.samples.Samples` with
    the wheel angles and speeds, as :func:`simulate_finite_rollers` gives.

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

    @property
    def name(self) -> str:
        """:data:`analytic.finite_rollers.MODEL_NAME`."""
        return MODEL_NAME

    def reset(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Put the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0, its
        wheel angles 0, and forget the samples."""
        q = batch_vectors("q0", q0, 3).reshape(1, 3).astype(float)
        qd = batch_vectors("qdot0", qdot0, 3).reshape(1, 3).astype(float)
        self._integ = start_integrator(self.model, q, qd, np.zeros((1, NUM_WHEELS)),
                                       self._phases, self._roller_spin, Forcing(None))
        self.t = 0.0
        self._steps = 0
        self._held = np.zeros(NUM_WHEELS)
        self._samples: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                  np.ndarray]] = []

    def advance(self, tau: npt.ArrayLike, steps: int) -> None:
        """Record a sample, then hold wheel torques ``tau`` (4,) [N m] for ``steps`` steps of
        ``dt``.

        Raises:
          ParameterError: bad torques, or more than :data:`analytic.core.bounds.MAX_STEPS`
            steps since :meth:`reset`.
        """
        held = np.asarray(tau, dtype=float)
        if held.shape != (NUM_WHEELS,) or not np.all(np.isfinite(held)):
            raise ParameterError("tau", held, f"must be {NUM_WHEELS} finite torques [N m]")
        check_more_steps("steps", self._steps, steps)
        steps = int(steps)
        self._held = held.copy()
        self._samples.append(self._sample())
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
        kin, _ = kinematics(self._integ.rollers.kernel(0), st.phi + self._integ.rollers.offset,
                            st.nu)
        return st.phi[0].copy(), kin.phidot[0].copy()

    def _sample(self) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                               np.ndarray]:
        """(t, state (6,), nu (3,), phi (4,), phidot (4,), held tau (4,)) now."""
        phi, phidot = self.wheels
        return (self.t, self.state, self._integ.state.nu[0].copy(), phi, phidot,
                self._held.copy())

    def samples(self) -> Samples:
        """The sample of every :meth:`advance` since :meth:`reset`, then the current state
        (the torques held last repeated there), as squeezed samples."""
        t, state, nu, phi, phidot, tau = (np.array([s[i] for s in [*self._samples,
                                                                   self._sample()]])
                                          for i in range(6))
        return Samples(t=t, q=state[:, :3], qdot=state[:, 3:], nu=nu, phi=phi,
                       phidot=phidot, tau=tau, params=(self.model.params,), dt=self.dt)
