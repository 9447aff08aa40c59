"""The two optional roller terms of the reduced model, from the contact kinematics of the
exact-profile roller touching the floor.

Geometry (exact profile of :mod:`analytic.core.rollers`). Wheel i has its centre at (x_i, y_i)
in {R}, outward axle e_a = eps_i X_R (eps = +1 for wheels 1 and 4, -1 for 2 and 3) and the
wheel frame (X_w, Y_w, Z_w) = (eps X_R, eps Y_R, Z_R). The roller whose middle is at the
bottom when the wheel angle psi from it is 0 has, in the wheel frame, the axis direction
a(psi) = (cos g, s_i sin g cos psi, s_i sin g sin psi) through A(psi) = (0, e sin psi,
-e cos psi), with s_i = h_i the wheel's roller handedness (``params.handedness``,
:mod:`analytic.core.layout`): -1, +1, -1, +1 for wheels 1..4 of the ``diamond`` layout, so that at
psi = 0 the axes in {R} are (1,-1), (1,1), (1,-1), (1,1) / sqrt2 (docs/errata.md, conventions), and
the opposite signs for ``x``; psi grows as the wheel turns the positive way. The floor
contact is P = A + sigma a + rho n with sigma = -s_i sigma_G(psi),
rho = rho_G(psi) and n the downward unit normal to a in the plane of a and Z. For the exact
profile P = (x_c(psi), 0, -R) relative to the wheel centre: always directly below the axle,
on the envelope cylinder, only shifted along the axle by x_c (odd in psi).

Rolling without slip at P. The roller can only spin about a, which moves P along
t = a x n (horizontal, normal to a's floor projection a_p). So the hub's velocity at P must
have no component along a_p; in the wheel frame, with (V_X, V_Y) the wheel centre's velocity::

    R phidot = -V_Y - w x_c(psi) - s_i V_X / (tan g cos psi)                     (i)

and the contact roller spins, relative to the hub, at omega_r = -(V_hub . t) / rho.
At psi = 0 (i) is Eq. (1). Away from it the effective roller angle obeys
tan g_eff = tan g cos psi: a given along-axle velocity V_X needs more wheel turning.

Sweep average (the ``roller_kinematics`` term). While one roller passes, psi runs over
[-pi/n, pi/n]. If nu changes little during one passage (about 2 pi r / (n V): 35 ms at
1 m/s for n = 12), then for a wheel whose centre moves along its axle dt is proportional to
cos(psi) dpsi, so time averages over the passage use the weight
w(psi) = cos(psi) / (2 sin(pi/n)). With it the average of (i) is exactly Eq. (1) with the
along-axle term divided by kappa = sin(pi/n) / (pi/n) (the x_c term averages out, being odd):
u -> u / kappa in every row and the yaw lever a + b -> a + b / kappa. The same averaged
relation follows for a wheel driven at constant speed (the along-axle displacement per
passage is kappa times the ideal one), so wheel speeds, the generalized force J^T tau and
the spin energy I_w |J nu|^2 all use this one J: energy stays consistent. Prediction: strafe
lags ideal kinematics by 1 - kappa = 2.55 / 1.64 / 1.14 % for n = 8 / 10 / 12, and pure yaw
by 1 - (a + b)/(a + b/kappa) = 1.33 / 0.85 / 0.59 % for the seed's a and b. (A prototype
contact model with ellipsoid rollers, whose envelope bulges past R, saw about
3.5 / 2.6 / 1.2 %.) Under torque the same J makes strafing *faster* than ideal: a wheel
torque buys 1/kappa more along-axle force, as a lower gear would. The weight is exact when
the along-axle motion dominates and uniform when it is absent; the two averages of
1/cos(psi) differ by O(pi/n)^4 (0.08 % of the lateral term at n = 8). The ripple within a
passage is not modelled.

Roller spin inertia (the ``roller_inertia`` term). Assumptions: exactly one roller per
wheel touches the floor, at the contact point above; it spins about its own axis at the
omega_r the no-slip condition requires, with its own-axis inertia I_ax from
:func:`analytic.core.rollers.roller_mass_properties`; I_w already holds the rollers locked to
the hub (as the contact model builds the wheel), so the roller adds
1/2 I_ax (omega_r^2 + 2 omega_r (Omega_hub . a)), Omega_hub = phidot e_a + w Z; the rollers
off the floor keep their spin and exchange no energy; the hand-over to the next roller
(spin-up and its losses) is not modelled. The term is a constant body-frame generalized
mass once averaged over the sweep with the same weight.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from analytic.core import params as params_module
from analytic.core.errors import check_integer
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.rollers import (
    roller_half_angle,
    roller_mass_properties,
    roller_offset,
    roller_profile,
)

AXLE_SIGN = np.array(params_module.AXLE_SIGN)
"""eps_i: the outward axle of wheel i is eps_i X_R (wheels 1..4)."""

_SWEEP_NODES = 48
"""Gauss-Legendre nodes for sweep averages; the integrands are analytic in psi."""


def finite_roller_factor(n_rollers: int) -> float:
    """kappa = sin(pi/n) / (pi/n): the sweep-averaged along-axle kinematic factor."""
    check_integer("n_rollers", n_rollers, 3)
    h = math.pi / n_rollers
    return math.sin(h) / h


def lateral_scale(params: VehicleParams) -> float:
    """1/kappa, the factor on the along-axle velocity in the averaged J (see module doc)."""
    return 1.0 / finite_roller_factor(params.n_rollers)


@dataclasses.dataclass(frozen=True, eq=False)
class RollerContact:
    """The floor contact of the roller under each wheel at wheel angles psi.

    All vectors are in {R} axes, relative to the wheel centre; shapes (..., 4, 3) for
    vectors and (..., 4) for scalars, the 4 being wheels 1..4.

    Attributes:
      psi: Wheel angle from the contact roller's middle [rad].
      point: Contact point P [m].
      axis: Unit roller axis a (oriented as in the module doc).
      foot: Foot of P on the roller axis, F = P - rho n [m].
      normal: Downward unit normal n from the axis to P.
      radius: Roller radius at the contact rho [m].
      axial: Signed axial position of P along a from the roller's middle [m].
    """

    psi: np.ndarray
    point: np.ndarray
    axis: np.ndarray
    foot: np.ndarray
    normal: np.ndarray
    radius: np.ndarray
    axial: np.ndarray


def _wheel_to_body(vec_w: np.ndarray) -> np.ndarray:
    """Wheel-frame vectors (..., 4, 3) to {R} axes: X_w = eps X_R, Y_w = eps Y_R."""
    out = vec_w.copy()
    out[..., 0] *= AXLE_SIGN
    out[..., 1] *= AXLE_SIGN
    return out


def roller_contact(params: VehicleParams, psi: npt.ArrayLike) -> RollerContact:
    """Contact geometry of the floor roller of every wheel.

    Args:
      params: Vehicle parameters.
      psi: Wheel angles from the contact roller's middle, shape broadcastable to (..., 4)
        (a scalar applies to all wheels), each in [-pi/n, pi/n] [rad].
    """
    psi_arr = np.asarray(psi, dtype=float)
    psi_arr = np.broadcast_to(psi_arr, (*psi_arr.shape[:-1], NUM_WHEELS)
                              if psi_arr.ndim else (NUM_WHEELS,)).copy()
    sigma_g, rho = roller_profile(params, psi_arr)
    g, e = params.gamma, roller_offset(params)
    s_i = params.handedness
    c, s = np.cos(psi_arr), np.sin(psi_arr)
    axis = np.stack([np.full_like(c, math.cos(g)), s_i * math.sin(g) * c,
                     s_i * math.sin(g) * s], axis=-1)
    through = np.stack([np.zeros_like(c), e * s, -e * c], axis=-1)
    axial = -s_i * sigma_g
    foot = through + axial[..., None] * axis
    up = np.array([0.0, 0.0, 1.0])
    a_z = axis[..., 2:3]
    normal = -(up - a_z * axis)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    point = foot + rho[..., None] * normal
    return RollerContact(psi=psi_arr, point=_wheel_to_body(point), axis=_wheel_to_body(axis),
                         foot=_wheel_to_body(foot), normal=_wheel_to_body(normal), radius=rho,
                         axial=axial)


def _centre_velocity_maps(params: VehicleParams) -> np.ndarray:
    """V_C,i = Vmat_i nu, the wheel-centre velocities in {R}: shape (4, 3, 3)."""
    out = np.zeros((NUM_WHEELS, 3, 3))
    for i, (x, y) in enumerate(params.wheel_positions):
        out[i] = [[1.0, 0.0, -y], [0.0, 1.0, x], [0.0, 0.0, 0.0]]
    return out


def _rows(params: VehicleParams, psi: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray,
                                                               RollerContact]:
    contact = roller_contact(params, psi)
    P, a = contact.point, contact.axis
    up = np.array([0.0, 0.0, 1.0])
    e_w = np.array([0.0, 0.0, 1.0])
    e_a = AXLE_SIGN[:, None] * np.array([1.0, 0.0, 0.0])
    a_p = a.copy()
    a_p[..., 2] = 0.0
    vmat = _centre_velocity_maps(params)
    ea_x_P = np.cross(e_a, P)
    z_x_P = np.cross(up, P)
    denom = np.sum(a_p * ea_x_P, axis=-1)
    J = -(np.einsum("...ik,ikj->...ij", a_p, vmat)
          + np.sum(a_p * z_x_P, axis=-1)[..., None] * e_w) / denom[..., None]
    t = np.cross(a, contact.normal)
    v_hub = (vmat + ea_x_P[..., :, None] * J[..., None, :]
             + z_x_P[..., :, None] * e_w)
    W = -np.einsum("...ik,...ikj->...ij", t, v_hub) / contact.radius[..., None]
    return J, W, contact


def contact_constraint_rows(params: VehicleParams, psi: npt.ArrayLike) -> np.ndarray:
    """J_i(psi): phidot_i = J_i(psi) nu by no-slip at the exact contact (eq. i), (..., 4, 3)."""
    return _rows(params, psi)[0]


def roller_spin_rows(params: VehicleParams, psi: npt.ArrayLike) -> np.ndarray:
    """W_i(psi): contact-roller spin relative to its hub omega_r,i = W_i nu, (..., 4, 3).

    omega_r is about :attr:`RollerContact.axis` [rad/s per unit nu].
    """
    return _rows(params, psi)[1]


def _hub_spin_rows(J: np.ndarray, contact: RollerContact) -> np.ndarray:
    """G_i: the hub's spin about the contact roller's axis Omega_hub,i . a_i = G_i nu,
    (..., 4, 3), with Omega_hub . a = (e_a . a) phidot + a_z w and phidot = J nu."""
    e_a = AXLE_SIGN[:, None] * np.array([1.0, 0.0, 0.0])
    ea_dot_a = np.sum(e_a * contact.axis, axis=-1)
    G = ea_dot_a[..., None] * J
    G[..., 2] += contact.axis[..., 2]
    return G


def absolute_spin_rows(params: VehicleParams, psi: npt.ArrayLike) -> np.ndarray:
    """K_i(psi): the contact roller's absolute spin about its axis omega_i = K_i nu,
    (..., 4, 3): the relative spin W_i (:func:`roller_spin_rows`) plus the hub's G_i.

    These are the finite-roller model's K rows (``analytic.finite_rollers``, eq. C).
    """
    J, W, contact = _rows(params, psi)
    return W + _hub_spin_rows(J, contact)


def roller_spin_mass(params: VehicleParams, psi: npt.ArrayLike = 0.0) -> np.ndarray:
    """Generalized mass of the four contact rollers' extra spin energy at psi, (..., 3, 3).

    1/2 nu^T M_r nu = sum_i 1/2 I_ax (omega_r,i^2 + 2 omega_r,i Omega_hub,i . a_i) with
    omega_r = W nu and Omega_hub . a = (e_a . a) phidot + a_z w, phidot = J(psi) nu.
    """
    J, W, contact = _rows(params, psi)
    I_ax = roller_mass_properties(params).I_axial
    G = _hub_spin_rows(J, contact)
    WG = np.einsum("...ij,...ik->...jk", W, G)
    return I_ax * (np.einsum("...ij,...ik->...jk", W, W) + WG + np.swapaxes(WG, -1, -2))


def sweep_nodes(params: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """Nodes psi (K,) and weights (K,) of the sweep average int f w dpsi, w = cos / (2 sin h).

    The weights sum to 1.
    """
    h = roller_half_angle(params)
    x, wq = np.polynomial.legendre.leggauss(_SWEEP_NODES)
    psi = h * x
    weights = h * wq * np.cos(psi) / (2.0 * math.sin(h))
    return psi, weights


def sweep_average(params: VehicleParams,
                  term: Callable[[VehicleParams, np.ndarray], np.ndarray]) -> np.ndarray:
    """Sweep average int term(psi) w(psi) dpsi of a term of the four contact rollers, by
    quadrature at :func:`sweep_nodes`.

    ``term(params, psi)`` takes psi of shape (K, 1) (the same angle on every wheel) and
    returns (K, ...); the average has shape (...). The average of
    :func:`contact_constraint_rows` is the closed form
    :func:`analytic.reduced.kinematics.body_jacobian` with ``lateral_scale(params)``.
    """
    psi, wts = sweep_nodes(params)
    return np.einsum("k,k...->...", wts, term(params, psi[:, None]))


def averaged_roller_spin_mass(params: VehicleParams) -> np.ndarray:
    """Sweep average of :func:`roller_spin_mass`, shape (3, 3): the ``roller_inertia`` term.

    Only the u-u and w-w entries survive: v moves no wheel centre along its axle, and the
    u-w terms of the front and rear wheels cancel. The cancelled entries come out of the
    quadrature as rounding residue (~1e-21 against ~0.05); they are set to exactly 0 so the
    model keeps its exact structure.
    """
    M = sweep_average(params, roller_spin_mass)
    M = 0.5 * (M + M.T)
    M[np.abs(M) < 1e-12 * np.abs(M).max()] = 0.0
    return M


def all_roller_spin_mass(params: VehicleParams) -> np.ndarray:
    """Generalized mass of every roller spinning at its wheel's contact-roller rate, (3, 3).

    The ``roller_spin="all"`` term: n_rollers * :func:`roller_spin_mass` at psi = 0. Summing
    over the ring of n rollers, each at the contact rate omega_r relative to its hub, the
    own-axis energy sum 1/2 I_ax omega_r^2 is n times the contact roller's, the cross term with
    the hub's spin has the same e_a . a_k = cos(gamma) for every roller, and the cross term
    with the yaw rate, a_k,z w, sums to zero around the ring; so the whole is n times the
    contact roller's at the bottom (psi = 0). Entries that cancel between wheels are set to
    exactly 0 (rounding residue), as in :func:`averaged_roller_spin_mass`.
    """
    M = params.n_rollers * roller_spin_mass(params, 0.0)
    M = 0.5 * (M + M.T)
    M[np.abs(M) < 1e-12 * np.abs(M).max()] = 0.0
    return M
