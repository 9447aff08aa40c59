"""``mecanum-mj modes``: the ten Table 2 modes from rest, on every model or (with
``--reduced-only``) on the reduced forms and ``finite_rollers`` alone."""

from __future__ import annotations

import argparse
import json
from typing import Any

from analytic.core.errors import ParameterError, check_range
from analytic.modes import (
    MODE_NAMES,
    format_mode_effects,
    mode_effects,
    run_finite_roller_modes,
    run_modes,
)
from analytic.reduced.forms import FORMS
from mecanum_mj.cli.comparisons import check_record_interval, run_comparisons
from mecanum_mj.cli.options import (
    add_output_options,
    add_vehicle_options,
    contact_params,
    positive,
    vehicle_params,
)
from mecanum_mj.cli.printing import table
from mecanum_mj.comparison import DEFAULT_FORMS, FINITE_ROLLERS
from mecanum_mj.model.params import MAX_TORQUE
from mecanum_mj.scenarios import mode_scenario


def add_parser(sub: Any) -> None:
    """Add the ``modes`` command to the subcommands ``sub``."""
    p = sub.add_parser("modes", help="the ten Table 2 modes from rest on every model")
    p.add_argument("--torque", type=positive(), default=0.5, metavar="N_M",
                   help="torque per driven wheel [N m] (default 0.5)")
    p.add_argument("--duration", type=positive(), default=2.0, metavar="S",
                   help="duration of each mode [s] (default 2)")
    p.add_argument("--mode", nargs="+", choices=MODE_NAMES, default=None, metavar="MODE",
                   help=f"run only these modes ({', '.join(MODE_NAMES)})")
    p.add_argument("--reduced-only", action="store_true",
                   help="run only the reduced-model forms and finite_rollers (no contact model)")
    add_vehicle_options(p)
    add_output_options(p, None)


def _reduced_models(args: argparse.Namespace) -> tuple[str, ...]:
    """The models ``--reduced-only`` runs (checked)."""
    allowed = (*FORMS, FINITE_ROLLERS)
    if args.forms and any(f not in allowed for f in args.forms):
        raise ParameterError("--forms", " ".join(args.forms),
                             f"with --reduced-only must be among {', '.join(allowed)}")
    check_record_interval(args.duration)
    return tuple(args.forms) if args.forms else tuple(f for f in DEFAULT_FORMS if f in allowed)


def _run_reduced(args: argparse.Namespace, models: tuple[str, ...]) -> int:
    modes = args.mode or MODE_NAMES
    forms = [m for m in models if m != FINITE_ROLLERS]
    records = run_modes(forms, params=vehicle_params(args), torque=args.torque,
                        duration=args.duration, modes=modes) if forms else []
    if FINITE_ROLLERS in models:
        exact = run_finite_roller_modes(params=vehicle_params(args), torque=args.torque,
                                        duration=args.duration, modes=modes)
        order = {name: i for i, name in enumerate(models)}
        records = sorted([*records, *exact], key=lambda r: (modes.index(r.mode),
                                                            order[r.form]))
    _print_mode_effects(args)  # after the runs, whose bounds are checked before any work
    if args.json:
        print(json.dumps([r.as_dict() for r in records], indent=1))
        return 0
    rows = [[r.mode, r.label, r.form, f"{r.t_end:g}", f"{r.q[0]:+.4f}", f"{r.q[1]:+.4f}",
             f"{r.q[2]:+.4f}", f"{r.qdot[0]:+.4f}", f"{r.qdot[1]:+.4f}", f"{r.qdot[2]:+.4f}"]
            for r in records]
    print(table(rows, ["mode", "Table 2", "form", "t [s]", "x [m]", "y [m]", "theta",
                       "xdot", "ydot", "thetadot"]))
    return 0


def _print_mode_effects(args: argparse.Namespace) -> None:
    if not args.json:
        print("What each Table 2 pattern does on this vehicle (Eq. 1, 1 N m per driven "
              "wheel, from rest):")
        print(format_mode_effects(mode_effects(vehicle_params(args), args.mode or MODE_NAMES)))
        print()


def run(args: argparse.Namespace) -> int:
    """Run the modes asked for; returns the exit status."""
    # Every option is checked before anything is printed: the contact options even when
    # they go unused, the vehicle, and the torque limit of the motors (the scenarios', which
    # holds for the reduced-only runs too).
    contact = contact_params(args)
    vehicle_params(args)
    if args.reduced_only:
        check_range("torque", args.torque, 0.0, MAX_TORQUE, low_open=True, unit="N m")
        if contact != type(contact)():
            raise ParameterError("--reduced-only", "with contact-model options",
                                 "drop --collision/--roller-phase/--seed/--timestep/"
                                 "--contact-preset, or "
                                 "--reduced-only")
        return _run_reduced(args, _reduced_models(args))
    scenarios = [mode_scenario(m, torque=args.torque, duration=args.duration)
                 for m in args.mode or MODE_NAMES]
    return run_comparisons(args, scenarios, preface=lambda: _print_mode_effects(args))
