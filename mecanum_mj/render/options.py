"""How to render a run: image size, frame rate, camera, look, the ghost and the worker processes
(RenderOptions)."""

from __future__ import annotations

import dataclasses
import math

from analytic.core.errors import ParameterError, check_integer, check_range
from mecanum_mj.lifecycle import default_workers
from mecanum_mj.model import names

MAX_IMAGE_SIDE = 4096
"""Largest image side [px] rendered; the offscreen buffer is enlarged up to it."""

FRAMES_PER_WORKER = 60
"""Fewest frames a worker process is started for when the number of workers is left to the
renderer (``workers=None``): starting one (a fresh interpreter, MuJoCo and its own GL
context) costs about a second, some 20 frames at 640 x 480 on a CPU rasteriser."""


@dataclasses.dataclass(frozen=True)
class RenderOptions:
    """How to render a run.

    Attributes:
      width: Image width [px], in [16, MAX_IMAGE_SIDE].
      height: Image height [px], in [16, MAX_IMAGE_SIDE].
      fps: Frames per second of simulated time [1/s], in (0, 240].
      camera: Name of a camera of the model (the scene has a tracking and an overview one).
      shadows: Render shadow maps (costly on a CPU rasteriser; off by default).
      reflections: Render floor reflections (off by default: they hide the ghost).
      ghost: Show the ghost (a compared model) when a ghost track is given.
      overlay: Draw time and pose error as text in the top-left corner.
      ghost_body: Name of the mocap body that carries the ghost.
      chassis_body: Name of the contact model's chassis body (for the error overlay).
      workers: Processes that render frame ranges, each with its own GL context (1: this
        process renders; None: every core this process may use, but no more than one per
        :data:`FRAMES_PER_WORKER` frames). Frames are the same bytes whatever the count.
        Workers start with multiprocessing's ``spawn`` method, so a script that renders with
        more than one must guard its top level with ``if __name__ == "__main__":``.
    """

    width: int = 640
    height: int = 480
    fps: float = 30.0
    camera: str = names.TRACK_CAMERA
    shadows: bool = False
    reflections: bool = False
    ghost: bool = True
    overlay: bool = True
    ghost_body: str = names.GHOST
    chassis_body: str = names.CHASSIS
    workers: int | None = None

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            check_integer(name, getattr(self, name), 16, MAX_IMAGE_SIDE, unit="pixels")
        check_range("fps", self.fps, 0.0, 240.0, low_open=True, unit="frames/s")
        for name in ("camera", "ghost_body", "chassis_body"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ParameterError(name, value, "must be a non-empty name")
        for name in ("shadows", "reflections", "ghost", "overlay"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "must be True or False")
        if self.workers is not None:
            object.__setattr__(self, "workers", check_integer("workers", self.workers, 1))

    def worker_count(self, frames: int) -> int:
        """Processes to render ``frames`` frames with (1: this process)."""
        if self.workers is not None:
            return max(1, min(self.workers, frames))
        return max(1, min(default_workers(), math.floor(frames / FRAMES_PER_WORKER)))

