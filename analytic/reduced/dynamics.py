"""Eq. (2), the reduced dynamics, in robot-frame velocities, plus the printed form in {I}.

In robot-frame velocities nu = (u, v, w) = R(theta) qdot every form of the model reads::

    M nudot + c(nu) = J^T (tau - tau_f),   c(nu) = (-w p_v, w p_u, u p_v - v p_u),
    p = M_rot nu,                                                                     (2R)

with constant M, M_rot and J (:class:`BodyModel`), tau_f the wheel-axle friction torques
r f_i sgn(phidot_i) (erratum 4) and phidot = J nu. c is the coadjoint (Euler-Poincare)
term of a planar rigid body with momentum p, so nu . c(nu) = 0: it does no work.

- M = M_rb + I_w J^T J + M_r: M_rb the chassis and wheels as rigid masses (chassis mass m_b
  at the centre-of-mass offset d, wheel masses at the wheel centres, yaw inertias), I_w J^T J
  the wheel spin energy, M_r the optional contact-roller spin
  (:mod:`analytic.reduced.roller_terms`). A memory form (``roller_spin="memory"``) has the
  finite-roller carrier instead, M = M_c + I_s J^T J + A sum_i K_i^T K_i with M_rot = M_c,
  and its store's forces (:mod:`analytic.reduced.roller_memory`; integrated by
  :class:`analytic.reduced.memory_stepper.MemoryStepper`).
- Holonomic substitution (Lin & Shih, ``gyroscopic=False``): M_rot = M, which is Lagrange's
  equations for T = 1/2 qdot^T R^T M R qdot; it reproduces the printed M(q), C(q, qdot).
- Constraint projection (``gyroscopic=True``, erratum 3): M_rot = M_rb. The spin energies
  belong to the non-holonomic constraint velocities phidot = J nu (and the roller spins); in
  {I} they contribute I_w J^T (J qddot + Jdot qdot), which in {R} is I_w J^T J nudot with
  no rotating-frame term.

The printed matrices (:func:`printed_matrices`) and a direct evaluation in {I} for any form
(:func:`inertial_acceleration`) are kept as references for the fast path.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.friction import FrictionSystem
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import ModelForm, get_form
from analytic.reduced.kinematics import (
    b_matrix,
    body_jacobian,
    internal_mode,
    jacobian_gram,
    require_full_rank,
    rotation,
    rotation_rate,
    yaw_levers,
)
from analytic.reduced.roller_memory import MemoryModel, memory_model
from analytic.reduced.roller_terms import (
    all_roller_spin_mass,
    averaged_roller_spin_mass,
    lateral_scale,
)


def com_offset(params: VehicleParams, form: ModelForm) -> tuple[float, float]:
    """Centre-of-mass position relative to G in {R} that a form actually models [m].

    ``"physical"``: (com_x, com_y). ``"printed"``: the seed's d_1 = com_x, d_2 = com_y put
    it at G - d_1 X_R - d_2 Y_R (erratum 5), i.e. at (-com_x, -com_y).
    """
    if form.com_convention == "physical":
        return (params.com_x, params.com_y)
    return (-params.com_x, -params.com_y)


def rigid_mass_matrix(params: VehicleParams, form: ModelForm) -> np.ndarray:
    """M_rb: chassis and wheels as rigid bodies in robot-frame velocities, shape (3, 3).

    [[m0, 0, -m_b d_y], [0, m0, m_b d_x], [-m_b d_y, m_b d_x, I_rb]] with m0 = m_b + 4 m_w,
    (d_x, d_y) from :func:`com_offset`, and I_rb = I_b + m_b |d|^2 + 4 m_w (a^2 + b^2)
    + 4 I_wz (``yaw_inertia="exact"``) or I_b + m_b |d|^2 + m_w sum_i k_i^2 (Lin & Shih,
    erratum 2: the wheel mass moves with the rolling speed r phidot, so it takes the yaw
    levers k_i of Eq. 1: 4 m_w (a + b)^2 = 8 m_w l^2 sin^2(pi/4 + alpha) for ``diamond``,
    4 m_w (a - b)^2 for ``x``).
    """
    p = params
    dx, dy = com_offset(p, form)
    m0 = p.m_b + 4.0 * p.m_w
    if form.yaw_inertia == "exact":
        wheels = 4.0 * p.m_w * (p.a**2 + p.b**2) + 4.0 * p.I_wz
    else:
        wheels = p.m_w * math.fsum(float(k * k) for k in yaw_levers(p))
    i33 = p.I_b + p.m_b * (dx * dx + dy * dy) + wheels
    return np.array([[m0, 0.0, -p.m_b * dy], [0.0, m0, p.m_b * dx],
                     [-p.m_b * dy, p.m_b * dx, i33]])


def coadjoint(p: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """c = (-w p_v, w p_u, u p_v - v p_u) for momenta p and velocities nu, shape (..., 3)."""
    u, v, w = nu[..., 0], nu[..., 1], nu[..., 2]
    return np.stack([-w * p[..., 1], w * p[..., 0], u * p[..., 1] - v * p[..., 0]], axis=-1)


@dataclasses.dataclass(frozen=True, eq=False)
class BodyModel:
    """The constant robot-frame matrices of Eq. (2R) for one vehicle and one form.

    Attributes:
      params: The vehicle.
      form: The model form.
      J: Wheel Jacobian phidot = J nu, shape (4, 3) (ideal Eq. 1, or the sweep-averaged
        finite-roller one).
      M: Generalized mass, shape (3, 3) [kg, kg m, kg m^2]: 1/2 nu^T M nu is the kinetic energy.
      M_rot: The part of M whose momentum the rotating frame carries, shape (3, 3).
      M_inv: Inverse of M, shape (3, 3).
      friction: Wheel-axle Coulomb friction torques r f_i, shape (4,) [N m].
      G: M^-1 J^T, shape (3, 4): acceleration per unit wheel torque.
      A: J M^-1 J^T, shape (4, 4), rank 3: wheel-speed change per unit wheel impulse.
      P: J (J^T J)^-1, shape (4, 3): least-norm wheel torques giving a generalized force.
      null: Unit vector spanning the null space of J^T, shape (4,) (internal wheel fighting).
      memory: The roller-memory terms of a memory form (``form.memory``; the store's states
        are integrated by :class:`analytic.reduced.memory_stepper.MemoryStepper`), else None.
        M and J are then the vehicle's without the store.
    """

    params: VehicleParams
    form: ModelForm
    J: np.ndarray
    M: np.ndarray
    M_rot: np.ndarray
    M_inv: np.ndarray
    friction: np.ndarray
    G: np.ndarray
    A: np.ndarray
    P: np.ndarray
    null: np.ndarray
    memory: MemoryModel | None = None

    def __post_init__(self) -> None:
        for name in ("J", "M", "M_rot", "M_inv", "friction", "G", "A", "P", "null"):
            getattr(self, name).setflags(write=False)

    def coriolis(self, nu: npt.ArrayLike) -> np.ndarray:
        """c(nu) of Eq. (2R), shape (..., 3)."""
        n = np.asarray(nu, dtype=float)
        return coadjoint(n @ self.M_rot.T, n)

    def wheel_speeds(self, nu: npt.ArrayLike) -> np.ndarray:
        """phidot = J nu, shape (..., 4) [rad/s]."""
        return np.asarray(nu, dtype=float) @ self.J.T

    def friction_torque(self, nu: npt.ArrayLike) -> np.ndarray:
        """Smooth-sign Coulomb torques tau_f = r f sgn(phidot), shape (..., 4) [N m].

        sgn(0) = 0: this is the friction of a slipping wheel; a wheel at rest needs the
        stiction treatment of :mod:`analytic.core.friction`.
        """
        return self.friction * np.sign(self.wheel_speeds(nu))

    def acceleration(self, nu: npt.ArrayLike, tau: npt.ArrayLike, *,
                     friction: bool = False) -> np.ndarray:
        """nudot from Eq. (2R), shape (..., 3).

        Args:
          nu: Robot-frame velocity (u, v, w), shape (..., 3).
          tau: Wheel torques, shape (..., 4) [N m].
          friction: Include tau_f with sgn(phidot) (valid while no wheel is at rest).
        """
        n = np.asarray(nu, dtype=float)
        t = np.asarray(tau, dtype=float)
        if friction:
            t = t - self.friction_torque(n)
        return (t @ self.J - self.coriolis(n)) @ self.M_inv.T

    def kinetic_energy(self, nu: npt.ArrayLike) -> np.ndarray:
        """1/2 nu^T M nu, shape (...) [J]."""
        n = np.asarray(nu, dtype=float)
        return 0.5 * np.einsum("...i,ij,...j->...", n, self.M, n)


def structured_inverse(M: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix that keeps its exact zeros.

    The coordinates split into groups that M does not couple (connected components of the
    graph of its nonzero entries); each diagonal block is inverted alone, so decoupled
    entries of M^-1 are exactly 0 rather than rounding residue. Shape (n, n).
    """
    n = M.shape[0]
    group = list(range(n))
    for i in range(n):
        for j in range(i + 1, n):
            if M[i, j] != 0.0 or M[j, i] != 0.0:
                gi, gj = group[i], group[j]
                group = [gi if g == gj else g for g in group]
    out = np.zeros_like(M)
    for g in sorted(set(group)):
        idx = [i for i in range(n) if group[i] == g]
        block = np.linalg.inv(M[np.ix_(idx, idx)])
        out[np.ix_(idx, idx)] = 0.5 * (block + block.T)
    return out


