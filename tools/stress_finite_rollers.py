"""Stress set of the finite-roller model: no valid vehicle may end in an error.

Runs, for n_rollers from 3 to 12 (rho_mid raised to 1.25 times the exact profile's least
where the default is too small), roller masses of 1 g and 99 % of the wheel's limit, and no,
one or two mirrored wheels: every Table 2 mode at 0.05, 0.2, 0.5 and 2 N m, with in-phase
and random roller phases, 2 s from rest; and the 25 s tour. Prints one line per batch:
failures, boundary impulses, the worst energy residual relative to the work.

    .venv/bin/python tools/stress_finite_rollers.py [--duration S] [--dt S] [--rollers N ...]
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from analytic import MODE_NAMES, MODES, VehicleParams
from analytic.core.errors import MecanumError
from analytic.core.wheel_mass import wheel_mass
from analytic.finite_rollers import RollerSpinStart, simulate_finite_rollers
from mecanum_mj.lifecycle import run_command
from mecanum_mj.scenarios import tour

TORQUES = (0.05, 0.2, 0.5, 2.0)


def stress_vehicle(n: int, heavy: bool, mirrored: int) -> VehicleParams:
    """A valid vehicle of n rollers per wheel (module doc)."""
    base = VehicleParams()
    low = base.r * (1.0 - math.cos(math.pi / n))
    q = base.replace(n_rollers=n, rho_mid=max(base.rho_mid, 1.25 * low), m_roller=1e-3)
    if heavy:
        ring = wheel_mass(q)
        limit = q.m_roller * min(q.I_w / ring.ring_spin, q.I_wz / ring.ring_perp)
        q = q.replace(m_roller=0.99 * min(limit, q.m_w / n))
    hand = [int(h) for h in q.handedness]
    for i in range(mirrored):
        hand[i] = -hand[i]
    return q.replace(roller_handedness=tuple(hand))


def run_set(duration: float, dt: float, rollers: list[int]) -> int:
    """Run the set for the roller counts ``rollers``; returns the number of failed
    batches."""
    failed = 0
    torques = np.array([MODES[m].torque(t) for t in TORQUES for m in MODE_NAMES])
    sc = tour()
    for n in rollers:
        for heavy in (False, True):
            for mirrored in (0, 1, 2):
                q = stress_vehicle(n, heavy, mirrored)
                rng = np.random.default_rng(n)
                for phase in ("in_phase", "random"):
                    B = torques.shape[0]
                    phases = (np.zeros(4) if phase == "in_phase"
                              else rng.uniform(0.0, 2.0 * math.pi / n, (B, 4)))
                    label = (f"n={n:2d} m_roller={q.m_roller * 1e3:6.2f} g mirrored={mirrored} "
                             f"{phase:8s}")
                    start = time.perf_counter()
                    try:
                        run = simulate_finite_rollers(
                            q, torques, t_end=duration, dt=dt, phases=phases,
                            roller_spin=RollerSpinStart.HUB, decimation=round(duration / dt))
                    except MecanumError as exc:
                        failed += 1
                        print(f"{label} modes FAILED: {exc}", flush=True)
                        continue
                    e = run.energy
                    res = np.abs(e.residual[:, -1]) / e.work[:, -1]
                    print(f"{label} modes ok {time.perf_counter() - start:5.1f} s, "
                          f"boundary impulses {int(run.boundary_impulses.sum())}, "
                          f"worst residual/work {res.max():.1e}", flush=True)
                if mirrored == 0:
                    tq = q.replace(f=sc.friction)
                    try:
                        run = simulate_finite_rollers(
                            tq, sc.torque, t_end=sc.duration, dt=dt,
                            phases=rng.uniform(0.0, 2.0 * math.pi / n, 4),
                            roller_spin=RollerSpinStart.HUB, decimation=round(sc.duration / dt),
                            squeeze=True)
                        print(f"n={n:2d} m_roller={q.m_roller * 1e3:6.2f} g tour ok, boundary "
                              f"impulses {int(run.boundary_impulses)}", flush=True)
                    except MecanumError as exc:
                        failed += 1
                        print(f"n={n:2d} tour FAILED: {exc}", flush=True)
    print(f"failed batches: {failed}")
    return failed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=2.0, help="mode run length [s]")
    ap.add_argument("--dt", type=float, default=4e-3, help="step [s]")
    ap.add_argument("--rollers", type=int, nargs="+", default=list(range(3, 13)),
                    help="roller counts (default 3 to 12)")
    args = ap.parse_args()
    # Bad input exits 2 naming it, Ctrl-C 130, like every command; a failed batch exits 1.
    return run_command("stress_finite_rollers",
                       lambda: 1 if run_set(args.duration, args.dt, args.rollers) else 0)


if __name__ == "__main__":
    sys.exit(main())
