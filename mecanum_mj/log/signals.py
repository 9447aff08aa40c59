"""Typed signal messages: a named field list becomes a protobuf message, encoded by hand.

A :class:`SignalSchema` is a message name and its fields (name, kind, description). Its
protobuf descriptor is built in code with ``descriptor_pb2`` (one ``FileDescriptorSet`` per
message, what MCAP's ``protobuf`` schema encoding holds), so Foxglove and Rerun both decode
every field by name; :meth:`SignalSchema.encode` writes the wire bytes directly.

Field ``k`` (1-based, in order) of a ``DOUBLE`` field is written as its tag
(``k << 3 | 1``, a one- or two-byte varint) and eight little-endian bytes, zeros
included, which every protobuf parser accepts; a ``STRING`` field as its tag
(``k << 3 | 2``), a varint length and UTF-8 bytes. A new plottable channel (another
channel (an energy audit's ``/contact/energy``, say) is one more field list: a
:class:`SignalSeries` given to :func:`~mecanum_mj.log.write_run`, or
:meth:`~mecanum_mj.log.McapRunWriter.signal_channel` when streaming.
"""

from __future__ import annotations

import dataclasses
import enum
import re
import struct
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from google.protobuf import descriptor_pb2

from analytic.core.errors import ParameterError
from mecanum_mj.log import wire

PACKAGE = "mecanum_mj"
"""Protobuf package of every signal message."""
_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_MAX_FIELDS = 2047
"""Largest field number whose tag fits two varint bytes (the hand encoder's limit)."""


class FieldKind(enum.Enum):
    """Wire type of one signal field."""

    DOUBLE = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
    """A float64 number (wire type 1)."""
    STRING = descriptor_pb2.FieldDescriptorProto.TYPE_STRING
    """UTF-8 text (wire type 2)."""


@dataclasses.dataclass(frozen=True, slots=True)
class Field:
    """One field of a signal message.

    Attributes:
      name: Field name (a letter, then letters, digits or ``_``).
      description: What it is, with its unit in brackets.
      kind: Its :class:`FieldKind` (number by default).
    """

    name: str
    description: str = ""
    kind: FieldKind = FieldKind.DOUBLE

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _IDENT.match(self.name):
            raise ParameterError("name", self.name, "must be a letter, then letters, digits "
                                 "or '_'")


@dataclasses.dataclass(frozen=True, slots=True)
class SignalSchema:
    """A flat protobuf message of named fields, numbered 1.. in order.

    Attributes:
      name: Message name without the package, e.g. ``"ModelState"``; the full name is
        ``mecanum_mj.<name>``.
      fields: The fields, names unique.
    """

    name: str
    fields: tuple[Field, ...]

    def __post_init__(self) -> None:
        if not _IDENT.match(self.name):
            raise ParameterError("name", self.name, "must be a letter, then letters, digits "
                                 "or '_'")
        object.__setattr__(self, "fields", tuple(self.fields))
        names = [f.name for f in self.fields]
        if not names or len(set(names)) != len(names):
            raise ParameterError("fields", names, "needs at least one field, names unique")
        if len(names) > _MAX_FIELDS:
            raise ParameterError("fields", len(names), f"at most {_MAX_FIELDS} fields")

    @classmethod
    def numbers(cls, name: str, fields: Sequence[tuple[str, str]]) -> SignalSchema:
        """A message of ``DOUBLE`` fields from (name, description) pairs."""
        return cls(name, tuple(Field(n, d) for n, d in fields))

    @property
    def full_name(self) -> str:
        """``mecanum_mj.<name>``, the MCAP schema name."""
        return f"{PACKAGE}.{self.name}"

    @property
    def names(self) -> tuple[str, ...]:
        """Field names in order."""
        return tuple(f.name for f in self.fields)

    def file_descriptor_set(self) -> bytes:
        """The serialised ``google.protobuf.FileDescriptorSet`` of this message alone."""
        proto = descriptor_pb2.FileDescriptorProto(name=f"{PACKAGE}/{self.name}.proto",
                                                   package=PACKAGE, syntax="proto3")
        message = proto.message_type.add(name=self.name)
        for number, field in enumerate(self.fields, start=1):
            message.field.add(name=field.name, number=number, type=field.kind.value,
                              label=descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL,
                              json_name=field.name)
        return descriptor_pb2.FileDescriptorSet(file=[proto]).SerializeToString()

    def encoder(self) -> SignalEncoder:
        """A fast encoder of this message (:class:`SignalEncoder`)."""
        return SignalEncoder(self)


