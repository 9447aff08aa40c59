"""The finite-roller equations of motion between hand-overs, compiled per vehicle: model
constants, state, roller set, contact kinematics, right-hand side and one RK4 step
(derivation: ``docs/finite_rollers.md``).

The hot path is compiled with numba (:mod:`analytic.finite_rollers.jit`). Every compiled
function works on one
vehicle; the batch drivers loop over vehicles, so a vehicle's result does not depend on
the batch it is in. The per-vehicle state is one vector y of :data:`STATE_SIZE` floats,
laid out as the slices :data:`NU`, :data:`POSE`, :data:`PHI` and the index :data:`WORK`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import typed

from analytic.core.errors import ParameterError
from analytic.core.forcing import Forcing
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.contact import contact_scalars
from analytic.finite_rollers.jit import compiled, internal
from analytic.finite_rollers.model import FiniteRollerModel, KernelModel

NU = slice(0, 3)
"""Body twist (u, v, w) in {R} [m/s, m/s, rad/s] within a state vector y."""
POSE = slice(3, 6)
"""Pose (x, y, theta) in {I} [m, m, rad] within y."""
PHI = slice(6, 6 + NUM_WHEELS)
"""Wheel angles phi_i [rad] within y."""
WORK = 6 + NUM_WHEELS
"""Motor work int tau . phidot dt [J] within y."""
STATE_SIZE = WORK + 1
"""Length of y."""

RHS_WORK = 59
"""Floats of scratch :func:`rhs_vehicle` and :func:`row_views` use (:func:`row_views`)."""
RK4_WORK = RHS_WORK + 5 * STATE_SIZE
"""Floats of scratch :func:`rk4_vehicle` uses: the right-hand side's, then four slopes and
a stage state."""

# ------------------------------------------------------------------ contact and kinematics


@internal
def nanmin(a: float, b: float) -> float:
    """min(a, b), nan if either is (as numpy's minimum)."""
    if a != a or b != b:
        return np.nan
    return min(a, b)


@internal
def nanmax(a: float, b: float) -> float:
    """max(a, b), nan if either is (as numpy's maximum)."""
    if a != a or b != b:
        return np.nan
    return max(a, b)


@internal
def copy_into(dst: np.ndarray, src: np.ndarray) -> None:
    """dst[:] = src for 1-D float arrays of one size (an explicit loop: slice assignment
    makes the compiled code larger)."""
    for j in range(dst.size):
        dst[j] = src[j]


@internal
def clip(x: float, lo: float, hi: float) -> float:
    """x clipped to [lo, hi], nan staying nan (as numpy's clip)."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@internal
def rows(m: KernelModel, psi: np.ndarray, nu: np.ndarray, J: np.ndarray, Kr: np.ndarray,
         phidot: np.ndarray, omega_c: np.ndarray, M_e: np.ndarray, dJ: np.ndarray,
         dK: np.ndarray) -> None:
    """Fill the rows of (C) of one vehicle at wheel angles psi (4,) for twist nu (3,).

    J (4, 3): phidot = J nu; Kr (4, 3): contact-roller spins omega_c = Kr nu; phidot,
    omega_c (4,); M_e = M_c + I_s J^T J + A Kr^T Kr (3, 3); the rates dJ = (J' nu) and
    dK = (Kr' nu) per unit psi-rate, (4,).
    """
    R, cg = m.R, m.cos_g
    u, w = nu[0], nu[2]
    for i in range(NUM_WHEELS):
        eps = m.axle[i]
        xw, yw = m.positions[i, 0], m.positions[i, 1]
        x_c, lat, spin, a_z, d_x_c, d_lat, d_spin, d_a_z = contact_scalars(
            R, m.sin_g, cg, m.e, m.handedness[i], psi[i])
        J[i, 0] = -eps * lat / R
        J[i, 1] = -eps / R
        J[i, 2] = (eps * (lat * yw - xw) - x_c) / R
        se = spin * eps
        Kr[i, 0] = cg * J[i, 0] + se
        Kr[i, 1] = cg * J[i, 1]
        Kr[i, 2] = cg * J[i, 2] + (a_z - se * yw)
        phidot[i] = J[i, 0] * nu[0] + J[i, 1] * nu[1] + J[i, 2] * nu[2]
        omega_c[i] = Kr[i, 0] * nu[0] + Kr[i, 1] * nu[1] + Kr[i, 2] * nu[2]
        VX = eps * (u - w * yw)
        dJ[i] = (-d_lat * VX - d_x_c * w) / R
        dK[i] = d_spin * VX + cg * dJ[i] + d_a_z * w
    for a in range(3):
        for b in range(3):
            jj = 0.0
            kk = 0.0
            for i in range(NUM_WHEELS):
                jj += J[i, a] * J[i, b]
                kk += Kr[i, a] * Kr[i, b]
            M_e[a, b] = m.M_c[a, b] + m.I_s * jj + m.A * kk


@internal
def row_views(work: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                         np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Views of the first :data:`RHS_WORK` floats of a scratch array as the arguments of
    :func:`rows`: psi (4,), J, Kr (4, 3), phidot, omega_c (4,), M_e (3, 3), dJ, dK (4,)
    (a workspace instead of allocations in the innermost loop)."""
    J = work[0:12].reshape((NUM_WHEELS, 3))
    Kr = work[12:24].reshape((NUM_WHEELS, 3))
    M_e = work[32:41].reshape((3, 3))
    return (work[49:53], J, Kr, work[24:28], work[28:32], M_e, work[41:45], work[45:49])


@internal
def solve3(M: np.ndarray, b: np.ndarray, x: np.ndarray) -> None:
    """x = M^-1 b for a 3 x 3 M by Gaussian elimination with partial pivoting (LAPACK's
    getrf/getrs order), on scalars (no allocation); a singular M gives non-finite x."""
    a00, a01, a02, b0 = M[0, 0], M[0, 1], M[0, 2], b[0]
    a10, a11, a12, b1 = M[1, 0], M[1, 1], M[1, 2], b[1]
    a20, a21, a22, b2 = M[2, 0], M[2, 1], M[2, 2], b[2]
    # Column 0: pivot to row 0.
    if abs(a10) > abs(a00) and abs(a10) >= abs(a20):
        a00, a01, a02, b0, a10, a11, a12, b1 = a10, a11, a12, b1, a00, a01, a02, b0
    elif abs(a20) > abs(a00) and abs(a20) > abs(a10):
        a00, a01, a02, b0, a20, a21, a22, b2 = a20, a21, a22, b2, a00, a01, a02, b0
    f1 = a10 / a00
    a11 -= f1 * a01
    a12 -= f1 * a02
    b1 -= f1 * b0
    f2 = a20 / a00
    a21 -= f2 * a01
    a22 -= f2 * a02
    b2 -= f2 * b0
    # Column 1: pivot to row 1.
    if abs(a21) > abs(a11):
        a11, a12, b1, a21, a22, b2 = a21, a22, b2, a11, a12, b1
    f = a21 / a11
    a22 -= f * a12
    b2 -= f * b1
    x[2] = b2 / a22
    x[1] = (b1 - a12 * x[2]) / a11
    x[0] = ((b0 - a01 * x[1]) - a02 * x[2]) / a00


@internal
def carrier_energy_of(m: KernelModel, nu: np.ndarray, phidot: np.ndarray,
                      omega_c: np.ndarray) -> float:
    """1/2 nu^T M_c nu + 1/2 I_s |phidot|^2 + 1/2 A |omega_c|^2 of one vehicle [J]."""
    body = 0.0
    for a in range(3):
        for b in range(3):
            body += nu[a] * m.M_c[a, b] * nu[b]
    wheels = 0.0
    rollers = 0.0
    for i in range(NUM_WHEELS):
        wheels += phidot[i] * phidot[i]
        rollers += omega_c[i] * omega_c[i]
    return 0.5 * body + 0.5 * m.I_s * wheels + 0.5 * m.A * rollers


@compiled
def refresh_vehicle(m: KernelModel, contact: np.ndarray, spin: np.ndarray,
                    free_cos: np.ndarray, free_sin: np.ndarray) -> float:
    """Recompute the free-roller sums of one vehicle from its absolute spins (4, n):
    free_cos_i = sum_k omega_ik cos(k' 2 pi / n), free_sin likewise, over its rollers off
    the floor (k' = k - contact_i mod n != 0). Returns their energy 1/2 A sum omega^2 [J]."""
    n = spin.shape[1]
    energy = 0.0
    for i in range(NUM_WHEELS):
        c_sum = 0.0
        s_sum = 0.0
        for k in range(n):
            rel = (k - contact[i]) % n
            if rel != 0:
                w = spin[i, k]
                c_sum += w * m.delta_cos[rel]
                s_sum += w * m.delta_sin[rel]
                energy += w * w
        free_cos[i] = c_sum
        free_sin[i] = s_sum
    return 0.5 * m.A * energy


# ------------------------------------------------------------------ torques


class TorqueSource(NamedTuple):
    """Torques as the compiled step reads them: knots (T,) and values (T, 4, Bt).

    With ``exact`` False the knots are a :class:`TorqueProfile`'s and the torque is linear
    between them, held at the ends (as :class:`Forcing` interpolates). With ``exact`` True
    they are the sorted times at which a callable has been evaluated so far: a time not
    among them is requested from the driver, which evaluates it and repeats the step.
    """

    exact: bool
    knots: np.ndarray
    values: np.ndarray


@internal
def torque_at(src: TorqueSource, col: int, t: float, out: np.ndarray) -> bool:
    """Torques (4,) of column ``col`` at time t into ``out``; False if ``src`` is exact and
    lacks t."""
    knots, values = src.knots, src.values
    k = int(np.searchsorted(knots, t, side="right")) - 1
    if src.exact:
        if k < 0 or knots[k] != t:
            return False
        for i in range(NUM_WHEELS):
            out[i] = values[k, i, col]
        return True
    if k < 0:
        k, w = 0, -1.0
    elif k >= knots.size - 1:
        k, w = knots.size - 1, -1.0
    else:
        w = (t - knots[k]) / (knots[k + 1] - knots[k])
    for i in range(NUM_WHEELS):
        out[i] = values[k, i, col] if w < 0.0 else values[k, i, col] + w * (
            values[k + 1, i, col] - values[k, i, col])
    return True


class Torques:
    """Torques of a :class:`Forcing` per vehicle, as a :class:`TorqueSource`."""

    def __init__(self, forcing: Forcing, B: int) -> None:
        self.forcing = forcing
        self.B = B
        profile = forcing._profile
        if profile is not None:
            self.source = TorqueSource(False, np.array(profile.t, dtype=float),
                                       np.array(forcing._table, dtype=float))
        else:
            self.source = TorqueSource(True, np.empty(0),
                                       np.empty((0, NUM_WHEELS, forcing.batch or 1)))

    def column(self, vehicle: int) -> int:
        """The torque column of a vehicle."""
        return vehicle if self.source.values.shape[2] > 1 else 0

    def seed(self, times: np.ndarray, values: np.ndarray) -> None:
        """Give an exact source the torques (T, 4, Bt) already evaluated at increasing
        ``times`` (T,) (a profile's source needs none)."""
        if self.source.exact:
            self.source = TorqueSource(True, np.array(times, dtype=float),
                                       np.array(values, dtype=float))

    def provide(self, times: np.ndarray) -> None:
        """Evaluate the forcing at ``times`` (a callable's, requested by the step) and add
        them to an exact source."""
        src = self.source
        new = np.setdiff1d(times, src.knots)
        if new.size == 0:
            return
        knots = np.concatenate([src.knots, new])
        values = np.concatenate([src.values, self.forcing.torques(new)])
        order = np.argsort(knots, kind="stable")
        self.source = TorqueSource(True, knots[order], np.ascontiguousarray(values[order]))


# ------------------------------------------------------------------ state and rollers


class State:
    """Per-vehicle integration state, batch B first: views of one (B, STATE_SIZE) array y
    (twists nu (B, 3), poses (B, 3), wheel angles phi (B, 4), work (B,))."""

    def __init__(self, nu: np.ndarray, pose: np.ndarray, phi: np.ndarray,
                 work: np.ndarray) -> None:
        self.y = np.empty((np.shape(nu)[0], STATE_SIZE))
        self.y[:, NU], self.y[:, POSE], self.y[:, PHI], self.y[:, WORK] = nu, pose, phi, work

    @classmethod
    def wrap(cls, y: np.ndarray) -> State:
        """The state whose vectors are the rows of y (B, STATE_SIZE), not copied."""
        st = cls.__new__(cls)
        st.y = y
        return st

    @property
    def nu(self) -> np.ndarray:
        """(B, 3) view."""
        return self.y[:, NU]

    @property
    def pose(self) -> np.ndarray:
        """(B, 3) view: x, y, theta."""
        return self.y[:, POSE]

    @property
    def phi(self) -> np.ndarray:
        """(B, 4) view."""
        return self.y[:, PHI]

    @property
    def work(self) -> np.ndarray:
        """(B,) view."""
        return self.y[:, WORK]


class Rollers:
    """Contact bookkeeping per vehicle: which roller touches, and the free rollers' spins.

    The vehicles of one batch may differ in every parameter but the roller count, which
    sets the length of the spin arrays.

    Attributes:
      models: Each vehicle's model, B of them.
      kernels: The distinct models' :class:`KernelModel`, as the compiled drivers take them
        (a numba typed list).
      which: Index into ``kernels`` of each vehicle, (B,).
      offset: psi = phi + offset of each wheel's contact roller, (B, 4) [rad].
      contact: Index of each wheel's floor roller, (B, 4).
      spin: Absolute roller spins, (B, 4, n) [rad/s]; the contact entries are stale.
      free_cos, free_sin: The free-roller sums of :func:`refresh_vehicle`, (B, 4) [rad/s].
      free_energy: The free rollers' spin energy, (B,) [J].
      handovers: Hand-overs per wheel so far, (B, 4).
    """

    def __init__(self, models: FiniteRollerModel | Sequence[FiniteRollerModel],
                 phases: np.ndarray, phi0: np.ndarray) -> None:
        B = phases.shape[0]
        per = ((models,) if isinstance(models, FiniteRollerModel) else tuple(models))
        if len(per) == 1:
            per = per * B
        if len(per) != B:
            raise ParameterError("params", len(per), f"must give 1 or {B} vehicles, one per run")
        counts = sorted({m.params.n_rollers for m in per})
        if len(counts) > 1:
            raise ParameterError("params", counts, "vehicles of one batch must share n_rollers "
                                 "(run each roller count as its own batch)")
        distinct: dict[int, int] = {}
        for m in per:
            distinct.setdefault(id(m), len(distinct))
        self.models = per
        self.which = np.array([distinct[id(m)] for m in per], dtype=np.int64)
        self.kernels = typed.List([m.kernel for m in {id(m): m for m in per}.values()])
        n = counts[0]
        pitch = per[0].kernel.pitch
        angle0 = phi0 + phases  # wheel angle of roller 0 from the bottom
        k = np.mod(np.round(-angle0 / pitch), n).astype(np.int64)
        offset = phases + pitch * k
        psi = phi0 + offset
        wrap = np.round(psi / (2.0 * math.pi))
        # C order whatever the inputs' layout: one compiled signature.
        self.offset = np.ascontiguousarray(offset - 2.0 * math.pi * wrap)  # |psi| <= pi/n
        self.contact = np.ascontiguousarray(k)  # (B, 4)
        self.spin = np.zeros((B, NUM_WHEELS, n))  # absolute spins; contact entries stale
        self.n = n
        self.free_cos = np.zeros((B, NUM_WHEELS))
        self.free_sin = np.zeros((B, NUM_WHEELS))
        self.free_energy = np.zeros(B)
        self.handovers = np.zeros((B, NUM_WHEELS), dtype=np.int64)

    def kernel(self, b: int) -> KernelModel:
        """Vehicle b's constants."""
        return self.models[b].kernel

    def refresh(self, idx: np.ndarray) -> None:
        """Recompute the free-roller sums of vehicles ``idx`` from ``spin``."""
        for b in np.asarray(idx, dtype=np.int64):
            self.free_energy[b] = refresh_vehicle(self.kernel(b), self.contact[b],
                                                  self.spin[b], self.free_cos[b],
                                                  self.free_sin[b])

    def kinematics(self, psi: np.ndarray, nu: np.ndarray) -> Kinematics:
        """:func:`kinematics` of every vehicle, each with its own model: psi (B, 4),
        nu (B, 3)."""
        psi = np.ascontiguousarray(psi, dtype=float)
        if len(self.kernels) == 1:
            return kinematics(self.kernels[0], psi, nu)[0]
        parts = [(rows_of, kinematics(self.models[rows_of[0]], psi[rows_of], nu[rows_of])[0])
                 for rows_of in (np.flatnonzero(self.which == u)
                                 for u in range(len(self.kernels)))]
        fields = {}
        for f in dataclasses.fields(Kinematics):
            full = np.empty(psi.shape[:1] + getattr(parts[0][1], f.name).shape[1:])
            for rows_of, kin in parts:
                full[rows_of] = getattr(kin, f.name)
            fields[f.name] = full
        return Kinematics(**fields)


# ------------------------------------------------------------------ right-hand side, RK4


@compiled
def rhs_vehicle(m: KernelModel, offset: np.ndarray, free_cos: np.ndarray,
                free_sin: np.ndarray, y: np.ndarray, tau: np.ndarray, dy: np.ndarray,
                work: np.ndarray) -> None:
    """dy/dt of one vehicle's state y under torques tau (4,): (E) of the model doc.

    nudot = M_e^-1 (J^T (tau + gyro w - I_s phidot dJ) - Kr^T (A phidot dK) - c(M_c nu, nu)
    - e_w sum gyro phidot), gyro_i = A sin g s_i ((omega_c + C_i) cos psi - S_i sin psi)
    with the free-roller sums C_i, S_i; posedot = R(theta) nu; phidot; tau . phidot.
    ``work``: scratch of :data:`RHS_WORK` floats.
    """
    psi, J, Kr, phidot, omega_c, M_e, dJ, dK = row_views(work)
    for i in range(NUM_WHEELS):
        psi[i] = y[6 + i] + offset[i]
    nu = y[0:3]
    rows(m, psi, nu, J, Kr, phidot, omega_c, M_e, dJ, dK)
    u, v, w = nu[0], nu[1], nu[2]
    Asg = m.A * m.sin_g
    force = work[53:56]
    for a in range(3):
        force[a] = 0.0
    yaw = 0.0
    power = 0.0
    for i in range(NUM_WHEELS):
        gamma = (omega_c[i] + free_cos[i]) * np.cos(psi[i]) - free_sin[i] * np.sin(psi[i])
        gyro = Asg * m.handedness[i] * gamma
        gen = tau[i] + gyro * w - phidot[i] * (m.I_s * dJ[i])
        cen_k = phidot[i] * (m.A * dK[i])
        for a in range(3):
            force[a] += gen * J[i, a] - cen_k * Kr[i, a]
        yaw += gyro * phidot[i]
        power += tau[i] * phidot[i]
    p = work[56:59]
    for a in range(3):
        p[a] = m.M_c[a, 0] * u + m.M_c[a, 1] * v + m.M_c[a, 2] * w
    force[0] -= -w * p[1]
    force[1] -= w * p[0]
    force[2] -= u * p[1] - v * p[0]
    force[2] -= yaw
    solve3(M_e, force, dy[0:3])
    th = y[5]
    c, s = np.cos(th), np.sin(th)
    dy[3] = c * u - s * v
    dy[4] = s * u + c * v
    dy[5] = w
    for i in range(NUM_WHEELS):
        dy[6 + i] = phidot[i]
    dy[WORK] = power


@internal
def rk4_vehicle(m: KernelModel, offset: np.ndarray, free_cos: np.ndarray,
                free_sin: np.ndarray, y: np.ndarray, h: float, tau0: np.ndarray,
                tau_mid: np.ndarray, tau1: np.ndarray, end: np.ndarray, work: np.ndarray
                ) -> float:
    """One classic RK4 step of size h from y into ``end``; returns the largest |psi| of its
    stage points and end (nan if any is not finite) [rad]. ``work``: scratch of
    :data:`RK4_WORK` floats."""
    n_y = STATE_SIZE
    k1 = work[RHS_WORK:RHS_WORK + n_y]
    k2 = work[RHS_WORK + n_y:RHS_WORK + 2 * n_y]
    k3 = work[RHS_WORK + 2 * n_y:RHS_WORK + 3 * n_y]
    k4 = work[RHS_WORK + 3 * n_y:RHS_WORK + 4 * n_y]
    s = work[RHS_WORK + 4 * n_y:RHS_WORK + 5 * n_y]
    span = 0.0
    rhs_vehicle(m, offset, free_cos, free_sin, y, tau0, k1, work)
    for j in range(n_y):
        s[j] = y[j] + 0.5 * h * k1[j]
    span = _span(s, offset, span)
    rhs_vehicle(m, offset, free_cos, free_sin, s, tau_mid, k2, work)
    for j in range(n_y):
        s[j] = y[j] + 0.5 * h * k2[j]
    span = _span(s, offset, span)
    rhs_vehicle(m, offset, free_cos, free_sin, s, tau_mid, k3, work)
    for j in range(n_y):
        s[j] = y[j] + h * k3[j]
    span = _span(s, offset, span)
    rhs_vehicle(m, offset, free_cos, free_sin, s, tau1, k4, work)
    h6 = h / 6.0
    for j in range(n_y):
        end[j] = y[j] + h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    return _span(end, offset, span)


@internal
def _span(y: np.ndarray, offset: np.ndarray, span: float) -> float:
    """max(span, |psi_i| of y), nan-propagating."""
    for i in range(NUM_WHEELS):
        a = abs(y[6 + i] + offset[i])
        if not a <= span:
            span = a
    return span


# ------------------------------------------------------------------ batched views


@dataclasses.dataclass(frozen=True, eq=False)
class Kinematics:
    """J, K rows, wheel and contact-roller speeds at one configuration, batch K first."""

    J: np.ndarray        # (K, 4, 3)
    Krow: np.ndarray     # (K, 4, 3)
    phidot: np.ndarray   # (K, 4)
    omega_c: np.ndarray  # (K, 4)
    M_e: np.ndarray      # (K, 3, 3)
    psi: np.ndarray      # (K, 4)


@compiled
def _rows_batch(m: KernelModel, psi: np.ndarray, nu: np.ndarray, J: np.ndarray,
                Kr: np.ndarray, phidot: np.ndarray, omega_c: np.ndarray, M_e: np.ndarray,
                dJ: np.ndarray, dK: np.ndarray) -> None:
    for k in range(psi.shape[0]):
        rows(m, psi[k], nu[k], J[k], Kr[k], phidot[k], omega_c[k], M_e[k], dJ[k], dK[k])


def kinematics(model: FiniteRollerModel | KernelModel, psi: np.ndarray, nu: np.ndarray, *,
               rates: bool = False) -> tuple[Kinematics, tuple[np.ndarray, ...]]:
    """The rows of (C) at psi (K, 4) and the speeds for nu (K, 3); with ``rates`` also
    (J' nu, K' nu, cos psi, sin psi) (each (K, 4)) of the right-hand side."""
    m = model if isinstance(model, KernelModel) else model.kernel
    psi = np.ascontiguousarray(psi, dtype=float)
    nu = np.ascontiguousarray(nu, dtype=float)
    K = psi.shape[0]
    J, Kr = np.empty((K, NUM_WHEELS, 3)), np.empty((K, NUM_WHEELS, 3))
    phidot, omega_c = np.empty((K, NUM_WHEELS)), np.empty((K, NUM_WHEELS))
    M_e = np.empty((K, 3, 3))
    dJ, dK = np.empty((K, NUM_WHEELS)), np.empty((K, NUM_WHEELS))
    _rows_batch(m, psi, nu, J, Kr, phidot, omega_c, M_e, dJ, dK)
    kin = Kinematics(J=J, Krow=Kr, phidot=phidot, omega_c=omega_c, M_e=M_e, psi=psi)
    if not rates:
        return kin, ()
    return kin, (dJ, dK, np.cos(psi), np.sin(psi))


def rhs(model: FiniteRollerModel, rollers: Rollers, idx: np.ndarray, st: State,
        tau: np.ndarray) -> State:
    """Time derivatives of the states ``st`` (K vehicles) of vehicles ``idx`` under
    torques tau (K, 4) (:func:`rhs_vehicle`)."""
    del model
    out = np.empty_like(st.y)
    tau = np.ascontiguousarray(tau, dtype=float)
    work = np.empty(RHS_WORK)
    for row, b in enumerate(np.asarray(idx, dtype=np.int64)):
        rhs_vehicle(rollers.kernel(b), rollers.offset[b], rollers.free_cos[b],
                    rollers.free_sin[b], np.ascontiguousarray(st.y[row]), tau[row], out[row],
                    work)
    return State.wrap(out)
