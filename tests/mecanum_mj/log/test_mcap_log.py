"""The MCAP log: readable with CRCs checked, complete summary and index, accepted by
``pymcap-cli doctor``, and its frames, meshes and signals consistent with the tracks."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from typing import Any

import jsonschema
import numpy as np
import pytest
import trimesh
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from run_tracks import circle
from run_tracks import frame_meshes as meshes

from analytic.core.errors import ParameterError, SimulationError
from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.log import (
    PHASE_TOPIC,
    CameraView,
    McapRunWriter,
    ModelState,
    wire,
    write_run,
)
from mecanum_mj.records import Track

PARAMS = VehicleParams()
RATE_HZ = 50.0


@pytest.fixture(scope="module")
def tracks() -> list[Track]:
    return [circle("contact", three_d=True), circle("lin_shih", 1.02, 0.49),
            circle("corrected", 1.005)]


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory, tracks: list[Track]) -> str:
    path = str(tmp_path_factory.mktemp("mcap") / "run.mcap")
    extra = np.linspace(0.0, 1.0, tracks[0].t.size)
    write_run(path, tracks, params=PARAMS, meshes=meshes(), rate_hz=RATE_HZ,
              metadata={"scenario": "circle", "duration": "2"},
              errors={"ramp": (extra, "1")}, phases=[(0.0, "out"), (1.0, "back")])
    return path


def read_all(path: str) -> tuple[Any, list[tuple[Any, Any, Any]], dict]:
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        messages = list(reader.iter_messages())
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return summary, messages, metadata


def by_topic(messages: list, topic: str) -> list:
    return [(ch, msg) for _, ch, msg in messages if ch.topic == topic]


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return R @ v


def test_reads_back_with_crcs_complete_summary_and_index(run_file: str) -> None:
    summary, messages, _ = read_all(run_file)
    assert summary is not None and summary.statistics is not None
    stats = summary.statistics
    assert stats.message_count == len(messages)
    assert stats.chunk_count == len(summary.chunk_indexes) >= 1
    counts: dict[int, int] = {}
    for _, channel, _ in messages:
        counts[channel.id] = counts.get(channel.id, 0) + 1
    assert dict(stats.channel_message_counts) == counts
    for index in summary.chunk_indexes:  # every chunk indexes every channel it holds
        assert index.message_index_offsets and index.compression == "zstd"
    steps = math.floor(2.0 * RATE_HZ + 1e-9) + 1
    assert len(by_topic(messages, "/tf")) == steps
    times = [m.log_time for _, m in by_topic(messages, "/tf")]
    # log times are rounded to whole nanoseconds: allow 1 ns either way
    assert np.all(np.abs(np.diff(times) - 1e9 / RATE_HZ) <= 1)
    with open(run_file, "rb") as f:  # the chunk index points at a chunk record
        f.seek(summary.chunk_indexes[0].chunk_start_offset)
        assert f.read(1) == b"\x06"  # the MCAP chunk opcode


def test_pymcap_cli_doctor_accepts_the_file(run_file: str) -> None:
    exe = os.path.join(os.path.dirname(sys.executable), "pymcap-cli")
    done = subprocess.run([exe, "doctor", "--format", "jsonl", run_file],
                          capture_output=True, text=True, timeout=60)
    records = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    bad = [r for r in records if r.get("severity") in ("error", "warning")]
    (report,) = [r for r in records if r.get("type") == "summary"]
    assert done.returncode == 0 and not bad, done.stdout + done.stderr
    assert report["errors"] == report["warnings"] == 0 and report["complete"]


def test_checks_catch_a_damaged_copy(run_file: str, tmp_path: os.PathLike) -> None:
    """The two checks above can fail: doctor rejects a truncated copy, and the CRC-checked
    reader rejects a copy with one byte of a chunk flipped."""
    data = open(run_file, "rb").read()
    cut = os.path.join(tmp_path, "cut.mcap")
    with open(cut, "wb") as f:
        f.write(data[: len(data) // 2])
    exe = os.path.join(os.path.dirname(sys.executable), "pymcap-cli")
    done = subprocess.run([exe, "doctor", "--format", "jsonl", cut], capture_output=True,
                          text=True, timeout=60)
    assert '"severity":"error"' in done.stdout
    chunk = read_all(run_file)[0].chunk_indexes[0]
    flipped = bytearray(data)
    flipped[chunk.chunk_start_offset + chunk.chunk_length - 10] ^= 0xFF
    bad = os.path.join(tmp_path, "flip.mcap")
    with open(bad, "wb") as f:
        f.write(bytes(flipped))
    with open(bad, "rb") as f, pytest.raises(Exception):  # noqa: B017 - a CRC or zstd error
        list(make_reader(f, validate_crcs=True).iter_messages())


def test_metadata_holds_params_scenario_versions_and_status(run_file: str) -> None:
    _, _, metadata = read_all(run_file)
    assert metadata["params"]["r"] == repr(PARAMS.r)
    assert metadata["scenario"] == {"scenario": "circle", "duration": "2"}
    for package in ("mecanum-mj", "mujoco", "numpy", "mcap", "foxglove-schemas-protobuf"):
        assert metadata["versions"][package] not in ("", "not installed")
    assert {"git_commit", "python", "platform", "scipy"} <= set(metadata["versions"])
    assert metadata["run"]["status"] == "complete"
    for record in metadata.values():
        assert all(isinstance(k, str) and isinstance(v, str) for k, v in record.items())


def test_frames_place_chassis_and_wheels(run_file: str, tracks: list[Track]) -> None:
    _, messages, _ = read_all(run_file)
    contact, planar = tracks[0], tracks[2]
    for _, msg in by_topic(messages, "/tf")[::20]:
        tf = FrameTransforms.FromString(msg.data)
        t = msg.log_time * 1e-9
        frames = {x.child_frame_id: x for x in tf.transforms}
        assert len(frames) == 3 * 5
        k = round(t / (contact.t[1] - contact.t[0]))
        # contact model: the full 3-D pose of the track, exactly
        c = frames["contact/chassis"]
        assert c.parent_frame_id == "world"
        np.testing.assert_allclose([c.translation.x, c.translation.y, c.translation.z],
                                   np.asarray(contact.pos)[k], atol=1e-12)  # float64 copies
        # planar model: at height r, yaw theta; the wheel centres land at G + R (+-a, +-b)
        g = frames["corrected/chassis"]
        qg = np.array([g.rotation.w, g.rotation.x, g.rotation.y, g.rotation.z])
        np.testing.assert_allclose([g.translation.x, g.translation.y, g.translation.z],
                                   [*planar.q[k, :2], PARAMS.r], atol=1e-12)
        for i, w in enumerate(WHEEL_NAMES):
            f = frames[f"corrected/wheel_{w}"]
            assert f.parent_frame_id == "corrected/chassis"
            centre = np.array([g.translation.x, g.translation.y, g.translation.z]) + \
                quat_rotate(qg, np.array([f.translation.x, f.translation.y, f.translation.z]))
            th = planar.q[k, 2]
            wx, wy = PARAMS.wheel_positions[i]
            expect = [planar.q[k, 0] + math.cos(th) * wx - math.sin(th) * wy,
                      planar.q[k, 1] + math.sin(th) * wx + math.cos(th) * wy, PARAMS.r]
            np.testing.assert_allclose(centre, expect, atol=1e-12)  # rounding of products
            # rotation by phi_i about the outward axis: angle and axis
            rq = np.array([f.rotation.w, f.rotation.x, f.rotation.y, f.rotation.z])
            # {W}: x along the outward axle, z up, turned by phi about x
            c2, s2 = math.cos(planar.phi[k, i] / 2), math.sin(planar.phi[k, i] / 2)
            right = w in ("front_right", "rear_right")
            expect_q = [c2, s2, 0, 0] if right else [0, 0, s2, c2]  # q_z(pi) q_x(phi)
            np.testing.assert_allclose(rq, expect_q, atol=1e-12)  # float64 trig
            x_axis = quat_rotate(rq, np.array([1.0, 0.0, 0.0]))
            np.testing.assert_allclose(x_axis, [1 if right else -1, 0, 0],
                                       atol=1e-12)  # the outward axle, rotation-invariant


def test_positive_phi_drives_right_wheels_backward_left_forward(tmp_path: os.PathLike) -> None:
    """Sign convention: positive phidot drives a right wheel backward and a left wheel forward.
    Rolling backward without slip, the contact point (bottom) of the rotated wheel moves
    forward relative to the centre; forward rolling moves it backward."""
    path = os.path.join(tmp_path, "spin.mcap")
    phi = 0.01
    with McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.write_step(0.0, {"m": ModelState([0, 0, 0], [0, 0, 0], [phi] * 4, [0] * 4,
                                                [0] * 4)})
    _, messages, _ = read_all(path)
    tf = FrameTransforms.FromString(by_topic(messages, "/tf")[0][1].data)
    for x in tf.transforms[1:]:
        q = np.array([x.rotation.w, x.rotation.x, x.rotation.y, x.rotation.z])
        bottom = quat_rotate(q, np.array([0.0, 0.0, -PARAMS.r]))
        right = x.translation.x > 0
        # displacement of the contact point: +r*phi along Y_R for a wheel rolling backward
        assert bottom[1] == pytest.approx((1 if right else -1) * PARAMS.r * math.sin(phi),
                                          rel=1e-12)  # exact rotation, float64


def test_scene_has_solid_reference_and_ghosts_locked_to_frames(run_file: str) -> None:
    _, messages, _ = read_all(run_file)
    scenes = by_topic(messages, "/scene")
    assert len(scenes) == 1
    first_tf = by_topic(messages, "/tf")[0][1].log_time
    assert scenes[0][1].log_time <= first_tf  # present before any frame moves
    update = SceneUpdate.FromString(scenes[0][1].data)
    tf_frames = {x.child_frame_id for x in
                 FrameTransforms.FromString(by_topic(messages, "/tf")[0][1].data).transforms}
    mesh = meshes()
    assert len(update.entities) == 3 * len(mesh)
    for entity in update.entities:
        assert entity.frame_id in tf_frames
        assert entity.frame_locked
        assert entity.lifetime.seconds == 0 and entity.lifetime.nanos == 0  # until replaced
        (tri,) = entity.triangles
        source = mesh[entity.frame_id.split("/", 1)[1]]
        assert len(tri.points) == len(source.vertices)
        np.testing.assert_array_equal(np.asarray(tri.indices).reshape(-1, 3), source.faces)
        alpha = tri.color.a
        if entity.frame_id.startswith("contact/"):
            assert alpha == 1.0
        else:
            assert 0.0 < alpha < 1.0


def decoded(path: str, topic: str) -> list[dict[str, Any]]:
    """Every message of a typed signal ``topic``, decoded by mcap-protobuf-support from the
    file's own descriptors, as field name -> value."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [{field.name: getattr(msg, field.name) for field in msg.DESCRIPTOR.fields}
                for _, _, _, msg in reader.iter_decoded_messages(topics=[topic])]


