"""The project's look, defined once: scene lights, floor, sky and the colour of each model.

Used by the model builder (:func:`mecanum_mj.model.spec.add_scene`), the generated
``models/scene.xml`` (``tools/build_models.py``), the renderer's styling
(:mod:`mecanum_mj.render.scene`), the plots and the MCAP scene. Plain data only: this module
imports nothing that builds MuJoCo models.

Each model has one colour wherever it is drawn (the path and error plots, the translucent
ghosts in Foxglove and in the video): the contact model and the reduced-model forms by
name (:data:`MODEL_COLORS`), any other name (a custom form) the next colour of
:data:`FALLBACK_COLORS` in the order it appears (:func:`model_colors`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

RGB = tuple[float, float, float]
"""A colour, each channel in [0, 1]."""
RGBA = tuple[float, float, float, float]
"""A colour with opacity, each channel in [0, 1]."""
Vec3 = tuple[float, float, float]


@dataclasses.dataclass(frozen=True)
class Light:
    """A directional spot light of the scene.

    Attributes:
      name: Element name in the MJCF.
      pos: Position in the world [m].
      dir: Direction it points (need not be unit).
      diffuse: Diffuse colour.
      specular: Specular colour.
    """

    name: str
    pos: Vec3
    dir: Vec3
    diffuse: RGB
    specular: RGB


@dataclasses.dataclass(frozen=True)
class Headlight:
    """MuJoCo's camera-attached headlight (``<visual><headlight>``)."""

    ambient: RGB
    diffuse: RGB
    specular: RGB


@dataclasses.dataclass(frozen=True)
class Floor:
    """The checker floor: texture and material of the plane.

    Attributes:
      texture: Name of the 2-D checker texture.
      material: Name of the floor material.
      rgb1: First checker colour.
      rgb2: Second checker colour.
      texture_size: Checker texture width and height [px].
      texrepeat: Texture repeats per metre with ``texuniform`` (2 x 2: tiles of 0.5 m,
        about the vehicle's size, a scale for the eye).
      reflectance: Floor reflectance in [0, 1] (seen only with reflections on).
    """

    texture: str
    material: str
    rgb1: RGB
    rgb2: RGB
    texture_size: int
    texrepeat: tuple[float, float]
    reflectance: float


@dataclasses.dataclass(frozen=True)
class Skybox:
    """A vertical gradient skybox (``rgb1`` at the top, ``rgb2`` at the bottom)."""

    name: str
    rgb1: RGB
    rgb2: RGB
    width: int
    height: int


FLOOR = Floor(texture="grid", material="grid", rgb1=(0.82, 0.82, 0.78),
              rgb2=(0.55, 0.57, 0.60), texture_size=512, texrepeat=(2.0, 2.0),
              reflectance=0.1)
"""The floor of ``models/scene.xml`` and of every built scene."""

LIGHTS = (
    Light(name="key", pos=(1.0, -1.0, 3.0), dir=(-0.3, 0.3, -1.0), diffuse=(0.7, 0.7, 0.7),
          specular=(0.1, 0.1, 0.1)),
    Light(name="fill", pos=(-2.0, 2.0, 4.0), dir=(0.4, -0.4, -1.0),
          diffuse=(0.35, 0.35, 0.35), specular=(0.0, 0.0, 0.0)),
)
"""Key light first (the one that casts shadows when rendering), then the fill light."""

SCENE_HEADLIGHT = Headlight(ambient=(0.25, 0.25, 0.25), diffuse=(0.3, 0.3, 0.3),
                            specular=(0.0, 0.0, 0.0))
"""The headlight of ``models/scene.xml`` (for MuJoCo's interactive viewer)."""

RENDER_HEADLIGHT = Headlight(ambient=(0.2, 0.2, 0.2), diffuse=(0.15, 0.15, 0.15),
                             specular=(0.05, 0.05, 0.05))
"""The softer headlight of offscreen renders (the key and fill lights do the shading)."""

SKYBOX = Skybox(name="render_skybox", rgb1=(0.62, 0.74, 0.86), rgb2=(0.12, 0.15, 0.2),
                width=512, height=3072)
"""The sky of offscreen renders of scenes that have none."""

MODEL_COLORS: dict[str, RGB] = {
    "contact": (0.133, 0.133, 0.133),
    "lin_shih": (0.839, 0.153, 0.157),
    "corrected": (0.173, 0.627, 0.173),
    "corrected_rollers": (0.25, 0.55, 1.0),
    "roller_memory": (0.0, 0.75, 0.75),
    "finite_rollers": (0.58, 0.33, 0.78),
    "desired": (1.0, 0.6, 0.0),
}
"""The colour of the contact model (the reference), of each named reduced-model form, of
the rigid finite-roller model and of a tracking run's desired path."""

FALLBACK_COLORS: tuple[RGB, ...] = (
    (0.580, 0.404, 0.741),
    (1.0, 0.498, 0.055),
    (0.090, 0.745, 0.812),
    (0.549, 0.337, 0.294),
    (0.890, 0.467, 0.761),
    (0.737, 0.741, 0.133),
)
"""Colours of other models (custom forms), taken in turn and then cycled."""

DEFAULT_GHOST = "corrected_rollers"
"""The model drawn as the translucent ghost in videos unless another is asked for."""

GHOST_ALPHA = 0.35
"""Opacity of a model drawn as a ghost over the reference (MCAP scene and video)."""

SOLID_CHASSIS: RGBA = (0.55, 0.58, 0.62, 1.0)
"""The reference model's chassis in the MCAP scene."""
SOLID_WHEEL: RGBA = (0.18, 0.18, 0.2, 1.0)
"""The reference model's wheels in the MCAP scene."""
REFERENCE_LINE: RGBA = (*MODEL_COLORS["desired"], 1.0)
"""A tracking run's desired path drawn on the floor of the MCAP scene."""


def model_colors(names: Iterable[str]) -> dict[str, RGB]:
    """One colour per model name: :data:`MODEL_COLORS` for the known names, the next of
    :data:`FALLBACK_COLORS` (cycled) for each other name in order of appearance."""
    out: dict[str, RGB] = {}
    others = 0
    for name in names:
        if name in out:
            continue
        if name in MODEL_COLORS:
            out[name] = MODEL_COLORS[name]
        else:
            out[name] = FALLBACK_COLORS[others % len(FALLBACK_COLORS)]
            others += 1
    return out


def model_color(name: str) -> RGB:
    """The colour of one model drawn alone (an unknown name gets the first fallback)."""
    return model_colors([name])[name]


def ghost_rgba(name: str) -> RGBA:
    """The colour and opacity of model ``name`` drawn as a translucent ghost."""
    return (*model_color(name), GHOST_ALPHA)


__all__ = ["FALLBACK_COLORS", "FLOOR", "GHOST_ALPHA", "LIGHTS", "MODEL_COLORS",
           "REFERENCE_LINE", "RENDER_HEADLIGHT",
           "RGB", "RGBA", "SCENE_HEADLIGHT", "SKYBOX", "SOLID_CHASSIS", "SOLID_WHEEL", "Floor",
           "Headlight", "Light", "Skybox", "ghost_rgba", "model_color", "model_colors"]
