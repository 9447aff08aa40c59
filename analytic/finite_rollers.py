"""Rigid-body dynamics of the vehicle with its real, finite rollers.

Entry point: :func:`simulate_finite_rollers`.

The third reference beside the reduced model (:mod:`analytic.dynamics`) and the MuJoCo contact
model. Nothing is averaged: the wheel angle decides which roller touches the floor, the exact
profile (:mod:`analytic.finite_roller_contact`) where, and every roller keeps its own spin.

Assumptions. The floor is rigid and flat and all four wheels stay on it; the exact profile
keeps every hub at height R (the contact point is always directly below the axle on the
envelope cylinder), so the chassis moves in the plane (no pitch, roll or heave, and their
reactions do no work). Exactly one roller per wheel touches the floor, rolling without
slip in both floor directions. Roller bearings are frictionless; the wheel axles carry the
reduced model's Coulomb friction r f_i. Masses are those of the contact model's bodies:
chassis (m_b, I_b, centre-of-mass offset), per wheel a hub (mass m_w - n m, plus the hinge
armature) and n rollers, each a solid of revolution of the exact profile with own-axis
inertia A (:mod:`analytic.wheel_mass`); the assembly totals are exactly m_w, I_w, I_wz.

Coordinates. Robot-frame velocity nu = (u, v, w), pose (x, y, theta), wheel angles phi_i,
and for every roller k of wheel i its absolute spin omega_ik = Omega_hub,i . a_ik + chidot_ik
about its own axis a_ik (chi the angle relative to the hub, Omega_hub = phidot e_a + w Z).

Kinetic energy. Split every roller into a "carrier" part (its mass and transverse inertia,
rigid with the hub) and an axial rotor A. For n >= 3 the carrier ring's inertia about the
wheel centre is constant as the wheel turns (sum_k sin psi_k = 0, sum_k sin^2 psi_k = n/2), so::

    T = 1/2 nu^T M_c nu + 1/2 I_s sum_i phidot_i^2 + 1/2 A sum_ik omega_ik^2,
    I_s = I_w - n A cos^2 g,   M_c = M_rb - diag(0, 0, 4 (n A sin^2 g) / 2),

with M_rb the exact rigid mass matrix of ``corrected`` (:func:`analytic.rigid_mass_matrix`).

Equations (Newton-Euler for carrier and rotors). A free rotor gets no torque about its axis:
omega_ik is constant while roller k is off the floor. A spinning rotor carried by the hub
exerts on it the gyroscopic torque A omega (a x Omega_hub); its parts along the axle and
about Z are the workless pair::

    Q_phi,i = A w s_i sin g Gamma_i,   Q_w = -A sin g sum_i s_i phidot_i Gamma_i,
    Gamma_i = sum_k omega_ik cos psi_ik                                               (G)

(its horizontal parts go into the floor's normal reactions). The constraints (C) of
:mod:`analytic.finite_roller_contact` make the contact wheel speed and roller spin functions
of nu: phidot_i = J_i(psi_i) nu, omega_i,contact = K_i(psi_i) nu, with
K_i = spin_i eps_i (1, 0, -y_i) + cos g J_i + a_z,i e_w. Projecting onto the free velocity
nu (Kane: the constraint forces do no work on nu-consistent motions) gives::

    M_e(psi) nudot = sum_i J_i^T (tau_i - tau_f,i) - c(nu) + (G) projected
                     - sum_i phidot_i (I_s J_i^T (J_i' nu) + A K_i^T (K_i' nu)),
    M_e = M_c + I_s sum_i J_i^T J_i + A sum_i K_i^T K_i,                                 (E)

with c(nu) the coadjoint term of M_c nu (:func:`analytic.dynamics.coadjoint`), ' = d/dpsi
and psi_i' = phidot_i. The (G) projection is sum_i A s_i sin g Gamma_i (w J_i - phidot_i e_w)
and does no work, like c. Hence dT/dt = tau . phidot - sum_i r f_i |phidot_i| exactly. The
tests check (E), (G) included, against Lagrange's equations in the full coordinates
(x, y, theta, phi, chi) with the no-slip constraints as multipliers.

Hand-over (impact). When psi_i reaches +-pi/n the next roller takes over: its spin is what it
kept since it left the floor a revolution earlier, the contact point jumps from one end of
the axle shift to the other (x_c -> -x_c) and the axis tilt a_z flips. The law: a perfectly
inelastic impulse in the constrained directions, which makes the post-impact velocities
satisfy the new constraints (no bounce; impulses only through the rolling constraints, the
floor rigid, all four wheels on it; wheel torque and axle friction are finite and give no
impulse). With s = (nu, phidot, omega_contact) and the constant metric
diag(M_c, I_s, A) of T, the constraint impulses are orthogonal to the admissible motions, so::

    M_e(psi+) nu+ = M_c nu- + I_s sum_i J_i(psi+)^T phidot_i- + A sum_i K_i(psi+)^T omega_i-,

omega_i- the arriving roller's kept spin (or the unchanged contact spin of a wheel that does
not hand over). The departing roller keeps its spin K_i(psi-) nu-. The energy removed,
T- - T+ >= 0, is booked as the impact loss.

Boundary impulse. Where a wheel that hardly turns reaches its boundary on a yawing vehicle,
the lever jump w x_c -> -w x_c can make the hand-over impulse drive it straight back, and
the hand-overs would alternate without end. They are alternating metric projections, whose
limit is the projection onto both rollers' no-slip conditions; with the contacts at +-x_c
these agree only at w = 0. That one impulse is applied instead (both rollers' spins
constrained, w+ = 0); the wheel then rolls on the roller its speed J nu+ leads into, and
the loss is booked as impact. Derivation and measurements: docs/finite_rollers.md.

The limit n -> infinity (total roller mass n m and spin inertia n A fixed). The axle shift
x_c(pi/n), the tilt a_z and the lever jump 2 x_c fall like 1/n, rho_end / rho_mid - 1 and
1 - kappa like 1/n^2; the lever-jump impact losses, n events per revolution of size
(1/n)^2, fall like 1/n. A free roller then carries K(0) nu, so the rollers' energy tends to
the reduced ``roller_spin="all"`` term and the velocity to ``corrected_rollers``. Two terms
remain: (a) the rollers do not follow the yaw about their own axes (their absolute spin is
free), so m33 lacks 2 n A sin^2 g (2.7e-6 of m33 here); (b) each roller re-enters with the
spin it had one revolution earlier, and the impulse that spins it up dissipates
1/2 A (K dnu)^2 per arrival, dnu the velocity change over that revolution: n arrivals per
revolution of A ~ 1/n each, so this loss does not vanish with n (measured in the tests).
Because the impulse conserves the generalized momentum, the spin-up draws from the vehicle
the momentum the reduced model's continuous spin-up draws too, and the velocity still
converges (measured: strafe +0.02 % at n = 48, +0.08 % at 96, 2 s at 0.5 N m); the motor
work exceeds the reduced model's by the re-entry loss (0.67 J of 140 J), since the vehicle
runs ahead while its rollers lag in spin-up.

Integration. Classic RK4 on (E) between events, with the contact rollers fixed, per vehicle.
An event is a known wheel angle (psi_i = +-pi/n), so a step that would cross it is cut
exactly there: the sub-step h solves psi_i(t + h; RK4 with step h) = +-pi/n by Newton's
method in h (d psi_i / dh = phidot_i at the end), from a cubic Hermite guess, to 1e-9 rad
(the last Newton correction, under 1e-5 rad, is a Taylor step of one right-hand side);
then the impulse; then the rest of the step. A trial step whose stage points look past
:attr:`FiniteRollerModel.reach` (half-way from the roller end to where the profile's
continuation closes), or whose work-energy error exceeds :data:`STEP_ENERGY_TOLERANCE`, is
bisected first (:meth:`_Integrator._within_reach`). The scheme is therefore fourth order in dt
(tested). Axle friction, when present, follows each (sub-)step as the implicit Coulomb
update of :mod:`analytic.friction` with this configuration's M_e and J (first order in dt
while it acts).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.bounds import check_steps
from analytic.dynamics import coadjoint, rigid_mass_matrix
from analytic.errors import ParameterError, SimulationError, is_integer
from analytic.finite_roller_contact import check_roller_phases, contact_terms
from analytic.forcing import Forcing, TorqueInput
from analytic.forms import FORMS
from analytic.friction import FrictionSystem, friction_update
from analytic.integrate import batch_vectors, broadcast_batch, step_count
from analytic.params import AXLE_SIGN, NUM_WHEELS, VehicleParams
from analytic.rollers import check_roller_profile, roller_half_angle, roller_offset
from analytic.trajectory import Trajectory
from analytic.wheel_mass import wheel_mass

MODEL_NAME = "finite_rollers"
"""The name of this model where reduced forms are listed."""

LIMIT_FORM = FORMS["corrected_rollers"]
"""The reduced form closest to this model (its n -> infinity limit up to the terms named in
the tests), recorded as the :attr:`Trajectory.forms` of a finite-roller run."""

EVENT_TOLERANCE = 1e-9
"""How closely a hand-over is located in wheel angle [rad]: the contact geometry then errs by
at most 1e-9 rad times dx_c/dpsi (0.06 m), 6e-11 m; the cubic Hermite guess usually meets it
with the first RK4 sub-step, so an event costs about two sub-steps (to it and on from it)."""

SIMULTANEOUS = 1e-8
"""Wheels within this angle of their hand-over when another wheel hands over hand over too
[rad]: in-phase rollers on a symmetric motion reach it together to rounding. It exceeds
:data:`EVENT_TOLERANCE`, so the located wheel always counts."""

TAYLOR_RANGE = 1e-5
"""Largest miss of the boundary [rad] that the event locator closes with one Taylor step
(one right-hand side) instead of another RK4 sub-step: the sub-step then changes by
dh = miss / phidot (< 1e-5 s), and the Taylor step's error, dh^2/2 times the second
derivative, stays below 1e-10 rad in psi and far below the RK4 error in the state."""

TRIAL_REACH = 0.5
"""How far past a roller's end a trial step may look, as a fraction of the way from the end
(psi = pi/n) to psi_0 = acos(e / R), where the analytic continuation of the exact profile
closes (rho -> 0, so the roller spin per unit speed and the right-hand side blow up). At
psi_0 / (pi/n) = 1.07 for n = 6 and 1.43 for n = 8 (default rho_mid) a full step of a fast
wheel reaches it: such a trial is shortened (:meth:`_Integrator._within_reach`). Halfway
keeps rho at about half its end value there, so the trial's right-hand side stays smooth."""

