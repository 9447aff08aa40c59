"""The MCAP written while its tracks grow (:class:`~mecanum_mj.log.RunLog`): every channel
registered before the first row, each write logging only the rows its samples bracket, and
the messages, byte for byte, those of the finished run written at once (``write_run``)."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest
from mcap.reader import make_reader

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.log import (
    ImageBuffer,
    LiveOptions,
    LiveServer,
    RunLog,
    SignalSchema,
    SignalSeries,
    write_run,
)
from mecanum_mj.log.stream import span_grid
from mecanum_mj.records import Track

PARAMS = VehicleParams()
RATE_HZ = 40.0
"""Log rate [Hz]: its grid (25 ms) falls between the tracks' samples (4 ms, 7 ms), so every
row is interpolated."""
PHASES = ((0.0, "north"), (0.43, "east"))
SCHEMA = SignalSchema.numbers("Books", (("work", "Motor work [J]"), ("loss", "Loss [J]")))
PNG = b"\x89PNG\r\n\x1a\n"


def _track(name: str, dt: float, duration: float, three_d: bool) -> Track:
    """Smooth, non-trivial signals sampled every ``dt`` [s]; with ``three_d``, a full pose
    whose quaternion flips sign at every other sample (the same rotation), which the
    resampling has to make continuous."""
    t = np.arange(round(duration / dt) + 1) * dt
    wave = np.column_stack([np.sin(1.3 * t + k) for k in range(4)])
    q = np.column_stack([0.3 * t, np.sin(t), 2.0 * t])
    pos = quat = None
    if three_d:
        pos = np.column_stack([q[:, :2], 0.05 + 0.001 * np.cos(5 * t)])
        half = 0.5 * q[:, 2]
        quat = np.column_stack([np.cos(half), 0.01 * np.sin(3 * t), 0.0 * t, np.sin(half)])
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        quat[1::2] *= -1.0
    return Track(name, t, q, np.gradient(q, t, axis=0), wave, 2.0 * wave, 0.1 * wave, pos, quat)


def _prefix(track: Track, n: int) -> Track:
    """The first ``n`` samples of ``track`` (a run still being computed)."""
    return dataclasses.replace(track, **{f: getattr(track, f)[:n] for f in
                                         ("t", "q", "qdot", "phi", "phidot", "tau", "pos",
                                          "quat") if getattr(track, f) is not None})


def _messages(path: str) -> tuple[list[tuple[int, str]], dict[str, list[tuple[int, bytes]]]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        channels = sorted((ch.id, ch.topic) for ch in summary.channels.values())
        out: dict[str, list[tuple[int, bytes]]] = {}
        for _, channel, message in reader.iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, message.data))
    return channels, out


@pytest.fixture(scope="module")
def run() -> dict:
    contact = _track("contact", 0.004, 1.0, three_d=True)
    other = _track("corrected", 0.007, 1.05, three_d=False)
    error = np.cos(7.0 * contact.t)
    books = np.column_stack([contact.t ** 2, 0.5 * contact.t])
    images = ImageBuffer()
    for t in (0.0, 0.31, 0.77):
        images.add_image(t, PNG + bytes([int(100 * t)]), "png")
    return {"contact": contact, "other": other, "error": error, "books": books,
            "images": images.images}


def _inputs(run: dict, n: int) -> dict:
    contact = _prefix(run["contact"], n)
    return {"tracks": [contact, run["other"]],
            "errors": {"extra_dpos": (run["error"][:n], "m")},
            "signals": [SignalSeries("/books", SCHEMA, contact.t, run["books"][:n])]}


def test_growing_tracks_give_the_messages_of_the_finished_run(run: dict,
                                                              tmp_path: os.PathLike) -> None:
    whole = os.path.join(tmp_path, "whole.mcap")
    write_run(whole, **_inputs(run, len(run["contact"].t)), params=PARAMS, rate_hz=RATE_HZ,
              images=run["images"], phases=PHASES)
    grown = os.path.join(tmp_path, "grown.mcap")
    span = (0.0, float(run["contact"].t[-1]))
    with RunLog(grown, models=["contact", "corrected"], span=span, params=PARAMS,
                rate_hz=RATE_HZ, error_units={"extra_dpos": "m"}, phases=PHASES,
                signals=[("/books", SCHEMA)]) as log:
        grid = log.grid
        # Growing by uneven amounts, one sample at a time at first: a row is written once
        # the samples on both sides of it are in, never earlier.
        for n in (1, 2, 3, 7, 8, 40, 41, 120, 200, 250):
            log.write(**_inputs(run, n))
            assert log.rows == np.count_nonzero(grid < run["contact"].t[n - 1])
        log.write(**_inputs(run, len(run["contact"].t)), images=run["images"], final=True)
        assert log.rows == len(grid)
    channels, in_whole = _messages(whole)
    grown_channels, in_grown = _messages(grown)
    assert grown_channels == channels
    assert set(in_grown) == set(in_whole)
    for topic, messages in in_whole.items():
        assert in_grown[topic] == messages, topic  # bitwise: one process, same arithmetic


def test_every_channel_is_advertised_before_the_first_row(run: dict,
                                                          tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "open.mcap")
    with LiveServer(LiveOptions(port=0, speed=1e6)) as live, \
            RunLog(path, models=["contact", "corrected"], span=(0.0, 1.0), params=PARAMS,
                   rate_hz=RATE_HZ, error_units={"extra_dpos": "m"}, phases=PHASES,
                   signals=[("/books", SCHEMA)], live=live) as log:
        before = sorted(live.topics)
        assert log.rows == 0
        log.write(**_inputs(run, len(run["contact"].t)), final=True)
    channels, _ = _messages(path)
    assert before == sorted(topic for _, topic in channels)


def test_log_grid_is_write_runs_grid() -> None:
    grid = span_grid((0.0, 1.0), 40.0)
    assert grid[0] == 0.0 and grid[-1] == pytest.approx(1.0, abs=1e-12)  # k / rate rounding
    assert len(grid) == 41
    with pytest.raises(ParameterError, match="rate_hz"):
        span_grid((0.0, 1.0), 0.0)
    with pytest.raises(ParameterError, match="overlap"):
        span_grid((1.0, 0.5), 40.0)


def test_tracks_signals_and_errors_must_be_the_declared_ones(run: dict,
                                                             tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "bad.mcap")
    with pytest.raises(ParameterError, match="tracks"), \
            RunLog(path, models=["contact", "corrected"], span=(0.0, 1.0), params=PARAMS,
                   error_units={"extra_dpos": "m"}, signals=[("/books", SCHEMA)]) as log:
        inputs = _inputs(run, 10)
        log.write(**inputs | {"tracks": inputs["tracks"][::-1]})
    with pytest.raises(ParameterError, match="errors"), \
            RunLog(path, models=["contact", "corrected"], span=(0.0, 1.0), params=PARAMS,
                   error_units={"extra_dpos": "rad"}, signals=[("/books", SCHEMA)]) as log:
        log.write(**_inputs(run, 10))
    assert not os.path.exists(path) and not os.path.exists(path + ".part")
