"""The MCAP writer: one file per run, laid out for Foxglove (frames, meshes, poses, signals).

Channels (``t`` is simulated time; log times are ``round(t * 1e9)`` ns):

- ``/tf`` (``foxglove.FrameTransforms``): ``world -> <model>/chassis`` for every model and
  ``<model>/chassis -> <model>/wheel_<name>`` for the four wheels. The chassis frame sits at
  G: at height r above the floor and turned by theta about Z for a planar model, or at the
  full 3-D pose of the contact model. A wheel frame is the wheel frame {W} of
  :mod:`mecanum_mj.model.geometry` (x along the outward axle, z up) at the wheel centre
  (+-a, +-b, 0), turned by phi_i about its x axis, so positive phi is clockwise looking
  outward (README, conventions). The outward axle is +X_R on wheels 1 and 4, where
  q_i = (cos(phi_i / 2), sin(phi_i / 2), 0, 0) (w, x, y, z), and -X_R on wheels 2 and 3,
  where {W} is also turned half a turn about Z: q_i = q_z(pi) q_x(phi_i)
  = (0, 0, sin(phi_i / 2), cos(phi_i / 2)).
- ``/scene`` (``foxglove.SceneUpdate``): the meshes, written once at the first step, one
  entity per model and frame, ``frame_locked`` and with zero lifetime so they follow their
  frames and stay until replaced; the player's backfill of the latest message per topic
  brings them back after a seek. The contact model (the reference) is drawn solid, every
  other model as a translucent ghost.
- ``/<model>/pose`` (``foxglove.PoseInFrame``): the chassis pose in ``world``.
- ``/<model>/state`` (``mecanum_mj.ModelState``, protobuf built from a field list by
  :mod:`mecanum_mj.log.signals`): pose, inertial and robot-frame velocities, wheel
  angles, speeds and torques.
- ``/torques`` (``mecanum_mj.WheelTorques``): the reference model's applied wheel torques.
- ``/errors`` (``mecanum_mj.PoseErrors``): for each other model, pose errors against the
  reference, then any extra error signals.
- ``/scenario/phase`` (``mecanum_mj.ScenarioPhase``): the scenario's phase (the tour's
  leg), one message each time it changes.
- further typed signals through :meth:`McapRunWriter.signal_channel`.
- with a desired path (closed-loop tracking, ``reference=``): ``/reference``
  (``foxglove.PoseInFrame``), the desired pose in ``world`` at each step (at height r, as a
  planar model), and the whole path drawn in ``/scene`` as a line strip on the floor
  (entity ``reference/path`` in ``world``).
- any image topic (``foxglove.CompressedImage``) through :meth:`McapRunWriter.add_image`;
  with the camera's pose, its frame ``world -> <camera>`` on ``/tf`` and a
  ``foxglove.CameraCalibration`` on ``<topic>/calibration`` at each image.

With ``layout=ChannelLayout.COMBINED`` the three signal kinds above become one JSON ``/state``
message (``jsonschema``, Draft 2020-12) per
step, ``{"<model>": {...}, ..., "torques": {...}, "errors": {...}}`` with the same fields
(plot ``/state.contact.x``, ``/state.errors.lin_shih_dpos``): 1 + models + 1 messages per
step instead of 1 + 2 models + 2. Every channel is written at the full logging rate.

Metadata records (all str -> str): ``params`` (the :class:`VehicleParams` fields),
``scenario`` (what the caller gives), ``versions`` (package versions) and, at the end,
``run`` (``status`` ``complete`` or ``interrupted``, step count, last time).
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import itertools
import json
import math
import os
import re
import types
from collections.abc import Mapping, Sequence
from typing import IO, Any

import numpy as np
import numpy.typing as npt
import trimesh
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.writer import CompressionType, IndexType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from analytic.core.bounds import check_samples
from analytic.core.errors import ParameterError, SimulationError
from analytic.core.params import AXLE_SIGN, NUM_WHEELS, WHEEL_NAMES, VehicleParams
from mecanum_mj import style
from mecanum_mj.files import PartialFile
from mecanum_mj.lifecycle import deferred_signals
from mecanum_mj.log import wire
from mecanum_mj.log.images import CameraView, ImageFormat, ImageRecord
from mecanum_mj.log.layout import (
    PHI,
    PLANAR_STATE,
    PLANAR_WIDTH,
    POSE3D,
    ROW,
    TAU,
    THETA,
    THETADOT,
    WHEELS,
    XDOT,
    YDOT,
    X,
    Y,
)
from mecanum_mj.log.live import LiveServer
from mecanum_mj.log.signals import Field, FieldKind, SignalEncoder, SignalSchema, SignalSeries
from mecanum_mj.provenance import provenance
from mecanum_mj.records import Track, resample

WORLD_FRAME = "world"
CHASSIS = "chassis"
WHEEL_FRAMES = tuple(f"wheel_{name}" for name in WHEEL_NAMES)
"""Frame suffixes of the four wheels, in the seed's order 1..4."""
FRAME_SUFFIXES = (CHASSIS, *WHEEL_FRAMES)
REFERENCE_LINE_WIDTH = 0.01
"""Width of the desired path's line in ``/scene`` [m]."""
REFERENCE_LINE_HEIGHT = 0.001
"""Height of that line above the floor [m]: on it, without z-fighting."""
ENERGY_TOPIC = "/contact/energy"
"""Topic of the contact model's energy books, cumulative from t = 0 (``mecanum_mj.outputs``
writes it as a :class:`~mecanum_mj.log.signals.SignalSeries`)."""
PHASE_TOPIC = "/scenario/phase"
"""Topic of the scenario's phase (the tour's leg), one message when it changes."""
PHASE_SCHEMA = SignalSchema("ScenarioPhase", (Field("name", "The phase (the tour's leg)",
                                                    FieldKind.STRING),))


