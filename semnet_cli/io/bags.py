"""Reading any raw log (docs/model.md §8): MCAP files, rosbag2 folders, sqlite3 ``.db3`` and ROS 1 bags.

Robots record ROS bags; semnet records MCAP files of JSON messages. This module opens
either kind, tells what it holds (topics, types, encodings, counts), and streams its
messages in time order, each decoded by the encoding its channel *declares* (never by a
guess at its bytes): ``json`` as JSON, ``cdr`` (ROS 2) and ``ros1`` from the message
definitions stored in the bag, through ``rosbags`` (pure Python, no ROS installation). A
bag without stored definitions (Humble's sqlite3 storage) is decoded with the standard
types of ROS 2 Humble or ROS 1 Noetic. The topic map (:mod:`semnet_cli.io.topic_map`) and
the normalisers (:mod:`semnet_cli.io.normalize`) turn the messages into semnet's own.

Which kind an ``--input`` is comes from the path itself: a folder with ``metadata.yaml``
is a rosbag2 bag (MCAP or sqlite3 storage, split files), and a file is told by its first
bytes (MCAP magic, SQLite header, ``#ROSBAG V2.0``). Everything streams: one MCAP chunk or
one sqlite3 cursor page at a time, so memory stays bounded however long the bag is.
"""

from __future__ import annotations

import functools
import heapq
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection, Nodetype
from rosbags.rosbag1 import ReaderError as Ros1ReaderError
from rosbags.rosbag2 import ReaderError as Ros2ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, TypesysError, get_types_from_idl, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from semnet_cli.errors import LogFormatError, SemnetError
from semnet_cli.io.cdr_fast import fast_decoder, standard_layout
from semnet_cli.io.foxglove import FOXGLOVE_SCAN_TOPIC
from semnet_cli.io.mcap_log import MCAP_MAGIC, iter_records, read_contents, require_regular_file
from semnet_cli.io.messages import NS_PER_S, LogMessage, decode_json
from semnet_cli.io.normalize import JSON, Bindings, ChannelInfo, Decoder, InputTypes, Normalizer, bind
from semnet_cli.io.normalize_block import BlockNormalizer
from semnet_cli.io.sampling import MAX_TIME_NS
from semnet_cli.io.topic_map import HEADER, TopicMap, default_map
from semnet_cli.io.yamlfile import load_yaml

MCAP = "mcap"
ROSBAG2 = "rosbag2"
DB3 = "db3"
ROS1 = "ros1"
KIND_NAMES = {
    MCAP: "MCAP log",
    ROSBAG2: "ROS 2 bag (rosbag2 folder)",
    DB3: "ROS 2 bag (sqlite3 .db3 file)",
    ROS1: "ROS 1 bag",
}
SUPPORTED = "an MCAP log, a rosbag2 folder (with metadata.yaml), a .db3 file or a ROS 1 .bag file"

_SQLITE_MAGIC = b"SQLite format 3\x00"
_ROS1_MAGIC = b"#ROSBAG V2.0"
#: What rosbags raises for a bag it cannot read (its own errors, a type system error, the
#: file system's): nothing broader, so that a bug of ours is never reported as a bad bag.
_ROSBAGS_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError, TypesysError, SerdeError, OSError)


def _first_line(exc: BaseException) -> str:
    """An exception's text as one line (rosbags' YAML and SQL errors span several)."""
    text = str(exc).strip()
    return text.splitlines()[0][:300] if text else type(exc).__name__


