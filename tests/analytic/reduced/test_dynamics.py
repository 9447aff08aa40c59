"""Eq. (2): the printed form, the corrections, and the fast robot-frame path against both."""

import dataclasses
import math

import numpy as np
import pytest
from printed_equations import printed_acceleration

from analytic import FORMS, ModelForm, ParameterError, VehicleParams
from analytic.reduced import get_form, jacobian
from analytic.reduced.dynamics import (
    body_model,
    inertial_acceleration,
    printed_matrices,
)
from analytic.reduced.kinematics import body_velocity, rotation, rotation_rate

RNG = np.random.default_rng(3)
OFFSET = VehicleParams(com_x=0.031, com_y=-0.047, f=(0.4, 0.7, 0.2, 0.9))
STATES = 40


def _states() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = RNG.normal(size=(STATES, 3)) * [1, 1, 3]
    qdot = RNG.normal(size=(STATES, 3)) * [1, 1, 2]
    tau = RNG.normal(size=(STATES, 4))
    return q, qdot, tau


def _fast_qddot(form: str | ModelForm, q: np.ndarray, qdot: np.ndarray, tau: np.ndarray,
                params: VehicleParams = OFFSET) -> np.ndarray:
    """qddot from the robot-frame path: qddot = R^T nudot + Rdot^T nu."""
    m = body_model(params, form)
    nu = body_velocity(q[:, 2], qdot)
    nudot = m.acceleration(nu, tau, friction=True)
    R, Rd = rotation(q[:, 2]), rotation_rate(q[:, 2], qdot[:, 2])
    return np.einsum("bji,bj->bi", R, nudot) + np.einsum("bji,bj->bi", Rd, nu)


def test_presets_and_names() -> None:
    assert FORMS["lin_shih"] == ModelForm("lin_shih", False, "printed", False, False)
    assert FORMS["corrected"] == ModelForm("exact", True, "physical", False, False)
    assert FORMS["corrected_rollers"] == ModelForm("exact", True, "physical", True, False, "all")
    for name, form in FORMS.items():
        assert get_form(name) is form and form.name == name
    assert "gyro" in dataclasses.replace(FORMS["corrected"], gyroscopic=False).name
    with pytest.raises(ParameterError, match="lin_shih, corrected, corrected_rollers"):
        get_form("seed")


def test_lin_shih_fast_path_is_the_printed_equations() -> None:
    q, qdot, tau = _states()
    # Both evaluate the same O(1..100) accelerations with different arithmetic; rounding
    # of the 3x3 solve is ~1e-14 relative.
    np.testing.assert_allclose(_fast_qddot("lin_shih", q, qdot, tau),
                               printed_acceleration(OFFSET, q, qdot, tau), rtol=1e-12,
                               atol=1e-12)


def test_printed_c_is_the_christoffel_term_of_printed_m() -> None:
    q, qdot, _ = _states()
    eps = 1e-6
    _, C, _ = printed_matrices(OFFSET, q, qdot)
    step = np.array([0.0, 0.0, eps])
    Mp = (printed_matrices(OFFSET, q + step, qdot)[0]
          - printed_matrices(OFFSET, q - step, qdot)[0]) / (2 * eps)
    dMq = np.einsum("bij,bj->bi", Mp, qdot)
    lagrange = qdot[:, 2:3] * dMq
    lagrange[:, 2] -= 0.5 * np.einsum("bi,bi->b", qdot, dMq)
    # Central differences of O(0.5 kg m) entries: truncation ~eps^2, rounding ~1e-16/eps;
    # 1e-8 covers both.
    np.testing.assert_allclose(np.einsum("bij,bj->bi", C, qdot), lagrange, rtol=0, atol=1e-8)


@pytest.mark.parametrize("name", [*FORMS, "lin_shih+gyro", "exact_yaw_no_gyro",
                                  "rollers_no_gyro"])
