"""A live view of a run in the Foxglove app, through foxglove-sdk's WebSocket server
(protocol ``foxglove.sdk.v1``).

:class:`LiveServer` serves on its own ``foxglove.Context`` (nothing else logged in the
process reaches it). :meth:`LiveServer.tee` wraps the MCAP writer of
:class:`~mecanum_mj.log.McapRunWriter`, so every schema, channel and message the file gets
is served too, with the same bytes: the live view has exactly the MCAP's channels,
advertised together once the writer has set them up (one registered later, a camera's, with
the next message). Messages are paced: one at log time t [s] is sent no
earlier than ``(t - t_a) / speed`` seconds of wall time after the anchor message at t_a,
the first one, or the latest one that came late (a run computed slower than ``speed`` is
sent as it comes, never faster afterwards to catch up). The latest message of each latched
topic (:meth:`LiveServer.latch`: the scene, the phase) is sent again when a client
subscribes to it, so a client that joins late sees them.
"""

from __future__ import annotations

import dataclasses
import socket
import sys
import threading
import time
import types
from collections.abc import Iterable
from typing import Any

import foxglove
from foxglove.websocket import ChannelView, Client, ServerListener

from analytic.core.errors import ParameterError

DEFAULT_HOST = "127.0.0.1"
"""Loopback: the run is not served beyond this machine unless asked."""
DEFAULT_PORT = 8765
"""Foxglove's default WebSocket port."""


@dataclasses.dataclass(frozen=True, slots=True)
class LiveOptions:
    """How to serve a run live.

    Attributes:
      host: Address to bind (loopback by default).
      port: TCP port; 0 picks a free one.
      speed: Simulated seconds per wall-clock second (1 = real time), > 0.
    """

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    speed: float = 1.0

    def __post_init__(self) -> None:
        if not (isinstance(self.port, int) and 0 <= self.port < 65536):
            raise ParameterError("port", self.port, "must be an integer in [0, 65535]")
        if not (isinstance(self.speed, int | float) and 0 < self.speed < float("inf")):
            raise ParameterError("speed", self.speed, "must be a finite number > 0")


def _check_host(host: str) -> None:
    """Refuse a host that is no address of this machine (unresolvable, or one a socket
    cannot bind), before the server blames the port for it."""
    try:
        family, kind, _, _, address = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)[0]
        with socket.socket(family, kind) as probe:
            probe.bind((address[0], 0))
    except OSError as exc:  # socket.gaierror too
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise ParameterError("--live-host", host, f"must be an address of this machine to "
                             f"serve on ({reason})") from None


class _Latched(ServerListener):
    """The server's listener (called on the server's thread): sends the latest message of
    a latched topic again to a client that subscribes to it, and counts the subscribers of
    every topic."""

    def __init__(self) -> None:
        self.topics: set[str] = set()
        self.latest: dict[str, tuple[foxglove.Channel, int, bytes]] = {}
        self.subscribed: set[tuple[int, str]] = set()
        self.lock = threading.Lock()

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        with self.lock:
            latest = self.latest.get(channel.topic)
            self.subscribed.add((client.id, channel.topic))
        if latest is not None:
            target, log_time, data = latest
            target.log(data, log_time=log_time)

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        with self.lock:
            self.subscribed.discard((client.id, channel.topic))

    def keep(self, topic: str, channel: foxglove.Channel, log_time: int, data: bytes) -> None:
        if topic in self.topics:
            with self.lock:
                self.latest[topic] = (channel, log_time, data)

    def clear(self) -> None:
        with self.lock:
            self.latest.clear()