def test_signal_channels_decode_into_named_fields(run_file: str, tracks: list[Track]) -> None:
    summary, messages, _ = read_all(run_file)
    for topic, name in (("/contact/state", "ModelState"), ("/lin_shih/state", "ModelState"),
                        ("/corrected/state", "ModelState"), ("/torques", "WheelTorques"),
                        ("/errors", "PoseErrors")):
        channel, _ = by_topic(messages, topic)[0]
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
        assert schema.name == f"mecanum_mj.{name}"
        records = decoded(run_file, topic)
        assert len(records) == len(by_topic(messages, topic))
        for record in records:
            assert all(isinstance(v, float) and math.isfinite(v) for v in record.values())
    errors = decoded(run_file, "/errors")
    assert list(errors[0]) == [f"{m}_{e}" for m in ("lin_shih", "corrected")
                               for e in ("dx", "dy", "dpos", "dtheta", "dthetadot")] + ["ramp"]
    # float64 on the wire: sums of values of order 1 m agree to rounding (~1e-15 m).
    tol = 1e-12
    other = tracks[1]
    for e, a, b in zip(errors, decoded(run_file, "/contact/state"),
                       decoded(run_file, "/lin_shih/state"), strict=True):
        assert e["lin_shih_dpos"] == pytest.approx(math.hypot(b["x"] - a["x"],
                                                              b["y"] - a["y"]), abs=tol)
        # robot-frame speed equals inertial speed (a rotation keeps length)
        assert math.hypot(b["u"], b["v"]) == pytest.approx(math.hypot(b["xdot"], b["ydot"]),
                                                           rel=tol)
        # G moves along its heading on the circle: all forward (v), no sideways (u)
        assert abs(b["u"]) < tol * (1 + abs(b["v"]))
    t_end = decoded(run_file, "/lin_shih/state")[-1]
    np.testing.assert_allclose([t_end["x"], t_end["y"]], other.q[-1, :2],
                               rtol=tol)  # the grid ends on the last sample
    assert errors[-1]["ramp"] == pytest.approx(1.0, abs=tol)  # resampled ramp's last value
    poses = by_topic(messages, "/corrected/pose")
    last = PoseInFrame.FromString(poses[-1][1].data)
    assert last.frame_id == "world"
    assert last.pose.position.z == PARAMS.r  # a float64 copied through protobuf
    np.testing.assert_allclose([last.pose.position.x, last.pose.position.y],
                               tracks[2].q[-1, :2], rtol=1e-15)  # float64 copy


