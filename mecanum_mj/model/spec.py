"""Build the MuJoCo mecanum vehicle with ``mujoco.MjSpec``.

Body tree: ``chassis`` (free joint ``root``; frame origin at the geometric centre G at
wheel-axle height) -> four ``<wheel>_wheel`` hub bodies on hinges about the outward axle
(positive clockwise looking outward, the conventions of docs/errata.md) -> ``n`` passive
``<wheel>_roller_kk`` bodies on hinges about their own axes.

Collisions go through MuJoCo's ordinary contype/conaffinity filter, so the vehicle drops into
any scene (``MjSpec.attach`` or ``<include>``) and its rollers meet whatever geoms that scene
has; no explicit ``<pair>`` names a floor. Only the roller collision geoms collide: their
contype is :data:`ROLLER_BIT`, which no vehicle geom has in its conaffinity (rollers never
touch rollers), and their conaffinity is :data:`WORLD_BIT`, MuJoCo's default bit, so they
touch every geom that keeps the default contype. Chassis, hubs and the visual roller meshes
have contype = conaffinity = 0 and touch nothing. The rollers carry their own contact
(``ContactSoftness``: condim 3, sliding friction, ``solref``, ``solimp``) at geom priority
:data:`ROLLER_PRIORITY`: MuJoCo takes a contact's parameters from the geom of higher priority,
whatever the other geom sets. The floor of the built scene (:func:`add_scene`) is an ordinary
floor for everything else: MuJoCo's default bits and friction, with a contact of its own
(:data:`FLOOR_SOLREF` at priority :data:`FLOOR_PRIORITY`, above a user geom's default 0).

Every body carries an explicit inertial; the compiler keeps its default
``inertiafromgeom="auto"``, so a user body without ``<inertial>`` takes its inertia from its
geoms and compiles.

Mass properties (all explicit inertials):
  - chassis: m_b at (com_x, com_y, 0) in {R}; yaw inertia I_b about the centre of mass;
    roll and pitch inertias are those of a uniform box of the chassis size scaled to the
    given I_b: I_xx = I_b (sy^2 + sz^2) / (sx^2 + sy^2), I_yy = I_b (sx^2 + sz^2) /
    (sx^2 + sy^2). Any I_b then satisfies the triangle inequality (I_xx + I_yy >= I_zz).
  - wheels: ``geometry.wheel_geometry``: rollers from their mesh, the hub takes the rest
    so each wheel assembly has exactly m_w, I_w (spin) and I_wz (any axis perpendicular to
    the axle through its centre).
"""

from __future__ import annotations

import functools
import io

import mujoco
import numpy as np

from analytic.core.params import AXLE_SIGN, WHEEL_NAMES, VehicleParams
from mecanum_mj import style
from mecanum_mj.model import geometry, names
from mecanum_mj.model.params import MAX_TORQUE, ContactParams

ROLLER_MESH_FILE = "roller.stl"
HUB_MESH_FILE = "hub.stl"

_GEOM = {
    "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "mesh": mujoco.mjtGeom.mjGEOM_MESH,
}
WORLD_BIT = 1
"""MuJoCo's default contype and conaffinity bit: the floor's and that of every geom a user adds
without setting them; the rollers' conaffinity."""
ROLLER_BIT = 2
"""contype of the roller collision geoms; no geom of the vehicle has it in its conaffinity, so
rollers do not collide with each other."""
FLOOR_PRIORITY = 1
"""Geom priority of the built scene's floor: above MuJoCo's default 0, so a user body resting
on the floor takes the floor's contact (:data:`FLOOR_SOLREF`) whatever its own."""
ROLLER_PRIORITY = 2
"""Geom priority of the roller collision geoms: above the floor's and any default geom's, so
every roller contact has the rollers' parameters (``ContactSoftness``), in any scene."""
FLOOR_SOLREF = (0.005, 1.0)
"""``solref`` (timeconst [s], dampratio) of the floor's contact with user bodies, MuJoCo's
default ``solimp``. MuJoCo's default timeconst 0.02 s lets a 10 cm box dropped from 0.25 m sink
15.6 mm; 5 ms (at least 2 timesteps up to the ``fast`` preset's 2 ms; MuJoCo lengthens it to
2 steps beyond) stops it within 3.8 mm, at rest within 0.1 s (measured at 0.25 and 2 ms)."""
DISABLED = int(mujoco.mjtDisableBit.mjDSBL_ISLAND) | int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)
"""``opt.disableflags`` of every build (island discovery, BVH midphase): no effect on results."""



