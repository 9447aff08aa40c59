"""Where frames go: an H.264 MP4, an animated GIF, PNG files, or encoded images into an MCAP.

Every file is written atomically (:mod:`mecanum_mj.files`): a temporary file beside the
target, then a rename; on an error no unfinished file is left behind.
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from PIL import Image
from PIL.PngImagePlugin import PngInfo

from analytic.core.errors import ParameterError, check_integer, check_range
from mecanum_mj.files import NAME_MAX, PartialFile, atomic_path, temporary_beside
from mecanum_mj.log.images import ImageFormat
from mecanum_mj.provenance import provenance_line
from mecanum_mj.render.frames import Frame


class ImageLogger(Protocol):
    """What the MCAP sink needs from a writer (``McapRunWriter`` and ``ImageBuffer`` have it)."""

    def add_image(self, t: float, data: bytes, format: str, *, topic: str = ...,
                  frame_id: str = ...) -> None: ...


def check_target(path: str | os.PathLike[str], suffixes: tuple[str, ...], name: str = "path"
                 ) -> Path:
    """``path`` as a writable output file with one of ``suffixes``, or a
    :class:`ParameterError` naming ``name`` and what to change."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise ParameterError(name, str(path), f"must end in {' or '.join(suffixes)}")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise ParameterError(name, str(path), f"directory {str(parent)!r} does not exist; "
                             "create it first")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(name, str(path), f"directory {str(parent)!r} is not writable; "
                             "choose another output path")
    if len(path.name.encode()) > NAME_MAX:
        raise ParameterError(name, str(path), f"its name is longer than {NAME_MAX} bytes")
    if path.is_dir():
        raise ParameterError(name, str(path), "is a directory; give a file name")
    try:  # what the writers do: a temporary beside the target (os.access trusts root)
        temporary_beside(path).unlink()
    except OSError as exc:
        raise ParameterError(name, str(path), f"cannot be written in {str(parent)!r} "
                             f"({exc.strerror or type(exc).__name__})") from None
    return path


def _even(image: np.ndarray) -> np.ndarray:
    """Pad to even height and width by repeating the last row/column (H.264 yuv420p)."""
    pad_h, pad_w = image.shape[0] % 2, image.shape[1] % 2
    if pad_h or pad_w:
        image = np.pad(image, ((0, pad_h), (0, pad_w), (0, 0)), mode="edge")
    return image


def _keep(last: float | None, time: float, rate: float) -> bool:
    """Whether a frame at ``time`` is due, at most ``rate`` per second after ``last``."""
    # 1e-9 s absorbs the rounding of k / fps frame times.
    return last is None or time >= last + 1.0 / rate - 1e-9


class VideoSink:
    """H.264 MP4 through imageio-ffmpeg's bundled ffmpeg, into a temporary file."""

    def __init__(self, path: Path, fps: float, quality: int) -> None:
        import imageio.v2 as imageio

        self._part = PartialFile(path)
        try:
            self._writer = imageio.get_writer(
                str(self._part.temp), format="FFMPEG", mode="I", fps=fps, codec="libx264",
                pixelformat="yuv420p", quality=quality, macro_block_size=1,
                ffmpeg_log_level="error",
                output_params=["-metadata", f"comment={provenance_line()}"])
        except BaseException:
            self._part.discard()
            raise
        self.count = 0

    def add(self, time: float, image: np.ndarray) -> None:
        try:
            self._writer.append_data(_even(image))
        except OSError as exc:
            raise _encoder_error(exc, self._part.target) from None
        self.count += 1

    def finish(self, error: BaseException | None = None) -> None:
        try:
            try:
                self._writer.close()
            except OSError as exc:
                if error is None:
                    raise _encoder_error(exc, self._part.target) from None
            if error is None and self.count and not mp4_complete(self._part.temp):
                # ffmpeg's exit status is not reported: a file without its index means
                # ffmpeg could not finish it (a full disk while writing the trailer).
                raise _encoder_error(OSError(errno.EIO, "ffmpeg did not finish the file"),
                                     self._part.target)
            if error is None and self.count == 0:
                raise ParameterError("frames", "empty", "need at least one frame for a video")
            if error is None:
                self._part.commit()
        finally:
            self._part.discard()


GIF_COLORS = 48
"""Colours of the GIF's one palette: with no dithering, flat floor and body colours stay
flat and compress (the tour at 10 frames/s, 320 x 240, with its overlay: 10 MB at 256
colours per frame and 15 frames/s, 2.0 MB at 64 shared colours, less at 48)."""

_DISK_FULL = "No space left on device"
MIN_FREE_BYTES = 1 << 20
"""Free space below which a failed encoder is taken to have filled the disk [bytes]."""