def detect_kind(path: str | Path) -> str:
    """The kind of a raw log (module docstring), or a one-line error saying what is supported."""
    p = Path(path)
    if not p.exists():
        raise SemnetError("no such file or folder", p)
    if p.is_dir():
        if (p / "metadata.yaml").is_file():
            return ROSBAG2
        raise SemnetError(f"is a folder without metadata.yaml, not a rosbag2 bag (give {SUPPORTED})", p)
    require_regular_file(p)
    with p.open("rb") as f:
        head = f.read(16)
    if head.startswith(MCAP_MAGIC) or p.suffix == ".mcap":
        return MCAP  # checked by check_mcap_file: empty, not MCAP, truncated
    if head.startswith(_SQLITE_MAGIC):
        return DB3
    if head.startswith(_ROS1_MAGIC):
        return ROS1
    if not head:
        raise SemnetError(f"empty file (give {SUPPORTED})", p)
    raise SemnetError(f"not a log semnet can read (give {SUPPORTED})", p)


@dataclass
class LogInfo:
    """What a raw log holds: its kind, topics (with types, encodings, counts) and time span."""

    path: str
    kind: str
    channels: list[ChannelInfo]
    message_count: int
    start_ns: int
    end_ns: int
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / NS_PER_S if self.message_count else 0.0


# ----------------------------------------------------------------------------- message types


def ros2_name(msgtype: str) -> str:
    """A type name as ROS 2 spells it: ROS 1's ``std_msgs/String`` is ``std_msgs/msg/String``
    (the name rosbags registers a ROS 1 definition under, and the one the topic map reads)."""
    parts = msgtype.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 and all(parts) else msgtype


#: The standard types of each distro a bag may name (rosbags' stores); Humble for a ROS 2
#: bag that names none or an unknown one, Noetic for ROS 1.
_DISTRO_STORES = {store.value.split("_", 1)[1]: store for store in Stores if "_" in store.value}


@functools.cache
def _standard_cdr() -> Typestore:
    """The definitions io/cdr_fast's readers are written for (the same in every ROS 2 distro
    rosbags knows: a bag's own definition is compared with them; only read, never added to).
    Made on first use: a command on semnet's own JSON logs never loads a distro's types."""
    return get_typestore(Stores.ROS2_HUMBLE)


def standard_types(kind: str, distro: str | None) -> tuple[Typestore, str]:
    """The standard types a bag without a stored definition is read with, and their distro."""
    if kind == ROS1:
        return get_typestore(Stores.ROS1_NOETIC), "noetic"
    name = (distro or "").strip().lower()
    store = _DISTRO_STORES.get(name)
    if store is None or store == Stores.ROS1_NOETIC:
        return get_typestore(Stores.ROS2_HUMBLE), "humble"
    return get_typestore(store), name


def _register_definition(store: Typestore, msgtype: str, fmt: str, data: str) -> str | None:
    """Register one stored message definition; the reason it cannot be, else None."""
    try:
        if fmt in ("ros2msg", "ros1msg"):
            store.register(get_types_from_msg(data, msgtype))
        elif fmt == "ros2idl":
            sep = "=" * 80 + "\n"
            parts = data.split(sep)[1:] if data.startswith(f"{sep}IDL: ") else [data]
            for part in parts:
                idl = part.split("\n", 1)[1] if part.startswith("IDL: ") else part
                store.register(get_types_from_idl(idl))
        else:
            return f"its schema encoding {fmt or 'none'!r} is not a ROS message definition"
    except TypesysError as exc:
        return f"its {fmt} definition does not parse ({_first_line(exc)})"
    return None


