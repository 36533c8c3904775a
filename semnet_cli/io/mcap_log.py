"""MCAP logs: semnet's reader, writer and summary of MCAP files with JSON messages.

Every log is an MCAP file whose messages are JSON objects described by ``jsonschema``
schemas (so Foxglove shows them), in zstd-compressed chunks, with times as integer
nanoseconds. Writers are atomic: they write to a temporary file beside the target and
rename it into place on :meth:`LogWriter.close`, so bad input never leaves a half-written
file, while an interrupted recording that is closed normally is still a valid log.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import zstandard
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from semnet_cli.errors import SemnetError, existing_file
from semnet_cli.io.atomic import AtomicFile
from semnet_cli.io.messages import NS_PER_S, LogMessage, encode_json
from semnet_cli.io.topics import (
    ACTION_TOPIC,
    ACTIVATION_TOPIC,
    CMD_TOPIC,
    CONTEXTS_TOPIC,
    POSE_TOPIC,
    RFID_TOPIC,
    SCAN_TOPIC,
)

MCAP_MAGIC = b"\x89MCAP0\r\n"
SESSION_METADATA = "semnet.session"


_NUMBER = {"type": "number"}
_NUMBERS = {"type": "array", "items": _NUMBER}
_STRINGS = {"type": "array", "items": {"type": "string"}}

#: JSON schemas of the topics semnet knows; other topics are written with an open schema.
TOPIC_SCHEMAS: dict[str, dict[str, Any]] = {
    RFID_TOPIC: {
        "title": "semnet.RfidScan",
        "type": "object",
        "properties": {"tags": _STRINGS, "strength": _NUMBERS},
        "required": ["tags"],
    },
    CMD_TOPIC: {
        "title": "semnet.Command",
        "type": "object",
        "properties": {
            "linear": _NUMBER,
            "angular": _NUMBER,
            "gripper": {"type": "string", "enum": ["open", "closed"]},
            "action": {"type": "string"},
        },
    },
    SCAN_TOPIC: {
        "title": "semnet.Scan",
        "type": "object",
        "properties": {
            "ranges": _NUMBERS,
            "angle_min": _NUMBER,
            "angle_increment": _NUMBER,
            "range_max": _NUMBER,
        },
        "required": ["ranges"],
    },
    POSE_TOPIC: {
        "title": "semnet.Pose",
        "type": "object",
        "properties": {"x": _NUMBER, "y": _NUMBER, "theta": _NUMBER, "room": {"type": "string"}},
    },
    ACTIVATION_TOPIC: {
        "title": "semnet.Activation",
        "type": "object",
        "properties": {
            "sample": {"type": "integer"},
            "run": {"type": "integer"},
            "nodes": _STRINGS,
            "values": _NUMBERS,
            "sources": _STRINGS,
        },
        "required": ["sample", "nodes", "values"],
    },
    CONTEXTS_TOPIC: {
        "title": "semnet.Contexts",
        "type": "object",
        "properties": {
            "sample": {"type": "integer"},
            "selected": {"type": ["string", "null"]},
            "contexts": {
                "type": "object",
                "additionalProperties": {
                    "type": "object",
                    "properties": {
                        "activation": _NUMBER,
                        "ratio": _NUMBER,
                        "candidate": {"type": "boolean"},
                        "selected": {"type": "boolean"},
                    },
                },
            },
        },
    },
    ACTION_TOPIC: {
        "title": "semnet.Action",
        "type": "object",
        "properties": {
            "sample": {"type": "integer"},
            "context": {"type": ["string", "null"]},
            "action": {"type": ["string", "null"]},
        },
    },
}


class LogWriter:
    """Writes an MCAP log of JSON messages atomically.

    Use as a context manager: on normal exit (and on KeyboardInterrupt, so that an
    interrupted recording is kept) the file is finished and renamed into place; on any
    other exception the temporary file is removed and nothing is left behind.
    """

    def __init__(self, path: str | Path, *, profile: str = "", library: str = "semnet") -> None:
        self.path = Path(path)
        self._file = AtomicFile(self.path)
        self._stream = self._file.open_binary()
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile=profile, library=library)
        self._channels: dict[str, int] = {}
        self._sequence: dict[str, int] = {}
        self._closed = False
        self.message_count = 0
        self._fast = _fast_add_message(self._writer)

    def register(self, topic: str, schema: dict[str, Any] | None = None, schema_name: str | None = None) -> int:
        """Register a topic (with its JSON schema) and return its channel id."""
        if topic in self._channels:
            return self._channels[topic]
        schema = schema if schema is not None else TOPIC_SCHEMAS.get(topic, {"type": "object"})
        name = schema_name or str(schema.get("title", topic.strip("/").replace("/", ".") or "message"))
        schema_id = self._writer.register_schema(
            name=name, encoding="jsonschema", data=json.dumps(schema, sort_keys=True).encode()
        )
        channel_id = self._writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id)
        self._channels[topic] = channel_id
        self._sequence[topic] = 0
        return channel_id

    def write(self, topic: str, t_ns: int, msg: dict[str, Any]) -> None:
        """Write one message; ``msg`` is encoded as compact JSON with sorted keys."""
        self.write_data(topic, t_ns, encode_json(msg))

    def write_data(self, topic: str, t_ns: int, data: bytes) -> None:
        """Write one already-encoded JSON message (used to copy messages unchanged)."""
        channel_id = self._channels.get(topic)
        if channel_id is None:
            channel_id = self.register(topic)
        if self._fast is not None:
            self._fast(channel_id, t_ns, data, self._sequence[topic])
        else:
            self._writer.add_message(
                channel_id=channel_id, log_time=t_ns, publish_time=t_ns, data=data, sequence=self._sequence[topic]
            )
        self._sequence[topic] += 1
        self.message_count += 1

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add a metadata record (string keys and values, as MCAP requires)."""
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def close(self) -> Path:
        """Finish the MCAP file and move it into place; returns its path."""
        if not self._closed:
            self._closed = True
            self._writer.finish()  # type: ignore[no-untyped-call]
            self._stream.close()
            self._file.commit()
        return self.path

    def abort(self) -> None:
        """Drop everything written so far: no file is left behind."""
        if not self._closed:
            self._closed = True
            self._stream.close()
            self._file.abort()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: Any) -> None:
        if exc_type is None or issubclass(exc_type, KeyboardInterrupt):
            self.close()
        else:
            self.abort()