def friction_system(J: np.ndarray, M: np.ndarray, limit: np.ndarray, *,
                    M_inv: np.ndarray | None = None, gram: np.ndarray | None = None,
                    null: np.ndarray | None = None) -> FrictionSystem:
    """The matrices of the friction update (:class:`analytic.core.friction.FrictionSystem`)
    of B vehicles with wheel Jacobians J (B, 4, 3) and generalized masses M (B, 3, 3).

    G = M^-1 J^T (B, 3, 4), A = J G symmetrised (B, 4, 4), P = J (J^T J)^-1 (B, 4, 3) (J / diag
    when every J^T J is diagonal, as for the named layouts: exact) and the unit null vector n
    of J^T (B, 4) (signed cofactors of J, normalised).

    Args:
      J, M: As above.
      limit: Axle friction torques r f_i, (B, 4) [N m].
      M_inv: M^-1 when known exactly (:func:`structured_inverse`); else M is solved.
      gram: J^T J when known exactly (:func:`analytic.reduced.kinematics.jacobian_gram`).
      null: n when known exactly (:func:`analytic.reduced.kinematics.internal_mode`).
    """
    Jt = np.swapaxes(J, 1, 2)
    G = np.linalg.solve(M, Jt) if M_inv is None else M_inv @ Jt
    if gram is None:
        gram = np.einsum("kia,kib->kab", J, J)
    off = ~np.eye(3, dtype=bool)
    if np.all(gram[:, off] == 0.0):
        P = J / np.diagonal(gram, axis1=1, axis2=2)[:, None, :]
    else:
        P = np.swapaxes(np.linalg.solve(gram, Jt), 1, 2)
    if null is None:
        null = np.stack([(-1.0) ** j * np.linalg.det(np.delete(J, j, axis=1))
                         for j in range(NUM_WHEELS)], axis=-1)
        null = null / np.linalg.norm(null, axis=1, keepdims=True)
    A = J @ G
    return FrictionSystem(J=J, M=M, G=G, A=0.5 * (A + np.swapaxes(A, 1, 2)), P=P, null=null,
                          limit=np.asarray(limit, dtype=float))


