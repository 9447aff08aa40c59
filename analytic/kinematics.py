"""Wheel kinematics of the seed's Eq. (1): wheel speeds from the planar velocity and back.

Inverse kinematics (Eq. 1)::

    phidot = J(theta) qdot,   J(theta) = -(sqrt2 / r) K R(theta),

with q = (x, y, theta) in {I}, K rows [-s, s, k], [-s, -s, k], [s, -s, k], [s, s, k],
s = sqrt2/2, k = l sin(pi/4 + alpha) = (a + b)/sqrt2 and
R(theta) = [[cos, sin, 0], [-sin, cos, 0], [0, 0, 1]], which maps qdot to the robot-frame
velocity nu = (u, v, w) = R(theta) qdot (u along X_R, v along Y_R, w = thetadot). In nu the
Jacobian is the constant J_R = -(sqrt2 / r) K::

    r phidot_1 =  u - v - (a + b) w        r phidot_3 = -u + v - (a + b) w
    r phidot_2 =  u + v - (a + b) w        r phidot_4 = -u - v - (a + b) w

J^T J = J_R^T J_R = diag(4, 4, 4 (a + b)^2) / r^2 for every theta, so J has full column
rank and its pseudo-inverse (J^T J)^-1 J^T is closed-form: the least-squares forward
kinematics. The seed's B matrix is r J exactly.

The finite-roller variant (:mod:`analytic.roller_contact`) divides the along-axle (u)
component of every row by kappa = sin(pi/n)/(pi/n): ``lateral_scale = 1/kappa`` here.
Everything is vectorised over leading batch axes of theta, qdot, nu and phidot.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from analytic.errors import ParameterError
from analytic.params import NUM_WHEELS, VehicleParams

_U_SIGN = np.array([1.0, 1.0, -1.0, -1.0])
"""Sign of u in r phidot_i (Eq. 1 in robot-frame velocities), wheels 1..4."""
_V_SIGN = np.array([-1.0, 1.0, 1.0, -1.0])
"""Sign of v in r phidot_i, wheels 1..4."""


def _check_scale(lateral_scale: float) -> float:
    if not (isinstance(lateral_scale, (int, float)) and math.isfinite(lateral_scale)
            and lateral_scale > 0):
        raise ParameterError("lateral_scale", lateral_scale, "must be a finite number > 0")
    return float(lateral_scale)


def _last_axis(name: str, value: npt.ArrayLike, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 1 or arr.shape[-1] != size:
        raise ParameterError(name, arr.shape, f"must have shape (..., {size})")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, "non-finite entries", "every entry must be finite")
    return arr


def _angles(name: str, value: npt.ArrayLike) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, "non-finite entries", "every angle must be finite [rad]")
    return arr


def rotation(theta: npt.ArrayLike) -> np.ndarray:
    """R(theta) of Eq. (1), mapping {I} velocities to {R}: shape (..., 3, 3)."""
    th = _angles("theta", theta)
    c, s = np.cos(th), np.sin(th)
    out = np.zeros((*th.shape, 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def rotation_rate(theta: npt.ArrayLike, thetadot: npt.ArrayLike) -> np.ndarray:
    """dR/dt = thetadot dR/dtheta: shape (..., 3, 3) [1/s]."""
    th = _angles("theta", theta)
    td = _angles("thetadot", thetadot)
    c, s = np.cos(th), np.sin(th)
    out = np.zeros((*np.broadcast_shapes(th.shape, td.shape), 3, 3))
    out[..., 0, 0] = -s * td
    out[..., 0, 1] = c * td
    out[..., 1, 0] = -c * td
    out[..., 1, 1] = -s * td
    return out


def body_velocity(theta: npt.ArrayLike, qdot: npt.ArrayLike) -> np.ndarray:
    """nu = (u, v, w) = R(theta) qdot: robot-frame velocity, shape (..., 3) [m/s, rad/s]."""
    th = _angles("theta", theta)
    qd = _last_axis("qdot", qdot, 3)
    c, s = np.cos(th), np.sin(th)
    shape = np.broadcast_shapes(th.shape, qd.shape[:-1])
    return np.stack([c * qd[..., 0] + s * qd[..., 1], -s * qd[..., 0] + c * qd[..., 1],
                     np.broadcast_to(qd[..., 2], shape)], axis=-1)


def inertial_velocity(theta: npt.ArrayLike, nu: npt.ArrayLike) -> np.ndarray:
    """qdot = R(theta)^T nu: inertial velocity (xdot, ydot, thetadot), shape (..., 3)."""
    th = _angles("theta", theta)
    n = _last_axis("nu", nu, 3)
    c, s = np.cos(th), np.sin(th)
    shape = np.broadcast_shapes(th.shape, n.shape[:-1])
    return np.stack([c * n[..., 0] - s * n[..., 1], s * n[..., 0] + c * n[..., 1],
                     np.broadcast_to(n[..., 2], shape)], axis=-1)


def body_jacobian(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """J_R = -(sqrt2 / r) K: constant robot-frame wheel Jacobian, shape (4, 3) [1/m, 1].

    Row i gives r phidot_i = sign_u,i u / kappa + sign_v,i v - (a + b / kappa) w, with
    1/kappa = ``lateral_scale`` (1 for the ideal Eq. 1): the along-axle velocity of wheel i's
    centre is u - w y_i, and only it is scaled.
    """
    g = _check_scale(lateral_scale)
    J = np.empty((NUM_WHEELS, 3))
    J[:, 0] = _U_SIGN * g
    J[:, 1] = _V_SIGN
    J[:, 2] = -(params.a + params.b * g)
    return J / params.r


def jacobian(params: VehicleParams, theta: npt.ArrayLike, *,
             lateral_scale: float = 1.0) -> np.ndarray:
    """J(theta) = J_R R(theta) of Eq. (1): shape (..., 4, 3)."""
    return body_jacobian(params, lateral_scale=lateral_scale) @ rotation(theta)


def jacobian_rate(params: VehicleParams, theta: npt.ArrayLike, thetadot: npt.ArrayLike, *,
                  lateral_scale: float = 1.0) -> np.ndarray:
    """dJ/dt = J_R dR/dt: shape (..., 4, 3) [1/(m s), 1/s]."""
    return body_jacobian(params, lateral_scale=lateral_scale) @ rotation_rate(theta, thetadot)


def b_matrix(params: VehicleParams, theta: npt.ArrayLike) -> np.ndarray:
    """The seed's B(theta) exactly as printed under Eq. (2): shape (..., 4, 3).

    Rows [cos+sin, sin-cos, -l sqrt2 sin(pi/4+alpha)], [cos-sin, sin+cos, ...],
    [-cos-sin, -sin+cos, ...], [-cos+sin, -sin-cos, ...]. It equals r J(theta).
    """
    th = _angles("theta", theta)
    c, s = np.cos(th), np.sin(th)
    k3 = -params.l * math.sqrt(2.0) * math.sin(math.pi / 4 + params.alpha)
    out = np.empty((*th.shape, NUM_WHEELS, 3))
    out[..., 0, 0], out[..., 0, 1] = c + s, s - c
    out[..., 1, 0], out[..., 1, 1] = c - s, s + c
    out[..., 2, 0], out[..., 2, 1] = -c - s, -s + c
    out[..., 3, 0], out[..., 3, 1] = -c + s, -s - c
    out[..., :, 2] = k3
    return out


def jacobian_gram(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """J_R^T J_R = diag(4 / kappa^2, 4, 4 (a + b/kappa)^2) / r^2, shape (3, 3).

    J(theta)^T J(theta) = R^T (J_R^T J_R) R equals it for every theta when kappa = 1 (Eq. 1);
    with the finite-roller scale only the robot-frame Gram matrix is constant.
    """
    g = _check_scale(lateral_scale)
    return np.diag([4.0 * g * g, 4.0, 4.0 * (params.a + params.b * g) ** 2]) / params.r**2


def body_pseudo_inverse(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """(J_R^T J_R)^-1 J_R^T in closed form: shape (3, 4); maps phidot to nu."""
    J = body_jacobian(params, lateral_scale=lateral_scale)
    return J.T / np.diag(jacobian_gram(params, lateral_scale=lateral_scale))[:, None]


def body_inverse_kinematics(params: VehicleParams, nu: npt.ArrayLike, *,
                            lateral_scale: float = 1.0) -> np.ndarray:
    """phidot = J_R nu: wheel speeds, shape (..., 4) [rad/s], from nu of shape (..., 3)."""
    n = _last_axis("nu", nu, 3)
    return n @ body_jacobian(params, lateral_scale=lateral_scale).T


def body_forward_kinematics(params: VehicleParams, phidot: npt.ArrayLike, *,
                            lateral_scale: float = 1.0) -> np.ndarray:
    """Least-squares nu from wheel speeds: shape (..., 3), from phidot of shape (..., 4).

    Exact when phidot is kinematically compatible (phidot_1 - phidot_2 + phidot_3 -
    phidot_4 = 0); otherwise the velocity whose wheel speeds are closest in the 2-norm.
    """
    p = _last_axis("phidot", phidot, NUM_WHEELS)
    return p @ body_pseudo_inverse(params, lateral_scale=lateral_scale).T


def inverse_kinematics(params: VehicleParams, theta: npt.ArrayLike, qdot: npt.ArrayLike, *,
                       lateral_scale: float = 1.0) -> np.ndarray:
    """Eq. (1): phidot = J(theta) qdot, shape (..., 4) [rad/s].

    Args:
      params: Vehicle parameters (r, a, b).
      theta: Yaw, shape (...) broadcastable with qdot[..., 0] [rad].
      qdot: Inertial velocity (xdot, ydot, thetadot), shape (..., 3) [m/s, rad/s].
      lateral_scale: 1/kappa of the finite-roller correction (1: Eq. 1 as printed).
    """
    return body_inverse_kinematics(params, body_velocity(theta, qdot),
                                   lateral_scale=lateral_scale)


def forward_kinematics(params: VehicleParams, theta: npt.ArrayLike, phidot: npt.ArrayLike, *,
                       lateral_scale: float = 1.0) -> np.ndarray:
    """qdot = J(theta)^+ phidot = R(theta)^T (J_R^T J_R)^-1 J_R^T phidot, shape (..., 3)."""
    return inertial_velocity(theta, body_forward_kinematics(params, phidot,
                                                            lateral_scale=lateral_scale))


def internal_mode() -> np.ndarray:
    """The unit wheel pattern n = (1, -1, 1, -1)/2 spanning the null space of J^T, (4,).

    Wheel torques along n produce no generalized force (the wheels only fight each other),
    and every wheel-speed vector J nu is orthogonal to it.
    """
    return np.array([0.5, -0.5, 0.5, -0.5])
