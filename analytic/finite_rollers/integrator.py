"""One grid step of the finite-roller model per vehicle, compiled: trial RK4, hand-over
events located in wheel angle, impulses, boundary projections and axle friction; the
run loop over grid steps and samples; and :class:`Integrator`, its batch driver."""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np

from analytic.core.errors import SimulationError
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.dynamics import (
    NU,
    RHS_WORK,
    RK4_WORK,
    STATE_SIZE,
    WORK,
    Rollers,
    State,
    Torques,
    TorqueSource,
    carrier_energy_of,
    clip,
    copy_into,
    nanmax,
    refresh_vehicle,
    rhs_vehicle,
    rk4_vehicle,
    row_views,
    rows,
    solve3,
    torque_at,
)
from analytic.finite_rollers.friction import ACTIVE_SETS, FRICTION_OK, friction_vehicle
from analytic.finite_rollers.jit import compiled, internal
from analytic.finite_rollers.model import KernelModel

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

STEP_ENERGY_TOLERANCE = 1e-4
"""Largest work-energy error of one RK4 step, relative to the vehicle's kinetic energy plus
the step's work, before the step is shortened like one past the reach. Runs the step
resolves err far less per step (2 s Table 2 runs at n = 12 close their books to ~1e-6 of
the work over 500 steps), so they do not meet it; few, heavy rollers at 2 N m do, whose
wheels turn half a roller a step (at n = 3 the fixed step otherwise diverges)."""

ENERGY_FLOOR = 1e-9
"""Energy [J] added to the scale of :data:`STEP_ENERGY_TOLERANCE`, for a vehicle at rest."""

TRIAL_HALVINGS = 40
"""Cap on bisections of a trial step that looks past :attr:`KernelModel.reach`."""

NEWTON_ITERATIONS = 60
"""Cap on Newton iterations per event (3 to 4 reach the tolerance; bisections, where a
Newton step leaves the bracket, take up to about 40 more)."""
MAX_EVENTS_PER_STEP = 64
"""Hand-overs allowed in one step before the run counts as chattering."""
MAX_SUB_STEPS = 4096
"""Sub-steps (to events, or shortened by the work-energy tolerance) allowed in one step
before the run counts as unresolvable: a step of 4 ms then still resolves 1 us."""
MAX_SPEED = 1e6
"""|u|, |v| [m/s] or |w| [rad/s] beyond which a run counts as diverged."""



CALL_WORK = 8192
"""Vehicle-steps per call of the compiled loop: compiled code does not see signals, so a
run returns to Python this often and Ctrl-C or SIGTERM is handled within about 0.1 s (a
vehicle-step costs ~10 us); the call itself costs ~0.1 ms."""

SUB_STEP_WORK = RK4_WORK + 4 * NUM_WHEELS
"""Floats of scratch one RK4 sub-step with its checks uses: RK4's, then three torques and
four wheel speeds."""
STEP_WORK = SUB_STEP_WORK + 3 * STATE_SIZE + 2 * NUM_WHEELS
"""Floats of scratch one grid step uses: a sub-step's, then :func:`step_views`."""


class Status(enum.IntEnum):
    """Outcomes of a compiled step."""

    OK = 0
    NEED_TORQUE = 1
    """An exact torque source lacks a time; it is in ``info``; the step is to be repeated."""
    CHATTER = 2
    NO_TRIAL = 3
    UNORDERED = 4
    DIVERGED = 5
    FRICTION = 6
    """No consistent stick/slip state; the KKT violation is in ``info``."""
    SUB_STEPS = 7
    """More than :data:`MAX_SUB_STEPS` sub-steps in one step."""


class VehicleArrays(NamedTuple):
    """The mutable per-vehicle arrays of a batch of B vehicles, as the compiled step takes
    them (:class:`State`, :class:`Rollers` and the integrator's books).

    Attributes:
      y: States (B, STATE_SIZE).
      offset, contact, spin, free_cos, free_sin, free_energy, handovers: As
        :class:`Rollers`.
      friction: Axle friction dissipation so far, (B,) [J].
      impact: Hand-over losses so far, (B,) [J].
      boundary: Boundary impulses so far, (B,).
      info: The time an exact torque source lacks [s], or a failed friction update's KKT
        violation, (B,).
    """

    y: np.ndarray
    offset: np.ndarray
    contact: np.ndarray
    spin: np.ndarray
    free_cos: np.ndarray
    free_sin: np.ndarray
    free_energy: np.ndarray
    handovers: np.ndarray
    friction: np.ndarray
    impact: np.ndarray
    boundary: np.ndarray
    info: np.ndarray


