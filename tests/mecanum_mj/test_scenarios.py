"""The scenarios: Table 2 torques, the reconstructed tour, coasting and CSV profiles."""

from __future__ import annotations

import re

import numpy as np
import pytest
from contact_presets import FAST

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.modes import MODE_NAMES, get_mode
from analytic.reduced.integrate import simulate
from mecanum_mj import scenarios


def test_mode_scenario_is_the_table_pattern_times_the_torque():
    for name in MODE_NAMES:
        sc = scenarios.mode_scenario(name, torque=0.3, duration=1.5)
        np.testing.assert_array_equal(sc.torque(0.7), 0.3 * np.array(get_mode(name).signs))
        assert sc.duration == 1.5 and sc.mode is not None and sc.mode.name == name


def test_tour_legs_pauses_and_length():
    sc = scenarios.tour()
    assert sc.duration == pytest.approx(25.0)
    legs = scenarios.TOUR_LEGS
    for i, name in enumerate(legs):
        mid = i * scenarios.TOUR_LEG + 1.0
        expected = scenarios.TOUR_TORQUE * np.array(get_mode(name).signs, dtype=float)
        np.testing.assert_array_equal(sc.torque(mid), expected)
    for start, end in scenarios.tour_pauses():
        for t in np.linspace(start, end, 5):
            np.testing.assert_array_equal(sc.torque(t), np.zeros(4))
    assert len(set(legs)) == 10, "the tour runs every Table 2 mode once"


@pytest.mark.parametrize("form", ["lin_shih", "corrected"])
def test_tour_stops_in_every_pause_reduced(form):
    sc = scenarios.tour()
    params = sc.vehicle(VehicleParams())
    traj = simulate(params, form, sc.torque, t_end=sc.duration, dt=1e-3, squeeze=True)
    for _, end in scenarios.tour_pauses():
        k = round(end / 1e-3)
        # Stiction holds the vehicle exactly: the wheel speeds are zero, not small.
        np.testing.assert_array_equal(traj.phidot[k], np.zeros(4))


def test_coast_initial_state():
    sc = scenarios.coast(speed=1.0, spin=2.0, duration=3.0)
    np.testing.assert_array_equal(sc.qdot0, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(sc.torque(1.0), np.zeros(4))
    assert sc.friction == (0.0, 0.0, 0.0, 0.0)


def test_csv_round_trip(tmp_path):
    t = np.array([0.0, 0.5, 1.25, 2.0])
    tau = np.arange(16, dtype=float).reshape(4, 4) / 10 - 0.7
    path = tmp_path / "profile.csv"
    scenarios.write_torque_csv(path, t, tau)
    sc = scenarios.csv_scenario(path)
    np.testing.assert_array_equal(sc.torque.t, t)
    np.testing.assert_array_equal(sc.torque.tau, tau)
    assert sc.duration == 2.0 and sc.name == "profile"
    # Linear between samples: the midpoint of two samples is their mean.
    np.testing.assert_allclose(sc.torque(0.25), (tau[0] + tau[1]) / 2, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("t,tau1,tau2,tau3\n0,1,2,3\n", "tau4"),
        ("t,tau1,tau2,tau3,tau4\n0,1,2,3,nan\n", "tau4"),
        ("t,tau1,tau2,tau3,tau4\n0,1,2,3,4\n0,1,2,3,4\n", ":3 column 1 (t)"),
        ("t,tau1,tau2,tau3,tau4\n0,1,2,3,4\n1,1,x,3,4\n", ":3 column 3 (tau2)"),
        ("t,tau1,tau2,tau3,tau4\n0,1,2,3\n", ":2 column 5 (tau4)"),
        ("t,tau1,tau2,tau3,tau4\n", "no samples"),
        ("t,tau1,tau2,tau3,tau4\n0,1,2,3,4\n1,1,2,3,1e6\n", ":3 column 5 (tau4)"),
        ("", "empty"),
    ],
)
def test_malformed_csv_names_line_and_column(tmp_path, text, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ParameterError, match=re.escape(needle)):
        scenarios.csv_scenario(path)


def test_missing_csv(tmp_path):
    with pytest.raises(ParameterError, match="cannot be read"):
        scenarios.csv_scenario(tmp_path / "none.csv")


def test_named_scenarios_and_errors():
    names = scenarios.scenario_names()
    assert {"tour", "coast", "mode_north"} <= set(names)
    for name in names:
        scenario = scenarios.named(name)
        assert scenario.name == name and scenario.duration > 0
    with pytest.raises(ParameterError, match=r"scenario='nowhere'.*tour"):
        scenarios.named("nowhere")
    with pytest.raises(ParameterError, match="torque"):
        scenarios.mode_scenario("north", torque=-1.0)
    with pytest.raises(ParameterError, match="mode"):
        scenarios.mode_scenario("up")


def test_tour_stops_in_every_pause_contact_model():
    from mecanum_mj.sim import simulate_contact

    sc = scenarios.tour()
    params = sc.vehicle(VehicleParams())
    run = simulate_contact(params, FAST, sc.torque, sc.duration, record_dt=0.01)
    peak = float(np.max(np.hypot(run.qdot[:, 0], run.qdot[:, 1])))
    for _, end in scenarios.tour_pauses():
        k = round(end / 0.01) - 1
        # MuJoCo's friction loss is a soft constraint, so a held wheel creeps: measured
        # below 1 mm/s and 1.5 mrad/s at the pause ends, against a peak speed of 0.25 m/s.
        # 2% of the peak speed (5 mm/s) and 5 mrad/s mean "stopped" with room for that creep;
        # a vehicle still coasting from a leg would be at tens of percent.
        assert np.hypot(*run.qdot[k, :2]) < 0.02 * peak, end
        assert abs(run.qdot[k, 2]) < 5e-3, end