class LiveServer:
    """A Foxglove WebSocket server for one run (a context manager).

    Args:
      options: Host, port and pacing (:class:`LiveOptions`).
      name: Server name shown in the app.
    """

    def __init__(self, options: LiveOptions | None = None, *, name: str = "mecanum-mj") -> None:
        self.options = options or LiveOptions()
        _check_host(self.options.host)
        self._context = foxglove.Context()
        self._latched = _Latched()
        try:
            self._server = foxglove.start_server(name=name, host=self.options.host,
                                                 port=self.options.port,
                                                 context=self._context,
                                                 server_listener=self._latched)
        except Exception as exc:  # the SDK raises its own error types for a busy port
            raise ParameterError("--live-port", self.options.port,
                                 f"could not serve on {self.options.host} ({exc}); pick "
                                 "another port") from None
        self._schemas: dict[int, foxglove.Schema] = {}
        self._channels: dict[int, foxglove.Channel] = {}
        self._pending: dict[int, tuple[str, str, foxglove.Schema | None]] = {}
        self._topics: dict[int, str] = {}
        self._anchor: tuple[float, int] | None = None

    @property
    def port(self) -> int:
        """The TCP port served."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        """The WebSocket address, ``ws://host:port``."""
        return f"ws://{self.options.host}:{self.port}"

    @property
    def topics(self) -> tuple[str, ...]:
        """The topics of the channels advertised now, in the order they were."""
        return tuple(topic for key, topic in self._topics.items() if key in self._channels)

    def subscribers(self) -> dict[str, int]:
        """Topic -> number of clients subscribed to it now (topics with none left out)."""
        with self._latched.lock:
            pairs = list(self._latched.subscribed)
        counts: dict[str, int] = {}
        for _, topic in pairs:
            counts[topic] = counts.get(topic, 0) + 1
        return counts

    def app_url(self) -> str:
        """The Foxglove app link that opens this server."""
        return str(self._server.app_url())

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Keep a schema; returns its id (as ``mcap.writer.Writer.register_schema``)."""
        key = len(self._schemas) + 1
        self._schemas[key] = foxglove.Schema(name=name, encoding=encoding, data=data)
        return key

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """Keep a channel to advertise (:meth:`advertise`, or the first :meth:`log`);
        returns its id (as ``Writer.register_channel``)."""
        key = len(self._topics) + 1
        self._pending[key] = (topic, message_encoding, self._schemas.get(schema_id))
        self._topics[key] = topic
        return key

    def advertise(self) -> None:
        """Advertise the channels registered since the last call, back to back.

        Back to back because foxglove-sdk 0.30 now and then refuses ("Unknown channel ID")
        a subscription sent at once on the advertisement of a channel made while a client
        is connected; channels made one by one, with Python work between them, meet it
        far more often than a burst."""
        pending, self._pending = self._pending, {}
        for key, (topic, encoding, schema) in pending.items():
            self._channels[key] = foxglove.Channel(topic, schema=schema,
                                                   message_encoding=encoding,
                                                   context=self._context)

    def latch(self, topics: Iterable[str]) -> None:
        """Send the latest message of each of ``topics`` again to every client that
        subscribes to it later (a late joiner gets the scene and the current phase).

        The SDK sends to all of a channel's subscribers, so one already subscribed gets
        that message twice."""
        self._latched.topics.update(topics)

    def log(self, channel_id: int, log_time: int, data: bytes) -> None:
        """Send one message [log time in ns], after waiting for its turn at the set speed.

        A message earlier than the anchor (a new run) or later than its turn (the run is
        computed slower than the set speed) becomes the anchor and goes at once."""
        if self._pending:
            self.advertise()
        now = time.monotonic()
        if self._anchor is None or log_time < self._anchor[1]:
            self._anchor = (now, log_time)
        wall0, ns0 = self._anchor
        delay = wall0 + (log_time - ns0) * 1e-9 / self.options.speed - now
        if delay > 0:
            time.sleep(delay)
        elif delay < 0:
            self._anchor = (now, log_time)
        channel = self._channels[channel_id]
        channel.log(data, log_time=log_time)
        self._latched.keep(self._topics[channel_id], channel, log_time, data)

    def tee(self, writer: Any) -> _Tee:
        """``writer`` (an ``mcap.writer.Writer``) with every schema, channel and message
        also served here; the channels of an earlier tee (the previous run of a command
        that runs several) are closed first, so the app sees one run's channels."""
        self._close_channels()
        return _Tee(writer, self)

    def hold(self, poll_s: float = 0.5) -> None:
        """Keep serving until interrupted (Ctrl-C, SIGTERM): the run's channels stay
        advertised and a client joining now still gets the latched messages. Returns only
        by the interrupt, which propagates."""
        print(f"live view: still serving {self.url}; Ctrl-C to stop", file=sys.stderr,
              flush=True)
        while True:
            time.sleep(poll_s)

    def _close_channels(self) -> None:
        for channel in self._channels.values():
            channel.close()
        self._channels.clear()
        self._pending.clear()
        self._schemas.clear()
        self._topics.clear()
        self._latched.clear()

    def close(self) -> None:
        """Stop serving."""
        self._close_channels()
        self._server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        self.close()


class _Tee:
    """An MCAP writer that also feeds a :class:`LiveServer` (same ids on both sides)."""

    def __init__(self, writer: Any, live: LiveServer) -> None:
        self._writer, self._live = writer, live
        self._schema_ids: dict[int, int] = {0: 0}
        self._channel_ids: dict[int, int] = {}

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        key = self._writer.register_schema(name=name, encoding=encoding, data=data)
        self._schema_ids[key] = self._live.register_schema(name, encoding, data)
        return int(key)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        key = self._writer.register_channel(topic=topic, message_encoding=message_encoding,
                                            schema_id=schema_id)
        self._channel_ids[key] = self._live.register_channel(topic, message_encoding,
                                                             self._schema_ids[schema_id])
        return int(key)

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        self._writer.add_message(channel_id, log_time, data, publish_time, sequence)
        self._live.log(self._channel_ids[channel_id], log_time, data)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._writer, name)


__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "LiveOptions", "LiveServer"]
