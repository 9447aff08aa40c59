"""The exact roller profile, its mass properties, and the finite-roller contact terms."""

import math

import numpy as np
import pytest

from analytic import VehicleParams
from analytic.core import roller_mass_properties, roller_profile
from analytic.core.rollers import roller_half_angle
from analytic.reduced.kinematics import body_jacobian
from analytic.reduced.roller_terms import (
    AXLE_SIGN,
    averaged_roller_spin_mass,
    contact_constraint_rows,
    finite_roller_factor,
    lateral_scale,
    roller_contact,
    roller_spin_mass,
    roller_spin_rows,
    sweep_average,
)

RNG = np.random.default_rng(2)
COUNTS = (8, 10, 12)


def _params(n: int, **kw: float) -> VehicleParams:
    return VehicleParams(n_rollers=n, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("n", COUNTS)
def test_profile_symmetry_and_middle(n: int) -> None:
    p = _params(n)
    psi = np.linspace(-roller_half_angle(p), roller_half_angle(p), 41)
    sigma, rho = roller_profile(p, psi)
    # the middle sample is psi = 0 exactly; rho there is rho_mid up to 1 ulp (measured 2.2e-16)
    assert sigma[20] == 0.0 and rho[20] == pytest.approx(p.rho_mid, rel=1e-15)
    # sigma is odd and rho even in psi; linspace's nodes are symmetric only to rounding,
    # so equal to a few ulp of O(3 cm) values (1 ulp ~ 3.5e-18 m).
    np.testing.assert_allclose(sigma, -sigma[::-1], rtol=0, atol=1e-16)
    np.testing.assert_allclose(rho, rho[::-1], rtol=0, atol=1e-16)
    assert np.all(np.diff(sigma) > 0)


def test_ninety_degrees_is_an_omni_wheel_arc() -> None:
    p = _params(8, gamma=math.pi / 2)
    psi = np.linspace(-math.pi / 8, math.pi / 8, 17)
    sigma, rho = roller_profile(p, psi)
    e = p.r - p.rho_mid
    # For gamma = 90 deg the profile is the circle of radius R about the wheel axis.
    np.testing.assert_allclose(np.hypot(sigma, rho + e), p.r, rtol=1e-14)


@pytest.mark.parametrize("n", COUNTS)
def test_contact_point_is_at_the_bottom(n: int) -> None:
    p = _params(n)
    h = roller_half_angle(p)
    c = roller_contact(p, np.linspace(-h, h, 25)[:, None])
    # The exact profile touches the floor directly below the axle at depth R: the
    # residuals are rounding of O(R) = O(0.07 m) coordinates.
    np.testing.assert_allclose(c.point[..., 1], 0.0, rtol=0, atol=1e-16)
    np.testing.assert_allclose(c.point[..., 2], -p.r, rtol=0, atol=1e-16)
    # The contact's along-axle offset x_c is odd in psi (a few ulp, as above).
    np.testing.assert_allclose(c.point[..., 0], -c.point[::-1, :, 0], rtol=0, atol=1e-16)
    # Tilted axis: its floor projection makes tan(g_eff) = tan(g) cos(psi) with the axle.
    a = c.axis
    tan_eff = np.abs(a[..., 1]) / np.abs(a[..., 0])
    np.testing.assert_allclose(tan_eff, math.tan(p.gamma) * np.cos(c.psi), rtol=1e-14)


@pytest.mark.parametrize("n", COUNTS)
def test_roller_surface_stays_inside_the_envelope(n: int) -> None:
    p = _params(n)
    h = roller_half_angle(p)
    c = roller_contact(p, 0.0)
    sigma, rho = roller_profile(p, np.linspace(-h, h, 201))
    a, foot0 = c.axis[0], c.foot[0]
    n1 = c.normal[0]
    n2 = np.cross(a, n1)
    beta = np.linspace(0, 2 * np.pi, 181)
    centre = foot0 - c.axial[0] * a
    pts = (centre + sigma[:, None, None] * a
           + rho[:, None, None] * (np.cos(beta)[None, :, None] * n1
                                   + np.sin(beta)[None, :, None] * n2))
    dist = np.hypot(pts[..., 1], pts[..., 2])  # distance from the wheel axis (X_R)
    # Inside the cylinder of radius R up to rounding of O(0.07 m) coordinates.
    assert dist.max() <= p.r * (1 + 1e-14)
    # and touching it along the contact curve (beta where the normal points down).
    assert dist.max() >= p.r * (1 - 1e-6)


@pytest.mark.parametrize("n", COUNTS)
def test_mass_properties_against_independent_quadrature(n: int) -> None:
    p = _params(n)
    props = roller_mass_properties(p)
    # Independent: trapezoid in sigma on a fine grid of the profile.
    h = roller_half_angle(p)
    sigma, rho = roller_profile(p, np.linspace(-h, h, 20001))
    vol = np.pi * np.trapezoid(rho**2, sigma)
    dens = p.m_roller / vol
    i_ax = 0.5 * np.pi * dens * np.trapezoid(rho**4, sigma)
    i_tr = np.pi * dens * np.trapezoid(rho**2 * (rho**2 / 4 + sigma**2), sigma)
    # The trapezoid rule's error on 20000 intervals is ~1/20000^2 relative: 1e-7.
    assert props.volume == pytest.approx(vol, rel=1e-7)
    assert props.I_axial == pytest.approx(i_ax, rel=1e-7)
    assert props.I_transverse == pytest.approx(i_tr, rel=1e-7)
    assert props.length == pytest.approx(sigma[-1] - sigma[0], rel=1e-15)
    # Bounds: between solid cylinders of the end and the middle radius.
    m = p.m_roller
    assert m * props.radius_end**2 / 2 < props.I_axial < m * p.rho_mid**2 / 2
    # Gauss-Legendre has converged: 16 and 64 nodes agree to rounding.
    coarse = roller_mass_properties(p, nodes=16)
    assert coarse.I_axial == pytest.approx(props.I_axial, rel=1e-12)


def test_many_thin_rollers_approach_a_cylinder() -> None:
    p = VehicleParams(n_rollers=400, m_roller=0.001)
    props = roller_mass_properties(p)
    L, m, rho = props.length, p.m_roller, p.rho_mid
    # At n = 400 the radius varies by ~(R / rho_mid) (pi/n)^2 / 2 = 2e-4 along the
    # roller, so a cylinder matches to a few 1e-4.
    assert props.I_axial == pytest.approx(m * rho**2 / 2, rel=1e-3)
    assert props.I_transverse == pytest.approx(m * (rho**2 / 4 + L**2 / 12), rel=1e-3)


@pytest.mark.parametrize("n", COUNTS)
def test_rows_at_roller_middle_are_eq1(n: int) -> None:
    p = _params(n)
    # At psi = 0 the exact contact gives Eq. (1): O(15) entries, rounding 1e-13.
    np.testing.assert_allclose(contact_constraint_rows(p, 0.0), body_jacobian(p),
                               rtol=0, atol=1e-13)


@pytest.mark.parametrize("n", COUNTS)
def test_sweep_average_is_closed_form(n: int) -> None:
    p = _params(n)
    kappa = finite_roller_factor(n)
    # the same closed form evaluated twice: rounding only (measured 0)
    assert kappa == pytest.approx(math.sin(math.pi / n) / (math.pi / n), rel=1e-15)
    # 48-node Gauss-Legendre of an analytic integrand: exact to rounding (O(15) entries).
    np.testing.assert_allclose(sweep_average(p, contact_constraint_rows),
                               body_jacobian(p, lateral_scale=lateral_scale(p)),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", COUNTS)
def test_roller_spin_satisfies_no_slip(n: int) -> None:
    p = _params(n)
    h = roller_half_angle(p)
    psi = RNG.uniform(-h, h, size=(30, 4))
    nu = RNG.normal(size=(30, 3))
    c = roller_contact(p, psi)
    J = contact_constraint_rows(p, psi)
    phidot = np.einsum("kij,kj->ki", J, nu)
    omega_r = np.einsum("kij,kj->ki", roller_spin_rows(p, psi), nu)
    v_centre = np.zeros((30, 4, 3))
    for i, (x, y) in enumerate(p.wheel_positions):
        v_centre[:, i, 0] = nu[:, 0] - nu[:, 2] * y
        v_centre[:, i, 1] = nu[:, 1] + nu[:, 2] * x
    e_a = AXLE_SIGN[:, None] * np.array([1.0, 0, 0])
    omega_hub = phidot[..., None] * e_a + nu[:, None, 2:3] * np.array([0, 0, 1.0])
    v_roller = (v_centre + np.cross(omega_hub, c.point)
                + np.cross(omega_r[..., None] * c.axis, c.point - c.foot))
    # Velocities are O(1 m/s) plus r * O(15 rad/s): 1e-13 is rounding.
    np.testing.assert_allclose(v_roller, 0.0, rtol=0, atol=1e-13)


def test_roller_spin_of_pure_lateral_motion_closed_form() -> None:
    p = _params(10)
    h = roller_half_angle(p)
    psi = np.linspace(-h, h, 9)[:, None]
    g = p.gamma
    _, rho = roller_profile(p, psi)
    W = roller_spin_rows(p, psi)
    # Along-axle velocity 1 m/s: |omega_r| = N / (rho sin g cos psi),
    # N = sqrt(cos^2 g + sin^2 g cos^2 psi) (module derivation).
    N = np.sqrt(np.cos(g) ** 2 + np.sin(g) ** 2 * np.cos(psi) ** 2)
    np.testing.assert_allclose(np.abs(W[..., 0]),
                               np.broadcast_to(N / (rho * np.sin(g) * np.cos(psi)), W.shape[:2]),
                               rtol=1e-13)


@pytest.mark.parametrize("n", COUNTS)
def test_roller_spin_mass_is_energy(n: int) -> None:
    p = _params(n)
    nu = RNG.normal(size=(10, 3))
    psi = RNG.uniform(-roller_half_angle(p), roller_half_angle(p), size=(10, 4))
    M = roller_spin_mass(p, psi)
    # W^T G + G^T W is symmetric in exact arithmetic; the two einsum orders round apart by
    # about one ulp of the largest entry (measured 8.7e-19 on 0.0077). Four ulps of the
    # largest entry allows that rounding under any summation order, and nothing more.
    ulps = 4 * np.finfo(float).eps * np.abs(M).max()
    np.testing.assert_allclose(M, np.swapaxes(M, -1, -2), rtol=0, atol=ulps)
    I_ax = roller_mass_properties(p).I_axial
    omega_r = np.einsum("kij,kj->ki", roller_spin_rows(p, psi), nu)
    phidot = np.einsum("kij,kj->ki", contact_constraint_rows(p, psi), nu)
    c = roller_contact(p, psi)
    hub_dot_a = phidot * c.axis[..., 0] * AXLE_SIGN + nu[:, 2:3] * c.axis[..., 2]
    direct = 0.5 * I_ax * np.sum((omega_r + hub_dot_a) ** 2 - hub_dot_a**2, axis=-1)
    # Energies of O(1e-2) J: 1e-16 absolute is rounding.
    np.testing.assert_allclose(0.5 * np.einsum("ki,kij,kj->k", nu, M, nu), direct, rtol=1e-12,
                               atol=1e-16)
    avg = averaged_roller_spin_mass(p)
    assert np.all(np.linalg.eigvalsh(avg[[0, 2]][:, [0, 2]]) > 0)
    # Only lateral motion and yaw spin the contact rollers (v moves no wheel centre along
    # its axle).
    np.testing.assert_allclose(avg[1], 0.0, atol=1e-15)