class ChannelLayout(enum.StrEnum):
    """Channel layout of the per-step signals."""

    PER_MODEL = "per_model"
    """One typed (protobuf) ``/<model>/state`` channel per model, plus ``/torques`` and
    ``/errors``."""
    COMBINED = "combined"
    """One nested JSON ``/state`` channel."""


class Compression(enum.StrEnum):
    """Chunk compression of the MCAP file."""

    ZSTD = "zstd"
    LZ4 = "lz4"


LAYOUTS = tuple(ChannelLayout)
"""Channel layouts of the per-step signals (:class:`ChannelLayout`)."""
_COMPRESSION = {Compression.LZ4: CompressionType.LZ4, Compression.ZSTD: CompressionType.ZSTD}
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_STATE_FIELDS: tuple[tuple[str, str], ...] = (
    ("x", "x of G in {I} [m]"),
    ("y", "y of G in {I} [m]"),
    ("theta", "Yaw of {R} in {I}, counter-clockwise from above, continuous [rad]"),
    ("xdot", "Velocity of G along X_I [m/s]"),
    ("ydot", "Velocity of G along Y_I [m/s]"),
    ("thetadot", "Yaw rate [rad/s]"),
    ("u", "Velocity of G along X_R (right) [m/s]"),
    ("v", "Velocity of G along Y_R (forward) [m/s]"),
    ("z", "Height of the chassis frame above the floor [m]"),
    *((f"phi_{w}", f"Angle of wheel {w}, clockwise looking outward [rad]") for w in WHEEL_NAMES),
    *((f"phidot_{w}", f"Speed of wheel {w}, clockwise looking outward [rad/s]")
      for w in WHEEL_NAMES),
    *((f"tau_{w}", f"Torque on wheel {w}, clockwise looking outward [N m]") for w in WHEEL_NAMES),
)
_ERROR_FIELDS: tuple[tuple[str, str], ...] = (
    ("dx", "x minus the reference's x [m]"),
    ("dy", "y minus the reference's y [m]"),
    ("dpos", "Distance from the reference's G [m]"),
    ("dtheta", "Heading minus the reference's heading, not wrapped [rad]"),
    ("dthetadot", "Yaw rate minus the reference's yaw rate [rad/s]"),
)


@dataclasses.dataclass(frozen=True, slots=True)
class ModelState:
    """One model's state at one recorded step.

    Attributes:
      q: (x [m], y [m], theta [rad]) of G in {I}, shape (3,).
      qdot: (xdot, ydot [m/s], thetadot [rad/s]), shape (3,).
      phi: Wheel angles, shape (4,) [rad].
      phidot: Wheel speeds, shape (4,) [rad/s].
      tau: Wheel torques, shape (4,) [N m].
      pos: Full 3-D position of G, shape (3,) [m], or None for a planar model (z = r).
      quat: Full chassis orientation (w, x, y, z), shape (4,), or None (yaw only).
    """

    q: Sequence[float]
    qdot: Sequence[float]
    phi: Sequence[float]
    phidot: Sequence[float]
    tau: Sequence[float]
    pos: Sequence[float] | None = None
    quat: Sequence[float] | None = None

    def __post_init__(self) -> None:
        for field, width in (("q", 3), ("qdot", 3), ("phi", NUM_WHEELS),
                             ("phidot", NUM_WHEELS), ("tau", NUM_WHEELS), ("pos", 3),
                             ("quat", 4)):
            value = getattr(self, field)
            if value is not None and len(value) != width:
                raise ParameterError(field, value, f"needs {width} numbers")


def versions_metadata() -> dict[str, str]:
    """The MCAP ``versions`` record: :func:`mecanum_mj.provenance.provenance` as str -> str
    (package versions by name, ``git_commit``, ``python``, ``platform``)."""
    record = provenance()
    return {**record["versions"], "git_commit": record["git_commit"] or "none",
            "python": record["python"], "platform": record["platform"]}