@dataclasses.dataclass(frozen=True, eq=False)
class SignalSeries:
    """A recorded signal for :func:`~mecanum_mj.log.write_run`: resampled onto the log grid
    (linearly) and written at every step on its own topic.

    Attributes:
      topic: Channel, e.g. ``"/contact/energy"``.
      schema: Its message: numbers only (:meth:`SignalSchema.numbers`).
      t: Sample times, shape (T,) [s], increasing.
      values: Samples, shape (T, fields), columns in the schema's field order.
    """

    topic: str
    schema: SignalSchema
    t: npt.ArrayLike
    values: npt.ArrayLike

    def __post_init__(self) -> None:
        if not self.topic.startswith("/"):
            raise ParameterError("topic", self.topic, "must start with '/'")
        if any(f.kind is not FieldKind.DOUBLE for f in self.schema.fields):
            raise ParameterError("schema", self.schema.full_name, "a series holds numbers only")
        t = np.asarray(self.t, dtype=float)
        values = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or values.shape != (t.size, len(self.schema.fields)):
            raise ParameterError("values", values.shape, f"must have shape ({t.size}, "
                                 f"{len(self.schema.fields)}) for {self.schema.full_name}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "values", values)

    def rows(self, grid: np.ndarray) -> list[list[float]]:
        """The values linearly interpolated at ``grid`` [s], one row per grid time."""
        t, values = np.asarray(self.t), np.asarray(self.values)
        return np.column_stack([np.interp(grid, t, values[:, j])
                                for j in range(values.shape[1])]).tolist()


class SignalEncoder:
    """Hand encoder of one :class:`SignalSchema`: values in field order -> wire bytes.

    All-number messages are one ``struct`` pack; messages with text fields join per-field
    pieces.
    """

    def __init__(self, schema: SignalSchema) -> None:
        self.schema = schema
        self._tags = [wire.varint(k << 3 | (1 if f.kind is FieldKind.DOUBLE else 2))
                      for k, f in enumerate(schema.fields, start=1)]
        self._numeric = all(f.kind is FieldKind.DOUBLE for f in schema.fields)
        if self._numeric:
            # A one-byte tag packs as "B", a two-byte varint as little-endian "H".
            fmt = "<" + "".join("Bd" if len(t) == 1 else "Hd" for t in self._tags)
            self._struct = struct.Struct(fmt)
            self._args: list[float | int | str] = []
            for tag in self._tags:
                self._args += (int.from_bytes(tag, "little"), 0.0)

    def encode(self, values: Sequence[float | str]) -> bytes:
        """The message holding ``values``, one per field in order (numbers or text)."""
        if len(values) != len(self._tags):
            raise ParameterError("values", len(values),
                                 f"{self.schema.full_name} has {len(self._tags)} fields")
        if self._numeric:
            args = self._args
            args[1::2] = values
            return self._struct.pack(*args)
        out = []
        for tag, field, value in zip(self._tags, self.schema.fields, values, strict=True):
            if field.kind is FieldKind.DOUBLE:
                out.append(tag + struct.pack("<d", value))
            else:
                data = str(value).encode()
                out.append(tag + wire.varint(len(data)) + data)
        return b"".join(out)


__all__ = ["PACKAGE", "Field", "FieldKind", "SignalEncoder", "SignalSchema", "SignalSeries"]
