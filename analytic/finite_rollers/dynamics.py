"""The finite-roller equations of motion between hand-overs: state, roller set, contact
kinematics, right-hand side and one RK4 step."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from analytic.core.forcing import Forcing
from analytic.core.friction import FrictionSystem
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.contact import contact_terms
from analytic.finite_rollers.model import FiniteRollerModel
from analytic.reduced.dynamics import coadjoint
from analytic.reduced.dynamics import friction_system as reduced_friction_system


@dataclasses.dataclass
class State:
    """Per-vehicle integration state, batch K first (mutable scratch of the integrator)."""

    nu: np.ndarray      # (K, 3)
    pose: np.ndarray    # (K, 3)  x, y, theta
    phi: np.ndarray     # (K, 4)
    work: np.ndarray    # (K,)

    def take(self, idx: np.ndarray) -> State:
        return State(self.nu[idx], self.pose[idx], self.phi[idx], self.work[idx])

    def put(self, idx: np.ndarray, other: State) -> None:
        self.nu[idx] = other.nu
        self.pose[idx] = other.pose
        self.phi[idx] = other.phi
        self.work[idx] = other.work


class Rollers:
    """Contact bookkeeping per vehicle: which roller touches, and the free rollers' spins."""

    def __init__(self, model: FiniteRollerModel, phases: np.ndarray, phi0: np.ndarray) -> None:
        n = model.params.n_rollers
        B = phases.shape[0]
        angle0 = phi0 + phases  # wheel angle of roller 0 from the bottom
        k = np.mod(np.round(-angle0 / model.pitch), n).astype(int)
        offset = phases + model.pitch * k
        psi = phi0 + offset
        wrap = np.round(psi / (2.0 * math.pi))
        self.offset = offset - 2.0 * math.pi * wrap  # psi = phi + offset, |psi| <= pi/n
        self.contact = k  # (B, 4)
        self.spin = np.zeros((B, NUM_WHEELS, n))  # absolute spins; contact entries stale
        self.delta_cos = np.cos(model.pitch * np.arange(n))
        self.delta_sin = np.sin(model.pitch * np.arange(n))
        self.n = n
        self.free_cos = np.zeros((B, NUM_WHEELS))
        self.free_sin = np.zeros((B, NUM_WHEELS))
        self.free_energy = np.zeros(B)
        self.handovers = np.zeros((B, NUM_WHEELS), dtype=int)

    def refresh(self, idx: np.ndarray, A: float) -> None:
        """Recompute the free-roller sums of vehicles ``idx`` from ``spin``."""
        n = self.n
        rel = np.mod(np.arange(n)[None, None, :] - self.contact[idx][:, :, None], n)
        spin = self.spin[idx]
        free = rel != 0
        w = np.where(free, spin, 0.0)
        self.free_cos[idx] = np.sum(w * self.delta_cos[rel], axis=-1)
        self.free_sin[idx] = np.sum(w * self.delta_sin[rel], axis=-1)
        self.free_energy[idx] = 0.5 * A * np.sum(w * w, axis=(-2, -1))


@dataclasses.dataclass(frozen=True, eq=False)
class Kinematics:
    """J, K rows, wheel and contact-roller speeds at one configuration, batch K first."""

    J: np.ndarray        # (K, 4, 3)
    Krow: np.ndarray     # (K, 4, 3)
    phidot: np.ndarray   # (K, 4)
    omega_c: np.ndarray  # (K, 4)
    M_e: np.ndarray      # (K, 3, 3)
    psi: np.ndarray      # (K, 4)


def kinematics(model: FiniteRollerModel, psi: np.ndarray, nu: np.ndarray, *,
                rates: bool = False) -> tuple[Kinematics, tuple[np.ndarray, ...]]:
    """The rows of (C) at psi (K, 4) and the speeds for nu (K, 3); with ``rates`` also
    (J' nu, K' nu, cos psi, sin psi) for the right-hand side."""
    p = model.params
    T = contact_terms(p, psi, model.handedness)
    eps = model.axle
    xw, yw = model.positions[:, 0], model.positions[:, 1]
    cg = math.cos(p.gamma)
    R = p.r
    J = np.empty((*psi.shape, 3))
    J[..., 0] = -eps * T.lat / R
    J[..., 1] = -eps / R
    J[..., 2] = (eps * (T.lat * yw - xw) - T.x_c) / R
    Kr = cg * J
    se = T.spin * eps
    Kr[..., 0] += se
    Kr[..., 2] += T.a_z - se * yw
    phidot = (J @ nu[:, :, None])[..., 0]
    omega_c = (Kr @ nu[:, :, None])[..., 0]
    Jt, Kt = np.swapaxes(J, 1, 2), np.swapaxes(Kr, 1, 2)
    M_e = model.M_c + model.I_s * (Jt @ J) + model.A * (Kt @ Kr)
    kin = Kinematics(J=J, Krow=Kr, phidot=phidot, omega_c=omega_c, M_e=M_e, psi=psi)
    if not rates:
        return kin, ()
    w = nu[:, 2:3]
    VX = eps * (nu[:, 0:1] - w * yw)
    dJ = (-T.d_lat * VX - T.d_x_c * w) / R
    dK = T.d_spin * VX + cg * dJ + T.d_a_z * w
    return kin, (dJ, dK, np.cos(psi), np.sin(psi))


