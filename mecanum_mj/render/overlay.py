"""Text drawn over rendered frames: time, camera and the ghost's pose error, and a colour key
of the models drawn."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    return ImageFont.load_default(size=size)


@dataclasses.dataclass(frozen=True)
class LegendEntry:
    """One row of the colour key: a swatch and what it stands for.

    Attributes:
      label: The model's name as the key prints it.
      rgb: Its colour in the frame, each channel in [0, 1].
      outline: Draw the swatch as an outline (the ghost, drawn so in the scene) rather than
        filled (the contact model's vehicle).
    """

    label: str
    rgb: tuple[float, float, float]
    outline: bool = False


def _panel_size(height: int) -> tuple[int, int, int]:
    """(font size, padding, line height) [px] of the panels on a frame ``height`` px high."""
    size = max(9, round(height / 32))
    pad = max(3, size // 3)
    return size, pad, size + pad // 2


def draw_overlay(image: np.ndarray, lines: Sequence[str],
                 legend: Sequence[LegendEntry] = ()) -> np.ndarray:
    """Text lines on a translucent dark panel in the top-left corner, and the colour key
    ``legend`` on one in the top-right corner.

    Args:
      image: RGB image, shape (H, W, 3), uint8; not modified.
      lines: Text lines, top to bottom.
      legend: Rows of the colour key, top to bottom (none: no key).

    Returns:
      A new image of the same shape with the panels drawn.
    """
    size, pad, line_h = _panel_size(image.shape[0])
    font = _font(size)
    base = Image.fromarray(image).convert("RGBA")
    layer = Image.new("RGBA", base.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    if lines:
        boxes = [draw.textbbox((0, 0), line, font=font) for line in lines]
        width = max(box[2] for box in boxes) + 2 * pad
        draw.rectangle((0, 0, width, pad * 2 + line_h * len(lines)), fill=(0, 0, 0, 130))
        for k, line in enumerate(lines):
            draw.text((pad, pad + k * line_h), line, font=font, fill=(255, 255, 255, 255))
    if legend:
        swatch = size  # a square as tall as a capital letter and its descender
        text_w = max(draw.textbbox((0, 0), e.label, font=font)[2] for e in legend)
        width = 3 * pad + swatch + text_w
        left = base.size[0] - width
        draw.rectangle((left, 0, base.size[0], pad * 2 + line_h * len(legend)),
                       fill=(0, 0, 0, 130))
        for k, entry in enumerate(legend):
            top = pad + k * line_h
            rgb = tuple(round(255 * c) for c in entry.rgb)
            box = (left + pad, top + 1, left + pad + swatch, top + swatch)
            if entry.outline:
                draw.rectangle(box, outline=(*rgb, 255), width=max(2, swatch // 5))
            else:  # a light rim, so that a dark model's swatch shows on the dark panel
                draw.rectangle(box, fill=(*rgb, 255), outline=(200, 200, 200, 255))
            draw.text((left + 2 * pad + swatch, top), entry.label, font=font,
                      fill=(255, 255, 255, 255))
    return np.asarray(Image.alpha_composite(base, layer).convert("RGB"))


def overlay_lines(time: float, camera: str, ghost_error: tuple[float, float] | None = None,
                  *, ghost_name: str | None = None, notes: Sequence[str] = ()) -> list[str]:
    """The overlay's text: time and camera, the ghost's form and error if there is one,
    then ``notes`` (the scenario's phase, the wheel torques).

    Args:
      time: Simulated time [s].
      camera: Camera name.
      ghost_error: (distance in the floor plane [m], yaw difference [rad]) of the ghost
        from the vehicle, or None for no ghost line.
      ghost_name: The reduced-model form the ghost shows (None: "reduced model").
      notes: Further lines, in order.
    """
    lines = [f"t = {time:6.2f} s   camera: {camera}"]
    if ghost_error is not None:
        dpos, dyaw = ghost_error
        dyaw = (dyaw + math.pi) % (2.0 * math.pi) - math.pi
        degrees = round(math.degrees(dyaw), 2) + 0.0  # + 0.0 turns -0.0 into 0.0
        lines.append(f"ghost ({ghost_name or 'model'}): {1000.0 * dpos:6.1f} mm  "
                     f"{degrees:+6.2f} deg")
    lines += notes
    return lines


def torque_line(tau: Sequence[float]) -> str:
    """The wheel torques [N m], wheels 1..4, as one overlay line."""
    return "tau [N m]: " + " ".join(f"{v:+.2f}" for v in tau)
