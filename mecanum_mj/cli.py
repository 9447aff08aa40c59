"""The mecanum-mj command line: compare the contact model with the reduced model.

Commands: tour (the seed report's 25 s tour, the main job), modes (the ten Table 2 modes),
coast (spin and translate with no torque), csv (a torque profile from a file), track
(closed-loop tracking of a desired path by a controller designed on a reduced form), render
(frames, video and GIF of a saved run) and sweep (batch parameter sweeps).

Exit status, for every command (mecanum_mj.lifecycle): 2 for bad input (one line naming what
and where), 1 for a failed run (when and where; a full disk is named as such), 130 for
Ctrl-C and 143 for SIGTERM, after removing every partial file. An output folder is locked
while a run writes to it; a second run into it exits 2 naming the first one's process.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from analytic.core.bounds import check_samples, check_steps
from analytic.core.errors import ParameterError, parameters_named
from analytic.core.layout import LAYOUT_NAMES
from analytic.core.params import VehicleParams
from analytic.modes import MODE_NAMES
from analytic.reduced.forms import FORMS
from mecanum_mj import style
from mecanum_mj.lifecycle import ExitStatus, run_command


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (no usage dump) and exits 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(ExitStatus.BAD_INPUT, f"{self.prog}: error: {message}\n")


def _positive(kind: type = float) -> Any:
    """An argparse type: a finite number > 0 of ``kind``."""

    def parse(text: str) -> Any:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a {kind.__name__}") from None
        if not value > 0 or value != value or value in (float("inf"),):
            raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
        return value

    return parse


def _add_vehicle_options(p: argparse.ArgumentParser) -> None:
    from mecanum_mj.model.params import COLLISION_OPTIONS, DEFAULT_PRESET, PRESET_OPTIONS

    g = p.add_argument_group("vehicle and contact model")
    g.add_argument("--rollers", type=int, default=None, metavar="N",
                   help=f"rollers per wheel (default {VehicleParams().n_rollers})")
    g.add_argument("--roller-layout", choices=LAYOUT_NAMES, default=None,
                   help="floor rollers forming a diamond (the seed's, default) or an X "
                        "(Lin & Shih's printed gamma signs: wheels on the wrong corners)")
    g.add_argument("--collision", choices=COLLISION_OPTIONS, default=None,
                   help="roller collision shape")
    g.add_argument("--roller-phase", choices=("in_phase", "random"), default=None,
                   help="roller phase of the four wheels")
    g.add_argument("--seed", type=int, default=None, help="seed of random roller phases")
    g.add_argument("--contact-preset", choices=PRESET_OPTIONS, default=None,
                   help="contact-model settings: reference (0.25 ms, converged) or fast "
                        "(2 ms, within 0.07 %% of reference in the 2 s Table 2 modes' final "
                        "speed, about 1 %% of the path on the 25 s tour); default "
                        f"{DEFAULT_PRESET.value}; "
                        "the options here override it")
    g.add_argument("--timestep", type=_positive(), default=None, metavar="S",
                   help="contact-model timestep [s] (default: the preset's)")


def _model_names() -> tuple[str, ...]:
    from mecanum_mj.comparison.models import MODEL_NAMES

    return MODEL_NAMES


def _add_output_options(p: argparse.ArgumentParser, default_out: str | None) -> None:
    g = p.add_argument_group("outputs")
    g.add_argument("--out", default=default_out, metavar="DIR",
                   help="output folder (MCAP, summary.json, plots)"
                   + (f"; default {default_out}" if default_out else "; default: print only"))
    g.add_argument("--video", action="store_true",
                   help="render an MP4 and a GIF (and log frames to the MCAP); without --out "
                   "they go to runs/<command>")
    g.add_argument("--log-rate", type=_positive(), default=100.0, metavar="HZ",
                   help="MCAP logging rate [Hz] (default 100)")
    g.add_argument("--forms", nargs="+", default=None, choices=_model_names(), metavar="FORM",
                   help="models to compare with the contact model: reduced-model forms and "
                   f"the rigid finite-roller model ({', '.join(_model_names())}; default all)")
    g.add_argument("--json", action="store_true", help="print JSON instead of a table")
    _add_live_options(p)


def _add_live_options(p: argparse.ArgumentParser) -> None:
    from mecanum_mj.log.live import DEFAULT_HOST, DEFAULT_PORT

    g = p.add_argument_group("live view (Foxglove app)")
    g.add_argument("--live", action="store_true",
                   help="serve the run's channels to the Foxglove app over a WebSocket as "
                   "they are logged (prints the link to open); without --out the files go to "
                   "runs/<command>")
    g.add_argument("--live-host", default=DEFAULT_HOST, metavar="ADDR",
                   help=f"address to bind (default {DEFAULT_HOST}, this machine only)")
    g.add_argument("--live-port", type=int, default=DEFAULT_PORT, metavar="PORT",
                   help=f"WebSocket port (default {DEFAULT_PORT})")
    g.add_argument("--live-speed", type=_positive(), default=1.0, metavar="X",
                   help="simulated seconds per wall-clock second (default 1: real time)")


@contextlib.contextmanager
def _live_server(args: argparse.Namespace) -> Iterator[Any]:
    """The :class:`~mecanum_mj.log.LiveServer` asked for by ``--live``, or None; prints the
    Foxglove link on stderr."""
    if not getattr(args, "live", False):
        yield None
        return
    from mecanum_mj.log.live import LiveOptions, LiveServer

    with LiveServer(LiveOptions(host=args.live_host, port=args.live_port,
                                speed=args.live_speed)) as live:
        print(f"live view: open {live.app_url()} (or connect the Foxglove app to {live.url})",
              file=sys.stderr, flush=True)
        yield live


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mecanum-mj``."""
    parser = _Parser(prog="mecanum-mj", description=__doc__,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("tour", help="the seed's 25 s tour on both models (the default job); "
                       "its legs fix its length, so it takes no --duration")
    p.add_argument("--torque", type=_positive(), default=None, metavar="N_M",
                   help="torque per driven wheel [N m] (default 0.2)")
    p.add_argument("--friction", type=float, default=None, metavar="N",
                   help="wheel Coulomb friction f_i [N] (default 2.6; 0 for none)")
    _add_vehicle_options(p)
    _add_output_options(p, "runs/tour")

    p = sub.add_parser("modes", help="the ten Table 2 modes from rest on both models")
    p.add_argument("--torque", type=_positive(), default=0.5, metavar="N_M",
                   help="torque per driven wheel [N m] (default 0.5)")
    p.add_argument("--duration", type=_positive(), default=2.0, metavar="S",
                   help="duration of each mode [s] (default 2)")
    p.add_argument("--mode", nargs="+", choices=MODE_NAMES, default=None, metavar="MODE",
                   help=f"run only these modes ({', '.join(MODE_NAMES)})")
    p.add_argument("--reduced-only", action="store_true",
                   help="run only the reduced-model forms and finite_rollers (no contact model)")
    _add_vehicle_options(p)
    _add_output_options(p, None)

    p = sub.add_parser("coast", help="spin and translate with no torque (gyroscopic term)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="initial forward speed [m/s] (default 1)")
    p.add_argument("--spin", type=float, default=2.0, help="initial yaw rate [rad/s] (default 2)")
    p.add_argument("--duration", type=_positive(), default=3.0, metavar="S",
                   help="duration [s] (default 3)")
    _add_vehicle_options(p)
    _add_output_options(p, "runs/coast")

    p = sub.add_parser("csv", help="a torque profile from a CSV file (t,tau1..tau4)")
    p.add_argument("file", help="CSV with header t,tau1,tau2,tau3,tau4 (s, N m)")
    p.add_argument("--duration", type=_positive(), default=None, metavar="S",
                   help="run length [s] (default: the last time in the file)")
    _add_vehicle_options(p)
    _add_output_options(p, None)

    _add_track_parser(sub)

    p = sub.add_parser("render", help="frames, MP4 and GIF of a saved run")
    p.add_argument("run", help="a run folder (or its run.npz) written with --out")
    p.add_argument("--camera", default="track", help="camera name (track, overview)")
    p.add_argument("--width", type=_positive(int), default=640, help="pixels (default 640)")
    p.add_argument("--height", type=_positive(int), default=480, help="pixels (default 480)")
    p.add_argument("--fps", type=_positive(), default=30.0,
                   help="frames per simulated second (default 30)")
    p.add_argument("--shadows", action="store_true", help="cast shadows (about 4x slower)")
    p.add_argument("--ghost", default=style.DEFAULT_GHOST,
                   help="compared model drawn as the ghost (a reduced form or "
                   "finite_rollers), or 'none'")
    p.add_argument("--video", default=None, metavar="PATH",
                   help="MP4 to write (default, when no output is named: <run>/<scenario>.mp4)")
    p.add_argument("--gif", default=None, metavar="PATH", help="GIF to write")
    p.add_argument("--png-dir", default=None, metavar="DIR", help="folder for PNG frames")

    from mecanum_mj.sweep import cli as sweep_cli

    p = sub.add_parser("sweep", help="a batch parameter sweep described in a TOML file")
    sweep_cli.add_arguments(p)
    return parser


def _add_track_parser(sub: Any) -> None:
    from analytic.tracking.control import ControllerKind
    from mecanum_mj.model.params import ContactPreset
    from mecanum_mj.tracking import DEFAULT_PLANTS, PATH_NAMES, PLANT_NAMES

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
    p.add_argument("--duration", type=_positive(), default=None, metavar="S",
                   help="run length [s] (default: the path's duration)")
    g = p.add_argument_group("outputs")
    g.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (MCAP, summary.json, plots); default: print only")
    g.add_argument("--video", action="store_true",
                   help="render an MP4 and a GIF of the contact model; without --out they "
                   "go to runs/track")
    g.add_argument("--log-rate", type=_positive(), default=100.0, metavar="HZ",
                   help="MCAP logging rate [Hz] (default 100)")
    g.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _gains(kind: str, pairs: Sequence[str]) -> Any:
    """The gains dataclass of ``kind`` with the ``NAME=VALUE`` changes (None: defaults)."""
    import dataclasses

    from analytic.tracking.control import AdaptiveGains, ComputedTorqueGains, ControllerKind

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


def _track_specs(args: argparse.Namespace) -> list[Any]:
    from analytic.core.params import NUM_WHEELS
    from analytic.tracking.control import LoopSettings, SensorNoise
    from mecanum_mj.scenarios import TOUR_FRICTION
    from mecanum_mj.tracking import DEFAULT_PLANTS, TrackSpec, contact_for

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
    friction = float(TOUR_FRICTION if args.friction is None else args.friction)
    params = VehicleParams().replace(f=(friction,) * NUM_WHEELS)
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


_TRACK_OPTIONS = {"t_end": "--duration", "control_rate": "--control-rate",
                  "torque_limit": "--torque-limit"}
"""The options of ``track`` by the field of :class:`~mecanum_mj.tracking.TrackSpec` or
:class:`~analytic.tracking.control.LoopSettings` they set, for messages."""


_TRACK_HEADER = ["design", "plant", "RMS pos mm", "max pos mm", "RMS head deg",
                 "max head deg", "RMS tau N m", "peak tau N m", "saturated"]


def _track_rows(result: Any) -> list[list[str]]:
    rows = []
    for plant, run in result.runs.items():
        m = run.metrics
        rows.append([result.spec.design_form, plant, f"{1e3 * m.rms_position_error_m:.3f}",
                     f"{1e3 * m.max_position_error_m:.3f}",
                     f"{math.degrees(m.rms_heading_error_rad):.4f}",
                     f"{math.degrees(m.max_heading_error_rad):.4f}", f"{m.rms_torque_Nm:.3f}",
                     f"{m.peak_torque_Nm:.3f}", "yes" if m.saturated else "no"])
    return rows


def _plant_progress(spec: Any, advance: Callable[[float], None]
                    ) -> Callable[[str, float], None]:
    """A run's (plant, t) progress as time along all its plants' runs, one after another."""
    order = {name: i for i, name in enumerate(spec.plants)}

    def report(plant: str, t: float) -> None:
        advance(order[plant] * spec.duration + t)

    return report


def _cmd_track(args: argparse.Namespace) -> int:
    from mecanum_mj.files import write_json
    from mecanum_mj.outputs import output_folder
    from mecanum_mj.tracking import run_tracking
    from mecanum_mj.tracking.outputs import write_track_outputs

    specs = _track_specs(args)
    if args.video and "contact" not in specs[0].plants:
        raise ParameterError("--video", True, "renders the contact model: add contact to "
                             "--plants")
    if args.video and not args.out:
        args.out = "runs/track"
    if args.out:  # the MCAP's samples, refused before the runs rather than after them
        check_samples("--log-rate", args.log_rate, specs[0].duration, args.log_rate)
    results = []
    with output_folder(args.out or None) as out:
        for spec in specs:
            total = spec.duration * len(spec.plants)
            with _bar(f"{spec.name} ({spec.design_form})", total,
                      not args.json and total >= 5) as advance:
                result = run_tracking(spec, progress=_plant_progress(spec, advance))
            if out is not None:
                folder = out if len(specs) == 1 else out / spec.design_form
                write_track_outputs(result, folder, log_rate=args.log_rate, video=args.video)
            results.append(result)
        if out is not None and len(specs) > 1:
            write_json(out / "summary.json", {r.spec.design_form: r.summary() for r in results})
    if args.json:
        print(json.dumps([{"design_form": r.spec.design_form, **r.summary()} for r in results],
                         default=float, indent=1))
        return 0
    spec = results[0].spec
    print(f"{spec.name}: {spec.metadata()['controller']}, {spec.loop.control_rate:g} Hz, "
          f"|tau| <= {spec.loop.torque_limit:g} N m, contact preset {args.contact_preset}")
    print(_table([row for r in results for row in _track_rows(r)], _TRACK_HEADER))
    if out is not None:
        print(f"outputs in {out}")
    return 0


def _vehicle(args: argparse.Namespace) -> VehicleParams:
    params = VehicleParams()
    if getattr(args, "rollers", None) is not None:
        params = params.replace(n_rollers=args.rollers)
    if getattr(args, "roller_layout", None) is not None:
        params = params.replace(roller_layout=args.roller_layout)
    return params


def _contact(args: argparse.Namespace) -> Any:
    from mecanum_mj.model.params import DEFAULT_PRESET, ContactParams

    changes = {}
    for arg, field in (("collision", "collision"), ("roller_phase", "roller_phase"),
                       ("seed", "seed"), ("timestep", "timestep")):
        value = getattr(args, arg, None)
        if value is not None:
            changes[field] = value
    if changes.get("seed") is not None and "roller_phase" not in changes:
        changes["roller_phase"] = "random"
    preset = getattr(args, "contact_preset", None) or DEFAULT_PRESET
    return ContactParams.preset(preset, **changes)


def _fraction(entry: Any) -> str:
    """An energy entry's ``dissipated_fraction`` in percent, or ``-`` where it does not
    apply (no books, or no motor work, as when coasting)."""
    value = None if entry is None else entry.get("dissipated_fraction")
    if value is None or not math.isfinite(value):
        return "-"
    return _pct(value)


def _pct(value: float) -> str:
    return f"{100 * value:7.2f}"


_NUMBER = re.compile(r"[+-]?\d+(\.\d*)?(e[+-]?\d+)?|-")


def _table(rows: Sequence[Sequence[str]], header: Sequence[str]) -> str:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    # Columns of numbers align right (header too), columns of names left.
    numeric = [all(_NUMBER.fullmatch(str(r[i]).strip()) for r in rows) for i in range(len(header))]

    def fmt(cells: Sequence[str]) -> str:
        return "  ".join(str(c).rjust(w) if num else str(c).ljust(w)
                         for c, w, num in zip(cells, widths, numeric, strict=True))

    line = fmt(header)
    out = [line, "-" * len(line), *(fmt(r) for r in rows)]
    return "\n".join(out)


def _comparison_rows(comparison: Any) -> list[list[str]]:
    """One table row per compared model, its errors against the contact model, its
    headline against ``finite_rollers`` when that is compared and the share of the motor
    work it dissipates beyond wheel friction (models with energy books); then a row
    ``contact`` with the contact model's headline against ``finite_rollers`` and its
    dissipation. Relative errors of a motion the
    run does not make (the heading of a translation, the path of a rotation in place; see
    :func:`mecanum_mj.comparison.motions`) divide by nothing meaningful and are left out ("-")."""
    from mecanum_mj.comparison import energy_summary

    rows = []
    planar, yaw = comparison.motions
    dash = "-"
    exact = comparison.metrics_vs_finite_rollers
    energy = energy_summary(comparison)
    for name, m in comparison.metrics.items():
        rows.append([
            comparison.scenario.name, name,
            _pct(m.final_position_error_rel) if planar else dash,
            _pct(m.final_velocity_error_rel) if planar else dash,
            _pct(m.distance_ratio) if planar else dash,
            f"{math.degrees(m.final_heading_error):+.2f}",
            _pct(m.final_heading_error_rel) if yaw else dash,
            _pct(m.final_yaw_rate_error_rel) if yaw else dash,
            _pct(m.turn_ratio) if yaw else dash,
            _pct(m.headline),
            _pct(exact[name].headline) if name in exact else dash,
            _fraction(energy.get(name)),
        ])
    if "contact" in exact or "contact" in energy:
        rows.append([comparison.scenario.name, "contact", *[dash] * 8,
                     _pct(exact["contact"].headline) if "contact" in exact else dash,
                     _fraction(energy.get("contact"))])
    return rows


_BAR = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} {unit} [{elapsed}<{remaining}]"

_HEADER = ["scenario", "model", "pos err %", "vel err %", "path %", "dtheta deg",
           "head err %", "yaw-rate err %", "turn %", "vs contact %", "vs finite_rollers %",
           "diss %"]
"""Columns of the printed comparison: the errors against the contact model, then the
headline errors against the contact model and against ``finite_rollers``, then the share
of motor work dissipated beyond wheel friction (contact model: its soft contacts;
``finite_rollers``: its hand-over impacts)."""


@contextlib.contextmanager
def _bar(label: str, total: float, shown: bool) -> Iterator[Callable[[float], None]]:
    """A progress bar over simulated time on stderr; yields the callback that advances it to
    a time [s]. Not shown for short runs, several runs (they get a run bar) or JSON output."""
    from tqdm import tqdm

    with tqdm(total=round(total, 3), desc=label, unit="sim s", file=sys.stderr, leave=False,
              bar_format=_BAR, disable=not shown) as bar:

        def advance(t: float) -> None:
            target = round(min(t, bar.total), 3)
            if target > bar.n:
                bar.update(target - bar.n)
                bar.n = target  # exactly: the sum of the increments may round past the total

        yield advance


def _run_comparisons(args: argparse.Namespace, scenarios: Sequence[Any]) -> int:
    from tqdm import tqdm

    from mecanum_mj.comparison import DEFAULT_FORMS, compare
    from mecanum_mj.files import write_json
    from mecanum_mj.outputs import output_folder, write_outputs
    from mecanum_mj.render.scene import DEFAULT_GHOST

    params = _vehicle(args)
    contact = _contact(args)
    forms = tuple(args.forms) if args.forms else DEFAULT_FORMS
    ghost = DEFAULT_GHOST if DEFAULT_GHOST in forms else forms[-1]
    if (args.video or args.live) and not args.out:
        args.out = f"runs/{args.command}"  # a video or a live view needs a folder to go to
    for scenario in scenarios:
        _check_work(args, scenario, contact)
    results = []
    with output_folder(args.out or None) as out, _live_server(args) as live:
        progress = tqdm(scenarios, desc="runs", unit="run", file=sys.stderr,
                        disable=len(scenarios) < 2 or args.json)
        for scenario in progress:
            progress.set_postfix_str(scenario.name)
            single = len(scenarios) == 1 and not args.json
            with _bar(f"{scenario.name}: contact, then reduced models", 2 * scenario.duration,
                      single and scenario.duration >= 5) as advance:
                comparison = compare(params, contact, scenario, models=forms, progress=advance)
            if out is not None:
                folder = out if len(scenarios) == 1 else out / scenario.name
                with _bar(f"{scenario.name}: rendering", scenario.duration,
                          single and args.video) as rendered:
                    write_outputs(comparison, folder, log_rate=args.log_rate, video=args.video,
                                  ghost=ghost, progress=rendered, live=live)
            results.append(comparison)
        if out is not None and len(scenarios) > 1:
            write_json(out / "summary.json", {c.scenario.name: c.summary() for c in results})
    if args.json:
        print(json.dumps([{"scenario": c.scenario.name, **c.summary()} for c in results],
                         default=float, indent=1))
        return 0
    rows = [row for c in results for row in _comparison_rows(c)]
    print(_table(rows, _HEADER))
    for c in results:
        if c.scenario.kind == "coast":
            turns = [f"{name} {turn:+.2f} deg" for name, model in c.summary()["models"].items()
                     if (turn := model["velocity_turn_deg"]) is not None]
            print(f"{c.scenario.name}: velocity turned by " + ", ".join(turns))
    bad = [f"{c.scenario.name}:{n}" for c in results for n, d in c.directions.items()
           if not d.passed]
    if any(c.directions for c in results):
        print("Table 2 direction check:", "all models move the way Eq. 1 predicts for "
              f"the {params.layout_name} layout" if not bad else "FAILED for " + ", ".join(bad))
    if out is not None:
        print(f"outputs in {out}")
    return 0




def _check_work(args: argparse.Namespace, scenario: Any, contact: Any) -> None:
    """Refuse, before any run starts, a scenario shorter than one recording interval or one
    whose steps or logged samples exceed :mod:`analytic.core.bounds` (naming the option)."""
    from mecanum_mj.comparison import RECORD_DT

    duration = float(scenario.duration)
    if duration < RECORD_DT:
        raise ParameterError("--duration", duration,
                             f"must be at least one recording interval ({RECORD_DT:g} s)")
    timestep = contact.solver.timestep
    if getattr(args, "timestep", None) is not None:
        blame, value = "--timestep", timestep
    elif args.command == "csv" and args.duration is None:  # the file's last time sets it
        blame, value = "csv", args.file
    else:
        blame, value = "--duration", duration
    check_steps(blame, value, duration, timestep)
    if getattr(args, "out", None):
        check_samples("--log-rate", args.log_rate, duration, args.log_rate)


def _run_modes_reduced(args: argparse.Namespace) -> int:
    from analytic.modes import run_finite_roller_modes, run_modes
    from analytic.reduced.forms import FORMS
    from mecanum_mj.comparison import DEFAULT_FORMS, FINITE_ROLLERS, RECORD_DT

    allowed = (*FORMS, FINITE_ROLLERS)
    if args.forms and any(f not in allowed for f in args.forms):
        raise ParameterError("--forms", " ".join(args.forms),
                             f"with --reduced-only must be among {', '.join(allowed)}")
    models = tuple(args.forms) if args.forms else tuple(f for f in DEFAULT_FORMS
                                                         if f in allowed)
    if args.duration < RECORD_DT:
        raise ParameterError("--duration", args.duration,
                             f"must be at least one recording interval ({RECORD_DT:g} s)")
    modes = args.mode or MODE_NAMES
    forms = [m for m in models if m != FINITE_ROLLERS]
    records = run_modes(forms, params=_vehicle(args), torque=args.torque,
                        duration=args.duration, modes=modes) if forms else []
    if FINITE_ROLLERS in models:
        exact = run_finite_roller_modes(params=_vehicle(args), torque=args.torque,
                                        duration=args.duration, modes=modes)
        order = {name: i for i, name in enumerate(models)}
        records = sorted([*records, *exact], key=lambda r: (modes.index(r.mode),
                                                            order[r.form]))
    if args.json:
        print(json.dumps([r.as_dict() for r in records], indent=1))
        return 0
    rows = [[r.mode, r.label, r.form, f"{r.t_end:g}", f"{r.q[0]:+.4f}", f"{r.q[1]:+.4f}",
             f"{r.q[2]:+.4f}", f"{r.qdot[0]:+.4f}", f"{r.qdot[1]:+.4f}", f"{r.qdot[2]:+.4f}"]
            for r in records]
    print(_table(rows, ["mode", "Table 2", "form", "t [s]", "x [m]", "y [m]", "theta",
                        "xdot", "ydot", "thetadot"]))
    return 0


def _cmd_tour(args: argparse.Namespace) -> int:
    from mecanum_mj.scenarios import TOUR_FRICTION, TOUR_TORQUE, tour

    scenario = tour(torque=args.torque or TOUR_TORQUE,
                    friction=TOUR_FRICTION if args.friction is None else args.friction)
    return _run_comparisons(args, [scenario])


def _print_mode_effects(args: argparse.Namespace) -> None:
    from analytic.modes import format_mode_effects, mode_effects

    if not args.json:
        print("What each Table 2 pattern does on this vehicle (Eq. 1, 1 N m per driven "
              "wheel, from rest):")
        print(format_mode_effects(mode_effects(_vehicle(args), args.mode or MODE_NAMES)))
        print()


def _cmd_modes(args: argparse.Namespace) -> int:
    contact = _contact(args)  # checks the contact options even when they go unused
    _print_mode_effects(args)
    if args.reduced_only:
        if contact != type(contact)():
            raise ParameterError("--reduced-only", "with contact-model options",
                                 "drop --collision/--roller-phase/--seed/--timestep/"
                                 "--contact-preset, or "
                                 "--reduced-only")
        return _run_modes_reduced(args)
    from mecanum_mj.scenarios import mode_scenario

    scenarios = [mode_scenario(m, torque=args.torque, duration=args.duration)
                 for m in args.mode or MODE_NAMES]
    return _run_comparisons(args, scenarios)


def _cmd_coast(args: argparse.Namespace) -> int:
    from mecanum_mj.scenarios import coast

    return _run_comparisons(args, [coast(speed=args.speed, spin=args.spin, duration=args.duration)])


def _cmd_csv(args: argparse.Namespace) -> int:
    from mecanum_mj.scenarios import csv_scenario

    return _run_comparisons(args, [csv_scenario(args.file, duration=args.duration)])


def _cmd_render(args: argparse.Namespace) -> int:
    from mecanum_mj import render
    from mecanum_mj.files import made_folder, output_set, safe_name
    from mecanum_mj.outputs import load_arrays, render_comparison
    from mecanum_mj.render.sinks import check_target

    for option, path, suffix in (("--video", args.video, ".mp4"), ("--gif", args.gif, ".gif")):
        if path:
            check_target(path, (suffix,), name=option)
    tracks, rollers, params, contact, scenario = load_arrays(args.run)
    ghost = None if args.ghost == "none" else args.ghost
    if ghost is not None and ghost not in tracks:
        raise ParameterError("--ghost", ghost, f"must be one of "
                             f"{', '.join(n for n in tracks if n != 'contact')} or none")
    if not (args.video or args.gif or args.png_dir):
        base = Path(args.run) if Path(args.run).is_dir() else Path(args.run).parent
        args.video = str(base / f"{safe_name(scenario.get('name', 'run'))}.mp4")
    t = tracks["contact"].t
    check_samples("--fps", args.fps, float(t[-1] - t[0]), args.fps)
    options = render.RenderOptions(width=args.width, height=args.height, fps=args.fps,
                                   camera=args.camera, shadows=args.shadows,
                                   ghost=ghost is not None)
    from mecanum_mj.scenarios import tour

    phases = tour().phase_starts() if scenario.get("kind") == "tour" else ()
    # Every output of the render appears when all are complete, or none (and no folder
    # made for the frames) when it fails.
    with output_set(), contextlib.ExitStack() as stack:
        if args.png_dir:
            stack.enter_context(made_folder(args.png_dir, "--png-dir"))
        render_comparison(tracks, rollers, params, contact, ghost=ghost, phases=phases,
                          video=Path(args.video) if args.video else None,
                          gif=Path(args.gif) if args.gif else None,
                          png_dir=Path(args.png_dir) if args.png_dir else None,
                          options=options)
    for label, path in (("video", args.video), ("gif", args.gif), ("frames", args.png_dir)):
        if path:
            print(f"{label}: {path}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from mecanum_mj.sweep import cli as sweep_cli

    return sweep_cli.run(args)


_COMMANDS = {"tour": _cmd_tour, "modes": _cmd_modes, "coast": _cmd_coast, "csv": _cmd_csv,
             "track": _cmd_track, "render": _cmd_render, "sweep": _cmd_sweep}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mecanum-mj`` console script; returns the exit status (see
    :mod:`mecanum_mj.lifecycle` for the policy every command follows)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_command(args.command, lambda: _COMMANDS[args.command](args))


if __name__ == "__main__":
    sys.exit(main())
