"""The result of :func:`analytic.simulate`: sampled trajectories of a batch of vehicles."""

from __future__ import annotations

import dataclasses

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import ModelForm

_WIDTHS = {"q": 3, "qdot": 3, "nu": 3, "phi": NUM_WHEELS, "phidot": NUM_WHEELS,
           "tau": NUM_WHEELS}


@dataclasses.dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled reduced-model runs, batch first (or without the batch axis when squeezed).

    Attributes:
      t: Sample times, shape (T,) [s].
      q: Pose (x, y, theta) of G in {I}, shape (B, T, 3) [m, m, rad]; theta continuous.
      qdot: Inertial velocity (xdot, ydot, thetadot), shape (B, T, 3) [m/s, rad/s].
      nu: Robot-frame velocity (u, v, w) = R(theta) qdot, shape (B, T, 3).
      phi: Wheel angles, shape (B, T, 4) [rad], positive clockwise looking outward.
      phidot: Wheel speeds J nu, shape (B, T, 4) [rad/s].
      tau: Applied wheel torques at the sample times, shape (B, T, 4) [N m].
      forms: The model form of each vehicle, length B.
      params: The parameters of each vehicle, length B.
      dt: Integration time step [s].

    A squeezed trajectory (one vehicle, ``simulate(..., squeeze=True)``) has the shapes
    (T, 3) and (T, 4); ``forms`` and ``params`` keep length 1.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    nu: np.ndarray
    phi: np.ndarray
    phidot: np.ndarray
    tau: np.ndarray
    forms: tuple[ModelForm, ...]
    params: tuple[VehicleParams, ...]
    dt: float

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ParameterError("t", t.shape, "must be a 1-D array of at least one time")
        batch = len(self.forms)
        if len(self.params) != batch or batch < 1:
            raise ParameterError("params", len(self.params),
                                 f"needs one VehicleParams per vehicle ({batch})")
        for name, width in _WIDTHS.items():
            arr = np.asarray(getattr(self, name), dtype=float)
            want = (t.size, width) if arr.ndim == 2 else (batch, t.size, width)
            if arr.shape != want or (arr.ndim == 2 and batch != 1):
                raise ParameterError(name, arr.shape, f"must have shape {want}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        t.setflags(write=False)
        object.__setattr__(self, "t", t)

    @property
    def batch(self) -> int:
        """Number of vehicles B."""
        return len(self.forms)

    @property
    def squeezed(self) -> bool:
        """True when the arrays have no batch axis."""
        return self.q.ndim == 2

    def vehicle(self, index: int) -> Trajectory:
        """One vehicle's run, squeezed: arrays (T, 3) and (T, 4)."""
        if self.squeezed:
            if index not in (0, -1):
                raise ParameterError("index", index, "must be 0 for a squeezed trajectory")
            return self
        if not -self.batch <= index < self.batch:
            raise ParameterError("index", index, f"must lie in [0, {self.batch})")
        return Trajectory(
            t=self.t, q=self.q[index], qdot=self.qdot[index], nu=self.nu[index],
            phi=self.phi[index], phidot=self.phidot[index], tau=self.tau[index],
            forms=(self.forms[index],), params=(self.params[index],), dt=self.dt)
