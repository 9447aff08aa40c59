"""A command's live view while it runs: WebSocket clients (``foxglove.sdk.v1``) on loopback
see every channel advertised before the contact model's first step, its messages while it
still runs, and a client joining halfway gets the scene and the phase; what a client
receives is the MCAP, and the MCAP is the one the same run writes without ``--live``.

Order of events only, no wall-clock bounds: the contact run waits (with a generous
timeout) for what a client must have seen at the points checked."""

from __future__ import annotations

import asyncio
import contextlib
import json
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import websockets
from mcap.reader import make_reader

from mecanum_mj import comparison, outputs
from mecanum_mj.cli import main
from mecanum_mj.cli import options as cli_options
from mecanum_mj.log import PHASE_TOPIC, SCENE_TOPIC, LiveServer
from mecanum_mj.sim import simulate_contact

DURATION = 0.4
COMMAND = ["coast", "--duration", str(DURATION), "--timestep", "0.002", "--forms",
           "corrected", "finite_rollers"]
"""A short coast at a coarse step, with a reduced form and the finite-roller model (so the
errors against it are streamed too)."""
WAIT_S = 60.0
"""Longest wait for a client to see what it must [s]: only a hung server reaches it on a
loaded machine."""
LATCHED = (SCENE_TOPIC, PHASE_TOPIC)
UNKNOWN = "Unknown channel ID"
"""foxglove-sdk 0.30 now and then answers a subscription sent at once on a channel's
advertisement with this status (the server's advertisements come in one burst, which makes
it rare, not impossible); subscribing again shortly after succeeds, so these clients do."""
RETRY_S = 0.05


async def _subscribe(ws: Any, channels: list[int]) -> None:
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": cid, "channelId": cid} for cid in channels]}))


class Client:
    """A WebSocket client on its own thread: subscribes to every advertised channel (or to
    ``only`` those topics) and keeps what it receives, in order."""

    def __init__(self, url: str, only: tuple[str, ...] | None = None) -> None:
        self.url, self.only = url, only
        self.advertised: list[str] = []
        self.received: dict[str, list[tuple[int, bytes]]] = {}
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=lambda: asyncio.run(self._run()), daemon=True)
        self._thread.start()

    async def _run(self) -> None:
        topics: dict[int, str] = {}
        protocol = websockets.Subprotocol("foxglove.sdk.v1")
        async with websockets.connect(self.url, subprotocols=[protocol], max_size=None) as ws:
            with contextlib.suppress(websockets.ConnectionClosed):  # the server stopped
                await self._receive(ws, topics)

    async def _receive(self, ws: Any, topics: dict[int, str]) -> None:
        async for frame in ws:
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "status" and UNKNOWN in message.get("message", ""):
                    await asyncio.sleep(RETRY_S)
                    await _subscribe(ws, [int(message["message"].split(":")[-1])])
                if message["op"] != "advertise":
                    continue
                new = {ch["id"]: ch["topic"] for ch in message["channels"]}
                topics.update(new)
                await _subscribe(ws, [cid for cid, topic in new.items()
                                      if self.only is None or topic in self.only])
                with self._cond:
                    self.advertised += new.values()
                    self._cond.notify_all()
            elif frame[:1] == b"\x01":  # opcode 1: message data
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                with self._cond:
                    self.received.setdefault(topics[sub], []).append(
                        (log_time, frame[13:]))
                    self._cond.notify_all()

    def wait_for(self, what: Callable[[Client], bool]) -> bool:
        """Wait until ``what(self)`` holds; False after :data:`WAIT_S`."""
        with self._cond:
            return self._cond.wait_for(lambda: what(self), WAIT_S)

    def join(self) -> None:
        self._thread.join(WAIT_S)


def _until(what: Callable[[], bool]) -> bool:
    """Poll ``what`` until it holds; False after :data:`WAIT_S`."""
    deadline = time.monotonic() + WAIT_S
    while not what():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def _mcap(path: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, message.data))
    return out


