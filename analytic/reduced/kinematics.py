"""Wheel kinematics of the seed's Eq. (1), derived from each wheel's Table 1 geometry.

Wheel i (Table 1) sits at distance l and angle alpha_i from G, its outward axle at angle
alpha_i + beta_i to X_R (0 for wheels 1 and 4, pi for 2 and 3: the axle is eps_i X_R), and
its floor roller at Lin & Shih's roller angle gamma_i = h_i (pi/2 + gamma) (handedness h_i,
:mod:`analytic.core.layout`). No slip along the floor roller's axis gives Lin & Shih's row::

    r phidot_i = [sin(alpha_i + beta_i + gamma_i), -cos(alpha_i + beta_i + gamma_i),
                  -l cos(beta_i + gamma_i)] . nu / cos(gamma_i)                    (1a)

with nu = (u, v, w) = R(theta) qdot the robot-frame velocity. With the axle e_i = eps_i X_R,
the rolling direction f_i = Z x e_i and the wheel-centre velocity
V_i = (u - w y_i, v + w x_i) this is the same row written with vectors::

    r phidot_i = tan(gamma_i) (e_i . V_i) - f_i . V_i,   tan(gamma_i) = -h_i cot(gamma),  (1b)

which is how :func:`body_jacobian` builds it: from the wheel centres (+-a, +-b) exactly,
cot(gamma) as sin(pi/2 - gamma) / sin(gamma) (so the 45-degree wheel gives exactly 1:
math.cos and math.sin of pi/4 differ in the last bit). For the seed's Table 1 (the
``diamond`` layout) (1b) is the printed Eq. (1) bit for bit::

    phidot = J(theta) qdot,   J(theta) = -(sqrt2 / r) K R(theta),

K rows [-s, s, k], [-s, -s, k], [s, -s, k], [s, s, k], s = sqrt2/2,
k = l sin(pi/4 + alpha) = (a + b)/sqrt2, R(theta) = [[cos, sin, 0], [-sin, cos, 0],
[0, 0, 1]]; in nu::

    r phidot_1 =  u - v - (a + b) w        r phidot_3 = -u + v - (a + b) w
    r phidot_2 =  u + v - (a + b) w        r phidot_4 = -u - v - (a + b) w

and for the ``x`` layout (every gamma_i flipped, Lin & Shih's printed signs)::

    r phidot_1 = -u - v - (a - b) w        r phidot_3 =  u + v - (a - b) w
    r phidot_2 = -u + v - (a - b) w        r phidot_4 =  u - v - (a - b) w

so east/west reverse, north/south stay, and the yaw lever drops from a + b to |a - b|.
For both named layouts J^T J = diag(4, 4, 4 k_yaw^2) / r^2 (k_yaw = a + b or a - b) for every
theta; a mixed layout couples the columns. J loses rank for an omni wheel (gamma = pi/2:
no along-axle column) or an ``x`` layout with a = b (no yaw column):
:func:`jacobian_rank` reports it, and the inverses raise instead of returning NaN.

The finite-roller variant (:mod:`analytic.reduced.roller_terms`) divides the along-axle term of
every row by kappa = sin(pi/n)/(pi/n): ``lateral_scale = 1/kappa`` multiplies tan(gamma_i).
Everything is vectorised over leading batch axes of theta, qdot, nu and phidot.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import AXLE_SIGN, NUM_WHEELS, VehicleParams

_INTERNAL_MODE = np.array([0.5, -0.5, 0.5, -0.5])
"""(1, -1, 1, -1)/2: the null space of J^T for both named layouts."""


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


@dataclasses.dataclass(frozen=True)
class WheelAngles:
    """Table 1 of the seed for one vehicle: each wheel's angles, wheels 1..4.

    Attributes:
      alpha: Angle of G -> wheel centre against X_R, shape (4,) [rad]:
        atan(b/a), pi - atan(b/a), pi + atan(b/a), 2 pi - atan(b/a).
      beta: Wheel orientation, the outward axle at alpha_i + beta_i to X_R, shape (4,)
        [rad]: -atan(b/a), atan(b/a), -atan(b/a), atan(b/a).
      gamma: Lin & Shih's roller angle gamma_i = h_i (pi/2 + gamma), shape (4,) [rad]; the
        seed's -(pi/2 + pi/4), +(...), -(...), +(...) for the ``diamond`` layout.
      l: Distance from G to every wheel centre [m].
    """

    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    l: float  # noqa: E741 - the seed's symbol

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "gamma"):
            getattr(self, name).setflags(write=False)


def wheel_angles(params: VehicleParams) -> WheelAngles:
    """The vehicle's Table 1 angles (alpha_i, beta_i, gamma_i), see :class:`WheelAngles`."""
    al = params.alpha
    alpha = np.array([al, math.pi - al, math.pi + al, 2.0 * math.pi - al])
    beta = np.array([-al, al, -al, al])
    gamma = params.handedness * (math.pi / 2 + params.gamma)
    return WheelAngles(alpha=alpha, beta=beta, gamma=gamma, l=params.l)


