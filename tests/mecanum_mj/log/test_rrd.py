"""The Rerun recording: reopened with Rerun's own reader, it holds the vehicle and ghost meshes,
every frame's transforms, the camera, and every plotted signal as a numeric scalar equal to
the run's, on a simulation-time timeline from 0."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
from run_tracks import PARAMS, circle, frame_meshes

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES
from mecanum_mj import cli
from mecanum_mj.log.channels import ERROR_FIELDS, STATE_FIELDS
from mecanum_mj.log.frames import FRAME_SUFFIXES
from mecanum_mj.log.rrd import (
    TIMELINE,
    FollowCamera,
    RrdRun,
    camera_path,
    error_path,
    frame_path,
    state_path,
    torque_path,
    write_rrd,
)
from mecanum_mj.log.run import log_grid
from mecanum_mj.records import Track, resample

try:  # the reader moved between the versions the rerun extra allows
    from rerun.chunk import RrdReader
except ImportError:
    from rerun.experimental import RrdReader  # type: ignore[no-redef]

RATE_HZ = 50.0
CAMERA = FollowCamera(offset=[0.0, -1.6, 1.1], orientation=[0.0, 0.0, 0.819, -0.574],
                      fovy=0.8)


@pytest.fixture(scope="module")
def tracks() -> list[Track]:
    return [circle("contact", three_d=True), circle("lin_shih", 1.02, 0.49),
            circle("corrected", 1.005)]


@pytest.fixture(scope="module")
def ramp(tracks: list[Track]) -> np.ndarray:
    return np.linspace(0.0, 1.0, tracks[0].t.size)


@pytest.fixture(scope="module")
def chunks(tmp_path_factory: pytest.TempPathFactory, tracks: list[Track],
           ramp: np.ndarray) -> dict[str, list[tuple[bool, pa.RecordBatch]]]:
    path = tmp_path_factory.mktemp("rrd") / "circle.rrd"
    write_rrd(path, [RrdRun("circle", tracks, PARAMS, meshes=frame_meshes(),
                            errors={"ramp": (ramp, "1")}, camera=CAMERA)], rate_hz=RATE_HZ)
    return _read(path)


def _read(path: Path) -> dict[str, list[tuple[bool, pa.RecordBatch]]]:
    """Entity path -> (static, record batch) of every chunk of the file's one recording."""
    reader = RrdReader(path)
    (recording,) = reader.recordings()
    assert recording.application_id == "mecanum-mj"
    out: dict[str, list[tuple[bool, pa.RecordBatch]]] = {}
    for chunk in reader.stream(store=recording):
        out.setdefault(chunk.entity_path, []).append((chunk.is_static,
                                                      chunk.to_record_batch()))
    return out


def _column(batches: list[tuple[bool, pa.RecordBatch]], name: str) -> tuple[list[Any], Any]:
    """The values of one component column over an entity's time-varying chunks, with its
    type, and the timeline's values [s]."""
    values: list[Any] = []
    times: list[float] = []
    kind = None
    for static, batch in batches:
        if static or name not in batch.schema.names:
            continue
        kind = batch.schema.field(name).type
        values += batch.column(name).to_pylist()
        times += [t.total_seconds() for t in batch.column(TIMELINE).to_pylist()]
    return values, (kind, np.asarray(times))


def _scalars(batches: list[tuple[bool, pa.RecordBatch]]) -> tuple[np.ndarray, np.ndarray]:
    values, (kind, times) = _column(batches, "Scalars:scalars")
    # Numeric: a list of float64 per row, one value each.
    assert pa.types.is_list(kind) and pa.types.is_float64(kind.value_type), kind
    assert all(len(v) == 1 for v in values)
    return np.array([v[0] for v in values]), times


def test_entity_paths_are_every_model_frame_signal_and_the_camera(
        chunks: dict[str, list[tuple[bool, pa.RecordBatch]]], tracks: list[Track]) -> None:
    models = [t.name for t in tracks]
    expected = {"/world", f"/{camera_path()}"}
    for m in models:
        expected |= {f"/{frame_path(m, key)}" for key in FRAME_SUFFIXES}
        expected |= {f"/{state_path(m, field)}" for field, _ in STATE_FIELDS}
    for m in models[1:]:
        expected |= {f"/{error_path(m, field)}" for field, _ in ERROR_FIELDS}
    expected |= {f"/{torque_path(w)}" for w in WHEEL_NAMES} | {f"/{error_path('ramp', '')}"}
    logged = {path for path in chunks if not path.startswith("/__")}  # less the properties
    assert logged == expected


