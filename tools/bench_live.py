"""Benchmark the live view of a command as a user meets it.

Starts the command (``tour --live`` by default) in a child process and, with WebSocket
clients speaking ``foxglove.sdk.v1``, measures from the moment the child is started:

- when the server first accepts a connection and when its first ``advertise`` arrives;
- when the contact model takes its first step (the child reports its first
  ``mujoco.mj_step1``, the first step of the recorded run) and how long after it the first
  contact-model message (``/contact/state``) reaches a client subscribed from the start;
- whether a client that joins halfway through the contact run (when the first client has
  received a message at half the duration) receives ``/scene`` and ``/scenario/phase``;
- whether the first client received exactly the messages of the MCAP the run wrote, byte
  for byte (the latched topics it may get again when the late client subscribes counted
  once).

Times are wall-clock and depend on the machine and its load: run it alone. The time the
command's ``main`` is entered (its modules imported) is printed too: what comes before it
is Python importing the package.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import dataclasses
import json
import math
import shlex
import socket
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

PROTOCOL = "foxglove.sdk.v1"
CONTACT_TOPIC = "/contact/state"
LATCHED = ("/scene", "/scenario/phase")
STEP_MARK = "bench_live: first step at "
MAIN_MARK = "bench_live: command entered at "


@dataclasses.dataclass(frozen=True)
class LiveBench:
    """Times [s] from the child's start, and what the clients got.

    Attributes:
      command: The command's arguments.
      main_s: The command's ``main`` entered, its modules imported.
      connect_s: First accepted connection.
      advertise_s: First ``advertise`` received.
      channels: Channels advertised before the first step.
      first_step_s: The contact model's first step (None: not reported).
      first_contact_message_s: First ``/contact/state`` message at the first client.
      late_join_s: When the second client connected (None: the run ended first).
      late_got: Latched topics the second client received.
      same_as_mcap: The first client's messages equal the MCAP's, topic by topic.
      exit_status: The child's exit status.
    """

    command: tuple[str, ...]
    main_s: float | None
    connect_s: float | None
    advertise_s: float | None
    channels: int
    first_step_s: float | None
    first_contact_message_s: float | None
    late_join_s: float | None
    late_got: tuple[str, ...]
    same_as_mcap: bool | None
    exit_status: int


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


async def _connect(url: str, deadline: float) -> Any:
    import websockets

    while True:
        try:
            return await websockets.connect(url, subprotocols=[websockets.Subprotocol(PROTOCOL)],
                                            max_size=None)
        except OSError:
            if time.time() > deadline:
                raise
            await asyncio.sleep(0.02)


@contextlib.asynccontextmanager
async def _closing(ws: Any) -> AsyncIterator[Any]:
    """Close the connection at the end of the block (websockets before 14 cannot be used
    as a context manager once connected)."""
    try:
        yield ws
    finally:
        await ws.close()


def websockets_closed() -> type[Exception]:
    """The error of a connection the server closed."""
    from websockets.exceptions import ConnectionClosed

    return ConnectionClosed


def _data(frame: bytes) -> tuple[int, int, bytes] | None:
    """(subscription, log time [ns], payload) of a message-data frame (opcode 1)."""
    if isinstance(frame, bytes) and frame[:1] == b"\x01":
        sub, log_time = struct.unpack_from("<IQ", frame, 1)
        return sub, log_time, frame[13:]
    return None


async def _subscribe_all(ws: Any, topics: dict[int, str], wanted: set[str] | None) -> None:
    subs = [{"id": cid, "channelId": cid} for cid, topic in topics.items()
            if wanted is None or topic in wanted]
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))


async def _retry_unknown(ws: Any, message: dict[str, Any]) -> None:
    """Subscribe again to a channel the server did not know yet: foxglove-sdk 0.30 may
    answer a subscription sent at once on an advertisement with "Unknown channel ID"."""
    if message["op"] == "status" and "Unknown channel ID" in message.get("message", ""):
        await asyncio.sleep(0.05)
        cid = int(message["message"].split(":")[-1])
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": cid, "channelId": cid}]}))


async def _late_client(url: str, stop: float) -> tuple[float, set[str]]:
    ws = await _connect(url, stop)
    joined = time.time()
    got: set[str] = set()
    topics: dict[int, str] = {}
    async with _closing(ws):
        while time.time() < stop and got != set(LATCHED):
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.5)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                message = json.loads(frame)
                await _retry_unknown(ws, message)
                if message["op"] == "advertise":
                    new = {ch["id"]: ch["topic"] for ch in message["channels"]}
                    topics.update(new)
                    await _subscribe_all(ws, new, set(LATCHED))
                continue
            data = _data(frame)
            if data is not None and data[0] in topics:
                got.add(topics[data[0]])
    return joined, got


async def _watch(url: str, t_start: float, duration: float, timeout: float,
                 child: subprocess.Popen[bytes]) -> dict[str, Any]:
    ws = await _connect(url, t_start + timeout)
    out: dict[str, Any] = {"connect": time.time(), "advertise": None, "first_contact": None,
                           "received": {}, "late": None, "advertised": []}
    topics: dict[int, str] = {}
    late_task = None
    async with _closing(ws):
        while child.poll() is None and time.time() < t_start + timeout:
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.5)
            except TimeoutError:
                continue
            except websockets_closed():  # the server stopped with the command
                break
            if isinstance(frame, str):
                message = json.loads(frame)
                await _retry_unknown(ws, message)
                if message["op"] == "advertise":
                    out["advertise"] = out["advertise"] or time.time()
                    new = {ch["id"]: ch["topic"] for ch in message["channels"]}
                    topics.update(new)
                    out["advertised"].append((time.time(), len(new)))
                    await _subscribe_all(ws, new, None)
                continue
            data = _data(frame)
            if data is None or data[0] not in topics:
                continue
            topic = topics[data[0]]
            out["received"].setdefault(topic, []).append(data[2])
            if topic == CONTACT_TOPIC:
                out["first_contact"] = out["first_contact"] or time.time()
                if late_task is None and data[1] >= 0.5 * duration * 1e9:
                    late_task = asyncio.create_task(_late_client(url, time.time() + 15))
        if late_task is not None:
            out["late"] = await late_task
    return out


def _mcap_messages(path: Path) -> dict[str, list[bytes]]:
    from mcap.reader import make_reader

    out: dict[str, list[bytes]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append(message.data)
    return out


def _same(received: dict[str, list[bytes]], in_file: dict[str, list[bytes]]) -> bool:
    if set(received) != set(in_file):
        return False
    for topic, data in received.items():
        if topic in LATCHED:  # sent again when the late client subscribed
            data = [d for i, d in enumerate(data) if i == 0 or d != data[i - 1]]
        if data != in_file[topic]:
            return False
    return True


def bench_live(command: list[str], *, duration: float, timeout: float = 900.0) -> LiveBench:
    """Run ``mecanum-mj <command> --live`` (port and output folder chosen here) and watch it.

    Args:
      command: The command and its options, e.g. ``["tour"]``.
      duration: The scenario's simulated duration [s] (when the late client joins).
      timeout: Give up after this long [s].
    """
    port = _free_port()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        args = [*command, "--live", "--live-port", str(port), "--out", str(out)]
        log = Path(tmp) / "stderr.txt"
        t_start = time.time()
        with open(log, "wb") as err:  # a file, not a pipe: the progress bars never block
            child = subprocess.Popen([sys.executable, __file__, "--child", *args],
                                     stdout=subprocess.DEVNULL, stderr=err)
            try:
                seen = asyncio.run(_watch(f"ws://127.0.0.1:{port}", t_start, duration,
                                          timeout, child))
                child.wait(timeout=timeout)
            finally:
                if child.poll() is None:
                    child.kill()
                    child.wait()
        first_step = entered = None
        for line in log.read_text(errors="replace").splitlines():
            # A progress bar may share the line (it ends in no newline).
            if STEP_MARK in line:
                first_step = float(line.split(STEP_MARK)[1].split()[0]) - t_start
            if MAIN_MARK in line:
                entered = float(line.split(MAIN_MARK)[1].split()[0]) - t_start
        mcap = out / "run.mcap"
        same = _same(seen["received"], _mcap_messages(mcap)) if mcap.exists() else None
        if same is False:
            in_file = _mcap_messages(mcap)
            for topic in sorted(set(in_file) | set(seen["received"])):
                got, want = seen["received"].get(topic, []), in_file.get(topic, [])
                if got != want:
                    print(f"  {topic}: received {len(got)}, the MCAP holds {len(want)}",
                          file=sys.stderr)

    def since(t: float | None) -> float | None:
        return None if t is None else t - t_start

    late = seen["late"]
    before = math.inf if first_step is None else first_step + t_start
    return LiveBench(
        command=tuple(args), main_s=entered, connect_s=since(seen["connect"]),
        advertise_s=since(seen["advertise"]),
        channels=sum(n for t, n in seen["advertised"] if t < before),
        first_step_s=first_step, first_contact_message_s=since(seen["first_contact"]),
        late_join_s=None if late is None else since(late[0]),
        late_got=() if late is None else tuple(sorted(late[1])), same_as_mcap=same,
        exit_status=int(child.returncode))


def _child(argv: list[str]) -> int:
    """The command, reporting the wall time of the contact run's first step on stderr."""
    import mujoco

    step1 = mujoco.mj_step1
    first: list[float] = []

    def marked(*a: Any) -> Any:
        if not first:
            first.append(time.time())
            print(f"\n{STEP_MARK}{first[0]!r}", file=sys.stderr, flush=True)
        return step1(*a)

    mujoco.mj_step1 = marked
    from mecanum_mj.cli import main

    print(f"\n{MAIN_MARK}{time.time()!r}", file=sys.stderr, flush=True)
    return main(argv)


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f} s"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    if args[:1] == ["--child"]:
        return _child(args[1:])
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--command", default="tour --live-speed 1",
                   help="the command and its options, one string (default: %(default)r)")
    p.add_argument("--duration", type=float, default=25.0,
                   help="its simulated duration [s] (default 25, the tour)")
    p.add_argument("--timeout", type=float, default=900.0, help="give up after [s]")
    a = p.parse_args(args)
    r = bench_live(shlex.split(a.command), duration=a.duration, timeout=a.timeout)
    step_to_message = (None if r.first_step_s is None or r.first_contact_message_s is None
                       else r.first_contact_message_s - r.first_step_s)
    print("mecanum-mj " + " ".join(r.command))
    print(f"  command entered (imports done) {_fmt(r.main_s)}")
    print(f"  first connection accepted      {_fmt(r.connect_s)}")
    print(f"  first advertise                {_fmt(r.advertise_s)}  ({r.channels} channels;"
          " goal: within 2 s)")
    print(f"  contact model's first step     {_fmt(r.first_step_s)}")
    print(f"  first contact-model message    {_fmt(r.first_contact_message_s)}  "
          f"({_fmt(step_to_message)} after the first step; goal: within 1 s)")
    print(f"  late client joined             {_fmt(r.late_join_s)}, received: "
          f"{', '.join(r.late_got) or 'nothing'} (goal: {', '.join(LATCHED)})")
    print(f"  messages equal the MCAP's      {r.same_as_mcap}")
    print(f"  exit status                    {r.exit_status}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