class _Types(InputTypes):
    """Decoders from the bag's stored definitions, else the standard types of its distro
    (a channel with an empty or missing schema), and the channels' encodings."""

    def __init__(
        self, store: Typestore, fallback: Callable[[], Typestore], path: str, unknown: dict[str, str] | None = None
    ) -> None:
        self.store = store
        self._make_fallback = fallback
        self.path = path
        self.unknown = unknown or {}  #: msgtype -> why its stored definition cannot be read

    @functools.cached_property
    def fallback(self) -> Typestore:
        """The standard types (made when first needed: most logs define every type they hold)."""
        return self._make_fallback()

    def _store_of(self, msgtype: str) -> Typestore | None:
        if msgtype in self.store.fielddefs:
            return self.store
        if msgtype in self.unknown:  # a stored definition that does not parse is not replaced by a guess
            return None
        return self.fallback if msgtype in self.fallback.fielddefs else None

    def decoder(self, channel: ChannelInfo) -> tuple[Decoder | None, str]:
        encoding, msgtype = channel.encoding, channel.msgtype
        if encoding == JSON:
            return decode_json, ""
        if encoding not in ("cdr", ROS1):
            return None, f"message encoding {encoding or 'none'!r}"
        store = self._store_of(msgtype)
        if store is None:
            return None, self.unknown.get(msgtype, f"no definition of {msgtype or 'its type'} in the bag")
        deserialize, wire = (store.deserialize_cdr, "CDR") if encoding == "cdr" else (store.deserialize_ros1, "ROS 1")

        def decode(data: bytes) -> Any:
            try:
                return deserialize(data, msgtype)
            except (SerdeError, struct.error, IndexError) as exc:
                raise ValueError(f"not a valid {wire} {msgtype} ({_first_line(exc)})") from None

        return decode, ""

    def fast_decoder(self, channel: ChannelInfo, decode: Decoder) -> Decoder | None:
        """io/cdr_fast's reader for a CDR channel of a type defined as the standard one."""
        store = self._store_of(channel.msgtype) if channel.encoding == "cdr" else None
        if store is None or not standard_layout(store.fielddefs, _standard_cdr().fielddefs, channel.msgtype):
            return None
        return fast_decoder(channel.msgtype, decode)

    def stamp_reader(self, channel: ChannelInfo) -> Callable[[bytes], int] | None:
        """Reads a message's header stamp (ns) from its bytes, for a type whose first field is
        a ``std_msgs/msg/Header``; None for other types and encodings (``--time header``)."""
        store = self._store_of(channel.msgtype) if channel.encoding in ("cdr", ROS1) else None
        defs = store.fielddefs.get(channel.msgtype) if store is not None else None
        if not defs or not defs[1]:
            return None
        name, (node, desc) = defs[1][0]
        if name != "header" or node != Nodetype.NAME or desc != "std_msgs/msg/Header":
            return None
        if channel.encoding == ROS1:  # uint32 seq, then time: uint32 sec, uint32 nsec
            ros1 = struct.Struct("<II")
            return lambda data: _stamp_ns(*ros1.unpack_from(data, 4))
        little, big = struct.Struct("<iI"), struct.Struct(">iI")  # after the 4-byte encapsulation header
        return lambda data: _stamp_ns(*(little if data[1:2] == b"\x01" else big).unpack_from(data, 4))

    def field_type(self, msgtype: str, path: tuple[str, ...]) -> tuple[str | None, str]:
        store = self._store_of(msgtype) or self.store
        current = msgtype
        for i, part in enumerate(path):
            defs = store.fielddefs.get(current)
            if defs is None:
                return None, f"no definition of {current}"
            fields = dict(defs[1])
            if part not in fields:
                return None, (
                    f"{current} has no field {part!r} (its fields: {', '.join(name for name, _ in defs[1]) or 'none'})"
                )
            node, desc = cast("tuple[Nodetype, Any]", fields[part])
            last = i == len(path) - 1
            if node == Nodetype.NAME:
                current = str(desc)
                if last:
                    return "", ""
                continue
            if node == Nodetype.BASE:
                if not last:
                    return None, f"{current}.{part} is a {desc[0]}, which has no field {path[i + 1]!r}"
                return str(desc[0]), ""
            inner_node, inner = desc[0]  # an array or sequence
            if not last:
                return None, f"{current}.{part} is an array, which has no field {path[i + 1]!r}"
            return (str(inner[0]) if inner_node == Nodetype.BASE else ""), ""
        return "", ""


def _stamp_ns(sec: int, nanosec: int) -> int:
    return sec * NS_PER_S + nanosec


