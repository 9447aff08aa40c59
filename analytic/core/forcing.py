"""Wheel-torque inputs of the integrators (:func:`analytic.simulate`, the finite-roller
model), tabulated at the integrator's times.

Any accepted torque input (a :class:`TorqueProfile`, shared or one per vehicle, a callable
t -> (4,) or (B, 4), a constant array, or None) becomes a :class:`Forcing` that returns the
torques at many times at once, so the integrator evaluates them per block of steps instead
of per stage, together with the accelerations a_F = G tau they cause (G = M^-1 J^T, one
per vehicle). For a profile a_F is linear between the same knots, so it is computed at the
knots once and interpolated like the torques. Interpolation is y_k + w (y_(k+1) - y_k),
held at the ends, elementwise in the vehicle index: a vehicle's inputs do not depend on the
batch it is in. A plain callable is called once per time; a :class:`VectorizedTorque` once
per block of times.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.core.coefficients import column
from analytic.core.errors import ParameterError, float_array
from analytic.core.params import NUM_WHEELS
from analytic.core.profiles import TorqueProfile, VectorizedTorque

TorqueInput = TorqueProfile | VectorizedTorque | Callable[[float], Any] | npt.ArrayLike | None
"""A :class:`TorqueProfile`, a :class:`VectorizedTorque`, a callable t [s] -> (4,) or (B, 4)
[N m], a constant array (4,) or (B, 4), or None (no torque)."""


class Forcing:
    """Torques of one :data:`TorqueInput` at arrays of times.

    Attributes:
      batch: Number of per-vehicle torque sets, or None when all vehicles share one.
    """

    def __init__(self, torque: TorqueInput) -> None:
        self.batch: int | None = None
        self._fn: Callable[[float], Any] | None = None
        self._vfn: Callable[[np.ndarray], Any] | None = None
        self._profile: TorqueProfile | None = None
        self._knot_forces: np.ndarray | None = None
        self._knot_G: np.ndarray | None = None
        if torque is None:
            torque = TorqueProfile.constant(np.zeros(NUM_WHEELS))
        elif not isinstance(torque, TorqueProfile) and not callable(torque):
            arr = float_array("torque", torque, "torques [N m]")
            if arr.ndim not in (1, 2) or arr.shape[-1] != NUM_WHEELS:
                raise ParameterError("torque", arr.shape,
                                     f"a constant torque must have shape ({NUM_WHEELS},) or "
                                     f"(batch, {NUM_WHEELS}) [N m]")
            torque = TorqueProfile.constant(arr)
        if isinstance(torque, TorqueProfile):
            self._profile = torque
            self.batch = torque.batch
            # (K, 4, B): the vehicle index last, so each wheel's torques are contiguous.
            self._table = np.ascontiguousarray(np.moveaxis(
                torque.tau if torque.batch is not None else torque.tau[None], 0, -1))
        elif isinstance(torque, VectorizedTorque):
            self._vfn = torque.fn
            probe = self._call_many(np.zeros(1))
            self.batch = None if probe.ndim == 2 else int(probe.shape[1])
        else:
            self._fn = torque
            probe = self._call(0.0)
            self.batch = None if probe.ndim == 1 else int(probe.shape[0])

    def _call(self, t: float) -> np.ndarray:
        assert self._fn is not None
        arr = float_array(f"torque(t={t:g})", self._fn(t), "torques [N m]")
        if arr.ndim not in (1, 2) or arr.shape[-1] != NUM_WHEELS or (
                self.batch is not None and arr.shape != (self.batch, NUM_WHEELS)):
            want = (f"({NUM_WHEELS},) or (batch, {NUM_WHEELS})" if self.batch is None
                    else f"({self.batch}, {NUM_WHEELS})")
            raise ParameterError(f"torque(t={t:g})", arr.shape, f"must have shape {want}")
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"torque(t={t:g})", arr.tolist() if arr.size <= 8 else
                                 "non-finite entries", "torques must be finite [N m]")
        return arr

    def _call_many(self, times: np.ndarray) -> np.ndarray:
        assert self._vfn is not None
        arr = np.asarray(self._vfn(times), dtype=float)
        n = times.size
        ok = arr.ndim in (2, 3) and arr.shape[0] == n and arr.shape[-1] == NUM_WHEELS
        if ok and self.batch is not None:
            ok = arr.shape == (n, self.batch, NUM_WHEELS)
        if not ok:
            want = (f"({n}, {NUM_WHEELS}) or ({n}, batch, {NUM_WHEELS})" if self.batch is None
                    else f"({n}, {self.batch}, {NUM_WHEELS})")
            raise ParameterError(f"torque.fn(times of shape ({n},))", arr.shape,
                                 f"must have shape {want}")
        if not np.all(np.isfinite(arr)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(arr.reshape(n, -1)), axis=1))[0])
            raise ParameterError(f"torque(t={times[bad]:g})", "non-finite entries",
                                 "torques must be finite [N m]")
        return arr

    def torques(self, times: np.ndarray) -> np.ndarray:
        """Torques at increasing ``times`` (T,): shape (T, 4, Bt), Bt = batch or 1 [N m].

        A callable is called once per time, in order.
        """
        if self._profile is None:
            arr = (self._call_many(times) if self._vfn is not None
                   else np.stack([self._call(float(t)) for t in times]))  # (T, 4) or (T, B, 4)
            return arr[:, :, None] if arr.ndim == 2 else np.ascontiguousarray(
                arr.transpose(0, 2, 1))
        return self._interpolate(self._table, times)

    def tabulate(self, times: np.ndarray, G: np.ndarray,
                 record: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations a_F at ``times`` and torques at ``times[record]``.

        Args:
          times: Increasing times (T,) [s].
          G: Per-vehicle M^-1 J^T, (B, 3, 4).
          record: Indices into ``times`` where the torques are wanted.

        Returns:
          (a_F (T, 3, Bt or B), tau (R, 4, Bt)).
        """
        if self._profile is None:
            tau = self.torques(times)
            return force_table(tau, G), tau[record]
        if self._knot_forces is None or self._knot_G is not G:
            self._knot_forces, self._knot_G = force_table(self._table, G), G
        return (self._interpolate(self._knot_forces, times),
                self._interpolate(self._table, times[record]))

    def _interpolate(self, table: np.ndarray, times: np.ndarray) -> np.ndarray:
        """``table`` (K, ...) at the knots, linear between them and held at the ends, at
        increasing ``times`` (T,): shape (T, ...).

        Segment by segment (the times are sorted, so each knot interval is one slice of
        them), without gathering the table at every time: the batch axis makes the tables
        large, and this is the hot path of a batched run.
        """
        assert self._profile is not None
        knots = self._profile.t
        if knots.size == 1:
            return np.broadcast_to(table[0], (times.size, *table.shape[1:]))
        out = np.empty((times.size, *table.shape[1:]))
        if times.size == 0:
            return out
        start = np.searchsorted(times, knots, side="left")  # first time at or after each knot
        out[:start[0]] = table[0]
        first = max(0, int(np.searchsorted(knots, times[0], side="right")) - 1)
        last = min(knots.size - 1, int(np.searchsorted(knots, times[-1], side="right")))
        for k in range(first, last):
            a, b = int(start[k]), int(start[k + 1])
            if a == b:
                continue
            w = (times[a:b] - knots[k]) / (knots[k + 1] - knots[k])
            out[a:b] = table[k] + w.reshape(-1, *([1] * (table.ndim - 1))) * (
                table[k + 1] - table[k])
        out[start[-1]:] = table[-1]
        return out


def force_table(tau: np.ndarray, G: np.ndarray) -> np.ndarray:
    """a_F = G tau at every tabulated time: shape (T, 3, Bt or B).

    Summed in wheel order, skipping coefficients that are 0 for every vehicle.

    Args:
      tau: Torques (T, 4, Bt).
      G: Per-vehicle M^-1 J^T, (B, 3, 4).
    """
    out = []
    for j in range(3):
        acc: Any = 0.0
        for i in range(NUM_WHEELS):
            g = column(G[:, j, i])
            if not (isinstance(g, float) and g == 0.0):
                acc = acc + g * tau[:, i, :]
        out.append(np.broadcast_to(acc, (tau.shape[0], tau.shape[2])) if isinstance(
            acc, float) else acc)
    return np.ascontiguousarray(np.stack(np.broadcast_arrays(*out), axis=1))