class Samples(NamedTuple):
    """Recorded samples of B vehicles at T times, as the compiled recorder fills them.

    Attributes:
      q, nu: (B, T, 3). phi, phidot, tau: (B, T, 4). The books (B, T) each
      (:class:`analytic.finite_rollers.run.EnergyBooks`).
    """

    q: np.ndarray
    nu: np.ndarray
    phi: np.ndarray
    phidot: np.ndarray
    tau: np.ndarray
    work: np.ndarray
    kinetic_chassis: np.ndarray
    kinetic_wheels: np.ndarray
    kinetic_rollers: np.ndarray
    friction: np.ndarray
    impact: np.ndarray


# ------------------------------------------------------------------ compiled pieces


@internal
def _psi(V: VehicleArrays, b: int, y: np.ndarray, psi: np.ndarray) -> None:
    for i in range(NUM_WHEELS):
        psi[i] = y[6 + i] + V.offset[b, i]


@internal
def _phidot(m: KernelModel, V: VehicleArrays, b: int, y: np.ndarray, out: np.ndarray,
            work: np.ndarray) -> float:
    """Wheel speeds (4,) of state y into ``out``; returns its carrier energy [J]."""
    psi, J, Kr, _, omega_c, M_e, dJ, dK = row_views(work)
    _psi(V, b, y, psi)
    rows(m, psi, y[NU], J, Kr, out, omega_c, M_e, dJ, dK)
    return carrier_energy_of(m, y[NU], out, omega_c)


@internal
def _step_to(m: KernelModel, src: TorqueSource, col: int, V: VehicleArrays, b: int,
             y: np.ndarray, t0: float, h: float, end: np.ndarray, work: np.ndarray
             ) -> tuple[bool, float]:
    """RK4 from y at t0 over h into ``end`` with the source's torques: (found the
    torques, span of :func:`rk4_vehicle`)."""
    tau0 = work[RK4_WORK:RK4_WORK + NUM_WHEELS]
    tau_mid = work[RK4_WORK + NUM_WHEELS:RK4_WORK + 2 * NUM_WHEELS]
    tau1 = work[RK4_WORK + 2 * NUM_WHEELS:RK4_WORK + 3 * NUM_WHEELS]
    for t, out in ((t0, tau0), (t0 + 0.5 * h, tau_mid), (t0 + h, tau1)):
        if not torque_at(src, col, t, out):
            V.info[b] = t
            return False, 0.0
    span = rk4_vehicle(m, V.offset[b], V.free_cos[b], V.free_sin[b], y, h, tau0, tau_mid,
                       tau1, end, work)
    return True, span


@internal
def _crossed(half: float, psi0: np.ndarray, psi1: np.ndarray, out: np.ndarray) -> bool:
    """Which wheels crossed a roller end outward from psi0 to psi1 (into ``out``), any."""
    anyone = False
    for i in range(NUM_WHEELS):
        out[i] = (psi1[i] > half and psi1[i] > psi0[i]) or (
            psi1[i] < -half and psi1[i] < psi0[i])
        anyone = anyone or out[i]
    return anyone


@internal
def _accurate(m: KernelModel, V: VehicleArrays, b: int, st: np.ndarray, end: np.ndarray,
              work: np.ndarray) -> bool:
    """Whether the RK4 step from st to end keeps the work-energy balance within
    :data:`STEP_ENERGY_TOLERANCE` (False where not finite). Between events the free
    rollers' energy is constant, so the balance is the motor work minus the change of the
    carrier's energy."""
    scratch = work[RK4_WORK + 3 * NUM_WHEELS:SUB_STEP_WORK]
    e0 = _phidot(m, V, b, st, scratch, work)
    e1 = _phidot(m, V, b, end, scratch, work)
    work = end[WORK] - st[WORK]
    scale = e0 + V.free_energy[b] + abs(work) + ENERGY_FLOOR
    return abs(work - (e1 - e0)) <= STEP_ENERGY_TOLERANCE * scale


@internal
def _within_reach(m: KernelModel, src: TorqueSource, col: int, V: VehicleArrays, b: int,
                  st: np.ndarray, t0: float, h: float, trial: np.ndarray, span: float,
                  psi0: np.ndarray, work: np.ndarray) -> tuple[int, float]:
    """The trial step, where it looked past :attr:`KernelModel.reach` at a stage point,
    missed the work-energy balance (:func:`_accurate`) or became non-finite, replaced by a
    shorter one that does neither: (status, h), ``trial`` updated in place.

    The shorter trial is found by bisection in h: the first within reach that crosses a
    boundary (the event is then located from the same start state, so the run goes on as
    with the full trial); if none does, the longest acceptable one found, taken as a
    partial step.
    """
    if span <= m.reach and _accurate(m, V, b, st, trial, work):
        return Status.OK, h
    lo, hi = 0.0, h
    safe_lo = np.empty(STATE_SIZE)
    have_safe = False
    sub = np.empty(STATE_SIZE)
    p1 = np.empty(NUM_WHEELS)
    crossed = np.empty(NUM_WHEELS, dtype=np.bool_)
    for _ in range(TRIAL_HALVINGS):
        tau = 0.5 * (lo + hi)
        found, sub_span = _step_to(m, src, col, V, b, st, t0, tau, sub, work)
        if not found:
            return Status.NEED_TORQUE, h
        _psi(V, b, sub, p1)
        anyone = _crossed(m.half, psi0, p1, crossed)
        safe = sub_span <= m.reach and _accurate(m, V, b, st, sub, work)
        if safe and anyone:
            copy_into(trial, sub)
            return Status.OK, tau
        if safe:
            lo = tau
            copy_into(safe_lo, sub)
            have_safe = True
        else:
            hi = tau
    if not have_safe:
        return Status.NO_TRIAL, h
    copy_into(trial, safe_lo)
    return Status.OK, lo