def _encoder_error(exc: OSError, path: Path) -> OSError:
    """The real cause of an ffmpeg failure: the broken pipe to ffmpeg hides why ffmpeg
    stopped (its log is inside the message); a full disk becomes ``ENOSPC`` naming the file,
    anything else one line with the first line of ffmpeg's complaint."""
    text = str(exc)
    try:
        usage = os.statvfs(path.parent)
        full = usage.f_bavail * usage.f_frsize < MIN_FREE_BYTES
    except OSError:
        full = False
    if _DISK_FULL in text or full or exc.errno == errno.ENOSPC:
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
    first = next((line for line in text.splitlines() if line.strip()), type(exc).__name__)
    return OSError(exc.errno or errno.EIO, f"the video encoder failed ({first.strip()})",
                   str(path))


def mp4_complete(path: Path) -> bool:
    """Whether ``path`` is a whole MP4: its top-level boxes tile the file exactly and one of
    them is the ``moov`` index, which ffmpeg writes last."""
    size = path.stat().st_size
    seen = set()
    with open(path, "rb") as fh:
        offset = 0
        while offset < size:
            fh.seek(offset)
            head = fh.read(16)
            if len(head) < 8:
                return False
            length, kind = int.from_bytes(head[:4], "big"), head[4:8]
            if length == 1 and len(head) == 16:
                length = int.from_bytes(head[8:16], "big")
            elif length == 0:
                length = size - offset
            if length < 8:
                return False
            seen.add(kind)
            offset += length
    return offset == size and b"moov" in seen


class GifSink:
    """Palette frames (one byte per pixel) kept at most ``fps`` per second, all on the
    first frame's palette of ``colors`` colours, undithered, so unchanged pixels stay
    unchanged and each frame stores only what differs."""

    def __init__(self, path: Path, fps: float, scale: float, colors: int = GIF_COLORS) -> None:
        self._path, self._fps, self._scale, self._colors = path, fps, scale, colors
        self._frames: list[Image.Image] = []
        self._times: list[float] = []
        self._palette: Image.Image | None = None

    @property
    def count(self) -> int:
        return len(self._frames)

    def add(self, time: float, image: np.ndarray) -> None:
        if not _keep(self._times[-1] if self._times else None, time, self._fps):
            return
        picture = Image.fromarray(image)
        if self._scale != 1.0:
            size = (max(1, round(picture.width * self._scale)),
                    max(1, round(picture.height * self._scale)))
            picture = picture.resize(size, Image.Resampling.LANCZOS)
        if self._palette is None:
            self._palette = picture.quantize(colors=self._colors,
                                             method=Image.Quantize.MEDIANCUT)
        self._frames.append(picture.quantize(palette=self._palette, dither=Image.Dither.NONE))
        self._times.append(time)

    def finish(self, error: BaseException | None = None) -> None:
        if error is not None:
            return
        if not self._frames:
            raise ParameterError("frames", "empty", "need at least one frame for a GIF")
        # GIF delays count in 10 ms: differences of times rounded to 10 ms keep the total
        # duration right (e.g. 15 frames/s alternates 60 and 70 ms).
        ticks = np.round(100.0 * (np.asarray(self._times) - self._times[0])).astype(int)
        delays = [10 * int(d) for d in np.diff(ticks)]
        delays.append(delays[-1] if delays else round(100.0 / self._fps) * 10)
        with atomic_path(self._path) as tmp:
            self._frames[0].save(tmp, format="GIF", save_all=True,
                                 append_images=self._frames[1:], duration=delays, loop=0,
                                 disposal=1, optimize=True, comment=provenance_line())


class PngSink:
    """One PNG per frame, ``<directory>/<prefix>_<k:05d>.png``."""

    def __init__(self, directory: Path, prefix: str) -> None:
        self._directory, self._prefix = directory, prefix
        self.paths: list[Path] = []
        self._info = PngInfo()
        self._info.add_text("Software", provenance_line())

    @property
    def count(self) -> int:
        return len(self.paths)

    def add(self, time: float, image: np.ndarray) -> None:
        path = self._directory / f"{self._prefix}_{len(self.paths):05d}.png"
        with atomic_path(path) as tmp:
            Image.fromarray(image).save(tmp, format="PNG", pnginfo=self._info)
        self.paths.append(path)

    def finish(self, error: BaseException | None = None) -> None:
        return None


