"""The live source (docs/live.md): a running ROS 2 robot read over the Foxglove WebSocket protocol.

``--live ws://HOST:PORT`` reads the robot through ``foxglove_bridge`` as a bag is read:
the same topic map (defaults, ``--topic``, ``--topics``) binds semnet's roles to the
advertised topics, the message types come from the advertised ``.msg`` schemas (through
rosbags, as for an MCAP file), and the same normaliser makes semnet's messages.

A message's time is the topic map's time choice (``--time``, the same one choice a bag is
read with: :attr:`~semnet_cli.io.topic_map.TopicMap.time`): ``record``, by default, is the
receive time the server stamps on each data frame (what ``ros2 bag record`` would have
logged); ``header`` is the message's header stamp (``std_msgs/Header``, the robot's
clock); a message of a type without a header keeps its record time.

A live stream survives its faults (:class:`LiveFaults`): a message that does not decode,
whose normaliser refuses it, or whose time goes back before the message taken last, is
skipped with a warning naming its topic, number and time, and counted. Memory stays
bounded: the client's queue is bounded (dropped frames are counted) and nothing is held
per message. The stream ends when a stop is requested (Ctrl-C, SIGTERM:
:mod:`semnet_cli.io.stop`), at ``max_duration`` seconds of message time, or when the
connection is lost and not regained within the reconnection window.
"""

from __future__ import annotations

import heapq
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, cast

from rosbags.typesys import Stores, get_typestore

from semnet_cli.errors import SemnetError
from semnet_cli.io.bags import (
    HEADER_WINDOW_NS,
    MCAP,
    TIE_ORDER,
    _register_definition,
    _Types,
    standard_types,
    tie_ranks,
)
from semnet_cli.io.foxglove_ws import Channel, FoxgloveClient, Frame, LiveError
from semnet_cli.io.jsonl import LineFaults
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.normalize import Bindings, ChannelInfo, Normalizer, bind, try_bind_roles
from semnet_cli.io.sampling import MAX_TIME_NS
from semnet_cli.io.stop import stop_requested
from semnet_cli.io.topic_map import HEADER, RECORD, RoleMap, TopicMap, default_map

#: The ROS clock (``use_sim_time``): a simulated robot publishes its time there after each
#: step's messages, so a clock message at t says that every message up to t has been sent.
CLOCK_TOPIC, CLOCK_TYPE = "/clock", "rosgraph_msgs/msg/Clock"
#: How long the consumer waits for a frame before it checks for a stop request.
POLL_S = 0.05


class LiveFaults(LineFaults):
    """The messages of a live stream that were skipped (place: message number, topic, time)."""

    def warnings(self) -> list[str]:
        out = [f"{self.name}: message {n}: {message}; message skipped" for n, message in self.first]
        if self.count > len(self.first):
            out.append(f"{self.name}: {self.count - len(self.first)} more bad message(s) skipped")
        return out


@dataclass
class LiveStats:
    """What a live stream did, reported at its end."""

    messages: int = 0
    time_frames: int = 0
    end: str = ""  #: why the stream ended

    def warnings(self, client: FoxgloveClient, name: str) -> list[str]:
        out = []
        s = client.stats
        if s.dropped:
            out.append(f"{name}: {s.dropped} frame(s) dropped: semnet read slower than the robot sent")
        for gap in s.gaps_s:
            out.append(f"{name}: the connection was lost for {gap:.3g} s and regained")
        if s.bad_frames:
            out.append(f"{name}: {s.bad_frames} binary frame(s) that are not the protocol's, skipped")
        if self.end:
            out.append(f"{name}: {self.end}")
        return out


def _channel_types(channels: list[Channel], name: str) -> tuple[list[ChannelInfo], _Types]:
    """The advertised channels as the normaliser's ChannelInfo (count 1: advertised) and a
    typestore from their schemas."""
    store = get_typestore(Stores.EMPTY)
    unknown: dict[str, str] = {}
    infos: dict[str, ChannelInfo] = {}
    for c in sorted(channels, key=lambda c: c.id):
        if c.topic in infos:
            continue
        if c.encoding == "cdr" and c.schema and c.schema_name not in store.fielddefs:
            why = _register_definition(store, c.schema_name, c.schema_encoding or "ros2msg", c.schema)
            if why is not None:
                unknown[c.schema_name] = why
        infos[c.topic] = ChannelInfo(c.topic, c.schema_name, c.encoding, 1)
    types = _Types(store, lambda: standard_types(MCAP, None)[0], name, unknown)  # (for a channel without a schema)
    return [infos[t] for t in sorted(infos)], types


