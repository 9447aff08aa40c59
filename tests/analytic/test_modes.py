"""Table 2: the sign patterns against Eq. (1) and the ten modes run for several forms."""

import json

import numpy as np
import pytest

from analytic import MODE_NAMES, MODES, VehicleParams
from analytic.finite_rollers import simulate_finite_rollers
from analytic.modes import run_finite_roller_modes, run_modes
from analytic.reduced.kinematics import body_jacobian

PARAMS = VehicleParams()


def test_table_has_ten_modes_and_only_rotations_swapped() -> None:
    assert len(MODE_NAMES) == 10 == len(set(MODE_NAMES))
    swapped = [m.name for m in MODES.values() if m.swapped]
    assert swapped == ["rotate_cw", "rotate_ccw"]
    cw, ccw = MODES["rotate_cw"], MODES["rotate_ccw"]
    assert cw.printed_signs == ccw.signs and ccw.printed_signs == cw.signs


@pytest.mark.parametrize("name", MODE_NAMES)
def test_corrected_signs_follow_eq1(name: str) -> None:
    mode = MODES[name]
    nu = np.array([*mode.direction, float(mode.yaw)])
    phidot = body_jacobian(PARAMS) @ nu
    # Wheels the motion does not turn are undriven (0) in the table.
    expected = np.where(np.abs(phidot) < 1e-9, 0, np.sign(phidot))
    np.testing.assert_array_equal(expected, mode.signs)


def test_all_modes_move_as_named_for_all_forms() -> None:
    records = run_modes(("lin_shih", "corrected", "corrected_rollers"), duration=1.0)
    assert len(records) == 30
    for rec in records:
        mode = MODES[rec.mode]
        if mode.yaw == 0:
            # 1 s of the mode's torque from rest: measured 1.66-2.40 m/s over the forms and
            # directions; 1 m/s is well clear of an undriven or cancelled mode (0)
            assert rec.speed > 1.0
            # Pure translation: the only departure from the named direction comes from the
            # roller spin inertia, which adds mass along X_R only (0.54 kg, 4.3 % of m11 with
            # all 12 rollers), tilting a diagonal by 45 deg - atan(m11 / (m11 + 0.54)) =
            # 1.2 deg; 1.5 deg leaves room for that and nothing more.
            assert rec.heading_error_deg is not None and rec.heading_error_deg < 1.5
            # No yaw beyond rounding (the torques' yaw moments cancel exactly).
            assert abs(rec.nu[2]) < 1e-9
        else:
            assert np.sign(rec.nu[2]) == mode.yaw and abs(rec.nu[2]) > 1.0
            assert np.hypot(rec.nu[0], rec.nu[1]) < 1e-9
    json.dumps([r.as_dict() for r in records])


def test_printed_rotation_rows_turn_the_wrong_way() -> None:
    rec = run_modes(("corrected",), modes=["rotate_cw"], duration=0.2)[0]
    assert rec.nu[2] < 0  # corrected CW pattern (+,+,+,+) turns clockwise
    printed = np.asarray(MODES["rotate_cw"].printed_signs, dtype=float)
    # Eq. 1: yaw rate from the printed CW pattern is counter-clockwise.
    w = np.linalg.pinv(body_jacobian(PARAMS))[2] @ printed
    assert w > 0


def test_finite_roller_modes_are_the_batched_rigid_run() -> None:
    """Each record is the last sample of one batch entry of simulate_finite_rollers (the
    same computation in one process: bit for bit), and moves as Table 2 says."""
    modes = ["north", "east", "rotate_ccw"]
    records = run_finite_roller_modes(torque=0.5, duration=0.4, modes=modes)
    run = simulate_finite_rollers(VehicleParams(),
                                  np.stack([MODES[m].torque(0.5) for m in modes]),
                                  t_end=0.4, decimation=100)
    assert [r.mode for r in records] == modes
    assert {r.form for r in records} == {"finite_rollers"}
    for b, rec in enumerate(records):
        assert rec.q == tuple(run.trajectory.q[b, -1])
        assert rec.qdot == tuple(run.trajectory.qdot[b, -1])
    north, east, ccw = records
    assert north.qdot[1] > 0 and east.qdot[0] > 0 and ccw.qdot[2] > 0
    # 1e-6 deg: the heading error of a pure translation is rounding of a velocity whose
    # cross component is zero by the vehicle's symmetry
    assert north.heading_error_deg == pytest.approx(0.0, abs=1e-6)
