"""The logs ``mecanum-mj fit`` reads: this project's run folders (any recorded model), CSV
files ``t,tau1..tau4,x,y,theta[,phidot1..phidot4]``, and ROS 2 bags (a folder with
``metadata.yaml`` and MCAP storage) or bare ``.mcap`` files holding
``sensor_msgs/msg/JointState`` and ``nav_msgs/msg/Odometry`` or
``geometry_msgs/msg/PoseStamped``, read with ``rosbags``."""

from __future__ import annotations

import csv
import dataclasses
import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS
from analytic.fit import RunData
from analytic.fit.data import GAP_FACTOR
from mecanum_mj.files import read_input
from mecanum_mj.log.ros2 import (
    JOINT_STATE,
    ODOMETRY,
    WHEEL_JOINTS,
    joint_state_topic,
    odometry_topic,
)
from mecanum_mj.outputs import RUN_ARRAYS, load_arrays

CSV_COLUMNS = ("t", "tau1", "tau2", "tau3", "tau4", "x", "y", "theta")
"""The columns a CSV log needs, in this order: time [s], wheel torques [N m], pose [m, m,
rad]."""

SPEED_COLUMNS = ("phidot1", "phidot2", "phidot3", "phidot4")
"""The optional wheel-speed columns after them [rad/s]."""


def read_csv_log(path: str | os.PathLike[str]) -> RunData:
    """A CSV log as a :class:`RunData` (named after the file).

    Raises:
      ParameterError: a missing column, a cell that is not a number or is empty (line and
        column named), a gap in time, or too few rows.
    """
    text = read_input(path, "DATA")
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise ParameterError("DATA", os.fspath(path), "is empty; a CSV log needs a header "
                             f"{','.join(CSV_COLUMNS)}[,{','.join(SPEED_COLUMNS)}]")
    header = [h.strip() for h in rows[0]]
    want = list(CSV_COLUMNS) + (list(SPEED_COLUMNS) if len(header) > len(CSV_COLUMNS) else [])
    if header != want:
        raise ParameterError("DATA", os.fspath(path), f"has the header {','.join(header)}; a "
                             f"CSV log needs {','.join(CSV_COLUMNS)}, optionally followed by "
                             f"{','.join(SPEED_COLUMNS)}")
    values = np.empty((len(rows) - 1, len(want)))
    for i, row in enumerate(rows[1:]):
        if len(row) != len(want):
            raise ParameterError("DATA", f"{path}:{i + 2}", f"has {len(row)} cells; every row "
                                 f"needs {len(want)} ({','.join(want)})")
        for j, cell in enumerate(row):
            try:
                values[i, j] = float(cell)
            except ValueError:
                raise ParameterError("DATA", f"{path}:{i + 2}", f"column {want[j]} holds "
                                     f"{cell!r}, not a number (a gap in the log?)") from None
    phidot = values[:, 8:12] if len(want) > len(CSV_COLUMNS) else None
    return RunData(name=Path(path).stem, t=values[:, 0], tau=values[:, 1:5], q=values[:, 5:8],
                   phidot=phidot)


def read_run_folder(path: str | os.PathLike[str], track: str) -> RunData:
    """The ``track`` model of a run folder's ``run.npz`` as a :class:`RunData` (named after
    the folder), with its wheel speeds and initial velocity.

    Raises:
      ParameterError: not a run folder, or it has no such track (the message lists them).
    """
    tracks, _, _, _, _ = load_arrays(path)
    if track not in tracks:
        raise ParameterError("--track", track, f"is not recorded in {path} (it holds "
                             f"{', '.join(tracks)})")
    tr = tracks[track]
    return RunData(name=Path(path).name, t=tr.t, tau=tr.tau, q=tr.q, phidot=tr.phidot,
                   qdot0=tr.qdot[0], qdot=tr.qdot)


POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_TYPES = (ODOMETRY, POSE_STAMPED)
"""The message types a bag's pose topic may have."""
BAG_METADATA = "metadata.yaml"
MCAP_SUFFIX = ".mcap"


