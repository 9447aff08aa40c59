"""Offscreen rendering of recorded runs: frames, PNGs, MP4, GIF and MCAP images.

- :mod:`~mecanum_mj.render.gl`: the headless GL backend, chosen when rendering is first used.
- :mod:`~mecanum_mj.render.options`: how to render (:class:`RenderOptions`).
- :mod:`~mecanum_mj.render.scene`: the styled scene and the ghost of a compared model (a
  reduced form or ``finite_rollers``).
- :mod:`~mecanum_mj.render.frames`: the frame renderer and what each frame of a run shows.
- :mod:`~mecanum_mj.render.stream`: a run's frames (:func:`render_frames`).
- :mod:`~mecanum_mj.render.parallel`: frame ranges rendered by worker processes, each with
  its own GL context (``RenderOptions.workers``), the same bytes in the same order.
- :mod:`~mecanum_mj.render.overlay`: text and the colour key over the frames.
- :mod:`~mecanum_mj.render.sinks`: video, GIF, PNG and MCAP-image outputs.
- :mod:`~mecanum_mj.render.run`: one pass of a run into every output (:func:`render_run`).

Typical use::

    model = vehicle_scene(params, contact, options, ghost=DEFAULT_GHOST)
    qpos = qpos_from_run(model, run.pos, run.quat, run.phi, run.roller_angle)
    frames = render_frames(model, qpos, run.t, ghost_track=reduced, options=options)
    write_video(frames, "runs/tour.mp4", fps=options.fps)
"""

from mecanum_mj.render.frames import (
    Frame,
    FrameRenderer,
    camera_views,
    frame_times,
    qpos_from_run,
)
from mecanum_mj.render.gl import GLBackendError
from mecanum_mj.render.options import MAX_IMAGE_SIDE, RenderOptions
from mecanum_mj.render.overlay import draw_overlay
from mecanum_mj.render.run import RenderOutputs, render_run
from mecanum_mj.render.scene import (
    DEFAULT_GHOST,
    add_ghost,
    camera_names,
    load_scene,
    style_spec,
    vehicle_scene,
)
from mecanum_mj.render.sinks import encode_image, write_gif, write_pngs, write_video
from mecanum_mj.render.stream import render_frames

__all__ = [
    "DEFAULT_GHOST",
    "MAX_IMAGE_SIDE",
    "Frame",
    "FrameRenderer",
    "GLBackendError",
    "RenderOptions",
    "RenderOutputs",
    "add_ghost",
    "camera_names",
    "camera_views",
    "draw_overlay",
    "encode_image",
    "frame_times",
    "load_scene",
    "qpos_from_run",
    "render_frames",
    "render_run",
    "style_spec",
    "vehicle_scene",
    "write_gif",
    "write_pngs",
    "write_video",
]
