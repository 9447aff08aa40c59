"""Eq. (1) identities: B = r J, J^T J constant and diagonal, exact least-squares inverse."""

import math

import numpy as np

from analytic import VehicleParams
from analytic.reduced import forward_kinematics, inverse_kinematics, jacobian
from analytic.reduced.kinematics import (
    b_matrix,
    body_jacobian,
    body_velocity,
    inertial_velocity,
    internal_mode,
    jacobian_gram,
    rotation,
    rotation_rate,
)

PARAMS = VehicleParams()
RNG = np.random.default_rng(1)
THETAS = RNG.uniform(-10, 10, size=64)
# Every entry below is a handful of products of O(1/r) = O(15) numbers: rounding is
# a few ulp of 15, so 1e-13 absolute is rounding with margin and far below any real error.
ATOL = 1e-13


def test_body_jacobian_is_printed_k_matrix() -> None:
    s, k = math.sqrt(2) / 2, PARAMS.l * math.sin(math.pi / 4 + PARAMS.alpha)
    K = np.array([[-s, s, k], [-s, -s, k], [s, -s, k], [s, s, k]])
    np.testing.assert_allclose(body_jacobian(PARAMS), -(math.sqrt(2) / PARAMS.r) * K,
                               rtol=0, atol=ATOL)


def test_b_equals_r_times_j() -> None:
    np.testing.assert_allclose(b_matrix(PARAMS, THETAS), PARAMS.r * jacobian(PARAMS, THETAS),
                               rtol=0, atol=ATOL * PARAMS.r)


def test_gram_is_constant_diagonal() -> None:
    J = jacobian(PARAMS, THETAS)
    gram = np.swapaxes(J, -1, -2) @ J
    a, b, r = PARAMS.a, PARAMS.b, PARAMS.r
    expected = np.diag([4.0, 4.0, 4 * (a + b) ** 2]) / r**2
    # Entries are sums of four products of O(15) numbers (O(230)): 1e-11 is rounding.
    np.testing.assert_allclose(gram, np.broadcast_to(expected, gram.shape), rtol=0, atol=1e-11)
    np.testing.assert_allclose(jacobian_gram(PARAMS), expected, rtol=0, atol=1e-11)


def test_finite_roller_gram_is_constant_in_robot_frame() -> None:
    scale = 1.0 / 0.97
    Jb = body_jacobian(PARAMS, lateral_scale=scale)
    a, b, r = PARAMS.a, PARAMS.b, PARAMS.r
    expected = np.diag([4 * scale**2, 4.0, 4 * (a + b * scale) ** 2]) / r**2
    # As above: rounding of sums of O(230).
    np.testing.assert_allclose(Jb.T @ Jb, expected, rtol=0, atol=1e-11)
    np.testing.assert_allclose(jacobian_gram(PARAMS, lateral_scale=scale), expected,
                               rtol=0, atol=1e-11)


def test_round_trip_and_pseudo_inverse() -> None:
    qdot = RNG.normal(size=(64, 3))
    phidot = inverse_kinematics(PARAMS, THETAS, qdot)
    # Forward kinematics inverts Eq. 1 exactly: only rounding of O(1) velocities remains.
    np.testing.assert_allclose(forward_kinematics(PARAMS, THETAS, phidot), qdot,
                               rtol=0, atol=1e-13)
    # An incompatible wheel-speed vector: the least-squares residual is orthogonal to the
    # range of J, i.e. along the internal mode (1, -1, 1, -1).
    raw = RNG.normal(size=(64, 4)) * 20
    fit = inverse_kinematics(PARAMS, THETAS, forward_kinematics(PARAMS, THETAS, raw))
    resid = raw - fit
    n = internal_mode()
    # Residuals are O(20) rad/s: 1e-12 is rounding.
    np.testing.assert_allclose(resid, np.outer(resid @ n, n), rtol=0, atol=1e-12)


def test_internal_mode_is_null_space_of_jt() -> None:
    J = jacobian(PARAMS, THETAS)
    np.testing.assert_allclose(np.swapaxes(J, -1, -2) @ internal_mode(), 0.0,
                               rtol=0, atol=ATOL)


def test_rotation_and_velocity_maps_are_inverse() -> None:
    nu = RNG.normal(size=(64, 3))
    qdot = inertial_velocity(THETAS, nu)
    # two planar rotations of O(3) values: a few ulp (measured 4.4e-16); 1e-14 is margin
    np.testing.assert_allclose(body_velocity(THETAS, qdot), nu, rtol=0, atol=1e-14)
    R = rotation(THETAS)
    # the same two rotations, the second as a matrix product (measured 4.4e-16)
    np.testing.assert_allclose(np.einsum("bij,bj->bi", R, qdot), nu, rtol=0, atol=1e-14)


def test_jacobian_rate_is_j_r_times_the_rotation_rate() -> None:
    # dJ/dt = J_R dR/dt (the Jdot of inertial_acceleration), checked against central
    # differences of J(theta).
    eps = 1e-6
    thd = RNG.normal(size=THETAS.shape)
    fd = (jacobian(PARAMS, THETAS + eps) - jacobian(PARAMS, THETAS - eps)) / (2 * eps)
    # Central differences: truncation eps^2 |J'''| ~ 1e-12 * 15, rounding 1e-16 * 15 / eps
    # ~ 2e-9: 1e-8 covers both.
    np.testing.assert_allclose(body_jacobian(PARAMS) @ rotation_rate(THETAS, thd),
                               fd * thd[:, None, None],
                               rtol=0, atol=1e-8 * 15)


def test_batch_shapes() -> None:
    th = RNG.normal(size=(2, 5))
    qdot = RNG.normal(size=(2, 5, 3))
    assert inverse_kinematics(PARAMS, th, qdot).shape == (2, 5, 4)
    assert forward_kinematics(PARAMS, th, np.ones((2, 5, 4))).shape == (2, 5, 3)
    assert jacobian(PARAMS, th).shape == (2, 5, 4, 3)
