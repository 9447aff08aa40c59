"""Roller geometry: exact profile, envelope, mass split, and bad input."""

import math

import numpy as np
import pytest

from analytic import ParameterError, VehicleParams
from analytic.core.rollers import roller_offset, roller_profile
from mecanum_mj.model import geometry
from mecanum_mj.model.params import ContactParams

P = VehicleParams()
C = ContactParams()


def test_profile_touches_the_wheel_cylinder_along_the_contact_curve() -> None:
    # The exact profile's contact point at psi lies on the cylinder of radius r.
    psi = np.linspace(-math.pi / P.n_rollers, math.pi / P.n_rollers, 41)
    sigma, rho = roller_profile(P, psi)
    e = roller_offset(P)
    # depth of the contact point below the axle, with the roller turned by psi
    g = P.gamma
    # point on roller k=0 at axial sigma, radial rho toward the floor, wheel turned by psi
    centre = np.stack([np.zeros_like(psi), e * np.sin(psi), -e * np.cos(psi)], -1)
    axis = np.stack([np.full_like(psi, math.cos(g)), math.sin(g) * np.cos(psi),
                     math.sin(g) * np.sin(psi)], -1)
    # lowest point of the circle of radius rho about the axis at axial sigma
    base = centre - sigma[:, None] * axis  # handedness s = +1: contact at -sigma for psi > 0
    down = np.array([0.0, 0.0, -1.0])
    perp = down - (axis @ down)[:, None] * axis
    perp /= np.linalg.norm(perp, axis=1, keepdims=True)
    lowest = base + rho[:, None] * perp
    # 1e-12 m: the identity is exact; this is float round-off on 0.066 m lengths
    np.testing.assert_allclose(-lowest[:, 2], P.r, atol=1e-12)


def test_roller_mesh_stays_inside_the_wheel_cylinder() -> None:
    centres, rots = geometry.roller_frames(P, 1, 0.0)
    verts = geometry.wheel_geometry(P, C).roller_mesh.vertices @ rots[0].T + centres[0]
    radius = np.hypot(verts[:, 1], verts[:, 2])
    # the revolved surface is inside the cylinder and touches it; 1e-9 m is round-off
    assert radius.max() <= P.r + 1e-9
    # the polyline samples the contact curve, so some vertices are on the cylinder
    assert radius.max() >= P.r - 1e-9


def test_default_envelope_ripple_is_under_a_tenth_of_a_millimetre() -> None:
    # 0.1 mm is about the contact's settled penetration (0.108 mm) and 0.15% of r: a ripple
    # below it keeps the wheel-centre bounce within the contact's own compression and the
    # rolling-radius error under 0.15% (measured 0.050 mm at n = 12)
    assert geometry.ripple(P, C) <= 1e-4


def test_fitted_ellipsoid_beats_the_curvature_match() -> None:
    fit = geometry.ripple(P, C)
    curv = geometry.ripple(P, C.replace(collision="ellipsoid"))
    # the minimax fit of a psi^4 error spreads it: about 4x smaller; 2x is a safe floor
    assert fit < 0.5 * curv


def test_curvature_ellipsoid_matches_second_order() -> None:
    a, c = geometry.curvature_ellipsoid(P)
    psi = np.array([1e-3, 2e-3])
    err = geometry.ellipsoid_envelope(P, a, c, psi) - P.r
    # no psi^2 term left: the error scales like psi^4 (ratio 16 when psi doubles);
    # 10% on the ratio allows the psi^6 term
    assert err[1] / err[0] == pytest.approx(16.0, rel=0.1)


def test_wheel_mass_split_keeps_the_wheel_totals() -> None:
    wm = geometry.wheel_geometry(P, C).mass
    assert wm.hub_mass + P.n_rollers * P.m_roller == pytest.approx(P.m_w, rel=1e-12)
    # spin: hub + armature + ring is I_w exactly; perpendicular: hub + ring is I_wz
    assert wm.hub_inertia[0] + wm.armature + wm.ring_spin == pytest.approx(P.I_w, rel=1e-12)
    assert wm.hub_inertia[1] + wm.ring_perp == pytest.approx(P.I_wz, rel=1e-12)
    assert wm.hub_inertia[1] + wm.hub_inertia[2] >= wm.hub_inertia[0]


def test_roller_mesh_inertia_matches_a_solid_of_revolution() -> None:
    # Axial inertia of a solid of revolution: A = (pi rho_d / 2) int rho^4 ds; with the mass
    # scaled to m_roller. Quadrature on the exact profile vs the mesh: the mesh's 32-gon
    # sections hold slightly less volume; 1% covers the polygon and profile sampling.
    s = np.linspace(-math.pi / P.n_rollers, math.pi / P.n_rollers, 4001)
    sigma, rho = roller_profile(P, s)
    vol = np.trapezoid(math.pi * rho**2, sigma)
    axial = np.trapezoid(0.5 * math.pi * rho**4, sigma) * P.m_roller / vol
    a_ax = geometry.wheel_geometry(P, C).mass.roller_axial
    assert a_ax == pytest.approx(axial, rel=0.01)


@pytest.mark.parametrize(
    ("changes", "contact", "name"),
    [
        ({"rho_mid": 0.018}, {}, "rho_mid"),  # rollers overlap their neighbours
        ({"n_rollers": 3, "rho_mid": 0.03}, {}, "rho_mid"),
        ({"m_roller": 0.04}, {}, "m_roller"),  # 12 x 0.04 < m_w but too much inertia
        ({}, {"hub_radius": 0.05}, "hub_radius"),
    ],
)
def test_bad_geometry_names_the_parameter(changes: dict, contact: dict, name: str) -> None:
    params = P.replace(**changes)
    with pytest.raises(ParameterError) as err:
        c = C.replace(**contact)
        geometry.check_roller_fit(params)
        geometry.wheel_geometry(params, c)
    assert err.value.name == name
    assert "must" in str(err.value)


@pytest.mark.parametrize(
    ("field", "value"),
    [("collision", "capsule"), ("timestep", 0.0), ("roller_phase", "odd"),
     ("chassis_size", (0.4, -0.6, 0.1)), ("timeconst", 0.0004)],
)
def test_bad_contact_params(field: str, value: object) -> None:
    with pytest.raises(ParameterError) as err:
        ContactParams.from_fields(**{field: value})
    assert err.value.name.startswith(field)


def test_too_few_rollers_is_rejected() -> None:
    with pytest.raises(ParameterError) as err:
        VehicleParams(n_rollers=2)
    assert err.value.name == "n_rollers"
