"""Wheel-torque input profiles: piecewise-linear in time, like the seed's Signal Builder."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError, float_array
from analytic.core.params import NUM_WHEELS


@dataclasses.dataclass(frozen=True, eq=False)
class TorqueProfile:
    """Wheel torques sampled at increasing times, linear between samples, held at the ends.

    Attributes:
      t: Sample times, shape (K,), strictly increasing [s].
      tau: Wheel torques at the samples, shape (K, 4) for one profile or (batch, K, 4)
        for one profile per vehicle [N m]; positive is clockwise looking outward from
        the vehicle (docs/errata.md, conventions), wheels in the seed's order 1..4.
    """

    t: np.ndarray
    tau: np.ndarray

    def __post_init__(self) -> None:
        t = float_array("t", self.t, "sample times [s]")
        tau = float_array("tau", self.tau, "torques [N m]")
        if t.ndim != 1 or t.size < 1:
            raise ParameterError("t", t.shape, "must be a 1-D array of at least one sample time")
        if not np.all(np.isfinite(t)):
            bad = int(np.flatnonzero(~np.isfinite(t))[0])
            raise ParameterError(f"t[{bad}]", float(t[bad]), "sample times must be finite")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise ParameterError(
                f"t[{bad}]", float(t[bad]), f"sample times must increase strictly (t[{bad - 1}] "
                f"= {t[bad - 1]:g} s)"
            )
        if tau.ndim not in (2, 3) or tau.shape[-2:] != (t.size, NUM_WHEELS):
            raise ParameterError(
                "tau", tau.shape, f"must have shape ({t.size}, {NUM_WHEELS}) or "
                f"(batch, {t.size}, {NUM_WHEELS}) to match t"
            )
        if not np.all(np.isfinite(tau)):
            idx = tuple(int(i) for i in np.argwhere(~np.isfinite(tau))[0])
            raise ParameterError(f"tau{list(idx)}", float(tau[idx]), "torques must be finite N m")
        t.setflags(write=False)
        tau.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "tau", tau)

    @classmethod
    def constant(cls, tau: npt.ArrayLike) -> TorqueProfile:
        """A profile holding ``tau`` (shape (4,) or (batch, 4)) for all time."""
        tau = np.asarray(tau, dtype=float)
        return cls(t=np.zeros(1), tau=tau[..., None, :])

    @property
    def batch(self) -> int | None:
        """Number of per-vehicle profiles, or None for one shared profile."""
        return None if self.tau.ndim == 2 else int(self.tau.shape[0])

    def __call__(self, time: float) -> np.ndarray:
        """Torques at ``time`` [s]: shape (4,) or (batch, 4) [N m]."""
        t = self.t
        if time <= t[0]:
            return np.array(self.tau[..., 0, :])
        if time >= t[-1]:
            return np.array(self.tau[..., -1, :])
        k = int(np.searchsorted(t, time, side="right")) - 1
        w = (time - t[k]) / (t[k + 1] - t[k])
        return (1.0 - w) * self.tau[..., k, :] + w * self.tau[..., k + 1, :]

    def sample(self, times: npt.ArrayLike) -> np.ndarray:
        """Torques at many times: shape (T, 4) or (batch, T, 4) [N m]."""
        times = np.asarray(times, dtype=float)
        tau = self.tau if self.tau.ndim == 3 else self.tau[None]
        out = np.stack(
            [np.interp(times, self.t, tau[b, :, w]) for b in range(tau.shape[0])
             for w in range(NUM_WHEELS)],
            axis=-1,
        ).reshape(times.size, tau.shape[0], NUM_WHEELS).transpose(1, 0, 2)
        return out if self.tau.ndim == 3 else out[0]


@dataclasses.dataclass(frozen=True, eq=False)
class VectorizedTorque:
    """Wheel torques from a callable that takes an array of times.

    :func:`analytic.simulate` calls ``fn`` once per block of steps with every time it needs,
    instead of once per time (what a plain callable costs, which dominates a run with a cheap
    right-hand side), like a vectorised right-hand side in scipy.

    Attributes:
      fn: Times (T,) [s] -> torques (T, 4), or (T, batch, 4) for one set per vehicle [N m].
    """

    fn: Callable[[np.ndarray], npt.ArrayLike]

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise ParameterError("fn", self.fn, "must be a callable times (T,) -> (T, 4)")

    def __call__(self, time: float) -> np.ndarray:
        """Torques at one time: shape (4,) or (batch, 4) [N m]."""
        return np.asarray(self.fn(np.array([float(time)])), dtype=float)[0]