_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  #: opcode, length, channel id, sequence, log time, publish time


def _fast_add_message(writer: Writer) -> Callable[[int, int, bytes, int], None] | None:
    """``writer.add_message`` for a chunked writer, doing exactly what the mcap library's does
    (statistics, chunk time range and message index, the record's bytes, the chunk size
    check) without building a record object and nine small writes per message: writing is
    a third of ``record``'s time otherwise (docs/performance.md). None when this mcap
    version's writer does not have the parts it relies on (the library's call is used
    then); tests/test_mcap_reader.py compares the bytes of both."""
    stats = getattr(writer, "_Writer__statistics", None)
    chunks = getattr(writer, "_Writer__chunk_builder", None)
    finalize = getattr(writer, "_Writer__maybe_finalize_chunk", None)
    buffer = getattr(getattr(chunks, "record_writer", None), "_buffer", None)
    if stats is None or chunks is None or finalize is None or buffer is None:
        return None
    from mcap.records import MessageIndex

    pack = _MESSAGE_RECORD.pack
    counts = stats.channel_message_counts
    indices = chunks.message_indices

    def add(channel_id: int, t_ns: int, data: bytes, sequence: int) -> None:
        if stats.message_count == 0 or t_ns < stats.message_start_time:
            stats.message_start_time = t_ns
        if t_ns > stats.message_end_time:
            stats.message_end_time = t_ns
        counts[channel_id] += 1
        stats.message_count += 1
        if chunks.num_messages == 0 or t_ns < chunks.message_start_time:
            chunks.message_start_time = t_ns
        if t_ns > chunks.message_end_time:
            chunks.message_end_time = t_ns
        index = indices.get(channel_id)
        if not index:
            index = indices[channel_id] = MessageIndex(channel_id=channel_id, records=[])
        out = chunks.record_writer._buffer  # (a new buffer after each chunk)
        index.records.append((t_ns, out.tell()))
        chunks.num_messages += 1
        out.write(pack(0x05, 22 + len(data), channel_id, sequence, t_ns, t_ns))
        out.write(data)
        finalize()

    return add


def check_mcap_file(path: str | Path) -> Path:
    """Fail with a one-line error unless ``path`` is an existing, non-empty MCAP file."""
    p = existing_file(path, "an MCAP log")
    size = p.stat().st_size
    if size == 0:
        raise SemnetError("empty file, not an MCAP log", p)
    with p.open("rb") as f:
        head = f.read(len(MCAP_MAGIC))
        f.seek(max(0, size - len(MCAP_MAGIC)))
        tail = f.read(len(MCAP_MAGIC))
    if head != MCAP_MAGIC:
        raise SemnetError("not an MCAP file (bad magic bytes)", p)
    if tail != MCAP_MAGIC:
        raise SemnetError(f"truncated MCAP file ({size} bytes, no closing magic); was the recording cut off?", p)
    return p


