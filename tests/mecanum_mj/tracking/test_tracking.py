"""Closed-loop tracking on the contact model and the reduced forms (mecanum_mj.tracking):
accuracy, saturation, determinism, the `track` command, track sweeps and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from mcap_signals import signal_rows

from analytic import ParameterError
from analytic.tracking.control import LoopSettings, SensorNoise, make_controller
from analytic.tracking.paths import CirclePath
from mecanum_mj.cli import main
from mecanum_mj.model.params import ContactParams
from mecanum_mj.sweep.config import config_from_dict
from mecanum_mj.sweep.run import run_sweep
from mecanum_mj.sweep.space import resolve_point
from mecanum_mj.tracking import (
    DEFAULT_PARAMS,
    PlantRun,
    TrackSpec,
    contact_for,
    make_plant,
    run_plant,
    run_tracking,
)

SHORT = 3.0
"""Length of the circle runs [s]: the ramp (1.5 s) and half a second of cruise."""


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def circle_runs() -> dict[str, PlantRun]:
    """Computed torque and feed-forward, both designed on corrected_rollers, on the contact
    model (reference preset) over the first 3 s of the circle."""
    out: dict[str, PlantRun] = {}
    for kind in ("computed_torque", "feedforward"):
        spec = TrackSpec(path="circle", controller=kind, plants=("contact",), t_end=SHORT)
        out[kind] = run_tracking(spec).runs["contact"]
    return out


def test_contact_model_tracks_the_circle(circle_runs) -> None:
    m = circle_runs["computed_torque"].metrics
    # Measured 0.47 mm RMS, 1.18 mm max, 0.045 deg RMS (reference preset). The loop
    # (omega = 10 rad/s) leaves about a_err / omega^2: the contact model's rolling resistance
    # (~0.1 m/s^2 unmodelled) is 1 mm; the bounds allow 2-3x that, and stay well inside the
    # issue's 5 mm RMS / 15 mm max goal for the tour.
    assert m.rms_position_error_m < 1.5e-3
    assert m.max_position_error_m < 3e-3
    assert m.rms_heading_error_rad < math.radians(0.2)
    assert not m.saturated and m.peak_torque_Nm <= 1.0


def test_finite_roller_plant_tracks_the_circle() -> None:
    spec = TrackSpec(path="circle", controller="computed_torque",
                     plants=("finite_rollers",), t_end=SHORT)
    m = run_tracking(spec).runs["finite_rollers"].metrics
    # Measured 0.18 mm RMS, 0.31 mm max, 0.008 deg RMS: the design (corrected_rollers) is
    # 1 to 2 % off the rigid model's dynamics, ~a_d / omega^2 x 2 % at omega = 10 rad/s of
    # about 0.2 mm; the bounds allow 2-3x that.
    assert m.rms_position_error_m < 0.5e-3
    assert m.max_position_error_m < 1e-3
    assert m.rms_heading_error_rad < math.radians(0.05)
    assert not m.saturated


def test_feedback_beats_feedforward_on_the_contact_model(circle_runs) -> None:
    ct = circle_runs["computed_torque"].metrics
    ff = circle_runs["feedforward"].metrics
    # Open loop the model error integrates twice: after 3 s the drift is measured at about
    # ten times the closed loop's RMS error; a factor 3 is the claim.
    assert ff.rms_position_error_m > 3 * ct.rms_position_error_m


def test_samples_are_one_control_period_apart(circle_runs) -> None:
    run = circle_runs["computed_torque"]
    period = LoopSettings().period
    n = round(SHORT / period)
    assert run.track.t.size == n + 1
    # The contact model's clock after k periods of 20 steps of 0.25 ms: exact to rounding.
    np.testing.assert_allclose(run.track.t, np.arange(n + 1) * period, atol=1e-12)
    assert run.log.t.size == n  # one controller sample per period, none skipped


def test_saturation_is_respected_on_the_contact_model() -> None:
    limit = 0.1
    spec = TrackSpec(path="circle", plants=("contact",), t_end=1.0,
                     loop=LoopSettings(torque_limit=limit))
    run = run_tracking(spec).runs["contact"]
    assert run.metrics.saturated and bool(np.any(run.log.saturated))
    # The held torque is the command scaled by limit / max|tau_i|: |tau| <= limit up to one
    # rounding of the scaling.
    assert np.max(np.abs(run.track.tau)) <= limit * (1 + 1e-12)
    assert run.metrics.peak_torque_Nm == pytest.approx(limit, rel=1e-12)


def test_noisy_runs_are_deterministic_with_their_seed() -> None:
    def run(seed: int) -> np.ndarray:
        loop = LoopSettings(noise=SensorNoise(position_std=1e-3, heading_std=1e-3, seed=seed))
        spec = TrackSpec(path="circle", plants=("contact", "lin_shih"), t_end=0.5, loop=loop)
        result = run_tracking(spec)
        return np.concatenate([r.track.q for r in result.runs.values()])

    first = run(7)
    np.testing.assert_array_equal(first, run(7))
    assert not np.array_equal(first, run(8))


@pytest.mark.parametrize("name", ["contact", "finite_rollers", "lin_shih"])
def test_every_plant_runs_the_one_loop(name: str) -> None:
    path = CirclePath(period=4.0)
    controller = make_controller("computed_torque", path, params=DEFAULT_PARAMS,
                                 design_form="corrected")
    contact = contact_for("fast", controller.loop)
    plant = make_plant(name, DEFAULT_PARAMS, contact=contact,
                       control_period=controller.loop.period)
    run = run_plant(controller, plant, t_end=0.25)
    track, log = run.track, run.log
    K = 50  # 0.25 s at 200 Hz
    assert track.name == name and track.t.size == K + 1
    # One sample per period; the plants' clocks sum steps (MuJoCo adds its timestep).
    np.testing.assert_allclose(track.t, np.arange(K + 1) * controller.loop.period, rtol=0,
                               atol=1e-12)
    # The track holds the torque the controller chose at each sample, the last repeated.
    np.testing.assert_array_equal(track.tau[:K], log.tau)
    np.testing.assert_array_equal(track.tau[K], track.tau[K - 1])
    # The controller measured the plant's state at each sample (no noise), and the track
    # is made of those samples (the contact plant's converted from the recorded MuJoCo
    # state the same way): equal in one process.
    np.testing.assert_array_equal(log.measured, np.column_stack([track.q, track.qdot])[:K])
    # Every plant starts on the path (at rest there) and follows it: measured 1.0 mm
    # (contact, fast preset), 0.15 mm (finite rollers), 0.05 mm (lin_shih) at most.
    np.testing.assert_array_equal(track.q[0], path.start)
    assert run.metrics.max_position_error_m < 2e-3


def test_contact_preset_timestep_divides_the_control_period() -> None:
    loop = LoopSettings()
    assert contact_for("reference", loop) == ContactParams.preset("reference")
    fast = contact_for("fast", loop)
    assert fast.solver.timestep == pytest.approx(0.005 / 3, rel=1e-12)
    assert loop.substeps(fast.solver.timestep) == 3


def test_track_command_end_to_end(capsys, tmp_path: Path) -> None:
    out = tmp_path / "run"
    code, text, _ = _run(capsys, "track", "circle", "--duration", "0.5", "--out", str(out),
                         "--plants", "contact", "lin_shih", "corrected_rollers")
    assert code == 0
    assert "contact" in text and "lin_shih" in text and "RMS pos mm" in text
    for name in ("run.mcap", "summary.json", "figure6.png", "figure7.png", "errors.png"):
        assert (out / name).is_file()
    summary = json.loads((out / "summary.json").read_text())
    keys = {"rms_position_error_m", "max_position_error_m", "rms_heading_error_rad",
            "max_heading_error_rad", "rms_torque_Nm", "peak_torque_Nm", "saturated"}
    assert set(summary["tracking"]) == {"contact", "lin_shih", "corrected_rollers"}
    for metrics in summary["tracking"].values():
        assert set(metrics) == keys
    with open(out / "run.mcap", "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic for c in summary.channels.values()}
        assert {"/reference", "/scene", "/contact/pose", "/lin_shih/pose"} <= topics
        poses = [PoseInFrame.FromString(m.data)
                 for _, _, m in reader.iter_messages(topics=["/reference"])]
        scenes = [SceneUpdate.FromString(m.data)
                  for _, _, m in reader.iter_messages(topics=["/scene"])]
    assert len(poses) == 51  # 0.5 s at the 100 Hz log rate, both ends
    desired = CirclePath().sample(0.5).q[0]
    last = poses[-1].pose
    assert last.position.x == pytest.approx(desired[0], abs=1e-12)
    assert 2 * math.atan2(last.orientation.z, last.orientation.w) == pytest.approx(desired[2])
    lines = [e for e in scenes[0].entities if e.id == "reference/path"]
    assert len(lines) == 1 and len(lines[0].lines[0].points) == 101  # every sample


def test_adaptive_estimates_are_logged(capsys, tmp_path: Path) -> None:
    out = tmp_path / "adaptive"
    code, _, _ = _run(capsys, "track", "circle", "--controller", "adaptive", "--duration",
                      "0.3", "--plants", "contact", "--out", str(out))
    assert code == 0
    errors = signal_rows(out / "run.mcap", "/errors")
    masses = [e["contact_estimate_mass"] for e in errors]
    truth = DEFAULT_PARAMS.m_b + 4 * DEFAULT_PARAMS.m_w
    # The estimate starts at the design's mass and moves little in 0.3 s (the adaptation
    # settles in about 2 s): within 20 % of it.
    assert masses[0] == pytest.approx(truth, rel=1e-9)
    assert all(abs(m - truth) < 0.2 * truth for m in masses)
    assert {"contact_track_dpos", "contact_estimate_friction"} <= set(errors[0])


def test_track_command_json_per_design_form(capsys) -> None:
    code, text, _ = _run(capsys, "track", "figure_eight", "--duration", "0.2", "--json",
                         "--plants", "corrected", "--design-form", "lin_shih", "corrected")
    assert code == 0
    records = json.loads(text)
    assert [r["design_form"] for r in records] == ["lin_shih", "corrected"]
    assert all(set(r["tracking"]) == {"corrected"} for r in records)


@pytest.mark.parametrize(("argv", "needle"), [
    (["nowhere"], "path='nowhere'"),
    (["circle", "--gain", "omega_position=-2"], "omega_position=-2.0"),
    (["circle", "--gain", "bogus=1"], "omega_position, zeta_position"),
    (["circle", "--control-rate", "8000"], "at most the physics rate of lin_shih"),
    (["circle", "--torque-limit", "0"], "--torque-limit"),
    (["circle", "--noise", "-1"], "position_std"),
    (["circle", "--plants", "lin_shih", "--video"], "--video"),
])
def test_track_bad_input_one_line_exit_2(capsys, argv: list[str], needle: str) -> None:
    code, _, err = _run(capsys, "track", *argv)
    assert code == 2
    assert needle in err and err.count("\n") == 1


def test_track_bad_csv_row_names_line_and_column(capsys, tmp_path: Path) -> None:
    csv = tmp_path / "p.csv"
    csv.write_text("t,x,y,theta\n0,0,0,0\n1,0.1,oops,0\n")
    code, _, err = _run(capsys, "track", str(csv), "--plants", "lin_shih")
    assert code == 2 and f"{csv}:3 column 3 (y)" in err and err.count("\n") == 1


def test_track_csv_path_runs(capsys, tmp_path: Path) -> None:
    csv = tmp_path / "line.csv"
    csv.write_text("t,x,y,theta\n0,0,0,0\n2,0.2,0,0\n")
    code, text, _ = _run(capsys, "track", str(csv), "--plants", "corrected_rollers", "--json")
    assert code == 0
    (record,) = json.loads(text)
    assert record["scenario"]["name"] == "line"
    # The design's own form as plant: only the 5 ms hold separates it from the path.
    assert record["tracking"]["corrected_rollers"]["max_position_error_m"] < 1e-4


def _track_sweep(grid: dict[str, object]) -> dict[str, object]:
    return {"sweep": {"name": "t", "forms": ["lin_shih"],
                      "metrics": ["*.rms_position_error_m", "*.saturated"]},
            "base": {"scenario": {"kind": "track", "path": "circle", "duration": 0.3}},
            "grid": grid}


def test_sweep_of_track_points(tmp_path: Path) -> None:
    config = config_from_dict(_track_sweep({
        "control": {"omega_position": [5.0, 20.0], "torque_limit": [0.05, 1.0]}}))
    result = run_sweep(config, tmp_path / "sweep", workers=1, progress=False)
    assert result.counts == {"ok": 4, "invalid": 0, "failed": 0}
    rows = (tmp_path / "sweep" / "results.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert {"contact.rms_position_error_m", "lin_shih.rms_position_error_m",
            "contact.saturated"} <= set(header)
    sat = header.index("contact.saturated")
    limit = header.index("control.torque_limit")
    for row in rows[1:]:
        cells = row.split(",")
        # 0.05 N m cannot hold the circle's ramp (0.3 N m peak): only it saturates.
        assert float(cells[sat]) == (1.0 if float(cells[limit]) == 0.05 else 0.0)


def test_sweep_track_keys_are_checked() -> None:
    spec = resolve_point({"scenario.kind": "track", "scenario.controller": "adaptive",
                          "control.sigma": 0.02, "control.position_std": 1e-3,
                          "control.seed": 4})
    assert isinstance(spec, TrackSpec) and spec.loop.noise.seed == 4
    with pytest.raises(ParameterError, match=r"control\.omega_position"):
        resolve_point({"scenario.kind": "track", "scenario.controller": "adaptive",
                       "control.omega_position": 3.0})
    with pytest.raises(ParameterError, match="only a 'track' scenario"):
        resolve_point({"scenario.kind": "mode", "control.omega_position": 3.0})
    with pytest.raises(ParameterError, match="omega_position"):
        config_from_dict(_track_sweep({"control": {"omega_position": [-1.0, 2.0]}}))
    with pytest.raises(ParameterError, match="path"):
        config_from_dict(_track_sweep({"scenario": {"path": ["circle", "nowhere"]}}))
