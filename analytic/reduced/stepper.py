"""The one time step of the reduced model, for a batch of vehicles: :class:`ReducedStepper`.

A step is the classic RK4 step of :mod:`analytic.reduced.rk4` on the state (u, v, w, z_x,
z_y, x, y, theta, s_u, s_v) (equations in :mod:`analytic.reduced.integrate`), followed, when
any wheel has friction, by the implicit Coulomb update of :mod:`analytic.core.friction`
(first-order splitting), and a check that the velocities stay finite and below
:data:`MAX_SPEED`. :func:`analytic.simulate` (torques known ahead, tabulated per block) and
:class:`analytic.reduced.plant.ReducedPlant` (torques held per control period) both step
through it, so the same torques give the same numbers in both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from analytic.core.coefficients import Row, nonzero_terms
from analytic.core.errors import SimulationError
from analytic.core.forcing import force_table
from analytic.core.friction import FrictionSystem, friction_update
from analytic.core.params import NUM_WHEELS
from analytic.reduced.dynamics import BodyModel
from analytic.reduced.rk4 import make_stepper
from analytic.reduced.trajectory import Trajectory

__all__ = ["MAX_SPEED", "RECORD_ROWS", "ReducedStepper", "check_speeds",
           "quadratic_coefficients", "records_trajectory"]

MAX_SPEED = 1e6
"""|u|, |v| [m/s] or |w| [rad/s] beyond which a run counts as diverged: far above any
speed of the vehicle (a few m/s), far below where the quadratic terms overflow."""

RECORD_ROWS = 14
"""Rows of a record (:meth:`ReducedStepper.record`): the 10 state rows, then tau_1..4."""

State = tuple[Row, ...]
"""(u, v, w, z_x, z_y, x, y, theta, s_u, s_v), each a float (one vehicle) or an array (B,)."""


def quadratic_coefficients(model: BodyModel) -> np.ndarray:
    """Q (3, 6) with -M^-1 c(nu) = Q (uu, uv, uw, vv, vw, ww) for p = M_rot nu.

    With M_rot = [[a, b, d], [b, e, f], [d, f, g]]: c_u = -b uw - e vw - f ww,
    c_v = a uw + b vw + d ww, c_w = b uu + (e - a) uv + f uw - b vv - d vw.
    """
    (a, b, d), (_, e, f), _ = model.M_rot
    C = np.array([[0.0, 0.0, -b, 0.0, -e, -f],
                  [0.0, 0.0, a, 0.0, b, d],
                  [b, e - a, f, -b, -d, 0.0]])
    return -(model.M_inv @ C)


class ReducedStepper:
    """RK4 plus friction for B vehicles, each of its own form and parameters.

    Every operation is elementwise in the vehicle index, in one fixed order, so a vehicle's
    result is bit-identical alone or in any batch. With B = 1 the state rows are Python
    floats, else arrays (B,).

    Args:
      models: The vehicles' body models, B of them.
      h: Time step [s].
    """

    def __init__(self, models: Sequence[BodyModel], h: float) -> None:
        self.models = tuple(models)
        self.h = float(h)
        self.batch = len(self.models)
        self.G = np.stack([m.G for m in self.models])  # (B, 3, 4)
        Q = np.stack([quadratic_coefficients(m) for m in self.models])
        self._rk4 = make_stepper(self.h, nonzero_terms(Q))
        limits = np.stack([m.friction for m in self.models])
        self.friction: FrictionSystem | None = None
        if np.any(limits > 0):  # each model's terms are friction_system's, stacked
            self.friction = FrictionSystem(
                J=np.stack([m.J for m in self.models]), M=np.stack([m.M for m in self.models]),
                G=self.G, A=np.stack([m.A for m in self.models]),
                P=np.stack([m.P for m in self.models]),
                null=np.stack([m.null for m in self.models]), limit=limits)

    def _row(self, values: np.ndarray) -> Row:
        return float(values[0]) if self.batch == 1 else np.array(values, dtype=float)

    def start(self, q0: np.ndarray, qdot0: np.ndarray) -> State:
        """The state at poses q0 (B, 3) with inertial velocities qdot0 (B, 3): nu = R(theta)
        qdot, z = (cos theta, sin theta), s = 0.

        Raises:
          SimulationError: a velocity beyond :data:`MAX_SPEED` (at t = 0).
        """
        B = self.batch
        nu0 = np.empty((B, 3))
        z0 = np.empty((B, 2))
        for b in range(B):
            c, s = math.cos(q0[b, 2]), math.sin(q0[b, 2])
            z0[b] = (c, s)
            nu0[b] = (c * qdot0[b, 0] + s * qdot0[b, 1], -s * qdot0[b, 0] + c * qdot0[b, 1],
                      qdot0[b, 2])
        row = self._row
        state = (row(nu0[:, 0]), row(nu0[:, 1]), row(nu0[:, 2]), row(z0[:, 0]),
                 row(z0[:, 1]), row(q0[:, 0]), row(q0[:, 1]), row(q0[:, 2]),
                 row(np.zeros(B)), row(np.zeros(B)))
        self._check(state, 0.0)
        return state

    def held_forces(self, tau: np.ndarray) -> list[Row]:
        """The rows of a_F = G tau for torques ``tau`` (B, 4) [N m] held over a step: the
        same numbers :func:`analytic.simulate` tabulates for a constant torque."""
        table = force_table(np.asarray(tau, dtype=float).T[None], self.G)  # (1, 3, B)
        return table[0, :, 0].tolist() if self.batch == 1 else list(table[0])

    def step(self, state: State, f_start: Sequence[Row], f_mid: Sequence[Row],
             f_end: Sequence[Row], time: float) -> State:
        """The state one step h after ``state``, which ends at ``time`` [s].

        Args:
          state: The state at the start of the step.
          f_start, f_mid, f_end: The three rows of a_F at the step's start, middle and end.
          time: The time at the end of the step [s] (for the friction update's and the
            divergence check's messages).

        Raises:
          SimulationError: a velocity became non-finite or beyond :data:`MAX_SPEED`.
        """
        new = self._rk4(state, f_start, f_mid, f_end)
        if self.friction is not None:
            new = self._apply_friction(new, state, time)
        self._check(new, time)
        return new

    @staticmethod
    def record(rec: np.ndarray, k: int, state: State, tau: np.ndarray) -> None:
        """Store ``state`` and the torques ``tau`` (4, B or 1) held from it on as sample k
        of ``rec`` (:data:`RECORD_ROWS`, T, B): u, v, w, z_x, z_y, x, y, theta, s_u, s_v,
        tau_1..4."""
        for idx, val in enumerate(state):
            rec[idx, k] = val
        rec[10:RECORD_ROWS, k] = tau

    def trajectory(self, rec: np.ndarray, q0: np.ndarray, phi0: np.ndarray, t: np.ndarray,
                   *, squeeze: bool) -> Trajectory:
        """The :class:`Trajectory` of records ``rec`` (:data:`RECORD_ROWS`, T, B) at times
        ``t`` (T,) of a run from poses q0 (B, 3) and wheel angles phi0 (B, 4)
        (:func:`records_trajectory`)."""
        return records_trajectory(self.models, self.h, rec, q0, phi0, t, squeeze=squeeze)

    def _apply_friction(self, state: State, before: State, time: float) -> State:
        """Friction update of the velocities of ``state`` (after a smooth step from
        ``before``); the pose of a vehicle at rest before and after stays that of
        ``before``, so a vehicle held by friction keeps its pose exactly."""
        assert self.friction is not None
        B = self.batch
        nu_free = np.empty((B, 3))
        old = np.empty((B, 3))
        for j in range(3):
            nu_free[:, j] = state[j]
            old[:, j] = before[j]
        new, _ = friction_update(self.friction, nu_free, self.h, time=time)
        rest = np.all(old == 0.0, axis=1) & np.all(new == 0.0, axis=1)
        nu_rows: State
        if B == 1:
            nu_rows = tuple(float(new[0, j]) for j in range(3))
            pose = before[3:] if rest[0] else state[3:]
        else:
            nu_rows = tuple(np.ascontiguousarray(new[:, j]) for j in range(3))
            pose = (tuple(np.where(rest, po, p) for p, po in zip(state[3:], before[3:],
                                                                  strict=True))
                    if np.any(rest) else state[3:])
        return (*nu_rows, *pose)

    def _check(self, state: State, time: float) -> None:
        """Raise unless every |u|, |v|, |w| is at most :data:`MAX_SPEED` (NaN fails)."""
        check_speeds(self.models, state[0:3], time)


def check_speeds(models: Sequence[BodyModel], nu: Sequence[Row], time: float) -> None:
    """Raise unless every |u|, |v|, |w| of the rows ``nu`` (u, v, w, each a float or an
    array (B,)) of vehicles ``models`` is at most :data:`MAX_SPEED` (NaN fails).

    Raises:
      SimulationError: naming the time [s], the first bad vehicle, its form and nu.
    """
    u, v, w = nu
    if isinstance(u, float) and isinstance(v, float) and isinstance(w, float):
        if abs(u) <= MAX_SPEED and abs(v) <= MAX_SPEED and abs(w) <= MAX_SPEED:
            return
    else:
        with np.errstate(invalid="ignore"):
            if max(float(np.max(np.abs(u))), float(np.max(np.abs(v))),
                   float(np.max(np.abs(w)))) <= MAX_SPEED:
                return
    arr = np.empty((len(models), 3))
    for j in range(3):
        arr[:, j] = nu[j]
    with np.errstate(invalid="ignore"):
        bad_rows = ~np.all(np.abs(arr) <= MAX_SPEED, axis=1)
    bad = int(np.flatnonzero(bad_rows)[0])
    what = "became non-finite" if not np.all(np.isfinite(arr[bad])) else (
        f"diverged (a speed beyond {MAX_SPEED:g})")
    raise SimulationError(
        f"reduced model {what} at t = {time:.6g} s in vehicle {bad} "
        f"({models[bad].form.name}): nu = {arr[bad].tolist()}")

def records_trajectory(models: Sequence[BodyModel], h: float, rec: np.ndarray, q0: np.ndarray,
                       phi0: np.ndarray, t: np.ndarray, *, squeeze: bool) -> Trajectory:
    """The :class:`Trajectory` of records ``rec`` (:data:`RECORD_ROWS`, T, B) of B vehicles
    with body models ``models`` stepped at h [s], at times ``t`` (T,), from poses q0 (B, 3)
    and wheel angles phi0 (B, 4): qdot = R^T nu, phidot = J nu and
    phi = phi0 + J (s_u, s_v, theta - theta_0)."""
    u, v, w, zx, zy, x, y, th, su, sv = (rec[i].T for i in range(10))  # each (B, T)
    tau = np.moveaxis(rec[10:RECORD_ROWS], 0, -1).transpose(1, 0, 2)  # (B, T, 4)
    J = np.stack([m.J for m in models])  # (B, 4, 3)
    sw = th - q0[:, 2:3]
    phi = np.empty((*u.shape, NUM_WHEELS))
    phidot = np.empty((*u.shape, NUM_WHEELS))
    for i in range(NUM_WHEELS):
        j0, j1, j2 = (J[:, i, k][:, None] for k in range(3))
        phi[..., i] = phi0[:, i:i + 1] + (j0 * su + j1 * sv + j2 * sw)
        phidot[..., i] = j0 * u + j1 * v + j2 * w
    q = np.stack([x, y, th], axis=-1)
    nu = np.stack([u, v, w], axis=-1)
    qdot = np.stack([zx * u - zy * v, zy * u + zx * v, w], axis=-1)
    arrays = {"q": q, "qdot": qdot, "nu": nu, "phi": phi, "phidot": phidot, "tau": tau}
    if squeeze:
        arrays = {k: a[0] for k, a in arrays.items()}
    return Trajectory(t=t, **arrays, forms=tuple(m.form for m in models),
                      params=tuple(m.params for m in models), dt=h)
