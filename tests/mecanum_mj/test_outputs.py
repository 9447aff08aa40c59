"""A run's output folder: arrays that read back exactly, meshes in their frames."""

from __future__ import annotations

import numpy as np
import pytest
from contact_presets import FAST

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj import outputs, scenarios
from mecanum_mj.comparison import Comparison, compare
from mecanum_mj.sim.audit import SERIES_FIELDS


@pytest.fixture(scope="module")
def comparison() -> Comparison:
    contact = FAST.replace(roller_phase="random", seed=3)
    return compare(VehicleParams(n_rollers=10), contact,
                   scenarios.mode_scenario("east", torque=0.3, duration=0.5), budget=False)


def test_arrays_read_back_exactly(tmp_path, comparison):
    outputs.save_arrays(tmp_path / outputs.RUN_ARRAYS, comparison)
    tracks, rollers, params, contact, scenario = outputs.load_arrays(tmp_path)
    assert params == comparison.params and contact == comparison.contact
    assert scenario == comparison.scenario.metadata()
    assert list(tracks) == list(comparison.tracks)
    for name, tr in comparison.tracks.items():
        for field in ("t", "q", "qdot", "phi", "phidot", "tau", "pos", "quat"):
            a, b = getattr(tr, field), getattr(tracks[name], field)
            assert (a is None) == (b is None)
            if a is not None:
                np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(rollers, comparison.contact_run.roller_angle)


def test_unreadable_run_is_a_parameter_error(tmp_path):
    (tmp_path / outputs.RUN_ARRAYS).write_bytes(b"not a zip")
    with pytest.raises(ParameterError, match="run"):
        outputs.load_arrays(tmp_path)


def test_vehicle_meshes_have_every_roller_in_its_wheel_frame(comparison):
    p, c = comparison.params, comparison.contact
    meshes = outputs.vehicle_meshes(p, c)
    assert set(meshes) == {"chassis", *(f"wheel_{w}" for w in WHEEL_NAMES)}
    np.testing.assert_allclose(meshes["chassis"].extents, c.build.chassis_size, rtol=1e-12)
    for w in WHEEL_NAMES:
        wheel = meshes[f"wheel_{w}"]
        # Hub plus n rollers, each a closed part: n + 1 connected bodies.
        assert len(wheel.split(only_watertight=False)) == p.n_rollers + 1
        # The rollers' exact profile stays inside the wheel's radius r and touches it
        # (the mesh's chords sit at most a sagitta inside: 0.5 mm for these mesh sizes).
        radius = np.hypot(wheel.vertices[:, 1], wheel.vertices[:, 2]).max()
        assert p.r - 5e-4 < radius <= p.r + 1e-9


def test_summary_energy_books_close(comparison):
    energy = comparison.summary()["energy"]
    assert list(energy) == ["contact", "finite_rollers"]
    books = energy["contact"]
    assert {"motor_work_J", "kinetic_energy_change_J", "dissipated_J",
            "dissipated_fraction"} <= set(books)
    assert set(books["kinetic_energy_change_J"]) == {"chassis", "wheels", "rollers", "total"}
    lost = books["dissipated_J"]
    assert set(lost) >= {"contact_normal", "contact_tangential", "wheel_friction"}
    work = books["motor_work_J"]
    kinetic = books["kinetic_energy_change_J"]
    assert kinetic["total"] == pytest.approx(kinetic["chassis"] + kinetic["wheels"]
                                             + kinetic["rollers"], rel=1e-12)
    # the books close by construction with the residual, which itself is tiny
    assert work + books["passive_work_J"] == pytest.approx(
        kinetic["total"] + books["potential_energy_change_J"] + sum(lost.values())
        + books["residual_J"], rel=1e-12)
    assert abs(books["residual_J"]) < 1e-3 * work  # O(h); measured < 1e-5 over 2 s
    assert books["dissipated_fraction"] == pytest.approx(
        (sum(lost.values()) - lost["wheel_friction"]) / work, rel=1e-12)
    assert 0.0 < books["dissipated_fraction"] < 0.1


def test_mcap_energy_channel_is_plottable_and_cumulative(tmp_path, comparison):
    from mcap_signals import signal_rows

    outputs.write_outputs(comparison, tmp_path, log_rate=50.0, plots=False)
    rows = signal_rows(tmp_path / outputs.MCAP, outputs.ENERGY_TOPIC)
    assert len(rows) == 26  # 0.5 s at 50 Hz, both ends
    assert list(rows[0]) == [name for name, _ in SERIES_FIELDS]
    motor = np.array([r["motor_work"] for r in rows])
    lost = np.array([r["contact_normal"] + r["contact_tangential"] for r in rows])
    assert motor[0] == lost[0] == 0.0
    assert np.all(np.diff(motor) > 0)
    # Dissipation grows; the contact rows' work also holds the change of the elastic
    # energy the soft contacts store, which dips it briefly at hand-overs (measured at most
    # 0.023 J, 0.7 % of the motor work, in this run): monotone up to 1.5 % of the work.
    assert lost[-1] > 0.02 * motor[-1]
    assert np.all(np.maximum.accumulate(lost) - lost < 0.015 * motor[-1])
    final = comparison.contact_run.energy
    assert final is not None and motor[-1] == pytest.approx(final.motor_work, rel=1e-9)