def test_images_are_logged_as_compressed_images(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "img.mcap")
    png = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16
    with McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.add_image(0.5, png, "png", topic="/render", frame_id="cam")
        with pytest.raises(ParameterError, match="format"):
            writer.add_image(0.5, png, "gif")
        with pytest.raises(ParameterError, match="data"):
            writer.add_image(0.5, png, "jpeg")
    _, messages, _ = read_all(path)
    (_, msg), = by_topic(messages, "/render")
    image = CompressedImage.FromString(msg.data)
    assert (image.format, image.frame_id, image.data) == ("png", "cam", png)
    assert msg.log_time == 500_000_000


def test_a_camera_view_places_the_image_in_3d(tmp_path: os.PathLike) -> None:
    """The camera's frame joins the frame tree under ``world`` and its calibration is the
    pinhole of the field of view: a point on the optical axis projects to the centre."""
    path = os.path.join(tmp_path, "cam.mcap")
    png = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16
    view = CameraView(position=(0.0, -1.6, 1.2), orientation=(0.0, 1.0, 0.0, 0.0),
                      width=640, height=480, fovy=math.radians(45.0))
    with McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.write_step(0.0, {"m": _state()})
        writer.add_image(0.0, png, "png", topic="/camera/track", frame_id="track",
                         camera=view)
    _, messages, _ = read_all(path)
    tf = [t for _, m in by_topic(messages, "/tf") for t in FrameTransforms.FromString(
        m.data).transforms if t.child_frame_id == "track"]
    assert len(tf) == 1 and tf[0].parent_frame_id == "world"
    assert (tf[0].translation.y, tf[0].rotation.x) == (-1.6, 1.0)
    (_, msg), = by_topic(messages, "/camera/track/calibration")
    calib = CameraCalibration.FromString(msg.data)
    assert (calib.frame_id, calib.width, calib.height) == ("track", 640, 480)
    f = 240.0 / math.tan(math.radians(22.5))  # (h / 2) / tan(fovy / 2)
    np.testing.assert_allclose(calib.K, [f, 0, 320, 0, f, 240, 0, 0, 1], rtol=1e-15)