STEP_ENERGY_TOLERANCE = 1e-4
"""Largest work-energy error of one RK4 step, relative to the vehicle's kinetic energy plus
the step's work, before the step is shortened like one past the reach. Runs the step
resolves err far less per step (2 s Table 2 runs at n = 12 close their books to ~1e-6 of
the work over 500 steps), so they do not meet it; few, heavy rollers at 2 N m do, whose
wheels turn half a roller a step (at n = 3 the fixed step otherwise diverges)."""

_ENERGY_FLOOR = 1e-9
"""Energy [J] added to the scale of :data:`STEP_ENERGY_TOLERANCE`, for a vehicle at rest."""

_TRIAL_HALVINGS = 40
"""Cap on bisections of a trial step that looks past :attr:`FiniteRollerModel.reach`."""

_NEWTON_ITERATIONS = 60
"""Cap on Newton iterations per event (3 to 4 reach the tolerance; bisections, where a
Newton step leaves the bracket, take up to about 40 more)."""
_MAX_EVENTS_PER_STEP = 64
"""Hand-overs allowed in one step before the run counts as chattering."""
_MAX_SPEED = 1e6
"""|u|, |v| [m/s] or |w| [rad/s] beyond which a run counts as diverged."""


class RollerSpinStart(enum.Enum):
    """Initial spin of the rollers off the floor.

    CONTACT_RATE: every roller of a wheel at its contact roller's absolute spin (the state a
      wheel reaches after a revolution at constant speed; the reduced ``roller_spin="all"``).
    REST: rollers off the floor not spinning (absolute spin 0).
    HUB: rollers off the floor turning with their hub, no spin relative to it (the contact
      model's start, :mod:`mecanum_mj.sim.start`): roller k of wheel i at wheel angle psi_ik
      from the bottom spins at Omega_hub . a_ik = cos g phidot_i + s_i sin g sin psi_ik w.
    """

    CONTACT_RATE = "contact_rate"
    REST = "rest"
    HUB = "hub"


@dataclasses.dataclass(frozen=True, eq=False)
class FiniteRollerModel:
    """The constants of (E) for one vehicle.

    Attributes:
      params: The vehicle.
      handedness: s_i, (4,).
      axle: eps_i, (4,).
      positions: Wheel centres (x_i, y_i) in {R}, (4, 2) [m].
      M_c: Carrier generalized mass, (3, 3).
      M_chassis: The chassis alone (m_b at its centre of mass, I_b), (3, 3).
      I_s: Carrier spin inertia of one wheel, I_w - n A cos^2 g [kg m^2].
      A: One roller's own-axis inertia [kg m^2].
      half: pi / n [rad].
      pitch: 2 pi / n [rad].
      reach: Largest |psi| at which a trial step may evaluate the contact geometry [rad]
        (:data:`TRIAL_REACH`).
      friction: Axle friction torques r f_i, (4,) [N m].
    """

    params: VehicleParams
    handedness: np.ndarray
    axle: np.ndarray
    positions: np.ndarray
    M_c: np.ndarray
    M_chassis: np.ndarray
    I_s: float
    A: float
    half: float
    pitch: float
    reach: float
    friction: np.ndarray


