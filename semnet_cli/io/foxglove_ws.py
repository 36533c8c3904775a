"""A client of the Foxglove WebSocket protocol (docs/live.md): how semnet reaches a running robot.

``foxglove_bridge`` (and the server of ``foxglove-sdk`` that ``semnet simulate --serve``
runs) speaks this protocol: after the handshake the server sends ``serverInfo`` (its
capabilities) and ``advertise`` messages (JSON text frames), each channel with its topic,
message encoding (``cdr`` for ROS 2) and schema (the ROS 2 ``.msg`` definition text). A
client ``subscribe``\\ s to channels by id and then receives binary frames:

=========  ==========================================================================
opcode     layout (little-endian)
=========  ==========================================================================
``0x01``   message data: uint32 subscription id, uint64 receive time (ns), payload
``0x02``   time: uint64 the server's clock (ns), with the ``time`` capability
=========  ==========================================================================

With the ``clientPublish`` capability a client ``advertise``\\ s channels of its own and
sends binary frames ``0x01``: uint32 client channel id, payload (how ``/cmd_vel`` reaches
the robot). The subprotocol is ``foxglove.sdk.v1`` (bridge 3.x, the SDK) or
``foxglove.websocket.v1`` (bridge 2.x); both are offered.

:class:`FoxgloveClient` runs the connection on an asyncio loop in a thread of its own and
hands frames to the caller through a bounded queue: a consumer slower than the robot
never grows memory, the frames that do not fit are dropped and counted. A dropped
connection is retried with a bounded backoff for ``reconnect_s`` seconds; on success the
wanted topics are subscribed again (by topic: channel ids may change) and the client's
channels advertised again, and the gap is reported.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import queue
import struct
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import websockets
from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidURI
from websockets.typing import Subprotocol

from semnet_cli.errors import SemnetError

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
OP_MESSAGE_DATA = 0x01
OP_TIME = 0x02
#: Frames held for a slow consumer before new ones are dropped (about 40 s of a robot's
#: sensors at 100 messages per second).
DEFAULT_QUEUE_SIZE = 4096
#: The longest a lost connection is retried, in seconds.
DEFAULT_RECONNECT_S = 5.0
#: Backoff between two connection attempts: from the first to the largest, doubling.
BACKOFF_S = (0.05, 0.5)
#: The largest frame accepted (a point cloud or image topic is never subscribed by semnet,
#: but a scan of many beams may be big).
MAX_FRAME_BYTES = 64 * 1024 * 1024

_MESSAGE_HEADER = struct.Struct("<BIQ")
_TIME = struct.Struct("<BQ")
_CLIENT_HEADER = struct.Struct("<BI")


class LiveError(SemnetError):
    """The robot's server cannot be reached, or said something that is not the protocol."""


@dataclass(frozen=True)
class Channel:
    """One channel of the protocol: one the server advertised (:func:`parse_channel`), or
    one this client advertises to publish on (:meth:`to_json`, the inverse)."""

    id: int
    topic: str
    encoding: str
    schema_name: str
    schema: str
    schema_encoding: str

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "topic": self.topic,
            "encoding": self.encoding,
            "schemaName": self.schema_name,
            "schema": self.schema,
            "schemaEncoding": self.schema_encoding,
        }


@dataclass(frozen=True)
class Frame:
    """What the consumer gets: a message (``topic``, ``t_ns``: the frame's receive time,
    ``data``), the server's clock (``kind`` ``time``), or the end (``closed``, ``reason``)."""

    kind: str
    t_ns: int = 0
    topic: str = ""
    data: bytes = b""
    reason: str = ""
    arrival_s: float = 0.0  #: time.perf_counter() when the frame arrived (for latency figures)


@dataclass
class ClientStats:
    """What happened on the connection, for the user's report."""

    dropped: int = 0  #: frames the bounded queue had no room for
    reconnects: int = 0
    gaps_s: list[float] = field(default_factory=list)  #: how long each lost connection lasted
    bad_frames: int = 0  #: binary frames that are not the protocol's, skipped


