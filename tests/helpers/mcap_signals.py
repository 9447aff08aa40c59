"""Reading the typed signal channels of an MCAP back as plain rows, for tests."""

from __future__ import annotations

import os

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def signal_rows(path: str | os.PathLike[str], topic: str) -> list[dict[str, float]]:
    """Every message of ``topic`` decoded through its embedded protobuf schema, as
    field name -> value in the schema's field order (proto3 zeros included)."""
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        return [{f.name: getattr(msg, f.name) for f in msg.DESCRIPTOR.fields}
                for _, _, _, msg in reader.iter_decoded_messages(topics=[topic])]