def _state(x: float = 0.0) -> ModelState:
    return ModelState([x, 0, 0], [0, 0, 0], [0] * 4, [0] * 4, [0] * 4)


def test_clean_finish_renames_part_file(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "ok.mcap")
    with McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.write_step(0.0, {"m": _state()})
        assert os.path.exists(path + ".part") and not os.path.exists(path)
    assert os.path.exists(path) and not os.path.exists(path + ".part")


def test_interrupt_leaves_a_valid_file_marked_interrupted(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "int.mcap")
    with pytest.raises(KeyboardInterrupt), \
            McapRunWriter(path, models=["a", "b"], params=PARAMS) as writer:
        for k in range(7):
            writer.write_step(0.01 * k, {"a": _state(0.1 * k), "b": _state()})
        raise KeyboardInterrupt
    assert not os.path.exists(path + ".part")
    _, messages, metadata = read_all(path)
    assert metadata["run"]["status"] == "interrupted"
    assert metadata["run"]["steps"] == "7"
    assert len(by_topic(messages, "/tf")) == 7


def test_other_exception_removes_the_part_file(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "bad.mcap")
    with pytest.raises(RuntimeError), McapRunWriter(path, models=["m"], params=PARAMS) as w:
        w.write_step(0.0, {"m": _state()})
        raise RuntimeError("boom")
    assert not os.path.exists(path) and not os.path.exists(path + ".part")