def header_stamp_ns(data: bytes) -> int | None:
    """The header stamp of a CDR message whose first field is a std_msgs/Header (or the
    time of a rosgraph_msgs/Clock: the same first 8 bytes)."""
    if len(data) < 12:
        return None
    little = data[1] & 1
    sec, nanosec = cast("tuple[int, int]", struct.unpack_from("<iI" if little else ">iI", data, 4))
    if sec < 0 or nanosec >= NS_PER_S:
        return None
    return sec * NS_PER_S + nanosec


@dataclass
class LiveSource:
    """A robot's server with the topic map bound to its advertised topics."""

    name: str
    client: FoxgloveClient
    bindings: Bindings
    types: _Types
    time_mode: str = RECORD
    max_duration_ns: int | None = None
    faults: LiveFaults = field(init=False)
    stats: LiveStats = field(default_factory=LiveStats)
    arrival_s: float = 0.0  #: when the frame of the event last given out arrived (perf_counter)

    def __post_init__(self) -> None:
        self.faults = LiveFaults(self.name)
        #: the messages held for the order: (time, role rank, topic, payload, number, arrival)
        self._held: list[tuple[int, int, str, bytes, int, float]] = []
        self._ranks = tie_ranks({b.channel.topic: role for role, b in self.bindings.roles.items()})
        self._normalizer = Normalizer(self.bindings, self.name)
        self._last: tuple[int, int, str, bytes] | None = None  #: the message let out last
        self._first_ns: int | None = None
        self._over = False  #: max_duration reached: nothing more is let out
        #: the header stamp's reader of each topic whose type has one (``--time header``)
        self._stamps = {b.channel.topic: self.types.stamp_reader(b.channel) for b in self.bindings.roles.values()}

    @property
    def topics(self) -> list[str]:
        return [b.channel.topic for b in self.bindings.roles.values()] + [c.topic for c in self.bindings.passthrough]

    @property
    def has_clock(self) -> bool:
        """Whether the robot publishes the ROS clock (:data:`CLOCK_TOPIC`)."""
        return any(c.topic == CLOCK_TOPIC and c.schema_name == CLOCK_TYPE for c in self.client.channels.values())

    def start(self) -> None:
        self.client.subscribe(self.topics + ([CLOCK_TOPIC] if self.has_clock else []))

    def events(self) -> Iterator[LogMessage | int]:
        """semnet's messages in semnet's order, and the robot's clock (an int, ns: a
        message on :data:`CLOCK_TOPIC`, which follows the messages up to it in the same
        ordered stream; the protocol's ``time`` frames may overtake data, so they are only
        counted); ends as the module docstring says.

        The order is a bag's (``io/bags.py``: ``ordered``): by message time, then role
        (:data:`~semnet_cli.io.bags.TIE_ORDER`), then topic, then payload bytes. A message
        is let out once every later one must come after it: when a message recorded later
        than its time (plus :data:`~semnet_cli.io.bags.HEADER_WINDOW_NS` with ``--time
        header``) arrives, when the clock reaches it, or at the end. One that comes too
        late for that order is skipped (a fault)."""
        window = HEADER_WINDOW_NS if self.time_mode == HEADER else 0
        number = 0
        while True:
            if stop_requested():
                self.stats.end = f"stopped ({stop_requested()})"
                break
            frame = self.client.get(POLL_S)
            if frame is None:
                continue
            if frame.kind == "closed":
                self.stats.end = frame.reason
                break
            if frame.kind == "time":
                self.stats.time_frames += 1
                continue
            if frame.topic == CLOCK_TOPIC:
                clock_ns = header_stamp_ns(frame.data)  # (a Clock is one builtin_interfaces/Time)
                if clock_ns is None:
                    continue
                yield from self._release(clock_ns + 1)
                if self._last is not None and clock_ns >= self._last[0]:
                    self.arrival_s = frame.arrival_s
                    yield clock_ns
                continue
            number += 1
            t_ns = frame.t_ns
            try:
                t_ns = self._time(frame)
                item = (t_ns, self._ranks.get(frame.topic, len(TIE_ORDER)), frame.topic, frame.data)
                if self._last is not None and item < self._last:
                    raise ValueError(
                        f"its time goes back ({t_ns / NS_PER_S:.9g} s after {self._last[0] / NS_PER_S:.9g} s)"
                    )
            except ValueError as exc:
                self.faults.add(number, f"{frame.topic} at {t_ns / NS_PER_S:.9g} s: {exc}")
                continue
            heapq.heappush(self._held, (*item, number, frame.arrival_s))
            yield from self._release(frame.t_ns - window)
            if self._over:
                return
        yield from self._release(None)

    def _release(self, horizon: int | None) -> Iterator[LogMessage]:
        """The held messages whose time is before ``horizon`` (None: all), in order,
        normalised; at ``max_duration`` the stream's end is set and nothing more let out."""
        while self._held and (horizon is None or self._held[0][0] < horizon) and not self._over:
            t_ns, rank, topic, data, number, arrival_s = heapq.heappop(self._held)
            self._last = (t_ns, rank, topic, data)
            try:
                message = self._normalizer.message(topic, t_ns, data)
            except (SemnetError, ValueError) as exc:
                reason = exc.message if isinstance(exc, SemnetError) else str(exc)
                self.faults.add(number, f"{topic} at {t_ns / NS_PER_S:.9g} s: {reason}")
                continue
            if message is None:
                continue
            if self._first_ns is None:
                self._first_ns = t_ns
            if self.max_duration_ns is not None and t_ns - self._first_ns > self.max_duration_ns:
                self.stats.end = f"reached --max-duration ({self.max_duration_ns / NS_PER_S:g} s)"
                self._over = True
                return
            self.stats.messages += 1
            self.arrival_s = arrival_s
            yield message

    def messages(self) -> Iterator[LogMessage]:
        """semnet's messages only (the recording's and ``perform``'s stream)."""
        for event in self.events():
            if not isinstance(event, int):
                yield event

    def _time(self, frame: Frame) -> int:
        """The message's time: its record time, or (``header``) its header stamp when its
        type has one, as a bag's message is timed (``io/bags.py``: ``_time_of``); a stamp
        that cannot be read is the message's fault (ValueError)."""
        read = self._stamps.get(frame.topic) if self.time_mode == HEADER else None
        if read is None:
            return frame.t_ns
        try:
            t_ns = read(frame.data)
        except struct.error:
            raise ValueError("message too short for its header stamp") from None
        if not 0 <= t_ns <= MAX_TIME_NS:
            raise ValueError(f"header stamp {t_ns} ns is not a time in [0, 2^62]")
        return t_ns

    def warnings(self) -> list[str]:
        return self.stats.warnings(self.client, self.name)

    def close(self) -> None:
        self.client.close()


