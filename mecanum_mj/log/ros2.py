"""A finished run as a ROS 2 bag in MCAP storage (:func:`write_ros2_bag`), written with
``rosbags``; its topics and frames: ``docs/ros2.md``.

Per model ``<m>``: ``/<m>/joint_states`` (``sensor_msgs/msg/JointState`` of the four wheel
joints of ``models/mecanum.urdf``: angle, speed, torque) and ``/<m>/odom``
(``nav_msgs/msg/Odometry`` of the chassis in ``world``); for all models ``/tf``
(``tf2_msgs/msg/TFMessage``: ``world -> <m>/chassis`` and ``<m>/chassis -> <m>/<wheel>_wheel``,
what ``robot_state_publisher`` with ``frame_prefix`` ``<m>/`` would publish from the joint
states) and ``/torques`` (``std_msgs/msg/Float64MultiArray``, the commanded wheel torques
1..4 of the reference model, the message of ros2_control's effort command interface).
Stamps are simulated time from the run's start.
"""

from __future__ import annotations

import os
import secrets
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, WHEEL_NAMES, VehicleParams
from mecanum_mj.files import PartialFile, made_folder, output_set
from mecanum_mj.log.frames import CHASSIS, WORLD_FRAME
from mecanum_mj.log.metadata import run_metadata
from mecanum_mj.log.poses import body_velocity, chassis_pose, wheel_rotations
from mecanum_mj.log.run import log_grid
from mecanum_mj.model import names
from mecanum_mj.records import Track, resample

BAG_VERSION: Literal[8] = 8
"""rosbag2 metadata version written: the format of ROS 2 Jazzy's ``rosbag2`` (later
releases read it too)."""
STORE = Stores.ROS2_JAZZY
"""The message definitions (ROS 2 Jazzy's; these five messages are the same in every
release since Humble)."""
JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
FLOAT64_ARRAY = "std_msgs/msg/Float64MultiArray"
TF_TOPIC = "/tf"
TORQUE_TOPIC = "/torques"
WHEEL_JOINTS = tuple(names.wheel_joint(w) for w in WHEEL_NAMES)
"""The names of ``/<m>/joint_states``: the URDF's (and MJCF's) wheel joints, wheels 1..4."""


def joint_state_topic(model: str) -> str:
    """The wheel joint states of one model."""
    return f"/{model}/joint_states"


def odometry_topic(model: str) -> str:
    """The chassis odometry of one model."""
    return f"/{model}/odom"


def check_bag_folder(folder: str | os.PathLike[str], name: str = "--ros2-bag") -> Path:
    """Refuse a bag folder that exists and is not an empty folder (a bag is a folder of
    its own: ``metadata.yaml`` and the ``.mcap`` file), naming ``name``; returns it."""
    path = Path(folder)
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise ParameterError(name, str(path), "must be a new or empty folder (it is a file)")
    if path.is_dir() and any(path.iterdir()):
        raise ParameterError(name, str(path), "must be a new or empty folder (it holds "
                             "files; a ROS 2 bag is a folder of its own)")
    return path


def _stamp(types: dict[str, Any], ns: int) -> Any:
    sec, nanosec = divmod(ns, 1_000_000_000)
    return types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def _messages(tracks: Sequence[Track], params: VehicleParams, types: dict[str, Any]
              ) -> list[tuple[str, str, list[tuple[int, Any]]]]:
    """Every topic's (name, type, [(time [ns], message), ...]), the tracks sampled alike."""
    header = types["std_msgs/msg/Header"]
    vec3 = types["geometry_msgs/msg/Vector3"]
    point = types["geometry_msgs/msg/Point"]
    quat = types["geometry_msgs/msg/Quaternion"]
    stamped = types["geometry_msgs/msg/TransformStamped"]
    transform = types["geometry_msgs/msg/Transform"]
    zeros36 = np.zeros(36)
    times = [round(t * 1e9) for t in tracks[0].t.tolist()]
    stamps = [_stamp(types, ns) for ns in times]
    topics: list[tuple[str, str, list[tuple[int, Any]]]] = []
    tf: list[list[Any]] = [[] for _ in times]
    for track in tracks:
        m = track.name
        pos, q = chassis_pose(track, params)
        uv = body_velocity(track)
        wheels = wheel_rotations(track.phi)
        chassis_frame = f"{m}/{CHASSIS}"
        joints, odom = [], []
        for k, ns in enumerate(times):
            stamp = stamps[k]
            joints.append((ns, types[JOINT_STATE](
                header=header(stamp=stamp, frame_id=""), name=list(WHEEL_JOINTS),
                position=track.phi[k].copy(), velocity=track.phidot[k].copy(),
                effort=track.tau[k].copy())))
            px, py, pz = pos[k].tolist()
            qw, qx, qy, qz = q[k].tolist()
            odom.append((ns, types[ODOMETRY](
                header=header(stamp=stamp, frame_id=WORLD_FRAME), child_frame_id=chassis_frame,
                pose=types["geometry_msgs/msg/PoseWithCovariance"](
                    pose=types["geometry_msgs/msg/Pose"](
                        position=point(x=px, y=py, z=pz), orientation=quat(x=qx, y=qy, z=qz,
                                                                           w=qw)),
                    covariance=zeros36),
                twist=types["geometry_msgs/msg/TwistWithCovariance"](
                    twist=types["geometry_msgs/msg/Twist"](
                        linear=vec3(x=float(uv[k, 0]), y=float(uv[k, 1]), z=0.0),
                        angular=vec3(x=0.0, y=0.0, z=float(track.qdot[k, 2]))),
                    covariance=zeros36))))
            tf[k].append(stamped(
                header=header(stamp=stamp, frame_id=WORLD_FRAME), child_frame_id=chassis_frame,
                transform=transform(translation=vec3(x=px, y=py, z=pz),
                                    rotation=quat(x=qx, y=qy, z=qz, w=qw))))
            for i, wheel in enumerate(WHEEL_NAMES):
                wx, wy = params.wheel_positions[i]
                ww, wqx, wqy, wqz = wheels[k, i].tolist()
                tf[k].append(stamped(
                    header=header(stamp=stamp, frame_id=chassis_frame),
                    child_frame_id=f"{m}/{names.wheel_body(wheel)}",
                    transform=transform(translation=vec3(x=float(wx), y=float(wy), z=0.0),
                                        rotation=quat(x=wqx, y=wqy, z=wqz, w=ww))))
        topics += [(joint_state_topic(m), JOINT_STATE, joints),
                   (odometry_topic(m), ODOMETRY, odom)]
    topics.append((TF_TOPIC, TF_MESSAGE, [(ns, types[TF_MESSAGE](transforms=transforms))
                                          for ns, transforms in zip(times, tf, strict=True)]))
    layout = types["std_msgs/msg/MultiArrayLayout"](
        dim=[types["std_msgs/msg/MultiArrayDimension"](label="wheel", size=NUM_WHEELS,
                                                       stride=NUM_WHEELS)], data_offset=0)
    topics.append((TORQUE_TOPIC, FLOAT64_ARRAY,
                   [(ns, types[FLOAT64_ARRAY](layout=layout, data=tau.copy()))
                    for ns, tau in zip(times, tracks[0].tau, strict=True)]))
    return topics