def test_non_finite_state_says_when_and_where(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "nan.mcap")
    with pytest.raises(SimulationError, match=r"'m'.*theta.*t = 0.25"), \
            McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.write_step(0.25, {"m": ModelState([0, 0, math.nan], [0] * 3, [0] * 4,
                                                 [0] * 4, [0] * 4)})
    assert not os.path.exists(path + ".part")


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"path": "x.bag"}, "path"),
    ({"models": ["a", "a"]}, "models"),
    ({"models": ["bad name"]}, "models"),
    ({"meshes": {"wheel_middle": trimesh.creation.box()}}, "meshes"),
    ({"metadata": {"k": 1}}, "metadata"),
    ({"layout": "flat"}, "layout"),
    ({"compression": "gzip"}, "compression"),
    ({"models": ["contact", "torques"], "layout": "combined"}, "models"),
])
def test_bad_arguments_name_the_parameter(tmp_path: os.PathLike, kwargs: dict,
                                          name: str) -> None:
    args: dict[str, Any] = {"path": os.path.join(tmp_path, "a.mcap"), "models": ["m"],
                            "params": PARAMS}
    args.update(kwargs)
    path = args.pop("path")
    with pytest.raises(ParameterError, match=name):
        McapRunWriter(path, **args)
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".part")]


def test_time_must_increase_and_states_match_models(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "t.mcap")
    with McapRunWriter(path, models=["m"], params=PARAMS) as writer:
        writer.write_step(1.0, {"m": _state()})
        with pytest.raises(ParameterError, match="t="):
            writer.write_step(1.0, {"m": _state()})
        with pytest.raises(ParameterError, match="t="):
            writer.write_step(math.inf, {"m": _state()})
        with pytest.raises(ParameterError, match="states"):
            writer.write_step(2.0, {"n": _state()})
    with pytest.raises(ParameterError, match="rate_hz"):
        write_run(path, [circle("m")], params=PARAMS, rate_hz=0.0)


@pytest.mark.parametrize("ns", [0, 1, 127, 128, 999_999_999, 10**9, 300 * 10**9 + 5, 2**40])
def test_hand_encoded_messages_parse_as_the_official_classes(ns: int) -> None:
    """The hot-path encoder against the protobuf classes: same fields, any timestamp."""
    stamp = wire.timestamp_field(ns)
    names = wire.frame_names("world", "m/chassis")
    values = (1.5, -2.25, 0.0, 0.1, -0.2, 0.3, 0.9)
    data = wire.frame_transform(stamp, names, *values)
    data += wire.frame_transform(stamp, wire.frame_names("m/chassis", "m/w"),
                                      *values[::-1])
    tf = FrameTransforms.FromString(data)
    assert len(tf.transforms) == 2
    first = tf.transforms[0]
    assert (first.parent_frame_id, first.child_frame_id) == ("world", "m/chassis")
    assert first.timestamp.seconds * 10**9 + first.timestamp.nanos == ns
    got = (first.translation.x, first.translation.y, first.translation.z,
           first.rotation.x, first.rotation.y, first.rotation.z, first.rotation.w)
    assert got == values
    reference = FrameTransforms()
    reference.CopyFrom(tf)
    assert FrameTransforms.FromString(reference.SerializeToString()) == tf


@pytest.fixture(scope="module")
def combined_file(tmp_path_factory: pytest.TempPathFactory, tracks: list[Track]) -> str:
    path = str(tmp_path_factory.mktemp("mcap") / "combined.mcap")
    extra = np.linspace(0.0, 1.0, tracks[0].t.size)
    write_run(path, tracks, params=PARAMS, meshes=meshes(), rate_hz=RATE_HZ,
              errors={"ramp": (extra, "1")}, layout="combined", compression="lz4",
              phases=[(0.0, "out"), (1.0, "back")])
    return path


