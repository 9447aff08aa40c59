"""Roller layouts: Eq. (1) and the dynamics derived from Table 1, both named layouts, mixed
handedness and bad input."""

import dataclasses
import math

import numpy as np
import pytest

from analytic import (
    FORMS,
    MODE_NAMES,
    MODES,
    ParameterError,
    RollerLayout,
    TorqueProfile,
    VehicleParams,
    simulate,
)
from analytic.modes import mode_effect, mode_effects, run_modes
from analytic.reduced import energy_balance, forward_kinematics, jacobian, wheel_angles
from analytic.reduced.dynamics import body_model
from analytic.reduced.integrate import simulate_roller_memory
from analytic.reduced.kinematics import (
    WheelAngles,
    b_matrix,
    body_jacobian,
    internal_mode,
    jacobian_gram,
    jacobian_rank,
    lin_shih_rows,
)
from analytic.reduced.roller_terms import contact_constraint_rows, lateral_scale, sweep_average

DIAMOND = VehicleParams()
X = VehicleParams(roller_layout=RollerLayout.X)
ONE_SWAPPED = VehicleParams(roller_handedness=(-1, 1, 1, 1))
THETAS = np.random.default_rng(3).uniform(-10, 10, size=32)
# Entries of J are O(1/r) = O(15) and are a few products and sums: rounding is a few ulp
# of 15 (1 ulp ~ 1.8e-15), so 1e-13 absolute is rounding with margin.
ATOL = 1e-13
NO_SLIP_TOL = 8 * float(np.finfo(float).eps)
"""Rows of r J_R from first principles against the code's: rounding of O(1) entries."""


def test_eq1_from_table1_is_the_printed_eq1_exactly() -> None:
    p = DIAMOND
    a, b, r = p.a, p.b, p.r
    printed = np.array([[1.0, -1.0, -(a + b)], [1.0, 1.0, -(a + b)],
                        [-1.0, 1.0, -(a + b)], [-1.0, -1.0, -(a + b)]]) / r
    # Exact: the seed's layout must give today's numbers bit for bit.
    np.testing.assert_array_equal(body_jacobian(p), printed)
    np.testing.assert_array_equal(jacobian_gram(p),
                                  np.diag([4.0, 4.0, 4.0 * (a + b) ** 2]) / r**2)
    np.testing.assert_array_equal(internal_mode(p), [0.5, -0.5, 0.5, -0.5])