def write_ros2_bag(folder: str | os.PathLike[str], tracks: Sequence[Track], *,
                   params: VehicleParams, rate_hz: float = 100.0,
                   name: str = "--ros2-bag") -> Path:
    """Write a finished comparison as a ROS 2 bag (module docstring) into ``folder``.

    Every track is resampled onto the MCAP file's times
    (:func:`~mecanum_mj.log.run.log_grid`); ``tracks[0]`` is the reference (its torques on
    ``/torques``).

    The bag is written in a hidden folder inside ``folder`` and its files are renamed into
    ``folder`` together when it is complete (:func:`~mecanum_mj.files.output_set`; within
    a run's set, when the run's files are); an interrupt or a failure leaves no bag and
    removes ``folder`` again if this call made it.

    Args:
      folder: The bag's folder: new, or an empty folder.
      tracks: One track per model, the reference first; names are topic names.
      params: The vehicle (wheel positions, the wheel radius as a planar model's height).
      rate_hz: Rate of the messages [Hz].
      name: The option naming ``folder``, for messages.

    Returns:
      The bag's folder.

    Raises:
      ParameterError: ``folder`` is a file or holds files, or cannot be made or written.
    """
    grid = log_grid(tracks, rate_hz)
    sampled = [resample(track, grid) for track in tracks]
    check_bag_folder(folder, name)
    store = get_typestore(STORE)
    topics = _messages(sampled, params, store.types)
    with output_set(), made_folder(folder, name) as out:
        staging = out / f".{secrets.token_hex(4)}.part"
        staging.mkdir()
        try:
            # rosbags names the storage file after the bag's folder: the final name.
            bag = staging / out.resolve().name
            writer = Writer(bag, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
            # zstd chunks inside the MCAP file (rosbag2's storage-level compression): an
            # eighth of the size on the tour (2.5 MB, not 21 MB), read by every MCAP reader.
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            # The MCAP file's run record (models, reference, steps, last time) as the bag's
            # custom data, each key prefixed with "mecanum_mj.".
            record = run_metadata(interrupted=False, steps=grid.size,
                                  t_last=float(grid[-1]), models=[t.name for t in tracks])
            for key, value in record.items():
                writer.set_custom_data(f"mecanum_mj.{key}", value)
            writer.open()
            try:
                connections = [(writer.add_connection(topic, msgtype, typestore=store),
                                msgtype, messages) for topic, msgtype, messages in topics]
                for k in range(grid.size):  # in time order, every topic at each step
                    for connection, msgtype, messages in connections:
                        ns, message = messages[k]
                        writer.write(connection, ns, store.serialize_cdr(message, msgtype))
            finally:
                writer.close()
            for path in sorted(bag.iterdir()):
                part = PartialFile(out / path.name)
                os.replace(path, part.temp)
                part.commit()
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return out


__all__ = ["BAG_VERSION", "FLOAT64_ARRAY", "JOINT_STATE", "ODOMETRY", "STORE", "TF_MESSAGE",
           "TF_TOPIC", "TORQUE_TOPIC", "WHEEL_JOINTS", "check_bag_folder", "joint_state_topic",
           "odometry_topic", "write_ros2_bag"]