def lin_shih_rows(angles: WheelAngles) -> np.ndarray:
    """r J_R from Table 1's angles by Lin & Shih's no-slip row (1a), shape (4, 3) [1, 1, m].

    Row i: [sin(alpha_i + beta_i + gamma_i), -cos(alpha_i + beta_i + gamma_i),
    -l cos(beta_i + gamma_i)] / cos(gamma_i). Equals r :func:`body_jacobian` to rounding
    (trigonometry of the printed angles leaves 1e-16 where the exact value is 0).

    Raises:
      ParameterError: some cos(gamma_i) is 0 (rollers along the axle: no mecanum wheel).
    """
    ab = angles.alpha + angles.beta
    cg = np.cos(angles.gamma)
    if np.any(np.abs(cg) < 1e-12):
        raise ParameterError("gamma_i", tuple(angles.gamma.tolist()),
                             "cos(gamma_i) = 0: the rollers lie along the axle, the wheel "
                             "cannot drive and Eq. (1) is singular")
    rows = np.stack([np.sin(ab + angles.gamma), -np.cos(ab + angles.gamma),
                     -angles.l * np.cos(angles.beta + angles.gamma)], axis=-1)
    return rows / cg[:, None]


def _cot(gamma: float) -> float:
    """cot(gamma) = sin(pi/2 - gamma) / sin(gamma): exactly 1 at gamma = math.pi / 4."""
    return math.sin(math.pi / 2 - gamma) / math.sin(gamma)


