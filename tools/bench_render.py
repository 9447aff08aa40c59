"""Benchmark offscreen rendering of the vehicle scene on this machine.

Measures frames per second at a given size (640x480 by default) with and without shadow
maps, then the cost of rendering the seed's 25 s tour at 30 frames/s against the cost of
simulating it with the contact model, in this process and with 2 worker processes, and the
wall time of the whole ``mecanum-mj tour --video`` command with ``--workers 1`` and
``--workers 2``. Rates are measured side by side in one run (the machine may be shared, so
compare ratios rather than absolute numbers).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from analytic.core.params import VehicleParams
from analytic.core.profiles import TorqueProfile
from mecanum_mj import render
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import names
from mecanum_mj.render import gl
from mecanum_mj.sim.run import simulate_contact

TOUR_SECONDS = 25.0
TOUR_FPS = 30.0
WORKERS = (1, 2)
"""Render processes compared: this process alone, and two workers."""
TARGET_VIDEO_RATIO = 0.60
"""``tour --video`` on 2 workers may take at most this fraction of its time on one."""


@dataclasses.dataclass(frozen=True)
class RenderBench:
    """Benchmark results.

    Attributes:
      backend: GL backend in use.
      size: (width, height) [px].
      fps: Frames per second by configuration name, e.g. ``{"no shadows": 80.0}``.
      tour_frames: Frames of the tour at TOUR_FPS.
      tour_render_s: Wall time to render the tour without shadows, overlay on, by the
        number of render processes (:data:`WORKERS`) [s].
      tour_render_cpu_s: CPU time of the same renders, this process and its workers [s]:
        on a loaded machine the wall time shows no gain, the CPU time shows the work a
        worker does (the idle 2-core wall time is about the larger share of it).
      tour_sim_s: Wall time to simulate the tour with the contact model [s].
      sim_note: What was simulated and rendered, and any scaling.
      video_wall_s: Wall time of ``mecanum-mj tour --video`` by ``--workers`` [s]; empty
        when not measured.
    """

    backend: str
    size: tuple[int, int]
    fps: dict[str, float]
    tour_frames: int
    tour_render_s: dict[int, float]
    tour_render_cpu_s: dict[int, float]
    tour_sim_s: float
    sim_note: str
    video_wall_s: dict[int, float]


def _states(model: mujoco.MjModel, count: int) -> np.ndarray:
    """``count`` states of the vehicle driving a circle with turning wheels, (count, nq)."""
    key = model.key(names.HOME_KEY).id if model.nkey else -1
    home = np.array(model.key_qpos[key] if key >= 0 else model.qpos0)
    root = model.joint(names.ROOT_JOINT)
    adr = int(root.qposadr[0])
    qpos = np.tile(home, (count, 1))
    s = np.linspace(0.0, 2.0 * math.pi, count)
    qpos[:, adr] += 0.5 * np.sin(s)
    qpos[:, adr + 1] += 0.5 * (1.0 - np.cos(s))
    qpos[:, adr + 3] = np.cos(0.5 * s)
    qpos[:, adr + 6] = np.sin(0.5 * s)
    for wheel in names.WHEEL_NAMES:
        joint = model.joint(names.wheel_joint(wheel))
        qpos[:, int(joint.qposadr[0])] += 8.0 * s
    return qpos


def frames_per_second(model: mujoco.MjModel, options: render.RenderOptions, frames: int
                      ) -> float:
    """Steady rendering rate [frames/s] of ``frames`` distinct states (renderer set-up and
    the first frame excluded)."""
    qpos = _states(model, frames + 1)
    with render.FrameRenderer(model, options) as renderer:
        renderer.render(qpos[0], time=0.0)
        start = time.perf_counter()
        for k in range(1, frames + 1):
            renderer.render(qpos[k], time=k / options.fps)
        return frames / (time.perf_counter() - start)


_LEGS = (
    ("forward", (-1.0, 1.0, 1.0, -1.0)),
    ("right", (1.0, 1.0, -1.0, -1.0)),
    ("backward", (1.0, -1.0, -1.0, 1.0)),
    ("left", (-1.0, -1.0, 1.0, 1.0)),
    ("rotate ccw", (-1.0, -1.0, -1.0, -1.0)),
)
"""Wheel-torque signs of the seed's modes (Table 2 with its rotation rows swapped,
erratum 6 of docs/errata.md)."""


def stand_in_tour(seconds: float = TOUR_SECONDS, torque: float = 0.15) -> TorqueProfile:
    """A tour-like torque profile: legs of 1 s push, 1 s brake, 0.5 s rest, cycling
    through the seed's modes, for ``seconds`` [s] (torque magnitude ``torque`` [N m])."""
    times: list[float] = []
    taus: list[tuple[float, ...]] = []
    start, leg = 0.0, 0
    while start < seconds:
        signs = np.asarray(_LEGS[leg % len(_LEGS)][1])
        for dt, level in ((0.0, 0.0), (0.1, 1.0), (0.9, 1.0), (1.1, -1.0), (1.9, -1.0),
                          (2.0, 0.0), (2.5, 0.0)):
            if times and start + dt <= times[-1]:
                continue
            times.append(start + dt)
            taus.append(tuple(torque * level * signs))
        start += 2.5
        leg += 1
    return TorqueProfile(t=np.asarray(times), tau=np.asarray(taus))