def chassis_inertia(params: VehicleParams, contact: ContactParams) -> tuple[float, float, float]:
    """Chassis principal inertia (I_xx, I_yy, I_zz = I_b) about its centre of mass [kg m^2].

    Rule: the uniform box's inertia ratios, scaled so that I_zz = I_b (module docstring).
    """
    sx, sy, sz = contact.build.chassis_size
    base = sx * sx + sy * sy
    return (params.I_b * (sy * sy + sz * sz) / base, params.I_b * (sx * sx + sz * sz) / base,
            params.I_b)


def mesh_assets(params: VehicleParams, contact: ContactParams) -> dict[str, bytes]:
    """Binary STL bytes of the roller and hub meshes, keyed by file name (deterministic)."""
    out = {}
    geo = geometry.wheel_geometry(params, contact)
    for name, mesh in ((ROLLER_MESH_FILE, geo.roller_mesh), (HUB_MESH_FILE, geo.hub_mesh)):
        buf = io.BytesIO()
        mesh.export(buf, file_type="stl")
        out[name] = buf.getvalue()
    return out


def rest_height(params: VehicleParams, contact: ContactParams) -> float:
    """Height of G when the lowest collision point of every wheel just touches z = 0 [m]."""
    phases = geometry.wheel_geometry(params, contact).phases
    return float(max(geometry.envelope(params, contact, [0.0], phase=p)[0] for p in phases))


def _quat(mat: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(mat, dtype=float).reshape(9))
    return q


def _add_defaults(spec: mujoco.MjSpec, contact: ContactParams) -> dict[str, mujoco.MjsDefault]:
    visual = spec.add_default(names.VISUAL_CLASS, spec.default)
    visual.geom.group = names.VISUAL_GROUP
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.density = 0.0
    collision = spec.add_default(names.COLLISION_CLASS, spec.default)
    collision.geom.group = names.COLLISION_GROUP
    collision.geom.contype = ROLLER_BIT
    collision.geom.conaffinity = WORLD_BIT
    collision.geom.priority = ROLLER_PRIORITY
    collision.geom.condim = 3
    collision.geom.friction = [contact.softness.friction, 0.0, 0.0]
    collision.geom.solref = list(contact.softness.solref)
    collision.geom.solimp = list(contact.softness.solimp)
    collision.geom.rgba = [0.8, 0.3, 0.2, 0.5]
    return {"visual": visual, "collision": collision}


def _set_options(spec: mujoco.MjSpec, contact: ContactParams) -> None:
    opt = spec.option
    opt.timestep = contact.solver.timestep
    opt.integrator = contact.solver.integrator.mujoco
    opt.solver = contact.solver.solver.mujoco
    opt.jacobian = contact.solver.jacobian.mujoco
    opt.cone = contact.solver.cone.mujoco
    opt.impratio = contact.solver.impratio
    opt.iterations = contact.solver.iterations
    opt.tolerance = contact.solver.tolerance
    # Neither changes a result (measured bit-identical): one constraint island holds the
    # whole vehicle anyway, and a roller body's BVH has only its two geoms to sort.
    opt.disableflags |= DISABLED