def test_combined_layout_is_valid_and_holds_the_per_model_signals(
        combined_file: str, run_file: str) -> None:
    """One nested ``/state`` per step carries exactly what the per-model channels carry,
    and the file passes the same CRC, summary and doctor checks."""
    summary, combined, _ = read_all(combined_file)
    _, separate, _ = read_all(run_file)
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == len(combined)
    assert summary.chunk_indexes  # chunked at all, then every chunk lz4
    assert all(index.compression == "lz4" for index in summary.chunk_indexes)
    topics = {ch.topic for _, ch, _ in combined}
    assert topics == {"/tf", "/scene", "/state", "/contact/pose", "/lin_shih/pose",
                      "/corrected/pose", PHASE_TOPIC}
    states = by_topic(combined, "/state")
    channel = states[0][0]
    schema = json.loads(summary.schemas[channel.schema_id].data)
    groups = ("contact", "lin_shih", "corrected", "torques", "errors")
    assert set(schema["properties"]) == set(schema["required"]) == set(groups)
    typed = {group: decoded(run_file, f"/{group}/state" if group not in ("torques", "errors")
                            else f"/{group}") for group in groups}
    for step, (_, msg) in enumerate(states):
        record = json.loads(msg.data)
        for group in groups:  # JSON numbers carry 10 significant digits (5e-10 relative)
            assert list(record[group]) == list(typed[group][step])
            np.testing.assert_allclose(list(record[group].values()),
                                       list(typed[group][step].values()), rtol=5e-10,
                                       atol=1e-300)
            assert set(record[group]) == set(schema["properties"][group]["properties"])
    for topic in ("/tf", "/contact/pose", "/corrected/pose"):  # binary messages unchanged
        assert [m.data for _, m in by_topic(combined, topic)] == \
            [m.data for _, m in by_topic(separate, topic)]
    test_pymcap_cli_doctor_accepts_the_file(combined_file)


def test_row_layout_names_every_column() -> None:
    from mecanum_mj.log import layout

    assert layout.PLANAR_WIDTH == 18 and layout.FULL_WIDTH == 25
    assert layout.ROW["tau"] == slice(14, 18) and layout.POSE3D == slice(18, 25)
    assert (layout.X, layout.Y, layout.THETA, layout.THETADOT) == (0, 1, 2, 5)
    state = ModelState(q=(1, 2, 3), qdot=(4, 5, 6), phi=(7, 8, 9, 10), phidot=(11, 12, 13, 14),
                       tau=(15, 16, 17, 18), pos=(19, 20, 21), quat=(22, 23, 24, 25))
    row = layout.ROW.row(state)
    assert row == tuple(float(v) for v in range(1, 26))
    assert row[layout.ROW["phidot"]] == (11.0, 12.0, 13.0, 14.0)


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    keys = [k for k, _ in pairs]
    assert len(keys) == len(set(keys)), f"duplicate keys {keys}"
    return dict(pairs)


def test_every_json_channel_has_a_valid_schema_and_valid_messages(combined_file: str) -> None:
    """Draft 2020-12 meta-check of every ``jsonschema`` schema; every message parses with
    unique keys and validates."""
    summary, messages, _ = read_all(combined_file)
    json_channels = [ch for ch in summary.channels.values() if ch.message_encoding == "json"]
    assert json_channels
    for channel in json_channels:
        schema = json.loads(summary.schemas[channel.schema_id].data)
        assert schema["$schema"] == jsonschema.Draft202012Validator.META_SCHEMA["$id"]
        jsonschema.Draft202012Validator.check_schema(schema)
        validator = jsonschema.Draft202012Validator(schema)
        for _, msg in by_topic(messages, channel.topic):
            validator.validate(json.loads(msg.data, object_pairs_hook=_unique_keys))


def test_phase_channel_logs_each_change(run_file: str) -> None:
    _, messages, _ = read_all(run_file)
    phases = decoded(run_file, PHASE_TOPIC)
    assert [p["name"] for p in phases] == ["out", "back"]
    times = [m.log_time for _, m in by_topic(messages, PHASE_TOPIC)]
    assert times == [0, 1_000_000_000]


