"""What the comparison commands (``tour``, ``modes``, ``coast``, ``csv``) share: running their
scenarios on the contact model and the compared models, writing the run folders, printing
the table of errors."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from analytic.core.bounds import check_samples, check_steps
from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj import comparison, files
from mecanum_mj.cli.exports import check_exports, finish_exports, write_comparison_exports
from mecanum_mj.cli.options import contact_params, live_server, vehicle_params
from mecanum_mj.cli.printing import pct, progress_bar, table
from mecanum_mj.comparison import DEFAULT_FORMS, RECORD_DT, Comparison
from mecanum_mj.log import LiveServer
from mecanum_mj.model.params import ContactParams
from mecanum_mj.outputs import StreamedMcap, output_folder, write_outputs
from mecanum_mj.scenarios import Scenario
from mecanum_mj.style import DEFAULT_GHOST

HEADER = ["scenario", "model", "pos err %", "vel err %", "path %", "dtheta deg",
          "head err %", "yaw-rate err %", "turn %", "vs contact %", "vs finite_rollers %",
          "diss %"]
"""Columns of the printed comparison: the errors against the contact model, then the
headline errors against the contact model and against ``finite_rollers``, then the share
of motor work dissipated beyond wheel friction (contact model: its soft contacts;
``finite_rollers``: its hand-over impacts)."""


def _fraction(entry: Mapping[str, Any] | None) -> str:
    """An energy entry's ``dissipated_fraction`` in percent, or ``-`` where it does not
    apply (no books, or no motor work, as when coasting)."""
    value = None if entry is None else entry.get("dissipated_fraction")
    if value is None or not math.isfinite(value):
        return "-"
    return pct(value)


def comparison_rows(result: Comparison) -> list[list[str]]:
    """One table row per compared model, its errors against the contact model, its
    headline against ``finite_rollers`` when that is compared and the share of the motor
    work it dissipates beyond wheel friction (models with energy books); then a row
    ``contact`` with the contact model's headline against ``finite_rollers`` and its
    dissipation. Relative errors of a motion the
    run does not make (the heading of a translation, the path of a rotation in place; see
    :func:`mecanum_mj.comparison.motions`) divide by nothing meaningful and are left out ("-")."""
    rows = []
    planar, yaw = result.motions
    dash = "-"
    exact = result.metrics_vs_finite_rollers
    energy = result.energy()
    for name, m in result.metrics.items():
        rows.append([
            result.scenario.name, name,
            pct(m.final_position_error_rel) if planar else dash,
            pct(m.final_velocity_error_rel) if planar else dash,
            pct(m.distance_ratio) if planar else dash,
            f"{math.degrees(m.final_heading_error):+.2f}",
            pct(m.final_heading_error_rel) if yaw else dash,
            pct(m.final_yaw_rate_error_rel) if yaw else dash,
            pct(m.turn_ratio) if yaw else dash,
            pct(m.headline),
            pct(exact[name].headline) if name in exact else dash,
            _fraction(energy.get(name)),
        ])
    if "contact" in exact or "contact" in energy:
        rows.append([result.scenario.name, "contact", *[dash] * 8,
                     pct(exact["contact"].headline) if "contact" in exact else dash,
                     _fraction(energy.get("contact"))])
    return rows


def check_record_interval(duration: float) -> None:
    """Refuse a ``--duration`` shorter than one recording interval."""
    if duration < RECORD_DT:
        raise ParameterError("--duration", duration,
                             f"must be at least one recording interval ({RECORD_DT:g} s)")


def _check_work(args: argparse.Namespace, scenario: Scenario, contact: ContactParams) -> None:
    """Refuse, before any run starts, a scenario shorter than one recording interval or one
    whose steps or logged samples exceed :mod:`analytic.core.bounds` (naming the option)."""
    duration = float(scenario.duration)
    check_record_interval(duration)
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


def run_comparisons(args: argparse.Namespace, scenarios: Sequence[Scenario],
                    preface: Callable[[], None] | None = None) -> int:
    """Compare the models on each scenario, write the run folder(s) of ``--out`` and print
    the table (or JSON); returns the exit status. ``preface``, when given, prints what comes
    before the table, once every option has been checked and before any run starts.

    With ``--live`` the server starts first; each scenario's MCAP is opened, its channels
    advertised, before its models run, and streamed while the contact model runs
    (:class:`~mecanum_mj.outputs.StreamedMcap`); with ``--live-hold`` the server keeps
    serving after the outputs are written and the table printed, until interrupted."""
    params = vehicle_params(args)
    contact = contact_params(args)
    forms = tuple(args.forms) if args.forms else DEFAULT_FORMS
    if getattr(args, "live_hold", False):
        args.live = True  # holding a live view implies serving one
    if (args.video or args.live) and not args.out:
        args.out = f"runs/{args.command}"  # a video or a live view needs a folder to go to
    for scenario in scenarios:
        _check_work(args, scenario, contact)
    check_exports(args)
    with live_server(args) as live:
        results, out = _run_all(args, scenarios, preface, params, contact, forms, live)
        status = _report(args, results, params, out)
        if live is not None and getattr(args, "live_hold", False):
            live.hold()
    return status


def _run_all(args: argparse.Namespace, scenarios: Sequence[Scenario],
             preface: Callable[[], None] | None, params: VehicleParams,
             contact: ContactParams, forms: tuple[str, ...],
             live: LiveServer | None) -> tuple[list[Comparison], Path | None]:
    """Run and write every scenario; returns the comparisons and the output folder, whose
    files are committed when this returns."""
    ghost = DEFAULT_GHOST if DEFAULT_GHOST in forms else forms[-1]
    results = []
    rrd_runs: list[Any] = []
    with output_folder(args.out or None) as out:
        if preface is not None:
            preface()
        progress = tqdm(scenarios, desc="runs", unit="run", file=sys.stderr,
                        disable=len(scenarios) < 2 or args.json)
        for scenario in progress:
            progress.set_postfix_str(scenario.name)
            single = len(scenarios) == 1 and not args.json
            folder = None if out is None else (out if len(scenarios) == 1
                                               else out / scenario.name)
            with contextlib.ExitStack() as stack:
                streamed = None
                if live is not None and folder is not None:
                    made = stack.enter_context(files.made_folder(folder, "--out"))
                    streamed = stack.enter_context(StreamedMcap(
                        made, scenario, params, contact, forms, log_rate=args.log_rate,
                        live=live))
                order = ("contact, then the other models" if streamed is None
                         else "the other models, then contact (streamed)")
                with progress_bar(f"{scenario.name}: {order}", 2 * scenario.duration,
                                  single and scenario.duration >= 5) as advance:
                    # Looked up on its package when called, like files.write_json below, so
                    # that a substitute put there (a run that fails) is the one called.
                    result = comparison.compare(
                        params, contact, scenario, models=forms, progress=advance,
                        observe=None if streamed is None else streamed.observe)
                if folder is not None:
                    with progress_bar(f"{scenario.name}: rendering", scenario.duration,
                                      single and args.video) as rendered:
                        write_outputs(result, folder, log_rate=args.log_rate,
                                      video=args.video, ghost=ghost, progress=rendered,
                                      live=live, mcap=streamed, workers=args.workers)
            write_comparison_exports(args, result, several=len(scenarios) > 1, runs=rrd_runs)
            results.append(result)
        finish_exports(args, rrd_runs)
        if out is not None and len(scenarios) > 1:
            files.write_json(out / "summary.json", {c.scenario.name: c.summary() for c in results})
    return results, out


def _report(args: argparse.Namespace, results: Sequence[Comparison], params: VehicleParams,
            out: Path | None) -> int:
    """Print the table (or JSON) of the comparisons; returns the exit status."""
    if args.json:
        print(json.dumps([{"scenario": c.scenario.name, **c.summary()} for c in results],
                         default=float, indent=1))
        return 0
    rows = [row for c in results for row in comparison_rows(c)]
    print(table(rows, HEADER))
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
