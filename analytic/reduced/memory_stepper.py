"""The time step of the roller-memory form for a batch of vehicles: :class:`MemoryStepper`.

The state of a vehicle is the reduced model's ten rows (u, v, w, z_x, z_y, x, y, theta, s_u,
s_v; :mod:`analytic.reduced.integrate`), then its spin store S (4 wheels x m compartments,
wheel-major) and four energy books (motor work, re-entry, lever and mixing losses), one
column y of :attr:`MemoryStepper.size` floats per vehicle (a batch's state is (size, B)).
The right-hand side is that of :mod:`analytic.reduced.roller_memory`. A step is classic RK4
on all of y, compiled with numba with the vehicle index innermost in every operation (so it
vectorises across the batch, and a vehicle's result does not depend on its batch); then,
when any wheel has friction, the implicit Coulomb update of :mod:`analytic.core.friction`
with the vehicle's M and J (its kinetic-energy drop booked as friction), then the check of
:func:`analytic.reduced.stepper.check_speeds`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numba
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


_compiled = numba.njit(cache=True, error_model="numpy", nogil=True)
"""The compilation of the step, as ``analytic.finite_rollers``' kernels: cached on disk,
floating-point errors as numpy's."""


def _force_rows(force: Any) -> np.ndarray:
    """a_F rows (3 floats, or (3, B)) as a contiguous (3, 1 or B) array."""
    arr = np.asarray(force, dtype=float)
    return np.ascontiguousarray(arr.reshape(3, -1))


@_compiled
def _rhs_batch(Y: np.ndarray, aF: np.ndarray, J: np.ndarray, Kp: np.ndarray, Km: np.ndarray,
               Kmid: np.ndarray, dJ: np.ndarray, M: np.ndarray, M_inv: np.ndarray,
               M_rot: np.ndarray, A: np.ndarray, half_I_s: np.ndarray, rate: np.ndarray,
               per: np.ndarray, m: int, out: np.ndarray, Q: np.ndarray) -> None:
    """dY/dt of every vehicle (columns of Y, (10 + 4 m + 4, B)) under a_F (3, 1 or B) into
    ``out``: the equations of :mod:`analytic.reduced.roller_memory`. The vehicle index is
    the innermost loop of every operation (so it vectorises); each vehicle's arithmetic is
    its own, in one fixed order. Q (7, B) is scratch."""
    B = Y.shape[1]
    cs = 0 if J.shape[0] == 1 else 1
    fs = 0 if aF.shape[1] == 1 else 1
    k = 10 + 4 * m
    inv_per = 1.0 / per
    for b in range(B):
        Q[0, b] = 0.0
        Q[1, b] = 0.0
        Q[2, b] = 0.0
        out[k + 1, b] = 0.0
        out[k + 2, b] = 0.0
        out[k + 3, b] = 0.0
    for i in range(4):
        base = 10 + i * m
        for b in range(B):
            c = b * cs
            u, v, w = Y[0, b], Y[1, b], Y[2, b]
            phidot = J[c, i, 0] * u + J[c, i, 1] * v + J[c, i, 2] * w
            rp = rate[c] * max(phidot, 0.0)
            rm = rate[c] * max(-phidot, 0.0)
            wp = Kp[c, i, 0] * u + Kp[c, i, 1] * v + Kp[c, i, 2] * w
            wm = Km[c, i, 0] * u + Km[c, i, 1] * v + Km[c, i, 2] * w
            ea = Y[base + m - 1, b] - wm
            eb = Y[base, b] - wp
            cm = A[c] * rp * ea
            cp = A[c] * rm * eb
            cmid = -A[c] * (rp - rm) * (wp - wm)
            dj = dJ[c, i, 0] * u + dJ[c, i, 1] * v + dJ[c, i, 2] * w
            drag = -(rp + rm) * half_I_s[c] * dj
            Q[0, b] += (Km[c, i, 0] * cm + Kp[c, i, 0] * cp + Kmid[c, i, 0] * cmid
                          + dJ[c, i, 0] * drag)
            Q[1, b] += (Km[c, i, 1] * cm + Kp[c, i, 1] * cp + Kmid[c, i, 1] * cmid
                          + dJ[c, i, 1] * drag)
            Q[2, b] += (Km[c, i, 2] * cm + Kp[c, i, 2] * cp + Kmid[c, i, 2] * cmid
                          + dJ[c, i, 2] * drag)
            out[k + 1, b] += rp * ea * ea + rm * eb * eb
            out[k + 2, b] -= drag * dj
            Q[3, b] = rp
            Q[4, b] = rm
            Q[5, b] = wp
            Q[6, b] = wm
        # Upwind transport: left_j = S_j-1 - S_j (S_-1 = K_+ nu), right_j = S_j+1 - S_j
        # (S_m = K_- nu).
        for j in range(m):
            prev = Y[base + j - 1] if j > 0 else Q[5]
            nxt = Y[base + j + 1] if j < m - 1 else Q[6]
            s_row = Y[base + j]
            o_row = out[base + j]
            mix = out[k + 3]
            for b in range(B):
                rp, rm = Q[3, b], Q[4, b]
                s_j = s_row[b]
                left = prev[b] - s_j
                right = nxt[b] - s_j
                o_row[b] = (rp * left + rm * right) * inv_per[b * cs]
                mix[b] += rp * left * left + rm * right * right
    for b in range(B):
        c = b * cs
        f = b * fs
        u, v, w, zx, zy = Y[0, b], Y[1, b], Y[2, b], Y[3, b], Y[4, b]
        p0 = M_rot[c, 0, 0] * u + M_rot[c, 0, 1] * v + M_rot[c, 0, 2] * w
        p1 = M_rot[c, 1, 0] * u + M_rot[c, 1, 1] * v + M_rot[c, 1, 2] * w
        g0 = Q[0, b] + w * p1
        g1 = Q[1, b] - w * p0
        g2 = Q[2, b] - (u * p1 - v * p0)
        for r in range(3):
            out[r, b] = (aF[r, f] + M_inv[c, r, 0] * g0 + M_inv[c, r, 1] * g1
                         + M_inv[c, r, 2] * g2)
        out[3, b] = -w * zy
        out[4, b] = w * zx
        out[5, b] = zx * u - zy * v
        out[6, b] = zy * u + zx * v
        out[7, b] = w
        out[8, b] = u
        out[9, b] = v
        power = 0.0
        for a in range(3):
            power += Y[a, b] * (M[c, a, 0] * aF[0, f] + M[c, a, 1] * aF[1, f]
                                + M[c, a, 2] * aF[2, f])
        out[k, b] = power
        out[k + 1, b] *= 0.5 * A[c]
        out[k + 3, b] *= 0.5 * A[c]