def params_metadata(params: VehicleParams) -> dict[str, str]:
    """The fields of ``params`` as a str -> str mapping (``repr`` of each value)."""
    return {f.name: repr(getattr(params, f.name)) for f in dataclasses.fields(params)}


JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema draft every ``jsonschema`` channel's schema declares."""


def _json_schema_object(title: str, fields: Sequence[tuple[str, str]]) -> dict[str, Any]:
    return {
        "title": title,
        "type": "object",
        "properties": {name: {"type": "number", "description": desc} for name, desc in fields},
        "required": [name for name, _ in fields],
        "additionalProperties": False,
    }


def _json_template(names: Sequence[str]) -> str:
    """A %-format string writing ``names`` as a JSON object of numbers, 10 significant
    digits (1e-10 relative: far below what a plot resolves, and half the formatting cost of
    the 17 digits that round-trip a float64)."""
    return "{" + ",".join(f'"{name}":%.10g' for name in names) + "}"


def _set_time(stamp: Any, ns: int) -> None:
    stamp.seconds, stamp.nanos = divmod(ns, 1_000_000_000)


class McapRunWriter:
    """Streaming writer of one run's MCAP file (a context manager).

    The file is written to ``path + ".part"`` and renamed to ``path`` when the ``with``
    block ends cleanly. On ``KeyboardInterrupt`` the file is finished as a valid MCAP of
    the steps written so far, its ``run`` metadata says ``interrupted``, it is renamed to
    ``path`` and the interrupt propagates. On any other exception the part file is removed.

    Args:
      path: Output file, must end in ``.mcap``.
      models: Model names, e.g. ``("contact", "lin_shih", "corrected")``; the first is the
        reference (drawn solid, errors measured against it). Letters, digits and ``_``.
      params: The vehicle (wheel positions, wheel radius as a planar model's height).
      meshes: Frame suffix (``"chassis"`` or ``"wheel_<name>"``) -> mesh in that frame's
        coordinates [m]: {R} at G for the chassis, the wheel frame {W} of
        :mod:`mecanum_mj.model.geometry` for a wheel (x along the outward axle). Drawn for
        every model. None or empty: no ``/scene``.
      metadata: The scenario, str -> str, stored as the ``scenario`` metadata record.
      extra_errors: Names -> unit of further error signals given to :meth:`write_step`,
        written to ``/errors`` next to the pose errors.
      chunk_size: Chunk size [bytes] before compression.
      compression: Chunk compression (:class:`Compression` or its value): zstd (default)
        or lz4 (also read by Foxglove; no faster to write for these files, and larger).
      layout: Channel layout (:class:`ChannelLayout` or its value): ``per_model``
        (default): ``/<model>/state``, ``/torques`` and ``/errors``; ``combined``: one
        ``/state`` message per step holding them all as nested objects (see the module
        docstring), half the messages per step.
      reference: A desired path's poses (x, y, theta), shape (N, 3), drawn in ``/scene``;
        with it, :meth:`write_step` takes the desired pose of each step for
        ``/reference``. None: neither.
      live: Also serve every channel and message to the Foxglove app through this server
        (:mod:`mecanum_mj.log.live`), paced at its speed.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        models: Sequence[str],
        params: VehicleParams,
        meshes: Mapping[str, trimesh.Trimesh] | None = None,
        metadata: Mapping[str, str] | None = None,
        extra_errors: Mapping[str, str] | None = None,
        chunk_size: int = 1 << 20,
        compression: Compression | str = Compression.ZSTD,
        layout: ChannelLayout | str = ChannelLayout.PER_MODEL,
        reference: npt.ArrayLike | None = None,
        live: LiveServer | None = None,
    ) -> None:
        self.path = os.fspath(path)
        if not self.path.endswith(".mcap"):
            raise ParameterError("path", self.path, "must end in '.mcap'")
        self.models = tuple(models)
        if not self.models:
            raise ParameterError("models", models, "needs at least one model name")
        for name in self.models:
            if not isinstance(name, str) or not _NAME.match(name):
                raise ParameterError("models", name, "names are a letter then letters, "
                                     "digits or '_'")
        if len(set(self.models)) != len(self.models):
            raise ParameterError("models", self.models, "names must be unique")
        if not isinstance(params, VehicleParams):
            raise ParameterError("params", params, "must be a VehicleParams")
        meshes = dict(meshes or {})
        for key in meshes:
            if key not in FRAME_SUFFIXES:
                raise ParameterError("meshes", key, f"keys must be among {FRAME_SUFFIXES}")
        scenario = dict(metadata or {})
        for key, value in scenario.items():
            if not isinstance(key, str) or not isinstance(value, str):
                raise ParameterError("metadata", (key, value), "must map str to str")
        self._extra = dict(extra_errors or {})
        for key, unit in self._extra.items():
            if not isinstance(key, str) or not _NAME.match(key) or not isinstance(unit, str):
                raise ParameterError("extra_errors", (key, unit),
                                     "must map identifier-like names to unit strings")
        if compression not in tuple(Compression):
            raise ParameterError("compression", compression,
                                 f"must be one of {sorted(c.value for c in Compression)}")
        if layout not in LAYOUTS:
            raise ParameterError("layout", layout,
                                 f"must be one of {[c.value for c in ChannelLayout]}")
        self.layout = ChannelLayout(layout)
        if not (isinstance(chunk_size, int) and chunk_size > 0):
            raise ParameterError("chunk_size", chunk_size, "must be an integer > 0 [bytes]")

        self.params = params
        self.reference = self.models[0]
        self.steps = 0
        self.t_last = math.nan
        self._r = params.r
        self._wheel_xy = params.wheel_positions
        self._meshes = meshes
        self._reference_path = None
        if reference is not None:
            ref = np.asarray(reference, dtype=float)
            if ref.ndim != 2 or ref.shape[1] != 3 or ref.shape[0] < 1 \
                    or not np.all(np.isfinite(ref)):
                raise ParameterError("reference", ref.shape, "must be finite poses (N, 3)")
            self._reference_path = ref
        self._scene_written = False
        self._closed = False

        self._part = PartialFile(self.path, temp=self.path + ".part")
        self._stream: IO[bytes] = open(self._part.temp, "wb")  # closed in finish or _discard
        try:
            # No attachment index: this file holds no attachments, and an empty index group
            # would leave a summary offset pointing at nothing.
            mcap_writer = Writer(self._stream, chunk_size=chunk_size,
                                 compression=_COMPRESSION[Compression(compression)],
                                 index_types=IndexType.CHUNK | IndexType.MESSAGE
                                 | IndexType.METADATA)
            self._writer: Any = mcap_writer if live is None else live.tee(mcap_writer)
            self._writer.start(profile="", library="mecanum-mj")
            self._proto_schemas: dict[str, int] = {}
            self._setup_channels()
            self._writer.add_metadata("params", params_metadata(params))
            self._writer.add_metadata("scenario", scenario)
            self._writer.add_metadata("versions", versions_metadata())
        except BaseException:
            self._discard()
            raise

    # -- set-up -------------------------------------------------------------------------

    def _proto_channel(self, topic: str, message_class: Any) -> int:
        name = message_class.DESCRIPTOR.full_name
        if name not in self._proto_schemas:
            self._proto_schemas[name] = self._writer.register_schema(
                name=name, encoding="protobuf",
                data=build_file_descriptor_set(message_class).SerializeToString())
        return self._writer.register_channel(topic=topic, message_encoding="protobuf",
                                             schema_id=self._proto_schemas[name])

    def signal_channel(self, topic: str, schema: SignalSchema) -> int:
        """Register a typed signal channel (:mod:`mecanum_mj.log.signals`) and return its id,
        for :meth:`write_signal`; one schema record per message name."""
        if schema.full_name not in self._proto_schemas:
            self._proto_schemas[schema.full_name] = self._writer.register_schema(
                name=schema.full_name, encoding="protobuf", data=schema.file_descriptor_set())
        channel = self._writer.register_channel(topic=topic, message_encoding="protobuf",
                                                schema_id=self._proto_schemas[schema.full_name])
        self._signal_encoders[channel] = schema.encoder()
        self._signal_counts[channel] = 0
        return channel

    def write_signal(self, channel: int, t: float, values: Sequence[float | str]) -> None:
        """Log one message of a :meth:`signal_channel` at time ``t`` [s]: ``values`` in the
        schema's field order."""
        if self._closed:
            raise ParameterError("write_signal", "closed writer", "the file is finished")
        ns = round(t * 1e9)
        self._signal_counts[channel] += 1
        self._writer.add_message(channel, ns, self._signal_encoders[channel].encode(values),
                                 ns, self._signal_counts[channel])

    def _setup_channels(self) -> None:
        self._tf_channel = self._proto_channel("/tf", FrameTransforms)
        self._scene_channel = (self._proto_channel("/scene", SceneUpdate)
                               if self._meshes or self._reference_path is not None else 0)
        self._reference_channel = (self._proto_channel("/reference", PoseInFrame)
                                   if self._reference_path is not None else 0)
        self._image_channels: dict[str, int] = {}
        self._image_counts: dict[str, int] = {}
        self._image = CompressedImage()
        self._signal_encoders: dict[int, SignalEncoder] = {}
        self._signal_counts: dict[int, int] = {}

        # /tf and /pose are encoded by hand (:mod:`mecanum_mj.log.wire`): the fixed
        # parts of every transform are serialised once here.
        self._tf_names: list[tuple[bytes, ...]] = []
        for model in self.models:
            names = [wire.frame_names(WORLD_FRAME, f"{model}/{CHASSIS}")]
            names += [wire.frame_names(f"{model}/{CHASSIS}", f"{model}/{suffix}")
                      for suffix in WHEEL_FRAMES]
            self._tf_names.append(tuple(names))
        self._pose_channels = [self._proto_channel(f"/{m}/pose", PoseInFrame)
                               for m in self.models]
        self._world = wire.string_field(2, WORLD_FRAME)

        torque_fields = [(f"tau_{w}", f"Torque on wheel {w} of the reference model "
                          "(clockwise looking outward) [N m]") for w in WHEEL_NAMES]
        error_fields = [(f"{m}_{name}", f"{m}: {desc}") for m in self.models[1:]
                        for name, desc in _ERROR_FIELDS]
        taken = {name for name, _ in error_fields}
        for name in self._extra:
            if name in taken:
                raise ParameterError("extra_errors", name, "the writer already logs this "
                                     f"pose error; extra names must avoid {sorted(taken)}")
        error_fields += [(name, f"[{unit}]") for name, unit in self._extra.items()]
        self._phase_channel = self.signal_channel(PHASE_TOPIC, PHASE_SCHEMA)
        self._phase_last = ""
        if self.layout is ChannelLayout.COMBINED:
            groups: list[tuple[str, str, Sequence[tuple[str, str]]]] = [
                (m, "mecanum_mj.ModelState", _STATE_FIELDS) for m in self.models]
            groups.append(("torques", "mecanum_mj.WheelTorques", torque_fields))
            if error_fields:
                groups.append(("errors", "mecanum_mj.PoseErrors", error_fields))
            keys = [g[0] for g in groups]
            if len(set(keys)) != len(keys):
                raise ParameterError("models", self.models, "the combined layout reserves "
                                     "the names 'torques' and 'errors'")
            schema = {"$schema": JSON_SCHEMA_DIALECT, "title": "mecanum_mj.RunState",
                      "type": "object",
                      "properties": {key: _json_schema_object(title, fields)
                                     for key, title, fields in groups},
                      "required": keys, "additionalProperties": False}
            self._combined_channel = self._writer.register_channel(
                topic="/state", message_encoding="json",
                schema_id=self._writer.register_schema(name="mecanum_mj.RunState",
                                                       encoding="jsonschema",
                                                       data=json.dumps(schema).encode()))
            self._combined_template = "{" + ",".join(
                f'"{key}":{_json_template([n for n, _ in fields])}'
                for key, _, fields in groups) + "}"
            self._state_channels: list[int] = []
            self._torque_channel = self._error_channel = 0
            return
        state = SignalSchema.numbers("ModelState", _STATE_FIELDS)
        self._state_channels = [self.signal_channel(f"/{m}/state", state) for m in self.models]
        self._torque_channel = self.signal_channel(
            "/torques", SignalSchema.numbers("WheelTorques", torque_fields))
        self._error_channel = (self.signal_channel(
            "/errors", SignalSchema.numbers("PoseErrors", error_fields))
            if error_fields else 0)

    def _scene(self, ns: int) -> bytes:
        """The meshes of every model, each mesh converted to a primitive once."""
        prims = {key: wire.triangles(mesh) for key, mesh in self._meshes.items()}
        colors = style.model_colors(self.models)
        update = SceneUpdate()
        for index, model in enumerate(self.models):
            for key, prim in prims.items():
                entity = update.entities.add()
                _set_time(entity.timestamp, ns)
                entity.frame_id = f"{model}/{key}"
                entity.id = f"{model}/{key}"
                entity.frame_locked = True
                tri = entity.triangles.add()
                tri.CopyFrom(prim)
                if index == 0:
                    rgba = style.SOLID_CHASSIS if key == CHASSIS else style.SOLID_WHEEL
                else:
                    rgba = (*colors[model], style.GHOST_ALPHA)
                tri.color.r, tri.color.g, tri.color.b, tri.color.a = rgba
        if self._reference_path is not None:
            entity = update.entities.add()
            _set_time(entity.timestamp, ns)
            entity.frame_id = WORLD_FRAME
            entity.id = "reference/path"
            line = entity.lines.add()
            line.type = line.LINE_STRIP
            line.thickness = REFERENCE_LINE_WIDTH
            line.pose.orientation.w = 1.0
            for x, y, _ in self._reference_path.tolist():
                point = line.points.add()
                point.x, point.y, point.z = x, y, REFERENCE_LINE_HEIGHT
            line.color.r, line.color.g, line.color.b, line.color.a = style.REFERENCE_LINE
        return update.SerializeToString()

    # -- per step -----------------------------------------------------------------------

    def _write_rows(self, t: float, rows: Sequence[tuple[float, ...]],
                    extra: Sequence[float] = (), phase: str | None = None,
                    reference: Sequence[float] | None = None) -> None:
        """Write one step: one row per model, laid out as :data:`~mecanum_mj.log.layout.ROW`
        (a planar model's row without pos and quat), and the scenario's phase on
        :data:`PHASE_TOPIC` when it changes."""
        if self._closed:
            raise ParameterError("write_step", "closed writer", "the file is finished")
        if not math.isfinite(t) or t < 0 or (self.steps and t <= self.t_last):
            raise ParameterError("t", t, "must be finite, >= 0 and > the last step's time "
                                 f"{self.t_last} [s]")
        ns = round(t * 1e9)
        seq = self.steps + 1
        add = self._writer.add_message

        def write(channel: int, ns: int, data: bytes, _: int) -> None:
            add(channel, ns, data, ns, seq)

        if not self._scene_written:
            self._scene_written = True
            if self._scene_channel:
                write(self._scene_channel, ns, self._scene(ns), ns)
        r = self._r
        if self._reference_channel:
            if reference is None:
                raise ParameterError("reference", None, "give the desired pose of every step")
            half = 0.5 * reference[2]
            write(self._reference_channel, ns, wire.timestamp_field(ns) + self._world
                  + wire.pose_field(reference[0], reference[1], r, 0.0, 0.0, math.sin(half),
                                    math.cos(half)), ns)
        sign = AXLE_SIGN
        wheel_xy = self._wheel_xy
        stamp = wire.timestamp_field(ns)
        pose_head = stamp + self._world
        transforms = []
        states = []
        for model, row, names, pose_channel in zip(self.models, rows, self._tf_names,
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
            write(pose_channel, ns, pose_head + wire.pose_field(px, py, pz, qx, qy, qz, qw), ns)
            xdot, ydot = row[XDOT], row[YDOT]
            # Robot-frame velocity: (u, v) = R(theta) (xdot, ydot), R of Eq. (1).
            states.append((*row[PLANAR_STATE], c * xdot + s * ydot, -s * xdot + c * ydot, pz,
                           *row[WHEELS]))
        write(self._tf_channel, ns, b"".join(transforms), ns)
        ref = rows[0]
        errors: list[float] = []
        for row in rows[1:]:
            dx, dy = row[X] - ref[X], row[Y] - ref[Y]
            errors += (dx, dy, math.hypot(dx, dy), row[THETA] - ref[THETA],
                       row[THETADOT] - ref[THETADOT])
        errors += extra
        if self.layout is ChannelLayout.COMBINED:
            values: list[float] = []
            for state in states:
                values += state
            values += ref[TAU]
            values += errors
            write(self._combined_channel, ns,
                  (self._combined_template % tuple(values)).encode(), ns)
        else:
            encoders = self._signal_encoders
            for channel, state in zip(self._state_channels, states, strict=True):
                write(channel, ns, encoders[channel].encode(state), ns)
            write(self._torque_channel, ns, encoders[self._torque_channel].encode(ref[TAU]), ns)
            if self._error_channel:
                write(self._error_channel, ns,
                      encoders[self._error_channel].encode(errors), ns)
        if phase is not None and phase != self._phase_last:
            self._phase_last = phase
            write(self._phase_channel, ns, self._signal_encoders[self._phase_channel].encode(
                (phase,)), ns)
        self.steps += 1
        self.t_last = t

    def write_step(self, t: float, states: Mapping[str, ModelState],
                   errors: Mapping[str, float] | None = None, *,
                   phase: str | None = None,
                   reference: Sequence[float] | None = None) -> None:
        """Record every model at time ``t`` [s] (strictly increasing across calls).

        Args:
          t: Simulated time [s].
          states: Model name -> state, one for each of ``models``.
          errors: Values of the ``extra_errors`` signals, if any were declared.
          phase: The scenario's phase at ``t`` (the tour's leg), logged when it changes.
          reference: The desired pose (x, y, theta) at ``t``, when the writer has a
            ``reference`` path.

        Raises:
          ParameterError: a model is missing or unknown, an error signal is missing, or
            ``t`` does not increase.
          SimulationError: a state is not finite (says which model, field and time).
        """
        if set(states) != set(self.models):
            raise ParameterError("states", sorted(states), f"needs exactly {self.models}")
        errors = errors or {}
        if set(errors) != set(self._extra):
            raise ParameterError("errors", sorted(errors), f"needs exactly {sorted(self._extra)}")
        rows = []
        for model in self.models:
            try:
                rows.append(ROW.row(states[model]))
            except ValueError:
                raise ParameterError("states", model, "give both pos and quat, or neither"
                                     ) from None
        self._write_rows(float(t), rows, [float(errors[k]) for k in self._extra], phase,
                         reference)

    def add_image(self, t: float, data: bytes, format: str, *, topic: str = "/camera/image",
                  frame_id: str = "camera", camera: CameraView | None = None) -> None:
        """Log one rendered frame as ``foxglove.CompressedImage``; with ``camera``, also the
        camera frame ``world -> frame_id`` on ``/tf`` and a ``foxglove.CameraCalibration``
        on ``<topic>/calibration``, so the image can be placed in 3-D.

        Args:
          t: Simulated time of the frame [s].
          data: The encoded image.
          format: An :class:`ImageFormat` or its value (checked against the data's
            signature).
          topic: Channel, one per camera.
          frame_id: The camera's frame.
          camera: The camera's pose and intrinsics at ``t``, if known.
        """
        kind = ImageFormat.parse(format)
        if not isinstance(data, bytes | bytearray) or not bytes(data[:8]).startswith(
                kind.signature):
            raise ParameterError("data", bytes(data[:8]), f"is not {kind.value} data")
        if not math.isfinite(t) or t < 0:
            raise ParameterError("t", t, "must be a finite time >= 0 [s]")
        if self._closed:
            raise ParameterError("add_image", "closed writer", "the file is finished")
        if topic not in self._image_channels:
            if not topic.startswith("/"):
                raise ParameterError("topic", topic, "must start with '/'")
            self._image_channels[topic] = self._proto_channel(topic, CompressedImage)
        ns = round(t * 1e9)
        self._image_counts[topic] = self._image_counts.get(topic, 0) + 1
        image = self._image
        _set_time(image.timestamp, ns)
        image.frame_id, image.format, image.data = frame_id, kind.value, bytes(data)
        self._writer.add_message(self._image_channels[topic], ns, image.SerializeToString(), ns,
                                 self._image_counts[topic])
        if camera is not None:
            self._add_camera(ns, topic, frame_id, camera, self._image_counts[topic])

    def _add_camera(self, ns: int, topic: str, frame_id: str, camera: CameraView,
                    seq: int) -> None:
        px, py, pz = (float(v) for v in camera.position)
        qw, qx, qy, qz = (float(v) for v in camera.orientation)
        stamp = wire.timestamp_field(ns)
        self._writer.add_message(self._tf_channel, ns, wire.frame_transform(
            stamp, wire.frame_names(WORLD_FRAME, frame_id), px, py, pz, qx, qy, qz, qw), ns, 0)
        calib_topic = f"{topic}/calibration"
        if calib_topic not in self._image_channels:
            self._image_channels[calib_topic] = self._proto_channel(calib_topic,
                                                                    CameraCalibration)
        fx, fy, cx, cy = camera.intrinsics()
        calib = CameraCalibration(frame_id=frame_id, width=camera.width, height=camera.height,
                                  distortion_model="plumb_bob", D=[0.0] * 5,
                                  K=[fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
                                  R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                                  P=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0])
        _set_time(calib.timestamp, ns)
        self._writer.add_message(self._image_channels[calib_topic], ns,
                                 calib.SerializeToString(), ns, seq)

    # -- ending -------------------------------------------------------------------------

    def finish(self, *, interrupted: bool = False) -> None:
        """Write the ``run`` metadata, summary and index, and rename the part file.

        Signals are held back until the file is complete and renamed
        (:func:`mecanum_mj.lifecycle.deferred_signals`), so an interrupt never leaves a
        truncated chunk; if finishing fails (a full disk), the part file is removed and the
        error propagates: the file is complete or absent.
        """
        if self._closed:
            return
        with deferred_signals():
            try:
                if not self._scene_written and self._scene_channel:
                    self._scene_written = True
                    self._writer.add_message(self._scene_channel, 0, self._scene(0), 0, 1)
                self._writer.add_metadata("run", {
                    "status": "interrupted" if interrupted else "complete",
                    "steps": str(self.steps),
                    "t_last": repr(self.t_last),
                    "reference": self.reference,
                    "models": ",".join(self.models),
                })
                self._writer.finish()
                self._stream.close()
            except OSError as exc:
                self._discard()
                if exc.filename is None:  # name the file (a full disk says nothing else)
                    raise OSError(exc.errno, exc.strerror, self.path) from None
                raise
            except BaseException:
                self._discard()
                raise
            self._closed = True
            self._part.commit()

    def _discard(self) -> None:
        self._closed = True
        with contextlib.suppress(OSError):  # closing flushes, which fails on a full disk
            self._stream.close()
        self._part.discard()

    def __enter__(self) -> McapRunWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        if exc_type is None:
            self.finish()
        elif issubclass(exc_type, KeyboardInterrupt) and not self._closed:
            self.finish(interrupted=True)
        elif not self._closed:
            self._discard()


def write_run(
    path: str | os.PathLike[str],
    tracks: Sequence[Track],
    *,
    params: VehicleParams,
    meshes: Mapping[str, trimesh.Trimesh] | None = None,
    metadata: Mapping[str, str] | None = None,
    errors: Mapping[str, tuple[npt.ArrayLike, str]] | None = None,
    rate_hz: float = 100.0,
    images: Sequence[ImageRecord] = (),
    layout: ChannelLayout | str = ChannelLayout.PER_MODEL,
    compression: Compression | str = Compression.ZSTD,
    phases: Sequence[tuple[float, str]] = (),
    signals: Sequence[SignalSeries] = (),
    live: LiveServer | None = None,
    reference: Track | None = None,
) -> str:
    """Log a finished comparison to one MCAP file at a chosen rate.

    Every track is linearly resampled (:func:`mecanum_mj.records.resample`) onto
    ``t_k = t_0 + k / rate_hz`` over the span common to all tracks; ``tracks[0]`` is the
    reference (the contact model).

    Args:
      path: Output file ending in ``.mcap``.
      tracks: One track per model, names unique.
      params: The vehicle.
      meshes: Frame suffix -> mesh, as for :class:`McapRunWriter`.
      metadata: The scenario (str -> str).
      errors: Further error signals: name -> (values on ``tracks[0].t``, shape (T,); unit).
      rate_hz: Logging rate [Hz], > 0.
      images: Rendered frames to log as ``foxglove.CompressedImage``, interleaved with the
        steps in time order (see :class:`ImageBuffer`).
      layout: Channel layout of the per-step signals, as for :class:`McapRunWriter`.
      compression: Chunk compression, as for :class:`McapRunWriter`.
      phases: The scenario's phases as (start time [s], name), times increasing
        (:meth:`mecanum_mj.scenarios.Scenario.phase_starts`), logged on :data:`PHASE_TOPIC`.
      signals: Further typed signals (:class:`~mecanum_mj.log.signals.SignalSeries`),
        each resampled onto the grid and written at every step on its topic.
      live: Also serve the run live, as for :class:`McapRunWriter`.
      reference: A desired path (closed-loop tracking): drawn in ``/scene`` and written
        to ``/reference`` at every step, resampled like the tracks.

    Returns:
      The path written.
    """
    if not tracks:
        raise ParameterError("tracks", tracks, "needs at least one track")
    if not (isinstance(rate_hz, int | float) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ParameterError("rate_hz", rate_hz, "must be a finite number > 0 [Hz]")
    t0 = max(track.t[0] for track in tracks)
    t1 = min(track.t[-1] for track in tracks)
    if t1 < t0:
        raise ParameterError("tracks", (t0, t1), "the tracks' time spans do not overlap")
    check_samples("rate_hz", rate_hz, t1 - t0, rate_hz)
    n = math.floor((t1 - t0) * rate_hz + 1e-9) + 1
    grid = t0 + np.arange(n) / rate_hz
    sampled = [resample(track, grid) for track in tracks]
    extra_units: dict[str, str] = {}
    extra_values = []
    ref_t = tracks[0].t
    for name, (values, unit) in (errors or {}).items():
        arr = np.asarray(values, dtype=float)
        if arr.shape != ref_t.shape:
            raise ParameterError(f"errors[{name!r}]", arr.shape, f"must have shape {ref_t.shape}")
        extra_units[name] = unit
        extra_values.append(np.interp(grid, ref_t, arr))
    extra_rows = (np.column_stack(extra_values).tolist() if extra_values
                  else [[] for _ in range(n)])
    starts = [start for start, _ in phases]
    if any(b <= a for a, b in itertools.pairwise(starts)):
        raise ParameterError("phases", starts, "start times must increase")
    index = np.searchsorted(np.asarray(starts, dtype=float), grid + 1e-12, side="right") - 1
    labels = [phases[i][1] if i >= 0 else None for i in index.tolist()]
    with McapRunWriter(path, models=[track.name for track in tracks], params=params,
                       meshes=meshes, metadata=metadata, extra_errors=extra_units,
                       layout=layout, compression=compression, live=live,
                       reference=None if reference is None else reference.q) as writer:
        per_model = [ROW.rows(track) for track in sampled]
        ref_rows = (resample(reference, grid).q.tolist() if reference is not None
                    else [None] * n)
        series = [(writer.signal_channel(sig.topic, sig.schema), sig.rows(grid))
                  for sig in signals]
        pending = sorted(images, key=lambda im: im.t)
        j = 0
        for k, t in enumerate(grid.tolist()):
            while j < len(pending) and pending[j].t <= t:
                im = pending[j]
                writer.add_image(im.t, im.data, im.format, topic=im.topic, frame_id=im.frame_id,
                                 camera=im.camera)
                j += 1
            writer._write_rows(t, [rows[k] for rows in per_model], extra_rows[k], labels[k],
                               ref_rows[k])
            for channel, rows in series:
                writer.write_signal(channel, t, rows[k])
        for im in pending[j:]:
            writer.add_image(im.t, im.data, im.format, topic=im.topic, frame_id=im.frame_id,
                             camera=im.camera)
    return writer.path


__all__ = [
    "CHASSIS",
    "FRAME_SUFFIXES",
    "LAYOUTS",
    "PHASE_TOPIC",
    "WHEEL_FRAMES",
    "WORLD_FRAME",
    "ChannelLayout",
    "Compression",
    "McapRunWriter",
    "ModelState",
    "params_metadata",
    "versions_metadata",
    "write_run",
]
