"""The shipped Foxglove layout: current with its builder, and every topic and field it reads
is one the tour writes."""

from __future__ import annotations

import json
import os
import re

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from analytic.core.params import VehicleParams
from mecanum_mj.comparison import DEFAULT_FORMS
from mecanum_mj.log import ENERGY_TOPIC, CameraView, ImageRecord, SignalSeries, write_run
from mecanum_mj.log.foxglove_layout import (
    DEFAULT_MODELS,
    IMAGE_TOPIC,
    LAYOUT_FILE,
    layout_json,
    topics,
)
from mecanum_mj.log.images import ImageFormat
from mecanum_mj.model.params import ContactParams
from mecanum_mj.outputs import ENERGY_SCHEMA, vehicle_meshes
from mecanum_mj.records import Track
from mecanum_mj.render import RenderOptions
from mecanum_mj.scenarios import tour
from mecanum_mj.sim import CONTACT
from mecanum_mj.sim.audit import SERIES_FIELDS

PARAMS = VehicleParams()
PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16


def _track(name: str, t: np.ndarray) -> Track:
    n = t.size
    q = np.column_stack([0.1 * t, np.zeros(n), np.zeros(n)])
    qdot = np.tile([0.1, 0.0, 0.0], (n, 1))
    zeros = np.zeros((n, 4))
    return Track(name, t, q, qdot, zeros, zeros, zeros)


def _tour_like_file(tmp_path: os.PathLike) -> str:
    """What the tour writes, on a short grid: the contact model and the default forms, the
    tour's legs and a tracking-camera frame with its view (as ``write_outputs`` logs)."""
    path = os.path.join(tmp_path, "tour.mcap")
    scenario = tour()
    t = np.linspace(0.0, scenario.duration, 51)
    models = (CONTACT, *DEFAULT_FORMS)
    camera = RenderOptions().camera
    view = CameraView((0.0, -1.6, 1.2), (0.0, 1.0, 0.0, 0.0), 640, 480, 0.8)
    image = ImageRecord(1.0, PNG, ImageFormat.PNG, f"/camera/{camera}", camera, view)

    energy = SignalSeries(ENERGY_TOPIC, ENERGY_SCHEMA, t, np.zeros((t.size, len(SERIES_FIELDS))))
    write_run(path, [_track(m, t) for m in models], params=PARAMS, rate_hz=2.0,
              meshes=vehicle_meshes(PARAMS, ContactParams()), images=[image],
              phases=scenario.phase_starts(), signals=[energy])
    return path


def test_shipped_layout_is_current() -> None:
    assert LAYOUT_FILE.read_text() == layout_json()  # else: run tools/build_layout.py
    assert "layout" in LAYOUT_FILE.name


def test_layout_reads_only_what_the_tour_writes(tmp_path: os.PathLike) -> None:
    assert DEFAULT_MODELS == (CONTACT, *DEFAULT_FORMS)
    path = _tour_like_file(tmp_path)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        written = {ch.topic for ch in summary.channels.values()}
        fields: dict[str, set[str]] = {}
        legs = []
        for _, channel, _, msg in reader.iter_decoded_messages():
            fields.setdefault(channel.topic, set()).update(
                f.name for f in msg.DESCRIPTOR.fields)
            if channel.topic == "/scenario/phase":
                legs.append(msg.name)
    assert topics() <= written, topics() - written
    assert IMAGE_TOPIC in written and f"{IMAGE_TOPIC}/calibration" in written
    text = LAYOUT_FILE.read_text()
    layout = json.loads(text)
    # every message path "/topic.field" of a plot or state panel names a logged field
    for topic, field in re.findall(r'"(/[A-Za-z0-9_/]+)\.([A-Za-z0-9_]+)"', text):
        assert field in fields[topic], (topic, field)
    assert legs == [name for _, name in tour().phase_starts()]
    panels = re.findall(r'"panelType": "(\w+)"', json.dumps(layout, indent=1))
    assert {"ThreeDee", "Image", "Plot", "StateTransitions"} <= set(panels)
    assert '"followTf": "contact/chassis"' in json.dumps(layout, indent=1)