class McapSink:
    """Encoded frames at most ``rate`` per second into a writer's ``add_image``."""

    def __init__(self, writer: ImageLogger, rate: float, camera: str,
                 format: ImageFormat | str) -> None:
        self._format = ImageFormat.parse(format)
        self._writer, self._rate, self._camera = writer, rate, camera
        self._last: float | None = None
        self.count = 0

    def add(self, time: float, image: np.ndarray) -> None:
        if not _keep(self._last, time, self._rate):
            return
        self._last = time
        self._writer.add_image(time, encode_image(image, self._format), self._format,
                               topic=f"/camera/{self._camera}", frame_id=self._camera)
        self.count += 1

    def finish(self, error: BaseException | None = None) -> None:
        return None


Sink = VideoSink | GifSink | PngSink | McapSink
"""Any frame output: ``add(time, image)`` per frame, then ``finish(error)`` once."""


def drain(frames: Iterable[Frame], sinks: Sequence[Sink]) -> int:
    """Feed every frame to every sink; finish them all (atomically) at the end."""
    count = 0
    try:
        for time, image in frames:
            for sink in sinks:
                sink.add(time, image)
            count += 1
    except BaseException as exc:
        for sink in sinks:
            with contextlib.suppress(Exception):
                sink.finish(exc)
        raise
    for i, sink in enumerate(sinks):
        try:
            sink.finish()
        except BaseException as exc:
            for rest in sinks[i + 1:]:  # discard the others' temporaries too
                with contextlib.suppress(Exception):
                    rest.finish(exc)
            raise
    return count


def check_quality(quality: int) -> None:
    """Check an imageio video quality, an integer in [1, 10]."""
    check_integer("quality", quality, 1, 10)


def write_video(frames: Iterable[Frame], path: str | os.PathLike[str], fps: float,
                *, quality: int = 7) -> int:
    """Encode frames to an H.264 MP4 (imageio-ffmpeg's bundled ffmpeg, yuv420p).

    Odd image sizes are padded by one pixel (yuv420p needs even sides).

    Args:
      frames: (time, image) pairs at ``fps``.
      path: Target ``.mp4`` file; its directory must exist and be writable.
      fps: Playback rate [frames/s] (equal to the render rate plays in real time).
      quality: imageio's quality scale, 1 (worst) to 10 (best).

    Returns:
      Number of frames written.
    """
    target = check_target(path, (".mp4",))
    check_range("fps", fps, 0.0, 240.0, low_open=True, unit="frames/s")
    check_quality(quality)
    return drain(frames, [VideoSink(target, fps, quality)])


def write_gif(frames: Iterable[Frame], path: str | os.PathLike[str], fps: float = 10.0,
              *, scale: float = 1.0, colors: int = GIF_COLORS) -> int:
    """Write an animated, looping GIF, keeping frames at most ``fps`` per second.

    Frames closer than 1/fps to the last kept one are dropped (GIFs grow fast); every kept
    frame is quantised, undithered, to the first frame's palette of ``colors`` colours
    (:class:`GifSink`), so memory is about H * W * scale^2 bytes per kept frame.

    Args:
      frames: (time [s], image) pairs, times increasing.
      path: Target ``.gif``.
      fps: Largest GIF frame rate [frames/s], in (0, 50] (GIF delays count in 10 ms).
      scale: Resize factor in (0, 1] applied to each frame.

    Returns:
      Number of frames written.
    """
    target = check_target(path, (".gif",))
    check_range("fps", fps, 0.0, 50.0, low_open=True, unit="frames/s")
    check_range("scale", scale, 0.0, 1.0, low_open=True)
    if not (isinstance(colors, int) and 2 <= colors <= 256):
        raise ParameterError("colors", colors, "must be an integer in [2, 256]")
    sink = GifSink(target, fps, scale, colors)
    drain(frames, [sink])
    return sink.count


def write_pngs(frames: Iterable[Frame], directory: str | os.PathLike[str],
               prefix: str = "frame") -> list[Path]:
    """Write each frame as ``<directory>/<prefix>_<k:05d>.png`` (each file atomically).

    Returns:
      The paths written, in frame order.
    """
    directory = Path(directory)
    check_target(directory / f"{prefix}_00000.png", (".png",), name="directory")
    sink = PngSink(directory, prefix)
    drain(frames, [sink])
    return sink.paths


def encode_image(image: np.ndarray, format: ImageFormat | str = ImageFormat.JPEG, *,
                 quality: int = 85) -> bytes:
    """Encode an RGB image (H, W, 3) uint8 as JPEG (``quality`` 1..95) or PNG bytes."""
    kind = ImageFormat.parse(format)
    buffer = io.BytesIO()
    if kind is ImageFormat.JPEG:
        Image.fromarray(image).save(buffer, format="JPEG", quality=quality)
    else:
        Image.fromarray(image).save(buffer, format="PNG")
    return buffer.getvalue()
