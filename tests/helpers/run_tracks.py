"""Synthetic runs for the tests of the run writers (MCAP, ROS 2 bag, Rerun): a model driving
a circle with wheel speeds from Eq. (1), and the meshes drawn in each frame."""

from __future__ import annotations

import math

import numpy as np
import trimesh

from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.records import Track

PARAMS = VehicleParams()


def jacobian(theta: float, p: VehicleParams) -> np.ndarray:
    """Eq. (1): phidot = J(theta) qdot, J = -(sqrt2 / r) K R(theta)."""
    s, k = math.sqrt(2) / 2, p.k
    K = np.array([[-s, s, k], [-s, -s, k], [s, -s, k], [s, s, k]])
    c, n = math.cos(theta), math.sin(theta)
    R = np.array([[c, n, 0], [-n, c, 0], [0, 0, 1]])
    return -(math.sqrt(2) / p.r) * K @ R


def circle(name: str, radius: float = 1.0, omega: float = 0.5, duration: float = 2.0,
           n: int = 401, three_d: bool = False) -> Track:
    """G on a circle about the origin facing along its velocity, with wheel speeds from
    the inverse kinematics and wheel angles their trapezoidal integral."""
    t = np.linspace(0.0, duration, n)
    a = omega * t
    q = np.column_stack([radius * np.cos(a), radius * np.sin(a), a])
    qdot = np.column_stack([-radius * omega * np.sin(a), radius * omega * np.cos(a),
                            np.full(n, omega)])
    phidot = np.array([jacobian(th, PARAMS) @ qd for th, qd in zip(q[:, 2], qdot,
                                                                      strict=True)])
    phi = np.vstack([np.zeros(4), np.cumsum(0.5 * (phidot[1:] + phidot[:-1])
                                            * np.diff(t)[:, None], axis=0)])
    tau = np.column_stack([np.sin(t + i) for i in range(4)])
    pos = quat = None
    if three_d:
        pos = np.column_stack([q[:, :2], PARAMS.r + 0.001 * np.sin(3 * t)])
        tilt = 0.01 * np.sin(2 * t)  # a small roll about X_R on top of the yaw
        quat = np.column_stack([np.cos(a / 2) * np.cos(tilt / 2),
                                np.cos(a / 2) * np.sin(tilt / 2),
                                np.sin(a / 2) * np.sin(tilt / 2),
                                np.sin(a / 2) * np.cos(tilt / 2)])
    return Track(name, t, q, qdot, phi, phidot, tau, pos, quat)


def frame_meshes() -> dict[str, trimesh.Trimesh]:
    """A box for the chassis and a cylinder for each wheel, in their frames."""
    out = {"chassis": trimesh.creation.box((2 * PARAMS.a, 2 * PARAMS.b, 0.05))}
    for w in WHEEL_NAMES:
        out[f"wheel_{w}"] = trimesh.creation.cylinder(PARAMS.r, 0.04, sections=16)
    return out


__all__ = ["PARAMS", "circle", "frame_meshes", "jacobian"]