def roller_slopes(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """tan(gamma_i) = -h_i cot(gamma) / kappa per wheel, shape (4,): the factor on the
    along-axle velocity in (1b) (``lateral_scale`` = 1/kappa, 1 for the ideal Eq. 1)."""
    g = _check_scale(lateral_scale)
    return -params.handedness * g * _cot(params.gamma)


def _body_rows(params: VehicleParams, lateral_scale: float) -> np.ndarray:
    """r J_R by (1b), shape (4, 3) [1, 1, m]."""
    slope = roller_slopes(params, lateral_scale=lateral_scale)
    rows = np.empty((NUM_WHEELS, 3))
    for i, (x, y) in enumerate(params.wheel_positions):
        e = (AXLE_SIGN[i], 0.0)  # outward axle e_i
        f = (-e[1], e[0])  # rolling direction Z x e_i
        lever = (-y, x)  # V_i = (u, v) + w lever
        t = float(slope[i])
        rows[i, 0] = t * e[0] - f[0]
        rows[i, 1] = t * e[1] - f[1]
        rows[i, 2] = t * (e[0] * lever[0] + e[1] * lever[1]) - (f[0] * lever[0]
                                                                + f[1] * lever[1])
    return rows


def yaw_levers(params: VehicleParams) -> np.ndarray:
    """k_i = -r dphidot_i/dw of the ideal Eq. (1), shape (4,) [m]: a + b for every wheel of
    the ``diamond`` layout, a - b for ``x`` (the wheel's yaw lever, signed)."""
    return -_body_rows(params, 1.0)[:, 2]


def body_jacobian(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """J_R: the constant robot-frame wheel Jacobian phidot = J_R nu, shape (4, 3) [1/m, 1].

    Row i is (1b) over r: r phidot_i = tan(gamma_i) (e_i . V_i) - f_i . V_i, where the
    along-axle velocity e_i . V_i = eps_i (u - w y_i) of wheel i's centre is the term
    ``lateral_scale`` (1/kappa, 1 for the ideal Eq. 1) multiplies.
    """
    return _body_rows(params, lateral_scale) / params.r


def jacobian(params: VehicleParams, theta: npt.ArrayLike, *,
             lateral_scale: float = 1.0) -> np.ndarray:
    """J(theta) = J_R R(theta) of Eq. (1): shape (..., 4, 3)."""
    return body_jacobian(params, lateral_scale=lateral_scale) @ rotation(theta)


def b_matrix(params: VehicleParams, theta: npt.ArrayLike) -> np.ndarray:
    """B(theta) of Eq. (2) from Table 1's angles: r J_R R(theta) with J_R by (1a), (..., 4, 3).

    For the ``diamond`` layout these are the seed's printed rows [cos+sin, sin-cos,
    -l sqrt2 sin(pi/4+alpha)], [cos-sin, sin+cos, ...], [-cos-sin, -sin+cos, ...],
    [-cos+sin, -sin-cos, ...]; for ``x`` Lin & Shih's, with -l sqrt2 sin(pi/4 - alpha) in
    the third column. It equals r J(theta) (to rounding: it is built from the angles).
    """
    return lin_shih_rows(wheel_angles(params)) @ rotation(theta)


def _exact_sum(values: np.ndarray) -> float:
    return math.fsum(float(v) for v in values)


def jacobian_gram(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """J_R^T J_R, shape (3, 3) [1/m^2, 1/m, 1].

    Each entry is the exactly rounded sum over the wheels (so entries that cancel between
    wheels are exactly 0): diag(4 / kappa^2, 4, 4 (a + b/kappa)^2) / r^2 for ``diamond``,
    diag(4 / kappa^2, 4, 4 (a - b/kappa)^2) / r^2 for ``x``. J(theta)^T J(theta) =
    R^T (J_R^T J_R) R equals it for every theta when it is diagonal with equal u and v
    entries (kappa = 1 and a named layout).
    """
    rows = _body_rows(params, lateral_scale)
    gram = np.empty((3, 3))
    for j in range(3):
        for k in range(3):
            gram[j, k] = _exact_sum(rows[:, j] * rows[:, k])
    return gram / params.r**2


@dataclasses.dataclass(frozen=True)
class JacobianRank:
    """The rank of the wheel Jacobian J_R of one vehicle, and what it loses.

    Attributes:
      rank: Rank of J_R (3 for a working mecanum vehicle).
      singular_values: Singular values of r J_R, descending, shape (3,) (dimensionless for
        the u and v columns, metres for w: use them to compare layouts of one vehicle).
      yaw_levers: Per-wheel yaw lever k_i = -r dphidot_i/dw, shape (4,) [m]: a + b for
        ``diamond``, a - b for ``x``.
      lost: Unit robot-frame directions (u, v, w) that no wheel constrains or drives,
        shape (3 - rank, 3) (empty for rank 3).
    """

    rank: int
    singular_values: np.ndarray
    yaw_levers: np.ndarray
    lost: np.ndarray

    @property
    def full(self) -> bool:
        """Whether J_R has full column rank 3."""
        return self.rank == 3

    def describe(self) -> str:
        """One line: rank, and the lost directions if any."""
        if self.full:
            values = np.array2string(self.singular_values, precision=4)
            return f"rank 3 (singular values of r J: {values})"
        names = "; ".join(np.array2string(d, precision=3) for d in self.lost)
        return f"rank {self.rank}: no wheel drives or resists nu along {names}"


def jacobian_rank(params: VehicleParams, *, lateral_scale: float = 1.0) -> JacobianRank:
    """:class:`JacobianRank` of ``body_jacobian(params)``.

    Exact zeros decide: an omni wheel (gamma = pi/2) makes the u column exactly 0, an ``x``
    layout with a = b the w column; the rank is numpy's (tolerance max(s) * 4 * eps).
    """
    rows = _body_rows(params, lateral_scale)
    _, s, vt = np.linalg.svd(rows)
    rank = int(np.linalg.matrix_rank(rows))
    lost = vt[rank:].copy()
    for arr in (s, lost):
        arr.setflags(write=False)
    levers = -rows[:, 2]
    levers.setflags(write=False)
    return JacobianRank(rank=rank, singular_values=s, yaw_levers=levers, lost=lost)


def require_full_rank(params: VehicleParams, *, lateral_scale: float = 1.0) -> None:
    """Raise :class:`ParameterError` unless J_R has rank 3, naming what is lost."""
    report = jacobian_rank(params, lateral_scale=lateral_scale)
    if not report.full:
        raise ParameterError(
            "roller_layout", params.layout_name,
            f"gives a wheel Jacobian of {report.describe()} (gamma = {params.gamma:g} rad, "
            f"a = {params.a:g} m, b = {params.b:g} m); the reduced model needs rank 3: "
            "use a mecanum gamma in (0, pi/2) and, for the x layout, a != b")


def _is_diagonal(m: np.ndarray) -> bool:
    return bool(np.all(m[~np.eye(m.shape[0], dtype=bool)] == 0.0))


def body_pseudo_inverse(params: VehicleParams, *, lateral_scale: float = 1.0) -> np.ndarray:
    """(J_R^T J_R)^-1 J_R^T: shape (3, 4); maps phidot to nu.

    Closed form (rows of J_R^T over the diagonal) when J_R^T J_R is diagonal, as for both
    named layouts; a linear solve otherwise.

    Raises:
      ParameterError: J_R has rank < 3 (:func:`jacobian_rank`).
    """
    require_full_rank(params, lateral_scale=lateral_scale)
    J = body_jacobian(params, lateral_scale=lateral_scale)
    gram = jacobian_gram(params, lateral_scale=lateral_scale)
    if _is_diagonal(gram):
        return J.T / np.diag(gram)[:, None]
    return np.linalg.solve(gram, J.T)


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


def internal_mode(params: VehicleParams | None = None, *,
                  lateral_scale: float = 1.0) -> np.ndarray:
    """The unit wheel pattern n spanning the null space of J^T, shape (4,).

    Wheel torques along n produce no generalized force (the wheels only fight each other),
    and every wheel-speed vector J nu is orthogonal to it. n = (1, -1, 1, -1)/2 for both
    named layouts (and for no ``params``); a mixed layout's comes from the SVD of J_R, with
    its first nonzero entry positive.

    Raises:
      ParameterError: J_R has rank < 3, so the null space is not one pattern.
    """
    if params is None:
        return _INTERNAL_MODE.copy()
    rows = _body_rows(params, lateral_scale)
    if np.all(_INTERNAL_MODE @ rows == 0.0):
        return _INTERNAL_MODE.copy()
    require_full_rank(params, lateral_scale=lateral_scale)
    n = np.linalg.svd(rows.T)[2][-1]
    first = n[np.flatnonzero(np.abs(n) > 1e-12)[0]]
    return n * np.sign(first)
