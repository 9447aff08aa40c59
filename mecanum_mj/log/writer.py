"""The MCAP writer of one run, laid out for Foxglove: :class:`McapRunWriter`; the file's
topics, schemas and records are described in ``docs/mcap.md``."""

from __future__ import annotations

import contextlib
import dataclasses
import enum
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

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from mecanum_mj.files import PartialFile
from mecanum_mj.lifecycle import deferred_signals
from mecanum_mj.log import wire
from mecanum_mj.log.channels import LAYOUTS, ChannelLayout, error_fields, step_signals
from mecanum_mj.log.frames import FRAME_SUFFIXES, WORLD_FRAME, ModelFrames
from mecanum_mj.log.images import CameraView, ImageFormat
from mecanum_mj.log.layout import ROW, TAU, THETA, THETADOT, X, Y
from mecanum_mj.log.live import LiveServer
from mecanum_mj.log.metadata import params_metadata, run_metadata, versions_metadata
from mecanum_mj.log.registry import ChannelRegistry
from mecanum_mj.log.scene import scene_update, set_time
from mecanum_mj.log.signals import Field, FieldKind, SignalSchema

ENERGY_TOPIC = "/contact/energy"
"""Topic of the contact model's energy books, cumulative from t = 0 (``mecanum_mj.outputs``
writes it as a :class:`~mecanum_mj.log.signals.SignalSeries`)."""
SCENE_TOPIC = "/scene"
"""Topic of the vehicle's meshes (``foxglove.SceneUpdate``), one message before the first
step."""
PHASE_TOPIC = "/scenario/phase"
"""Topic of the scenario's phase (the tour's leg), one message when it changes."""
PHASE_SCHEMA = SignalSchema("ScenarioPhase", (Field("name", "The phase (the tour's leg)",
                                                    FieldKind.STRING),))


class Compression(enum.StrEnum):
    """Chunk compression of the MCAP file."""

    ZSTD = "zstd"
    LZ4 = "lz4"


_COMPRESSION = {Compression.LZ4: CompressionType.LZ4, Compression.ZSTD: CompressionType.ZSTD}
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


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
        docs/mcap.md), half the messages per step.
      reference: A desired path's poses (x, y, theta), shape (N, 3), drawn in ``/scene``;
        with it, :meth:`write_step` takes the desired pose of each step for
        ``/reference``. None: neither.
      live: Also serve every channel and message to the Foxglove app through this server
        (:mod:`mecanum_mj.log.live`), paced at its speed; :data:`SCENE_TOPIC` and
        :data:`PHASE_TOPIC` latched, for clients that join late. The channels set up here
        are advertised together when the writer is made.
      signals: (topic, schema) of typed signal channels to register with the others
        (:meth:`signal_channel`); their ids are :attr:`signal_channels`, in order.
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
        signals: Sequence[tuple[str, SignalSchema]] = (),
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
            if live is not None:
                live.latch((SCENE_TOPIC, PHASE_TOPIC))
            self._writer: Any = mcap_writer if live is None else live.tee(mcap_writer)
            self._writer.start(profile="", library="mecanum-mj")
            self._channels = ChannelRegistry(self._writer)
            self._setup_channels()
            self.signal_channels = [self.signal_channel(topic, schema)
                                    for topic, schema in signals]
            if live is not None:
                live.advertise()
            self._writer.add_metadata("params", params_metadata(params))
            self._writer.add_metadata("scenario", scenario)
            self._writer.add_metadata("versions", versions_metadata())
        except BaseException:
            self._discard()
            raise

    # -- set-up -------------------------------------------------------------------------

    def signal_channel(self, topic: str, schema: SignalSchema) -> int:
        """Register a typed signal channel (:mod:`mecanum_mj.log.signals`) and return its id,
        for :meth:`write_signal`; one schema record per message name."""
        return self._channels.signal(topic, schema)

    def write_signal(self, channel: int, t: float, values: Sequence[float | str]) -> None:
        """Log one message of a :meth:`signal_channel` at time ``t`` [s]: ``values`` in the
        schema's field order."""
        if self._closed:
            raise ParameterError("write_signal", "closed writer", "the file is finished")
        ns = round(t * 1e9)
        counts = self._channels.counts
        counts[channel] += 1
        self._writer.add_message(channel, ns, self._channels.encoders[channel].encode(values),
                                 ns, counts[channel])

    def _setup_channels(self) -> None:
        channels = self._channels
        self._tf_channel = channels.proto("/tf", FrameTransforms)
        self._scene_channel = (channels.proto(SCENE_TOPIC, SceneUpdate)
                               if self._meshes or self._reference_path is not None else 0)
        self._reference_channel = (channels.proto("/reference", PoseInFrame)
                                   if self._reference_path is not None else 0)
        self._image_channels: dict[str, int] = {}
        self._image_counts: dict[str, int] = {}
        self._image = CompressedImage()
        self._frames = ModelFrames(channels, self._tf_channel, self.models, self.params)
        errors = error_fields(self.models, list(self._extra.items()))
        self._phase_channel = self.signal_channel(PHASE_TOPIC, PHASE_SCHEMA)
        self._phase_last = ""
        self._signals = step_signals(self.layout, channels, self.models, errors)

    def _scene(self, ns: int) -> bytes:
        return scene_update(self.models, self._meshes, self._reference_path, ns)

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

        def write(channel: int, data: bytes) -> None:
            add(channel, ns, data, ns, seq)

        if not self._scene_written:
            self._scene_written = True
            if self._scene_channel:
                write(self._scene_channel, self._scene(ns))
        if self._reference_channel:
            if reference is None:
                raise ParameterError("reference", None, "give the desired pose of every step")
            half = 0.5 * reference[2]
            write(self._reference_channel, wire.timestamp_field(ns) + self._frames.world
                  + wire.pose_field(reference[0], reference[1], self._r, 0.0, 0.0,
                                    math.sin(half), math.cos(half)))
        states = self._frames.write(write, ns, t, rows)
        ref = rows[0]
        errors: list[float] = []
        for row in rows[1:]:
            dx, dy = row[X] - ref[X], row[Y] - ref[Y]
            errors += (dx, dy, math.hypot(dx, dy), row[THETA] - ref[THETA],
                       row[THETADOT] - ref[THETADOT])
        errors += extra
        self._signals.write(write, states, ref[TAU], errors)
        if phase is not None and phase != self._phase_last:
            self._phase_last = phase
            write(self._phase_channel,
                  self._channels.encoders[self._phase_channel].encode((phase,)))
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
            self._image_channels[topic] = self._channels.proto(topic, CompressedImage)
        ns = round(t * 1e9)
        self._image_counts[topic] = self._image_counts.get(topic, 0) + 1
        image = self._image
        set_time(image.timestamp, ns)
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
            self._image_channels[calib_topic] = self._channels.proto(calib_topic,
                                                                     CameraCalibration)
        fx, fy, cx, cy = camera.intrinsics()
        calib = CameraCalibration(frame_id=frame_id, width=camera.width, height=camera.height,
                                  distortion_model="plumb_bob", D=[0.0] * 5,
                                  K=[fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
                                  R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                                  P=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0])
        set_time(calib.timestamp, ns)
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
                self._writer.add_metadata("run", run_metadata(
                    interrupted=interrupted, steps=self.steps, t_last=self.t_last,
                    models=self.models))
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


__all__ = ["ENERGY_TOPIC", "PHASE_SCHEMA", "PHASE_TOPIC", "SCENE_TOPIC", "Compression",
           "McapRunWriter", "ModelState"]
