"""Encoded camera images on their way into an MCAP: their format, and a buffer that holds
them until the run's file is written."""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Sequence

from analytic.core.errors import ParameterError


class ImageFormat(enum.StrEnum):
    """Encoding of a ``foxglove.CompressedImage`` (its ``format`` field)."""

    JPEG = "jpeg"
    PNG = "png"

    @property
    def signature(self) -> bytes:
        """The first bytes of every file of this format."""
        return _SIGNATURES[self]

    @classmethod
    def parse(cls, value: object, name: str = "format") -> ImageFormat:
        """``value`` as a format, or :class:`ParameterError` naming ``name`` and the choices."""
        try:
            return cls(str(value))
        except ValueError:
            raise ParameterError(name, value, f"must be one of {[f.value for f in cls]}"
                                 ) from None


_SIGNATURES = {ImageFormat.PNG: b"\x89PNG\r\n\x1a\n", ImageFormat.JPEG: b"\xff\xd8\xff"}


@dataclasses.dataclass(frozen=True)
class CameraView:
    """Where a camera was and what it saw, for ``/tf`` and ``foxglove.CameraCalibration``.

    Attributes:
      position: Camera position in ``world``, shape (3,) [m].
      orientation: Orientation (w, x, y, z) of its optical frame in ``world``: x right,
        y down, z along the view (Foxglove's camera convention; MuJoCo's camera frame
        turned half a turn about its x axis).
      width, height: Image size [px].
      fovy: Vertical field of view [rad], in (0, pi).
    """

    position: Sequence[float]
    orientation: Sequence[float]
    width: int
    height: int
    fovy: float

    def __post_init__(self) -> None:
        if len(self.position) != 3 or len(self.orientation) != 4:
            raise ParameterError("position, orientation", (self.position, self.orientation),
                                 "need 3 and 4 numbers")
        if not (0.0 < self.fovy < math.pi) or self.width <= 0 or self.height <= 0:
            raise ParameterError("fovy, width, height", (self.fovy, self.width, self.height),
                                 "need 0 < fovy < pi [rad] and a positive size [px]")

    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) [px] of the pinhole: square pixels, f = (h / 2) / tan(fovy / 2),
        the principal point at the image centre."""
        f = 0.5 * self.height / math.tan(0.5 * self.fovy)
        return f, f, 0.5 * self.width, 0.5 * self.height


@dataclasses.dataclass(frozen=True)
class ImageRecord:
    """One encoded frame waiting to be logged: time [s], bytes, format, the image topic,
    the camera frame and, when known, the camera's pose and intrinsics."""

    t: float
    data: bytes
    format: ImageFormat
    topic: str
    frame_id: str
    camera: CameraView | None = None


class ImageBuffer:
    """Collects rendered frames through the writer's ``add_image`` signature, so a renderer
    can run before the MCAP is written and :func:`~mecanum_mj.log.write_run` interleaves
    them by time."""

    def __init__(self) -> None:
        self.images: list[ImageRecord] = []

    def add_image(self, t: float, data: bytes, format: str, *, topic: str = "/camera/image",
                  frame_id: str = "camera", camera: CameraView | None = None) -> None:
        """Keep one frame (same arguments as :meth:`McapRunWriter.add_image`)."""
        self.images.append(ImageRecord(float(t), bytes(data), ImageFormat.parse(format), topic,
                                       frame_id, camera))

    def with_cameras(self, views: Sequence[CameraView]) -> None:
        """Attach one :class:`CameraView` to each kept frame, in order."""
        if len(views) != len(self.images):
            raise ParameterError("views", len(views), f"needs one per frame ({len(self.images)})")
        self.images = [dataclasses.replace(im, camera=v)
                       for im, v in zip(self.images, views, strict=True)]


__all__ = ["CameraView", "ImageBuffer", "ImageFormat", "ImageRecord"]