def connect_live(
    url: str, *, connect_timeout: float = 5.0, reconnect_s: float | None = None, queue_size: int | None = None
) -> FoxgloveClient:
    """Connect to a robot's server and wait for its advertisements (a one-line error if it does not answer)."""
    kwargs: dict[str, Any] = {"connect_timeout": connect_timeout}
    if reconnect_s is not None:
        kwargs["reconnect_s"] = reconnect_s
    if queue_size is not None:
        kwargs["queue_size"] = queue_size
    client = FoxgloveClient(url, **kwargs)
    client.connect()
    return client


def open_live(
    url: str,
    topic_map: TopicMap | None = None,
    *,
    skip_roles: tuple[str, ...] = (),
    client: FoxgloveClient | None = None,
    max_duration_s: float | None = None,
    connect_timeout: float = 5.0,
    reconnect_s: float | None = None,
) -> LiveSource:
    """Connect, bind the map to the advertised topics (every check before a message is read)
    and subscribe; message times by the map's time choice (module docstring). ``skip_roles``
    are left unread (``perform --drive`` reads no command topic: it knows what it commanded)."""
    client = client or connect_live(url, connect_timeout=connect_timeout, reconnect_s=reconnect_s)
    try:
        channels, types = _channel_types(list(client.channels.values()), url)
        topic_map = topic_map or default_map()
        if skip_roles:
            roles = dict(topic_map.roles)
            for role in skip_roles:
                roles[role] = RoleMap(role, ())
            topic_map = TopicMap(roles, topic_map.sources, topic_map.time)
        bindings = bind(topic_map, channels, types, url)
        max_ns = None if max_duration_s is None else round(max_duration_s * NS_PER_S)
        source = LiveSource(url, client, bindings, types, topic_map.time, max_ns)
        source.start()
    except BaseException:
        client.close()
        raise
    return source


def describe_live(url: str, topic_map: TopicMap | None = None, connect_timeout: float = 5.0) -> list[dict[str, Any]]:
    """``semnet inspect --live``: the advertised topics with their types, encodings and the
    role each feeds under the map (or why it cannot); nothing is subscribed."""
    client = connect_live(url, connect_timeout=connect_timeout)
    try:
        channels, types = _channel_types(list(client.channels.values()), url)
    finally:
        client.close()
    roles = try_bind_roles(topic_map or default_map(), channels, types)
    return [
        {"topic": c.topic, "type": c.msgtype, "encoding": c.encoding, "role": roles.get(c.topic, "")} for c in channels
    ]


__all__ = ["LiveError", "LiveSource", "describe_live", "open_live"]