def _tour_profile() -> tuple[Any, float, str]:
    """The seed's tour from ``mecanum_mj.scenarios`` if present, else the stand-in."""
    try:
        scenarios = importlib.import_module("mecanum_mj.scenarios")
        tour = scenarios.tour()
        torque = getattr(tour, "torque", None) or getattr(tour, "profile", None)
        duration = getattr(tour, "t_end", None) or getattr(tour, "duration", None)
        if torque is not None and duration is not None:
            return torque, float(duration), "the seed's tour (mecanum_mj.scenarios.tour)"
    except (ImportError, AttributeError, TypeError):
        pass
    return stand_in_tour(), TOUR_SECONDS, "a stand-in tour (mecanum_mj.scenarios not found)"


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished children [s]."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def tour_video_seconds(workers: int) -> float:
    """Wall time of ``mecanum-mj tour --video --workers N`` into a temporary folder [s]."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "mecanum_mj.cli", "tour", "--video",
                               "--out", str(Path(tmp) / "tour"), "--workers", str(workers)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                              check=False)
        seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"tour --video --workers {workers} failed: {proc.stderr[-2000:]}")
    return seconds


def bench(scene: Path | None = None, *, width: int = 640, height: int = 480,
          frames: int = 120, sim_seconds: float | None = None, video: bool = True
          ) -> RenderBench:
    """Run the benchmark.

    Args:
      scene: MJCF scene to render; None builds the vehicle with its ghost.
      width, height: Image size [px].
      frames: Frames rendered per configuration for the frame rates.
      sim_seconds: Simulated span of the tour [s]; None simulates and renders the whole
        tour, otherwise both costs are measured on this span and scaled to the tour.
      video: Also time the whole ``tour --video`` command on each of :data:`WORKERS`.
    """
    params = VehicleParams()
    size_options = render.RenderOptions(width=width, height=height)
    if scene is None:
        model = render.vehicle_scene(params, ContactParams(), size_options)
    else:
        model = render.load_scene(scene, size_options)
    torque, duration, what = _tour_profile()
    span = duration if sim_seconds is None else min(sim_seconds, duration)
    start = time.perf_counter()
    run = simulate_contact(params, None, torque, span, record_dt=0.01)
    sim_s = time.perf_counter() - start
    assert run.pos is not None and run.quat is not None  # a contact run has the full pose
    qpos = render.qpos_from_run(model, run.pos, run.quat, run.phi, run.roller_angle)
    render_s, cpu_s, rendered = {}, {}, 0
    # workers first: forked while this process has opened no GL context of its own yet
    for workers in sorted(WORKERS, reverse=True):
        options = render.RenderOptions(width=width, height=height, fps=TOUR_FPS, overlay=True,
                                       workers=workers)
        start, cpu = time.perf_counter(), _cpu_seconds()
        rendered = sum(1 for _ in render.render_frames(model, qpos, run.t, None, options))
        render_s[workers] = time.perf_counter() - start
        cpu_s[workers] = _cpu_seconds() - cpu
    fps = {}  # in this process, after the workers
    for label, shadows, overlay in (("no shadows", False, False),
                                    ("no shadows + overlay", False, True),
                                    ("shadows", True, False),
                                    ("shadows + overlay", True, True)):
        options = render.RenderOptions(width=width, height=height, shadows=shadows,
                                       overlay=overlay, fps=TOUR_FPS)
        fps[label] = frames_per_second(model, options, frames)
    scale = duration / span
    tour_frames = math.floor(duration * TOUR_FPS + 1e-9) + 1
    note = f"{what}, contact model simulated for {span:g} s, {rendered} frames rendered"
    if scale != 1.0:
        note += f"; both scaled to {duration:g} s"
    video_s = {workers: tour_video_seconds(workers) for workers in WORKERS} if video else {}
    return RenderBench(backend=gl.loaded_backend(), size=(width, height), fps=fps,
                       tour_frames=tour_frames,
                       tour_render_s={k: v * scale for k, v in render_s.items()},
                       tour_render_cpu_s={k: v * scale for k, v in cpu_s.items()},
                       tour_sim_s=sim_s * scale, sim_note=note, video_wall_s=video_s)


def report(result: RenderBench) -> str:
    """The benchmark as a plain-text table."""
    width, height = result.size
    lines = [f"backend: {result.backend}   image: {width}x{height}", "",
             f"{'configuration':<24}{'frames/s':>10}"]
    lines += [f"{label:<24}{value:>10.1f}" for label, value in result.fps.items()]
    lines += ["", f"tour at {TOUR_FPS:g} frames/s: {result.tour_frames} frames "
              "(no shadows, overlay on)",
              f"  simulate {result.tour_sim_s:8.1f} s"]
    single = result.tour_render_s[1]
    for workers, seconds in sorted(result.tour_render_s.items()):
        lines.append(f"  render   {seconds:8.1f} s on {workers} process(es): "
                     f"{seconds / result.tour_sim_s:.2f} x simulate, "
                     f"{seconds / single:.2f} x one process; CPU "
                     f"{result.tour_render_cpu_s[workers]:.1f} s")
    lines.append(f"  ({result.sim_note})")
    if result.video_wall_s:
        one = result.video_wall_s[1]
        lines += ["", "mecanum-mj tour --video, wall time:"]
        for workers, seconds in sorted(result.video_wall_s.items()):
            lines.append(f"  --workers {workers}: {seconds:8.1f} s   {seconds / one:.2f} x "
                         "--workers 1")
        ratio = result.video_wall_s[max(WORKERS)] / one
        met = "met" if ratio <= TARGET_VIDEO_RATIO else "missed"
        lines.append(f"  goal: --workers {max(WORKERS)} at most {TARGET_VIDEO_RATIO:.2f} x: "
                     f"{met}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scene", type=Path, default=None,
                        help="MJCF scene to render (default: the vehicle built with its ghost)")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--frames", type=int, default=150, help="frames per configuration")
    parser.add_argument("--quick", action="store_true",
                        help="30 frames per configuration; 2.5 s of the tour, scaled to 25 s; "
                        "no tour --video")
    parser.add_argument("--no-video", action="store_true",
                        help="leave out the timing of the whole tour --video command")
    args = parser.parse_args(argv)
    frames = 30 if args.quick else args.frames
    result = bench(args.scene, width=args.width, height=args.height, frames=frames,
                   sim_seconds=2.5 if args.quick else None,
                   video=not (args.quick or args.no_video))
    print(report(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
