"""The scene as rendered: the project's style applied to a spec, the reduced model's ghost
added to it, and the result compiled.

The style (:mod:`mecanum_mj.style`) changes nothing that the simulation sees. The ghost is
a mocap body, a translucent, outlined copy of chassis and wheels that collides with nothing,
placed each frame at a reduced model's pose (:class:`~mecanum_mj.render.FrameRenderer`).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import mujoco
import numpy as np

from analytic.core.errors import ParameterError, check_range
from analytic.core.params import WHEEL_NAMES, VehicleParams
from analytic.core.rollers import roller_half_length
from mecanum_mj import style
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.render.options import RenderOptions
from mecanum_mj.style import DEFAULT_GHOST


def camera_names(model: mujoco.MjModel) -> list[str]:
    """Names of the model's cameras, in id order."""
    return [model.camera(i).name for i in range(model.ncam)]


GHOST_EDGE_RADIUS = 0.003
"""Radius of the capsules that outline the ghost [m]: 2 px or more at the tracking camera's
640 x 480, thin enough not to hide the vehicle under them."""
GHOST_RIM_SEGMENTS = 12
"""Straight segments of each outlined wheel rim."""
VIDEO_GHOST_ALPHA = 0.15
"""Opacity of the ghost's faces in the video. At ``style.GHOST_ALPHA`` (0.35, the MCAP
scene's) they tint the dark vehicle under them in the ghost's colour, and a ghost a few
centimetres off reads as one coloured vehicle; at 0.15 the vehicle stays dark and the
ghost's opaque outline carries it."""


def _edge(body: mujoco.MjsBody, cls: mujoco.MjsDefault, name: str, start: np.ndarray,
          end: np.ndarray) -> None:
    """One outline capsule of the ghost from ``start`` to ``end`` (body frame) [m]."""
    body.add_geom(name=name, default=cls, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                  fromto=[*start, *end], size=[GHOST_EDGE_RADIUS, 0.0, 0.0],
                  material=names.GHOST_EDGE_MATERIAL)