def _trial_reach(params: VehicleParams) -> float:
    """:attr:`FiniteRollerModel.reach` of a vehicle whose profile is a real roller [rad]."""
    half = roller_half_angle(params)
    closing = math.acos(roller_offset(params) / params.r)
    return half + TRIAL_REACH * (closing - half)


def finite_roller_model(params: VehicleParams) -> FiniteRollerModel:
    """The :class:`FiniteRollerModel` of a vehicle (validates the rollers).

    Raises:
      ParameterError: a profile that is no real roller, or rollers too heavy for the wheel.
    """
    if not isinstance(params, VehicleParams):
        raise ParameterError("params", type(params).__name__, "must be a VehicleParams")
    check_roller_profile(params)
    wm = wheel_mass(params)
    A = wm.roller_axial
    n, g = params.n_rollers, params.gamma
    I_s = params.I_w - n * A * math.cos(g) ** 2
    M_c = rigid_mass_matrix(params, FORMS["corrected"]).copy()
    M_c[2, 2] -= 4.0 * 0.5 * n * A * math.sin(g) ** 2
    dx, dy = params.com_x, params.com_y
    mb = params.m_b
    M_chassis = np.array([[mb, 0.0, -mb * dy], [0.0, mb, mb * dx],
                          [-mb * dy, mb * dx, params.I_b + mb * (dx * dx + dy * dy)]])
    return FiniteRollerModel(
        params=params, handedness=params.handedness, axle=np.array(AXLE_SIGN),
        positions=np.array(params.wheel_positions), M_c=M_c, M_chassis=M_chassis, I_s=I_s,
        A=A, half=roller_half_angle(params), pitch=2.0 * math.pi / n,
        reach=_trial_reach(params),
        friction=params.r * np.asarray(params.f, dtype=float))


@dataclasses.dataclass(frozen=True, eq=False)
class EnergyBooks:
    """Cumulative energy terms of a run at its sample times, each (B, T) (or (T,)) [J].

    Attributes:
      work: Motor work int tau . phidot dt since the start.
      kinetic_chassis: 1/2 nu^T M_chassis nu.
      kinetic_wheels: The rest of the carrier's energy (hub and roller masses, transverse
        inertias, wheel spin I_s): 1/2 nu^T (M_c - M_chassis) nu + 1/2 I_s |phidot|^2.
      kinetic_rollers: Every roller's own-axis spin energy 1/2 A sum omega^2.
      friction: Axle friction dissipation since the start (>= 0).
      impact: Hand-over impact losses since the start (>= 0).
      residual: work - (kinetic - kinetic[0]) - friction - impact (0 for exact integration).
    """

    work: np.ndarray
    kinetic_chassis: np.ndarray
    kinetic_wheels: np.ndarray
    kinetic_rollers: np.ndarray
    friction: np.ndarray
    impact: np.ndarray

    @property
    def kinetic(self) -> np.ndarray:
        """Total kinetic energy."""
        return self.kinetic_chassis + self.kinetic_wheels + self.kinetic_rollers

    @property
    def residual(self) -> np.ndarray:
        """Work-energy residual (see the class doc)."""
        k = self.kinetic
        return self.work - (k - k[..., :1]) - self.friction - self.impact


@dataclasses.dataclass(frozen=True, eq=False)
class FiniteRollerRun:
    """A finite-roller run: the trajectory, its energy books and the roller state.

    Attributes:
      trajectory: The sampled run; ``forms`` holds :data:`LIMIT_FORM` for each vehicle
        (the energy of this model is in ``energy``, not in the form's mass matrix).
      energy: The energy books.
      roller_spin: Absolute roller spins at the end, (B, 4, n) (or (4, n)) [rad/s].
      contact_roller: Index of each wheel's floor roller at the end, (B, 4) (or (4,)).
      handovers: Number of hand-overs per wheel over the run, (B, 4) (or (4,)).
      boundary_impulses: Number of boundary impulses over the run (wheels that reached a
        roller boundary whose hand-over would have driven them back), (B,) (or ()).
      model: The model constants.
    """

    trajectory: Trajectory
    energy: EnergyBooks
    roller_spin: np.ndarray
    contact_roller: np.ndarray
    handovers: np.ndarray
    boundary_impulses: np.ndarray
    model: FiniteRollerModel

    name = MODEL_NAME


@dataclasses.dataclass
class _State:
    """Per-vehicle integration state, batch K first (mutable scratch of the integrator)."""

    nu: np.ndarray      # (K, 3)
    pose: np.ndarray    # (K, 3)  x, y, theta
    phi: np.ndarray     # (K, 4)
    work: np.ndarray    # (K,)

    def take(self, idx: np.ndarray) -> _State:
        return _State(self.nu[idx], self.pose[idx], self.phi[idx], self.work[idx])

    def put(self, idx: np.ndarray, other: _State) -> None:
        self.nu[idx] = other.nu
        self.pose[idx] = other.pose
        self.phi[idx] = other.phi
        self.work[idx] = other.work


class _Rollers:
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
class _Kinematics:
    """J, K rows, wheel and contact-roller speeds at one configuration, batch K first."""

    J: np.ndarray        # (K, 4, 3)
    Krow: np.ndarray     # (K, 4, 3)
    phidot: np.ndarray   # (K, 4)
    omega_c: np.ndarray  # (K, 4)
    M_e: np.ndarray      # (K, 3, 3)
    psi: np.ndarray      # (K, 4)


def _kinematics(model: FiniteRollerModel, psi: np.ndarray, nu: np.ndarray, *,
                rates: bool = False) -> tuple[_Kinematics, tuple[np.ndarray, ...]]:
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
    kin = _Kinematics(J=J, Krow=Kr, phidot=phidot, omega_c=omega_c, M_e=M_e, psi=psi)
    if not rates:
        return kin, ()
    w = nu[:, 2:3]
    VX = eps * (nu[:, 0:1] - w * yw)
    dJ = (-T.d_lat * VX - T.d_x_c * w) / R
    dK = T.d_spin * VX + cg * dJ + T.d_a_z * w
    return kin, (dJ, dK, np.cos(psi), np.sin(psi))


def _rhs(model: FiniteRollerModel, rollers: _Rollers, idx: np.ndarray, st: _State,
         tau: np.ndarray) -> _State:
    """Time derivatives of the state of vehicles ``idx`` under torques tau (K, 4)."""
    psi = st.phi + rollers.offset[idx]
    kin, (dJ, dK, cpsi, spsi) = _kinematics(model, psi, st.nu, rates=True)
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
    return _State(nudot, posedot, kin.phidot, np.sum(tau * kin.phidot, axis=1))


def _axpy(st: _State, h: np.ndarray, d: _State) -> _State:
    hc = h[:, None]
    return _State(st.nu + hc * d.nu, st.pose + hc * d.pose, st.phi + hc * d.phi,
                  st.work + h * d.work)