@internal
def hermite_root(p0: float, p1: float, d0: float, d1: float, target: float,
                 guess: float) -> float:
    """Root in [0, 1] of the cubic Hermite interpolant of (p0, d0), (p1, d1) = target, by
    Newton's method from ``guess`` (a non-finite guess gives inf)."""
    if not np.isfinite(guess):
        return np.inf
    x = clip(guess, 0.0, 1.0)
    for _ in range(4):
        x2, x3 = x * x, x * x * x
        val = ((2 * x3 - 3 * x2 + 1) * p0 + (x3 - 2 * x2 + x) * d0
               + (-2 * x3 + 3 * x2) * p1 + (x3 - x2) * d1 - target)
        der = ((6 * x2 - 6 * x) * (p0 - p1) + (3 * x2 - 4 * x + 1) * d0
               + (3 * x2 - 2 * x) * d1)
        if der != 0:
            x = x - val / der
        x = clip(x, 0.0, 1.0)
    return x


@internal
def _locate(m: KernelModel, src: TorqueSource, col: int, V: VehicleArrays, b: int,
            st: np.ndarray, end: np.ndarray, t0: float, h_max: float, psi0: np.ndarray,
            psi1: np.ndarray, crossed: np.ndarray, out: np.ndarray, work: np.ndarray
            ) -> tuple[int, float]:
    """Cut the step at its first hand-over: (status, h), the state at h into ``out``.

    The first wheel to cross is guessed from a linear interpolation of psi over the trial
    step; a cubic Hermite interpolation of psi (with the wheel speeds at both ends) refines
    the guess, and Newton's method in h then puts it on its boundary (bisecting where a
    Newton step leaves the bracket, closing the last miss below :data:`TAYLOR_RANGE` with
    one Taylor step). If another wheel is found past its boundary at that h, it crossed
    first: aim at it and repeat.
    """
    half = m.half
    sign, frac = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS)
    d0, d1 = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS)
    _phidot(m, V, b, st, d0, work)
    _phidot(m, V, b, end, d1, work)
    for i in range(NUM_WHEELS):
        sign[i] = 1.0 if psi1[i] > 0 else -1.0
        lin = (sign[i] * half - psi0[i]) / (psi1[i] - psi0[i]) if crossed[i] else np.inf
        frac[i] = hermite_root(psi0[i], psi1[i], d0[i] * h_max, d1[i] * h_max,
                               sign[i] * half, lin)
    trial = np.empty(STATE_SIZE)
    slope = np.empty(STATE_SIZE)
    psi_a = np.empty(NUM_WHEELS)
    rate = np.empty(NUM_WHEELS)
    tau = np.empty(NUM_WHEELS)
    for _retarget in range(NUM_WHEELS):
        wheel = np.argmin(frac)
        bound = sign[wheel] * half
        h = clip(frac[wheel], 0.0, 1.0) * h_max
        copy_into(out, st)
        lo, hi = 0.0, h_max  # the target wheel inside at lo, past at hi
        for _ in range(NEWTON_ITERATIONS):
            found, _span = _step_to(m, src, col, V, b, st, t0, h, trial, work)
            if not found:
                return Status.NEED_TORQUE, h
            copy_into(out, trial)
            _psi(V, b, trial, psi_a)
            g = psi_a[wheel] - bound
            _phidot(m, V, b, trial, rate, work)
            conv = abs(g) <= EVENT_TOLERANCE
            past_end = np.sign(bound) * g > 0
            if not conv and not past_end:
                lo = nanmax(lo, h)
            if not conv and past_end:
                hi = -nanmax(-hi, -h)
            h_new = clip(h - g / rate[wheel], 0.0, h_max)
            # A Newton step out of the bracket (a wheel moving away from the end it will
            # turn back to, or a non-finite one) bisects instead.
            wild = not conv and (not np.isfinite(h_new) or h_new <= lo or h_new >= hi)
            if wild:
                h_new = 0.5 * (lo + hi)
            if conv:
                h_new = h
            stalled = h_new == h
            if not conv and not stalled and not wild and abs(g) <= TAYLOR_RANGE:
                # Close enough for one Taylor step from the RK4 result (module doc).
                if not torque_at(src, col, t0 + h, tau):
                    V.info[b] = t0 + h
                    return Status.NEED_TORQUE, h
                rhs_vehicle(m, V.offset[b], V.free_cos[b], V.free_sin[b], trial, tau, slope,
                            work)
                dh = h_new - h
                for j in range(STATE_SIZE):
                    out[j] = trial[j] + dh * slope[j]
                conv = True
            h = h_new
            if conv or stalled:
                break
        _psi(V, b, out, psi_a)
        late = -np.inf
        for i in range(NUM_WHEELS):
            if i != wheel:
                late = nanmax(late, abs(psi_a[i]) - half)
        if not late > SIMULTANEOUS:
            return Status.OK, h
        for i in range(NUM_WHEELS):
            past = i != wheel and abs(psi_a[i]) - half > SIMULTANEOUS
            if past:
                sign[i] = 1.0 if psi_a[i] > 0 else -1.0
                frac[i] = (h / h_max) * (sign[i] * half - psi0[i]) / (psi_a[i] - psi0[i])
            else:
                frac[i] = np.inf
    return Status.UNORDERED, 0.0