def add_ghost(spec: mujoco.MjSpec, params: VehicleParams, contact: ContactParams, *,
              form: str = DEFAULT_GHOST, alpha: float = style.GHOST_ALPHA) -> mujoco.MjSpec:
    """Add the ghost to a vehicle spec (:func:`mecanum_mj.model.build_spec`); modifies and
    returns ``spec``.

    The ghost is the mocap body ``names.GHOST`` at the chassis' rest height: a box of the
    chassis size and a cylinder per wheel (radius r, the rollers' axial extent) in the
    translucent material ``names.GHOST_MATERIAL`` of ``form``'s colour
    (:func:`mecanum_mj.style.model_color`) at opacity ``alpha`` (by default that of
    :func:`mecanum_mj.style.ghost_rgba`; the video's is :data:`VIDEO_GHOST_ALPHA`), outlined
    by opaque capsules of the same colour
    (``names.GHOST_EDGE_MATERIAL``) along the box's 12 edges and the wheels' outer rims,
    so that a ghost a few centimetres off the vehicle still shows as a second outline. All
    in the default class ``names.GHOST_CLASS`` (geom group 1, colliding with nothing,
    massless). The home keyframe puts it on the vehicle.

    Args:
      spec: The vehicle's spec, before compiling.
      params: The vehicle (wheel positions and radius).
      contact: Its build options (chassis size).
      form: The model the ghost shows, for its colour.
      alpha: Opacity of the faces, in [0, 1] (the outline is opaque).
    """
    check_range("alpha", alpha, 0.0, 1.0)
    cls = spec.add_default(names.GHOST_CLASS, spec.default)
    cls.geom.group = 1
    cls.geom.contype = 0
    cls.geom.conaffinity = 0
    cls.geom.density = 0.0
    cls.geom.material = names.GHOST_MATERIAL
    rgb = style.model_color(form)
    spec.add_material(name=names.GHOST_MATERIAL, rgba=[*rgb, alpha])
    spec.add_material(name=names.GHOST_EDGE_MATERIAL, rgba=[*rgb, 1.0])
    z0 = float(spec.body(names.CHASSIS).pos[2])
    ghost = spec.worldbody.add_body(name=names.GHOST, mocap=True, pos=[0.0, 0.0, z0])
    size = np.array([0.5 * v for v in contact.build.chassis_size])
    ghost.add_geom(name=names.GHOST_CHASSIS_GEOM, default=cls, type=mujoco.mjtGeom.mjGEOM_BOX,
                   size=size.tolist())
    for axis in range(3):  # the 4 edges along each axis
        others = [a for a in range(3) if a != axis]
        for k, (s1, s2) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
            start = np.zeros(3)
            start[others[0]], start[others[1]] = s1 * size[others[0]], s2 * size[others[1]]
            start[axis], end = -size[axis], start.copy()
            end[axis] = size[axis]
            _edge(ghost, cls, f"{names.GHOST_CHASSIS_GEOM}_edge_{'xyz'[axis]}{k}", start, end)
    half = 0.5 * math.sqrt(2.0) * roller_half_length(params)
    width = half + params.rho_mid * math.sqrt(0.5)
    angles = np.linspace(0.0, 2.0 * math.pi, GHOST_RIM_SEGMENTS + 1)
    for i, wname in enumerate(WHEEL_NAMES):
        x, y = params.wheel_positions[i]
        ghost.add_geom(name=names.ghost_wheel_geom(wname), default=cls,
                       type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[x, y, 0.0],
                       quat=[math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0],
                       size=[params.r, width, 0.0])
        outer = x + math.copysign(width, x)  # the rim away from the chassis
        rim = np.column_stack([np.full(angles.size, outer), y + params.r * np.cos(angles),
                               params.r * np.sin(angles)])
        for k in range(GHOST_RIM_SEGMENTS):
            _edge(ghost, cls, f"{names.ghost_wheel_geom(wname)}_rim_{k:02d}", rim[k],
                  rim[k + 1])
    key = spec.key(names.HOME_KEY)
    if key is not None:
        key.mpos = [0.0, 0.0, z0]
        key.mquat = [1.0, 0.0, 0.0, 0.0]
    return spec