def test_fast_path_equals_inertial_lagrange(name: str) -> None:
    forms = {"lin_shih+gyro": dataclasses.replace(FORMS["lin_shih"], gyroscopic=True),
             "exact_yaw_no_gyro": dataclasses.replace(FORMS["corrected"], gyroscopic=False),
             "rollers_no_gyro": dataclasses.replace(FORMS["corrected_rollers"],
                                                    gyroscopic=False)}
    form = forms.get(name, FORMS.get(name))
    assert form is not None
    q, qdot, tau = _states()
    model = body_model(OFFSET, form)
    # Two derivations of the same accelerations; rounding of the solves (1e-14 relative).
    np.testing.assert_allclose(_fast_qddot(form, q, qdot, tau),
                               inertial_acceleration(model, q, qdot, tau, friction=True),
                               rtol=1e-12, atol=1e-12)


def test_corrected_is_physics_md_equation_in_inertial_frame() -> None:
    """(M + I_w J^T J) qddot + C qdot + (4 I_w / r^2) thetadot (ydot, -xdot, 0)
    = J^T (tau - tau_f), with M the printed structure without I_w terms."""
    p = OFFSET
    q, qdot, tau = _states()
    d1, d2 = p.d_seed
    th, thd = q[:, 2], qdot[:, 2]
    s, c = np.sin(th), np.cos(th)
    M = np.zeros((STATES, 3, 3))
    M[:, 0, 0] = M[:, 1, 1] = p.m_b + 4 * p.m_w
    M[:, 0, 2] = M[:, 2, 0] = p.m_b * (d1 * s + d2 * c)
    M[:, 1, 2] = M[:, 2, 1] = p.m_b * (-d1 * c + d2 * s)
    M[:, 2, 2] = p.I_b + p.m_b * (d1**2 + d2**2) + 4 * p.m_w * p.l**2 + 4 * p.I_wz
    J = jacobian(p, th)
    Jt = np.swapaxes(J, 1, 2)
    M = M + p.I_w * Jt @ J
    Cq = np.zeros((STATES, 3))
    Cq[:, 0] = p.m_b * thd * (d1 * c - d2 * s) * thd
    Cq[:, 1] = p.m_b * thd * (d1 * s + d2 * c) * thd
    gyro = 4 * p.I_w / p.r**2 * thd[:, None] * np.stack([qdot[:, 1], -qdot[:, 0],
                                                           0 * thd], axis=1)
    phidot = np.einsum("bij,bj->bi", J, qdot)
    force = np.einsum("bij,bj->bi", Jt, tau - p.r * np.asarray(p.f) * np.sign(phidot))
    ref = np.linalg.solve(M, (force - Cq - gyro)[..., None])[..., 0]
    # Independent implementations; rounding of the solves only.
    np.testing.assert_allclose(_fast_qddot("corrected", q, qdot, tau), ref, rtol=1e-12,
                               atol=1e-12)


def test_yaw_inertia_values() -> None:
    p = VehicleParams()
    ls = body_model(p, "lin_shih").M[2, 2]
    exact = body_model(p, "corrected").M[2, 2]
    printed = p.I_b + 8 * (p.m_w + p.I_w / p.r**2) * p.l**2 * math.sin(math.pi / 4
                                                                        + p.alpha) ** 2
    # Different arithmetic for the same expression: rounding.
    assert ls == pytest.approx(printed, rel=1e-14)
    assert exact == pytest.approx(p.I_b + 4 * p.m_w * p.l**2 + 4 * p.I_wz
                                  + 4 * p.I_w * (p.a + p.b) ** 2 / p.r**2, rel=1e-14)
    # Erratum 2: the difference is 4 m_w ((a+b)^2 - l^2) - 4 I_wz = 8 m_w a b - 4 I_wz.
    assert ls - exact == pytest.approx(8 * p.m_w * p.a * p.b - 4 * p.I_wz, rel=1e-12)
    # Lin & Shih's m33 is about 9 % too high for the seed's numbers (docs/errata.md, erratum 2).
    assert 0.09 < ls / exact - 1 < 0.10