def build_spec(params: VehicleParams, contact: ContactParams, *, scene: bool = True
               ) -> mujoco.MjSpec:
    """The vehicle as an ``MjSpec``.

    Args:
      params: The vehicle (shared with the reduced model).
      contact: Contact-model numerics and build options.
      scene: Also add the floor, lights and overview camera of ``models/scene.xml``, so
        the spec compiles to the same simulation as that file.

    Returns:
      The spec, with mesh bytes in ``spec.assets`` so it compiles in memory.

    Raises:
      ParameterError: rollers that do not fit, rollers too heavy for the wheel, a hub
        that hits the rollers.
    """
    geometry.check_roller_fit(params)
    geo = geometry.wheel_geometry(params, contact)
    wheel, shape, phases = geo.mass, geo.collision, geo.phases
    a_ax, t_tr = wheel.roller_axial, wheel.roller_transverse

    spec = mujoco.MjSpec()
    spec.modelname = names.MODEL
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.meshdir = "assets"
    spec.assets = mesh_assets(params, contact)
    _set_options(spec, contact)
    classes = _add_defaults(spec, contact)
    spec.add_mesh(name=names.ROLLER_MESH, file=ROLLER_MESH_FILE)
    spec.add_mesh(name=names.HUB_MESH, file=HUB_MESH_FILE)
    spec.add_material(name="chassis", rgba=[0.25, 0.27, 0.30, 1.0])
    spec.add_material(name="hub", rgba=[0.65, 0.66, 0.68, 1.0])
    spec.add_material(name="roller", rgba=[0.12, 0.12, 0.12, 1.0])
    if scene:
        add_scene(spec)

    z0 = rest_height(params, contact)
    chassis = spec.worldbody.add_body(name=names.CHASSIS, pos=[0.0, 0.0, z0])
    chassis.add_freejoint(name=names.ROOT_JOINT)
    chassis.explicitinertial = True
    chassis.mass = params.m_b
    chassis.ipos = [params.com_x, params.com_y, 0.0]
    chassis.iquat = [1.0, 0.0, 0.0, 0.0]
    chassis.inertia = list(chassis_inertia(params, contact))
    chassis.add_geom(name=names.CHASSIS_GEOM, default=classes["visual"],
                     type=mujoco.mjtGeom.mjGEOM_BOX,
                     size=[0.5 * v for v in contact.build.chassis_size], material="chassis")
    chassis.add_site(name=names.G_SITE, size=[0.01, 0.0, 0.0], group=4)
    chassis.add_site(name=names.COM_SITE, pos=[params.com_x, params.com_y, 0.0],
                     size=[0.012, 0.0, 0.0], group=4)
    chassis.add_camera(name=names.TRACK_CAMERA, mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                       pos=[0.0, -1.6, 1.1], xyaxes=[1.0, 0.0, 0.0, 0.0, 0.57, 0.82])

    for i, wname in enumerate(WHEEL_NAMES):
        x, y = params.wheel_positions[i]
        left = AXLE_SIGN[i] < 0  # the wheel frame {W} is turned half a turn about Z
        body = chassis.add_body(name=names.wheel_body(wname), pos=[x, y, 0.0],
                                quat=[0.0, 0.0, 0.0, 1.0] if left else [1.0, 0.0, 0.0, 0.0])
        body.add_joint(name=names.wheel_joint(wname), type=mujoco.mjtJoint.mjJNT_HINGE,
                       axis=[1.0, 0.0, 0.0], frictionloss=params.r * params.f[i],
                       armature=wheel.armature)
        body.explicitinertial = True
        body.mass = wheel.hub_mass
        body.ipos = [0.0, 0.0, 0.0]
        body.iquat = [1.0, 0.0, 0.0, 0.0]
        body.inertia = list(wheel.hub_inertia)
        body.add_geom(name=names.hub_geom(wname), default=classes["visual"],
                      type=mujoco.mjtGeom.mjGEOM_MESH, meshname=names.HUB_MESH, material="hub")
        centres, rots = geometry.roller_frames(params, int(params.handedness[i]), phases[i])
        for k in range(params.n_rollers):
            roller = body.add_body(name=names.roller_body(wname, k), pos=centres[k].tolist(),
                                   quat=_quat(rots[k]).tolist())
            roller.add_joint(name=names.roller_joint(wname, k),
                             type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, 1.0],
                             damping=contact.softness.roller_damping)
            roller.explicitinertial = True
            roller.mass = params.m_roller
            roller.ipos = [0.0, 0.0, 0.0]
            roller.iquat = [1.0, 0.0, 0.0, 0.0]
            roller.inertia = [t_tr, t_tr, a_ax]
            roller.add_geom(name=names.roller_visual(wname, k), default=classes["visual"],
                            type=mujoco.mjtGeom.mjGEOM_MESH, meshname=names.ROLLER_MESH,
                            material="roller")
            col = roller.add_geom(name=names.roller_collision(wname, k),
                                  default=classes["collision"], type=_GEOM[shape.kind],
                                  size=list(shape.size))
            if shape.kind == "mesh":
                col.meshname = names.ROLLER_MESH
        spec.add_actuator(name=names.wheel_motor(wname), target=names.wheel_joint(wname),
                          trntype=mujoco.mjtTrn.mjTRN_JOINT, gear=[1.0, 0, 0, 0, 0, 0],
                          ctrlrange=[-MAX_TORQUE, MAX_TORQUE], forcelimited=False)

    # Home: the chassis upright at rest height, every hinge at 0. The free joint comes first
    # (the chassis is the first body) and takes 7 coordinates, each hinge one.
    sizes = {mujoco.mjtJoint.mjJNT_FREE: 7, mujoco.mjtJoint.mjJNT_HINGE: 1}
    assert spec.joints[0].name == names.ROOT_JOINT
    qpos = np.zeros(sum(sizes[j.type] for j in spec.joints))
    qpos[:7] = [0.0, 0.0, z0, 1.0, 0.0, 0.0, 0.0]
    spec.add_key(name=names.HOME_KEY, qpos=qpos.tolist())
    return spec


