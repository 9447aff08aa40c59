"""Benchmark ``analytic.fit``: a fit of 20 synthetic runs of 2 s (the thirteen manoeuvres
of :data:`analytic.fit.MANOEUVRES` at 0.5 N m and seven at 0.2 N m, logged at 100 Hz with
1 mm, 0.5 degree and 2 % torque noise) from the seed's vehicle to one 10 % heavier, 8 %
lighter in yaw, with a 2 cm centre-of-mass offset; timed on one core (numpy's threads set
to 1 by the caller's environment, e.g. OMP_NUM_THREADS=1), the fit alone and with its
leave-one-run-out refits."""

from __future__ import annotations

import argparse
import os
import time

from analytic.core.params import VehicleParams
from analytic.fit import MANOEUVRES, NoiseModel, Selection, fit_runs, synthetic_runs

TARGET_S = 30.0
"""Longest wanted time of the fit of 20 runs x 2 s [s]."""

PARAMS = ("m_b", "I_b", "I_w", "com_x", "com_y")
"""The parameters fitted."""


def bench(*, resample: bool) -> dict[str, float]:
    """One timed fit; returns its wall time [s], evaluations, simulated vehicles and the
    relative errors of mass and yaw inertia."""
    nominal = VehicleParams()
    truth = nominal.replace(m_b=1.1 * nominal.m_b, I_b=0.92 * nominal.I_b, com_x=0.02)
    names = list(MANOEUVRES)
    runs = (synthetic_runs(names, params=truth, form="corrected_rollers", torque=0.5, seed=1)
            + synthetic_runs(names[:20 - len(names)], params=truth, form="corrected_rollers",
                             torque=0.2, seed=2))
    start = time.perf_counter()
    result = fit_runs(runs, form="corrected_rollers", selection=Selection(names=PARAMS),
                      noise=NoiseModel(torque=0.02), resample=resample)
    wall = time.perf_counter() - start
    return {"runs": len(runs), "wall_s": wall, "evaluations": result.evaluations,
            "simulated_vehicles": result.simulations,
            "m_b_error": result.estimate("m_b").value / truth.m_b - 1,
            "I_b_error": result.estimate("I_b").value / truth.I_b - 1}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--resample", action="store_true",
                        help="also time the leave-one-run-out refits")
    args = parser.parse_args()
    row = bench(resample=args.resample)
    threads = os.environ.get("OMP_NUM_THREADS", "unset")
    print(f"fit of {row['runs']} runs x 2 s (OMP_NUM_THREADS={threads}, resample="
          f"{args.resample}): {row['wall_s']:.1f} s (target {TARGET_S:g} s), "
          f"{row['evaluations']} evaluations, {row['simulated_vehicles']} vehicles simulated; "
          f"m_b {100 * row['m_b_error']:+.3f} %, I_b {100 * row['I_b_error']:+.3f} %")


if __name__ == "__main__":
    main()