@internal
def _commit(m: KernelModel, V: VehicleArrays, b: int, new: np.ndarray, old: np.ndarray,
            h: float, has_friction: bool, active_sets: np.ndarray) -> int:
    """Store a finished (sub-)step, with the friction update when there is friction."""
    if has_friction:
        psi = np.empty(NUM_WHEELS)
        _psi(V, b, new, psi)
        J, Kr = np.empty((NUM_WHEELS, 3)), np.empty((NUM_WHEELS, 3))
        phidot, omega_c, M_e = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS), np.empty((3, 3))
        dJ, dK = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS)
        rows(m, psi, new[NU], J, Kr, phidot, omega_c, M_e, dJ, dK)
        nu_plus = np.empty(3)
        status, violation = friction_vehicle(J, M_e, m.friction * h, new[NU].copy(), nu_plus,
                                             active_sets)
        if status != FRICTION_OK:
            V.info[b] = violation
            return Status.FRICTION
        nu_f = new[NU]
        before = 0.0
        after = 0.0
        for a in range(3):
            for c in range(3):
                before += nu_f[a] * M_e[a, c] * nu_f[c]
                after += nu_plus[a] * M_e[a, c] * nu_plus[c]
        V.friction[b] += 0.5 * before - 0.5 * after
        rest = True
        for a in range(3):
            rest = rest and old[a] == 0.0 and nu_plus[a] == 0.0
        for a in range(3):
            new[a] = nu_plus[a]
        if rest:
            for j in range(3, WORK):
                new[j] = old[j]
    copy_into(V.y[b], new)
    for a in range(3):
        if not abs(new[a]) <= MAX_SPEED:
            return Status.DIVERGED
    return Status.OK