# ----------------------------------------------------------------------------- MCAP files


def _mcap_info(path: Path) -> tuple[LogInfo, _Types]:
    contents = read_contents(path)  # the one reading of MCAP summaries (io/mcap_log.py)
    store = get_typestore(Stores.EMPTY)
    unknown: dict[str, str] = {}
    per_topic: dict[str, list[tuple[str, str, int]]] = {}
    ros1 = False
    for channel in contents.channels:
        msgtype = ros2_name(channel.schema_name) if channel.encoding == ROS1 else channel.schema_name
        ros1 = ros1 or channel.encoding == ROS1
        if channel.encoding in ("cdr", ROS1) and channel.schema_data and msgtype not in store.fielddefs:
            data = channel.schema_data.decode("utf-8", "replace")
            why = _register_definition(store, msgtype, channel.schema_encoding, data)
            if why is not None:
                unknown[msgtype] = why
        per_topic.setdefault(channel.topic, []).append((msgtype, channel.encoding, channel.count))
    distro = contents.metadata.get("rosbag2", {}).get("ros_distro")
    kind = ROS1 if ros1 else MCAP
    info = LogInfo(
        str(path),
        MCAP,
        _channels(per_topic),
        contents.message_count,
        contents.start_ns,
        contents.end_ns,
        contents.metadata,
    )
    return info, _Types(store, lambda: standard_types(kind, distro)[0], str(path), unknown)


def _channels(per_topic: dict[str, list[tuple[str, str, int]]]) -> list[ChannelInfo]:
    """One ChannelInfo per topic (a topic recorded from several connections is summed)."""
    out = []
    for topic in sorted(per_topic):
        entries = per_topic[topic]
        types = sorted({t for t, _, _ in entries})
        encodings = sorted({e for _, e, _ in entries})
        out.append(ChannelInfo(topic, " | ".join(types), " | ".join(encodings), sum(n for _, _, n in entries)))
    return out


#: One encoded message of an input: topic, record time (ns), bytes, and the publish time
#: the storage keeps (MCAP), else None.
RawMessage = tuple[str, int, bytes, int | None]


def _mcap_messages(path: Path, topics: list[str]) -> Iterator[RawMessage]:
    for _schema, channel, message in iter_records(path, topics):  # the one MCAP reading loop
        yield channel.topic, message.log_time, message.data, message.publish_time


# ----------------------------------------------------------------------------- ROS bags (rosbags)


def _check_time(t_ns: Any, topic: str, path: Path) -> int:
    """A record time as semnet reads it: an integer number of ns in [0, 2^62] (a hand-made
    sqlite3 bag may hold text or a negative number there)."""
    if type(t_ns) is not int or not 0 <= t_ns <= MAX_TIME_NS:
        raise LogFormatError(
            f"{topic}: message time {t_ns!r} is not a time in integer nanoseconds in [0, 2^62]", path
        ) from None
    return t_ns


@dataclass(frozen=True)
class _BagFolder:
    """What semnet reads of a rosbag2 folder's metadata.yaml before rosbags opens it."""

    distro: str | None
    files: tuple[Path, ...]


def _bag_folder(path: Path) -> _BagFolder:
    """metadata.yaml read with semnet's safe loader (a syntax error is one line with its
    line number), and its storage files checked to be regular files: a FIFO would hang."""
    doc = load_yaml(path / "metadata.yaml")
    data = doc.data.get("rosbag2_bagfile_information") if isinstance(doc.data, dict) else None
    if not isinstance(data, dict):
        raise LogFormatError(
            "no rosbag2_bagfile_information mapping: not a rosbag2 metadata file", path / "metadata.yaml"
        )
    names = data.get("relative_file_paths")
    files = tuple(path / n for n in names if isinstance(n, str)) if isinstance(names, list) else ()
    for file in files:
        if file.exists():
            require_regular_file(file)
    distro = data.get("ros_distro")
    return _BagFolder(distro if isinstance(distro, str) else None, files)