def test_extra_errors_may_not_repeat_a_pose_error(tmp_path: os.PathLike) -> None:
    with pytest.raises(ParameterError, match="already logs"):
        McapRunWriter(os.path.join(tmp_path, "x.mcap"), models=["contact", "lin_shih"],
                      params=PARAMS, extra_errors={"lin_shih_dpos": "m"})


def test_signal_schema_encodes_what_protobuf_parses() -> None:
    """The hand encoder against the message class built from the same descriptor, with
    more than 15 fields (two-byte tags) and a text field."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    from mecanum_mj.log import Field, FieldKind, SignalSchema

    numbers = SignalSchema.numbers("Many", [(f"v{i}", "[1]") for i in range(20)])
    mixed = SignalSchema("Mixed", (Field("a"), Field("label", kind=FieldKind.STRING)))
    cases: list[tuple[SignalSchema, list[float | str]]] = [
        (numbers, [0.5 * i - 3 for i in range(20)]), (mixed, [2.5, "north_east"])]
    for schema, values in cases:
        pool = descriptor_pool.DescriptorPool()
        fds = descriptor_pb2.FileDescriptorSet.FromString(schema.file_descriptor_set())
        for file in fds.file:
            pool.Add(file)
        cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.full_name))
        msg = cls.FromString(schema.encoder().encode(values))
        assert [getattr(msg, n) for n in schema.names] == values
    with pytest.raises(ParameterError):
        SignalSchema.numbers("Twice", [("a", ""), ("a", "")])


def _rerun() -> str | None:
    exe = os.path.join(os.path.dirname(sys.executable), "rerun")
    return exe if os.path.exists(exe) else shutil.which("rerun")


@pytest.mark.skipif(_rerun() is None, reason="rerun-sdk (the optional 'rerun' extra) is "
                    "not installed")
def test_rerun_mcap_convert_decodes_signals_into_fields(run_file: str,
                                                         tmp_path: os.PathLike) -> None:
    """``rerun mcap convert`` reads the typed signals with their descriptors: the recording
    holds each message as a struct of named float64 fields, not opaque bytes."""
    exe = _rerun()
    assert exe is not None
    rrd = os.path.join(tmp_path, "run.rrd")
    subprocess.run([exe, "mcap", "convert", run_file, "-o", rrd, "--disable-raw-fallback"],
                   check=True, capture_output=True, timeout=120)
    printed = subprocess.run([exe, "rrd", "print", "-vv", rrd], check=True,
                             capture_output=True, text=True, timeout=120).stdout
    for schema in ("mecanum_mj.ModelState", "mecanum_mj.WheelTorques",
                   "mecanum_mj.PoseErrors"):
        assert f"{schema}:message" in printed
    for field in ("lin_shih_dpos", "tau_front_right", "phidot_rear_left", "ramp"):
        assert f'"{field}": non-null Float64' in printed, field


def test_a_signal_series_becomes_a_typed_channel(tmp_path: os.PathLike,
                                                 tracks: list[Track]) -> None:
    """A new plottable channel is a field list and its samples: resampled onto the grid,
    one message per step, decoded by field name."""
    from mecanum_mj.log import SignalSchema, SignalSeries

    path = os.path.join(tmp_path, "energy.mcap")
    t = tracks[0].t
    schema = SignalSchema.numbers("Energy", [("kinetic", "[J]"), ("work", "[J]")])
    series = SignalSeries("/contact/energy", schema, t, np.column_stack([t, 2 * t]))
    write_run(path, tracks, params=PARAMS, rate_hz=RATE_HZ, signals=[series])
    records = decoded(path, "/contact/energy")
    assert len(records) == len(decoded(path, "/contact/state"))
    for k, record in enumerate(records):
        assert record == pytest.approx({"kinetic": k / RATE_HZ, "work": 2 * k / RATE_HZ},
                                       abs=1e-12)
    with pytest.raises(ParameterError, match="shape"):
        SignalSeries("/x", schema, t, np.zeros((t.size, 3)))