def _rk4(model: FiniteRollerModel, rollers: _Rollers, idx: np.ndarray, st: _State,
         h: np.ndarray, tau0: np.ndarray, tau_mid: np.ndarray, tau1: np.ndarray
         ) -> tuple[_State, np.ndarray]:
    """One classic RK4 step of size h (K,) for vehicles ``idx``: the state at its end and
    the largest |psi| (K,) of its stage points and end [rad]."""
    k1 = _rhs(model, rollers, idx, st, tau0)
    s2 = _axpy(st, 0.5 * h, k1)
    k2 = _rhs(model, rollers, idx, s2, tau_mid)
    s3 = _axpy(st, 0.5 * h, k2)
    k3 = _rhs(model, rollers, idx, s3, tau_mid)
    s4 = _axpy(st, h, k3)
    k4 = _rhs(model, rollers, idx, s4, tau1)
    h6 = h / 6.0
    hc = h6[:, None]
    end = _State(
        st.nu + hc * (k1.nu + 2.0 * (k2.nu + k3.nu) + k4.nu),
        st.pose + hc * (k1.pose + 2.0 * (k2.pose + k3.pose) + k4.pose),
        st.phi + hc * (k1.phi + 2.0 * (k2.phi + k3.phi) + k4.phi),
        st.work + h6 * (k1.work + 2.0 * (k2.work + k3.work) + k4.work))
    offset = rollers.offset[idx]
    with np.errstate(invalid="ignore"):
        span = np.max(np.abs(np.stack([s.phi + offset for s in (s2, s3, s4, end)])),
                      axis=(0, 2))
    return end, span


def _carrier_energy(model: FiniteRollerModel, nu: np.ndarray, phidot: np.ndarray,
                    omega_c: np.ndarray) -> np.ndarray:
    """1/2 nu^T M_c nu + 1/2 I_s |phidot|^2 + 1/2 A |omega_c|^2, shape (K,) [J]."""
    return (0.5 * np.einsum("ki,ij,kj->k", nu, model.M_c, nu)
            + 0.5 * model.I_s * np.sum(phidot * phidot, axis=1)
            + 0.5 * model.A * np.sum(omega_c * omega_c, axis=1))


class _Torques:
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


def _friction_system(model: FiniteRollerModel, kin: _Kinematics) -> FrictionSystem:
    J, M = kin.J, kin.M_e
    G = np.linalg.solve(M, np.swapaxes(J, 1, 2))
    gram = np.einsum("kia,kib->kab", J, J)
    P = np.swapaxes(np.linalg.solve(gram, np.swapaxes(J, 1, 2)), 1, 2)
    null = np.stack([(-1.0) ** j * np.linalg.det(np.delete(J, j, axis=1))
                     for j in range(NUM_WHEELS)], axis=-1)
    null /= np.linalg.norm(null, axis=1, keepdims=True)
    K = J.shape[0]
    A = np.einsum("kia,kaj->kij", J, G)
    return FrictionSystem(J=J, M=M, G=G, A=0.5 * (A + np.swapaxes(A, 1, 2)), P=P, null=null,
                          limit=np.broadcast_to(model.friction, (K, NUM_WHEELS)).copy())


