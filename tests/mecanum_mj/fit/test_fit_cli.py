"""``mecanum-mj fit`` end to end: bad input exits 2 with one line and leaves nothing; a
fit writes a vehicle file that the commands read back."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from analytic.core.params import VehicleParams
from analytic.fit import synthetic_runs
from mecanum_mj.cli import main
from mecanum_mj.fit import read_vehicle, write_vehicle
from mecanum_mj.fit.readers import CSV_COLUMNS
from mecanum_mj.sweep.config import load_config
from mecanum_mj.sweep.space import PointSetup, resolve_point


def _write_csv(path: Path, run: object) -> Path:
    data = np.column_stack([run.t, run.tau, run.q])  # type: ignore[attr-defined]
    np.savetxt(path, data, delimiter=",", header=",".join(CSV_COLUMNS), comments="")
    return path


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("logs")
    truth = VehicleParams().replace(m_b=10.0, I_b=2.2)
    runs = synthetic_runs(["north", "rotate_ccw", "east"], params=truth, form="corrected",
                          duration=0.4, rate=50.0, seed=5)
    return [_write_csv(folder / f"{r.name}.csv", r) for r in runs]


def _one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert len(err) == 1, err
    return err[0]


def test_fit_writes_a_vehicle_that_reads_back(logs: list[Path], tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fit"
    status = main(["fit", str(logs[0]), str(logs[1]), "--holdout", str(logs[2]), "--form",
                   "corrected", "--params", "m_b", "I_b", "--out", str(out),
                   "--no-progress", "--no-resample"])
    assert status == 0
    text = capsys.readouterr().out
    assert "held out east" in text
    assert {p.name for p in out.iterdir()} == {"vehicle.toml", "summary.json", "fit.png"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["holdout_errors"]["east"]["headline"] == summary["worst_holdout_headline"]
    assert summary["parameters"]["m_b"]["gauss_newton_95"] is not None
    assert {"numpy", "scipy"} <= set(summary["provenance"]["versions"])
    fitted = read_vehicle(out / "vehicle.toml")
    # 0.4 s logs with 1 mm noise: the mass to about 1 % (its GN interval is ~0.5 %).
    assert fitted.m_b == pytest.approx(10.0, rel=0.02)


def test_vehicle_file_round_trip(tmp_path: Path) -> None:
    params = VehicleParams(n_rollers=10, com_x=0.01, f=(0.1, 0.2, 0.3, 0.4),
                           roller_handedness=(-1, 1, 1, 1))
    # Floats are written with repr: the round trip is exact.
    assert read_vehicle(write_vehicle(tmp_path / "v.toml", params)) == params


def test_modes_takes_a_vehicle_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    quick = ["modes", "--reduced-only", "--mode", "north", "--duration", "0.1", "--forms",
             "corrected", "--json"]
    path = write_vehicle(tmp_path / "v.toml", VehicleParams(m_b=9.5))
    assert main([*quick, "--vehicle", str(path)]) == 0
    capsys.readouterr()
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nmass = 3\n")
    assert main([*quick, "--vehicle", str(bad)]) == 2
    assert "unknown field 'mass'" in _one_error_line(capsys)


@pytest.mark.parametrize("case", ["gap", "text", "unidentified", "short"])
def test_bad_input_exits_2_with_one_line_and_no_output(case: str, logs: list[Path],
                                                       tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str],
                                                       ) -> None:
    data = [str(logs[0])]
    params = ["m_b"]
    if case == "gap":
        lines = logs[0].read_text().splitlines()
        (tmp_path / "gap.csv").write_text("\n".join(lines[:5] + lines[9:]) + "\n")
        data, want = [str(tmp_path / "gap.csv")], "gap"
    elif case == "text":
        lines = logs[0].read_text().splitlines()
        lines[4] = lines[4].replace(lines[4].split(",")[5], "", 1)
        (tmp_path / "hole.csv").write_text("\n".join(lines) + "\n")
        data, want = [str(tmp_path / "hole.csv")], "not a number"
    elif case == "unidentified":
        params, want = ["m_b", "I_b"], "cannot all be identified"
    else:
        lines = logs[0].read_text().splitlines()[:7]
        (tmp_path / "short.csv").write_text("\n".join(lines) + "\n")
        data, want = [str(tmp_path / "short.csv")], "at least 10 samples"
    out = tmp_path / "out"
    status = main(["fit", *data, "--form", "corrected", "--params", *params, "--out", str(out),
                   "--no-progress", "--no-resample"])
    assert status == 2
    assert want in _one_error_line(capsys)
    assert not out.exists()


def test_design_writes_the_programme(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "design"
    assert main(["fit", "--design", "--params", "m_b", "I_b", "--design-duration", "1",
                 "--segments", "2", "--out", str(out)]) == 0
    design = json.loads((out / "design.json").read_text())
    # Two segments for two parameters: a rotation is needed for the yaw inertia.
    assert any("rotate" in s for s in design["design"]["segments"])
    assert main(["fit", "--out", str(tmp_path / "none")]) == 2
    assert "DATA" in _one_error_line(capsys)


def test_a_sweep_runs_the_vehicle_file_it_names(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    fitted = VehicleParams(m_b=9.5, I_b=2.2, com_x=0.01, f=(0.3,) * 4, n_rollers=10)
    (tmp_path / "vehicles").mkdir()
    write_vehicle(tmp_path / "vehicles" / "fitted.toml", fitted)
    sweep = tmp_path / "sweeps" / "s.toml"
    sweep.parent.mkdir()
    sweep.write_text('[sweep]\nvehicle = "../vehicles/fitted.toml"\n'
                     "[base]\nvehicle.I_b = 2.5\n"
                     "[grid]\nvehicle.m_roller = [0.01, 0.02]\n")
    monkeypatch.chdir(tmp_path / "vehicles")  # resolved against the sweep file, not here
    config = load_config(sweep)
    setups = [resolve_point(p.mapping) for p in config.points()]
    vehicles = [s.vehicle for s in setups if isinstance(s, PointSetup)]
    # Every point is the file's vehicle, exactly, but for what [base] and the axis set.
    assert vehicles == [fitted.replace(I_b=2.5, m_roller=m) for m in (0.01, 0.02)]
    before = config.source_hash
    write_vehicle(tmp_path / "vehicles" / "fitted.toml", fitted.replace(m_b=9.6))
    assert load_config(sweep).source_hash != before  # the file's values, not only its name