def parse_binary(frame: bytes) -> tuple[int, int, int, bytes] | None:
    """A server binary frame as (opcode, subscription id, time ns, payload); None when
    it is not one of the two this client reads (a frame cut short, an unknown opcode)."""
    if not frame:
        return None
    op = frame[0]
    if op == OP_MESSAGE_DATA and len(frame) >= _MESSAGE_HEADER.size:
        _, sub_id, t_ns = _MESSAGE_HEADER.unpack_from(frame)
        return op, sub_id, t_ns, frame[_MESSAGE_HEADER.size :]
    if op == OP_TIME and len(frame) >= _TIME.size:
        return op, 0, _TIME.unpack_from(frame)[1], b""
    return None


def client_message(channel_id: int, payload: bytes) -> bytes:
    """A client's binary message-data frame on one of its advertised channels."""
    return _CLIENT_HEADER.pack(OP_MESSAGE_DATA, channel_id) + payload


def parse_channel(raw: Any) -> Channel | None:
    """One entry of an ``advertise`` message (None: not a channel of the protocol)."""
    if not isinstance(raw, dict):
        return None
    cid, topic = raw.get("id"), raw.get("topic")
    if isinstance(cid, bool) or not isinstance(cid, int) or not isinstance(topic, str) or not topic:
        return None
    schema = raw.get("schema", "")
    return Channel(
        cid,
        topic,
        str(raw.get("encoding", "")),
        str(raw.get("schemaName", "")),
        schema if isinstance(schema, str) else "",
        str(raw.get("schemaEncoding") or ""),
    )