def _bag_distro(path: Path, kind: str) -> str | None:
    return _bag_folder(path).distro if kind == ROSBAG2 else None


def _encoding(connection: Connection) -> str:
    return str(getattr(connection.ext, "serialization_format", ROS1))


def _bag_info(path: Path, kind: str) -> tuple[LogInfo, _Types]:
    suffix = {ROS1: ".bag", DB3: ".db3"}.get(kind)
    if suffix is not None and path.suffix != suffix:
        raise LogFormatError(
            f"is a {KIND_NAMES[kind]}, but not named *{suffix}: rename it so that it is read as one", path
        )
    fallback, _ = standard_types(kind, _bag_distro(path, kind))
    try:
        with AnyReader([path], default_typestore=fallback) as reader:
            per_topic: dict[str, list[tuple[str, str, int]]] = {}
            for c in reader.connections:
                per_topic.setdefault(c.topic, []).append((c.msgtype, _encoding(c), c.msgcount))
            store = reader.typestore
            count = reader.message_count
            start, end = (reader.start_time, reader.end_time) if count else (0, 0)
    except _ROSBAGS_ERRORS as exc:
        raise LogFormatError(
            f"cannot read this {KIND_NAMES[kind]} ({type(exc).__name__}: {_first_line(exc)})", path
        ) from None
    if count:
        _check_time(start, "the first message", path)
        _check_time(end - 1 if type(end) is int else end, "the last message", path)
    # rosbags' end_time is one past the last message; semnet's spans end at it
    info = LogInfo(str(path), kind, _channels(per_topic), count, start, max(start, end - 1))
    return info, _Types(store, lambda: fallback, str(path))


def _bag_messages(path: Path, kind: str, topics: list[str]) -> Iterator[RawMessage]:
    wanted = set(topics)
    fallback, _ = standard_types(kind, _bag_distro(path, kind))
    try:
        with AnyReader([path], default_typestore=fallback) as reader:
            connections = [c for c in reader.connections if c.topic in wanted]
            if not connections:
                return
            for connection, t_ns, data in reader.messages(connections=connections):
                if type(t_ns) is not int or not 0 <= t_ns <= MAX_TIME_NS:
                    _check_time(t_ns, connection.topic, path)
                yield connection.topic, t_ns, data, None
    except _ROSBAGS_ERRORS as exc:
        raise LogFormatError(
            f"cannot read this {KIND_NAMES[kind]} ({type(exc).__name__}: {_first_line(exc)})", path
        ) from None


# ----------------------------------------------------------------------------- any input


def describe(path: str | Path) -> tuple[LogInfo, InputTypes]:
    """What a raw log holds, and how its messages are decoded (opens and closes it)."""
    p = Path(path)
    kind = detect_kind(p)
    if kind == ROSBAG2:
        _bag_folder(p)  # metadata.yaml and the storage files checked before rosbags opens them
    return _mcap_info(p) if kind == MCAP else _bag_info(p, kind)


def raw_messages(info: LogInfo, topics: list[str]) -> Iterator[RawMessage]:
    """The encoded messages of ``topics`` in record-time order (file order for equal times);
    streaming. :func:`ordered` puts them in semnet's order."""
    p = Path(info.path)
    if info.kind == MCAP:
        return _mcap_messages(p, topics)
    return _bag_messages(p, info.kind, topics)


# ----------------------------------------------------------------------------- message order and time

#: With ``--time header``, how far a header stamp may lie before its record time (the
#: transport latency a reorder buffer of this span absorbs; docs/model.md §8).
HEADER_WINDOW_NS = NS_PER_S


#: Equal times are taken role by role in this order (docs/model.md §8): the sensors, then
#: the command that answers them, as semnet's own logs are written (so a bag of a run and
#: its JSON log give the same sessions); a topic no role reads comes after them all.
TIE_ORDER = ("rfid", "scan", "pose", "cmd", "gripper")