def test_every_scalar_is_a_number_equal_to_the_run_on_time_from_zero(
        chunks: dict[str, list[tuple[bool, pa.RecordBatch]]], tracks: list[Track],
        ramp: np.ndarray) -> None:
    grid = log_grid(tracks, RATE_HZ)
    reference = resample(tracks[0], grid)
    for track in tracks:
        sampled = resample(track, grid)
        for path, expected in ((state_path(track.name, "x"), sampled.q[:, 0]),
                               (state_path(track.name, "thetadot"), sampled.qdot[:, 2]),
                               (state_path(track.name, "phi_rear_left"), sampled.phi[:, 2]),
                               (state_path(track.name, "tau_front_right"), sampled.tau[:, 0])):
            values, times = _scalars(chunks[f"/{path}"])
            # float64 stored as is: exactly the resampled run (one process).
            np.testing.assert_array_equal(values, expected, err_msg=path)
            # The timeline is a duration in ns: the grid to the nanosecond.
            np.testing.assert_allclose(times, grid, atol=1e-9)
            assert times[0] == 0.0
    for path in chunks:
        if path.startswith("/plots/"):
            values, _ = _scalars(chunks[path])
            assert values.size == grid.size and np.all(np.isfinite(values)), path
    dpos, _ = _scalars(chunks[f"/{error_path('corrected', 'dpos')}"])
    sampled = resample(tracks[2], grid)
    np.testing.assert_array_equal(dpos, np.hypot(*(sampled.q[:, :2] - reference.q[:, :2]).T))
    values, _ = _scalars(chunks[f"/{error_path('ramp', '')}"])
    # Linear interpolation of a linear ramp: exact to rounding of O(1) numbers.
    np.testing.assert_allclose(values, np.interp(grid, tracks[0].t, ramp), atol=1e-15)


def test_meshes_are_logged_once_for_every_model_solid_and_ghosts(
        chunks: dict[str, list[tuple[bool, pa.RecordBatch]]], tracks: list[Track]) -> None:
    meshes = frame_meshes()
    alphas = {}
    for track in tracks:
        for key, mesh in meshes.items():
            static = [b for s, b in chunks[f"/{frame_path(track.name, key)}"] if s]
            (batch,) = static
            vertices = batch.column("Mesh3D:vertex_positions").to_pylist()[0]
            faces = batch.column("Mesh3D:triangle_indices").to_pylist()[0]
            assert (len(vertices), len(faces)) == (len(mesh.vertices), len(mesh.faces))
            (rgba,) = batch.column("Mesh3D:albedo_factor").to_pylist()[0]
            alphas[track.name, key] = rgba & 0xFF  # packed 0xRRGGBBAA
    assert {alphas[tracks[0].name, key] for key in meshes} == {255}  # the reference solid
    assert all(alphas[t.name, key] < 255 for t in tracks[1:] for key in meshes)  # ghosts


def test_transforms_place_the_chassis_and_turn_the_wheels(
        chunks: dict[str, list[tuple[bool, pa.RecordBatch]]], tracks: list[Track]) -> None:
    grid = log_grid(tracks, RATE_HZ)
    for track in tracks:
        sampled = resample(track, grid)
        translation, (_, times) = _column(chunks[f"/{frame_path(track.name, 'chassis')}"],
                                          "Transform3D:translation")
        np.testing.assert_allclose(times, grid, atol=1e-9)
        # Rerun stores float32: positions of O(1) m to 1e-7 relative.
        np.testing.assert_allclose(np.array([v[0] for v in translation])[:, :2],
                                   sampled.q[:, :2], rtol=0, atol=1e-6)
        quaternion, _ = _column(chunks[f"/{frame_path(track.name, 'wheel_front_left')}"],
                                "Transform3D:quaternion")
        q = np.array([v[0] for v in quaternion])  # (x, y, z, w)
        # A left wheel: q_z(pi) q_x(phi) = (0, sin phi/2, cos phi/2, 0) in (x, y, z, w).
        half = 0.5 * sampled.phi[:, 1]
        np.testing.assert_allclose(q, np.column_stack([0 * half, np.sin(half), np.cos(half),
                                                       0 * half]), atol=1e-6)


