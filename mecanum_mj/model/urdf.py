"""The vehicle as a URDF (``models/mecanum.urdf``), for ``robot_state_publisher`` and RViz,
derived from the MJCF ``mecanum.xml`` as :func:`~mecanum_mj.model.spec.build_spec` writes it
(its numbers as written, 6 significant digits).

Links and joints:
  - ``chassis``: the root link (the MJCF's free-floating chassis body; its pose in
    ``world`` comes from odometry, not from a joint), with the chassis box as visual.
  - ``<wheel>_wheel``: one link per wheel on the continuous joint ``<wheel>_spin`` about
    the outward axle, named and placed as the MJCF's hinge, so ``sensor_msgs/JointState``
    messages of the four wheel joints drive it.
  - The rollers are fixed visuals of their wheel link (the roller mesh at each roller's
    pose), and their mass is part of the wheel link's inertial: the wheel assembly as one
    rigid body. Their passive spin hinges are left out because only the contact model
    knows the roller angles; with 48 continuous roller joints, ``robot_state_publisher``
    would publish no transform for a roller whose angle no message carries, and RViz would
    draw none of them.

Mass properties: the chassis link has the chassis body's mass and inertia; each wheel link
the composite of the hub body and its rollers (parallel-axis theorem), about its centre of
mass, in the link frame. The hinge armature (rotor inertia, spin only) has no place in a
URDF and is left out, so a wheel link's spin inertia is ``I_w`` less the armature
(``models/README.md``). Collision shapes are left out too: the URDF describes the vehicle
for display and kinematics; the MJCF is the simulation model.

Meshes are referenced as the MJCF references them, relative to the file
(``assets/hub.stl``, ``assets/roller.stl``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import build_spec


def _num(value: float) -> str:
    """A float written so that it reads back exactly (17 significant digits at most)."""
    value = float(value)
    return "0" if value == 0.0 else repr(value)


def _vec(values: Sequence[float] | np.ndarray) -> str:
    return " ".join(_num(v) for v in values)


def _mat(quat: Sequence[float]) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion (w, x, y, z), normalised first as MuJoCo's
    compiler does (a quaternion written with 6 digits is not quite a unit one)."""
    q = np.asarray(quat, dtype=float)
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, q / np.linalg.norm(q))
    return out.reshape(3, 3)


def rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """URDF's fixed-axis roll, pitch, yaw of a rotation matrix (3, 3):
    ``R = Rz(yaw) Ry(pitch) Rx(roll)`` [rad]."""
    r = np.asarray(rotation, dtype=float)
    cos_pitch = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cos_pitch)
    if cos_pitch < 1e-12:  # pitch +-pi/2: only roll -+ yaw is defined; roll = 0
        return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def _origin(pos: Sequence[float] | np.ndarray, rotation: np.ndarray) -> str:
    return f'<origin xyz="{_vec(pos)}" rpy="{_vec(rpy(rotation))}"/>'


def _inertial(mass: float, com: Sequence[float] | np.ndarray, inertia: np.ndarray
              ) -> list[str]:
    """The ``<inertial>`` of a link: mass [kg], centre of mass in the link frame [m] and the
    inertia tensor (3, 3) about it in the link frame [kg m^2]."""
    i = np.asarray(inertia, dtype=float)
    return [
        "    <inertial>",
        f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>',
        f'      <mass value="{_num(mass)}"/>',
        f'      <inertia ixx="{_num(i[0, 0])}" ixy="{_num(i[0, 1])}" ixz="{_num(i[0, 2])}" '
        f'iyy="{_num(i[1, 1])}" iyz="{_num(i[1, 2])}" izz="{_num(i[2, 2])}"/>',
        "    </inertial>",
    ]