def tie_ranks(roles: dict[str, str]) -> dict[str, int]:
    """Each topic's rank among equal times, from ``roles`` (topic -> the role it feeds)."""
    return {topic: TIE_ORDER.index(role) for topic, role in roles.items() if role in TIE_ORDER}


def ordered(
    messages: Iterable[RawMessage],
    time_of: Callable[[RawMessage], int] | None,
    path: str,
    window_ns: int = 0,
    ranks: dict[str, int] | None = None,
) -> Iterator[tuple[str, int, bytes]]:
    """Messages in semnet's order (docs/model.md §8): by message time, then role
    (:data:`TIE_ORDER`; ``ranks``: topic -> its role's place, :func:`tie_ranks`), then topic
    name, then payload bytes, so that equal times never depend on how the file was written.

    ``time_of`` gives a message's time (None: its record time). The input comes in record
    time order; a message's time may lie up to ``window_ns`` before its record time (header
    stamps), so a message is let out once every later one must come after it. A message
    further back than that is a one-line error (its clock is not the record clock).
    """
    rank = (ranks or {}).get
    last_rank = len(TIE_ORDER)
    if time_of is None and window_ns == 0:
        yield from _by_record_time(messages, rank, last_rank)
        return
    heap: list[tuple[int, int, str, bytes]] = []
    last: tuple[int, int, str, bytes] | None = None
    for message in messages:
        topic, record_ns, data, _publish = message
        t_ns = record_ns if time_of is None else time_of(message)
        item = (t_ns, rank(topic, last_rank), topic, bytes(data))
        if last is not None and item < last:
            raise LogFormatError(
                f"{topic} at {t_ns / NS_PER_S:.3f} s (recorded at {record_ns / NS_PER_S:.3f} s) comes after a "
                f"message at {last[0] / NS_PER_S:.3f} s: its time lies more than {window_ns / NS_PER_S:g} s before "
                "its record time (read with --time record)",
                path,
            )
        heapq.heappush(heap, item)
        horizon = record_ns - window_ns  # every later message has a time at or after this
        while heap and heap[0][0] < horizon:
            last = heapq.heappop(heap)
            yield last[2], last[0], last[3]
    while heap:
        t_ns, _rank, topic, data = heapq.heappop(heap)
        yield topic, t_ns, data


def _by_record_time(
    messages: Iterable[RawMessage], rank: Callable[[str, int], int], last_rank: int
) -> Iterator[tuple[str, int, bytes]]:
    """:func:`ordered` for record times, which the readers give in order: only a run of
    equal times is sorted (the common case, one message a time, costs no sort)."""

    def key(message: tuple[str, int, bytes]) -> tuple[int, str, bytes]:
        return rank(message[0], last_rank), message[0], bytes(message[2])

    group: list[tuple[str, int, bytes]] = []
    group_ns = -1
    for topic, t_ns, data, _publish in messages:
        if t_ns != group_ns:
            if len(group) > 1:
                group.sort(key=key)
            yield from group
            group = [(topic, t_ns, data)]
            group_ns = t_ns
        else:
            group.append((topic, t_ns, data))
    if len(group) > 1:
        group.sort(key=key)
    yield from group


def _time_of(types: InputTypes, channels: dict[str, ChannelInfo], path: str) -> Callable[[RawMessage], int]:
    """``--time header``: a message's header stamp, else the publish time its storage keeps,
    else its record time (docs/model.md §8)."""
    readers: dict[str, Callable[[bytes], int] | None] = {}
    for topic, channel in channels.items():
        stamp = types.stamp_reader(channel) if isinstance(types, _Types) else None
        readers[topic] = stamp

    def time_of(message: RawMessage) -> int:
        topic, record_ns, data, publish_ns = message
        read = readers.get(topic)
        if read is None:
            return record_ns if publish_ns is None else publish_ns
        try:
            t_ns = read(data)
        except struct.error:
            raise LogFormatError(
                f"{topic} at {record_ns / NS_PER_S:.3f} s: message too short for its header stamp", path
            ) from None
        if not 0 <= t_ns <= MAX_TIME_NS:
            raise LogFormatError(
                f"{topic} at {record_ns / NS_PER_S:.3f} s: header stamp {t_ns} ns is not a time in [0, 2^62]", path
            )
        return t_ns

    return time_of


