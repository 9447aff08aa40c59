"""Contact-model fidelity per mode of Table 2, for a contact preset: final speed and travel
after constant wheel torque from rest against the reduced model's ``corrected`` and
``corrected_rollers`` forms, the change when the timestep is halved, the difference from the
``reference`` preset, the energy books (contact dissipation as a share of motor work) and
the cost.

Errors are (contact - reduced) / reduced in percent: of the final planar speed |(xdot, ydot)|
and the distance from the start for translations, of the final yaw rate and yaw angle for
rotations. Signed magnitudes, unlike the comparison's vector errors (``mecanum_mj.comparison``),
so they say which model is faster. The halving change and the difference from ``reference``
are relative changes of the same final speed or yaw rate, in percent.

    .venv/bin/python tools/fidelity.py                        # reference, 0.5 and 0.2 N m
    .venv/bin/python tools/fidelity.py --contact-preset fast  # fast, and its error vs reference
    .venv/bin/python tools/fidelity.py --sweep-spread runs/contact_sensitivity
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections.abc import Sequence

from analytic.core.params import VehicleParams
from analytic.modes import MODES
from mecanum_mj.comparison import compare
from mecanum_mj.model.params import DEFAULT_PRESET, PRESET_OPTIONS, ContactParams
from mecanum_mj.records import Track
from mecanum_mj.scenarios import mode_scenario
from mecanum_mj.sim import CONTACT, ContactRun, simulate_contact

REDUCED_FORMS = ("corrected", "corrected_rollers")


@dataclasses.dataclass(frozen=True)
class ModeFidelity:
    """One mode's final state in the contact model, its errors against the reduced forms and
    its energy books.

    Attributes:
      mode: Mode name (``analytic.MODES``).
      rotation: Whether the headline quantities are yaw rate and yaw angle.
      speed: Contact model's final speed [m/s] or yaw rate [rad/s].
      travel: Contact model's final distance from the start [m] or yaw angle [rad].
      speed_error, travel_error: Percent error against each reduced form, keyed by
        :data:`REDUCED_FORMS`.
      headline: The comparison's headline error of each form
        (:attr:`mecanum_mj.comparison.FormMetrics.headline`), as a fraction.
      lost_contact: Fraction of (sample, wheel) pairs with the wheel off the floor
        (:meth:`mecanum_mj.sim.ContactRun.airborne_fraction`).
      motor_work: Motor work of the run [J].
      normal, tangential: Contact dissipation, normal and tangential, over motor work [%].
      residual: The books' residual over motor work [%].
      halving: Change of ``speed`` when the timestep is halved [%] (NaN: not run).
      vs_reference: ``speed`` against the ``reference`` preset's [%] (NaN: not run).
      step_us: Wall time per contact-model step, energy audit included [us].
    """

    mode: str
    rotation: bool
    speed: float
    travel: float
    speed_error: dict[str, float]
    travel_error: dict[str, float]
    headline: dict[str, float]
    lost_contact: float
    motor_work: float
    normal: float
    tangential: float
    residual: float
    halving: float
    vs_reference: float
    step_us: float


def _signed_final(track: Track, rotation: bool) -> tuple[float, float]:
    """(final speed or yaw rate, distance from the start or yaw angle) of a track."""
    q, qdot = track.q[-1] - track.q[0], track.qdot[-1]
    if rotation:
        return float(qdot[2]), float(q[2])
    return float(math.hypot(qdot[0], qdot[1])), float(math.hypot(q[0], q[1]))


def _pct(value: float, ref: float) -> float:
    return 100.0 * (value - ref) / ref


def _final_speed(params: VehicleParams, contact: ContactParams, name: str, torque: float,
                 t_end: float) -> float:
    scen = mode_scenario(name, torque=torque, duration=t_end)
    run = simulate_contact(params, contact, scen.torque, t_end)
    return _signed_final(run, MODES[name].yaw != 0)[0]


def measure(params: VehicleParams, contact: ContactParams, torque: float, *,
            t_end: float = 2.0, modes: Sequence[str] | None = None, halving: bool = True,
            reference: ContactParams | None = None) -> list[ModeFidelity]:
    """Compare every mode at ``torque`` [N m] per driven wheel for ``t_end`` [s] from rest
    (:func:`mecanum_mj.comparison.compare`, without the error budget); with ``halving`` also
    run it at half the timestep, with ``reference`` also on those settings."""
    out = []
    for name in modes or list(MODES):
        rotation = MODES[name].yaw != 0
        scen = mode_scenario(name, torque=torque, duration=t_end)
        start = time.perf_counter()
        crun = simulate_contact(params, contact, scen.torque, scen.duration)
        step_us = 1e6 * (time.perf_counter() - start) / round(t_end / contact.solver.timestep)

        def recorded(*_: object, _run: ContactRun = crun, **__: object) -> ContactRun:
            return _run

        comparison = compare(params, contact, scen, models=REDUCED_FORMS, budget=False,
                             run=recorded)
        speed, travel = _signed_final(comparison.tracks[CONTACT], rotation)
        se, te = {}, {}
        for form in REDUCED_FORMS:
            rs, rt = _signed_final(comparison.tracks[form], rotation)
            se[form] = _pct(speed, rs)
            te[form] = _pct(travel, rt)
        headline = {form: comparison.metrics[form].headline for form in REDUCED_FORMS}
        books = crun.energy
        assert books is not None
        half = math.nan
        if halving:
            fine = contact.replace(timestep=0.5 * contact.solver.timestep)
            half = _pct(_final_speed(params, fine, name, torque, t_end), speed)
        vs_ref = math.nan
        if reference is not None:
            vs_ref = _pct(speed, _final_speed(params, reference, name, torque, t_end))
        work = books.motor_work
        out.append(ModeFidelity(name, rotation, speed, travel, se, te, headline,
                                crun.airborne_fraction(), work,
                                100 * books.contact_normal / work,
                                100 * books.contact_tangential / work,
                                100 * books.residual / work, half, vs_ref, step_us))
    return out


def _opt(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:+.3f}"


def format_table(rows: Sequence[ModeFidelity], torque: float) -> str:
    """A markdown table of :func:`measure`'s rows: accuracy, then energy, then cost."""
    lines = [f"torque {torque:g} N m per driven wheel",
             "| mode | speed | travel | corrected speed/travel/headline % "
             "| corrected_rollers speed/travel/headline % | halving dt % | vs reference % "
             "| wheel off floor % |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        unit = ("rad/s", "rad") if r.rotation else ("m/s", "m")
        cells = [f"{r.speed_error[f]:+.2f} / {r.travel_error[f]:+.2f} / "
                 f"{100 * r.headline[f]:.2f}" for f in REDUCED_FORMS]
        lines.append(
            f"| {r.mode} | {r.speed:.4f} {unit[0]} | {r.travel:.4f} {unit[1]} | "
            f"{' | '.join(cells)} | {_opt(r.halving)} | {_opt(r.vs_reference)} | "
            f"{100 * r.lost_contact:.0f} |")
    lines += ["", "| mode | motor work J | contact normal % | contact tangential % "
              "| contact total % | residual % |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.mode} | {r.motor_work:.4f} | {r.normal:.2f} | {r.tangential:.2f} "
                     f"| {r.normal + r.tangential:.2f} | {r.residual:+.5f} |")
    return "\n".join(lines)


def format_cost(rows: Sequence[ModeFidelity], timestep: float) -> str:
    """Mean wall time per step and the real-time factor of the whole ``simulate_contact``
    runs (recording and energy audit included; other load on the machine inflates it:
    ``tools/bench_sim.py --energy`` measures CPU time)."""
    mean = sum(r.step_us for r in rows) / len(rows)
    return (f"cost: {mean:.1f} us wall time per step of {1e3 * timestep:g} ms, "
            f"{1e6 * timestep / mean:.1f}x real time (whole runs, energy audit included)")


SPREAD_METRICS = {False: "corrected_rollers.final_velocity_error_rel",
                  True: "corrected_rollers.final_yaw_rate_error_rel"}
"""The metric of a sweep point whose spread :func:`sweep_spread` reports: the relative error
of the final velocity (translations) or yaw rate (rotations) against ``corrected_rollers``."""


def sweep_spread(folder: str) -> str:
    """A markdown table of a finished ``contact_sensitivity`` sweep: per mode and torque the
    least and largest error (:data:`SPREAD_METRICS`) over the sampled contact settings and
    their spread, max - min, in points of percent."""
    from mecanum_mj.sweep.store import read_results

    groups: dict[tuple[str, float], list[float]] = {}
    for row in read_results(folder).rows:
        if row["status"] != "ok":
            continue
        mode = row["scenario.mode"]
        value = float(row[SPREAD_METRICS[MODES[mode].yaw != 0]])
        groups.setdefault((mode, float(row["scenario.torque"])), []).append(100 * value)
    lines = ["| mode | torque N m | points | min % | max % | spread points |",
             "|---|---|---|---|---|---|"]
    for (mode, torque), values in sorted(groups.items(), key=lambda g: (-g[0][1], g[0][0])):
        lines.append(f"| {mode} | {torque:g} | {len(values)} | {min(values):.2f} | "
                     f"{max(values):.2f} | {max(values) - min(values):.2f} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--contact-preset", choices=PRESET_OPTIONS, default=DEFAULT_PRESET.value,
                        help=f"contact preset (default {DEFAULT_PRESET.value})")
    parser.add_argument("--torque", type=float, nargs="+", default=[0.5, 0.2],
                        help="torque per driven wheel [N m] (default 0.5 0.2)")
    parser.add_argument("--t-end", type=float, default=2.0, help="duration [s] (default 2)")
    parser.add_argument("--timestep", type=float, default=None,
                        help="contact timestep [s] (default: the preset's)")
    parser.add_argument("--integrator", default=None, help="contact integrator")
    parser.add_argument("--n-rollers", type=int, default=None, help="rollers per wheel")
    parser.add_argument("--no-halving", action="store_true",
                        help="skip the runs at half the timestep")
    parser.add_argument("--quick", action="store_true",
                        help="forward, strafe, diagonal and yaw only, 0.5 N m")
    parser.add_argument("--sweep-spread", metavar="DIR", default=None,
                        help="only print the spread per mode of a finished contact_sensitivity "
                             "sweep folder (the magnitude of the error, so it is the spread of "
                             "|error| where an error changes sign)")
    args = parser.parse_args(argv)
    if args.sweep_spread is not None:
        print(sweep_spread(args.sweep_spread))
        return
    params = VehicleParams()
    if args.n_rollers is not None:
        params = dataclasses.replace(params, n_rollers=args.n_rollers)
    contact = ContactParams.preset(args.contact_preset)
    if args.timestep is not None:
        contact = contact.replace(timestep=args.timestep)
    if args.integrator is not None:
        contact = contact.replace(integrator=args.integrator)
    reference = ContactParams.preset("reference").replace(
        **{k: v for k, v in contact.flat().items() if k != "timestep"})
    compare_ref = reference if reference != contact else None
    modes = ["north", "east", "north_east", "rotate_ccw"] if args.quick else None
    torques = [0.5] if args.quick else args.torque
    print(f"contact ({args.contact_preset}): timestep {contact.solver.timestep:g} s, "
          f"{contact.solver.integrator}, {contact.solver.cone} cone, impratio "
          f"{contact.solver.impratio:g}, solref {contact.softness.solref}, solimp "
          f"{contact.softness.solimp}; n = {params.n_rollers}; {args.t_end:g} s from rest")
    for t in torques:
        rows = measure(params, contact, t, t_end=args.t_end, modes=modes,
                       halving=not args.no_halving, reference=compare_ref)
        print(format_table(rows, t))
        print(format_cost(rows, contact.solver.timestep))
        print()


if __name__ == "__main__":
    main()
