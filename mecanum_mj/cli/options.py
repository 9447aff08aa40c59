"""The options the commands share, and the settings they make: the parser, the vehicle and
contact-model options, the output and live-view options."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator
from typing import Any, NoReturn

from analytic.core.layout import LAYOUT_NAMES
from analytic.core.params import VehicleParams
from mecanum_mj.cli.exports import add_export_options
from mecanum_mj.comparison.models import MODEL_NAMES
from mecanum_mj.fit.vehicle_file import read_vehicle
from mecanum_mj.lifecycle import ExitStatus, default_workers
from mecanum_mj.log.live import DEFAULT_HOST, DEFAULT_PORT, LiveOptions, LiveServer
from mecanum_mj.model.params import (
    COLLISION_OPTIONS,
    DEFAULT_PRESET,
    PRESET_OPTIONS,
    ContactParams,
)


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (no usage dump) and exits 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(ExitStatus.BAD_INPUT, f"{self.prog}: error: {message}\n")


def positive(kind: type = float) -> Any:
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


def add_vehicle_options(p: argparse.ArgumentParser) -> None:
    """The vehicle and contact-model options of the comparison commands
    (:func:`vehicle_params`, :func:`contact_params` read them)."""
    g = p.add_argument_group("vehicle and contact model")
    g.add_argument("--vehicle", default=None, metavar="FILE",
                   help="vehicle file (TOML, as `mecanum-mj fit` writes it; default the "
                        "seed's vehicle); --rollers and --roller-layout apply on top")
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
    g.add_argument("--timestep", type=positive(), default=None, metavar="S",
                   help="contact-model timestep [s] (default: the preset's)")


def add_workers_option(g: Any) -> None:
    """``--workers N``: processes that render the video (default: every core)."""
    g.add_argument("--workers", type=positive(int), default=None, metavar="N",
                   help="processes rendering the video's frames, each with its own GL "
                   f"context (default: all cores, here {default_workers()})")


def add_output_options(p: argparse.ArgumentParser, default_out: str | None) -> None:
    """The output options of the comparison commands, the live view's among them."""
    g = p.add_argument_group("outputs")
    g.add_argument("--out", default=default_out, metavar="DIR",
                   help="output folder (MCAP, summary.json, plots)"
                   + (f"; default {default_out}" if default_out else "; default: print only"))
    g.add_argument("--video", action="store_true",
                   help="render an MP4 and a GIF (and log frames to the MCAP); without --out "
                   "they go to runs/<command>")
    add_workers_option(g)
    g.add_argument("--log-rate", type=positive(), default=100.0, metavar="HZ",
                   help="MCAP logging rate [Hz] (default 100)")
    g.add_argument("--forms", nargs="+", default=None, choices=MODEL_NAMES, metavar="FORM",
                   help="models to compare with the contact model: reduced-model forms and "
                   f"the rigid finite-roller model ({', '.join(MODEL_NAMES)}; default all)")
    g.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_export_options(g)
    add_live_options(p)


def add_live_options(p: argparse.ArgumentParser) -> None:
    """The options of the live view (:func:`live_server`)."""
    g = p.add_argument_group("live view (Foxglove app)")
    g.add_argument("--live", action="store_true",
                   help="serve the run's channels to the Foxglove app over a WebSocket "
                   "(protocol foxglove.sdk.v1) while it runs: every channel is advertised "
                   "before the first step, the contact model streams as it is computed "
                   "(prints the link to open); without --out the files go to "
                   "runs/<command>")
    g.add_argument("--live-host", default=DEFAULT_HOST, metavar="ADDR",
                   help=f"address to bind (default {DEFAULT_HOST}, this machine only)")
    g.add_argument("--live-port", type=int, default=DEFAULT_PORT, metavar="PORT",
                   help=f"WebSocket port (default {DEFAULT_PORT})")
    g.add_argument("--live-speed", type=positive(), default=1.0, metavar="X",
                   help="simulated seconds per wall-clock second at most (default 1: real "
                   "time; a slower run streams as fast as it is computed)")
    g.add_argument("--live-hold", action="store_true",
                   help="--live, and keep serving after the run (outputs written, table "
                   "printed) until Ctrl-C")


@contextlib.contextmanager
def live_server(args: argparse.Namespace) -> Iterator[LiveServer | None]:
    """The :class:`~mecanum_mj.log.LiveServer` asked for by ``--live``, or None; prints the
    Foxglove link on stderr."""
    if not getattr(args, "live", False):
        yield None
        return
    with LiveServer(LiveOptions(host=args.live_host, port=args.live_port,
                                speed=args.live_speed)) as live:
        print(f"live view: open {live.app_url()} (or connect the Foxglove app to {live.url})",
              file=sys.stderr, flush=True)
        yield live


def vehicle_params(args: argparse.Namespace) -> VehicleParams:
    """The vehicle of ``--vehicle`` (default the seed's) with ``--rollers`` and
    ``--roller-layout`` on top."""
    path = getattr(args, "vehicle", None)
    params = VehicleParams() if path is None else read_vehicle(path)
    if getattr(args, "rollers", None) is not None:
        params = params.replace(n_rollers=args.rollers)
    if getattr(args, "roller_layout", None) is not None:
        params = params.replace(roller_layout=args.roller_layout)
    return params


def contact_params(args: argparse.Namespace) -> ContactParams:
    """The contact settings of ``--contact-preset`` with the other contact options on top
    (``--seed`` alone implies random roller phases)."""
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
