"""``mecanum-mj coast``: spin and translate with no torque (the gyroscopic term)."""

from __future__ import annotations

import argparse
from typing import Any

from mecanum_mj.cli.comparisons import run_comparisons
from mecanum_mj.cli.options import add_output_options, add_vehicle_options, positive
from mecanum_mj.scenarios import coast


def add_parser(sub: Any) -> None:
    """Add the ``coast`` command to the subcommands ``sub``."""
    p = sub.add_parser("coast", help="spin and translate with no torque (gyroscopic term)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="initial forward speed [m/s] (default 1)")
    p.add_argument("--spin", type=float, default=2.0, help="initial yaw rate [rad/s] (default 2)")
    p.add_argument("--duration", type=positive(), default=3.0, metavar="S",
                   help="duration [s] (default 3)")
    add_vehicle_options(p)
    add_output_options(p, "runs/coast")


def run(args: argparse.Namespace) -> int:
    """Run the coast on the contact model and the compared models; returns the exit
    status."""
    return run_comparisons(args, [coast(speed=args.speed, spin=args.spin,
                                        duration=args.duration)])