def rhs(model: FiniteRollerModel, rollers: Rollers, idx: np.ndarray, st: State,
         tau: np.ndarray) -> State:
    """Time derivatives of the state of vehicles ``idx`` under torques tau (K, 4)."""
    psi = st.phi + rollers.offset[idx]
    kin, (dJ, dK, cpsi, spsi) = kinematics(model, psi, st.nu, rates=True)
    nu = st.nu
    A, sg = model.A, math.sin(model.params.gamma)
    gamma = (kin.omega_c + rollers.free_cos[idx]) * cpsi - rollers.free_sin[idx] * spsi
    gyro = A * sg * model.handedness * gamma  # (K, 4)
    w = nu[:, 2:3]
    cen = kin.phidot * (model.I_s * dJ)
    cen_k = kin.phidot * (model.A * dK)
    force = ((tau + gyro * w - cen)[:, None, :] @ kin.J)[:, 0] \
        - (cen_k[:, None, :] @ kin.Krow)[:, 0] - coadjoint(nu @ model.M_c.T, nu)
    force[:, 2] -= np.sum(gyro * kin.phidot, axis=1)
    nudot = np.linalg.solve(kin.M_e, force[..., None])[..., 0]
    th = st.pose[:, 2]
    c, s = np.cos(th), np.sin(th)
    posedot = np.stack([c * nu[:, 0] - s * nu[:, 1], s * nu[:, 0] + c * nu[:, 1], nu[:, 2]],
                       axis=-1)
    return State(nudot, posedot, kin.phidot, np.sum(tau * kin.phidot, axis=1))


def axpy(st: State, h: np.ndarray, d: State) -> State:
    hc = h[:, None]
    return State(st.nu + hc * d.nu, st.pose + hc * d.pose, st.phi + hc * d.phi,
                  st.work + h * d.work)


def rk4_step(model: FiniteRollerModel, rollers: Rollers, idx: np.ndarray, st: State,
         h: np.ndarray, tau0: np.ndarray, tau_mid: np.ndarray, tau1: np.ndarray
         ) -> tuple[State, np.ndarray]:
    """One classic RK4 step of size h (K,) for vehicles ``idx``: the state at its end and
    the largest |psi| (K,) of its stage points and end [rad]."""
    k1 = rhs(model, rollers, idx, st, tau0)
    s2 = axpy(st, 0.5 * h, k1)
    k2 = rhs(model, rollers, idx, s2, tau_mid)
    s3 = axpy(st, 0.5 * h, k2)
    k3 = rhs(model, rollers, idx, s3, tau_mid)
    s4 = axpy(st, h, k3)
    k4 = rhs(model, rollers, idx, s4, tau1)
    h6 = h / 6.0
    hc = h6[:, None]
    end = State(
        st.nu + hc * (k1.nu + 2.0 * (k2.nu + k3.nu) + k4.nu),
        st.pose + hc * (k1.pose + 2.0 * (k2.pose + k3.pose) + k4.pose),
        st.phi + hc * (k1.phi + 2.0 * (k2.phi + k3.phi) + k4.phi),
        st.work + h6 * (k1.work + 2.0 * (k2.work + k3.work) + k4.work))
    offset = rollers.offset[idx]
    with np.errstate(invalid="ignore"):
        span = np.max(np.abs(np.stack([s.phi + offset for s in (s2, s3, s4, end)])),
                      axis=(0, 2))
    return end, span


def carrier_energy(model: FiniteRollerModel, nu: np.ndarray, phidot: np.ndarray,
                    omega_c: np.ndarray) -> np.ndarray:
    """1/2 nu^T M_c nu + 1/2 I_s |phidot|^2 + 1/2 A |omega_c|^2, shape (K,) [J]."""
    return (0.5 * np.einsum("ki,ij,kj->k", nu, model.M_c, nu)
            + 0.5 * model.I_s * np.sum(phidot * phidot, axis=1)
            + 0.5 * model.A * np.sum(omega_c * omega_c, axis=1))


class Torques:
    """Torques of a :class:`Forcing` per vehicle at per-vehicle times."""

    def __init__(self, forcing: Forcing, B: int) -> None:
        self.forcing = forcing
        self.B = B

    def at(self, times: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Torques (K, 4) of vehicles ``idx`` at their times (K,)."""
        uniq, inv = np.unique(times, return_inverse=True)
        table = self.forcing.torques(uniq)  # (U, 4, Bt)
        col = idx if table.shape[2] > 1 else np.zeros_like(idx)
        return table[inv, :, col]


def friction_system(model: FiniteRollerModel, kin: Kinematics) -> FrictionSystem:
    """The friction update's matrices at the configuration ``kin`` (K vehicles):
    :func:`analytic.reduced.dynamics.friction_system` of J and the effective mass M_e."""
    K = kin.J.shape[0]
    return reduced_friction_system(kin.J, kin.M_e,
                                   np.broadcast_to(model.friction, (K, NUM_WHEELS)).copy())