def test_the_camera_follows_the_reference_with_a_pinhole(
        chunks: dict[str, list[tuple[bool, pa.RecordBatch]]], tracks: list[Track]) -> None:
    batches = chunks[f"/{camera_path()}"]
    static = [b for s, b in batches if s]
    assert any("Pinhole:image_from_camera" in b.schema.names for b in static)
    translation, _ = _column(batches, "Transform3D:translation")
    grid = log_grid(tracks, RATE_HZ)
    reference = resample(tracks[0], grid)
    assert reference.pos is not None
    # float32 again: 1e-6 m.
    np.testing.assert_allclose(np.array([v[0] for v in translation]),
                               reference.pos + np.asarray(CAMERA.offset), atol=1e-6)


def test_several_runs_are_scoped_by_name(tmp_path: Path, tracks: list[Track]) -> None:
    path = tmp_path / "two.rrd"
    write_rrd(path, [RrdRun("north", tracks[:2], PARAMS), RrdRun("east", tracks[:2], PARAMS)],
              rate_hz=RATE_HZ)
    logged = set(_read(path))
    for run in ("north", "east"):
        assert f"/{frame_path('contact', 'chassis', run)}" in logged
        assert f"/{state_path('lin_shih', 'x', run)}" in logged
    assert f"/{frame_path('contact', 'chassis')}" not in logged


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"path": "run.mcap"}, "path"),
    ({"runs": []}, "runs"),
])
def test_bad_arguments_name_the_parameter(tmp_path: Path, tracks: list[Track],
                                          kwargs: dict[str, Any], name: str) -> None:
    args: dict[str, Any] = {"path": tmp_path / "x.rrd",
                            "runs": [RrdRun("a", tracks, PARAMS)]} | kwargs
    with pytest.raises(ParameterError, match=name):
        write_rrd(args["path"], args["runs"], rate_hz=RATE_HZ)
    with pytest.raises(ParameterError, match="meshes"):
        RrdRun("a", tracks, PARAMS, meshes={"roof": frame_meshes()["chassis"]})
    assert list(tmp_path.iterdir()) == []


def test_an_interrupt_leaves_no_file(tmp_path: Path, tracks: list[Track],
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(rr.RecordingStream, "send_columns", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_rrd(tmp_path / "x.rrd", [RrdRun("a", tracks, PARAMS)], rate_hz=RATE_HZ)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--rrd", "{dir}/run.mcap"], "must end in '.rrd'"),
    (["--rrd", "{dir}/folder.rrd"], "not a folder"),
    (["--rrd", "/proc/mecanum-mj.rrd"], "cannot be written"),
])
def test_bad_rrd_paths_exit_2_with_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str],
                                            argv: list[str], fragment: str) -> None:
    (tmp_path / "folder.rrd").mkdir()
    monkeypatch.chdir(tmp_path)
    status = cli.main(["coast", "--duration", "0.1", "--forms", "corrected",
                       *[a.replace("{dir}", str(tmp_path)) for a in argv]])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and "--rrd" in err[0] and fragment in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.rrd"]


def test_a_command_writes_the_recording(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["coast", "--duration", "0.1", "--forms", "corrected", "--out", "out",
                     "--rrd", "new/folders/run.rrd"]) == 0  # missing folders are made
    capsys.readouterr()
    logged = _read(tmp_path / "new" / "folders" / "run.rrd")
    assert f"/{frame_path('contact', 'chassis')}" in logged
    assert f"/{frame_path('corrected', 'wheel_rear_right')}" in logged
    assert f"/{camera_path()}" in logged
    values, _ = _scalars(logged[f"/{error_path('corrected', 'dpos')}"])
    assert values[0] == 0.0 and np.all(values >= 0.0)  # both start at rest at the origin
