"""``mecanum-mj track PATH``: closed-loop tracking of a desired path by a controller
designed on a reduced form, on every plant."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from typing import Any

from analytic.core.bounds import check_samples
from analytic.core.errors import ParameterError, parameters_named
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import FORMS
from analytic.tracking.control import (
    AdaptiveGains,
    ComputedTorqueGains,
    ControllerKind,
    LoopSettings,
    SensorNoise,
)
from mecanum_mj import files
from mecanum_mj.cli.exports import (
    add_export_options,
    check_exports,
    finish_exports,
    write_exports,
)
from mecanum_mj.cli.options import positive
from mecanum_mj.cli.printing import progress_bar, table
from mecanum_mj.fit.vehicle_file import read_vehicle
from mecanum_mj.model.params import ContactPreset
from mecanum_mj.outputs import output_folder
from mecanum_mj.scenarios import TOUR_FRICTION
from mecanum_mj.tracking import (
    DEFAULT_PLANTS,
    PATH_NAMES,
    PLANT_NAMES,
    TrackResult,
    TrackSpec,
    contact_for,
    run_tracking,
)
from mecanum_mj.tracking.outputs import ordered_tracks, write_track_outputs

_TRACK_OPTIONS = {"t_end": "--duration", "control_rate": "--control-rate",
                  "torque_limit": "--torque-limit"}
"""The options of ``track`` by the field of :class:`~mecanum_mj.tracking.TrackSpec` or
:class:`~analytic.tracking.control.LoopSettings` they set, for messages."""

_HEADER = ["design", "plant", "RMS pos mm", "max pos mm", "RMS head deg",
           "max head deg", "RMS tau N m", "peak tau N m", "saturated"]


def add_parser(sub: Any) -> None:
    """Add the ``track`` command to the subcommands ``sub``."""
    p = sub.add_parser("track", help="closed-loop tracking of a desired path on every plant")
    p.add_argument("path", help=f"desired path: {', '.join(PATH_NAMES)}, or a CSV file of "
                   "t,x,y,theta (s, m, m, rad)")
    p.add_argument("--controller", choices=[k.value for k in ControllerKind],
                   default="computed_torque", help="control law (default computed_torque)")
    p.add_argument("--design-form", nargs="+", choices=tuple(FORMS), default=None,
                   metavar="FORM", help="reduced form(s) the law is designed on, one run "
                   f"each ({', '.join(FORMS)}; default corrected_rollers)")
    p.add_argument("--plants", nargs="+", choices=PLANT_NAMES, default=None, metavar="PLANT",
                   help=f"plants to run it on, of {', '.join(PLANT_NAMES)} (default "
                   f"{', '.join(DEFAULT_PLANTS)})")
    p.add_argument("--control-rate", type=float, default=200.0, metavar="HZ",
                   help="controller sampling rate [Hz], zero-order hold (default 200)")
    p.add_argument("--torque-limit", type=float, default=1.0, metavar="N_M",
                   help="wheel torque limit [N m] (default 1)")
    p.add_argument("--gain", action="append", default=[], metavar="NAME=VALUE",
                   help="a gain of the law (computed torque: omega_position, zeta_position, "
                   "omega_heading, zeta_heading; adaptive: position_rate, velocity_rate, "
                   "coupling, sigma, damping, ...); repeatable")
    p.add_argument("--noise", type=float, nargs="+", default=None, metavar="STD",
                   help="sensor noise standard deviations: position [m], then heading "
                   "[rad], velocity [m/s], yaw rate [rad/s] (missing ones 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (default 0)")
    p.add_argument("--contact-preset", choices=[c.value for c in ContactPreset],
                   default="reference", help="contact-model settings (default reference, "
                   "0.25 ms steps; fast: 2 ms, shortened to divide the control period)")
    p.add_argument("--friction", type=float, default=None, metavar="N",
                   help="wheel Coulomb friction f_i of the vehicle and the designs [N] "
                   "(default 2.6, the tour's)")
    p.add_argument("--rollers", type=int, default=None, metavar="N",
                   help=f"rollers per wheel (default {VehicleParams().n_rollers})")
    p.add_argument("--vehicle", default=None, metavar="FILE",
                   help="vehicle file (TOML, as `mecanum-mj fit` writes it); --friction and "
                   "--rollers apply on top")
    p.add_argument("--duration", type=positive(), default=None, metavar="S",
                   help="run length [s] (default: the path's duration)")
    g = p.add_argument_group("outputs")
    g.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (MCAP, summary.json, plots); default: print only")
    g.add_argument("--video", action="store_true",
                   help="render an MP4 and a GIF of the contact model; without --out they "
                   "go to runs/track")
    g.add_argument("--log-rate", type=positive(), default=100.0, metavar="HZ",
                   help="MCAP logging rate [Hz] (default 100)")
    g.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_export_options(g)


def _gains(kind: str, pairs: Sequence[str]) -> Any:
    """The gains dataclass of ``kind`` with the ``NAME=VALUE`` changes (None: defaults)."""
    k = ControllerKind.parse(kind)
    if k is ControllerKind.FEEDFORWARD:
        if pairs:
            raise ParameterError("--gain", pairs[0], "feed-forward takes no gains")
        return None
    cls = ComputedTorqueGains if k is ControllerKind.COMPUTED_TORQUE else AdaptiveGains
    fields = [f.name for f in dataclasses.fields(cls) if f.name != "adaptation"]
    changes: dict[str, Any] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        if not sep or name not in fields:
            raise ParameterError("--gain", pair, f"must be NAME=VALUE with NAME one of "
                                 f"{', '.join(fields)} ({k.value})")
        try:
            changes[name] = float(text)
        except ValueError:
            raise ParameterError(f"--gain {name}", text, "must be a number") from None
    return cls(**changes)


def _specs(args: argparse.Namespace) -> list[TrackSpec]:
    noise_std = list(args.noise or [])
    if len(noise_std) > 4:
        raise ParameterError("--noise", noise_std, "takes at most 4 numbers (position, "
                             "heading, velocity, yaw rate)")
    noise_std += [0.0] * (4 - len(noise_std))
    position, heading, velocity, yaw_rate = noise_std
    noise = SensorNoise(position_std=position, heading_std=heading, velocity_std=velocity,
                        yaw_rate_std=yaw_rate, seed=args.seed)
    with parameters_named(_TRACK_OPTIONS):
        loop = LoopSettings(control_rate=args.control_rate, torque_limit=args.torque_limit,
                            noise=noise)
    params = VehicleParams() if args.vehicle is None else read_vehicle(args.vehicle)
    if args.vehicle is None or args.friction is not None:
        friction = float(TOUR_FRICTION if args.friction is None else args.friction)
        params = params.replace(f=(friction,) * NUM_WHEELS)
    if args.rollers is not None:
        params = params.replace(n_rollers=args.rollers)
    gains = _gains(args.controller, args.gain)
    contact = contact_for(args.contact_preset, loop)
    plants = tuple(args.plants) if args.plants else DEFAULT_PLANTS
    with parameters_named(_TRACK_OPTIONS):
        return [TrackSpec(path=args.path, controller=args.controller, design_form=design,
                          plants=plants, loop=loop, gains=gains, params=params,
                          contact=contact, t_end=args.duration)
                for design in (args.design_form or ["corrected_rollers"])]


def _rows(result: TrackResult) -> list[list[str]]:
    rows = []
    for plant, run in result.runs.items():
        m = run.metrics
        rows.append([result.spec.design_form, plant, f"{1e3 * m.rms_position_error_m:.3f}",
                     f"{1e3 * m.max_position_error_m:.3f}",
                     f"{math.degrees(m.rms_heading_error_rad):.4f}",
                     f"{math.degrees(m.max_heading_error_rad):.4f}", f"{m.rms_torque_Nm:.3f}",
                     f"{m.peak_torque_Nm:.3f}", "yes" if m.saturated else "no"])
    return rows


def _plant_progress(spec: TrackSpec, advance: Callable[[float], None]
                    ) -> Callable[[str, float], None]:
    """A run's (plant, t) progress as time along all its plants' runs, one after another."""
    order = {name: i for i, name in enumerate(spec.plants)}

    def report(plant: str, t: float) -> None:
        advance(order[plant] * spec.duration + t)

    return report


def run(args: argparse.Namespace) -> int:
    """Run the tracking asked for, one run per design form; returns the exit status."""
    specs = _specs(args)
    if args.video and "contact" not in specs[0].plants:
        raise ParameterError("--video", True, "renders the contact model: add contact to "
                             "--plants")
    if args.video and not args.out:
        args.out = "runs/track"
    if args.out:  # the MCAP's samples, refused before the runs rather than after them
        check_samples("--log-rate", args.log_rate, specs[0].duration, args.log_rate)
    check_exports(args)
    results = []
    rrd_runs: list[Any] = []
    with output_folder(args.out or None) as out:
        for spec in specs:
            total = spec.duration * len(spec.plants)
            with progress_bar(f"{spec.name} ({spec.design_form})", total,
                              not args.json and total >= 5) as advance:
                result = run_tracking(spec, progress=_plant_progress(spec, advance))
            if out is not None:
                folder = out if len(specs) == 1 else out / spec.design_form
                write_track_outputs(result, folder, log_rate=args.log_rate, video=args.video)
            write_exports(args, name=spec.design_form, tracks=ordered_tracks(result),
                          params=spec.params, contact=spec.contact, errors={},
                          several=len(specs) > 1, runs=rrd_runs)
            results.append(result)
        finish_exports(args, rrd_runs)
        if out is not None and len(specs) > 1:
            files.write_json(out / "summary.json",
                             {r.spec.design_form: r.summary() for r in results})
    if args.json:
        print(json.dumps([{"design_form": r.spec.design_form, **r.summary()} for r in results],
                         default=float, indent=1))
        return 0
    spec = results[0].spec
    print(f"{spec.name}: {spec.metadata()['controller']}, {spec.loop.control_rate:g} Hz, "
          f"|tau| <= {spec.loop.torque_limit:g} N m, contact preset {args.contact_preset}")
    print(table([row for r in results for row in _rows(r)], _HEADER))
    if out is not None:
        print(f"outputs in {out}")
    return 0
