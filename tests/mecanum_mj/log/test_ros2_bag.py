"""The ROS 2 bag: read back with a reader other than its writer (``mcap_ros2``'s own decoder
of the schemas in the file), its values those of the run at float rounding, its frames and
twist consistent with the pose, its ``metadata.yaml`` a valid rosbag2 index of the file, and
no partial bag (nor Rerun recording) after bad input or a signal."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from fault_driver import SIGNAL_DRIVER
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.rosbag2 import Writer
from run_tracks import PARAMS, circle

from analytic.core.errors import ParameterError
from analytic.core.params import AXLE_SIGN, WHEEL_NAMES
from mecanum_mj import cli
from mecanum_mj.lifecycle import ExitStatus
from mecanum_mj.log.ros2 import (
    BAG_VERSION,
    FLOAT64_ARRAY,
    JOINT_STATE,
    ODOMETRY,
    TF_MESSAGE,
    TF_TOPIC,
    TORQUE_TOPIC,
    WHEEL_JOINTS,
    joint_state_topic,
    odometry_topic,
    write_ros2_bag,
)
from mecanum_mj.log.run import log_grid
from mecanum_mj.model import names
from mecanum_mj.outputs import load_arrays
from mecanum_mj.records import Track, resample

# mcap_ros2.reader, the reader asked for here, announces on import that the package's newer
# entry point is a decoder factory; it reads the same.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
RATE_HZ = 50.0
MODELS = ("contact", "lin_shih", "corrected")


@pytest.fixture(scope="module")
def tracks() -> list[Track]:
    return [circle("contact", three_d=True), circle("lin_shih", 1.02, 0.49),
            circle("corrected", 1.005)]


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory, tracks: list[Track]) -> Path:
    return write_ros2_bag(tmp_path_factory.mktemp("ros") / "circle", tracks, params=PARAMS,
                          rate_hz=RATE_HZ)


def _messages(bag: Path) -> dict[str, list[Any]]:
    """Topic -> decoded messages in log-time order, by ``mcap_ros2``'s decoder."""
    (mcap_file,) = bag.glob("*.mcap")
    out: dict[str, list[Any]] = defaultdict(list)
    for message in read_ros2_messages(str(mcap_file)):
        out[message.channel.topic].append(message)
    return out


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def test_the_bag_is_a_folder_of_metadata_and_one_mcap_file(bag: Path) -> None:
    assert sorted(p.name for p in bag.iterdir()) == ["circle.mcap", "metadata.yaml"]


def test_every_message_decodes_with_mcap_ros2(bag: Path, tracks: list[Track]) -> None:
    messages = _messages(bag)
    n = log_grid(tracks, RATE_HZ).size
    expected = {TF_TOPIC: TF_MESSAGE, TORQUE_TOPIC: FLOAT64_ARRAY}
    for model in MODELS:
        expected[joint_state_topic(model)] = JOINT_STATE
        expected[odometry_topic(model)] = ODOMETRY
    assert set(messages) == set(expected)
    for topic, msgtype in expected.items():
        assert len(messages[topic]) == n, topic
        assert {m.schema.name for m in messages[topic]} == {msgtype}, topic
        assert {m.channel.message_encoding for m in messages[topic]} == {"cdr"}


def test_joint_states_and_torques_are_the_run_arrays(bag: Path, tracks: list[Track]) -> None:
    """Positions, speeds and torques go into the bag as float64 unchanged: equal to the
    resampled run's arrays exactly (one process, the same numbers)."""
    messages = _messages(bag)
    grid = log_grid(tracks, RATE_HZ)
    for track in tracks:
        sampled = resample(track, grid)
        states = messages[joint_state_topic(track.name)]
        assert all(list(m.ros_msg.name) == list(WHEEL_JOINTS) for m in states)
        for field, values in (("position", sampled.phi), ("velocity", sampled.phidot),
                              ("effort", sampled.tau)):
            got = np.array([getattr(m.ros_msg, field) for m in states])
            np.testing.assert_array_equal(got, values, err_msg=f"{track.name} {field}")
    torques = np.array([m.ros_msg.data for m in messages[TORQUE_TOPIC]])
    np.testing.assert_array_equal(torques, resample(tracks[0], grid).tau)
    dims = messages[TORQUE_TOPIC][0].ros_msg.layout.dim
    assert [(d.label, d.size) for d in dims] == [("wheel", len(WHEEL_NAMES))]