def add_scene(spec: mujoco.MjSpec) -> None:
    """Floor (checker), lights and the overview camera, as in ``models/scene.xml``
    (:mod:`mecanum_mj.style`).

    The floor keeps MuJoCo's default collision bits, condim and friction; its own contact
    (:data:`FLOOR_SOLREF`, :data:`FLOOR_PRIORITY`) applies to user bodies only, the rollers'
    priority being higher."""
    floor = style.FLOOR
    spec.add_texture(name=floor.texture, type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=floor.texture_size,
                     height=floor.texture_size, rgb1=list(floor.rgb1), rgb2=list(floor.rgb2))
    mat = spec.add_material(name=floor.material, texrepeat=list(floor.texrepeat),
                            reflectance=floor.reflectance)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = floor.texture
    spec.worldbody.add_geom(name=names.FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=[0.0, 0.0, 0.05], material=floor.material,
                            priority=FLOOR_PRIORITY, solref=list(FLOOR_SOLREF))
    for light in style.LIGHTS:
        spec.worldbody.add_light(name=light.name, pos=list(light.pos), dir=list(light.dir),
                                 diffuse=list(light.diffuse), specular=list(light.specular))
    spec.worldbody.add_camera(name=names.OVERVIEW_CAMERA, pos=[0.0, -4.0, 3.0],
                              xyaxes=[1.0, 0.0, 0.0, 0.0, 0.6, 0.8])


def build_model(params: VehicleParams, contact: ContactParams | None = None, *,
                scene: bool = True) -> mujoco.MjModel:
    """Compile :func:`build_spec` (with the floor when ``scene``)."""
    return build_spec(params, contact or ContactParams(), scene=scene).compile()


@functools.lru_cache(maxsize=16)
def compiled_model(params: VehicleParams, contact: ContactParams) -> mujoco.MjModel:
    """The compiled scene (floor + vehicle) that every run steps, cached per parameter
    pair. Do not modify it."""
    return build_model(params, contact, scene=True)