def read_messages(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[LogMessage]:
    """Stream a log's messages in log-time order, optionally only some topics.

    Chunks are decompressed one at a time as the reader reaches them, so memory stays
    bounded however long the log is. The order is the mcap library's: by log time, then
    by place in the file. A log whose chunks follow one another in time (every log a
    recorder writes) is read chunk by chunk without the library's per-message heap
    (:func:`_sequential_chunks`); any other goes through the library's reader.
    """
    p = check_mcap_file(path)
    wanted = list(topics) if topics is not None else None
    origin = str(p)
    with p.open("rb") as f:
        try:
            reader = make_reader(f)
            chunks = _sequential_chunks(reader.get_summary(), wanted)
            if chunks is not None:
                yield from _read_chunks(f, chunks, origin)
                return
            for _schema, channel, message in reader.iter_messages(topics=wanted, log_time_order=True):
                yield LogMessage(channel.topic, message.log_time, data=message.data, origin=origin)
        except (McapError, EOFError, ValueError, KeyError, struct.error, zstandard.ZstdError) as exc:
            raise SemnetError(f"corrupt MCAP file ({type(exc).__name__}: {exc})", p) from None


_CHUNK_HEAD = struct.Struct("<BQQQQII")  #: opcode, length, start time, end time, uncompressed size, crc, ...
_RECORD_HEAD = struct.Struct("<BQ")  #: opcode, length
_MESSAGE_HEAD = struct.Struct("<HIQQ")  #: channel id, sequence, log time, publish time
_OP_CHUNK, _OP_MESSAGE = 0x06, 0x05


def _sequential_chunks(summary: Any, topics: list[str] | None) -> list[tuple[Any, dict[int, str]]] | None:
    """The chunks to read, in file order, with the topic of each wanted channel, when reading
    them one after the other gives the library's log-time order: every chunk's messages at
    or after the previous chunk's (ties keep file order, as the library's do), compression
    zstd or none. None otherwise (no summary or chunk index, overlapping chunks, ...)."""
    if summary is None or not summary.chunk_indexes:
        return None
    channels = {cid: ch.topic for cid, ch in summary.channels.items() if topics is None or ch.topic in topics}
    out = []
    last_end = -1
    for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        if index.compression not in ("zstd", ""):
            return None
        offsets = index.message_index_offsets
        if offsets and not any(cid in channels for cid in offsets):
            continue  # no wanted topic in this chunk
        if index.message_start_time < last_end:
            return None
        last_end = index.message_end_time
        out.append((index, channels))
    return out


def _read_chunks(f: Any, chunks: list[tuple[Any, dict[int, str]]], origin: str) -> Iterator[LogMessage]:
    """The wanted messages of each chunk, in log-time order within it (a stable sort when
    the writer did not write them in order)."""
    for index, channels in chunks:
        f.seek(index.chunk_start_offset)
        head = f.read(_CHUNK_HEAD.size)
        opcode, _length, _start, _end, size, _crc, name_len = _CHUNK_HEAD.unpack(head)
        if opcode != _OP_CHUNK:
            raise McapError(f"expected a chunk at offset {index.chunk_start_offset}")
        f.seek(name_len, 1)
        (data_len,) = struct.unpack("<Q", f.read(8))
        data = f.read(data_len)
        if len(data) != data_len:
            raise EOFError("chunk cut short")
        if index.compression == "zstd":
            data = zstandard.decompress(data, size)
        found: list[tuple[int, int, str, bytes]] = []
        pos, end = 0, len(data)
        unpack_record, unpack_message = _RECORD_HEAD.unpack_from, _MESSAGE_HEAD.unpack_from
        while pos < end:
            opcode, length = unpack_record(data, pos)
            pos += 9
            if opcode == _OP_MESSAGE:
                channel_id, _sequence, log_time, _publish = unpack_message(data, pos)
                topic = channels.get(channel_id)
                if topic is not None:
                    found.append((log_time, len(found), topic, data[pos + 22 : pos + length]))
            pos += length
        if pos != end:
            raise EOFError("chunk records cut short")
        if any(a[0] > b[0] for a, b in zip(found, found[1:])):
            found.sort()
        for log_time, _order, topic, body in found:
            yield LogMessage(topic, log_time, data=body, origin=origin)


@dataclass
class TopicInfo:
    """What a log holds on one topic."""

    topic: str
    schema: str
    count: int


@dataclass
class LogSummary:
    """What ``semnet inspect`` reports about a log."""

    path: str
    topics: list[TopicInfo]
    message_count: int
    start_ns: int
    end_ns: int
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / NS_PER_S if self.message_count else 0.0


def summarize(path: str | Path) -> LogSummary:
    """Topics, counts, time span and metadata records of a log, from its summary section."""
    p = check_mcap_file(path)
    with p.open("rb") as f:
        try:
            reader = make_reader(f)
            summary = reader.get_summary()
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        except (McapError, EOFError, ValueError, KeyError) as exc:
            raise SemnetError(f"corrupt MCAP file ({type(exc).__name__}: {exc})", p) from None
    if summary is None or summary.statistics is None:
        raise SemnetError("MCAP file has no summary section (not written by a finished recorder)", p)
    stats = summary.statistics
    topics = []
    for channel_id, channel in sorted(summary.channels.items(), key=lambda kv: kv[1].topic):
        schema = summary.schemas.get(channel.schema_id)
        topics.append(
            TopicInfo(channel.topic, schema.name if schema else "", stats.channel_message_counts.get(channel_id, 0))
        )
    return LogSummary(
        path=str(p),
        topics=topics,
        message_count=stats.message_count,
        start_ns=stats.message_start_time,
        end_ns=stats.message_end_time,
        metadata=metadata,
    )