@pytest.mark.parametrize("form", ["corrected", "lin_shih"])
def test_kinetic_energy_from_first_principles(form: str) -> None:
    """1/2 nu^T M nu equals the sum over the bodies, built from positions, not from M."""
    p = OFFSET
    f = get_form(form)
    m = body_model(p, f)
    nu = RNG.normal(size=(STATES, 3))
    u, v, w = nu.T
    sign = 1.0 if f.com_convention == "physical" else -1.0
    dx, dy = sign * p.com_x, sign * p.com_y
    T = 0.5 * p.m_b * ((u - w * dy) ** 2 + (v + w * dx) ** 2) + 0.5 * p.I_b * w**2
    for x, y in p.wheel_positions:
        T += 0.5 * p.m_w * ((u - w * y) ** 2 + (v + w * x) ** 2)
        T += 0.5 * p.I_wz * w**2 if f.yaw_inertia == "exact" else 0.0
    if f.yaw_inertia == "lin_shih":
        # Lin & Shih's wheel yaw inertia: 4 m_w (a+b)^2 instead of 4 m_w l^2 + 4 I_wz.
        T += 0.5 * 4 * p.m_w * ((p.a + p.b) ** 2 - p.l**2) * w**2
    T += 0.5 * p.I_w * np.sum(m.wheel_speeds(nu) ** 2, axis=-1)
    np.testing.assert_allclose(m.kinetic_energy(nu), T, rtol=1e-13)


@pytest.mark.parametrize("name", list(FORMS))
def test_rotating_frame_term_does_no_work(name: str) -> None:
    nu = RNG.normal(size=(STATES, 3)) * 3
    m = body_model(OFFSET, name)
    scale = np.abs(nu).max() ** 2 * np.abs(m.M).max()
    # nu . c(nu) cancels exactly in exact arithmetic; rounding of O(scale) products.
    np.testing.assert_allclose(np.sum(nu * m.coriolis(nu), axis=-1), 0.0, rtol=0,
                               atol=1e-14 * scale)


def test_com_conventions_agree_without_offset() -> None:
    p = VehicleParams()
    a = body_model(p, "corrected").M
    b = body_model(p, dataclasses.replace(FORMS["corrected"], com_convention="printed")).M
    np.testing.assert_array_equal(a, b)
    c = body_model(OFFSET, "corrected").M
    d = body_model(OFFSET, dataclasses.replace(FORMS["corrected"], com_convention="printed")).M
    assert c[0, 2] == -d[0, 2] != 0.0


def test_gyroscopic_term_is_physics_md_formula() -> None:
    q, qdot, tau = _states()
    p = VehicleParams()
    with_g = inertial_acceleration(body_model(p, "corrected"), q, qdot, tau)
    without = inertial_acceleration(
        body_model(p, dataclasses.replace(FORMS["corrected"], gyroscopic=False)), q, qdot, tau)
    M_full = body_model(p, "corrected").M  # rotation-invariant here (no offset)
    gyro = 4 * p.I_w / p.r**2 * qdot[:, 2:3] * np.stack([qdot[:, 1], -qdot[:, 0],
                                                           0 * qdot[:, 0]], axis=1)
    # The two forms differ by exactly M^-1 times the gyroscopic force (rounding only).
    np.testing.assert_allclose(M_full @ (without - with_g).T, gyro.T, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("form", list(FORMS))
def test_exact_friction_terms_agree_with_the_general_ones(form: str) -> None:
    from analytic.reduced.dynamics import friction_system

    for params in (VehicleParams(), OFFSET):
        m = body_model(params, form)
        general = friction_system(m.J[None], m.M[None], m.friction[None])
        # The body model's terms use the exact inverse, Gram matrix and null vector; the
        # general path (the finite-roller model's) solves for them: rounding of O(1-100)
        # entries, 1e-12 absolute.
        for name in ("G", "A", "P"):
            np.testing.assert_allclose(getattr(general, name)[0], getattr(m, name), rtol=0,
                                       atol=1e-12, err_msg=name)
        # n spans the null space of J^T: the same up to its sign.
        sign = float(np.sign(general.null[0] @ m.null))
        np.testing.assert_allclose(sign * general.null[0], m.null, rtol=0, atol=1e-14)
        np.testing.assert_allclose(m.J.T @ m.null, 0.0, rtol=0, atol=1e-12)
        # G = M^-1 J^T and A = J G, with A symmetric.
        np.testing.assert_allclose(m.M @ m.G, m.J.T, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(m.A, m.A.T)