def style_spec(spec: mujoco.MjSpec, options: RenderOptions | None = None) -> mujoco.MjSpec:
    """Give a scene what a good-looking headless render needs; modifies and returns ``spec``.

    Visual changes only (nothing that the simulation sees):

    - an offscreen buffer of at least ``options.width`` x ``options.height``, 4096 px
      shadow maps;
    - the softer render headlight of :mod:`mecanum_mj.style`;
    - a gradient skybox, if the scene has none;
    - the style's checker floor on every plane geom without a material, and every plane's
      material set to world-uniform texture repeats (``texuniform``), so the floor tiles
      about the size of the vehicle (a scale for the eye);
    - only the first (key) light casts shadows (one shadow per object, no overlapping
      fringes on the floor), and it follows the vehicle (a copy on the chassis body in
      ``trackcom`` mode replaces it); the style's key and fill lights are added if the
      scene has none; shadow maps cover 0.3 model extents, fine enough for no acne on the ghost;
    - the ghost's geoms (``options.ghost_body``) enlarged by 1 mm so that, where its pose
      equals the vehicle's, its faces do not z-fight with the coincident chassis faces.
    """
    options = options or RenderOptions()
    vis = spec.visual
    vis.global_.offwidth = max(vis.global_.offwidth, options.width)
    vis.global_.offheight = max(vis.global_.offheight, options.height)
    vis.quality.shadowsize = max(vis.quality.shadowsize, 4096)
    # A shadow frustum of 0.3 model extents (default 0.6) doubles the shadow map's
    # resolution on the vehicle; at 0.6 the translucent ghost shows shadow acne.
    vis.map.shadowscale = 0.3
    headlight = style.RENDER_HEADLIGHT
    vis.headlight.ambient = list(headlight.ambient)
    vis.headlight.diffuse = list(headlight.diffuse)
    vis.headlight.specular = list(headlight.specular)
    if not any(tex.type == mujoco.mjtTexture.mjTEXTURE_SKYBOX for tex in spec.textures):
        sky = style.SKYBOX
        spec.add_texture(name=sky.name, type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=list(sky.rgb1),
                         rgb2=list(sky.rgb2), width=sky.width, height=sky.height)
    planes = [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE]
    if any(not plane.material for plane in planes):
        floor = style.FLOOR
        name = "render_floor"
        spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=list(floor.rgb1),
                         rgb2=list(floor.rgb2), width=floor.texture_size,
                         height=floor.texture_size)
        material = spec.add_material(name=name, reflectance=floor.reflectance)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
        for plane in planes:
            plane.material = plane.material or name
    for material_name in {plane.material for plane in planes}:
        mat = spec.material(material_name)
        if mat is not None:
            # World-uniform tiles about the size of the vehicle, whatever the plane size.
            mat.texuniform = True
            mat.texrepeat = list(style.FLOOR.texrepeat)
    if not spec.lights:
        for light in style.LIGHTS:
            spec.worldbody.add_light(name=f"render_default_{light.name}", pos=list(light.pos),
                                     dir=list(light.dir), diffuse=list(light.diffuse),
                                     specular=list(light.specular))
    lights = list(spec.lights)
    for light in lights:
        light.castshadow = False
    key = lights[0]
    chassis = spec.body(options.chassis_body)
    if chassis is not None and key.mode == mujoco.mjtCamLight.mjCAMLIGHT_FIXED:
        # The key light follows the vehicle at a fixed world offset (the scene's own key
        # light is switched off), so lighting and the shadow map's resolution stay the
        # same over the whole run however far the vehicle drives.
        offset = np.asarray(key.pos) - np.asarray(chassis.pos)
        chassis.add_light(name="render_key", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                          pos=offset.tolist(), dir=list(key.dir), diffuse=list(key.diffuse),
                          specular=list(key.specular), ambient=list(key.ambient),
                          cutoff=key.cutoff, exponent=key.exponent, castshadow=True)
        key.active = False
    else:
        key.castshadow = True
    ghost = spec.body(options.ghost_body)
    if ghost is not None:
        for geom in ghost.geoms:
            geom.size = [s + 0.001 if s > 0 else s for s in geom.size]
    return spec


def load_scene(scene: str | os.PathLike[str] | mujoco.MjSpec,
               options: RenderOptions | None = None) -> mujoco.MjModel:
    """Apply :func:`style_spec` to an MJCF file or an ``MjSpec`` and compile it.

    Args:
      scene: Path of an MJCF scene (e.g. ``models/scene.xml``) or a spec (e.g.
        :func:`add_ghost` applied to ``mecanum_mj.model.build_spec(params, contact)``); a
        spec is modified in place.
      options: Size (for the offscreen buffer) and the ghost's body name.

    Raises:
      ParameterError: the file does not exist.
    """
    if isinstance(scene, mujoco.MjSpec):
        spec = scene
    else:
        path = Path(scene)
        if not path.is_file():
            raise ParameterError("scene", str(path), "must be an existing MJCF file "
                                 "(e.g. models/scene.xml)")
        spec = mujoco.MjSpec.from_file(str(path))
    return style_spec(spec, options).compile()


def vehicle_scene(params: VehicleParams, contact: ContactParams, options: RenderOptions, *,
                  ghost: str | None = DEFAULT_GHOST) -> mujoco.MjModel:
    """The vehicle built from its parameters, with the ghost of model ``ghost`` (None: no
    ghost), styled and compiled for rendering."""
    from mecanum_mj.model.spec import build_spec

    spec = build_spec(params, contact)
    if ghost is not None:
        add_ghost(spec, params, contact, form=ghost, alpha=VIDEO_GHOST_ALPHA)
    return load_scene(spec, options)