def test_stamps_are_simulated_time_from_zero(bag: Path, tracks: list[Track]) -> None:
    grid = log_grid(tracks, RATE_HZ)
    ns = [round(t * 1e9) for t in grid.tolist()]
    assert ns[0] == 0
    for topic, msgs in _messages(bag).items():
        assert [m.log_time_ns for m in msgs] == ns, topic
        if topic == TF_TOPIC:
            stamps = [{_stamp_ns(tf.header.stamp) for tf in m.ros_msg.transforms} for m in msgs]
            assert stamps == [{v} for v in ns]
        elif topic != TORQUE_TOPIC:
            assert [_stamp_ns(m.ros_msg.header.stamp) for m in msgs] == ns, topic


def test_odometry_is_the_pose_and_its_twist_in_the_chassis_frame(
        bag: Path, tracks: list[Track]) -> None:
    messages = _messages(bag)
    grid = log_grid(tracks, RATE_HZ)
    for track in tracks:
        sampled = resample(track, grid)
        odom = [m.ros_msg for m in messages[odometry_topic(track.name)]]
        assert {(o.header.frame_id, o.child_frame_id) for o in odom} == {
            ("world", f"{track.name}/chassis")}
        pos = np.array([[o.pose.pose.position.x, o.pose.pose.position.y,
                         o.pose.pose.position.z] for o in odom])
        np.testing.assert_array_equal(pos[:, :2], sampled.q[:, :2])
        if sampled.pos is None:  # a planar model stands at the wheel radius
            np.testing.assert_array_equal(pos[:, 2], PARAMS.r)
        quat = np.array([[o.pose.pose.orientation.w, o.pose.pose.orientation.z]
                         for o in odom])
        if sampled.quat is None:  # yaw only: q = (cos theta/2, 0, 0, sin theta/2)
            # Unit-size trigonometry: a few ulp.
            np.testing.assert_allclose(2 * np.arctan2(quat[:, 1], quat[:, 0]),
                                       np.angle(np.exp(1j * sampled.q[:, 2])), atol=1e-12)
        # The twist turned back into world by the yaw is the run's (xdot, ydot), and its
        # angular z the yaw rate: rotation of O(1) numbers, a few ulp.
        u = np.array([o.twist.twist.linear.x for o in odom])
        v = np.array([o.twist.twist.linear.y for o in odom])
        theta = sampled.q[:, 2]
        np.testing.assert_allclose(np.cos(theta) * u - np.sin(theta) * v, sampled.qdot[:, 0],
                                   atol=1e-12)
        np.testing.assert_allclose(np.sin(theta) * u + np.cos(theta) * v, sampled.qdot[:, 1],
                                   atol=1e-12)
        np.testing.assert_array_equal([o.twist.twist.angular.z for o in odom],
                                      sampled.qdot[:, 2])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v`` by the unit quaternion ``q`` = (x, y, z, w)."""
    u, w = q[:3], q[3]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_tf_turns_each_wheel_about_its_axle_by_its_angle(bag: Path, tracks: list[Track]
                                                         ) -> None:
    """The wheel frames are the URDF's links: at angle phi a wheel frame's x axis is the
    outward axle (+-X_R) and its z axis is z turned by phi about that axle (clockwise
    looking outward for phi > 0)."""
    messages = _messages(bag)
    grid = log_grid(tracks, RATE_HZ)
    for k in (0, len(grid) // 2, len(grid) - 1):
        transforms = {(tf.header.frame_id, tf.child_frame_id): tf.transform
                      for tf in messages[TF_TOPIC][k].ros_msg.transforms}
        assert len(transforms) == len(MODELS) * (1 + len(WHEEL_NAMES))
        for track in tracks:
            phi = resample(track, grid).phi[k]
            for i, wheel in enumerate(WHEEL_NAMES):
                tf = transforms[f"{track.name}/chassis", f"{track.name}/"
                                f"{names.wheel_body(wheel)}"]
                np.testing.assert_array_equal(
                    [tf.translation.x, tf.translation.y, tf.translation.z],
                    [*PARAMS.wheel_positions[i], 0.0])
                q = np.array([tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w])
                axle = np.array([AXLE_SIGN[i], 0.0, 0.0])
                # Unit quaternions of O(1) angles: a few ulp.
                np.testing.assert_allclose(_rotate(q, np.array([1.0, 0, 0])), axle,
                                           atol=1e-12)
                # q_x(phi) turns z towards -y: z -> (0, -sin phi, cos phi) in {W}, whose y
                # is -+Y_R on a left (right) wheel.
                side = AXLE_SIGN[i]
                np.testing.assert_allclose(
                    _rotate(q, np.array([0, 0, 1.0])),
                    [0.0, -side * math.sin(phi[i]), math.cos(phi[i])], atol=1e-12)


def test_metadata_yaml_indexes_the_mcap_file(bag: Path, tracks: list[Track]) -> None:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == BAG_VERSION
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["circle.mcap"]
    assert info["custom_data"]["mecanum_mj.models"] == ",".join(MODELS)
    assert info["custom_data"]["mecanum_mj.reference"] == MODELS[0]
    assert info["custom_data"]["mecanum_mj.status"] == "complete"
    with open(bag / "circle.mcap", "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        counts: Counter[str] = Counter()
        for channel_id, count in summary.statistics.channel_message_counts.items():
            counts[summary.channels[channel_id].topic] += count
        types = {summary.channels[c].topic: summary.schemas[summary.channels[c].schema_id].name
                 for c in summary.channels}
    listed = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(listed) == set(counts)
    for topic, entry in listed.items():
        assert entry["message_count"] == counts[topic]
        assert entry["topic_metadata"]["type"] == types[topic]
        assert entry["topic_metadata"]["serialization_format"] == "cdr"
    assert info["message_count"] == sum(counts.values())
    grid = log_grid(tracks, RATE_HZ)
    assert info["starting_time"]["nanoseconds_since_epoch"] == 0
    assert info["duration"]["nanoseconds"] == round(grid[-1] * 1e9)


def test_an_existing_folder_must_be_empty(tmp_path: Path, tracks: list[Track]) -> None:
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match=r"--ros2-bag.*holds files"):
        write_ros2_bag(tmp_path / "full", tracks, params=PARAMS, rate_hz=RATE_HZ)
    assert sorted(p.name for p in (tmp_path / "full").iterdir()) == ["notes.txt"]
    (tmp_path / "empty").mkdir()
    write_ros2_bag(tmp_path / "empty", tracks, params=PARAMS, rate_hz=RATE_HZ)
    assert sorted(p.name for p in (tmp_path / "empty").iterdir()) == ["empty.mcap",
                                                                      "metadata.yaml"]


@pytest.mark.parametrize("existing", [False, True])
def test_an_interrupt_leaves_no_partial_bag(tmp_path: Path, tracks: list[Track],
                                            monkeypatch: pytest.MonkeyPatch,
                                            existing: bool) -> None:
    """Ctrl-C halfway through the messages (the signal handlers raise KeyboardInterrupt
    there, :mod:`mecanum_mj.lifecycle`): no bag file, no staging folder, and the folder
    itself only if it was there before."""
    original = Writer.write
    written = [0]

    def write(self: Writer, *args: Any) -> None:
        written[0] += 1
        if written[0] == 100:
            raise KeyboardInterrupt
        original(self, *args)

    monkeypatch.setattr(Writer, "write", write)
    folder = tmp_path / "bag"
    if existing:
        folder.mkdir()
    with pytest.raises(KeyboardInterrupt):
        write_ros2_bag(folder, tracks, params=PARAMS, rate_hz=RATE_HZ)
    assert written[0] == 100
    assert sorted(p.name for p in tmp_path.iterdir()) == (["bag"] if existing else [])
    if existing:
        assert list(folder.iterdir()) == []


SHORT = ["coast", "--duration", "0.1", "--forms", "corrected"]


@pytest.mark.parametrize(("argv", "fragment"), [
    ([*SHORT, "--ros2-bag", "{dir}/full"], "holds files"),
    ([*SHORT, "--ros2-bag", "{dir}/a_file"], "it is a file"),
    ([*SHORT, "--ros2-bag", "/proc/mecanum-mj-bag"], "cannot be written"),
    ([*SHORT, "--ros2-bag", "{dir}/a_file/sub"], "is not a folder"),
])
def test_bad_bag_folders_exit_2_with_one_line_before_any_run(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        argv: list[str], fragment: str) -> None:
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep").write_text("x")
    (tmp_path / "a_file").write_text("x")
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    status = cli.main([a.replace("{dir}", str(tmp_path)) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == ExitStatus.BAD_INPUT
    assert len(err) == 1 and "--ros2-bag" in err[0] and fragment in err[0], err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing made, no run


def test_a_command_writes_the_bag_of_the_run_it_saved(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """End to end: the bag of ``coast`` holds the run's recorded arrays (``run.npz``),
    resampled at the logging rate, to float rounding (npz and CDR both store float64
    unchanged)."""
    monkeypatch.chdir(tmp_path)
    status = cli.main([*SHORT, "--out", "out", "--ros2-bag", "bag", "--log-rate", "200"])
    capsys.readouterr()
    assert status == 0
    run_tracks, *_ = load_arrays(tmp_path / "out")
    ordered = list(run_tracks.values())
    grid = log_grid(ordered, 200.0)
    messages = _messages(tmp_path / "bag")
    for name, track in run_tracks.items():
        sampled = resample(track, grid)
        states = messages[joint_state_topic(name)]
        np.testing.assert_array_equal([m.ros_msg.position for m in states], sampled.phi)
        np.testing.assert_array_equal([m.ros_msg.effort for m in states], sampled.tau)
    contact = resample(run_tracks["contact"], grid)
    assert contact.pos is not None
    odom = messages[odometry_topic("contact")]
    np.testing.assert_array_equal([[m.ros_msg.pose.pose.position.z] for m in odom],
                                  contact.pos[:, 2:])


def test_track_writes_one_bag_per_design_form(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """``track`` takes the option too: with two design forms, ``DIR/<design form>`` each,
    every plant a model of the bag."""
    status = cli.main(["track", "circle", "--duration", "0.2", "--plants", "lin_shih",
                       "corrected", "--design-form", "corrected", "lin_shih",
                       "--ros2-bag", str(tmp_path / "bags")])
    capsys.readouterr()
    assert status == 0
    assert sorted(p.name for p in (tmp_path / "bags").iterdir()) == ["corrected", "lin_shih"]
    messages = _messages(tmp_path / "bags" / "corrected")
    assert {joint_state_topic("lin_shih"), joint_state_topic("corrected")} <= set(messages)
    # 0.2 s at the default 100 Hz: 21 samples from t = 0.
    assert len(messages[odometry_topic("corrected")]) == 21




@pytest.mark.parametrize(("target", "nth", "signame", "option", "name"), [
    ("rosbags.rosbag2:Writer.write", 50, "SIGINT", "--ros2-bag", "bag"),
    ("mecanum_mj.log.rrd:_log_run", 1, "SIGTERM", "--rrd", "run.rrd"),
])
def test_a_signal_while_exporting_leaves_no_partial_output(
        tmp_path: Path, target: str, nth: int, signame: str, option: str, name: str) -> None:
    proc = subprocess.run(
        [sys.executable, "-c", SIGNAL_DRIVER, target, signame, f"before@{nth}", *SHORT,
         "--out", str(tmp_path / "out"), option, str(tmp_path / name)],
        capture_output=True, text=True, timeout=300, start_new_session=True)
    assert proc.returncode == 128 + getattr(signal, signame), proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("mecanum-mj")]
    assert lines == [f"mecanum-mj coast: interrupted by {signame}"], proc.stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == []  # no bag, no run folder
