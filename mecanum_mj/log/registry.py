"""The schemas and channels of one MCAP file: one schema record per message name, and the
encoder and message count of every typed signal channel (:mod:`mecanum_mj.log.signals`)."""

from __future__ import annotations

import json
from typing import Any

from mcap_protobuf.schema import build_file_descriptor_set

from mecanum_mj.log.signals import SignalEncoder, SignalSchema


class ChannelRegistry:
    """Registers the channels of one file with its MCAP writer (or a live tee of it).

    Args:
      writer: An started :class:`mcap.writer.Writer`, or what
        :meth:`mecanum_mj.log.LiveServer.tee` makes of one.

    Attributes:
      encoders: Channel id -> the encoder of its :class:`SignalSchema`, for typed signals.
      counts: Channel id -> messages written so far, for typed signals (their sequence).
    """

    def __init__(self, writer: Any) -> None:
        self._writer = writer
        self._schemas: dict[str, int] = {}
        self.encoders: dict[int, SignalEncoder] = {}
        self.counts: dict[int, int] = {}

    def proto(self, topic: str, message_class: Any) -> int:
        """A protobuf channel of a generated message class (a Foxglove schema)."""
        name = message_class.DESCRIPTOR.full_name
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(
                name=name, encoding="protobuf",
                data=build_file_descriptor_set(message_class).SerializeToString())
        return self._writer.register_channel(topic=topic, message_encoding="protobuf",
                                             schema_id=self._schemas[name])

    def signal(self, topic: str, schema: SignalSchema) -> int:
        """A typed signal channel; its encoder goes to :attr:`encoders`."""
        if schema.full_name not in self._schemas:
            self._schemas[schema.full_name] = self._writer.register_schema(
                name=schema.full_name, encoding="protobuf", data=schema.file_descriptor_set())
        channel = self._writer.register_channel(topic=topic, message_encoding="protobuf",
                                                schema_id=self._schemas[schema.full_name])
        self.encoders[channel] = schema.encoder()
        self.counts[channel] = 0
        return channel

    def json(self, topic: str, name: str, schema: dict[str, Any]) -> int:
        """A JSON channel whose messages a JSON Schema (``jsonschema``) describes."""
        return self._writer.register_channel(
            topic=topic, message_encoding="json",
            schema_id=self._writer.register_schema(name=name, encoding="jsonschema",
                                                   data=json.dumps(schema).encode()))


__all__ = ["ChannelRegistry"]