def test_table1_angles_are_the_seeds() -> None:
    ang = wheel_angles(DIAMOND)
    al = math.atan(DIAMOND.b / DIAMOND.a)
    # Table 1 as printed. atan(b / a) here and the code's atan2(b, a) may differ by an ulp
    # or two of alpha (the quotient's rounding, and libm's own on another machine: equal
    # here), and pi - alpha ... 2 pi - alpha round to the ulp of values up to 2 pi: two
    # ulp of 2 pi (1.8e-15) bound both.
    tol = 2 * float(np.spacing(2 * math.pi))
    np.testing.assert_allclose(ang.alpha, [al, math.pi - al, math.pi + al, 2 * math.pi - al],
                               rtol=0, atol=tol)
    np.testing.assert_allclose(ang.beta, [-al, al, -al, al], rtol=0,
                               atol=2 * float(np.spacing(al)))
    g = math.pi / 2 + math.pi / 4
    np.testing.assert_allclose(ang.gamma, [-g, g, -g, g], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(wheel_angles(X).gamma, -ang.gamma)


@pytest.mark.parametrize("params", [DIAMOND, X, ONE_SWAPPED], ids=["diamond", "x", "mixed"])
def test_lin_shih_angle_rows_equal_the_vector_rows(params: VehicleParams) -> None:
    # Lin & Shih's row (1a) from the printed angles against (1b) from the wheel vectors:
    # trigonometry of angles like 2 pi - alpha leaves a few ulp of O(1) entries.
    np.testing.assert_allclose(lin_shih_rows(wheel_angles(params)),
                               params.r * body_jacobian(params), rtol=0, atol=5e-15)


def _no_slip_rows(params: VehicleParams, handedness: np.ndarray) -> np.ndarray:
    """r J_R from first principles: the floor contact of each wheel may not slip along the
    floor roller's axis. The roller axis is (cos g, h sin g, 0) in the wheel frame
    (x outward axle, z up); the contact point's velocity is the hub's plus
    (phidot x_axle) x (-r z); solve d . v_contact = 0 for phidot, per unit of u, v, w."""
    z = np.array([0.0, 0.0, 1.0])
    g = params.gamma
    rows = np.zeros((4, 3))
    for i, (x, y) in enumerate(params.wheel_positions):
        axle = np.array([1.0 if x > 0 else -1.0, 0.0, 0.0])  # outward
        rolling = np.cross(z, axle)
        d = math.cos(g) * axle + handedness[i] * math.sin(g) * rolling
        spin_velocity = np.cross(axle, -params.r * z)  # contact velocity per unit phidot
        for k, nu in enumerate(np.eye(3)):
            hub = np.array([nu[0] - nu[2] * y, nu[1] + nu[2] * x, 0.0])
            rows[i, k] = -(d @ hub) / (d @ spin_velocity) * params.r
    return rows


def test_flipped_gamma_gives_lin_shih_original_form() -> None:
    # Lin & Shih's printed gamma signs are the seed's flipped: the x layout.
    flipped = VehicleParams(roller_handedness=tuple(-DIAMOND.handedness.astype(int)))
    assert flipped.layout is RollerLayout.X
    np.testing.assert_array_equal(body_jacobian(flipped), body_jacobian(X))
    rows = _no_slip_rows(X, -DIAMOND.handedness)
    # The first-principles rows are a few products of O(1) numbers with cos(pi/4) and
    # sin(pi/4), each within an ulp of sqrt2/2 depending on the libm, so their ratio is
    # within 2 ulp of 1 and each row entry within a few more (measured 1 ulp, 2.2e-16):
    # NO_SLIP_TOL = 8 eps bounds it on any machine.
    np.testing.assert_allclose(X.r * body_jacobian(X), rows, rtol=0, atol=NO_SLIP_TOL)
    # ... which is Lin & Shih's -(sqrt2/r) K' R(theta) with K' rows [s, s, k'], [s, -s, k'],
    # [-s, -s, k'], [-s, s, k'], k' = l sin(pi/4 - alpha) = (a - b)/sqrt2.
    s, kx = math.sqrt(2) / 2, X.l * math.sin(math.pi / 4 - X.alpha)
    K = np.array([[s, s, kx], [s, -s, kx], [-s, -s, kx], [-s, s, kx]])
    np.testing.assert_allclose(jacobian(X, THETAS), -(math.sqrt(2) / X.r) * K
                               @ np.stack([np.array([[math.cos(t), math.sin(t), 0],
                                                     [-math.sin(t), math.cos(t), 0],
                                                     [0, 0, 1]]) for t in THETAS]),
                               rtol=0, atol=ATOL)
    # The seed's own rows follow from the same first principles.
    np.testing.assert_allclose(DIAMOND.r * body_jacobian(DIAMOND),
                               _no_slip_rows(DIAMOND, DIAMOND.handedness), rtol=0,
                               atol=NO_SLIP_TOL)  # as above


@pytest.mark.parametrize("params", [DIAMOND, X, ONE_SWAPPED], ids=["diamond", "x", "mixed"])
def test_b_is_r_j(params: VehicleParams) -> None:
    # B from Table 1's angles (1a), r J from the wheel vectors (1b): rounding only.
    np.testing.assert_allclose(b_matrix(params, THETAS), params.r * jacobian(params, THETAS),
                               rtol=0, atol=1e-14)


def test_x_layout_gram_is_diagonal_with_the_short_lever() -> None:
    a, b, r = X.a, X.b, X.r
    np.testing.assert_allclose(jacobian_gram(X), np.diag([4, 4, 4 * (a - b) ** 2]) / r**2,
                               rtol=1e-15, atol=0)
    np.testing.assert_array_equal(internal_mode(X), [0.5, -0.5, 0.5, -0.5])


@pytest.mark.parametrize("params", [X, ONE_SWAPPED], ids=["x", "mixed"])
@pytest.mark.parametrize("form", list(FORMS))
def test_work_energy_balance_in_other_layouts(params: VehicleParams, form: str) -> None:
    def torque(t: float) -> np.ndarray:
        return np.array([0.5 * math.sin(2 * t), 0.4 * math.cos(3 * t) - 0.1, 0.3 + 0.2 * t,
                         -0.6 * math.sin(t + 1)])

    if FORMS[form].memory:
        # The roller store keeps its own books (reduced/test_roller_memory.py: RK4's
        # O(h^4) error, 1.6e-10 J at 0.5 ms on the seed's layout).
        e = simulate_roller_memory(params, form, torque, t_end=2.0, dt=5e-4,
                                   qdot0=[0.4, -0.3, 2.0], squeeze=True).energy
        scale = np.abs(e.work).max() + e.kinetic.max()
        assert np.abs(e.residual).max() < 1e-9 * scale
        assert min(e.reentry[-1], e.lever[-1]) > 0.0
        return
    tr = simulate(params, form, torque, t_end=2.0, qdot0=[0.4, -0.3, 2.0], squeeze=True)
    bal = energy_balance(tr)
    scale = np.abs(bal.work).max() + bal.kinetic.max()
    # As for the seed's layout (reduced/test_energy.py): RK4 at 1 ms and Simpson on 1 ms
    # samples leave ~1e-12 of the energies; 1e-9 is rounding with margin.
    assert np.abs(bal.residual).max() < 1e-9 * scale
    assert np.abs(bal.work).max() > 0.1 * scale


def test_internal_mode_of_a_mixed_layout_is_the_null_space() -> None:
    n = internal_mode(ONE_SWAPPED)
    # SVD null vector: unit to LAPACK's orthogonality, a small multiple of 4 eps for 4
    # wheels whichever LAPACK build (measured exactly 1 here); 16 eps bounds it. J^T n
    # vanishes to rounding of O(15) entries.
    assert np.linalg.norm(n) == pytest.approx(1.0, rel=16 * np.finfo(float).eps)
    np.testing.assert_allclose(body_jacobian(ONE_SWAPPED).T @ n, 0.0, atol=ATOL)


@pytest.mark.parametrize("params", [X, ONE_SWAPPED], ids=["x", "mixed"])
def test_roller_contact_rows_follow_the_handedness(params: VehicleParams) -> None:
    # At psi = 0 the exact contact is Eq. (1); the sweep average is the kappa-scaled J.
    # Quadrature and a 3x3 solve per node: rounding of O(15) entries.
    np.testing.assert_allclose(contact_constraint_rows(params, 0.0), body_jacobian(params),
                               rtol=0, atol=ATOL)
    np.testing.assert_allclose(sweep_average(params, contact_constraint_rows),
                               body_jacobian(params, lateral_scale=lateral_scale(params)),
                               rtol=0, atol=ATOL)


def test_table2_on_the_diamond_is_as_labelled() -> None:
    for e in mode_effects(DIAMOND):
        assert e.as_labelled, e


def test_table2_on_the_x_layout() -> None:
    # The seed's observation: east/west reverse along X_I, north/south unchanged.
    mirrored = {"north": "N", "south": "S", "east": "W", "west": "E", "north_east": "NW",
                "north_west": "NE", "south_west": "SE", "south_east": "SW"}
    for name, compass in mirrored.items():
        e = mode_effect(X, name)
        assert e.compass == compass and e.yaw == 0
    # Rotations turn the other way (lever a - b < 0 since b > a) and far more weakly.
    ccw_d, ccw_x = mode_effect(DIAMOND, "rotate_ccw"), mode_effect(X, "rotate_ccw")
    assert ccw_d.yaw == 1 and ccw_x.yaw == -1 and ccw_x.compass == ""
    ratio = ccw_x.acceleration[2] / ccw_d.acceleration[2]
    a, b = X.a, X.b
    m33_d, m33_x = body_model(DIAMOND).M[2, 2], body_model(X).M[2, 2]
    # Yaw acceleration F_w / m33: the lever ratio times the m33 ratio, whose wheel-spin
    # term 4 I_w k^2 / r^2 falls from 0.28 to 2e-4 kg m^2 (products of exact entries).
    assert ratio == pytest.approx((a - b) / (a + b) * m33_d / m33_x, rel=1e-12)
    spin_d = 4 * DIAMOND.I_w * (a + b) ** 2 / DIAMOND.r ** 2
    spin_x = 4 * X.I_w * (a - b) ** 2 / X.r ** 2
    assert m33_d - m33_x == pytest.approx(spin_d - spin_x, rel=1e-12)
    assert jacobian_rank(X).singular_values[-1] == pytest.approx(2 * abs(a - b), rel=1e-12)


@pytest.mark.parametrize("params", [DIAMOND, X], ids=["diamond", "x"])
def test_reduced_model_moves_as_eq1_predicts(params: VehicleParams) -> None:
    records = run_modes(("lin_shih", "corrected", "corrected_rollers"), params=params,
                        duration=0.5)
    for r in records:
        e = mode_effect(params, r.mode)
        if e.yaw == 0:
            # Translations from rest stay on their line: with m11 = m22 Eq. (2R) has no
            # force across it, so only rounding (1 - cos 1e-4 deg is far above it). The
            # roller spin mass adds more to m11 than to m22 and leans the diagonals by
            # 1.2 degrees; 2 degrees is that with margin, and far below the 45 between
            # Table 2's directions.
            d = np.asarray(r.nu[:2]) / math.hypot(*r.nu[:2])
            lean = 2.0 if r.form == "corrected_rollers" else 1e-4
            assert float(np.dot(d, e.direction)) > math.cos(math.radians(lean)), r
            assert abs(r.qdot[2]) < 1e-12
        else:
            assert math.copysign(1, r.qdot[2]) == e.yaw and math.hypot(*r.nu[:2]) < 1e-12


def test_layout_enum_and_names() -> None:
    # The CLI and sweeps give the layout by name; it is stored as the enum.
    by_name = VehicleParams(roller_layout="x")  # type: ignore[arg-type]
    assert by_name == X and by_name.roller_layout is RollerLayout.X
    assert X.layout_name == "x" and DIAMOND.layout_name == "diamond"
    assert ONE_SWAPPED.layout is None and ONE_SWAPPED.layout_name == "(-1,1,1,1)"
    h = X.handedness
    assert h.shape == (4,) and h.dtype == float
    np.testing.assert_array_equal(h, [1, -1, 1, -1])
    # A handedness override wins over the named layout.
    np.testing.assert_array_equal(X.replace(roller_handedness=[-1, 1, -1, 1]).handedness,
                                  DIAMOND.handedness)
    assert MODE_NAMES == tuple(MODES)


@pytest.mark.parametrize(("changes", "name", "text"), [
    ({"roller_layout": "y"}, "roller_layout", "diamond, x"),
    ({"roller_layout": 3}, "roller_layout", "diamond, x"),
    ({"roller_handedness": (1, -1, 1)}, "roller_handedness", "needs 4 signs"),
    ({"roller_handedness": (1, -1, 1, 0)}, "roller_handedness", "+1 or -1"),
    ({"roller_handedness": (1, -1, 1, True)}, "roller_handedness", "+1 or -1"),
    ({"roller_handedness": "1111"}, "roller_handedness", "sequence"),
    ({"gamma": 0.0}, "gamma", "rollers lie along the axle"),
    ({"gamma": -0.1}, "gamma", "(0, 1.5708]"),
])
def test_bad_layout_input(changes: dict, name: str, text: str) -> None:
    with pytest.raises(ParameterError) as info:
        VehicleParams(**changes)
    assert info.value.name == name and text in str(info.value)


@pytest.mark.parametrize(("params", "lost"), [
    (VehicleParams(gamma=math.pi / 2), [1.0, 0.0, 0.0]),  # omni wheel: Table 1 gamma_i = pi
    (VehicleParams(roller_layout=RollerLayout.X, a=0.25, b=0.25), [0.0, 0.0, 1.0]),  # a = b
])
def test_rank_loss_is_reported_not_nan(params: VehicleParams, lost: list) -> None:
    report = jacobian_rank(params)
    assert report.rank == 2 and not report.full
    np.testing.assert_allclose(np.abs(report.lost[0]), lost, atol=1e-15)
    assert "rank 2" in report.describe()
    with pytest.raises(ParameterError, match="rank 2"):
        body_model(params)
    with pytest.raises(ParameterError, match="rank 2"):
        forward_kinematics(params, 0.0, np.ones(4))


def test_roller_angle_of_ninety_degrees_has_no_eq1_row() -> None:
    ang = wheel_angles(DIAMOND)
    bad = dataclasses.replace(ang, gamma=np.full(4, math.pi / 2))
    assert isinstance(bad, WheelAngles)
    with pytest.raises(ParameterError, match="cos\\(gamma_i\\) = 0"):
        lin_shih_rows(bad)


@pytest.mark.parametrize("handedness", [(-1, 1, 1, 1)])
def test_friction_with_mixed_handedness_stops_the_vehicle(handedness: tuple) -> None:
    # Three wheels of a mixed layout can have dependent rows of J (a singular stuck-set
    # block of the friction update). Every Table 2 pattern for 0.5 s, then 1.5 s of coasting
    # against 2.6 N of axle friction per wheel (which stops every one within 1 s): it must
    # come to rest exactly, having dissipated what the torques put in, to the first-order
    # splitting error (under 2e-3 of the dissipation at 1 ms, reduced/test_energy.py).
    p = VehicleParams(roller_handedness=handedness, f=(2.6,) * 4)
    t = np.array([0.0, 0.45, 0.5])
    taus = np.stack([np.stack([0.3 * np.asarray(MODES[m].signs, float)] * 2 + [np.zeros(4)])
                     for m in MODE_NAMES])
    tr = simulate(p, "corrected", TorqueProfile(t, taus), t_end=2.0)
    assert np.all(tr.nu[:, -1] == 0.0)
    bal = energy_balance(tr)
    np.testing.assert_allclose(bal.dissipated[:, -1], bal.work[:, -1], rtol=2e-3)
