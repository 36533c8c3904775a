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

import json
from collections.abc import Iterator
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

from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import MCAP_MAGIC, iter_records, read_contents, require_regular_file
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.normalize import JSON, Bindings, ChannelInfo, Decoder, InputTypes, Normalizer, bind
from semnet_cli.io.topic_map import TopicMap, default_map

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
_ROSBAGS_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError, TypesysError, OSError, KeyError, ValueError)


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
    except (TypesysError, ValueError, KeyError, IndexError) as exc:
        return f"its {fmt} definition does not parse ({exc})"
    return None


class _Types(InputTypes):
    """Decoders from a typestore (the bag's stored definitions) and the channels' encodings."""

    def __init__(self, store: Typestore, path: str, unknown: dict[str, str] | None = None) -> None:
        self.store = store
        self.path = path
        self.unknown = unknown or {}  #: msgtype -> why its definition is missing

    def decoder(self, channel: ChannelInfo) -> tuple[Decoder | None, str]:
        encoding, msgtype = channel.encoding, channel.msgtype
        if encoding == JSON:
            return json.loads, ""
        if encoding not in ("cdr", ROS1):
            return None, f"message encoding {encoding or 'none'!r}"
        if msgtype not in self.store.fielddefs:
            return None, self.unknown.get(msgtype, f"no definition of {msgtype or 'its type'} in the bag")
        deserialize, wire = (
            (self.store.deserialize_cdr, "CDR") if encoding == "cdr" else (self.store.deserialize_ros1, "ROS 1")
        )

        def decode(data: bytes) -> Any:
            try:
                return deserialize(data, msgtype)
            except (SerdeError, KeyError, IndexError) as exc:
                raise ValueError(f"not a valid {wire} {msgtype} ({exc})") from None

        return decode, ""

    def field_type(self, msgtype: str, path: tuple[str, ...]) -> tuple[str | None, str]:
        current = msgtype
        for i, part in enumerate(path):
            defs = self.store.fielddefs.get(current)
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


# ----------------------------------------------------------------------------- MCAP files


def _mcap_info(path: Path) -> tuple[LogInfo, _Types]:
    contents = read_contents(path)  # the one reading of MCAP summaries (io/mcap_log.py)
    store = get_typestore(Stores.EMPTY)
    unknown: dict[str, str] = {}
    per_topic: dict[str, list[tuple[str, str, int]]] = {}
    for channel in contents.channels:
        msgtype = channel.schema_name
        if channel.encoding in ("cdr", ROS1) and channel.schema_data and msgtype not in store.fielddefs:
            data = channel.schema_data.decode("utf-8", "replace")
            why = _register_definition(store, msgtype, channel.schema_encoding, data)
            if why is not None:
                unknown[msgtype] = why
        per_topic.setdefault(channel.topic, []).append((msgtype, channel.encoding, channel.count))
    info = LogInfo(
        str(path),
        MCAP,
        _channels(per_topic),
        contents.message_count,
        contents.start_ns,
        contents.end_ns,
        contents.metadata,
    )
    return info, _Types(store, str(path), unknown)


def _channels(per_topic: dict[str, list[tuple[str, str, int]]]) -> list[ChannelInfo]:
    """One ChannelInfo per topic (a topic recorded from several connections is summed)."""
    out = []
    for topic in sorted(per_topic):
        entries = per_topic[topic]
        types = sorted({t for t, _, _ in entries})
        encodings = sorted({e for _, e, _ in entries})
        out.append(ChannelInfo(topic, " | ".join(types), " | ".join(encodings), sum(n for _, _, n in entries)))
    return out


def _mcap_messages(path: Path, topics: list[str]) -> Iterator[tuple[str, int, bytes]]:
    for _schema, channel, message in iter_records(path, topics):  # the one MCAP reading loop
        yield channel.topic, message.log_time, message.data


# ----------------------------------------------------------------------------- ROS bags (rosbags)


def _default_store(kind: str) -> Typestore:
    return get_typestore(Stores.ROS1_NOETIC if kind == ROS1 else Stores.ROS2_HUMBLE)


def _encoding(connection: Connection) -> str:
    return str(getattr(connection.ext, "serialization_format", ROS1))


def _bag_info(path: Path, kind: str) -> tuple[LogInfo, _Types]:
    suffix = {ROS1: ".bag", DB3: ".db3"}.get(kind)
    if suffix is not None and path.suffix != suffix:
        raise SemnetError(
            f"is a {KIND_NAMES[kind]}, but not named *{suffix}: rename it so that it is read as one", path
        )
    try:
        with AnyReader([path], default_typestore=_default_store(kind)) as reader:
            per_topic: dict[str, list[tuple[str, str, int]]] = {}
            for c in reader.connections:
                per_topic.setdefault(c.topic, []).append((c.msgtype, _encoding(c), c.msgcount))
            store = reader.typestore
            count = reader.message_count
            start, end = (reader.start_time, reader.end_time) if count else (0, 0)
    except _ROSBAGS_ERRORS as exc:
        raise SemnetError(f"cannot read this {KIND_NAMES[kind]} ({type(exc).__name__}: {exc})", path) from None
    # rosbags' end_time is one past the last message; semnet's spans end at it
    return LogInfo(str(path), kind, _channels(per_topic), count, start, max(start, end - 1)), _Types(store, str(path))


def _bag_messages(path: Path, kind: str, topics: list[str]) -> Iterator[tuple[str, int, bytes]]:
    wanted = set(topics)
    try:
        with AnyReader([path], default_typestore=_default_store(kind)) as reader:
            connections = [c for c in reader.connections if c.topic in wanted]
            if not connections:
                return
            for connection, t_ns, data in reader.messages(connections=connections):
                yield connection.topic, t_ns, data
    except _ROSBAGS_ERRORS as exc:
        raise SemnetError(f"cannot read this {KIND_NAMES[kind]} ({type(exc).__name__}: {exc})", path) from None


# ----------------------------------------------------------------------------- any input


def describe(path: str | Path) -> tuple[LogInfo, InputTypes]:
    """What a raw log holds, and how its messages are decoded (opens and closes it)."""
    p = Path(path)
    kind = detect_kind(p)
    return _mcap_info(p) if kind == MCAP else _bag_info(p, kind)


def raw_messages(info: LogInfo, topics: list[str]) -> Iterator[tuple[str, int, bytes]]:
    """The encoded messages of ``topics`` in time order: (topic, t_ns, bytes); streaming."""
    p = Path(info.path)
    if info.kind == MCAP:
        return _mcap_messages(p, topics)
    return _bag_messages(p, info.kind, topics)


@dataclass
class OpenedLog:
    """A raw log with the map bound to its topics: :meth:`messages` streams semnet's messages."""

    info: LogInfo
    bindings: Bindings
    topic_map: TopicMap

    def messages(self) -> Iterator[LogMessage]:
        """semnet's messages (docs/model.md §8) from the bound topics, in time order."""
        normalizer = Normalizer(self.bindings, self.info.path)
        topics = [b.channel.topic for b in self.bindings.roles.values()] + [c.topic for c in self.bindings.passthrough]
        take = normalizer.message
        for topic, t_ns, data in raw_messages(self.info, topics):
            message = take(topic, t_ns, data)
            if message is not None:
                yield message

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
    return OpenedLog(info, bind(topic_map, info.channels, types, info.path), topic_map)
