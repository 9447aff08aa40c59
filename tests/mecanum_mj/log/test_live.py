"""The live view: a WebSocket client on loopback subscribes to what the server advertises and
receives the MCAP's channels and messages, byte for byte, paced by simulated time."""

from __future__ import annotations

import asyncio
import json
import os
import struct
import threading
import time

import pytest
import websockets
from mcap.reader import make_reader

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.log import LiveOptions, LiveServer, McapRunWriter, ModelState

PARAMS = VehicleParams()
STEPS = 20
DT = 0.01
SPEED = 0.5
"""Simulated seconds per wall second: 20 steps of 10 ms take 0.4 s of wall time."""


def _state(t: float) -> ModelState:
    return ModelState(q=(t, 0.0, 0.0), qdot=(1.0, 0.0, 0.0), phi=(t,) * 4, phidot=(1.0,) * 4,
                      tau=(0.1,) * 4)


async def _subscribe_and_collect(url: str, started: threading.Event,
                                 n_channels: int) -> tuple[list[dict], dict[int, list[bytes]]]:
    channels: list[dict] = []
    received: dict[int, list[bytes]] = {}
    protocol = websockets.Subprotocol("foxglove.sdk.v1")
    async with websockets.connect(url, subprotocols=[protocol]) as ws:
        while len(channels) < n_channels:
            message = json.loads(await asyncio.wait_for(ws.recv(), 5))
            if message["op"] == "advertise":
                channels += message["channels"]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": ch["id"], "channelId": ch["id"]} for ch in channels]}))
        await asyncio.sleep(0.1)  # the server records the subscription before data flows
        started.set()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            try:
                frame = await asyncio.wait_for(ws.recv(), 1.0)
            except TimeoutError:
                break
            if isinstance(frame, bytes) and frame[0] == 0x01:  # opcode 1: message data
                sub, _log_time = struct.unpack_from("<IQ", frame, 1)
                received.setdefault(sub, []).append(frame[13:])
    return channels, received


def test_client_receives_the_advertised_channels_and_messages(tmp_path: os.PathLike) -> None:
    path = os.path.join(tmp_path, "live.mcap")
    with LiveServer(LiveOptions(port=0, speed=SPEED)) as live:
        assert live.url.startswith("ws://127.0.0.1:")
        assert "ds.url=ws%3A%2F%2F127.0.0.1" in live.app_url()
        writer = McapRunWriter(path, models=["contact", "lin_shih"], params=PARAMS, live=live)
        n_channels = len(writer._writer._channel_ids)
        started = threading.Event()
        result: dict = {}

        def client() -> None:
            result["out"] = asyncio.run(_subscribe_and_collect(live.url, started, n_channels))

        thread = threading.Thread(target=client)
        thread.start()
        assert started.wait(10)
        t0 = time.monotonic()
        with writer:
            for k in range(STEPS):
                writer.write_step(k * DT, {"contact": _state(k * DT),
                                           "lin_shih": _state(k * DT)},
                                  phase="north" if k < STEPS // 2 else "east")
        wall = time.monotonic() - t0
        thread.join(15)
    assert wall >= 0.9 * (STEPS - 1) * DT / SPEED  # paced at the requested speed
    channels, received = result["out"]
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        in_file: dict[str, list[bytes]] = {}
        for _, channel, message in reader.iter_messages():
            in_file.setdefault(channel.topic, []).append(message.data)
    assert {ch["topic"] for ch in channels} == {ch.topic for ch in summary.channels.values()}
    topics = {ch["id"]: ch["topic"] for ch in channels}
    got = {topics[sub]: data for sub, data in received.items()}
    assert got and set(got) == set(in_file)  # some channels came, and all of them
    for topic, data in got.items():
        assert data == in_file[topic], topic


def test_options_check_port_and_speed() -> None:
    with pytest.raises(ParameterError, match="port"):
        LiveOptions(port=70000)
    with pytest.raises(ParameterError, match="speed"):
        LiveOptions(speed=0.0)


STEP_S = 0.1
"""Log-time step of the pacing test [s] (speed 1: as much wall time)."""


def test_pacing_waits_each_turn_but_never_catches_up_after_a_late_message() -> None:
    # Lower bounds only: a sleep never returns early (0.9 for the clock's granularity),
    # while a loaded machine may make any step longer.
    with LiveServer(LiveOptions(port=0, speed=1.0)) as live:
        channel = live.register_channel("/x", "json",
                                        live.register_schema("x", "jsonschema", b"{}"))
        step_ns = round(STEP_S * 1e9)

        def log_at(k: int) -> float:
            start = time.monotonic()
            live.log(channel, k * step_ns, b"{}")
            return time.monotonic() - start

        log_at(0)
        assert log_at(1) >= 0.9 * STEP_S  # its turn, one step after the first
        time.sleep(3 * STEP_S)  # the run computes slower than real time here
        log_at(2)  # late: goes at once, and its time is the new anchor
        assert log_at(3) >= 0.9 * STEP_S  # no burst to catch up with the first anchor
        log_at(0)  # a new run (earlier log time) starts a new anchor
        assert log_at(1) >= 0.9 * STEP_S


def test_a_tee_replaces_the_channels_of_the_run_before(tmp_path: os.PathLike) -> None:
    with LiveServer(LiveOptions(port=0, speed=1e6)) as live:
        with McapRunWriter(os.path.join(tmp_path, "a.mcap"), models=["contact"],
                           params=PARAMS, live=live):
            first = live.topics
        with McapRunWriter(os.path.join(tmp_path, "b.mcap"), models=["contact", "corrected"],
                           params=PARAMS, live=live):
            second = live.topics
    assert "/corrected/state" not in first and "/corrected/state" in second
    assert len(second) == len(set(second))  # each topic advertised once
