"""``mecanum-mj sweep FILE --out DIR``: a batch parameter sweep described in a TOML file
(:mod:`mecanum_mj.sweep`)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from mecanum_mj.lifecycle import ExitStatus, default_workers, run_command
from mecanum_mj.sweep.run import run_sweep


def add_parser(sub: Any) -> None:
    """Add the ``sweep`` command to the subcommands ``sub``."""
    add_arguments(sub.add_parser("sweep", help="a batch parameter sweep described in a TOML "
                                 "file"))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the sweep options to ``parser`` (a subcommand's parser)."""
    parser.add_argument("file", help="sweep TOML file, or the name of one shipped in "
                        "mecanum_mj/sweep/sweeps/")
    parser.add_argument("--out", required=True,
                        help="results folder; running again into it resumes the sweep")
    parser.add_argument("--workers", type=int, default=None,
                        help=f"cores to use (default: all, here {default_workers()})")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--dask", action="store_true",
                       help="run on a Dask LocalCluster of --workers processes "
                            "(needs: pip install 'mecanum-mj[cluster]')")
    where.add_argument("--scheduler", metavar="ADDRESS", default=None,
                       help="run on the Dask scheduler at ADDRESS, e.g. tcp://host:8786")
    parser.add_argument("--force", action="store_true",
                        help="resume into a folder that holds a different sweep, reusing "
                             "the points whose parameters are unchanged, or rows of other "
                             "mecanum-mj, mujoco, numpy or scipy versions, recomputing them")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run the sweep the parsed options describe; print where the results are.

    Returns 0 when every point is ok, 1 when some failed or were invalid (one line on
    stderr says how many, the first error and where the rows are; the table says which
    and why). Errors (an invalid sweep file or folder: 2) and interrupts end it under
    the policy of :mod:`mecanum_mj.lifecycle`.
    """
    scheduler = "local" if args.dask else args.scheduler
    result = run_sweep(args.file, args.out, workers=args.workers, scheduler=scheduler,
                       progress=not args.no_progress, force=args.force, out_name="--out")
    print(result.describe())
    failures = result.describe_failures()
    if not failures:
        return ExitStatus.OK
    print(f"mecanum-mj sweep: {failures}", file=sys.stderr)
    return ExitStatus.FAILED


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry point: ``python -m mecanum_mj.cli.sweep FILE --out DIR``."""
    parser = argparse.ArgumentParser(prog="mecanum-mj sweep", description=run_sweep.__doc__
                                     and run_sweep.__doc__.splitlines()[0])
    add_arguments(parser)
    args = parser.parse_args(argv)
    return run_command("sweep", lambda: run(args))


if __name__ == "__main__":
    raise SystemExit(main())