@compiled
def handover_vehicle(m: KernelModel, V: VehicleArrays, b: int, turned: np.ndarray) -> None:
    """The inelastic hand-over impulse of one vehicle (``docs/finite_rollers.md``); where
    it would drive a wheel back across the boundary it came over, the boundary impulse
    (:func:`_boundary`) instead. ``turned`` (4,) marks wheels on a roller end whose motion
    turns back over it at once (they hand over although moving inward)."""
    half, n = m.half, V.spin.shape[2]
    y = V.y[b]
    nu = y[NU].copy()
    psi = np.empty(NUM_WHEELS)
    _psi(V, b, y, psi)
    J_o, K_o = np.empty((NUM_WHEELS, 3)), np.empty((NUM_WHEELS, 3))
    phidot_o, omega_o, M_o = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS), np.empty((3, 3))
    dJ, dK = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS)
    rows(m, psi, nu, J_o, K_o, phidot_o, omega_o, M_o, dJ, dK)
    # A wheel on its boundary hands over when it moves outward; one that has just come
    # back from a boundary impulse moves inward and keeps its roller.
    going = np.empty(NUM_WHEELS, dtype=np.bool_)
    direction = np.zeros(NUM_WHEELS, dtype=np.int64)
    omega_minus = omega_o.copy()
    for i in range(NUM_WHEELS):
        on_end = abs(psi[i]) >= half - SIMULTANEOUS
        going[i] = on_end and (psi[i] * phidot_o[i] >= 0 or turned[i])
        if going[i]:
            direction[i] = 1 if psi[i] > 0 else -1
            departing = V.contact[b, i]
            V.spin[b, i, departing] = omega_o[i]
            V.contact[b, i] = (departing - direction[i]) % n
            V.offset[b, i] -= direction[i] * m.pitch
            V.handovers[b, i] += 1
            omega_minus[i] = V.spin[b, i, V.contact[b, i]]
    before = carrier_energy_of(m, nu, phidot_o, omega_o) + V.free_energy[b]
    psi_new = np.empty(NUM_WHEELS)
    _psi(V, b, y, psi_new)
    J_n, K_n = np.empty((NUM_WHEELS, 3)), np.empty((NUM_WHEELS, 3))
    phidot_n, omega_n, M_n = np.empty(NUM_WHEELS), np.empty(NUM_WHEELS), np.empty((3, 3))
    rows(m, psi_new, nu, J_n, K_n, phidot_n, omega_n, M_n, dJ, dK)
    momentum = np.empty(3)
    for a in range(3):
        acc = m.M_c[a, 0] * nu[0] + m.M_c[a, 1] * nu[1] + m.M_c[a, 2] * nu[2]
        jj = 0.0
        kk = 0.0
        for i in range(NUM_WHEELS):
            jj += J_n[i, a] * phidot_o[i]
            kk += K_n[i, a] * omega_minus[i]
        momentum[a] = acc + m.I_s * jj + m.A * kk
    nu_plus = np.empty(3)
    solve3(M_n, momentum, nu_plus)
    back = np.zeros(NUM_WHEELS, dtype=np.bool_)
    any_back = False
    for i in range(NUM_WHEELS):
        if going[i]:
            phidot_plus = J_n[i, 0] * nu_plus[0] + J_n[i, 1] * nu_plus[1] + J_n[i, 2] * nu_plus[2]
            back[i] = phidot_plus * direction[i] < 0
            any_back = any_back or back[i]
    if any_back:
        _boundary(m, V, b, back, psi, J_n, K_n, K_o, omega_o, M_n, momentum, nu_plus)
    psi_end = np.empty(NUM_WHEELS)
    _psi(V, b, y, psi_end)
    rows(m, psi_end, nu_plus, J_n, K_n, phidot_n, omega_n, M_n, dJ, dK)
    V.free_energy[b] = refresh_vehicle(m, V.contact[b], V.spin[b], V.free_cos[b],
                                       V.free_sin[b])
    after = carrier_energy_of(m, nu_plus, phidot_n, omega_n) + V.free_energy[b]
    V.impact[b] += before - after
    for a in range(3):
        y[a] = nu_plus[a]


@internal
def _boundary(m: KernelModel, V: VehicleArrays, b: int, back: np.ndarray,
              psi_old: np.ndarray, J_n: np.ndarray, K_n: np.ndarray, K_o: np.ndarray,
              omega_o: np.ndarray, M_n: np.ndarray, momentum: np.ndarray,
              nu_plus: np.ndarray) -> None:
    """The boundary impulse of one vehicle whose wheels ``back`` (4,) would be driven back
    over the boundary by the hand-over impulse: nu+ (3,) into ``nu_plus``.

    Both rollers of such a wheel touch the floor; the perfectly inelastic impulse makes
    the velocity satisfy the no-slip conditions of both (``docs/finite_rollers.md``): with
    the contact shifted by -+x_c along the axle they agree only at w = 0, so the impulse is
    the metric projection onto w = 0 with both rollers' spins constrained, the limit of the
    alternating single-roller hand-overs. The wheel then rolls on the roller its wheel
    speed J nu+ leads into: the new one, or the old one again (whose contact is restored;
    the new roller leaves with the spin it was given). ``momentum`` is the hand-over's
    generalized momentum (3,) with the new rows J_n, K_n; K_o, omega_o the old rows.
    """
    A, n = m.A, V.spin.shape[2]
    M = M_n.copy()
    total = momentum.copy()
    for i in range(NUM_WHEELS):
        if back[i]:
            for a in range(3):
                for c in range(3):
                    M[a, c] += A * K_o[i, a] * K_o[i, c]
                total[a] += A * K_o[i, a] * omega_o[i]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    nu_plus[0] = (M[1, 1] * total[0] - M[0, 1] * total[1]) / det
    nu_plus[1] = (M[0, 0] * total[1] - M[1, 0] * total[0]) / det
    nu_plus[2] = 0.0
    for i in range(NUM_WHEELS):
        if not back[i]:
            continue
        direction = 1 if psi_old[i] > 0 else -1
        phidot = J_n[i, 0] * nu_plus[0] + J_n[i, 1] * nu_plus[1] + J_n[i, 2] * nu_plus[2]
        arrived = V.contact[b, i]
        departed = (arrived + direction) % n
        if phidot * direction >= 0:  # on over the boundary onto the new roller
            V.spin[b, i, departed] = (K_o[i, 0] * nu_plus[0] + K_o[i, 1] * nu_plus[1]
                                      + K_o[i, 2] * nu_plus[2])
        else:  # back onto the old roller
            V.spin[b, i, arrived] = (K_n[i, 0] * nu_plus[0] + K_n[i, 1] * nu_plus[1]
                                     + K_n[i, 2] * nu_plus[2])
            V.contact[b, i] = departed
            V.offset[b, i] += direction * m.pitch
            V.handovers[b, i] -= 1
        V.boundary[b] += 1


