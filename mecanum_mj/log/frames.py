"""The frames of a run's MCAP file and the per-step messages that move them: ``/tf`` and
``/<model>/pose`` (their conventions: ``docs/mcap.md``)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame

from analytic.core.errors import SimulationError
from analytic.core.params import AXLE_SIGN, NUM_WHEELS, WHEEL_NAMES, VehicleParams
from mecanum_mj.log import wire
from mecanum_mj.log.layout import (
    PHI,
    PLANAR_STATE,
    PLANAR_WIDTH,
    POSE3D,
    ROW,
    THETA,
    WHEELS,
    XDOT,
    YDOT,
    X,
    Y,
)
from mecanum_mj.log.registry import ChannelRegistry

WORLD_FRAME = "world"
CHASSIS = "chassis"
WHEEL_FRAMES = tuple(f"wheel_{name}" for name in WHEEL_NAMES)
"""Frame suffixes of the four wheels, in the seed's order 1..4."""
FRAME_SUFFIXES = (CHASSIS, *WHEEL_FRAMES)

Write = Callable[[int, bytes], None]
"""Writes one message (channel id, payload) at the step being written."""


class ModelFrames:
    """The chassis and wheel frames of every model on ``/tf``, and each model's chassis pose
    on ``/<model>/pose``; the fixed parts of every transform are serialised once here
    (:mod:`mecanum_mj.log.wire`).

    Args:
      channels: The file's channels; the pose channels are registered on it.
      tf_channel: The ``/tf`` channel.
      models: Model names, the reference first.
      params: The vehicle (wheel positions; the wheel radius as a planar model's height).
    """

    def __init__(self, channels: ChannelRegistry, tf_channel: int, models: Sequence[str],
                 params: VehicleParams) -> None:
        self._models = tuple(models)
        self._tf_channel = tf_channel
        self._r = params.r
        self._wheel_xy = params.wheel_positions
        self._tf_names: list[tuple[bytes, ...]] = []
        for model in self._models:
            names = [wire.frame_names(WORLD_FRAME, f"{model}/{CHASSIS}")]
            names += [wire.frame_names(f"{model}/{CHASSIS}", f"{model}/{suffix}")
                      for suffix in WHEEL_FRAMES]
            self._tf_names.append(tuple(names))
        self._pose_channels = [channels.proto(f"/{m}/pose", PoseInFrame) for m in self._models]
        self.world = wire.string_field(2, WORLD_FRAME)
        """The ``frame_id`` field ``world`` of a PoseInFrame, serialised."""

    def write(self, write: Write, ns: int, t: float, rows: Sequence[tuple[float, ...]]
              ) -> list[tuple[float, ...]]:
        """Write every model's pose, then all frames on one ``/tf`` message.

        Args:
          write: Writes a message at this step.
          ns: The step's time [ns].
          t: The step's time [s], for messages.
          rows: One row per model (:data:`~mecanum_mj.log.layout.ROW`).

        Returns:
          Each model's state in the field order of ``/<model>/state``: the planar state,
          the robot-frame velocity (u, v), the chassis height and the wheels.

        Raises:
          SimulationError: a row is not finite (names the model, the fields and the time).
        """
        r = self._r
        sign = AXLE_SIGN
        wheel_xy = self._wheel_xy
        stamp = wire.timestamp_field(ns)
        pose_head = stamp + self.world
        transforms = []
        states = []
        for model, row, names, pose_channel in zip(self._models, rows, self._tf_names,
                                                   self._pose_channels, strict=True):
            total = sum(row)
            if total - total != 0.0:
                bad = [name for name, value in zip(ROW.columns, row, strict=False)
                       if not math.isfinite(value)]
                raise SimulationError(f"model {model!r} has non-finite {sorted(set(bad))} "
                                      f"at t = {t:.6g} s")
            theta = row[THETA]
            c, s = math.cos(theta), math.sin(theta)
            if len(row) > PLANAR_WIDTH:
                px, py, pz, qw, qx, qy, qz = row[POSE3D]
            else:
                px, py, pz = row[X], row[Y], r
                qw, qx, qy, qz = math.cos(0.5 * theta), 0.0, 0.0, math.sin(0.5 * theta)
            transforms.append(wire.frame_transform(stamp, names[0], px, py, pz, qx, qy, qz, qw))
            for i in range(NUM_WHEELS):
                half = 0.5 * row[PHI.start + i]
                wx, wy = wheel_xy[i]
                sh, ch = math.sin(half), math.cos(half)
                if sign[i] > 0:  # {W} x = +X_R: q_x(phi)
                    transforms.append(wire.frame_transform(stamp, names[i + 1], wx, wy, 0.0,
                                                           sh, 0.0, 0.0, ch))
                else:  # {W} x = -X_R: q_z(pi) q_x(phi)
                    transforms.append(wire.frame_transform(stamp, names[i + 1], wx, wy, 0.0,
                                                           0.0, sh, ch, 0.0))
            write(pose_channel, pose_head + wire.pose_field(px, py, pz, qx, qy, qz, qw))
            xdot, ydot = row[XDOT], row[YDOT]
            # Robot-frame velocity: (u, v) = R(theta) (xdot, ydot), R of Eq. (1).
            states.append((*row[PLANAR_STATE], c * xdot + s * ydot, -s * xdot + c * ydot, pz,
                           *row[WHEELS]))
        write(self._tf_channel, b"".join(transforms))
        return states


__all__ = ["CHASSIS", "FRAME_SUFFIXES", "WHEEL_FRAMES", "WORLD_FRAME", "ModelFrames"]