class FoxgloveClient:
    """One connection to a Foxglove WebSocket server (module docstring).

    :meth:`connect` blocks until the server has said who it is and advertised its channels
    (or raises a one-line :class:`LiveError` after ``connect_timeout`` seconds);
    :meth:`subscribe` names the topics wanted; :meth:`get` hands out frames in order.
    """

    def __init__(
        self,
        url: str,
        *,
        queue_size: int = DEFAULT_QUEUE_SIZE,
        connect_timeout: float = 5.0,
        reconnect_s: float = DEFAULT_RECONNECT_S,
        settle_s: float = 0.2,
    ) -> None:
        self.url = url
        self.connect_timeout = connect_timeout
        self.reconnect_s = reconnect_s
        self.settle_s = settle_s  #: quiet time after the last advertisement before connect() returns
        self.stats = ClientStats()
        self.channels: dict[int, Channel] = {}
        self.capabilities: list[str] = []
        self.subprotocol: str | None = None
        self.server_name = ""
        self._frames: queue.Queue[Frame] = queue.Queue(maxsize=max(1, queue_size))
        self._wanted: set[str] = set()
        self._subscriptions: dict[int, str] = {}  #: subscription id -> topic
        self._subscribed_channels: set[int] = set()
        self._next_sub = 1
        self._client_channels: dict[str, Channel] = {}
        self._loop = asyncio.new_event_loop()
        self._ws: ClientConnection | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._advertised_at = 0.0
        self._closing = False
        self._closed_reason: str | None = None
        self._error: str | None = None
        self._on_publish_error: Callable[[str], None] | None = None

    # ------------------------------------------------------------------ consumer side
    def connect(self) -> None:
        """Connect, and wait for the server's advertisements (module docstring)."""
        self._thread = threading.Thread(target=self._run, name="semnet-live", daemon=True)
        self._thread.start()
        deadline = time.monotonic() + self.connect_timeout
        while not self._ready.wait(0.02):
            if self._error is not None or time.monotonic() > deadline:
                reason = self._error or f"no answer within {self.connect_timeout:g} s"
                self.close()
                raise LiveError(f"cannot connect to the robot's server ({reason})", self.url)
        # the advertisements follow serverInfo at once; wait until they have settled
        while time.monotonic() - self._advertised_at < self.settle_s and time.monotonic() < deadline:
            time.sleep(0.02)

    def subscribe(self, topics: list[str]) -> None:
        """Receive the messages of these topics (now, and after a reconnection)."""
        self._wanted.update(topics)
        self._call(self._subscribe_wanted())

    def advertise(self, topic: str, encoding: str, schema_name: str, schema: str, schema_encoding: str) -> None:
        """Advertise a channel of this client, to publish on (the ``clientPublish`` capability)."""
        if "clientPublish" not in self.capabilities:
            raise LiveError("the robot's server does not let clients publish (no clientPublish capability)", self.url)
        channel = Channel(len(self._client_channels) + 1, topic, encoding, schema_name, schema, schema_encoding)
        self._client_channels[topic] = channel
        self._call(self._send_json({"op": "advertise", "channels": [channel.to_json()]}))

    def advertised(self, topic: str) -> bool:
        """Whether this client has advertised a channel on ``topic``."""
        return topic in self._client_channels

    def publish(self, topic: str, payload: bytes, wait_s: float | None = None) -> bool:
        """Send one message on an advertised channel; with ``wait_s``, wait until it is sent
        (False: not connected, or not sent in time)."""
        channel = self._client_channels[topic]
        future = asyncio.run_coroutine_threadsafe(self._send(client_message(channel.id, payload)), self._loop)
        if wait_s is None:
            return True
        try:
            return bool(future.result(wait_s))
        except (TimeoutError, asyncio.CancelledError):
            return False

    def get(self, timeout: float) -> Frame | None:
        """The next frame, or None when none came within ``timeout`` seconds; after the
        last frame of a connection that cannot be regained, a ``closed`` frame."""
        try:
            return self._frames.get(timeout=timeout)
        except queue.Empty:
            if self._closed_reason is not None and self._frames.empty():
                return Frame("closed", reason=self._closed_reason)
            return None

    def close(self) -> None:
        """Close the connection and stop its thread."""
        self._closing = True
        if self._loop.is_running():
            ws = self._ws
            if ws is not None:
                with contextlib.suppress(RuntimeError):
                    asyncio.run_coroutine_threadsafe(ws.close(), self._loop).result(2.0)
            with contextlib.suppress(RuntimeError):
                self._loop.call_soon_threadsafe(self._loop.stop)
        if self._thread is not None:
            self._thread.join(5.0)

    def __enter__(self) -> FoxgloveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _call(self, coro: Any) -> None:
        asyncio.run_coroutine_threadsafe(coro, self._loop).result(self.connect_timeout)

    # ------------------------------------------------------------------ the loop's side
    def _run(self) -> None:
        asyncio.set_event_loop(self._loop)
        task = self._loop.create_task(self._session())
        try:
            self._loop.run_forever()
        finally:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError, ConnectionClosed, OSError):
                self._loop.run_until_complete(task)
            self._loop.close()

    async def _open(self) -> ClientConnection:
        return await connect(
            self.url,
            subprotocols=[Subprotocol(p) for p in SUBPROTOCOLS],
            open_timeout=self.connect_timeout,
            max_size=MAX_FRAME_BYTES,
            ping_interval=None,  # the bridge answers pings, the SDK too; a robot's link may be slow
            compression=None,
        )

    async def _session(self) -> None:
        first = True
        while not self._closing:
            try:
                ws = await self._open()
            except (OSError, InvalidHandshake, InvalidURI, TimeoutError, ValueError) as exc:
                if first:
                    self._error = _describe(exc)
                    return
                if not await self._reconnect_wait():
                    return
                continue
            lost_at = None if first else self._lost_at
            self._ws, self.subprotocol = ws, ws.subprotocol
            if lost_at is not None:
                self.stats.reconnects += 1
                self.stats.gaps_s.append(time.monotonic() - lost_at)
            first = False
            with contextlib.suppress(ConnectionClosed):
                await self._receive(ws)
            self._ws = None
            if self._closing:  # (set by close() from the consumer's thread meanwhile)
                return  # type: ignore[unreachable]
            self._lost_at = time.monotonic()
            self._subscriptions.clear()
            self._subscribed_channels.clear()
            self.channels.clear()
            if not await self._reconnect_wait():
                return

    _lost_at = 0.0

    async def _reconnect_wait(self) -> bool:
        """Wait before the next attempt; False (and the end reported) once ``reconnect_s`` is spent."""
        waited = time.monotonic() - self._lost_at
        if waited >= self.reconnect_s or self._closing:
            self._closed_reason = f"the connection was lost and not regained within {self.reconnect_s:g} s"
            return False
        attempt = min(BACKOFF_S[1], BACKOFF_S[0] * 2 ** min(10, int(waited / BACKOFF_S[0]).bit_length()))
        await asyncio.sleep(min(attempt, max(0.0, self.reconnect_s - waited)))
        return True

    async def _receive(self, ws: ClientConnection) -> None:
        async for frame in ws:
            if isinstance(frame, str):
                await self._on_text(frame)
            else:
                self._on_binary(frame)

    async def _on_text(self, text: str) -> None:
        try:
            message = json.loads(text)
        except ValueError:
            return
        if not isinstance(message, dict):
            return
        op = message.get("op")
        if op == "serverInfo":
            caps = message.get("capabilities")
            self.capabilities = [str(c) for c in caps] if isinstance(caps, list) else []
            self.server_name = str(message.get("name", ""))
            self._advertised_at = time.monotonic()
            self._ready.set()
            for own in self._client_channels.values():  # after a reconnection
                await self._send_json({"op": "advertise", "channels": [own.to_json()]})
        elif op == "advertise":
            for raw in message.get("channels") or []:
                channel = parse_channel(raw)
                if channel is not None:
                    self.channels[channel.id] = channel
            self._advertised_at = time.monotonic()
            await self._subscribe_wanted()
        elif op == "unadvertise":
            for cid in message.get("channelIds") or []:
                if isinstance(cid, int):
                    self.channels.pop(cid, None)
                    self._subscribed_channels.discard(cid)

    def _on_binary(self, frame: bytes) -> None:
        parsed = parse_binary(frame)
        if parsed is None:
            self.stats.bad_frames += 1
            return
        op, sub_id, t_ns, payload = parsed
        now = time.perf_counter()
        if op == OP_TIME:
            self._put(Frame("time", t_ns, arrival_s=now))
            return
        topic = self._subscriptions.get(sub_id)
        if topic is None:
            self.stats.bad_frames += 1
            return
        self._put(Frame("message", t_ns, topic, payload, arrival_s=now))

    def _put(self, frame: Frame) -> None:
        try:
            self._frames.put_nowait(frame)
        except queue.Full:
            self.stats.dropped += 1

    async def _subscribe_wanted(self) -> None:
        subs = []
        for channel in sorted(self.channels.values(), key=lambda c: c.id):
            if channel.topic in self._wanted and channel.id not in self._subscribed_channels:
                sub_id, self._next_sub = self._next_sub, self._next_sub + 1
                self._subscriptions[sub_id] = channel.topic
                self._subscribed_channels.add(channel.id)
                subs.append({"id": sub_id, "channelId": channel.id})
        if subs:
            await self._send_json({"op": "subscribe", "subscriptions": subs})

    async def _send_json(self, message: dict[str, Any]) -> bool:
        return await self._send(json.dumps(message))

    async def _send(self, data: str | bytes) -> bool:
        ws = self._ws
        if ws is None:
            return False
        try:
            await ws.send(data)
        except ConnectionClosed:
            return False
        return True


def _describe(exc: BaseException) -> str:
    if isinstance(exc, InvalidURI):
        return "not a ws:// address"
    if isinstance(exc, websockets.exceptions.NegotiationError):
        return f"the server speaks none of the subprotocols {', '.join(SUBPROTOCOLS)}"
    if isinstance(exc, InvalidHandshake):
        return f"not a Foxglove WebSocket server ({exc})"
    if isinstance(exc, TimeoutError):
        return "no answer to the handshake"
    return getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