@pytest.fixture(scope="module")
def live_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The command run live with clients watching, and once more without ``--live``."""
    root = tmp_path_factory.mktemp("live_run")
    patch = pytest.MonkeyPatch()
    servers: list[LiveServer] = []
    seen: dict[str, Any] = {}

    class Recorded(LiveServer):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            servers.append(self)

    def spy_run(*args: Any, observe: Any = None, **kwargs: Any) -> Any:
        def watch(t: float, so_far: Any) -> None:
            if "first" not in seen:  # sample 0: recorded before the first step
                live = servers[0]
                seen["first"] = set(live.topics)
                seen["client"] = client = Client(live.url)
                seen["all_advertised"] = client.wait_for(
                    lambda c: set(c.advertised) >= seen["first"])
                seen["all_subscribed"] = _until(
                    lambda: set(live.subscribers()) >= seen["first"])
            observe(t, so_far)
            if t >= 0.5 * DURATION and "late" not in seen:
                client = seen["client"]
                seen["streaming"] = client.wait_for(lambda c: "/contact/state" in c.received)
                seen["streamed_before"] = t
                seen["late"] = late = Client(servers[0].url, only=LATCHED)
                # Subscribed before the run goes on: what it gets is the re-sent messages.
                seen["late_got"] = late.wait_for(lambda c: set(c.received) == set(LATCHED))

        return simulate_contact(*args, observe=watch, **kwargs)

    compare = comparison.compare
    patch.setattr(cli_options, "LiveServer", Recorded)
    patch.setattr(outputs, "STREAM_INTERVAL", 0.0)  # every sample writes what it covers
    patch.setattr(comparison, "compare", lambda *a, **kw: compare(*a, run=spy_run, **kw))
    try:
        code = main([*COMMAND, "--live", "--live-port", "0", "--live-speed", "50",
                     "--out", str(root / "live")])
    finally:
        patch.undo()
    seen["client"].join()
    seen["late"].join()
    assert main([*COMMAND, "--out", str(root / "plain")]) == 0
    return {"code": code, "seen": seen, "live": _mcap(root / "live" / "run.mcap"),
            "plain": _mcap(root / "plain" / "run.mcap")}


def test_every_channel_is_advertised_before_the_first_step(live_run: dict) -> None:
    seen = live_run["seen"]
    assert live_run["code"] == 0
    assert seen["first"] == set(live_run["live"])  # all the file's channels, then
    assert seen["all_advertised"]  # and a client had them before the run went on
    assert seen["all_subscribed"]


def test_the_contact_model_streams_while_it_runs(live_run: dict) -> None:
    seen = live_run["seen"]
    assert seen["streaming"]  # a contact-model message came halfway through the run
    first = seen["client"].received["/contact/state"][0][0]
    assert first * 1e-9 < seen["streamed_before"] < DURATION


def test_a_client_joining_halfway_gets_the_scene_and_the_phase(live_run: dict) -> None:
    seen = live_run["seen"]
    assert seen["late_got"]
    got = seen["late"].received
    for topic in LATCHED:  # the very messages the file holds
        assert got[topic][-1] in live_run["live"][topic]


def test_a_client_receives_the_mcap_which_is_the_run_without_live(live_run: dict) -> None:
    received = live_run["seen"]["client"].received
    in_file = live_run["live"]
    assert set(received) == set(in_file)
    for topic, messages in received.items():
        if topic in LATCHED:  # sent again, same bytes, when the late client subscribed
            messages = [m for i, m in enumerate(messages) if i == 0 or m != messages[i - 1]]
        assert messages == in_file[topic], topic
    plain = live_run["plain"]
    assert set(plain) == set(in_file)
    for topic, messages in plain.items():
        assert in_file[topic] == messages, topic  # bitwise: same process, same arithmetic


def test_live_hold_serves_until_interrupted_then_exits_130(tmp_path: Path) -> None:
    out = tmp_path / "held"
    child = subprocess.Popen(
        [sys.executable, "-m", "mecanum_mj.cli", "coast", "--duration", "0.1", "--timestep",
         "0.002", "--forms", "corrected", "--live-hold", "--live-port", "0",
         "--live-speed", "50", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        cwd=Path(__file__).resolve().parents[3])
    try:
        assert child.stderr is not None
        for line in child.stderr:
            if "still serving" in line:
                break
        else:
            pytest.fail("the command ended without holding the live view")
        url = line.split("still serving ")[1].split(";")[0]
        client = Client(url)  # a client joining after the run still gets the scene
        assert client.wait_for(lambda c: SCENE_TOPIC in c.received)
        assert (out / "summary.json").exists()  # the outputs were committed before holding
        child.send_signal(signal.SIGINT)
        assert child.wait(WAIT_S) == 130
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert sorted(p.name for p in out.iterdir() if p.name.endswith(".part")) == []
    assert (out / "run.mcap").exists()
