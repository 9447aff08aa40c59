"""``mecanum-mj fit DATA... --form FORM --out DIR``: identify a reduced form's parameters
from logged runs, with what the runs identify, Gauss-Newton and leave-one-run-out
intervals, and held-out errors; with ``--model contact``, calibrate the MuJoCo vehicle
with ``mujoco.sysid`` (docs/fit.md)."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from typing import Any

from tqdm import tqdm

from analytic.core.errors import ParameterError, parameters_named
from analytic.fit import PARAMETERS, NoiseModel, Prior, Selection, design_programme
from analytic.reduced.forms import FORMS
from mecanum_mj.cli.options import contact_params, positive, vehicle_params
from mecanum_mj.cli.printing import table
from mecanum_mj.files import claimed_folder, output_set, write_json
from mecanum_mj.fit.contact import CONTACT_PARAMETERS, calibrate_contact
from mecanum_mj.fit.readers import BagTopics, read_logs
from mecanum_mj.fit.report import SUMMARY, VEHICLE
from mecanum_mj.fit.run import fit_logs
from mecanum_mj.fit.vehicle_file import write_vehicle
from mecanum_mj.lifecycle import ExitStatus
from mecanum_mj.log.ros2 import WHEEL_JOINTS
from mecanum_mj.model.params import PRESET_OPTIONS
from mecanum_mj.provenance import provenance

DEFAULT_PARAMS = ("m_b", "I_b")
"""The parameters fitted unless ``--params`` names others."""


def add_parser(sub: Any) -> None:
    """Add the ``fit`` command to the subcommands ``sub``."""
    p = sub.add_parser("fit", help="fit a reduced form's parameters to logged runs")
    p.add_argument("data", nargs="*", metavar="DATA",
                   help="run folders of this project (or a folder of them), ROS 2 bags "
                        "(folders with metadata.yaml) or .mcap files, or CSV logs "
                        "t,tau1..tau4,x,y,theta[,phidot1..phidot4]")
    p.add_argument("--form", choices=tuple(FORMS), default="corrected_rollers",
                   help="reduced form fitted (default corrected_rollers)")
    p.add_argument("--params", nargs="+", default=list(DEFAULT_PARAMS), metavar="NAME",
                   choices=tuple(dict.fromkeys([*PARAMETERS, *CONTACT_PARAMETERS])),
                   help=f"parameters to fit ({', '.join(PARAMETERS)}; with --model contact: "
                        f"{', '.join(CONTACT_PARAMETERS)}; default {' '.join(DEFAULT_PARAMS)})")
    p.add_argument("--model", choices=("reduced", "contact"), default="reduced",
                   help="fit the reduced --form (default) or calibrate the MuJoCo contact "
                        "model with mujoco.sysid (writes vehicle.toml, summary.json)")
    p.add_argument("--contact-preset", choices=PRESET_OPTIONS, default="fast",
                   help="starting contact settings of --model contact (default fast)")
    p.add_argument("--prior", nargs=3, action="append", default=[],
                   metavar=("NAME", "MEAN", "SIGMA"), help="a Gaussian prior on a fitted "
                   "parameter (repeatable)")
    p.add_argument("--bound", nargs=3, action="append", default=[],
                   metavar=("NAME", "LOW", "HIGH"), help="bounds of a fitted parameter "
                   "(repeatable)")
    p.add_argument("--holdout", nargs="+", default=[], metavar="DATA",
                   help="runs scored, not fitted (the held-out errors are always printed)")
    p.add_argument("--track", default="contact",
                   help="the model of a run folder to fit to (contact, finite_rollers, a "
                        "form; default contact)")
    b = p.add_argument_group("ROS 2 bags and MCAP files")
    b.add_argument("--joint-topic", default=None, metavar="TOPIC",
                   help="sensor_msgs/JointState topic: effort = wheel torques, velocity = "
                        "wheel speeds (default /<track>/joint_states, as --ros2-bag writes)")
    b.add_argument("--pose-topic", default=None, metavar="TOPIC",
                   help="nav_msgs/Odometry or geometry_msgs/PoseStamped topic of the "
                        "chassis pose (default /<track>/odom)")
    b.add_argument("--joints", nargs=4, default=list(WHEEL_JOINTS), metavar="NAME",
                   help=f"the wheel joints 1..4 (default {' '.join(WHEEL_JOINTS)})")
    p.add_argument("--noise-position", type=positive(), default=1e-3, metavar="M",
                   help="pose noise of x and y [m] (default 0.001)")
    p.add_argument("--noise-heading", type=positive(), default=math.radians(0.5),
                   metavar="RAD", help="heading noise [rad] (default 0.5 deg)")
    p.add_argument("--noise-torque", type=float, default=0.0, metavar="REL",
                   help="relative torque noise of the logs (default 0)")
    p.add_argument("--no-resample", action="store_true",
                   help="skip the leave-one-run-out refits")
    p.add_argument("--rollers", type=int, default=None, metavar="N",
                   help="rollers per wheel of the starting vehicle")
    p.add_argument("--vehicle", default=None, metavar="FILE",
                   help="starting vehicle file (TOML, as fit writes)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder: vehicle.toml, summary.json, fit.png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("excitation design (no DATA)")
    g.add_argument("--design", action="store_true",
                   help="propose the D-optimal programme of --segments runs from rest at "
                        "--torque-limit for --design-duration in all (writes design.json)")
    g.add_argument("--torque-limit", type=positive(), default=0.5, metavar="N_M",
                   help="torque of the designed runs [N m] (default 0.5)")
    g.add_argument("--design-duration", type=positive(), default=6.0, metavar="S",
                   help="time budget of the programme [s] (default 6)")
    g.add_argument("--segments", type=int, default=3, metavar="K",
                   help="runs in the programme (default 3)")


def _number(option: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(option, text, "must be a number") from None
    if not math.isfinite(value):
        raise ParameterError(option, text, "must be finite")
    return value


def selection(args: argparse.Namespace) -> Selection:
    """The freed parameters, priors and bounds of the options."""
    priors = {n: Prior(_number("--prior", m), _number("--prior", s)) for n, m, s in args.prior}
    bounds = {n: (_number("--bound", lo), _number("--bound", hi)) for n, lo, hi in args.bound}
    return Selection(names=tuple(args.params), priors=priors, bounds=bounds)


def _design(args: argparse.Namespace, sel: Selection) -> int:
    design, table2 = design_programme(selection=sel, params=vehicle_params(args),
                                      form=args.form, torque=args.torque_limit,
                                      duration=args.design_duration, segments=args.segments)
    rows = [[name, "design: " + " ".join(d.segments), f"{d.log_det:.4g}",
             " ".join(f"{n}={100 * s:.3g}%" for n, s in zip(sel.names, d.std, strict=True))]
            for name, d in (("design", design), ("Table 2 only", table2))]
    print(table([[r[0], r[1].split(": ")[1], r[2], r[3]] for r in rows],
                ["programme", "segments", "log det", "1-sigma relative"]))
    with claimed_folder(args.out) as folder, output_set():
        write_json(folder / "design.json", {
            "parameters": list(sel.names), "torque_limit": args.torque_limit,
            "duration": args.design_duration, "segments": args.segments,
            **{key: {"segments": list(d.segments), "log_det": d.log_det,
                     "std_relative": d.std.tolist()}
               for key, d in (("design", design), ("table2", table2))},
            "provenance": provenance()})
    print(f"outputs in {args.out}")
    return ExitStatus.OK


def _contact(args: argparse.Namespace, topics: BagTopics, noise: NoiseModel) -> int:
    """``--model contact``: calibrate the MuJoCo vehicle, print and write the result."""
    if args.holdout or args.prior or args.bound:
        raise ParameterError("--model", "contact", "takes no --holdout, --prior or --bound")
    runs = read_logs(args.data, track=args.track, topics=topics)
    found = calibrate_contact(runs, names=tuple(args.params), vehicle=vehicle_params(args),
                              contact=contact_params(args), noise=noise)
    print(table([[e.name, e.unit, f"{e.start:.6g}", f"{e.value:.6g}",
                  f"+-{e.half_width:.2g}"] for e in found.estimates],
                ["parameter", "unit", "start", "calibrated", "GN 95 %"]))
    print(f"rms weighted residual {found.rms:.3g}, {found.evaluations} evaluations, "
          f"{found.seconds:.1f} s")
    with claimed_folder(args.out) as folder, output_set():
        write_vehicle(folder / VEHICLE, found.vehicle)
        write_json(folder / SUMMARY, {
            "model": "contact", "runs": [r.name for r in runs],
            "parameters": {e.name: {"unit": e.unit, "start": e.start, "value": e.value,
                                    "gauss_newton_95": [e.value - e.half_width,
                                                        e.value + e.half_width]}
                           for e in found.estimates},
            "contact": found.contact.flat(), "rms_weighted_residual": found.rms,
            "evaluations": found.evaluations, "seconds": found.seconds,
            "provenance": provenance()})
    print(f"outputs in {args.out}")
    return ExitStatus.OK


def run(args: argparse.Namespace) -> int:
    """Run the fit the options describe; print the parameters and the held-out errors."""
    if args.model == "contact":
        if args.design or not args.data:
            raise ParameterError("--model", "contact", "calibrates against logs: give DATA "
                                 "and no --design")
        default = BagTopics.of_model(args.track)
        topics = BagTopics(joints=args.joint_topic or default.joints,
                           pose=args.pose_topic or default.pose, names=tuple(args.joints))
        return _contact(args, topics, NoiseModel(position=args.noise_position,
                                                 heading=args.noise_heading))
    sel = selection(args)
    if args.design:
        if args.data:
            raise ParameterError("DATA", " ".join(args.data), "--design takes no logs")
        return _design(args, sel)
    if not args.data:
        raise ParameterError("DATA", "none", "give at least one run folder or CSV log "
                             "(or --design)")
    with parameters_named({"noise torque": "--noise-torque"}):
        noise = NoiseModel(position=args.noise_position, heading=args.noise_heading,
                           torque=args.noise_torque)
    default = BagTopics.of_model(args.track)
    topics = BagTopics(joints=args.joint_topic or default.joints,
                       pose=args.pose_topic or default.pose, names=tuple(args.joints))
    with contextlib.ExitStack() as stack:
        bar = stack.enter_context(tqdm(total=100, desc="fit", unit="%", file=sys.stderr,
                                       leave=False, disable=args.no_progress))
        outcome = fit_logs(args.data, form=args.form, selection=sel, holdout=args.holdout,
                           params=vehicle_params(args), noise=noise, track=args.track,
                           out=args.out, resample=not args.no_resample, topics=topics,
                           progress=lambda f: bar.update(round(100 * f) - bar.n))
    result = outcome.result
    rows = []
    for e in result.estimates:
        if e.identified:
            rows.append([e.name, e.unit, f"{e.start:.6g}", f"{e.value:.6g}",
                         f"+-{e.gauss_newton.half_width:.2g}",
                         f"+-{e.resampled.half_width:.2g}" if e.resampled else "-"])
        else:
            rows.append([e.name, e.unit, f"{e.start:.6g}", "not identified", "-", "-"])
    print(table(rows, ["parameter", "unit", "start", "fitted", "GN 95 %", "LORO 95 %"]))
    ident = result.identifiability
    print(f"rank {ident.rank} of {len(ident.names)}, condition {ident.condition:.3g}, "
          f"rms weighted residual {result.rms:.3g}")
    for c, (name, _) in zip(ident.combinations, result.separating, strict=True):
        print(f"not identified: {c.describe()}; a {name} run separates it")
    for label, scored in (("fitted", outcome.training), ("held out", outcome.holdout)):
        for name, m in scored:
            print(f"{label} {name}: headline error {100 * m.headline:.3f} %")
    if not outcome.holdout:
        print("held out: none (give --holdout DATA to validate)")
    print(f"outputs in {args.out}")
    return ExitStatus.OK
