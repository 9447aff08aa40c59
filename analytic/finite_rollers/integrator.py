"""One grid step of the finite-roller model for a batch of vehicles: trial RK4, hand-over
events located in wheel angle, impulses, boundary projections and axle friction."""

from __future__ import annotations

import dataclasses

import numpy as np

from analytic.core.errors import SimulationError
from analytic.core.friction import FrictionSystem, friction_update
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.dynamics import (
    Kinematics,
    Rollers,
    State,
    Torques,
    axpy,
    carrier_energy,
    friction_system,
    kinematics,
    rhs,
    rk4_step,
)
from analytic.finite_rollers.model import FiniteRollerModel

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
"""Cap on bisections of a trial step that looks past :attr:`FiniteRollerModel.reach`."""

NEWTON_ITERATIONS = 60
"""Cap on Newton iterations per event (3 to 4 reach the tolerance; bisections, where a
Newton step leaves the bracket, take up to about 40 more)."""
MAX_EVENTS_PER_STEP = 64
"""Hand-overs allowed in one step before the run counts as chattering."""
MAX_SPEED = 1e6
"""|u|, |v| [m/s] or |w| [rad/s] beyond which a run counts as diverged."""

class Integrator:
    """Fixed-grid RK4 with exact hand-over events, friction and the energy books."""

    def __init__(self, model: FiniteRollerModel, torques: Torques, rollers: Rollers,
                 state: State) -> None:
        self.model = model
        self.torques = torques
        self.rollers = rollers
        self.state = state
        B = state.nu.shape[0]
        self.friction = np.zeros(B)
        self.impact = np.zeros(B)
        self.boundary_events = np.zeros(B, dtype=int)
        self.has_friction = bool(np.any(model.friction > 0))

    def _psi(self, idx: np.ndarray, st: State) -> np.ndarray:
        return st.phi + self.rollers.offset[idx]

    def _step_to(self, idx: np.ndarray, st: State, t0: np.ndarray, h: np.ndarray
                 ) -> tuple[State, np.ndarray]:
        tq = self.torques
        return rk4_step(self.model, self.rollers, idx, st, h, tq.at(t0, idx),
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
        for _ in range(MAX_EVENTS_PER_STEP):
            st = state.take(idx)
            h = remaining[idx]
            if first:
                trial, span = rk4_step(model, rollers, idx, st, h, *tau_grid)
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
            f"more than {MAX_EVENTS_PER_STEP} roller hand-overs in the step from "
            f"t = {t_start:.6g} s (vehicles {idx.tolist()}): the contact chatters at a "
            f"roller boundary; try a smaller dt")

    def _accurate(self, idx: np.ndarray, st: State, end: State) -> np.ndarray:
        """Whether the RK4 step from ``st`` to ``end`` of vehicles ``idx`` keeps the work-
        energy balance within :data:`STEP_ENERGY_TOLERANCE`, shape (K,) (False where not
        finite). Between events the free rollers' energy is constant, so the balance is
        the motor work minus the change of the carrier's energy."""
        model = self.model
        k0, _ = kinematics(model, self._psi(idx, st), st.nu)
        k1, _ = kinematics(model, self._psi(idx, end), end.nu)
        e0 = carrier_energy(model, st.nu, k0.phidot, k0.omega_c)
        e1 = carrier_energy(model, end.nu, k1.phidot, k1.omega_c)
        work = end.work - st.work
        scale = e0 + self.rollers.free_energy[idx] + np.abs(work) + ENERGY_FLOOR
        with np.errstate(invalid="ignore"):
            ok: np.ndarray = np.abs(work - (e1 - e0)) <= STEP_ENERGY_TOLERANCE * scale
        return ok

    def _within_reach(self, idx: np.ndarray, st: State, t0: np.ndarray, h: np.ndarray,
                      trial: State, span: np.ndarray, psi0: np.ndarray
                      ) -> tuple[np.ndarray, State]:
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
        safe_lo: list[State | None] = [None] * far.size
        open_ = np.arange(far.size)
        for _ in range(TRIAL_HALVINGS):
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

    def _locate(self, ev: np.ndarray, st: State, end: State, t0: np.ndarray,
                h_max: np.ndarray, psi0: np.ndarray, psi1: np.ndarray, crossed: np.ndarray
                ) -> tuple[np.ndarray, State]:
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
        d0 = kinematics(self.model, psi0, st.nu)[0].phidot * h_max[:, None]
        d1 = kinematics(self.model, psi1, end.nu)[0].phidot * h_max[:, None]
        frac = hermite_root(psi0, psi1, d0, d1, sign * half, frac)
        for _retarget in range(NUM_WHEELS):
            wheel = np.argmin(frac, axis=1)
            bound = sign[rows, wheel] * half
            h = np.clip(frac[rows, wheel], 0.0, 1.0) * h_max
            out = State(st.nu.copy(), st.pose.copy(), st.phi.copy(), st.work.copy())
            active = np.ones(K, dtype=bool)
            lo, hi = np.zeros(K), h_max.copy()  # the target wheel inside at lo, past at hi
            for _ in range(NEWTON_ITERATIONS):
                a = np.flatnonzero(active)
                if a.size == 0:
                    break
                trial, _ = self._step_to(ev[a], st.take(a), t0[a], h[a])
                out.put(a, trial)
                psi_a = self._psi(ev[a], trial)
                g = psi_a[np.arange(a.size), wheel[a]] - bound[a]
                kin, _ = kinematics(self.model, psi_a, trial.nu)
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
                    slope = rhs(self.model, self.rollers, ev[at], here,
                                 self.torques.at(t0[at] + h[at], ev[at]))
                    out.put(at, axpy(here, dh, slope))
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

    def _commit(self, idx: np.ndarray, new: State, old: State, h: np.ndarray) -> None:
        """Store a finished (sub-)step, with the friction update when there is friction."""
        if self.has_friction:
            psi = self._psi(idx, new)
            kin, _ = kinematics(self.model, psi, new.nu)
            system = friction_system(self.model, kin)
            nu_plus, _ = friction_update(scaled_friction(system, h), new.nu, 1.0)
            before = 0.5 * np.einsum("ki,kij,kj->k", new.nu, kin.M_e, new.nu)
            after = 0.5 * np.einsum("ki,kij,kj->k", nu_plus, kin.M_e, nu_plus)
            self.friction[idx] += before - after
            rest = np.all(old.nu == 0.0, axis=1) & np.all(nu_plus == 0.0, axis=1)
            new = State(nu_plus, np.where(rest[:, None], old.pose, new.pose),
                         np.where(rest[:, None], old.phi, new.phi), new.work)
        if not np.all(np.abs(new.nu) <= MAX_SPEED):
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
        kin_old, _ = kinematics(model, psi, st.nu)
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
        before = carrier_energy(model, st.nu, kin_old.phidot, kin_old.omega_c) \
            + rollers.free_energy[ev]
        psi_new = self._psi(ev, st)
        kin_new, _ = kinematics(model, psi_new, st.nu)
        rhs = (st.nu @ model.M_c.T
               + model.I_s * np.einsum("kij,ki->kj", kin_new.J, kin_old.phidot)
               + model.A * np.einsum("kij,ki->kj", kin_new.Krow, omega_minus))
        nu_plus = np.linalg.solve(kin_new.M_e, rhs[..., None])[..., 0]
        kin_plus, _ = kinematics(model, psi_new, nu_plus)
        back = np.zeros(going.shape, dtype=bool)
        back[rows, wheels] = kin_plus.phidot[rows, wheels] * direction < 0
        for k in np.flatnonzero(np.any(back, axis=1)):
            nu_plus[k] = self._boundary(ev[k], back[k], psi[k], kin_old, kin_new, int(k), rhs[k])
        psi_end = self._psi(ev, st)
        kin_plus, _ = kinematics(model, psi_end, nu_plus)
        rollers.refresh(ev, model.A)
        after = carrier_energy(model, nu_plus, kin_plus.phidot, kin_plus.omega_c) \
            + rollers.free_energy[ev]
        self.impact[ev] += before - after
        self.state.nu[ev] = nu_plus

    def _boundary(self, vehicle: int, back: np.ndarray, psi_old: np.ndarray,
                  kin_old: Kinematics, kin_new: Kinematics, row: int, rhs: np.ndarray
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

def hermite_root(p0: np.ndarray, p1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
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


def scaled_friction(system: FrictionSystem, h: np.ndarray) -> FrictionSystem:
    """The friction system with its limits times the per-vehicle step h (K,)."""
    return dataclasses.replace(system, limit=system.limit * h[:, None])