@functools.lru_cache(maxsize=256)
def _body_model(params: VehicleParams, form: ModelForm) -> BodyModel:
    scale = lateral_scale(params) if form.roller_kinematics else 1.0
    require_full_rank(params, lateral_scale=scale)
    J = body_jacobian(params, lateral_scale=scale)
    gram = jacobian_gram(params, lateral_scale=scale)  # J^T J, diagonal for named layouts
    M_rb = rigid_mass_matrix(params, form)
    memory = memory_model(params, form, M_rb) if form.memory else None
    if memory is not None:
        M, M_rb = memory.M, memory.M_c
    else:
        M = M_rb + params.I_w * gram
    if form.roller_inertia and memory is None:
        M = M + (all_roller_spin_mass(params) if form.roller_spin == "all"
                 else averaged_roller_spin_mass(params))
    M_rot = M_rb if form.gyroscopic else M
    M_inv = structured_inverse(M)
    friction = params.r * np.asarray(params.f, dtype=float)
    fs = friction_system(J[None], M[None], friction[None], M_inv=M_inv[None], gram=gram[None],
                         null=internal_mode(params, lateral_scale=scale)[None])
    return BodyModel(params=params, form=form, J=J, M=M, M_rot=M_rot.copy(), M_inv=M_inv,
                     friction=friction, G=fs.G[0], A=fs.A[0], P=fs.P[0], null=fs.null[0],
                     memory=memory)


def body_model(params: VehicleParams, form: str | ModelForm = "corrected") -> BodyModel:
    """The :class:`BodyModel` of one vehicle in one form (cached)."""
    if not isinstance(params, VehicleParams):
        raise ParameterError("params", type(params).__name__, "must be a VehicleParams")
    return _body_model(params, get_form(form))


