"""``mecanum-mj fit`` on ROS 2 data, end to end: contact-model runs written as bags by
``--ros2-bag`` (``rosbags``), read back with ``mcap_ros2`` (mcap-ros2-support), given
noise, written again as bare MCAP files with ``mcap_ros2.writer``, and read by ``fit`` with
``rosbags``: each file is read by the other library than the one that wrote it."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap_ros2.reader import read_ros2_messages
from mcap_ros2.writer import Writer
from rosbags.typesys import get_typestore

from mecanum_mj.cli import main
from mecanum_mj.fit import read_bag_log, read_run_folder
from mecanum_mj.fit.readers import POSE_STAMPED
from mecanum_mj.log.ros2 import STORE, joint_state_topic, odometry_topic

MODES = ("north", "rotate_ccw", "east")
TOPICS = (joint_state_topic("contact"), odometry_topic("contact"))
NOISE_POSITION = 1e-3  # [m], the motion-capture noise
NOISE_HEADING = math.radians(0.5)
NOISE_TORQUE = 0.02  # relative


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(run folders, bags) of three 0.5 s contact-model runs (fast preset)."""
    root = tmp_path_factory.mktemp("bags")
    runs, bags = root / "runs", root / "bags"
    assert main(["modes", "--contact-preset", "fast", "--mode", *MODES, "--duration", "0.5",
                 "--forms", "corrected", "--out", str(runs), "--ros2-bag", str(bags)]) == 0
    return runs, bags


def _copy(bag: Path, out: Path, *, seed: int | None, pose_stamped: bool = False) -> Path:
    """The joint states and odometry of ``bag`` (a rosbags-written bag folder), read with
    ``mcap_ros2`` and written to the MCAP file ``out`` with ``mcap_ros2.writer``: with
    ``seed``, Gaussian noise on the efforts (relative), the position and the heading (a
    turn about z); with ``pose_stamped``, the odometry's pose as PoseStamped."""
    rng = np.random.default_rng(seed)
    msgdefs = get_typestore(STORE)
    with out.open("wb") as stream:
        writer = Writer(stream)
        schemas: dict[str, Any] = {}
        for m in read_ros2_messages(bag / f"{bag.name}.mcap", topics=list(TOPICS)):
            msg, topic = m.ros_msg, m.channel.topic
            name = m.schema.name
            if topic == TOPICS[0] and seed is not None:
                msg.effort = [e * (1.0 + NOISE_TORQUE * rng.standard_normal())
                              for e in msg.effort]
            if topic == TOPICS[1]:
                pose = msg.pose.pose
                if seed is not None:
                    pose.position.x += NOISE_POSITION * rng.standard_normal()
                    pose.position.y += NOISE_POSITION * rng.standard_normal()
                    half = 0.5 * NOISE_HEADING * rng.standard_normal()
                    c, s, q = math.cos(half), math.sin(half), pose.orientation
                    # (cos h, 0, 0, sin h) * q: the yaw turned by 2 h.
                    q.w, q.x, q.y, q.z = (c * q.w - s * q.z, c * q.x - s * q.y,
                                          c * q.y + s * q.x, c * q.z + s * q.w)
                if pose_stamped:
                    msg, name = {"header": msg.header, "pose": pose}, POSE_STAMPED
            if name not in schemas:
                text = (m.schema.data.decode() if name == m.schema.name
                        else msgdefs.generate_msgdef(name, ros_version=2)[0])
                schemas[name] = writer.register_msgdef(name, text)
            writer.write_message(topic, schemas[name], msg, log_time=m.log_time_ns,
                                 publish_time=m.publish_time_ns)
        writer.finish()
    return out


def test_a_bag_read_by_another_library_holds_the_run(recorded: tuple[Path, Path],
                                                     tmp_path: Path) -> None:
    runs, bags = recorded
    for pose_stamped in (False, True):
        name = "mode_rotate_ccw"
        mcap = _copy(bags / name, tmp_path / f"{name}_{pose_stamped}.mcap", seed=None,
                     pose_stamped=pose_stamped)
        from_bag = read_bag_log(mcap)
        direct = read_run_folder(runs / name, "contact")
        assert from_bag.samples == direct.samples
        # Stamps are whole nanoseconds: the times agree to 1e-9 s.
        np.testing.assert_allclose(from_bag.t, direct.t, rtol=0, atol=1e-9)
        # Float64 fields through CDR are exact; the heading goes through a quaternion and
        # atan2 (rounding, 1e-15 rad).
        np.testing.assert_allclose(from_bag.tau, direct.tau, rtol=0, atol=1e-12)
        assert from_bag.phidot is not None and direct.phidot is not None
        np.testing.assert_allclose(from_bag.phidot, direct.phidot, rtol=0, atol=1e-12)
        np.testing.assert_allclose(from_bag.q, direct.q, rtol=0, atol=1e-12)
        if pose_stamped:
            assert from_bag.qdot is None  # a pose has no twist: the run starts at rest
            assert not np.any(from_bag.qdot0)
        else:
            # The body-frame twist turned back into {I}: rounding of a 2-D rotation.
            assert from_bag.qdot is not None and direct.qdot is not None
            np.testing.assert_allclose(from_bag.qdot, direct.qdot, rtol=0, atol=1e-12)


def test_a_noisy_bag_fits_as_its_run_does(recorded: tuple[Path, Path], tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    runs, bags = recorded
    noisy = tmp_path / "noisy"
    noisy.mkdir()
    for seed, bag in enumerate(sorted(bags.iterdir())):
        _copy(bag, noisy / f"{bag.name}.mcap", seed=seed)
    options = ["--form", "corrected_rollers", "--params", "m_b", "I_b", "--noise-torque",
               str(NOISE_TORQUE), "--no-progress", "--no-resample"]
    # North and a rotation identify m_b and I_b (docs/fit.md); east is held out.
    fitted = [noisy / "mode_north.mcap", noisy / "mode_rotate_ccw.mcap"]
    assert main(["fit", *map(str, fitted), "--holdout", str(noisy / "mode_east.mcap"),
                 *options, "--out", str(tmp_path / "bag")]) == 0
    assert main(["fit", *(str(runs / p.stem) for p in fitted), *options,
                 "--out", str(tmp_path / "clean")]) == 0
    text = capsys.readouterr().out
    assert "held out mode_east" in text
    from_bag = json.loads((tmp_path / "bag" / "summary.json").read_text())
    clean = json.loads((tmp_path / "clean" / "summary.json").read_text())
    # corrected_rollers against contact: 1-3 % headline errors fitted (docs/fit.md), 3.7 %
    # on this held-out east run from the clean run folders, 4.1 % from the noisy bags; 5 %
    # fails a misread bag (a wheel order or a sign wrong sends the run elsewhere).
    assert from_bag["holdout_errors"]["mode_east"]["headline"] < 0.05
    for name in ("m_b", "I_b"):
        noisy_fit, clean_fit = from_bag["parameters"][name], clean["parameters"][name]
        assert noisy_fit["identified"]
        # The two fits see the same runs and differ only by the added noise, which the
        # Gauss-Newton interval of the noisy fit bounds (its s^2 is the residual level,
        # the form's mismatch with contact included, so it is not narrower than the noise).
        low, high = noisy_fit["gauss_newton_95"]
        assert low <= clean_fit["value"] <= high, (name, noisy_fit, clean_fit["value"])
