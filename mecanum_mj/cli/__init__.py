"""The mecanum-mj command line: the comparisons of the contact, reduced and finite-roller
models, tracking, sweeps and rendering.

Commands: tour (the seed report's 25 s tour, the main job), modes (the ten Table 2 modes),
coast (spin and translate with no torque), csv (a torque profile from a file), track
(closed-loop tracking of a desired path by a controller designed on a reduced form), render
(frames, video and GIF of a saved run), sweep (batch parameter sweeps) and fit (a
reduced form's parameters identified from logged runs).

Exit status, for every command (mecanum_mj.lifecycle): 2 for bad input (one line naming what
and where), 1 for a failed run (when and where; a full disk is named as such), 130 for
Ctrl-C and 143 for SIGTERM, after removing every partial file. An output folder is locked
while a run writes to it; a second run into it exits 2 naming the first one's process.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from types import ModuleType

from mecanum_mj.cli import coast, fit, modes, render, sweep, torque_csv, tour, track
from mecanum_mj.cli.options import Parser

# The settings of parsed options under the names they had in the one-module command line.
from mecanum_mj.cli.options import contact_params as _contact  # noqa: F401
from mecanum_mj.cli.options import vehicle_params as _vehicle  # noqa: F401
from mecanum_mj.lifecycle import run_command

_MODULES: dict[str, ModuleType] = {"tour": tour, "modes": modes, "coast": coast,
                                   "csv": torque_csv, "track": track, "render": render,
                                   "sweep": sweep, "fit": fit}
"""The module of each command, in the order ``--help`` lists them: each adds its parser
(``add_parser``) and runs it (``run``)."""

_COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    name: module.run for name, module in _MODULES.items()}
"""What each command runs, by name."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mecanum-mj``."""
    parser = Parser(prog="mecanum-mj", description=__doc__,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for module in _MODULES.values():
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mecanum-mj`` console script; returns the exit status (see
    :mod:`mecanum_mj.lifecycle` for the policy every command follows)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_command(args.command, lambda: _COMMANDS[args.command](args))


__all__ = ["build_parser", "main"]