@dataclasses.dataclass(frozen=True)
class BagTopics:
    """Where a ROS 2 bag keeps what a fit needs (the defaults: what ``--ros2-bag`` writes
    for the contact model, docs/ros2.md).

    Attributes:
      joints: Topic of the ``sensor_msgs/msg/JointState`` messages: ``effort`` the wheel
        torques [N m], ``velocity`` the wheel speeds [rad/s].
      pose: Topic of the ``nav_msgs/msg/Odometry`` or ``geometry_msgs/msg/PoseStamped``
        messages: the pose of G in the world frame (x, y and the yaw of the orientation).
      names: The four wheel joints, wheels 1..4 (docs/errata.md's numbering).
    """

    joints: str = joint_state_topic("contact")
    pose: str = odometry_topic("contact")
    names: tuple[str, ...] = WHEEL_JOINTS

    def __post_init__(self) -> None:
        if len(self.names) != NUM_WHEELS or len(set(self.names)) != NUM_WHEELS:
            raise ParameterError("--joints", " ".join(self.names),
                                 f"must name {NUM_WHEELS} different wheel joints, wheels 1..4")

    @classmethod
    def of_model(cls, model: str) -> BagTopics:
        """The topics ``--ros2-bag`` writes for ``model`` (``/<model>/joint_states``,
        ``/<model>/odom``)."""
        return cls(joints=joint_state_topic(model), pose=odometry_topic(model))


def is_bag(path: Path) -> bool:
    """Whether ``path`` is a ROS 2 bag folder or an MCAP file."""
    return (path.is_dir() and (path / BAG_METADATA).is_file()) or (
        path.suffix == MCAP_SUFFIX and not path.is_dir())


def _yaw(q: Any) -> float:
    """The yaw [rad] of a quaternion message about the world's z axis."""
    return float(np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y**2 + q.z**2)))


def _seconds(stamp: Any) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def _check_spacing(where: str, t: np.ndarray) -> None:
    """Refuse a pose stream with a gap (the rule of :class:`RunData` for the grid)."""
    step = np.diff(t)
    if t.size > 1 and np.any(step <= 0):
        bad = int(np.flatnonzero(step <= 0)[0]) + 1
        raise ParameterError(f"{where}[{bad}]", float(t[bad]), "stamps must increase strictly")
    if t.size > 2 and np.any(step > GAP_FACTOR * np.median(step)):
        bad = int(np.flatnonzero(step > GAP_FACTOR * np.median(step))[0])
        raise ParameterError(f"{where}[{bad + 1}]", float(t[bad + 1]),
                             f"a gap of {step[bad]:g} s after {t[bad]:g} s; messages must "
                             "be evenly spaced")


def read_bag_log(path: str | os.PathLike[str], topics: BagTopics = BagTopics()) -> RunData:
    """A ROS 2 bag or MCAP file as a :class:`RunData` (named after it).

    The torques and wheel speeds are the JointState ``effort`` and ``velocity`` of
    ``topics.names`` (in that order, wheels 1..4) at the messages' header stamps; the pose
    (x, y, yaw) is interpolated linearly onto those stamps (yaw unwrapped first), within
    the span both topics cover; the grid then goes through :class:`RunData`'s checks as a
    CSV log's does (evenly spaced, no gap, enough samples). From an Odometry topic the
    initial and measured velocities are its twist turned into {I}
    (xdot, ydot) = R(theta)^T (u, v) (Eq. 1; ``mecanum_mj.log.poses.body_velocity``);
    from PoseStamped the run starts at rest.

    Raises:
      ParameterError: not a readable bag, a topic missing or of another type (the bag's
        topics of the right type named), a joint missing from the JointState messages,
        a gap, or too few samples.
    """
    p = Path(path)
    try:
        with AnyReader([p]) as reader:
            by_topic = {c.topic: c for c in reader.connections}
            joints = _topic(p, by_topic, topics.joints, "--joint-topic", (JOINT_STATE,))
            pose = _topic(p, by_topic, topics.pose, "--pose-topic", POSE_TYPES)
            t_j: list[float] = []
            effort: list[np.ndarray] = []
            speed: list[np.ndarray] = []
            index: list[int] | None = None
            t_p: list[float] = []
            pose_rows: list[tuple[float, ...]] = []
            for connection, _, raw in reader.messages(connections=[joints, pose]):
                msg: Any = reader.deserialize(raw, connection.msgtype)
                if connection is joints:
                    if index is None:
                        index = _joint_index(p, topics, list(msg.name))
                    if len(msg.effort) != len(msg.name) or len(msg.velocity) != len(msg.name):
                        raise ParameterError("DATA", os.fspath(p), f"{topics.joints} at "
                                             f"{_seconds(msg.header.stamp):g} s lacks effort "
                                             "or velocity for its joints")
                    t_j.append(_seconds(msg.header.stamp))
                    effort.append(np.asarray(msg.effort, dtype=np.float64)[index])
                    speed.append(np.asarray(msg.velocity, dtype=np.float64)[index])
                else:
                    body = msg.pose.pose if connection.msgtype == ODOMETRY else msg.pose
                    twist = ((msg.twist.twist.linear.x, msg.twist.twist.linear.y,
                              msg.twist.twist.angular.z) if connection.msgtype == ODOMETRY
                             else (0.0, 0.0, 0.0))
                    t_p.append(_seconds(msg.header.stamp))
                    pose_rows.append((body.position.x, body.position.y,
                                      _yaw(body.orientation), *twist))
    except ParameterError:
        raise
    except Exception as exc:  # rosbags' reader errors have no common base
        raise ParameterError("DATA", os.fspath(p), "is not a readable ROS 2 bag or MCAP "
                             f"file ({type(exc).__name__}: {exc})") from None
    for topic, stamps in ((topics.joints, t_j), (topics.pose, t_p)):
        if len(stamps) < 2:
            raise ParameterError("DATA", os.fspath(p), f"has {len(stamps)} message(s) on "
                                 f"{topic}; a fit needs a trajectory")
    tp = np.asarray(t_p)
    _check_spacing(f"{p.name}: {topics.pose} stamp", tp)
    rows = np.asarray(pose_rows)
    rows[:, 2] = np.unwrap(rows[:, 2])
    tj = np.asarray(t_j)
    keep = (tj >= tp[0]) & (tj <= tp[-1])
    t = tj[keep]

    def on_grid(values: np.ndarray) -> np.ndarray:
        return np.column_stack([np.interp(t, tp, values[:, j])
                                for j in range(values.shape[1])])

    x, y, theta, u, v, r = on_grid(rows).T
    c, s = np.cos(theta), np.sin(theta)
    qdot = np.column_stack([c * u - s * v, s * u + c * v, r])
    odometry = pose.msgtype == ODOMETRY
    return RunData(name=p.stem if not p.is_dir() else p.name, t=t,
                   tau=np.asarray(effort)[keep], q=np.column_stack([x, y, theta]),
                   phidot=np.asarray(speed)[keep],
                   qdot0=qdot[0] if odometry and t.size else np.zeros(3),
                   qdot=qdot if odometry else None)


