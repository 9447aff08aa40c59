"""``fit --model contact``: the MuJoCo vehicle's perturbed parameters recovered from a
contact-model log with ``mujoco.sysid``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from analytic.core.params import VehicleParams
from analytic.fit import RunData
from mecanum_mj.cli import main
from mecanum_mj.fit import read_vehicle, write_vehicle
from mecanum_mj.fit.contact import calibrate_contact
from mecanum_mj.model.params import ContactParams
from mecanum_mj.scenarios import mode_scenario
from mecanum_mj.sim.rollout import run_contact_batch

pytest.importorskip("absl", reason="mujoco.sysid needs the mujoco[sysid] extra")

# 2.5 N m per driven wheel is above what a wheel passes to the floor at friction 0.8
# (mu m g r / 4, about 1.7 N m): the wheels slip, so the logs see the friction.
TORQUE = 2.5
MODES = ("north", "rotate_ccw", "north_east")


def test_perturbed_mass_and_friction_recovered_within_two_percent() -> None:
    seed = VehicleParams()
    truth = seed.replace(m_b=1.1 * seed.m_b)
    contact = ContactParams.preset("fast", friction=0.8)
    scenarios = [mode_scenario(m, torque=TORQUE, duration=0.5) for m in MODES]
    results = run_contact_batch([(truth, contact, s) for s in scenarios])
    logs = []
    for s, r in zip(scenarios, results, strict=True):
        assert r.run is not None, r.error
        logs.append(RunData(name=s.name, t=r.run.t, tau=r.run.tau, q=r.run.q))
    found = calibrate_contact(logs, names=("m_b", "friction"), vehicle=seed,
                              contact=ContactParams.preset("fast"))
    values = {e.name: e.value for e in found.estimates}
    # The goal: within 2 % from a start 10 % and 25 % away.
    assert values["m_b"] == pytest.approx(truth.m_b, rel=0.02)
    assert values["friction"] == pytest.approx(0.8, rel=0.02)
    assert found.vehicle.m_b == values["m_b"]
    assert found.contact.flat()["friction"] == values["friction"]


def test_fit_model_contact_calibrates_a_run_folder(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    runs = tmp_path / "runs"
    assert main(["modes", "--contact-preset", "fast", "--mode", "north", "rotate_ccw",
                 "--torque", str(TORQUE), "--duration", "0.5", "--forms", "corrected",
                 "--out", str(runs)]) == 0
    seed = VehicleParams()
    start = write_vehicle(tmp_path / "start.toml", seed.replace(m_b=0.9 * seed.m_b))
    out = tmp_path / "fit"
    assert main(["fit", str(runs), "--model", "contact", "--params", "m_b", "--vehicle",
                 str(start), "--contact-preset", "fast", "--out", str(out),
                 "--no-progress"]) == 0
    assert "calibrated" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    # The logs are the contact model's own (seed vehicle, fast preset): from 10 % off, the
    # mass is found to the 2 % of the goal.
    assert summary["parameters"]["m_b"]["value"] == pytest.approx(seed.m_b, rel=0.02)
    assert read_vehicle(out / "vehicle.toml").m_b == summary["parameters"]["m_b"]["value"]
