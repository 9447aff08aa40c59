"""The comparison's metrics: exact on constructed tracks, and the contact model against the
reduced model on real runs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from contact_presets import FAST

from analytic.core.params import VehicleParams
from analytic.modes import MODE_NAMES
from mecanum_mj import scenarios
from mecanum_mj.comparison import (
    BUDGET_STEPS,
    Comparison,
    compare,
    direction_check,
    form_metrics,
    motions,
    reduced_tracks,
)
from mecanum_mj.comparison.metrics import velocity_turn_deg
from mecanum_mj.records import Track
from mecanum_mj.sim import CONTACT


def _line_track(name: str, speed: float, yaw_rate: float = 0.0, t_end: float = 2.0) -> Track:
    """Uniform straight motion along +x at ``speed`` [m/s], turning at ``yaw_rate``."""
    t = np.linspace(0.0, t_end, 201)
    q = np.column_stack([speed * t, np.zeros_like(t), yaw_rate * t])
    qdot = np.column_stack([np.full_like(t, speed), np.zeros_like(t), np.full_like(t, yaw_rate)])
    zeros = np.zeros((t.size, 4))
    return Track(name=name, t=t, q=q, qdot=qdot, phi=zeros, phidot=zeros, tau=zeros)


def test_metrics_of_a_track_against_itself_are_zero():
    ref = _line_track("contact", 0.5, 0.3)
    m = form_metrics("same", ref, ref)
    for field in dataclasses.fields(m):
        if field.name != "form":
            assert getattr(m, field.name) == 0.0, field.name


def test_metrics_closed_form_for_a_faster_track():
    # A track 2% faster along the same line: after 2 s at 0.5 m/s the gap is 0.02 m, which
    # is 2% of the 1 m path, and the velocity gap 0.01 m/s is 2% of the peak speed.
    ref = _line_track("contact", 0.5)
    fast = _line_track("fast", 0.51)
    m = form_metrics("fast", ref, fast, planar=True, yaw=False)
    # Linear motion sampled exactly: only rounding separates these from the closed form.
    assert m.final_position_error == pytest.approx(0.02, rel=1e-12)
    assert m.final_position_error_rel == pytest.approx(0.02, rel=1e-12)
    assert m.final_velocity_error_rel == pytest.approx(0.02, rel=1e-12)
    assert m.distance_ratio == pytest.approx(0.02, rel=1e-9)
    assert m.max_position_error == pytest.approx(0.02, rel=1e-12)
    # RMS of a linearly growing gap over uniform samples from 0: sqrt of the mean of k^2.
    k = np.arange(201) / 200
    assert m.rms_position_error == pytest.approx(0.02 * math.sqrt(np.mean(k**2)), rel=1e-12)
    assert m.headline == pytest.approx(0.02, rel=1e-12)


def test_heading_metrics_closed_form():
    ref = _line_track("contact", 0.0, 1.0)
    slow = _line_track("slow", 0.0, 0.95)
    m = form_metrics("slow", ref, slow, planar=False, yaw=True)
    # 5% less yaw rate: 0.1 rad short after 2 s of 1 rad/s, i.e. 5% of the turned angle.
    assert m.final_heading_error == pytest.approx(-0.1, rel=1e-12)
    assert m.final_heading_error_rel == pytest.approx(0.05, rel=1e-12)
    assert m.final_yaw_rate_error_rel == pytest.approx(0.05, rel=1e-12)
    assert m.headline == pytest.approx(0.05, rel=1e-12)
    both = form_metrics("slow", ref, slow, planar=True, yaw=True)
    assert both.headline == pytest.approx(0.05, rel=1e-12)


@pytest.mark.parametrize("mode", MODE_NAMES)
def test_direction_check_on_the_reduced_model(mode):
    sc = scenarios.mode_scenario(mode, torque=0.5, duration=1.0)
    grid = np.linspace(0.0, 1.0, 101)
    tracks = reduced_tracks(VehicleParams(), sc, ["lin_shih", "corrected"], grid)
    assert set(tracks) == {"lin_shih", "corrected"}
    for tr in tracks.values():
        check = direction_check(tr, sc)
        assert check is not None and check.passed, (mode, tr.name, check)
        if check.angle_error_deg is not None:
            # Ideal kinematics, no CoM offset: the reduced model moves exactly along the
            # table's direction, to rounding.
            assert check.angle_error_deg < 1e-6


def test_direction_check_rejects_the_printed_rotation_rows():
    # Driving the printed "CW rotation" signs (-,-,-,-) turns counter-clockwise (erratum 6).
    from analytic.core.profiles import TorqueProfile
    from analytic.modes import get_mode

    cw = get_mode("rotate_cw")
    printed = scenarios.Scenario(name="printed_cw", kind="mode", mode=cw, duration=1.0,
                                 torque=TorqueProfile.constant(0.5 * np.array(cw.printed_signs)))
    tr = reduced_tracks(VehicleParams(), printed, ["corrected"], np.linspace(0, 1, 11))
    check = direction_check(tr["corrected"], printed)
    assert check is not None and not check.passed and check.yaw_sign == 1


@pytest.fixture(scope="module")
def north() -> Comparison:
    north = scenarios.mode_scenario("north", torque=0.5, duration=1.0)
    return compare(VehicleParams(), FAST, north)


def test_comparison_on_one_grid_and_budget_passes_through_the_presets(north):
    t = north.tracks[CONTACT].t
    for tr in north.tracks.values():
        np.testing.assert_array_equal(tr.t, t)
    assert next(iter(north.tracks)) == CONTACT
    labels = [label for label, _ in north.budget]
    assert labels == [label for label, _ in BUDGET_STEPS]
    # The budget's forms are built by switches from lin_shih; its steps 0, 3 and 4 must be
    # the presets themselves, run in the same batch, so their errors agree exactly.
    for step, preset in ((0, "lin_shih"), (3, "corrected"), (4, "corrected_rollers")):
        assert north.budget[step][1].final_position_error == \
            north.metrics[preset].final_position_error
    assert set(north.directions) == set(north.tracks)  # a mode run checks every model
    assert all(d.passed for d in north.directions.values())


def test_summary_is_json_ready(north):
    import json

    summary = north.summary()
    text = json.dumps(summary)
    back = json.loads(text)
    assert set(back["models"]) == set(north.tracks)
    assert back["scenario"]["name"] == "mode_north"
    assert len(back["budget"]) == len(BUDGET_STEPS)
    flat = north.metrics_dict()
    assert flat
    assert all(isinstance(v, float) and math.isfinite(v) for v in flat.values())


def test_the_same_comparison_twice_is_bit_identical(north):
    import json

    again = compare(VehicleParams(), FAST, scenarios.mode_scenario("north", torque=0.5,
                                                                   duration=1.0))
    # One process, the same inputs, the same code: every float of every model, metric,
    # budget step and energy book is the same bit for bit (repr round-trips a float64
    # exactly, and NaN prints as NaN on both sides).
    assert json.dumps(again.summary()) == json.dumps(north.summary())
    for name, track in north.tracks.items():
        np.testing.assert_array_equal(again.tracks[name].q, track.q)
        np.testing.assert_array_equal(again.tracks[name].qdot, track.qdot)


def test_forward_mode_contact_close_to_reduced(north):
    # Straight-ahead driving needs no roller spin, so the reduced model differs from the
    # contact model only by the contact's own losses (rolling resistance from contact
    # damping, integration error of the roller handover): measured about 1.5-2% at 0.5 N m
    # (models/README.md). 4% flags a regression in the contact model without claiming more
    # than it delivers.
    m = north.metrics["corrected"]
    assert m.final_velocity_error_rel < 0.04
    assert m.final_position_error_rel < 0.04
    # And the contact model is slower, not faster: it only loses energy.
    assert m.distance_ratio > 0
    # Both vehicles drive straight along y from the origin (the contact model by symmetry,
    # to 1e-15 m sideways), so each path length is the final distance, and the path-length
    # ratio minus 1 is the final position error over the contact path: (L_r - L_c) / L_c.
    # rel 1e-6 of the 0.4 % error (5 nm of 1.2 m) allows about 0.1 mm of sideways wobble,
    # which lengthens a path by about wobble^2 / (2 L).
    assert math.isclose(m.distance_ratio, m.final_position_error_rel, rel_tol=1e-6)


def test_coasting_contact_model_turns_its_velocity_like_the_gyroscopic_term():
    # Erratum 3 of docs/errata.md: coasting from 1 m/s forward at 2 rad/s for 3 s, the velocity
    # turns by about 32 degrees with the gyroscopic term and not at all without it. The
    # contact model, which knows nothing of either form, is the judge.
    c = compare(VehicleParams(), FAST, scenarios.coast(), budget=False)
    turn = {name: velocity_turn_deg(tr) for name, tr in c.tracks.items()}
    assert all(v is not None for v in turn.values())
    assert abs(turn["lin_shih"] or 0.0) < 1e-9  # straight line: rounding only
    # The closed form of the reduced model: Omega = w (4 I_w / r^2) / m11' over 3 s.
    p = VehicleParams()
    m_acc = p.m_b + 4 * p.m_w + 4 * p.I_w / p.r**2
    expected = math.degrees(2.0 * 3.0 * (4 * p.I_w / p.r**2) / m_acc)
    assert turn["corrected"] == pytest.approx(expected, rel=1e-6)  # RK4 at 1 ms: ~1e-9
    # The contact model loses 17% of its speed and 12% of its yaw rate to contact damping
    # over the 3 s, which changes the turn by far less: measured 32.14 against 32.17 deg.
    # 2 degrees separates "has the gyroscopic effect" (32) from "has not" (0) with margin
    # for the dissipation, without claiming more agreement than that.
    assert turn["contact"] == pytest.approx(turn["corrected"], abs=2.0)


def test_motions_of_runs_outside_the_table():
    from analytic.core.profiles import TorqueProfile

    profile = TorqueProfile.constant(np.zeros(4))
    csv_like = scenarios.Scenario(name="user", kind="csv", torque=profile, duration=2.0)
    # A spin in place is about yaw, a straight run about the plane, a turning drive both:
    # each against MOTION_THRESHOLDS (1 cm of path, 0.1 rad of turning).
    spin = _line_track("contact", 0.0, 1.0)
    assert motions(csv_like, spin) == (False, True)
    assert motions(csv_like, _line_track("contact", 0.5, 0.0)) == (True, False)
    assert motions(csv_like, _line_track("contact", 0.5, 1.0)) == (True, True)
    # A vehicle that barely moves is judged on the plane.
    assert motions(csv_like, _line_track("contact", 1e-4, 1e-3)) == (True, False)
    # Table 2 modes go by the mode, not by the track.
    assert motions(scenarios.mode_scenario("rotate_cw"), spin) == (False, True)
    assert motions(scenarios.mode_scenario("east"), spin) == (True, False)
