"""MCAP logging of runs for Foxglove: the writer, its row layout and its wire encoding.

- :mod:`~mecanum_mj.log.writer`: :class:`McapRunWriter`, the streaming writer of one file;
  :mod:`~mecanum_mj.log.stream`: :class:`RunLog`, a run at a chosen rate as its tracks
  grow; :mod:`~mecanum_mj.log.run`: :func:`write_run`, a finished run.
- :mod:`~mecanum_mj.log.frames`, :mod:`~mecanum_mj.log.scene`,
  :mod:`~mecanum_mj.log.channels`, :mod:`~mecanum_mj.log.metadata`: the file's frames and
  poses, its meshes, its per-step signals in either layout, its metadata records
  (:mod:`~mecanum_mj.log.registry` registers their channels).
- :mod:`~mecanum_mj.log.layout`: the named layout of one model's row at one step.
- :mod:`~mecanum_mj.log.wire`: hand-written protobuf encoding of the per-step messages.
- :mod:`~mecanum_mj.log.images`: encoded camera images and their buffer.
- :mod:`~mecanum_mj.log.signals`: typed signal messages from named field lists.
- :mod:`~mecanum_mj.log.live`: the Foxglove WebSocket live view.
- :mod:`~mecanum_mj.log.ros2`: :func:`write_ros2_bag`, a finished run as a ROS 2 bag;
  :mod:`~mecanum_mj.log.rrd`: :func:`write_rrd`, finished runs as a Rerun recording;
  :mod:`~mecanum_mj.log.poses`: a run's frames and signals as whole arrays, for both.
"""

from mecanum_mj.log.channels import LAYOUTS, ChannelLayout
from mecanum_mj.log.frames import CHASSIS, FRAME_SUFFIXES, WHEEL_FRAMES, WORLD_FRAME
from mecanum_mj.log.images import CameraView, ImageBuffer, ImageFormat, ImageRecord
from mecanum_mj.log.layout import ROW, RowLayout
from mecanum_mj.log.live import LiveOptions, LiveServer
from mecanum_mj.log.metadata import params_metadata, versions_metadata
from mecanum_mj.log.ros2 import write_ros2_bag
from mecanum_mj.log.rrd import FollowCamera, RrdRun, write_rrd
from mecanum_mj.log.run import log_grid, write_run
from mecanum_mj.log.signals import Field, FieldKind, SignalSchema, SignalSeries
from mecanum_mj.log.stream import RunLog
from mecanum_mj.log.writer import (
    ENERGY_TOPIC,
    PHASE_TOPIC,
    SCENE_TOPIC,
    Compression,
    McapRunWriter,
    ModelState,
)

__all__ = [
    "CHASSIS",
    "ENERGY_TOPIC",
    "FRAME_SUFFIXES",
    "LAYOUTS",
    "PHASE_TOPIC",
    "ROW",
    "SCENE_TOPIC",
    "WHEEL_FRAMES",
    "WORLD_FRAME",
    "CameraView",
    "ChannelLayout",
    "Compression",
    "Field",
    "FieldKind",
    "FollowCamera",
    "ImageBuffer",
    "ImageFormat",
    "ImageRecord",
    "LiveOptions",
    "LiveServer",
    "McapRunWriter",
    "ModelState",
    "RowLayout",
    "RrdRun",
    "RunLog",
    "SignalSchema",
    "SignalSeries",
    "log_grid",
    "params_metadata",
    "versions_metadata",
    "write_ros2_bag",
    "write_rrd",
    "write_run",
]
