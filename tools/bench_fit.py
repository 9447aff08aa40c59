"""Benchmark ``analytic.fit`` and measure what it reaches.

``--speed`` (default): a fit of ``--form`` (default ``corrected_rollers``) to 20 of its own
synthetic runs of 2 s (the thirteen manoeuvres of :data:`analytic.fit.MANOEUVRES` at
0.5 N m and seven at 0.2 N m, logged at 100 Hz with 1 mm, 0.5 degree and 2 % torque
noise) from the seed's vehicle to one 10 % heavier, 8 % lighter in yaw, with a 2 cm
centre-of-mass offset; timed on one core (numpy's threads set to 1 by the caller's
environment, e.g. OMP_NUM_THREADS=1), the fit alone and with its leave-one-run-out refits.

``--reference``: a reduced form (``--form``, default ``corrected_rollers``) fitted to the
rigid finite-roller model's Table 2 runs (2 s from rest, logged at 100 Hz, no noise), held
out on two splits: fit on 0.5 N m and test on 0.2 N m; fit on N, E and CCW (both torques)
and test on the other modes. ``--contact DIR...``: the same form fitted to contact-model run
folders (of ``mecanum-mj modes --out``), split by torque level (folders given as
``--contact FIT_DIR --contact-test TEST_DIR``).

    OMP_NUM_THREADS=1 .venv/bin/python tools/bench_fit.py
    .venv/bin/python tools/bench_fit.py --reference --form roller_memory
    .venv/bin/python tools/bench_fit.py --contact /tmp/fitc_0.5 --contact-test /tmp/fitc_0.2 \\
        --form roller_memory"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from analytic.core.params import VehicleParams
from analytic.finite_rollers import simulate_finite_rollers
from analytic.fit import (
    MANOEUVRES,
    FitResult,
    NoiseModel,
    RunData,
    Selection,
    fit_runs,
    synthetic_runs,
)
from analytic.modes import MODE_NAMES, MODES
from analytic.reduced.forms import FORMS
from mecanum_mj.fit import holdout_errors, read_logs

TARGET_S = 30.0
"""Longest wanted time of the fit of 20 runs x 2 s [s]."""

PARAMS = ("m_b", "I_b", "I_w", "com_x", "com_y")
"""The parameters fitted."""


def bench(*, resample: bool, form: str = "corrected_rollers") -> dict[str, float]:
    """One timed fit of ``form`` to its own synthetic logs; returns its wall time [s],
    evaluations, simulated vehicles and the relative errors of mass and yaw inertia."""
    nominal = VehicleParams()
    truth = nominal.replace(m_b=1.1 * nominal.m_b, I_b=0.92 * nominal.I_b, com_x=0.02)
    names = list(MANOEUVRES)
    runs = (synthetic_runs(names, params=truth, form=form, torque=0.5, seed=1)
            + synthetic_runs(names[:20 - len(names)], params=truth, form=form, torque=0.2,
                             seed=2))
    start = time.perf_counter()
    result = fit_runs(runs, form=form, selection=Selection(names=PARAMS),
                      noise=NoiseModel(torque=0.02), resample=resample)
    wall = time.perf_counter() - start
    return {"runs": len(runs), "wall_s": wall, "evaluations": result.evaluations,
            "simulated_vehicles": result.simulations,
            "m_b_error": result.estimate("m_b").value / truth.m_b - 1,
            "I_b_error": result.estimate("I_b").value / truth.I_b - 1}


REFERENCE_PARAMS = ("I_b", "I_w", "m_roller")
"""What the reference and contact fits free by default: the yaw inertia, wheel and roller
spin inertia (the chassis mass stays the seed's: N, E and CCW alone cannot separate it from
the wheel inertia)."""

FORM_PARAMS = {"roller_memory": ("I_b", "I_w")}
"""Forms whose reference and contact fits free other parameters than
:data:`REFERENCE_PARAMS`. ``roller_memory`` keeps the seed's roller mass: its store,
re-entry impulse and sweep spin-up all scale with the roller inertia it sets, so a roller
mass fitted on N, E and CCW absorbs the strafes' residual in the store and overshoots the
diagonals it never saw (held out 0.27 % with it free, 0.20 % without; docs/fit.md)."""


def finite_roller_runs(torque: float, modes: Sequence[str] = MODE_NAMES) -> list[RunData]:
    """The rigid finite-roller model's runs of Table 2 modes at ``torque`` [N m], 2 s from
    rest, logged at 100 Hz (one batch)."""
    params = VehicleParams()
    taus = np.stack([MODES[m].torque(torque) for m in modes])
    run = simulate_finite_rollers(params, taus, t_end=2.0, decimation=max(1, round(0.01 / 0.004)))
    traj = run.trajectory
    return [RunData(name=f"{m}@{torque:g}", t=traj.t, tau=traj.tau[k], q=traj.q[k],
                    phidot=traj.phidot[k], qdot=traj.qdot[k]) for k, m in enumerate(modes)]


def split_fit(name: str, fit: Sequence[RunData], test: Sequence[RunData], *,
              form: str = "corrected_rollers", params: Sequence[str] = REFERENCE_PARAMS,
              resample: bool = True) -> None:
    """Fit ``form`` on ``fit``, print the parameters and the worst headline on ``fit`` and
    on ``test`` (with the leave-one-run-out intervals unless ``resample`` is False)."""
    start = time.perf_counter()
    result = fit_runs(fit, form=form, selection=Selection(names=tuple(params)),
                      resample=resample and len(fit) >= 3)
    wall = time.perf_counter() - start
    nominal = VehicleParams()
    # The seed's vehicle in the same form, scored the same way: what the fit gains.
    seed = dataclasses.replace(result, params=nominal, fitted_form=result.form)

    def worst(of: FitResult, runs: Sequence[RunData]) -> str:
        metrics = holdout_errors(of, runs)
        k = max(range(len(runs)), key=lambda i: metrics[i].headline)
        return f"{100 * metrics[k].headline:.3f} % ({runs[k].name})"

    print(f"{name} ({form}, {' '.join(params)}): {len(fit)} runs fitted in {wall:.1f} s; "
          f"worst headline fitted {worst(result, fit)}, held out {worst(result, test)}; "
          f"unfitted (seed's vehicle) {worst(seed, fit)} and {worst(seed, test)}")
    for e in result.estimates:
        real = e.start if e.name != "I_b" else nominal.I_b
        loo = f", LORO +-{e.resampled.half_width:.3g}" if e.resampled else ""
        print(f"  {e.name} = {e.value:.6g} {e.unit} (seed's {real:.6g}; GN +-"
              f"{e.gauss_newton.half_width:.3g}{loo})" if e.identified
              else f"  {e.name}: not identified")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--resample", action="store_true",
                        help="also time the leave-one-run-out refits")
    parser.add_argument("--reference", action="store_true",
                        help="fit --form to the finite-roller model, two splits")
    parser.add_argument("--form", choices=tuple(FORMS), default="corrected_rollers",
                        help="form fitted (default corrected_rollers)")
    parser.add_argument("--params", nargs="+", default=None, metavar="NAME",
                        help="parameters --reference and --contact free (default I_b I_w "
                             "m_roller; I_b I_w for roller_memory)")
    parser.add_argument("--no-resample", action="store_true",
                        help="--reference and --contact without the leave-one-run-out refits")
    parser.add_argument("--contact", nargs="+", default=None, metavar="DIR",
                        help="contact-model run folders to fit")
    parser.add_argument("--contact-test", nargs="+", default=[], metavar="DIR",
                        help="contact-model run folders held out")
    args = parser.parse_args()
    params = args.params or FORM_PARAMS.get(args.form, REFERENCE_PARAMS)
    options: dict[str, Any] = {"form": args.form, "params": tuple(params),
                               "resample": not args.no_resample}
    if args.reference:
        high, low = finite_roller_runs(0.5), finite_roller_runs(0.2)
        split_fit("finite_rollers, fit 0.5 N m / test 0.2 N m", high, low, **options)
        seen = ("north", "east", "rotate_ccw")
        both = high + low
        split_fit("finite_rollers, fit N, E, CCW / test the rest",
                  [r for r in both if r.name.split("@")[0] in seen],
                  [r for r in both if r.name.split("@")[0] not in seen], **options)
        return
    if args.contact:
        split_fit("contact, fit " + " ".join(args.contact), read_logs(args.contact),
                  read_logs(args.contact_test), **options)
        return
    row = bench(resample=args.resample, form=args.form)
    threads = os.environ.get("OMP_NUM_THREADS", "unset")
    print(f"fit of {row['runs']} runs x 2 s, {args.form} (OMP_NUM_THREADS={threads}, resample="
          f"{args.resample}): {row['wall_s']:.1f} s (target {TARGET_S:g} s), "
          f"{row['evaluations']} evaluations, {row['simulated_vehicles']} vehicles simulated; "
          f"m_b {100 * row['m_b_error']:+.3f} %, I_b {100 * row['I_b_error']:+.3f} %")


if __name__ == "__main__":
    main()