@_compiled
def _step_batch(Y: np.ndarray, F1: np.ndarray, Fm: np.ndarray, F2: np.ndarray,
                J: np.ndarray, Kp: np.ndarray, Km: np.ndarray, Kmid: np.ndarray,
                dJ: np.ndarray, M: np.ndarray, M_inv: np.ndarray, M_rot: np.ndarray,
                A: np.ndarray, half_I_s: np.ndarray, rate: np.ndarray, per: np.ndarray,
                m: int, h: float, scratch: np.ndarray) -> np.ndarray:
    """One classic RK4 step of every vehicle (columns of Y, (size, B)) under a_F rows F1,
    Fm, F2 (3, 1 or B) at the step's start, middle and end; the constants (1 or B, ...)
    as :attr:`MemoryStepper._kernel`; ``scratch`` (5 size + 7, B) is work space. Every
    operation is elementwise in the vehicle, so a vehicle's result does not depend on the
    batch."""
    size, B = Y.shape
    k1 = scratch[0:size]
    k2 = scratch[size:2 * size]
    k3 = scratch[2 * size:3 * size]
    k4 = scratch[3 * size:4 * size]
    stage = scratch[4 * size:5 * size]
    Q = scratch[5 * size:5 * size + 7]
    _rhs_batch(Y, F1, J, Kp, Km, Kmid, dJ, M, M_inv, M_rot, A, half_I_s, rate, per, m, k1, Q)
    for r in range(size):
        for b in range(B):
            stage[r, b] = Y[r, b] + 0.5 * h * k1[r, b]
    _rhs_batch(stage, Fm, J, Kp, Km, Kmid, dJ, M, M_inv, M_rot, A, half_I_s, rate, per, m,
               k2, Q)
    for r in range(size):
        for b in range(B):
            stage[r, b] = Y[r, b] + 0.5 * h * k2[r, b]
    _rhs_batch(stage, Fm, J, Kp, Km, Kmid, dJ, M, M_inv, M_rot, A, half_I_s, rate, per, m,
               k3, Q)
    for r in range(size):
        for b in range(B):
            stage[r, b] = Y[r, b] + h * k3[r, b]
    _rhs_batch(stage, F2, J, Kp, Km, Kmid, dJ, M, M_inv, M_rot, A, half_I_s, rate, per, m,
               k4, Q)
    out = np.empty_like(Y)
    for r in range(size):
        for b in range(B):
            out[r, b] = Y[r, b] + (h / 6.0) * (k1[r, b] + 2.0 * (k2[r, b] + k3[r, b])
                                               + k4[r, b])
    return out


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
        one = self.models[:1] if shared else self.models
        mem = mems[:1] if shared else mems

        def per(name: str) -> np.ndarray:
            return np.ascontiguousarray(np.stack([getattr(mm, name) for mm in mem]),
                                        dtype=float)

        self._kernel = (
            per("J"), per("K_plus"), per("K_minus"), per("K_mid"), per("dJ"),
            np.stack([m.M for m in one]), np.stack([m.M_inv for m in one]),
            np.stack([m.M_rot for m in one]), per("A"), 0.5 * per("I_s"), per("rate"),
            per("per_compartment"))
        """The constants the compiled step takes, each (1 or B, ...): J, K_+, K_-, K_m, dJ
        (4, 3); M, M^-1, M_rot (3, 3); A, I_s / 2, n / (2 pi), c (scalars)."""
        self._M = self._kernel[5]
        self._A, self._per = self._kernel[8], self._kernel[11]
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
        self._scratch = np.empty((5 * self.size + 7, self.batch))

    @property
    def store_rows(self) -> slice:
        """Rows of y holding the store S (4 m of them, wheel-major)."""
        return slice(BASE_ROWS, BASE_ROWS + NUM_WHEELS * self.compartments)

    def start(self, q0: np.ndarray, qdot0: np.ndarray) -> np.ndarray:
        """The state (size, B), each vehicle's y a column, at poses q0 (B, 3) with inertial
        velocities qdot0 (B, 3): nu = R(theta) qdot, the store turning with the hubs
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

    def step(self, state: np.ndarray, f_start: Any, f_mid: Any, f_end: Any,
             time: float) -> np.ndarray:
        """The state one step h after ``state``, which ends at ``time`` [s].

        Raises:
          SimulationError: a velocity became non-finite or diverged.
        """
        new = _step_batch(np.ascontiguousarray(state), _force_rows(f_start),
                          _force_rows(f_mid), _force_rows(f_end), *self._kernel,
                          self.compartments, self.h, self._scratch)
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
        return 0.5 * np.einsum("ib,bij,jb->b", nu, np.broadcast_to(
            self._M, (self.batch, 3, 3)), nu)

    def store_energy(self, y: np.ndarray) -> np.ndarray:
        """1/2 A c sum S^2 of the store rows of y, (B,) [J]."""
        S = y[self.store_rows]
        return 0.5 * self._A * self._per * np.sum(S * S, axis=0)

    @staticmethod
    def record(rec: np.ndarray, k: int, state: np.ndarray, tau: np.ndarray) -> None:
        """Store the reduced rows of ``state`` (size, B) and the torques ``tau`` (4, B or 1)
        as sample k of ``rec`` (:data:`RECORD_ROWS`, T, B), as
        :meth:`ReducedStepper.record`."""
        rec[0:BASE_ROWS, k] = state[0:BASE_ROWS]
        rec[BASE_ROWS:RECORD_ROWS, k] = tau

    def book_rows(self, state: np.ndarray) -> np.ndarray:
        """(kinetic, store, work, friction, reentry, lever, mixing) of ``state`` (size, B),
        (7, B) [J]."""
        k = self.store_rows.stop
        y = state
        return np.stack([self.vehicle_energy(y), self.store_energy(y), y[k],
                         self.friction_loss, y[k + 1], y[k + 2], y[k + 3]])


def memory_books(rows: np.ndarray) -> MemoryBooks:
    """The :class:`MemoryBooks` of book records (7, T, B) (:meth:`MemoryStepper.book_rows`
    per sample)."""
    kinetic, store, work, friction, reentry, lever, mixing = (r.T for r in rows)
    residual = (kinetic + store - kinetic[:, :1] - store[:, :1] - work + friction + reentry
                + lever + mixing)
    return MemoryBooks(kinetic=kinetic, store=store, work=work, friction=friction,
                       reentry=reentry, lever=lever, mixing=mixing, residual=residual)
