"""MCAP logging of runs for Foxglove: the writer, its row layout and its wire encoding.

- :mod:`~mecanum_mj.log.writer`: :class:`McapRunWriter` and :func:`write_run`.
- :mod:`~mecanum_mj.log.layout`: the named layout of one model's row at one step.
- :mod:`~mecanum_mj.log.wire`: hand-written protobuf encoding of the per-step messages.
- :mod:`~mecanum_mj.log.images`: encoded camera images and their buffer.
- :mod:`~mecanum_mj.log.signals`: typed signal messages from named field lists.
- :mod:`~mecanum_mj.log.live`: the Foxglove WebSocket live view.
"""

from mecanum_mj.log.images import CameraView, ImageBuffer, ImageFormat, ImageRecord
from mecanum_mj.log.layout import ROW, RowLayout
from mecanum_mj.log.live import LiveOptions, LiveServer
from mecanum_mj.log.signals import Field, FieldKind, SignalSchema, SignalSeries
from mecanum_mj.log.writer import (
    CHASSIS,
    ENERGY_TOPIC,
    FRAME_SUFFIXES,
    LAYOUTS,
    PHASE_TOPIC,
    WHEEL_FRAMES,
    WORLD_FRAME,
    ChannelLayout,
    Compression,
    McapRunWriter,
    ModelState,
    params_metadata,
    versions_metadata,
    write_run,
)

__all__ = [
    "CHASSIS",
    "ENERGY_TOPIC",
    "FRAME_SUFFIXES",
    "LAYOUTS",
    "PHASE_TOPIC",
    "ROW",
    "WHEEL_FRAMES",
    "WORLD_FRAME",
    "CameraView",
    "ChannelLayout",
    "Compression",
    "Field",
    "FieldKind",
    "ImageBuffer",
    "ImageFormat",
    "ImageRecord",
    "LiveOptions",
    "LiveServer",
    "McapRunWriter",
    "ModelState",
    "RowLayout",
    "SignalSchema",
    "SignalSeries",
    "params_metadata",
    "versions_metadata",
    "write_run",
]
