"""The time step of the roller-memory form for a batch of vehicles: :class:`MemoryStepper`.

The state of a vehicle is the reduced model's ten rows (u, v, w, z_x, z_y, x, y, theta, s_u,
s_v; :mod:`analytic.reduced.integrate`), then its spin store S (4 wheels x m compartments,
wheel-major) and four energy books (motor work, re-entry, lever and mixing losses), one
array y of shape (:attr:`MemoryStepper.size`, B). The right-hand side is that of
:mod:`analytic.reduced.roller_memory`; a step is classic RK4 on all of y at once (every
operation elementwise in the vehicle index, so a vehicle's result does not depend on its
batch), then, when any wheel has friction, the implicit Coulomb update of
:mod:`analytic.core.friction` with the vehicle's M and J (its kinetic-energy drop booked as
friction), then the check of :func:`analytic.reduced.stepper.check_speeds`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from analytic.core.forcing import force_table
from analytic.core.friction import FrictionSystem, friction_update
from analytic.core.params import NUM_WHEELS
from analytic.reduced.dynamics import BodyModel
from analytic.reduced.roller_memory import MemoryModel
from analytic.reduced.stepper import RECORD_ROWS, check_speeds

__all__ = ["BOOKS", "MemoryBooks", "MemoryStepper"]

BASE_ROWS = 10
"""Rows of y before the store: the reduced model's state."""

BOOKS = ("work", "reentry", "lever", "mixing")
"""The integrated energy books after the store, in this order [J]."""


@dataclasses.dataclass(frozen=True, eq=False)
class MemoryBooks:
    """Energy books of a roller-memory run, each (B, T) [J].

    Attributes:
      kinetic: 1/2 nu^T M nu, the vehicle with its contact rollers.
      store: 1/2 A c sum S^2, the rollers off the floor.
      work: Motor work since the start, int tau . phidot dt.
      friction: Axle friction dissipation since the start.
      reentry: Re-entry impulse losses, int sum_i A/2 r_i (S_arrive - K_arrive nu)^2 dt.
      lever: Lever-jump losses, int sum_i I_s/2 (r_i^+ + r_i^-) (dJ_i nu)^2 dt.
      mixing: Spread of spins within a compartment, which the store does not track
        (the compartments' upwind transport), int A/2 sum r (S_j - S_j-1)^2 dt.
      residual: kinetic + store - their start - work + friction + reentry + lever + mixing.
    """

    kinetic: np.ndarray
    store: np.ndarray
    work: np.ndarray
    friction: np.ndarray
    reentry: np.ndarray
    lever: np.ndarray
    mixing: np.ndarray
    residual: np.ndarray


def _stack(values: Sequence[np.ndarray], shared: bool) -> np.ndarray:
    """Per-vehicle constants batch-last: the first one if ``shared``, else stacked on a last
    axis of length B."""
    return np.asarray(values[0], dtype=float) if shared else np.stack(values, axis=-1)


