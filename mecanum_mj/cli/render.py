"""``mecanum-mj render RUN``: frames, MP4 and GIF of a run saved with ``--out``."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import Any

from analytic.core.bounds import check_samples
from analytic.core.errors import ParameterError
from mecanum_mj import style
from mecanum_mj.cli.options import add_workers_option, positive
from mecanum_mj.files import made_folder, output_set, safe_name
from mecanum_mj.outputs import load_arrays, render_comparison
from mecanum_mj.render import RenderOptions
from mecanum_mj.render.sinks import check_target
from mecanum_mj.scenarios import tour


def add_parser(sub: Any) -> None:
    """Add the ``render`` command to the subcommands ``sub``."""
    p = sub.add_parser("render", help="frames, MP4 and GIF of a saved run")
    p.add_argument("run", help="a run folder (or its run.npz) written with --out")
    p.add_argument("--camera", default="track", help="camera name (track, overview)")
    p.add_argument("--width", type=positive(int), default=640, help="pixels (default 640)")
    p.add_argument("--height", type=positive(int), default=480, help="pixels (default 480)")
    p.add_argument("--fps", type=positive(), default=30.0,
                   help="frames per simulated second (default 30)")
    p.add_argument("--shadows", action="store_true", help="cast shadows (about 4x slower)")
    p.add_argument("--ghost", default=style.DEFAULT_GHOST,
                   help="compared model drawn as the ghost (a reduced form or "
                   "finite_rollers), or 'none'")
    p.add_argument("--video", default=None, metavar="PATH",
                   help="MP4 to write (default, when no output is named: <run>/<scenario>.mp4)")
    p.add_argument("--gif", default=None, metavar="PATH", help="GIF to write")
    p.add_argument("--png-dir", default=None, metavar="DIR", help="folder for PNG frames")
    add_workers_option(p)


def run(args: argparse.Namespace) -> int:
    """Render the saved run; returns the exit status."""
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
    options = RenderOptions(width=args.width, height=args.height, fps=args.fps,
                            camera=args.camera, shadows=args.shadows, ghost=ghost is not None,
                            workers=args.workers)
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
