"""Benchmark offscreen rendering of the vehicle scene on this machine.

Measures frames per second at a given size (640x480 by default) with and without shadow
maps, then the cost of rendering the seed's 25 s tour at 30 frames/s against the cost of
simulating it with the contact model. Rates are measured side by side in one run (the
machine may be shared, so compare ratios rather than absolute numbers).
"""

from __future__ import annotations

# isort: split
from mecanum_mj import gl  # chooses MUJOCO_GL before mujoco loads

# isort: split
import argparse
import dataclasses
import math
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from mecanum_mj import names, render

SCENE = Path(__file__).resolve().parents[1] / "models" / "scene.xml"
TOUR_SECONDS = 25.0
TOUR_FPS = 30.0


@dataclasses.dataclass(frozen=True)
class RenderBench:
    """Benchmark results.

    Attributes:
      backend: GL backend in use.
      size: (width, height) [px].
      fps: Frames per second by configuration name, e.g. ``{"no shadows": 80.0}``.
      tour_frames: Frames of the tour at TOUR_FPS.
      tour_render_s: Estimated wall time to render the tour without shadows [s].
      tour_sim_s: Measured or estimated wall time to simulate the tour [s], or None.
      sim_note: How the simulation time was obtained, or why it is missing.
    """

    backend: str
    size: tuple[int, int]
    fps: dict[str, float]
    tour_frames: int
    tour_render_s: float
    tour_sim_s: float | None
    sim_note: str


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


def _tour_sim() -> tuple[Callable[[float], None] | None, str]:
    """A function simulating the tour for a given span [s], or None and why not."""
    return None, "contact-model simulation of the tour not available (mecanum_mj.sim missing)"


def bench(scene: Path = SCENE, *, width: int = 640, height: int = 480, frames: int = 120,
          sim_seconds: float | None = None) -> RenderBench:
    """Run the benchmark.

    Args:
      scene: MJCF scene to render.
      width, height: Image size [px].
      frames: Frames rendered per configuration.
      sim_seconds: Simulated span used to time the contact model [s] (scaled to the
        25 s tour); None simulates the whole tour.
    """
    model = render.load_scene(scene, render.RenderOptions(width=width, height=height))
    fps = {}
    for label, shadows, overlay in (("no shadows", False, False),
                                    ("no shadows + overlay", False, True),
                                    ("shadows", True, False)):
        options = render.RenderOptions(width=width, height=height, shadows=shadows,
                                       overlay=overlay, fps=TOUR_FPS)
        fps[label] = frames_per_second(model, options, frames)
    tour_frames = math.floor(TOUR_SECONDS * TOUR_FPS) + 1
    tour_render = tour_frames / fps["no shadows + overlay"]
    simulate, note = _tour_sim()
    tour_sim = None
    if simulate is not None:
        span = TOUR_SECONDS if sim_seconds is None else min(sim_seconds, TOUR_SECONDS)
        start = time.perf_counter()
        simulate(span)
        tour_sim = (time.perf_counter() - start) * TOUR_SECONDS / span
        note = (f"contact model simulated for {span:g} s" +
                ("" if span == TOUR_SECONDS else f", scaled to {TOUR_SECONDS:g} s"))
    return RenderBench(backend=gl.loaded_backend(), size=(width, height), fps=fps,
                       tour_frames=tour_frames, tour_render_s=tour_render,
                       tour_sim_s=tour_sim, sim_note=note)


def report(result: RenderBench) -> str:
    """The benchmark as a plain-text table."""
    width, height = result.size
    lines = [f"backend: {result.backend}   image: {width}x{height}", "",
             f"{'configuration':<24}{'frames/s':>10}"]
    lines += [f"{label:<24}{value:>10.1f}" for label, value in result.fps.items()]
    lines += ["", f"tour: {TOUR_SECONDS:g} s at {TOUR_FPS:g} frames/s = {result.tour_frames} "
              "frames (no shadows, overlay on)",
              f"  render   {result.tour_render_s:8.1f} s"]
    if result.tour_sim_s is None:
        lines.append(f"  simulate     n/a  ({result.sim_note})")
    else:
        lines.append(f"  simulate {result.tour_sim_s:8.1f} s  ({result.sim_note})")
        lines.append(f"  render / simulate = {result.tour_render_s / result.tour_sim_s:.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scene", type=Path, default=SCENE, help="MJCF scene to render")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--frames", type=int, default=150, help="frames per configuration")
    parser.add_argument("--quick", action="store_true",
                        help="30 frames per configuration, 2 s of simulation scaled to 25 s")
    args = parser.parse_args(argv)
    frames = 30 if args.quick else args.frames
    result = bench(args.scene, width=args.width, height=args.height, frames=frames,
                   sim_seconds=2.0 if args.quick else None)
    print(report(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