def _body_inertia(body: mujoco.MjsBody) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass (3,) and inertia tensor (3, 3) about it, in the body's frame,
    of a body with an explicit diagonal inertial."""
    rot = _mat(body.iquat)
    return (float(body.mass), np.asarray(body.ipos, dtype=float),
            rot @ np.diag(np.asarray(body.inertia, dtype=float)) @ rot.T)


def composite_inertia(parts: Sequence[tuple[float, np.ndarray, np.ndarray]]
                      ) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia about it of rigidly joined parts, each given as
    (mass [kg], centre of mass (3,) [m], inertia (3, 3) about it [kg m^2]) in one frame:
    ``I = sum_i I_i + m_i (|d_i|^2 E - d_i d_i^T)``, d_i from the common centre of mass."""
    mass = sum(m for m, _, _ in parts)
    com = sum((m * c for m, c, _ in parts), np.zeros(3)) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _material(name: str, rgba: Sequence[float]) -> list[str]:
    color = " ".join(f"{float(v):.6g}" for v in rgba)
    return [f'  <material name="{name}">', f'    <color rgba="{color}"/>', "  </material>"]


def _mesh_visual(mesh_file: str, pos: Sequence[float] | np.ndarray, rotation: np.ndarray,
                 material: str) -> list[str]:
    return ["    <visual>", f"      {_origin(pos, rotation)}",
            f'      <geometry><mesh filename="{mesh_file}"/></geometry>',
            f'      <material name="{material}"/>', "    </visual>"]


def urdf_text(params: VehicleParams, contact: ContactParams) -> str:
    """The URDF of the vehicle (module docstring), as text."""
    built = build_spec(params, contact, scene=False)
    # The numbers of the MJCF file, as written (MjSpec.to_xml keeps 6 significant digits),
    # not those of the spec in memory: the URDF describes the file beside it.
    spec = mujoco.MjSpec.from_string(built.to_xml(), assets=built.assets)
    mesh_file = {mesh.name: f"{spec.meshdir}/{mesh.file}" for mesh in spec.meshes}
    lines = ['<?xml version="1.0"?>',
             "<!-- Generated by tools/build_models.py from the MjSpec of mecanum.xml; "
             "do not edit. -->",
             f'<robot name="{names.MODEL}">']
    for material in spec.materials:
        lines += _material(material.name, material.rgba)

    chassis = spec.body(names.CHASSIS)
    box = spec.geom(names.CHASSIS_GEOM)
    mass, com, inertia = _body_inertia(chassis)
    lines += [f'  <link name="{names.CHASSIS}">', *_inertial(mass, com, inertia),
              "    <visual>", f"      {_origin(box.pos, _mat(box.quat))}",
              f'      <geometry><box size="{_vec(2.0 * np.asarray(box.size))}"/></geometry>',
              f'      <material name="{box.material}"/>', "    </visual>", "  </link>"]

    for wheel in WHEEL_NAMES:
        body = spec.body(names.wheel_body(wheel))
        hub = spec.geom(names.hub_geom(wheel))
        parts = [_body_inertia(body)]
        visuals = _mesh_visual(mesh_file[hub.meshname], hub.pos, _mat(hub.quat),
                               hub.material)
        for k in range(params.n_rollers):
            roller = spec.body(names.roller_body(wheel, k))
            rot = _mat(roller.quat)
            pos = np.asarray(roller.pos, dtype=float)
            m, c, i = _body_inertia(roller)
            parts.append((m, pos + rot @ c, rot @ i @ rot.T))
            geom = spec.geom(names.roller_visual(wheel, k))
            visuals += _mesh_visual(mesh_file[geom.meshname], pos + rot @ geom.pos,
                                    rot @ _mat(geom.quat), geom.material)
        mass, com, inertia = composite_inertia(parts)
        joint = spec.joint(names.wheel_joint(wheel))
        lines += [f'  <link name="{body.name}">', *_inertial(mass, com, inertia), *visuals,
                  "  </link>",
                  f'  <joint name="{joint.name}" type="continuous">',
                  f'    <parent link="{names.CHASSIS}"/>', f'    <child link="{body.name}"/>',
                  f"    {_origin(body.pos, _mat(body.quat))}",
                  f'    <axis xyz="{_vec(joint.axis)}"/>', "  </joint>"]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


__all__ = ["composite_inertia", "rpy", "urdf_text"]
