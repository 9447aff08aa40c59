"""A sampled run of a batch of vehicles, whichever model produced it: poses, velocities,
wheel angles and speeds, torques on one time grid."""

from __future__ import annotations

import dataclasses
from typing import Any, Self

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams

_WIDTHS = {"q": 3, "qdot": 3, "nu": 3, "phi": NUM_WHEELS, "phidot": NUM_WHEELS,
           "tau": NUM_WHEELS}


@dataclasses.dataclass(frozen=True, eq=False)
class Samples:
    """Sampled runs, batch first (or without the batch axis when squeezed).

    Attributes:
      t: Sample times, shape (T,) [s].
      q: Pose (x, y, theta) of G in {I}, shape (B, T, 3) [m, m, rad]; theta continuous.
      qdot: Inertial velocity (xdot, ydot, thetadot), shape (B, T, 3) [m/s, rad/s].
      nu: Robot-frame velocity (u, v, w) = R(theta) qdot, shape (B, T, 3).
      phi: Wheel angles, shape (B, T, 4) [rad], positive clockwise looking outward.
      phidot: Wheel speeds, shape (B, T, 4) [rad/s].
      tau: Applied wheel torques at the sample times, shape (B, T, 4) [N m].
      params: The parameters of each vehicle, length B.
      dt: Integration time step [s].

    A squeezed run (one vehicle, ``squeeze=True``) has the shapes (T, 3) and (T, 4);
    ``params`` keeps length 1.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    nu: np.ndarray
    phi: np.ndarray
    phidot: np.ndarray
    tau: np.ndarray
    params: tuple[VehicleParams, ...]
    dt: float

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ParameterError("t", t.shape, "must be a 1-D array of at least one time")
        batch = len(self.params)
        if batch < 1:
            raise ParameterError("params", batch, "needs one VehicleParams per vehicle")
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
        return len(self.params)

    @property
    def squeezed(self) -> bool:
        """True when the arrays have no batch axis."""
        return self.q.ndim == 2

    def vehicle(self, index: int) -> Self:
        """One vehicle's run, squeezed: arrays (T, 3) and (T, 4); per-vehicle tuples of
        length 1."""
        if self.squeezed:
            if index not in (0, -1):
                raise ParameterError("index", index, "must be 0 for a squeezed run")
            return self
        if not -self.batch <= index < self.batch:
            raise ParameterError("index", index, f"must lie in [0, {self.batch})")
        fields: dict[str, Any] = {}
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name in _WIDTHS:
                value = value[index]
            elif isinstance(value, tuple):
                value = (value[index],)
            fields[field.name] = value
        return type(self)(**fields)