class _Integrator:
    """Fixed-grid RK4 with exact hand-over events, friction and the energy books."""

    def __init__(self, model: FiniteRollerModel, torques: _Torques, rollers: _Rollers,
                 state: _State) -> None:
        self.model = model
        self.torques = torques
        self.rollers = rollers
        self.state = state
        B = state.nu.shape[0]
        self.friction = np.zeros(B)
        self.impact = np.zeros(B)
        self.boundary_events = np.zeros(B, dtype=int)
        self.has_friction = bool(np.any(model.friction > 0))

    def _psi(self, idx: np.ndarray, st: _State) -> np.ndarray:
        return st.phi + self.rollers.offset[idx]

    def _step_to(self, idx: np.ndarray, st: _State, t0: np.ndarray, h: np.ndarray
                 ) -> tuple[_State, np.ndarray]:
        tq = self.torques
        return _rk4(self.model, self.rollers, idx, st, h, tq.at(t0, idx),
                    tq.at(t0 + 0.5 * h, idx), tq.at(t0 + h, idx))

    def step(self, t_start: float, dt: float, tau_grid: tuple[np.ndarray, ...]) -> None:
        """Advance every vehicle from t_start to t_start + dt."""
        model, rollers, state = self.model, self.rollers, self.state
        B = state.nu.shape[0]
        half = model.half
        all_idx = np.arange(B)
        remaining = np.full(B, dt)
        now = np.full(B, t_start)
        idx = all_idx
        first = True
        for _ in range(_MAX_EVENTS_PER_STEP):
            st = state.take(idx)
            h = remaining[idx]
            if first:
                trial, span = _rk4(model, rollers, idx, st, h, *tau_grid)
                first = False
            else:
                trial, span = self._step_to(idx, st, now[idx], h)
            psi0 = self._psi(idx, st)
            h, trial = self._within_reach(idx, st, now[idx], h, trial, span, psi0)
            psi1 = self._psi(idx, trial)
            # A crossing moves outward: a wheel left a hair outside its new roller's range
            # by the event tolerance, and moving inward, is not one.
            crossed = ((psi1 > half) & (psi1 > psi0)) | ((psi1 < -half) & (psi1 < psi0))
            event = np.any(crossed, axis=1)
            quiet = np.flatnonzero(~event)
            done = idx[quiet]
            if done.size:
                self._commit(done, trial.take(quiet), st.take(quiet), h[quiet])
                remaining[done] -= h[quiet]
                now[done] += h[quiet]
            ev = idx[event]
            if ev.size:
                sel = np.flatnonzero(event)
                h_ev, new = self._locate(ev, st.take(sel), trial.take(sel), now[ev],
                                         h[sel], psi0[sel], psi1[sel], crossed[sel])
                self._commit(ev, new, st.take(sel), h_ev)
                # A wheel that starts the step on a roller end it has just arrived at and
                # crosses it outward within the step turned back over it at once (the
                # locator finds it on the end, where it started): it hands back.
                turned = crossed[sel] & (np.abs(psi0[sel]) >= half - SIMULTANEOUS)
                self._handover(ev, turned)
                now[ev] += h_ev
                remaining[ev] -= h_ev
            finished = remaining[idx] <= 1e-12 * dt
            remaining[idx[finished]] = 0.0
            idx = idx[~finished]
            if idx.size == 0:
                return
        raise SimulationError(
            f"more than {_MAX_EVENTS_PER_STEP} roller hand-overs in the step from "
            f"t = {t_start:.6g} s (vehicles {idx.tolist()}): the contact chatters at a "
            f"roller boundary; try a smaller dt")

    def _accurate(self, idx: np.ndarray, st: _State, end: _State) -> np.ndarray:
        """Whether the RK4 step from ``st`` to ``end`` of vehicles ``idx`` keeps the work-
        energy balance within :data:`STEP_ENERGY_TOLERANCE`, shape (K,) (False where not
        finite). Between events the free rollers' energy is constant, so the balance is
        the motor work minus the change of the carrier's energy."""
        model = self.model
        k0, _ = _kinematics(model, self._psi(idx, st), st.nu)
        k1, _ = _kinematics(model, self._psi(idx, end), end.nu)
        e0 = _carrier_energy(model, st.nu, k0.phidot, k0.omega_c)
        e1 = _carrier_energy(model, end.nu, k1.phidot, k1.omega_c)
        work = end.work - st.work
        scale = e0 + self.rollers.free_energy[idx] + np.abs(work) + _ENERGY_FLOOR
        with np.errstate(invalid="ignore"):
            ok: np.ndarray = np.abs(work - (e1 - e0)) <= STEP_ENERGY_TOLERANCE * scale
        return ok

    def _within_reach(self, idx: np.ndarray, st: _State, t0: np.ndarray, h: np.ndarray,
                      trial: _State, span: np.ndarray, psi0: np.ndarray
                      ) -> tuple[np.ndarray, _State]:
        """The trial steps of vehicles ``idx``, where one looked past
        :attr:`FiniteRollerModel.reach` at a stage point, missed the work-energy balance
        (:meth:`_accurate`) or became non-finite, replaced by a shorter one that does
        neither: (h (K,), trial). Other trials are returned as they are.

        The shorter trial is found by bisection in h: the first within reach that crosses
        a boundary (the event is then located from the same start state, so the run goes
        on as with the full trial); if none does, the longest acceptable one found, taken
        as a partial step.
        """
        reach, half = self.model.reach, self.model.half
        far = np.flatnonzero(~((span <= reach) & self._accurate(idx, st, trial)))
        if far.size == 0:
            return h, trial
        h = h.copy()
        lo, hi = np.zeros(far.size), h[far].copy()
        safe_lo: list[_State | None] = [None] * far.size
        open_ = np.arange(far.size)
        for _ in range(_TRIAL_HALVINGS):
            tau = 0.5 * (lo[open_] + hi[open_])
            rows = far[open_]
            sub, sub_span = self._step_to(idx[rows], st.take(rows), t0[rows], tau)
            p0, p1 = psi0[rows], self._psi(idx[rows], sub)
            crossed = np.any(((p1 > half) & (p1 > p0)) | ((p1 < -half) & (p1 < p0)), axis=1)
            safe = (sub_span <= reach) & self._accurate(idx[rows], st.take(rows), sub)
            hit = safe & crossed
            trial.put(rows[hit], sub.take(np.flatnonzero(hit)))
            h[rows[hit]] = tau[hit]
            below = safe & ~crossed
            lo[open_[below]] = tau[below]
            for j in np.flatnonzero(below):
                safe_lo[open_[j]] = sub.take(np.array([j]))
            hi[open_[~safe]] = tau[~safe]
            open_ = open_[~hit]
            if open_.size == 0:
                return h, trial
        for j in open_:
            kept = safe_lo[j]
            if kept is None:
                raise SimulationError(
                    f"finite-roller model: no trial step keeps the wheel angles within "
                    f"{reach:.6g} rad of a roller middle (vehicles {idx[far[open_]].tolist()});"
                    f" the state diverged")
            trial.put(far[j:j + 1], kept)
            h[far[j]] = lo[j]
        return h, trial

    def _locate(self, ev: np.ndarray, st: _State, end: _State, t0: np.ndarray,
                h_max: np.ndarray, psi0: np.ndarray, psi1: np.ndarray, crossed: np.ndarray
                ) -> tuple[np.ndarray, _State]:
        """Cut the step of vehicles ``ev`` at their first hand-over: (h (K,), state).

        The first wheel to cross is guessed from a linear interpolation of psi over the
        trial step; a cubic Hermite interpolation of psi (with the wheel speeds at both
        ends) refines the guess, and Newton's method in h then puts it on its boundary. If
        another wheel is found past its boundary at that h, it crossed first: aim at it and
        repeat.
        """
        half = self.model.half
        K = ev.size
        rows = np.arange(K)
        sign = np.where(psi1 > 0, 1.0, -1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(crossed, (sign * half - psi0) / (psi1 - psi0), np.inf)
        d0 = _kinematics(self.model, psi0, st.nu)[0].phidot * h_max[:, None]
        d1 = _kinematics(self.model, psi1, end.nu)[0].phidot * h_max[:, None]
        frac = _hermite_root(psi0, psi1, d0, d1, sign * half, frac)
        for _retarget in range(NUM_WHEELS):
            wheel = np.argmin(frac, axis=1)
            bound = sign[rows, wheel] * half
            h = np.clip(frac[rows, wheel], 0.0, 1.0) * h_max
            out = _State(st.nu.copy(), st.pose.copy(), st.phi.copy(), st.work.copy())
            active = np.ones(K, dtype=bool)
            lo, hi = np.zeros(K), h_max.copy()  # the target wheel inside at lo, past at hi
            for _ in range(_NEWTON_ITERATIONS):
                a = np.flatnonzero(active)
                if a.size == 0:
                    break
                trial, _ = self._step_to(ev[a], st.take(a), t0[a], h[a])
                out.put(a, trial)
                psi_a = self._psi(ev[a], trial)
                g = psi_a[np.arange(a.size), wheel[a]] - bound[a]
                kin, _ = _kinematics(self.model, psi_a, trial.nu)
                rate = kin.phidot[np.arange(a.size), wheel[a]]
                conv = np.abs(g) <= EVENT_TOLERANCE
                past_end = np.sign(bound[a]) * g > 0
                lo[a] = np.where(~conv & ~past_end, np.maximum(lo[a], h[a]), lo[a])
                hi[a] = np.where(~conv & past_end, np.minimum(hi[a], h[a]), hi[a])
                with np.errstate(divide="ignore", invalid="ignore"):
                    h_new = np.clip(h[a] - g / rate, 0.0, h_max[a])
                # A Newton step out of the bracket (a wheel moving away from the end it will
                # turn back to, or a non-finite one) bisects instead.
                wild = ~conv & (~np.isfinite(h_new) | (h_new <= lo[a]) | (h_new >= hi[a]))
                h_new = np.where(wild, 0.5 * (lo[a] + hi[a]), h_new)
                h_new = np.where(conv, h[a], h_new)
                stalled = h_new == h[a]
                near = ~conv & ~stalled & ~wild & (np.abs(g) <= TAYLOR_RANGE)
                if np.any(near):
                    # Close enough for one Taylor step from the RK4 result (module doc).
                    sel = np.flatnonzero(near)
                    at, dh = a[sel], h_new[sel] - h[a][sel]
                    here = trial.take(sel)
                    slope = _rhs(self.model, self.rollers, ev[at], here,
                                 self.torques.at(t0[at] + h[at], ev[at]))
                    out.put(at, _axpy(here, dh, slope))
                    conv = conv | near
                h[a] = h_new
                active[a[conv | stalled]] = False
            psi_out = self._psi(ev, out)
            over = np.abs(psi_out) - half
            over[rows, wheel] = -np.inf
            late = np.max(over, axis=1) > SIMULTANEOUS
            if not np.any(late):
                return h, out
            past = late[:, None] & (over > SIMULTANEOUS)
            sign = np.where(past, np.where(psi_out > 0, 1.0, -1.0), sign)
            with np.errstate(divide="ignore", invalid="ignore"):
                guess = (h / h_max)[:, None] * (sign * half - psi0) / (psi_out - psi0)
            frac = np.where(late[:, None], np.where(past, guess, np.inf), frac)
        raise SimulationError("could not order the roller hand-overs of one step "
                              f"(vehicles {ev.tolist()})")

    def _commit(self, idx: np.ndarray, new: _State, old: _State, h: np.ndarray) -> None:
        """Store a finished (sub-)step, with the friction update when there is friction."""
        if self.has_friction:
            psi = self._psi(idx, new)
            kin, _ = _kinematics(self.model, psi, new.nu)
            system = _friction_system(self.model, kin)
            nu_plus, _ = friction_update(_scaled(system, h), new.nu, 1.0)
            before = 0.5 * np.einsum("ki,kij,kj->k", new.nu, kin.M_e, new.nu)
            after = 0.5 * np.einsum("ki,kij,kj->k", nu_plus, kin.M_e, nu_plus)
            self.friction[idx] += before - after
            rest = np.all(old.nu == 0.0, axis=1) & np.all(nu_plus == 0.0, axis=1)
            new = _State(nu_plus, np.where(rest[:, None], old.pose, new.pose),
                         np.where(rest[:, None], old.phi, new.phi), new.work)
        if not np.all(np.abs(new.nu) <= _MAX_SPEED):
            raise SimulationError(f"finite-roller model diverged or became non-finite "
                                  f"(vehicles {idx.tolist()}): nu = {new.nu.tolist()}")
        self.state.put(idx, new)

    def _handover(self, ev: np.ndarray, turned: np.ndarray | None = None) -> None:
        """The inelastic hand-over impulse of vehicles ``ev`` (module doc); where it would
        drive a wheel back across the boundary it came over, the boundary impulse
        (:meth:`_boundary`) instead. ``turned`` (K, 4) marks wheels on a roller end whose
        motion turns back over it at once (they hand over although moving inward)."""
        model, rollers = self.model, self.rollers
        st = self.state.take(ev)
        half = model.half
        psi = self._psi(ev, st)
        kin_old, _ = _kinematics(model, psi, st.nu)
        # A wheel on its boundary hands over when it moves outward; one that has just come
        # back from a boundary impulse moves inward and keeps its roller.
        going = (np.abs(psi) >= half - SIMULTANEOUS) & (psi * kin_old.phidot >= 0)  # (K, 4)
        if turned is not None:
            going |= turned & (np.abs(psi) >= half - SIMULTANEOUS)
        n = rollers.n
        rows, wheels = np.nonzero(going)
        veh = ev[rows]
        direction = np.where(psi[rows, wheels] > 0, 1, -1)
        departing = rollers.contact[veh, wheels].copy()
        rollers.spin[veh, wheels, departing] = kin_old.omega_c[rows, wheels]
        rollers.contact[veh, wheels] = np.mod(departing - direction, n)
        rollers.offset[veh, wheels] -= direction * model.pitch
        rollers.handovers[veh, wheels] += 1
        arriving = rollers.spin[veh, wheels, rollers.contact[veh, wheels]]
        omega_minus = kin_old.omega_c.copy()
        omega_minus[rows, wheels] = arriving
        before = _carrier_energy(model, st.nu, kin_old.phidot, kin_old.omega_c) \
            + rollers.free_energy[ev]
        psi_new = self._psi(ev, st)
        kin_new, _ = _kinematics(model, psi_new, st.nu)
        rhs = (st.nu @ model.M_c.T
               + model.I_s * np.einsum("kij,ki->kj", kin_new.J, kin_old.phidot)
               + model.A * np.einsum("kij,ki->kj", kin_new.Krow, omega_minus))
        nu_plus = np.linalg.solve(kin_new.M_e, rhs[..., None])[..., 0]
        kin_plus, _ = _kinematics(model, psi_new, nu_plus)
        back = np.zeros(going.shape, dtype=bool)
        back[rows, wheels] = kin_plus.phidot[rows, wheels] * direction < 0
        for k in np.flatnonzero(np.any(back, axis=1)):
            nu_plus[k] = self._boundary(ev[k], back[k], psi[k], kin_old, kin_new, int(k), rhs[k])
        psi_end = self._psi(ev, st)
        kin_plus, _ = _kinematics(model, psi_end, nu_plus)
        rollers.refresh(ev, model.A)
        after = _carrier_energy(model, nu_plus, kin_plus.phidot, kin_plus.omega_c) \
            + rollers.free_energy[ev]
        self.impact[ev] += before - after
        self.state.nu[ev] = nu_plus

    def _boundary(self, vehicle: int, back: np.ndarray, psi_old: np.ndarray,
                  kin_old: _Kinematics, kin_new: _Kinematics, row: int, rhs: np.ndarray
                  ) -> np.ndarray:
        """The boundary impulse of one vehicle whose wheels ``back`` (4,) would be driven
        back over the boundary by the hand-over impulse: nu+ (3,).

        Both rollers of such a wheel touch the floor; the perfectly inelastic impulse makes
        the velocity satisfy the no-slip conditions of both (docs/finite_rollers.md): with
        the contact shifted by -+x_c along the axle they agree only at w = 0, so the
        impulse is the metric projection onto w = 0 with both rollers' spins constrained,
        the limit of the alternating single-roller hand-overs. The wheel then rolls on the
        roller its wheel speed J nu+ leads into: the new one, or the old one again (whose
        contact is restored; the new roller leaves with the spin it was given).
        ``rhs`` is the hand-over's generalized momentum (3,) with the new rows.
        """
        model, rollers = self.model, self.rollers
        A = model.A
        Kn, Ko = kin_new.Krow[row], kin_old.Krow[row]  # (4, 3)
        M = kin_new.M_e[row].copy()
        total = rhs.copy()
        for i in np.flatnonzero(back):
            M += A * np.outer(Ko[i], Ko[i])
            total += A * Ko[i] * kin_old.omega_c[row, i]
        nu_plus = np.zeros(3)
        nu_plus[:2] = np.linalg.solve(M[:2, :2], total[:2])
        for i in np.flatnonzero(back):
            direction = 1 if psi_old[i] > 0 else -1
            phidot = float(kin_new.J[row, i] @ nu_plus)
            arrived = rollers.contact[vehicle, i]
            departed = (arrived + direction) % rollers.n
            if phidot * direction >= 0:  # on over the boundary onto the new roller
                rollers.spin[vehicle, i, departed] = float(Ko[i] @ nu_plus)
            else:  # back onto the old roller
                rollers.spin[vehicle, i, arrived] = float(Kn[i] @ nu_plus)
                rollers.contact[vehicle, i] = departed
                rollers.offset[vehicle, i] += direction * model.pitch
                rollers.handovers[vehicle, i] -= 1
            self.boundary_events[vehicle] += 1
        return nu_plus

def _hermite_root(p0: np.ndarray, p1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
                  target: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """Root in [0, 1] of the cubic Hermite interpolant of (p0, d0), (p1, d1) = target, by
    Newton's method from ``guess`` (inf entries stay inf)."""
    x = np.where(np.isfinite(guess), np.clip(guess, 0.0, 1.0), 0.5)
    for _ in range(4):
        x2, x3 = x * x, x * x * x
        val = ((2 * x3 - 3 * x2 + 1) * p0 + (x3 - 2 * x2 + x) * d0
               + (-2 * x3 + 3 * x2) * p1 + (x3 - x2) * d1 - target)
        der = ((6 * x2 - 6 * x) * (p0 - p1) + (3 * x2 - 4 * x + 1) * d0
               + (3 * x2 - 2 * x) * d1)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.clip(np.where(der != 0, x - val / der, x), 0.0, 1.0)
    return np.where(np.isfinite(guess), x, np.inf)


def _scaled(system: FrictionSystem, h: np.ndarray) -> FrictionSystem:
    """The friction system with its limits times the per-vehicle step h (K,)."""
    return dataclasses.replace(system, limit=system.limit * h[:, None])


def _step_count(t_end: float, dt: float, decimation: int) -> int:
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= MAX_DT):
        raise ParameterError("dt", dt, f"must lie in (0, {MAX_DT:g}] s")
    return step_count(t_end, dt, decimation)


DEFAULT_DT = 4e-3
"""Default grid step [s]: final speeds of 2 s Table 2 runs at 0.5 N m agree with 0.5 ms to
about 2e-6 relative (the scheme is fourth order; hand-overs cut steps exactly), far below the
0.3 % the comparisons resolve; most of a run's cost is then its hand-overs."""

MAX_DT = 0.01
"""Largest accepted step [s]: a roller passage at 1 m/s takes about 35 ms at n = 12."""


class _Recorder:
    """Samples of the run at every ``decimation``-th grid time."""

    def __init__(self, B: int, T: int) -> None:
        self.k = 0
        self.t = np.empty(T)
        self.q = np.empty((B, T, 3))
        self.nu = np.empty((B, T, 3))
        self.phi = np.empty((B, T, NUM_WHEELS))
        self.phidot = np.empty((B, T, NUM_WHEELS))
        self.tau = np.empty((B, T, NUM_WHEELS))
        self.books = {name: np.empty((B, T)) for name in (
            "work", "kinetic_chassis", "kinetic_wheels", "kinetic_rollers", "friction",
            "impact")}

    def record(self, time: float, integ: _Integrator, tau: np.ndarray) -> None:
        model, st, rollers = integ.model, integ.state, integ.rollers
        k = self.k
        psi = st.phi + rollers.offset
        kin, _ = _kinematics(model, psi, st.nu)
        self.t[k] = time
        self.q[:, k] = st.pose
        self.nu[:, k] = st.nu
        self.phi[:, k] = st.phi
        self.phidot[:, k] = kin.phidot
        self.tau[:, k] = tau
        chassis = 0.5 * np.einsum("ki,ij,kj->k", st.nu, model.M_chassis, st.nu)
        carrier = (0.5 * np.einsum("ki,ij,kj->k", st.nu, model.M_c, st.nu)
                   + 0.5 * model.I_s * np.sum(kin.phidot ** 2, axis=1))
        b = self.books
        b["work"][:, k] = st.work
        b["kinetic_chassis"][:, k] = chassis
        b["kinetic_wheels"][:, k] = carrier - chassis
        b["kinetic_rollers"][:, k] = (0.5 * model.A * np.sum(kin.omega_c ** 2, axis=1)
                                      + rollers.free_energy)
        b["friction"][:, k] = integ.friction
        b["impact"][:, k] = integ.impact
        self.k += 1


def simulate_finite_rollers(
    params: VehicleParams = VehicleParams(),  # noqa: B008
    torque: TorqueInput = None,
    *,
    t_end: float,
    dt: float = DEFAULT_DT,
    q0: npt.ArrayLike | None = None,
    qdot0: npt.ArrayLike | None = None,
    phi0: npt.ArrayLike | None = None,
    phases: npt.ArrayLike | None = None,
    roller_spin: RollerSpinStart = RollerSpinStart.CONTACT_RATE,
    decimation: int = 1,
    batch: int | None = None,
    squeeze: bool = False,
) -> FiniteRollerRun:
    """Integrate the rigid finite-roller model (module doc) for a batch of B vehicles.

    The vehicles share ``params``; torques, initial states and roller phases may differ
    (length B or 1, broadcast).

    Args:
      params: The vehicle: roller count ``n_rollers``, roller mass ``m_roller`` and profile
        (``gamma``, ``rho_mid``), masses and friction.
      torque: Wheel torques, any input :func:`analytic.simulate` takes: a
        :class:`TorqueProfile`, a callable t -> (4,) or (B, 4), a constant (4,) or (B, 4)
        [N m], or None.
      t_end: Duration, a whole number of steps [s].
      dt: Grid step [s], in (0, :data:`MAX_DT`]; hand-overs cut steps exactly.
      q0: Initial pose (x, y, theta), (3,) or (B, 3).
      qdot0: Initial inertial velocity (xdot, ydot, thetadot), (3,) or (B, 3); the wheel
        and contact-roller speeds follow from the rolling constraints.
      phi0: Initial wheel angles, (4,) or (B, 4) [rad].
      phases: Roller-ring phases per wheel (the wheel angle of roller 0 from the bottom at
        phi = 0, as ``mecanum_mj.geometry.roller_phases``), (4,) or (B, 4) [rad]; default 0
        (in phase, a roller middle at the bottom at phi = 0).
      roller_spin: Initial spin of the rollers off the floor (:class:`RollerSpinStart`).
      decimation: Record every ``decimation``-th step.
      batch: Force B copies.
      squeeze: With B = 1, return arrays without the batch axis.

    Returns:
      A :class:`FiniteRollerRun` with T = t_end / (dt decimation) + 1 samples.

    Raises:
      ParameterError: invalid input, naming it, its value and the valid range.
      SimulationError: the state diverged, or hand-overs chattered.
    """
    n_steps = _step_count(t_end, dt, decimation)  # the step bound before any work
    model = finite_roller_model(params)
    if not isinstance(roller_spin, RollerSpinStart):
        raise ParameterError("roller_spin", roller_spin,
                             f"must be one of {', '.join(str(m) for m in RollerSpinStart)}")
    q0a = batch_vectors("q0", q0, 3)
    qd0a = batch_vectors("qdot0", qdot0, 3)
    phi0a = batch_vectors("phi0", phi0, NUM_WHEELS)
    ph = check_roller_phases(params, np.zeros(NUM_WHEELS) if phases is None else phases)
    forcing = Forcing(torque)
    B = broadcast_batch({"q0": q0a.shape[0] if q0a.ndim == 2 else None,
                     "qdot0": qd0a.shape[0] if qd0a.ndim == 2 else None,
                     "phi0": phi0a.shape[0] if phi0a.ndim == 2 else None,
                     "phases": ph.shape[0] if ph.ndim == 2 else None,
                     "torque": forcing.batch}, batch)
    if squeeze and B != 1:
        raise ParameterError("squeeze", squeeze, f"needs a single vehicle (batch is {B})")
    q0a = np.array(np.broadcast_to(q0a, (B, 3)))
    qd0a = np.broadcast_to(qd0a, (B, 3))
    phi0a = np.array(np.broadcast_to(phi0a, (B, NUM_WHEELS)))
    ph = np.broadcast_to(ph, (B, NUM_WHEELS))
    integ = _start(model, q0a, qd0a, phi0a, ph, roller_spin, forcing)
    times = np.empty(2 * n_steps + 1)
    times[0::2] = np.arange(n_steps + 1) * dt
    times[1::2] = (np.arange(n_steps) + 0.5) * dt
    table = forcing.torques(times)  # (2 N + 1, 4, Bt)
    table = np.ascontiguousarray(np.broadcast_to(np.moveaxis(table, 2, 0),
                                                 (B, *table.shape[:2])).transpose(1, 0, 2))
    rec = _Recorder(B, n_steps // decimation + 1)
    rec.record(0.0, integ, table[0])
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(n_steps):
            integ.step(step * dt, dt, (table[2 * step], table[2 * step + 1],
                                       table[2 * step + 2]))
            if (step + 1) % decimation == 0:
                rec.record((step + 1) * dt, integ, table[2 * step + 2])
    return _run(rec, integ, model, B, float(dt), squeeze)


def _start(model: FiniteRollerModel, q0: np.ndarray, qdot0: np.ndarray, phi0: np.ndarray,
           phases: np.ndarray, roller_spin: RollerSpinStart, forcing: Forcing) -> _Integrator:
    """The integrator of B vehicles at poses q0 (B, 3), inertial velocities qdot0 (B, 3),
    wheel angles phi0 (B, 4) and roller phases (B, 4), the rollers off the floor spinning as
    ``roller_spin`` says, under ``forcing``."""
    B = q0.shape[0]
    c, s = np.cos(q0[:, 2]), np.sin(q0[:, 2])
    nu0 = np.stack([c * qdot0[:, 0] + s * qdot0[:, 1], -s * qdot0[:, 0] + c * qdot0[:, 1],
                    qdot0[:, 2]], axis=-1)
    rollers = _Rollers(model, phases, phi0)
    if roller_spin is RollerSpinStart.CONTACT_RATE:
        kin, _ = _kinematics(model, phi0 + rollers.offset, nu0)
        rollers.spin[:] = kin.omega_c[:, :, None]
    elif roller_spin is RollerSpinStart.HUB:
        psi0 = phi0 + rollers.offset
        kin, _ = _kinematics(model, psi0, nu0)
        rel = np.mod(np.arange(rollers.n)[None, None, :] - rollers.contact[:, :, None],
                     rollers.n)
        psi_k = psi0[:, :, None] + model.pitch * rel  # as the free sums of _Rollers count
        g = model.params.gamma
        rollers.spin[:] = (math.cos(g) * kin.phidot[:, :, None]
                           + model.handedness[None, :, None] * math.sin(g) * np.sin(psi_k)
                           * nu0[:, 2, None, None])
    rollers.refresh(np.arange(B), model.A)
    state = _State(nu0.copy(), q0.copy(), phi0.copy(), np.zeros(B))
    return _Integrator(model, _Torques(forcing, B), rollers, state)


class FiniteRollerPlant:
    """One finite-roller vehicle advanced step by step under held wheel torques (a
    zero-order hold): the model of :func:`simulate_finite_rollers` for a closed loop, whose
    torques depend on the state.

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
        self._held = np.zeros(NUM_WHEELS)
        self._forcing = Forcing(lambda t: self._held)
        self.reset(np.zeros(3), np.zeros(3))

    def reset(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Put the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0, its
        wheel angles 0."""
        q = batch_vectors("q0", q0, 3).reshape(1, 3).astype(float)
        qd = batch_vectors("qdot0", qdot0, 3).reshape(1, 3).astype(float)
        self._integ = _start(self.model, q, qd, np.zeros((1, NUM_WHEELS)), self._phases,
                             self._roller_spin, self._forcing)
        self.t = 0.0

    def advance(self, tau: npt.ArrayLike, steps: int) -> None:
        """Hold wheel torques ``tau`` (4,) [N m] for ``steps`` steps of ``dt``."""
        if not is_integer(steps) or steps < 0:
            raise ParameterError("steps", steps, "must be an integer >= 0")
        check_steps("steps", steps, steps * self.dt, self.dt)
        held = np.asarray(tau, dtype=float)
        if held.shape != (NUM_WHEELS,) or not np.all(np.isfinite(held)):
            raise ParameterError("tau", held, f"must be {NUM_WHEELS} finite torques [N m]")
        self._held = held.copy()
        grid = np.broadcast_to(held, (1, NUM_WHEELS))
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(int(steps)):
                self._integ.step(self.t, self.dt, (grid, grid, grid))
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
        kin, _ = _kinematics(self.model, st.phi + self._integ.rollers.offset, st.nu)
        return st.phi[0].copy(), kin.phidot[0].copy()


def _run(rec: _Recorder, integ: _Integrator, model: FiniteRollerModel, B: int, dt: float,
         squeeze: bool) -> FiniteRollerRun:
    th = rec.q[..., 2]
    c, s = np.cos(th), np.sin(th)
    u, v = rec.nu[..., 0], rec.nu[..., 1]
    qdot = np.stack([c * u - s * v, s * u + c * v, rec.nu[..., 2]], axis=-1)
    arrays: dict[str, Any] = {"q": rec.q, "qdot": qdot, "nu": rec.nu, "phi": rec.phi,
                              "phidot": rec.phidot, "tau": rec.tau}
    books = dict(rec.books)
    rollers = integ.rollers
    final = _kinematics(model, integ.state.phi + rollers.offset, integ.state.nu)[0]
    spin = rollers.spin.copy()
    b_idx = np.arange(B)[:, None]
    spin[b_idx, np.arange(NUM_WHEELS)[None, :], rollers.contact] = final.omega_c
    contact, handovers = rollers.contact.copy(), rollers.handovers.copy()
    boundary = integ.boundary_events.copy()
    if squeeze:
        arrays = {k: a[0] for k, a in arrays.items()}
        books = {k: a[0] for k, a in books.items()}
        spin, contact, handovers, boundary = spin[0], contact[0], handovers[0], boundary[0]
    traj = Trajectory(t=rec.t, **arrays, forms=(LIMIT_FORM,) * B,
                      params=(model.params,) * B, dt=dt)
    return FiniteRollerRun(trajectory=traj, energy=EnergyBooks(**books), roller_spin=spin,
                           contact_roller=contact, handovers=handovers,
                           boundary_impulses=boundary, model=model)