def printed_matrices(params: VehicleParams, q: npt.ArrayLike, qdot: npt.ArrayLike, *,
                     com_convention: str = "printed",
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M(q), C(q, qdot) and B(q) of Eq. (2) exactly as printed, with I_w / r^2 in m33.

    m11 = m22 = m_b + 4 (m_w + I_w/r^2), m12 = 0, m13 = m_b (d_1 sin + d_2 cos),
    m23 = m_b (-d_1 cos + d_2 sin), m33 = m_b (d_1^2 + d_2^2) + I_b
    + 8 (m_w + I_w/r^2) l^2 sin^2(pi/4 + alpha); C has only its third column,
    m_b thetadot (d_1 cos - d_2 sin, d_1 sin + d_2 cos, 0).

    Args:
      params: Vehicle parameters.
      q: Pose (x, y, theta), shape (..., 3).
      qdot: Inertial velocity, shape (..., 3).
      com_convention: ``"printed"`` (d_1, d_2 = com_x, com_y) or ``"physical"``
        (d_1, d_2 = ``params.d_seed``).

    Returns:
      (M (..., 3, 3), C (..., 3, 3), B (..., 4, 3)).
    """
    if com_convention not in ("printed", "physical"):
        raise ParameterError("com_convention", com_convention,
                             "must be one of 'printed', 'physical'")
    p = params
    d1, d2 = (p.com_x, p.com_y) if com_convention == "printed" else p.d_seed
    qa = np.asarray(q, dtype=float)
    qd = np.asarray(qdot, dtype=float)
    th, thd = qa[..., 2], qd[..., 2]
    c, s = np.cos(th), np.sin(th)
    shape = np.broadcast_shapes(th.shape, thd.shape)
    m11 = p.m_b + 4.0 * (p.m_w + p.I_w / p.r**2)
    B0 = b_matrix(p, 0.0)
    m33 = (p.m_b * (d1**2 + d2**2) + p.I_b
           + (p.m_w + p.I_w / p.r**2) * float(np.sum(B0[:, 2] ** 2)))
    M = np.zeros((*shape, 3, 3))
    M[..., 0, 0] = m11
    M[..., 1, 1] = m11
    M[..., 0, 2] = M[..., 2, 0] = p.m_b * (d1 * s + d2 * c)
    M[..., 1, 2] = M[..., 2, 1] = p.m_b * (-d1 * c + d2 * s)
    M[..., 2, 2] = m33
    C = np.zeros((*shape, 3, 3))
    C[..., 0, 2] = p.m_b * thd * (d1 * c - d2 * s)
    C[..., 1, 2] = p.m_b * thd * (d1 * s + d2 * c)
    B = np.broadcast_to(b_matrix(p, th), (*shape, NUM_WHEELS, 3))
    return M, C, B


def inertial_acceleration(model: BodyModel, q: npt.ArrayLike, qdot: npt.ArrayLike,
                          tau: npt.ArrayLike, *, friction: bool = False) -> np.ndarray:
    """qddot in {I} for any form, from Lagrange's equations written out directly.

    (R^T M R) qddot + C_hol(q, qdot) qdot + R^T M_c Rdot qdot = J(theta)^T (tau - tau_f),
    where M_hol = ``model.M_rot`` is treated holonomically (C_hol qdot = thetadot M_hol' qdot
    - 1/2 (qdot^T M_hol' qdot) e_theta, M_hol' = d(R^T M_hol R)/dtheta) and the constraint
    inertia M_c = M - M_rot enters as the time derivative of its constraint velocities
    (I_w J^T (J qddot + Jdot qdot) for the wheels). An independent check of the fast
    robot-frame path. Shapes: q, qdot (..., 3), tau (..., 4); returns (..., 3).
    """
    qa = np.asarray(q, dtype=float)
    qd = np.asarray(qdot, dtype=float)
    t = np.asarray(tau, dtype=float)
    th, thd = qa[..., 2], qd[..., 2]
    R = rotation(th)
    Rp = rotation_rate(th, np.ones_like(th))
    Rt, Rpt = np.swapaxes(R, -1, -2), np.swapaxes(Rp, -1, -2)
    M_in = Rt @ model.M @ R
    M_hol = model.M_rot
    M_c = model.M - model.M_rot
    dM = Rpt @ M_hol @ R + Rt @ M_hol @ Rp
    dMq = np.einsum("...ij,...j->...i", dM, qd)
    c_hol = thd[..., None] * dMq
    c_hol[..., 2] -= 0.5 * np.einsum("...i,...i->...", qd, dMq)
    c_con = np.einsum("...ij,...j->...i", Rt @ M_c @ (thd[..., None, None] * Rp), qd)
    J_in = model.J @ R
    if friction:
        phidot = np.einsum("...ij,...j->...i", J_in, qd)
        t = t - model.friction * np.sign(phidot)
    force = np.einsum("...ji,...j->...i", J_in, t)
    return np.linalg.solve(M_in, (force - c_hol - c_con)[..., None])[..., 0]

