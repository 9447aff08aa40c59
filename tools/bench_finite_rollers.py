"""Benchmark the compiled finite-roller model: real-time factors side by side.

Measurements of 2 s runs of the default vehicle at 0.5 N m (Table 2 modes, RK4 at the
model's default 4 ms step with exact hand-over events):

- single: one vehicle, warm (compiled code loaded), best of ``--repeats``;
- batch: ``--batch`` vehicles in one call (the modes in turn), in aggregate, best of
  ``--repeats``;
- first call, compile included: a fresh process with an empty numba cache
  (``NUMBA_CACHE_DIR`` a new temporary directory), import and first run timed;
- first call, cache warm: a second fresh process on that same cache;
- vehicles: ``--batch`` different vehicles (chassis mass and yaw inertia varied, as a
  sweep over vehicle parameters varies them), in one call and in one call per vehicle,
  side by side, in aggregate, best of ``--repeats``;
- tour: the finite-roller part of the main job, the seed's 25 s tour with its friction
  (warm), in seconds.

A real-time factor is simulated seconds (times vehicles) per wall-clock second. The goals
are single >= 30, batch of 100 >= 300, first call < 10 s compiling and < 1 s cached, the
tour < 1 s; they
are printed beside the measurements, not asserted (wall-clock time depends on the machine
and its load).

    .venv/bin/python tools/bench_finite_rollers.py [--batch N] [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from analytic import MODE_NAMES, MODES, ParameterError, VehicleParams, simulate_finite_rollers
from mecanum_mj.lifecycle import run_command
from mecanum_mj.scenarios import tour

DURATION = 2.0
"""Simulated time of every run [s]."""
TORQUE = 0.5
"""Torque magnitude per driven wheel [N m]."""
GOALS = {"single": 30.0, "batch": 300.0}
"""Wanted real-time factors (the batch's for a batch of 100)."""
FIRST_CALL_GOALS = {"compile": 10.0, "cached": 1.0}
"""Wanted first-call times, import included [s]."""
TOUR_GOAL = 1.0
"""Wanted time of the tour's finite-roller run [s]."""

_FIRST_CALL = """
import json, time
t0 = time.perf_counter()
from analytic import MODES, VehicleParams, simulate_finite_rollers
t1 = time.perf_counter()
simulate_finite_rollers(VehicleParams(), MODES["north"].torque({torque}), t_end={duration})
print(json.dumps([time.perf_counter() - t0, t1 - t0]))
"""


def single_factor(repeats: int) -> float:
    """Real-time factor of one warm 2 s north run (best of ``repeats``)."""
    tau = MODES["north"].torque(TORQUE)
    simulate_finite_rollers(VehicleParams(), tau, t_end=0.1)  # load the compiled code
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_finite_rollers(VehicleParams(), tau, t_end=DURATION)
        best = min(best, time.perf_counter() - t0)
    return DURATION / best


def batch_factor(batch: int, repeats: int) -> float:
    """Aggregate real-time factor of ``batch`` vehicles (the modes in turn) in one call
    (best of ``repeats``, as the single run)."""
    tau = np.stack([MODES[MODE_NAMES[k % len(MODE_NAMES)]].torque(TORQUE)
                    for k in range(batch)])
    simulate_finite_rollers(VehicleParams(), tau[:1], t_end=0.1)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_finite_rollers(VehicleParams(), tau, t_end=DURATION,
                                decimation=round(DURATION / 4e-3))
        best = min(best, time.perf_counter() - t0)
    return batch * DURATION / best


def vehicle_factors(batch: int, repeats: int) -> tuple[float, float]:
    """Aggregate real-time factors of ``batch`` different vehicles driving north: all in
    one call, and one call per vehicle (best of ``repeats`` each)."""
    base = VehicleParams()
    vehicles = [base.replace(m_b=base.m_b * (1.0 + 0.3 * k / batch),
                             I_b=base.I_b * (1.0 - 0.2 * k / batch)) for k in range(batch)]
    tau = MODES["north"].torque(TORQUE)
    steps = round(DURATION / 4e-3)
    simulate_finite_rollers(base, tau, t_end=0.1)
    together, apart = np.inf, np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_finite_rollers(vehicles, tau, t_end=DURATION, decimation=steps)
        t1 = time.perf_counter()
        for vehicle in vehicles:
            simulate_finite_rollers(vehicle, tau, t_end=DURATION, decimation=steps)
        t2 = time.perf_counter()
        together, apart = min(together, t1 - t0), min(apart, t2 - t1)
    return batch * DURATION / together, batch * DURATION / apart


def tour_seconds(repeats: int) -> float:
    """Wall time of the 25 s tour on the finite-roller model, warm (best of ``repeats``) [s]."""
    sc = tour()
    params = sc.vehicle(VehicleParams())  # with the tour's wheel friction
    simulate_finite_rollers(params, sc.torque, t_end=0.1)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_finite_rollers(params, sc.torque, t_end=sc.duration)
        best = min(best, time.perf_counter() - t0)
    return best


def first_call(cache_dir: str) -> tuple[float, float]:
    """Import plus first 2 s run in a fresh process whose numba cache is ``cache_dir``, and
    the import alone (the package with numba, scipy and mujoco) [s]."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    code = _FIRST_CALL.format(torque=TORQUE, duration=DURATION)
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                         capture_output=True, text=True)
    total, imports = json.loads(out.stdout.strip().splitlines()[-1])
    return float(total), float(imports)


def bench(batch: int, repeats: int) -> dict[str, float]:
    """The measurements (module doc)."""
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
        compile_s, compile_import = first_call(cache)
        cached_s, cached_import = first_call(cache)
    together, apart = vehicle_factors(batch, repeats)
    return {"single": single_factor(repeats), "batch": batch_factor(batch, repeats),
            "vehicles_together": together, "vehicles_apart": apart,
            "tour": tour_seconds(repeats),
            "compile": compile_s, "cached": cached_s, "compile_import": compile_import,
            "cached_import": cached_import}


def report(result: dict[str, float], batch: int) -> str:
    """The measurements and goals as a table."""
    lines = [f"{'measurement':38s} {'value':>10s} {'goal':>10s}",
             f"{'single 2 s run, warm (x real time)':38s} {result['single']:10.1f} "
             f"{'>= ' + format(GOALS['single'], 'g'):>10s}",
             f"{f'batch of {batch}, aggregate (x real time)':38s} {result['batch']:10.1f} "
             f"{('>= ' + format(GOALS['batch'], 'g')) if batch == 100 else '':>10s}",
             f"{f'{batch} vehicles, one call (x real time)':38s} "
             f"{result['vehicles_together']:10.1f}",
             f"{f'{batch} vehicles, a call each (x real time)':38s} "
             f"{result['vehicles_apart']:10.1f}",
             f"{'first call, compiling (s)':38s} {result['compile']:10.2f} "
             f"{'< ' + format(FIRST_CALL_GOALS['compile'], 'g'):>10s}",
             f"{'  of which the import (s)':38s} {result['compile_import']:10.2f}",
             f"{'first call, cache warm (s)':38s} {result['cached']:10.2f} "
             f"{'< ' + format(FIRST_CALL_GOALS['cached'], 'g'):>10s}",
             f"{'  of which the import (s)':38s} {result['cached_import']:10.2f}",
             f"{'25 s tour, warm (s)':38s} {result['tour']:10.2f} "
             f"{'< ' + format(TOUR_GOAL, 'g'):>10s}",
             f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=100, help="vehicles of the batch run")
    ap.add_argument("--repeats", type=int, default=5,
                    help="repeats of the single and the batch run")
    args = ap.parse_args(argv)

    def command() -> int:
        for name, value in (("batch", args.batch), ("repeats", args.repeats)):
            if value < 1:
                raise ParameterError(f"--{name}", value, "must be an integer >= 1")
        print(report(bench(args.batch, args.repeats), args.batch))
        return 0

    # Bad input exits 2 naming it, Ctrl-C 130, like every command.
    return run_command("bench_finite_rollers", command)


if __name__ == "__main__":
    sys.exit(main())