def _rows_times(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R x for rows R (k, 3) or (k, 3, B) and vectors x (3, B): (k, B)."""
    if R.ndim == 2:
        return R @ x
    return np.einsum("ijb,jb->ib", R, x)


def _rows_t_times(R: np.ndarray, c: np.ndarray) -> np.ndarray:
    """R^T c for rows R (k, 3) or (k, 3, B) and weights c (k, B): (3, B)."""
    if R.ndim == 2:
        return R.T @ c
    return np.einsum("ijb,ib->jb", R, c)


class MemoryStepper:
    """RK4 plus friction for B vehicles of memory forms with one store size m.

    Args:
      models: The vehicles' body models, each with ``memory`` set and the same
        ``memory.compartments``.
      h: Time step [s].
    """

    def __init__(self, models: Sequence[BodyModel], h: float) -> None:
        self.models = tuple(models)
        self.h = float(h)
        self.batch = len(self.models)
        mems: list[MemoryModel] = []
        for m in self.models:
            assert m.memory is not None, "a memory stepper needs memory forms"
            mems.append(m.memory)
        self.memories = tuple(mems)
        self.compartments = mems[0].compartments
        if any(mm.compartments != self.compartments for mm in mems):
            raise ValueError("one memory stepper steps one store size")
        self.size = BASE_ROWS + NUM_WHEELS * self.compartments + len(BOOKS)
        shared = all(m is self.models[0] for m in self.models)
        self.G = np.stack([m.G for m in self.models])  # (B, 3, 4)

        def per(name: str) -> np.ndarray:
            return _stack([getattr(mm, name) for mm in mems], shared)

        self._J, self._Kp, self._Km = per("J"), per("K_plus"), per("K_minus")
        self._Kmid, self._dJ = per("K_mid"), per("dJ")
        self._M = _stack([m.M for m in self.models], shared)
        self._M_inv = _stack([m.M_inv for m in self.models], shared)
        self._M_rot = _stack([m.M_rot for m in self.models], shared)
        self._A = per("A")
        self._half_I_s = 0.5 * per("I_s")
        self._rate = per("rate")
        self._per = per("per_compartment")
        self._lever = bool(np.any(self._dJ != 0.0))
        limits = np.stack([m.friction for m in self.models])
        self.friction: FrictionSystem | None = None
        if np.any(limits > 0):
            self.friction = FrictionSystem(
                J=np.stack([m.J for m in self.models]), M=np.stack([m.M for m in self.models]),
                G=self.G, A=np.stack([m.A for m in self.models]),
                P=np.stack([m.P for m in self.models]),
                null=np.stack([m.null for m in self.models]), limit=limits)
        self.friction_loss = np.zeros(self.batch)
        """Friction dissipation so far [J], (B,): the friction update's energy drops."""

    @property
    def store_rows(self) -> slice:
        """Rows of y holding the store S (4 m of them, wheel-major)."""
        return slice(BASE_ROWS, BASE_ROWS + NUM_WHEELS * self.compartments)

    def start(self, q0: np.ndarray, qdot0: np.ndarray) -> np.ndarray:
        """The state y (size, B) at poses q0 (B, 3) with inertial velocities qdot0 (B, 3):
        nu = R(theta) qdot, the store turning with the hubs
        (:meth:`~analytic.reduced.roller_memory.MemoryModel.store_start`), books 0.

        Raises:
          SimulationError: a velocity beyond the divergence bound (at t = 0).
        """
        y = np.zeros((self.size, self.batch))
        for b in range(self.batch):
            c, s = math.cos(q0[b, 2]), math.sin(q0[b, 2])
            nu = np.array([c * qdot0[b, 0] + s * qdot0[b, 1],
                           -s * qdot0[b, 0] + c * qdot0[b, 1], qdot0[b, 2]])
            y[0:3, b] = nu
            y[3:5, b] = (c, s)
            y[5:8, b] = q0[b]
            y[self.store_rows, b] = self.memories[b].store_start(
                self.models[b].params, nu).ravel()
        self.friction_loss = np.zeros(self.batch)
        check_speeds(self.models, (y[0], y[1], y[2]), 0.0)
        return y

    def held_forces(self, tau: np.ndarray) -> np.ndarray:
        """The rows of a_F = G tau (3, B) for torques ``tau`` (B, 4) [N m] held over a step."""
        return force_table(np.asarray(tau, dtype=float).T[None], self.G)[0]

    def rhs(self, y: np.ndarray, force: Any) -> np.ndarray:
        """dy/dt at state y (size, B) under a_F rows ``force`` (3 floats or (3, B))."""
        B, m = self.batch, self.compartments
        aF = np.asarray(force, dtype=float).reshape(3, -1)
        nu = y[0:3]
        u, v, w, zx, zy = y[0], y[1], y[2], y[3], y[4]
        S = y[self.store_rows].reshape(NUM_WHEELS, m, B)
        phidot = _rows_times(self._J, nu)
        rp = self._rate * np.maximum(phidot, 0.0)
        rm = self._rate * np.maximum(-phidot, 0.0)
        wp = _rows_times(self._Kp, nu)
        wm = _rows_times(self._Km, nu)
        ea = S[:, -1] - wm
        eb = S[:, 0] - wp
        A = self._A
        Q = (_rows_t_times(self._Km, A * rp * ea) + _rows_t_times(self._Kp, A * rm * eb)
             - _rows_t_times(self._Kmid, A * (rp - rm) * (wp - wm)))
        out = np.empty_like(y)
        lever_rate: Any = 0.0
        if self._lever:
            dj = _rows_times(self._dJ, nu)
            drag = (rp + rm) * self._half_I_s * dj
            Q = Q - _rows_t_times(self._dJ, drag)
            lever_rate = np.sum(drag * dj, axis=0)
        p = _rows_times(self._M_rot, nu)
        cor = np.stack([-w * p[1], w * p[0], u * p[1] - v * p[0]])
        out[0:3] = aF + _rows_times(self._M_inv, Q - cor)
        out[3] = -w * zy
        out[4] = w * zx
        out[5] = zx * u - zy * v
        out[6] = zy * u + zx * v
        out[7] = w
        out[8] = u
        out[9] = v
        left = np.concatenate([wp[:, None], S[:, :-1]], axis=1) - S
        right = np.concatenate([S[:, 1:], wm[:, None]], axis=1) - S
        rp3, rm3 = rp[:, None], rm[:, None]
        out[self.store_rows] = ((rp3 * left + rm3 * right) / self._per).reshape(-1, B)
        k = self.store_rows.stop
        out[k] = np.sum(nu * _rows_times(self._M, aF), axis=0)
        out[k + 1] = 0.5 * A * np.sum(rp * ea * ea + rm * eb * eb, axis=0)
        out[k + 2] = lever_rate
        out[k + 3] = 0.5 * A * np.sum(rp3 * left * left + rm3 * right * right, axis=(0, 1))
        return out

    def step(self, state: np.ndarray, f_start: Any, f_mid: Any, f_end: Any,
             time: float) -> np.ndarray:
        """The state one step h after ``state``, which ends at ``time`` [s].

        Raises:
          SimulationError: a velocity became non-finite or diverged.
        """
        h = self.h
        k1 = self.rhs(state, f_start)
        k2 = self.rhs(state + (0.5 * h) * k1, f_mid)
        k3 = self.rhs(state + (0.5 * h) * k2, f_mid)
        k4 = self.rhs(state + h * k3, f_end)
        new = state + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        if self.friction is not None:
            new = self._apply_friction(new, state, time)
        check_speeds(self.models, (new[0], new[1], new[2]), time)
        return new

    def _apply_friction(self, new: np.ndarray, before: np.ndarray, time: float) -> np.ndarray:
        assert self.friction is not None
        nu_free = np.ascontiguousarray(new[0:3].T)
        nu, _ = friction_update(self.friction, nu_free, self.h, time=time)
        drop = self.vehicle_energy(new) - self.vehicle_energy(nu.T)
        rest = np.all(before[0:3] == 0.0, axis=0) & np.all(nu == 0.0, axis=1)
        out = new.copy()
        out[0:3] = nu.T
        if np.any(rest):  # a vehicle held by friction keeps its pose exactly
            out[3:BASE_ROWS, rest] = before[3:BASE_ROWS, rest]
        self.friction_loss = self.friction_loss + drop
        return out

    def vehicle_energy(self, y: np.ndarray) -> np.ndarray:
        """1/2 nu^T M nu of the rows nu = y[0:3], (B,) [J]."""
        nu = y[0:3]
        return 0.5 * np.sum(nu * _rows_times(self._M, nu), axis=0)

    def store_energy(self, y: np.ndarray) -> np.ndarray:
        """1/2 A c sum S^2 of the store rows of y, (B,) [J]."""
        S = y[self.store_rows]
        return 0.5 * self._A * self._per * np.sum(S * S, axis=0)

    @staticmethod
    def record(rec: np.ndarray, k: int, state: np.ndarray, tau: np.ndarray) -> None:
        """Store the reduced rows of ``state`` and the torques ``tau`` (4, B or 1) as sample
        k of ``rec`` (:data:`RECORD_ROWS`, T, B), as :meth:`ReducedStepper.record`."""
        rec[0:BASE_ROWS, k] = state[0:BASE_ROWS]
        rec[BASE_ROWS:RECORD_ROWS, k] = tau

    def book_rows(self, state: np.ndarray) -> np.ndarray:
        """(kinetic, store, work, friction, reentry, lever, mixing) of ``state``, (7, B) [J]."""
        k = self.store_rows.stop
        return np.stack([self.vehicle_energy(state), self.store_energy(state), state[k],
                         self.friction_loss, state[k + 1], state[k + 2], state[k + 3]])


def memory_books(rows: np.ndarray) -> MemoryBooks:
    """The :class:`MemoryBooks` of book records (7, T, B) (:meth:`MemoryStepper.book_rows`
    per sample)."""
    kinetic, store, work, friction, reentry, lever, mixing = (r.T for r in rows)
    residual = (kinetic + store - kinetic[:, :1] - store[:, :1] - work + friction + reentry
                + lever + mixing)
    return MemoryBooks(kinetic=kinetic, store=store, work=work, friction=friction,
                       reentry=reentry, lever=lever, mixing=mixing, residual=residual)