@dataclass
class OpenedLog:
    """A raw log with the map bound to its topics: :meth:`messages` streams semnet's messages."""

    info: LogInfo
    bindings: Bindings
    topic_map: TopicMap
    types: InputTypes | None = None

    def _ordered_raw(self, topics: list[str]) -> Iterator[tuple[str, int, bytes]]:
        """The bound topics' messages in semnet's order and time (:func:`ordered`). A log of
        semnet's own JSON messages is read in its file order: one writer wrote it in time
        order, and its only time is its record time."""
        raw = raw_messages(self.info, topics)
        wanted = set(topics)
        channels = {c.topic: c for c in self.info.channels if c.topic in wanted}
        if all(c.encoding == JSON for c in channels.values()):
            return ((topic, t_ns, data) for topic, t_ns, data, _ in raw)
        ranks = tie_ranks({b.channel.topic: role for role, b in self.bindings.roles.items()})
        if self.topic_map.time == HEADER and self.types is not None:
            time_of = _time_of(self.types, channels, self.info.path)
            return ordered(raw, time_of, self.info.path, HEADER_WINDOW_NS, ranks)
        return ordered(raw, None, self.info.path, ranks=ranks)

    def messages(self) -> Iterator[LogMessage]:
        """semnet's messages (docs/model.md §8) from the bound topics, in semnet's order,
        normalised a block at a time (:mod:`semnet_cli.io.normalize_block`); a scan decoded
        from a bag is followed by its ``foxglove.LaserScan`` on ``/scan/foxglove`` (unless
        the input has that topic), so Foxglove draws it."""
        normalizer = Normalizer(self.bindings, self.info.path)
        topics = [b.channel.topic for b in self.bindings.roles.values()] + [c.topic for c in self.bindings.passthrough]
        scan = self.bindings.roles.get("scan")
        has_foxglove = any(c.topic == FOXGLOVE_SCAN_TOPIC for c in self.info.channels)
        bag_scan = scan.channel.topic if scan is not None and scan.decode is not None and not has_foxglove else None
        return BlockNormalizer(normalizer, bag_scan).messages(self._ordered_raw(topics))

    def notices(self) -> list[str]:
        """What the user is told about the binding: roles bound by type, topics ignored."""
        out = [
            f"{self.info.path}: {role} read from {topic}, the one {msgtype} topic (choose another with --topic "
            f"{role}=TOPIC)"
            for role, (topic, msgtype) in self.bindings.by_type.items()
        ]
        ignored = self.ignored_warning()
        return [*out, *([ignored] if ignored else [])]

    def ignored_warning(self) -> str | None:
        """The topics no role reads, with their counts (reported, never decoded)."""
        ignored = [c for c in self.bindings.ignored if c.count]
        if not ignored:
            return None
        listed = ", ".join(f"{c.topic} ({c.count})" for c in ignored[:8])
        more = f" and {len(ignored) - 8} more" if len(ignored) > 8 else ""
        total = sum(c.count for c in ignored)
        return f"{self.info.path}: {total} message(s) on {len(ignored)} topic(s) no role reads, ignored: {listed}{more}"


def open_log(path: str | Path, topic_map: TopicMap | None = None) -> OpenedLog:
    """Open a raw log and bind the topic map to it (every check made before any message is read)."""
    info, types = describe(path)
    topic_map = topic_map or default_map()
    return OpenedLog(info, bind(topic_map, info.channels, types, info.path), topic_map, types)