@internal
def step_views(work: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          np.ndarray]:
    """The grid step's own scratch past :data:`SUB_STEP_WORK`: the start, trial and cut
    states (STATE_SIZE,) and the wheel angles psi at the start and trial end (4,)."""
    a = SUB_STEP_WORK
    z = STATE_SIZE
    return (work[a:a + z], work[a + z:a + 2 * z], work[a + 2 * z:a + 3 * z],
            work[a + 3 * z:a + 3 * z + NUM_WHEELS],
            work[a + 3 * z + NUM_WHEELS:a + 3 * z + 2 * NUM_WHEELS])


@internal
def step_vehicle(m: KernelModel, src: TorqueSource, col: int, has_friction: bool,
                 active_sets: np.ndarray, V: VehicleArrays, b: int, t_start: float,
                 dt: float, tau0: np.ndarray, tau_mid: np.ndarray, tau1: np.ndarray,
                 work: np.ndarray, flags: np.ndarray) -> int:
    """Advance vehicle b from t_start to t_start + dt (the first trial under the grid
    torques tau0, tau_mid, tau1 (4,) each; ``work`` scratch of :data:`STEP_WORK` floats,
    ``flags`` of (2, 4) booleans); returns a :class:`Status`."""
    half = m.half
    remaining, now = dt, t_start
    st, trial, new, psi0, psi1 = step_views(work)
    crossed, turned = flags[0], flags[1]
    events = 0
    for step in range(MAX_SUB_STEPS):
        copy_into(st, V.y[b])
        h = remaining
        if step == 0:
            span = rk4_vehicle(m, V.offset[b], V.free_cos[b], V.free_sin[b], st, h, tau0,
                               tau_mid, tau1, trial, work)
        else:
            found, span = _step_to(m, src, col, V, b, st, now, h, trial, work)
            if not found:
                return Status.NEED_TORQUE
        _psi(V, b, st, psi0)
        status, h = _within_reach(m, src, col, V, b, st, now, h, trial, span, psi0, work)
        if status != Status.OK:
            return status
        _psi(V, b, trial, psi1)
        if not _crossed(half, psi0, psi1, crossed):
            status = _commit(m, V, b, trial, st, h, has_friction, active_sets)
            if status != Status.OK:
                return status
        else:
            events += 1
            if events > MAX_EVENTS_PER_STEP:
                return Status.CHATTER
            status, h = _locate(m, src, col, V, b, st, trial, now, h, psi0, psi1, crossed,
                                new, work)
            if status != Status.OK:
                return status
            status = _commit(m, V, b, new, st, h, has_friction, active_sets)
            if status != Status.OK:
                return status
            # A wheel that starts the step on a roller end it has just arrived at and
            # crosses it outward within the step turned back over it at once (the locator
            # finds it on the end, where it started): it hands back.
            for i in range(NUM_WHEELS):
                turned[i] = crossed[i] and abs(psi0[i]) >= half - SIMULTANEOUS
            handover_vehicle(m, V, b, turned)
        now += h
        remaining -= h
        if remaining <= 1e-12 * dt:
            return Status.OK
    return Status.SUB_STEPS


@internal
def record_vehicle(m: KernelModel, V: VehicleArrays, b: int, k: int, tau: np.ndarray,
                   out: Samples, work: np.ndarray) -> None:
    """Sample k of vehicle b under torques tau (4,): pose, twist, wheels and the books
    (``work`` scratch of :data:`RHS_WORK` floats)."""
    y = V.y[b]
    nu = y[NU]
    psi, J, Kr, phidot, omega_c, M_e, dJ, dK = row_views(work)
    _psi(V, b, y, psi)
    rows(m, psi, nu, J, Kr, phidot, omega_c, M_e, dJ, dK)
    for a in range(3):
        out.q[b, k, a] = y[3 + a]
        out.nu[b, k, a] = nu[a]
    for i in range(NUM_WHEELS):
        out.phi[b, k, i] = y[6 + i]
        out.phidot[b, k, i] = phidot[i]
        out.tau[b, k, i] = tau[i]
    chassis = 0.0
    body = 0.0
    for a in range(3):
        for c in range(3):
            chassis += nu[a] * m.M_chassis[a, c] * nu[c]
            body += nu[a] * m.M_c[a, c] * nu[c]
    wheels = 0.0
    rollers = 0.0
    for i in range(NUM_WHEELS):
        wheels += phidot[i] * phidot[i]
        rollers += omega_c[i] * omega_c[i]
    out.work[b, k] = y[WORK]
    out.kinetic_chassis[b, k] = 0.5 * chassis
    out.kinetic_wheels[b, k] = 0.5 * body + 0.5 * m.I_s * wheels - 0.5 * chassis
    out.kinetic_rollers[b, k] = 0.5 * m.A * rollers + V.free_energy[b]
    out.friction[b, k] = V.friction[b]
    out.impact[b, k] = V.impact[b]


