"""``mecanum-mj csv FILE``: a torque profile from a CSV file (``t,tau1..tau4``)."""

from __future__ import annotations

import argparse
from typing import Any

from mecanum_mj.cli.comparisons import run_comparisons
from mecanum_mj.cli.options import add_output_options, add_vehicle_options, positive
from mecanum_mj.scenarios import csv_scenario


def add_parser(sub: Any) -> None:
    """Add the ``csv`` command to the subcommands ``sub``."""
    p = sub.add_parser("csv", help="a torque profile from a CSV file (t,tau1..tau4)")
    p.add_argument("file", help="CSV with header t,tau1,tau2,tau3,tau4 (s, N m)")
    p.add_argument("--duration", type=positive(), default=None, metavar="S",
                   help="run length [s] (default: the last time in the file)")
    add_vehicle_options(p)
    add_output_options(p, None)


def run(args: argparse.Namespace) -> int:
    """Run the file's profile on the contact model and the compared models; returns the
    exit status."""
    return run_comparisons(args, [csv_scenario(args.file, duration=args.duration)])
