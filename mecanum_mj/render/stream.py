"""A recorded run's frames, rendered lazily in this process or by worker processes
(:mod:`mecanum_mj.render.parallel`), the same bytes in the same order either way."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

import mujoco
import numpy.typing as npt

from mecanum_mj.records import Track
from mecanum_mj.render.frames import (
    Frame,
    FrameInputs,
    FrameRenderer,
    frame_inputs,
    render_inputs,
)
from mecanum_mj.render.options import RenderOptions
from mecanum_mj.render.parallel import render_in_workers


def render_frames(
    model: mujoco.MjModel,
    qpos: npt.ArrayLike,
    t: npt.ArrayLike,
    ghost_track: Track | None = None,
    options: RenderOptions | None = None,
    notes: Callable[[float], Sequence[str]] | None = None,
) -> Iterator[Frame]:
    """Render a recorded run at ``options.fps``, lazily, one frame at a time, in frame order.

    Each frame shows the recorded sample at or just before the frame time (a state the
    simulation really had, so roller angles are exact); the ghost, if any, is the
    reduced-model track linearly interpolated to the frame time
    (:func:`~mecanum_mj.render.frames.frame_inputs`). With ``options.worker_count`` above
    1, worker processes render ranges of frames, each with its own GL context; the frames
    are the same bytes.

    Args:
      model: Compiled scene (e.g. from :func:`~mecanum_mj.render.load_scene`) whose ``nq``
        matches ``qpos``.
      qpos: Recorded generalised positions, shape (T, nq).
      t: Their times, shape (T,) [s], strictly increasing.
      ghost_track: Reduced-model track for the ghost, or None for no ghost.
      options: Size, rate, camera, look and workers.
      notes: Time [s] -> further overlay lines at that time (the phase, the torques).

    Yields:
      (time [s], RGB image (height, width, 3) uint8) per frame.

    Raises:
      ParameterError: bad shapes, unknown camera, or a ghost track for a model without a
        mocap ghost body (checked before the first frame is rendered).
      SimulationError: non-finite qpos (says when and which joint).
    """
    options = options or RenderOptions()
    inputs = frame_inputs(model, qpos, t, ghost_track, options, notes)
    workers = options.worker_count(len(inputs))
    if workers > 1:
        return render_in_workers(model, options, inputs, workers)
    return _frames(FrameRenderer(model, options), inputs)


def _frames(renderer: FrameRenderer, inputs: FrameInputs) -> Iterator[Frame]:
    with renderer:
        yield from render_inputs(renderer, inputs)