@compiled
def advance_batch(models: list[KernelModel], which: np.ndarray, src: TorqueSource,
                  has_friction: bool,
                  active_sets: np.ndarray, V: VehicleArrays, vehicles: np.ndarray,
                  first: np.ndarray, origin: int, last: int, dt: float, grid: np.ndarray,
                  decimation: int, out: Samples, status: np.ndarray) -> None:
    """Advance each vehicle b of ``vehicles``, whose constants are models[which[b]], over
    grid steps first[b] .. last - 1 (step s from s dt), recording every
    ``decimation``-th end into ``out`` (sample (s + 1) / decimation; decimation 0 records
    nothing).

    grid (2 (last - origin) + 1, Bt, 4) holds the torques at the grid times and midpoints
    from origin dt (Bt = 1 or B).
    A vehicle stops at the first step that does not end OK: its status is left in
    ``status[b]`` and ``first[b]`` is that step; a step that lacks a torque of an exact
    source is undone, to be repeated once the driver has provided it.
    """
    exact = src.exact
    multi = src.values.shape[2] > 1
    grid_multi = grid.shape[1] > 1
    n = V.spin.shape[2]
    saved_f = np.empty(STATE_SIZE + 3 * NUM_WHEELS + NUM_WHEELS * n + 3)
    saved_i = np.empty(2 * NUM_WHEELS + 1, dtype=np.int64)
    work = np.empty(STEP_WORK)
    flags = np.empty((2, NUM_WHEELS), dtype=np.bool_)
    for b in vehicles:
        m = models[which[b]]
        col = b if multi else 0
        g = b if grid_multi else 0
        status[b] = Status.OK
        for s in range(first[b], last):
            if exact:
                _backup(V, b, saved_f, saved_i, False)
            r = 2 * (s - origin)
            result = step_vehicle(m, src, col, has_friction, active_sets, V, b, s * dt, dt,
                                  grid[r, g], grid[r + 1, g], grid[r + 2, g], work,
                                  flags)
            if result != Status.OK:
                status[b] = result
                first[b] = s
                if exact and result == Status.NEED_TORQUE:
                    _backup(V, b, saved_f, saved_i, True)
                break
            if decimation > 0 and (s + 1) % decimation == 0:
                record_vehicle(m, V, b, (s + 1) // decimation, grid[r + 2, g], out, work)
        else:
            first[b] = last


@internal
def _backup(V: VehicleArrays, b: int, saved_f: np.ndarray, saved_i: np.ndarray,
            restore: bool) -> None:
    """Copy vehicle b's mutable entries into saved_f, saved_i, or back (``restore``)."""
    j = _keep(V.y[b], saved_f, 0, restore)
    j = _keep(V.offset[b], saved_f, j, restore)
    j = _keep(V.free_cos[b], saved_f, j, restore)
    j = _keep(V.free_sin[b], saved_f, j, restore)
    for i in range(NUM_WHEELS):
        j = _keep(V.spin[b, i], saved_f, j, restore)
    j = _keep(V.free_energy[b:b + 1], saved_f, j, restore)
    j = _keep(V.friction[b:b + 1], saved_f, j, restore)
    j = _keep(V.impact[b:b + 1], saved_f, j, restore)
    j = _keep(V.contact[b], saved_i, 0, restore)
    j = _keep(V.handovers[b], saved_i, j, restore)
    _keep(V.boundary[b:b + 1], saved_i, j, restore)


@internal
def _keep(arr: np.ndarray, saved: np.ndarray, j: int, restore: bool) -> int:
    """Copy arr into saved[j:] or back; returns the next free index."""
    for k in range(arr.size):
        if restore:
            arr[k] = saved[j + k]
        else:
            saved[j + k] = arr[k]
    return j + arr.size


@compiled
def record_batch(models: list[KernelModel], which: np.ndarray, V: VehicleArrays, k: int,
                 tau: np.ndarray, out: Samples) -> None:
    """Sample k of every vehicle b (constants models[which[b]]) under torques tau (Bt, 4)."""
    multi = tau.shape[0] > 1
    work = np.empty(RHS_WORK)
    for b in range(V.y.shape[0]):
        record_vehicle(models[which[b]], V, b, k, tau[b if multi else 0], out, work)


def samples(B: int, T: int) -> Samples:
    """Empty :class:`Samples` of B vehicles at T times."""
    return Samples(*(np.empty((B, T, 3)) for _ in range(2)),
                   *(np.empty((B, T, NUM_WHEELS)) for _ in range(3)),
                   *(np.empty((B, T)) for _ in range(6)))


def no_samples() -> Samples:
    """:class:`Samples` of no time, for a run that records nothing."""
    return samples(0, 0)


# ------------------------------------------------------------------ the batch driver


class Integrator:
    """Fixed-grid RK4 with exact hand-over events, friction and the energy books, for a
    batch of vehicles (each advanced by the compiled :func:`step_vehicle`).

    Attributes:
      torques, rollers, state: The torques, roller bookkeeping (each vehicle's model
        included) and state.
      friction: Axle friction dissipation so far, (B,) [J].
      impact: Hand-over losses so far, (B,) [J].
      boundary_events: Boundary impulses so far, (B,).
    """

    def __init__(self, torques: Torques, rollers: Rollers, state: State) -> None:
        self.torques = torques
        self.rollers = rollers
        self.state = state
        B = state.y.shape[0]
        self.friction = np.zeros(B)
        self.impact = np.zeros(B)
        self.boundary_events = np.zeros(B, dtype=np.int64)
        self.has_friction = any(bool(np.any(k.friction > 0)) for k in rollers.kernels)
        self._info = np.zeros(B)

    @property
    def arrays(self) -> VehicleArrays:
        """The arrays the compiled step mutates (views of the attributes)."""
        r = self.rollers
        return VehicleArrays(self.state.y, r.offset, r.contact, r.spin, r.free_cos, r.free_sin,
                             r.free_energy, r.handovers, self.friction, self.impact,
                             self.boundary_events, self._info)

    def advance(self, first_step: int, last_step: int, dt: float, grid: np.ndarray,
                decimation: int, out: Samples) -> None:
        """Advance every vehicle over grid steps first_step .. last_step - 1 (step s from
        s dt), with the torques ``grid`` (2 (last - first) + 1, Bt, 4) at the grid times
        and midpoints from first_step dt, recording as :func:`advance_batch`.

        Raises:
          SimulationError: a vehicle diverged, chattered or found no friction state.
        """
        B = self.state.y.shape[0]
        V = self.arrays
        r = self.rollers
        status = np.zeros(B, dtype=np.int64)
        chunk = max(1, CALL_WORK // max(B, 1))
        for start in range(first_step, last_step, chunk):
            stop = min(start + chunk, last_step)
            first = np.full(B, start, dtype=np.int64)
            vehicles = np.arange(B, dtype=np.int64)
            while vehicles.size:
                advance_batch(r.kernels, r.which, self.torques.source, self.has_friction,
                              ACTIVE_SETS, V, vehicles, first, first_step, stop, dt, grid,
                              decimation, out, status)
                need = vehicles[status[vehicles] == Status.NEED_TORQUE]
                failed = vehicles[(status[vehicles] != Status.OK)
                                  & (status[vehicles] != Status.NEED_TORQUE)]
                if failed.size:
                    self._raise(failed, status, first, dt)
                if need.size:
                    self.torques.provide(np.unique(self._info[need]))
                vehicles = need

    def _raise(self, failed: np.ndarray, status: np.ndarray, first: np.ndarray,
               dt: float) -> None:
        b = int(failed[0])
        code = int(status[b])
        same = failed[status[failed] == code].tolist()
        t_start = float(first[b]) * dt
        if code == Status.CHATTER:
            raise SimulationError(
                f"more than {MAX_EVENTS_PER_STEP} roller hand-overs in the step from "
                f"t = {t_start:.6g} s (vehicles {same}): the contact chatters at a "
                f"roller boundary; try a smaller dt")
        if code == Status.SUB_STEPS:
            raise SimulationError(
                f"more than {MAX_SUB_STEPS} sub-steps in the step from t = {t_start:.6g} s "
                f"(vehicles {same}) to keep its work-energy error within "
                f"{STEP_ENERGY_TOLERANCE:g} of the vehicle's energy; try a smaller dt")
        if code == Status.NO_TRIAL:
            raise SimulationError(
                f"finite-roller model: no trial step keeps the wheel angles within "
                f"{self.rollers.kernel(b).reach:.6g} rad of a roller middle (vehicles {same});"
                f" the state diverged")
        if code == Status.UNORDERED:
            raise SimulationError("could not order the roller hand-overs of one step "
                                  f"(vehicles {same})")
        if code == Status.DIVERGED:
            raise SimulationError(f"finite-roller model diverged or became non-finite "
                                  f"(vehicles {same}): nu = {self.state.nu[same].tolist()}")
        raise SimulationError(
            f"friction update found no consistent stick/slip state at t = {t_start:.6g} s "
            f"for vehicle {b} (KKT violation {self._info[b]:.3g})")

    def _handover(self, ev: np.ndarray, turned: np.ndarray | None = None) -> None:
        """The hand-over impulse of vehicles ``ev`` (:func:`handover_vehicle`); ``turned``
        (K, 4) as there (default none)."""
        V = self.arrays
        for row, b in enumerate(np.asarray(ev, dtype=np.int64)):
            t = (np.zeros(NUM_WHEELS, dtype=np.bool_) if turned is None
                 else np.ascontiguousarray(turned[row], dtype=np.bool_))
            handover_vehicle(self.rollers.kernel(b), V, b, t)
