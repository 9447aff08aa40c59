"""Benchmark the reduced-model integrator: batch throughput and a race against solve_ivp.

Throughput: trajectory-steps per second of :func:`analytic.simulate` (RK4, 1 kHz) for
batches of 1, 100 and 10,000 vehicles over 25 s of simulated time, once with one vehicle
and torque profile shared by the batch and once with per-vehicle parameters, initial
states and torque profiles. Race: one smooth trajectory integrated by scipy's RK45 at
rtol 1e-9 and by simulate() at the largest step that is at least as accurate at the end
(against a DOP853 reference at rtol 1e-13), timed side by side. Finite rollers: the rigid
finite-roller model (:func:`analytic.simulate_finite_rollers`, RK4 at 4 ms with exact
hand-over events) on one 2 s Table 2 mode and on all ten at once.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from analytic import (
    MODE_NAMES,
    MODES,
    TorqueProfile,
    VectorizedTorque,
    VehicleParams,
    simulate,
    simulate_finite_rollers,
)
from analytic.finite_rollers import DEFAULT_DT
from analytic.reduced.dynamics import body_model
from analytic.reduced.forms import FORMS, ModelForm

THROUGHPUT_TARGET = 1e7
"""Trajectory-steps per second wanted at batch 10,000."""
RACE_TARGET = 5.0
"""How many times faster than solve_ivp (RK45, rtol 1e-9) at equal final accuracy."""


def seed_like_profile(t_end: float, scale: float = 0.5) -> TorqueProfile:
    """Piecewise-linear torques through the Table 2 modes, like the seed's Animation 2.

    Each leg ramps up in 0.2 s, holds, ramps down in 0.2 s, and rests 0.3 s.
    """
    names = ["north", "east", "rotate_ccw", "south_west", "west", "north_east", "south",
             "rotate_cw", "south_east", "north_west"]
    times, taus = [0.0], [np.zeros(4)]
    leg, start, k = 2.5, 0.0, 0
    while start + leg <= t_end + 1e-12:
        tau = MODES[names[k % len(names)]].torque(scale)
        times += [start + 0.2, start + leg - 0.5, start + leg - 0.3, start + leg]
        taus += [tau, tau, 0.0 * tau, 0.0 * tau]
        start, k = start + leg, k + 1
    return TorqueProfile(np.array(times), np.array(taus))


@dataclasses.dataclass(frozen=True)
class Throughput:
    """One throughput measurement."""

    scenario: str
    batch: int
    steps: int
    seconds: float

    @property
    def rate(self) -> float:
        """Trajectory-steps per second."""
        return self.batch * self.steps / self.seconds


def measure_throughput(batch: int, t_end: float, *, per_vehicle: bool,
                       dt: float = 1e-3, form: str | ModelForm = "corrected") -> Throughput:
    """Time one simulate() call of ``batch`` vehicles of ``form`` over ``t_end`` seconds."""
    base = VehicleParams()
    profile = seed_like_profile(t_end)
    if per_vehicle:
        rng = np.random.default_rng(0)
        kinds = [base.replace(m_b=float(m), com_x=float(c)) for m, c in
                 zip(rng.uniform(7, 12, 8), rng.uniform(-0.03, 0.03, 8), strict=True)]
        params: VehicleParams | list[VehicleParams] = [kinds[i % 8] for i in range(batch)]
        gains = rng.uniform(0.5, 1.5, size=(batch, 1, 1))
        torque = TorqueProfile(profile.t, gains * profile.tau[None])
        q0 = rng.normal(size=(batch, 3))
    else:
        params, torque, q0 = base, profile, np.zeros(3)
    steps = round(t_end / dt)
    start = time.perf_counter()
    simulate(params, form, torque, t_end=steps * dt, dt=dt, q0=q0,
             decimation=steps // 25 if steps % 25 == 0 else 1, batch=batch)
    seconds = time.perf_counter() - start
    return Throughput("per-vehicle" if per_vehicle else "shared", batch, steps, seconds)


@dataclasses.dataclass(frozen=True)
class Race:
    """simulate() against solve_ivp on one trajectory at equal final accuracy."""

    name: str
    ivp_error: float
    ivp_seconds: float
    ivp_evaluations: int
    rk4_dt: float
    rk4_error: float
    rk4_seconds: float

    @property
    def speedup(self) -> float:
        """solve_ivp time / simulate() time."""
        return self.ivp_seconds / self.rk4_seconds


def _best_time(fn: Callable[[], object], repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def race(kind: str, t_end: float, *, repeats: int = 3) -> Race:
    """Integrate one turning trajectory both ways; see the module doc.

    Args:
      kind: ``"profile"``: the piecewise-linear :func:`seed_like_profile` (the seed's
        use); ``"smooth"``: a smooth callable (sinusoids), called once per time;
        ``"vectorized"``: the same sinusoids as a :class:`analytic.VectorizedTorque`, called
        once per block of times.
      t_end: Duration [s].
      repeats: Timings are the best of this many runs.
    """
    params = VehicleParams(com_x=0.02, com_y=-0.03)
    model = body_model(params, "corrected")
    torque: TorqueProfile | Callable[[float], np.ndarray]
    given: TorqueProfile | Callable[[float], np.ndarray] | VectorizedTorque
    if kind == "profile":
        torque = given = seed_like_profile(t_end)
        breaks = [float(t) for t in torque.t if 0 < t < t_end]
    else:
        amp, freq = np.array([0.5, -0.3, 0.4, 0.2]), np.array([0.7, 1.1, 0.5, 0.9])

        def torque(t: float) -> np.ndarray:
            return amp * np.sin(freq * t) + 0.1

        def many(times: np.ndarray) -> np.ndarray:
            return amp * np.sin(freq * times[:, None]) + 0.1

        given = VectorizedTorque(many) if kind == "vectorized" else torque
        breaks = []
    G, Minv, Mrot = model.G, model.M_inv, model.M_rot

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        # The same robot-frame equations (2R) as simulate(): y = (x, y, theta, u, v, w).
        nu = y[3:]
        p = Mrot @ nu
        c = np.array([-nu[2] * p[1], nu[2] * p[0], nu[0] * p[1] - nu[1] * p[0]])
        nudot = G @ torque(t) - Minv @ c
        cs, sn = math.cos(y[2]), math.sin(y[2])
        return np.array([cs * nu[0] - sn * nu[1], sn * nu[0] + cs * nu[1], nu[2], *nudot])

    y0 = np.array([0.0, 0.0, 0.0, 0.2, 0.5, 1.0])
    # Reference: DOP853 at rtol 1e-13, restarted at every kink of the torque profile.
    y, edges = y0, [0.0, *breaks, t_end]
    for t0, t1 in itertools.pairwise(edges):
        y = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    ref = y[:3]

    def final_error(q: np.ndarray) -> float:
        return float(np.max(np.abs(q - ref)))

    def ivp_run() -> object:
        return solve_ivp(rhs, (0, t_end), y0, method="RK45", rtol=1e-9, atol=1e-12)

    ivp = solve_ivp(rhs, (0, t_end), y0, method="RK45", rtol=1e-9, atol=1e-12)
    ivp_error = final_error(ivp.y[:3, -1])
    ivp_seconds = _best_time(ivp_run, repeats)

    def run(n: int) -> np.ndarray:
        return simulate(params, "corrected", given, t_end=t_end, dt=t_end / n,
                        qdot0=[0.2, 0.5, 1.0], decimation=n, squeeze=True).q[-1]

    # Step counts that keep the profile's knots (multiples of 0.1 s) on step boundaries.
    n = round(t_end / 0.1)
    while final_error(run(n)) > ivp_error:
        n *= 2
    lo, hi = n // 2, n
    while hi - lo > max(1, hi // 20) and lo >= round(t_end / 0.1):
        mid = (lo + hi) // 2
        mid -= mid % round(t_end / 0.1)
        if mid <= lo:
            break
        if final_error(run(mid)) <= ivp_error:
            hi = mid
        else:
            lo = mid
    rk4_error = final_error(run(hi))
    rk4_seconds = _best_time(lambda: run(hi), repeats)
    return Race(kind, ivp_error, ivp_seconds, int(ivp.nfev), t_end / hi, rk4_error,
                rk4_seconds)


@dataclasses.dataclass(frozen=True)
class FiniteRollerCost:
    """Wall time of one :func:`simulate_finite_rollers` call."""

    label: str
    batch: int
    steps: int
    seconds: float
    handovers: int

    @property
    def rate(self) -> float:
        """Trajectory-steps per second (grid steps; hand-overs cut some into two)."""
        return self.batch * self.steps / self.seconds


def measure_finite_rollers(modes: Sequence[str], *, torque: float = 0.5, t_end: float = 2.0,
                           repeats: int = 2) -> FiniteRollerCost:
    """Best-of-``repeats`` wall time of the finite-roller model on Table 2 modes from rest."""
    tau = np.stack([MODES[m].torque(torque) for m in modes])
    steps = round(t_end / DEFAULT_DT)
    best, events = math.inf, 0
    for _ in range(repeats):
        start = time.perf_counter()
        run = simulate_finite_rollers(VehicleParams(), tau, t_end=t_end, decimation=steps)
        best = min(best, time.perf_counter() - start)
        events = int(run.handovers.sum())
    label = modes[0] if len(modes) == 1 else f"{len(modes)} modes"
    return FiniteRollerCost(label, len(modes), steps, best, events)


MEMORY_COST_TARGET = 3.0
"""Cost per step of ``roller_memory`` over ``corrected_rollers`` wanted at batch 10,000."""


def form_costs(*, batch: int = 10_000, t_end: float = 0.5, repeats: int = 2) -> str:
    """Cost per step of ``roller_memory`` against ``corrected_rollers``, side by side, at
    ``batch`` vehicles (shared vehicle and profile), best of ``repeats``."""
    lines = [f"cost per step at batch {batch} (RK4, dt = 1 ms, {t_end:g} s, best of {repeats})",
             f"{'form':<18} {'wall [s]':>9} {'us/step':>9} {'traj-steps/s':>14}  ratio"]
    best: dict[str, Throughput] = {}
    forms: dict[str, str | ModelForm] = {
        "corrected_rollers": "corrected_rollers", "roller_memory": "roller_memory",
        "  with n - 1 comp.": dataclasses.replace(FORMS["roller_memory"], store_compartments=0)}
    for label, form in forms.items():
        runs = [measure_throughput(batch, t_end, per_vehicle=False, form=form)
                for _ in range(repeats)]
        best[label] = min(runs, key=lambda m: m.seconds)
    base = best["corrected_rollers"].seconds
    for form, m in best.items():
        ratio = m.seconds / base
        verdict = "" if form != "roller_memory" else (
            f"  (target <= {MEMORY_COST_TARGET:g}x: "
            f"{'ok' if ratio <= MEMORY_COST_TARGET else 'MISSED'})")
        lines.append(f"{form:<18} {m.seconds:>9.3f} {1e6 * m.seconds / m.steps:>9.0f} "
                     f"{m.rate:>14.3e}  {ratio:.2f}x{verdict}")
    return "\n".join(lines)


def benchmark(*, quick: bool = False, batches: Sequence[int] = (1, 100, 10_000)) -> str:
    """Run every measurement; return the report as text."""
    t_end = 2.5 if quick else 25.0
    lines = [f"analytic.simulate throughput (RK4, dt = 1 ms, {t_end:g} s simulated, "
             "form 'corrected')",
             f"{'scenario':<12} {'batch':>7} {'wall [s]':>9} {'traj-steps/s':>14}  target"]
    for per_vehicle in (False, True):
        for b in batches:
            m = measure_throughput(b, t_end, per_vehicle=per_vehicle)
            target = f">= {THROUGHPUT_TARGET:.0e}" if b == 10_000 else ""
            verdict = ("  ok" if m.rate >= THROUGHPUT_TARGET else "  MISSED") if target else ""
            lines.append(f"{m.scenario:<12} {b:>7} {m.seconds:>9.3f} {m.rate:>14.3e}  "
                         f"{target}{verdict}")
    lines += ["", form_costs(t_end=0.25 if quick else 0.5)]
    lines += ["", f"analytic.simulate_finite_rollers (RK4, dt = {DEFAULT_DT * 1e3:g} ms, exact "
              "hand-overs, 2 s from rest at 0.5 N m)",
              f"{'runs':<12} {'batch':>7} {'wall [s]':>9} {'traj-steps/s':>14} "
              f"{'hand-overs':>11} {'x real time':>12}"]
    for modes in (("rotate_ccw",), ("east",), MODE_NAMES):
        c = measure_finite_rollers(modes, repeats=1 if quick else 2)
        lines.append(f"{c.label:<12} {c.batch:>7} {c.seconds:>9.3f} {c.rate:>14.3e} "
                     f"{c.handovers:>11} {c.batch * 2.0 / c.seconds:>12.1f}")
    lines += ["", "one trajectory at equal final accuracy (max |q - q_ref| at t_end; reference "
              "DOP853 rtol 1e-13 restarted at the profile's kinks)"]
    for kind, label in (("profile", "seed-like piecewise-linear profile"),
                        ("smooth", "smooth callable torque"),
                        ("vectorized", "the same torque as a VectorizedTorque")):
        r = race(kind, t_end)
        lines += [
            f"  {label}, {t_end:g} s:",
            f"    solve_ivp RK45 rtol 1e-9 : error {r.ivp_error:.2e}, {r.ivp_evaluations} RHS "
            f"evaluations, {r.ivp_seconds * 1e3:.1f} ms",
            f"    simulate RK4 dt {r.rk4_dt * 1e3:.3g} ms : error {r.rk4_error:.2e}, "
            f"{r.rk4_seconds * 1e3:.1f} ms",
            f"    speed-up {r.speedup:.1f}x  (target >= {RACE_TARGET:g}x"
            f"{': ok' if r.speedup >= RACE_TARGET else ': MISSED'})",
        ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command-line front of :func:`benchmark`."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help="2.5 s instead of 25 s of simulated time (and a shorter race)")
    parser.add_argument("--forms", action="store_true",
                        help="only the cost per step of roller_memory against "
                        "corrected_rollers at batch 10,000")
    args = parser.parse_args(argv)
    print(form_costs() if args.forms else benchmark(quick=args.quick))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
