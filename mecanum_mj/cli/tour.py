"""``mecanum-mj tour``: the seed's 25 s tour on every model (the default job)."""

from __future__ import annotations

import argparse
from typing import Any

from mecanum_mj.cli.comparisons import run_comparisons
from mecanum_mj.cli.options import add_output_options, add_vehicle_options, positive
from mecanum_mj.scenarios import TOUR_FRICTION, TOUR_TORQUE, tour


def add_parser(sub: Any) -> None:
    """Add the ``tour`` command to the subcommands ``sub``."""
    p = sub.add_parser("tour", help="the seed's 25 s tour on every model (the default job); "
                       "its legs fix its length, so it takes no --duration")
    p.add_argument("--torque", type=positive(), default=None, metavar="N_M",
                   help="torque per driven wheel [N m] (default 0.2)")
    p.add_argument("--friction", type=float, default=None, metavar="N",
                   help="wheel Coulomb friction f_i [N] (default 2.6; 0 for none)")
    add_vehicle_options(p)
    add_output_options(p, "runs/tour")


def run(args: argparse.Namespace) -> int:
    """Run the tour on the contact model and the compared models; returns the exit status."""
    scenario = tour(torque=args.torque or TOUR_TORQUE,
                    friction=TOUR_FRICTION if args.friction is None else args.friction)
    return run_comparisons(args, [scenario])