def _topic(path: Path, by_topic: dict[str, Any], topic: str, option: str,
           types: tuple[str, ...]) -> Any:
    connection = by_topic.get(topic)
    if connection is None or connection.msgtype not in types:
        found = sorted(t for t, c in by_topic.items() if c.msgtype in types)
        what = " or ".join(types)
        held = (f"its {what} topics: {', '.join(found)}" if found
                else f"it has no {what} topic")
        raise ParameterError(option, topic, f"is not a {what} topic of {path} ({held})")
    return connection


def _joint_index(path: Path, topics: BagTopics, names: list[str]) -> list[int]:
    missing = [n for n in topics.names if n not in names]
    if missing:
        raise ParameterError("--joints", missing[0], f"is not a joint of {topics.joints} in "
                             f"{path} (its joints: {', '.join(names)})")
    return [names.index(n) for n in topics.names]


def data_paths(paths: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The logs named by DATA arguments: files, run folders, bags, and the run folders or
    bags inside a folder that holds several (a ``modes`` output), in name order.

    Raises:
      ParameterError: a path that is none of these.
    """
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir() and not (p / RUN_ARRAYS).is_file() and not is_bag(p):
            inner = sorted(q for q in p.iterdir() if (q / RUN_ARRAYS).is_file() or is_bag(q))
            if not inner:
                raise ParameterError("DATA", os.fspath(p), f"is a folder without {RUN_ARRAYS} "
                                     f"or {BAG_METADATA}, or run folders or bags; give run "
                                     "folders, ROS 2 bags, MCAP files or CSV logs")
            out.extend(inner)
        else:
            out.append(p)
    return out


def read_logs(paths: Sequence[str | os.PathLike[str]], *, track: str = "contact",
              topics: BagTopics | None = None) -> list[RunData]:
    """Every log of DATA arguments (:func:`data_paths`): bags and MCAP files by
    :func:`read_bag_log` (``topics``, default those ``--ros2-bag`` writes for ``track``),
    run folders by :func:`read_run_folder`, other files as CSV logs
    (:func:`read_csv_log`)."""
    runs = []
    for p in data_paths(paths):
        if is_bag(p):
            runs.append(read_bag_log(p, topics or BagTopics.of_model(track)))
        else:
            runs.append(read_run_folder(p, track) if p.is_dir() else read_csv_log(p))
    return runs
