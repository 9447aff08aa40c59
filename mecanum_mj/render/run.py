"""Render a run once and feed every requested output (video, GIF, PNGs, MCAP) in one pass."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy.typing as npt

from analytic.core.errors import ParameterError, check_range
from mecanum_mj.log.images import ImageFormat
from mecanum_mj.records import Track
from mecanum_mj.render.frames import Frame
from mecanum_mj.render.options import RenderOptions
from mecanum_mj.render.sinks import (
    GifSink,
    McapSink,
    PngSink,
    Sink,
    VideoSink,
    check_quality,
    check_target,
    drain,
)
from mecanum_mj.render.stream import render_frames


def _reporting(frames: Iterable[Frame], progress: Callable[[float], None]) -> Iterator[Frame]:
    """``frames`` unchanged, calling ``progress`` with each frame's time."""
    for frame in frames:
        progress(frame[0])
        yield frame


@dataclasses.dataclass(frozen=True)
class RenderOutputs:
    """Where :func:`render_run` writes; every output is optional, checked on creation.

    Attributes:
      video: ``.mp4`` path (H.264, at the render rate).
      gif: ``.gif`` path.
      png_dir: Existing directory for PNG frames ``frame_<k:05d>.png``.
      mcap: An MCAP writer with ``add_image`` (e.g. ``McapRunWriter``), or None.
      mcap_rate: Images per second into the MCAP [1/s].
      mcap_format: Encoding of the MCAP images (:class:`ImageFormat` or its value).
      gif_fps: Largest GIF frame rate [1/s] (10 by default: with the GIF's shared palette,
        the tour's GIF stays under 2 MB).
      gif_scale: GIF resize factor in (0, 1].
      video_quality: imageio quality, 1..10.
    """

    video: str | os.PathLike[str] | None = None
    gif: str | os.PathLike[str] | None = None
    png_dir: str | os.PathLike[str] | None = None
    mcap: Any = None
    mcap_rate: float = 5.0
    mcap_format: ImageFormat = ImageFormat.JPEG
    gif_fps: float = 10.0
    gif_scale: float = 0.5
    video_quality: int = 7

    def __post_init__(self) -> None:
        check_range("mcap_rate", self.mcap_rate, 0.0, 240.0, low_open=True, unit="frames/s")
        check_range("gif_fps", self.gif_fps, 0.0, 50.0, low_open=True, unit="frames/s")
        check_range("gif_scale", self.gif_scale, 0.0, 1.0, low_open=True)
        check_quality(self.video_quality)
        object.__setattr__(self, "mcap_format", ImageFormat.parse(self.mcap_format,
                                                                  "mcap_format"))
        if self.mcap is not None and not callable(getattr(self.mcap, "add_image", None)):
            raise ParameterError("mcap", type(self.mcap).__name__,
                                 "must be a writer with add_image(t, data, format, ...)")
        if self.video is not None:
            check_target(self.video, (".mp4",), name="video")
        if self.gif is not None:
            check_target(self.gif, (".gif",), name="gif")
        if self.png_dir is not None:
            check_target(Path(self.png_dir) / "frame_00000.png", (".png",), name="png_dir")

    @property
    def empty(self) -> bool:
        """True when no output is requested."""
        return all(x is None for x in (self.video, self.gif, self.png_dir, self.mcap))


def render_run(model: mujoco.MjModel, qpos: npt.ArrayLike, t: npt.ArrayLike,
               ghost_track: Track | None, options: RenderOptions, outputs: RenderOutputs,
               *, progress: Callable[[float], None] | None = None,
               notes: Callable[[float], Sequence[str]] | None = None) -> int:
    """Render a run once and feed every requested output in the same pass; ``progress``
    is called with each frame's time [s]; ``notes`` gives further overlay lines at a time
    (:func:`~mecanum_mj.render.render_frames`).

    Files appear only when complete (temporary file + rename); on an error none of the
    unfinished video or GIF is left behind.

    Returns:
      Number of frames rendered.
    """
    if outputs.empty:
        raise ParameterError("outputs", outputs, "request at least one of video, gif, "
                             "png_dir, mcap")
    frames: Iterable[Frame] = render_frames(model, qpos, t, ghost_track, options, notes)
    if progress is not None:
        frames = _reporting(frames, progress)
    sinks: list[Sink] = []
    if outputs.png_dir is not None:
        sinks.append(PngSink(Path(outputs.png_dir), "frame"))
    if outputs.gif is not None:
        sinks.append(GifSink(Path(outputs.gif), outputs.gif_fps, outputs.gif_scale))
    if outputs.mcap is not None:
        sinks.append(McapSink(outputs.mcap, outputs.mcap_rate, options.camera,
                               outputs.mcap_format))
    if outputs.video is not None:
        sinks.append(VideoSink(Path(outputs.video), options.fps, outputs.video_quality))
    return drain(frames, sinks)
