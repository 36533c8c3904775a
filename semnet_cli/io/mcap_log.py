"""MCAP logs: semnet's reader, writer and summary of MCAP files with JSON messages.

Every log is an MCAP file whose messages are JSON objects described by ``jsonschema``
schemas (so Foxglove shows them), in zstd-compressed chunks, with times as integer
nanoseconds. Writers are atomic: they write to a temporary file beside the target and
rename it into place on :meth:`LogWriter.close`, so bad input never leaves a half-written
file, while an interrupted recording that is closed normally is still a valid log.

Reading (docs/model.md §8) needs a regular file: a log is read twice (its summary, then
its messages), which a pipe cannot give, so a FIFO is refused at once instead of hanging.
Chunk CRCs are checked, so a flipped bit in a compressed chunk is found; that and anything
else the MCAP library trips over (a bad record) is one line, "corrupt MCAP file". A log
written without a statistics record, or without a summary at all, is counted message by
message; a log without a chunk index is read in
file order (its messages must then be in time order), never loaded whole to sort it.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.opcode import Opcode
from mcap.reader import McapReader, NonSeekingReader, make_reader
from mcap.records import Chunk, ChunkIndex, Message, MessageIndex
from mcap.stream_reader import breakup_chunk
from mcap.summary import Summary
from mcap.writer import CompressionType, Writer

from semnet_cli.errors import SemnetError, existing_file
from semnet_cli.io.atomic import AtomicFile, os_error
from semnet_cli.io.foxglove import FOXGLOVE_LASER_SCAN_SCHEMA, FOXGLOVE_SCAN_TOPIC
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
    FOXGLOVE_SCAN_TOPIC: FOXGLOVE_LASER_SCAN_SCHEMA,  # a copied channel keeps Foxglove's type (docs/model.md §8)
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


def _close_dropping(stream: IO[bytes]) -> None:
    """Close a temporary file being dropped: the rest of its buffer cannot always be
    written (a full disk: the very error being handled), and need not be; the file is
    closed all the same (io closes it after a failed flush)."""
    with contextlib.suppress(OSError):
        stream.close()


class LogWriter:
    """Writes an MCAP log of JSON messages atomically (:class:`~semnet_cli.io.atomic.AtomicFile`:
    ``inputs`` are the files the writing command reads, which ``path`` may not be).

    Use as a context manager: on normal exit (and, with ``keep_on_interrupt``, on
    KeyboardInterrupt, so that an interrupted recording is kept) the file is finished and
    renamed into place; on any other exception the temporary file is removed and nothing
    is left behind.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        inputs: Iterable[str | Path] = (),
        keep_on_interrupt: bool = False,
        profile: str = "",
        library: str = "semnet",
    ) -> None:
        self.path = Path(path)
        self.keep_on_interrupt = keep_on_interrupt
        self._file = AtomicFile(self.path, inputs=inputs)
        try:  # not yet in a with block: a failure (or a signal) here removes the temporary file itself
            self._stream = self._file.open_binary()
            self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
            self._writer.start(profile=profile, library=library)
        except BaseException:
            if hasattr(self, "_stream"):
                _close_dropping(self._stream)
            self._file.abort()
            raise
        self._channels: dict[str, int] = {}
        self._sequence: dict[str, int] = {}
        self._closed = False
        self.message_count = 0
        self._fast = _fast_add_messages(self._writer)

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
        """Write one already-encoded JSON message (used to copy messages unchanged).

        Every channel of a semnet log is ``json``: a payload that is not a JSON object (a CDR
        message copied by mistake begins with its encapsulation header, never ``{``) is
        refused rather than written into a channel that declares another encoding.
        """
        if data[:1] != b"{":
            self._refuse_non_object(topic, t_ns, data)
        channel_id = self._channels.get(topic)
        if channel_id is None:
            channel_id = self.register(topic)
        if self._fast is not None:
            self._fast([(channel_id, t_ns, data, self._sequence[topic])])
        else:
            self._writer.add_message(
                channel_id=channel_id, log_time=t_ns, publish_time=t_ns, data=data, sequence=self._sequence[topic]
            )
        self._sequence[topic] += 1
        self.message_count += 1

    def write_many(self, messages: Iterable[tuple[str, int, bytes]]) -> None:
        """:meth:`write_data` of each (topic, time, JSON bytes), written together (a
        sample's window at a time: most of a session log's messages)."""
        if self._fast is None:
            for topic, t_ns, data in messages:
                self.write_data(topic, t_ns, data)
            return
        channels, sequence, fast = self._channels, self._sequence, self._fast
        rows: list[MessageRow] = []
        count = 0
        for topic, t_ns, data in messages:
            if data[:1] != b"{":
                self._refuse_non_object(topic, t_ns, data)
            channel_id = channels.get(topic)
            if channel_id is None:
                fast(rows)  # (a new channel's record comes after the messages before it)
                rows = []
                channel_id = self.register(topic)
            number = sequence[topic]
            rows.append((channel_id, t_ns, data, number))
            sequence[topic] = number + 1
            count += 1
        fast(rows)
        self.message_count += count

    def _refuse_non_object(self, topic: str, t_ns: int, data: bytes) -> None:
        """Every channel of a semnet log is ``json`` (:meth:`write_data`): a payload that is
        not a JSON object is refused."""
        if data.lstrip()[:1] != b"{":
            raise SemnetError(
                f"{topic} at {t_ns / NS_PER_S:.3f} s: refusing to write a payload that is not a JSON object "
                f"into a json channel (it begins {bytes(data[:8])!r})",
                self.path,
            )

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add a metadata record (string keys and values, as MCAP requires)."""
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def close(self) -> Path:
        """Finish the MCAP file and move it into place; returns its path."""
        if not self._closed:
            try:
                self._writer.finish()  # type: ignore[no-untyped-call]
                self._stream.close()
            except OSError as exc:
                self.abort()
                raise os_error(exc, self.path) from None
            except BaseException:
                self.abort()
                raise
            self._closed = True
            self._file.commit()
        return self.path

    def abort(self) -> None:
        """Drop everything written so far: no file is left behind."""
        if not self._closed:
            self._closed = True
            _close_dropping(self._stream)
            self._file.abort()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: Any) -> None:
        if exc_type is None or (self.keep_on_interrupt and issubclass(exc_type, KeyboardInterrupt)):
            self.close()
        else:
            self.abort()
            if isinstance(exc, OSError):  # a full disk, say: one line naming the log
                raise os_error(exc, self.path) from None


def require_regular_file(path: Path) -> os.stat_result:
    """A log's status, unless it is a pipe or a device: a log is read twice (its summary,
    then its messages), and reading a pipe would hang or lose what the first read took."""
    info = path.stat()
    if not stat.S_ISREG(info.st_mode):
        raise SemnetError(
            "not a regular file (a pipe or a device): a log is read twice, its summary and then its "
            "messages; save the stream to a file first, or pipe JSON lines to --input -",
            path,
        )
    return info


_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  #: opcode, length, channel id, sequence, log time, publish time


class _PackedMessageIndex(MessageIndex):
    """A chunk's index of one channel's messages, written as the library writes it, its
    entries (time, offset) packed in one call instead of two ``write8`` each."""

    def write(self, stream: RecordBuilder) -> None:
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        stream.write4(len(self.records) * 16)
        stream.write(np.array(self.records, dtype="<u8").tobytes())
        stream.finish_record()  # type: ignore[no-untyped-call]


#: (channel id, log time, JSON bytes, sequence number) of a message to write
MessageRow = tuple[int, int, bytes, int]


def _fast_add_messages(writer: Writer) -> Callable[[list[MessageRow]], None] | None:
    """``writer.add_message`` of each row, for a chunked writer, doing exactly what the mcap
    library's does (statistics, chunk time range and message index, the record's bytes, the
    chunk size check after each message) without building a record object and nine small
    writes per message, and with the counts kept in local names over the rows (a sample's
    window at a time): writing is a third of ``record``'s time otherwise
    (docs/performance.md). None when this mcap version's writer does not have the parts it
    relies on (the library's call is used then); tests/test_mcap_reader.py compares the
    bytes of both. These are the writer's private names, so pyproject.toml pins mcap to the
    minor version they are tested with."""
    stats = getattr(writer, "_Writer__statistics", None)
    chunks = getattr(writer, "_Writer__chunk_builder", None)
    finalize = getattr(writer, "_Writer__maybe_finalize_chunk", None)
    buffer = getattr(getattr(chunks, "record_writer", None), "_buffer", None)
    chunk_size = getattr(writer, "_Writer__chunk_size", None)
    if stats is None or chunks is None or finalize is None or buffer is None or not isinstance(chunk_size, int):
        return None
    pack, head = _MESSAGE_RECORD.pack, _MESSAGE_RECORD.size
    counts = stats.channel_message_counts
    indices = chunks.message_indices  # (cleared, never replaced, when a chunk is written)

    def add(rows: list[MessageRow]) -> None:
        if not rows:
            return
        out = chunks.record_writer._buffer  # (a new buffer after each chunk)
        at = out.tell()
        in_chunk, first, last = chunks.num_messages, chunks.message_start_time, chunks.message_end_time
        earliest = latest = rows[0][1]
        for channel_id, t_ns, data, sequence in rows:
            if in_chunk == 0 or t_ns < first:
                first = t_ns
            if t_ns > last:
                last = t_ns
            if t_ns < earliest:
                earliest = t_ns
            elif t_ns > latest:
                latest = t_ns
            index = indices.get(channel_id)
            if not index:
                index = indices[channel_id] = _PackedMessageIndex(channel_id=channel_id, records=[])
            index.records.append((t_ns, at))
            in_chunk += 1
            counts[channel_id] += 1
            size = len(data)
            out.write(pack(0x05, 22 + size, channel_id, sequence, t_ns, t_ns))
            out.write(data)
            at += head + size
            if at > chunk_size:  # the chunk's size, as the library checks it
                chunks.num_messages, chunks.message_start_time, chunks.message_end_time = in_chunk, first, last
                finalize()
                out = chunks.record_writer._buffer
                at = out.tell()
                in_chunk, first, last = chunks.num_messages, chunks.message_start_time, chunks.message_end_time
        chunks.num_messages, chunks.message_start_time, chunks.message_end_time = in_chunk, first, last
        if stats.message_count == 0 or earliest < stats.message_start_time:
            stats.message_start_time = earliest
        if latest > stats.message_end_time:
            stats.message_end_time = latest
        stats.message_count += len(rows)

    return add


def check_mcap_file(path: str | Path) -> Path:
    """Fail with a one-line error unless ``path`` is an existing, non-empty MCAP file."""
    p = existing_file(path, "an MCAP log")
    size = require_regular_file(p).st_size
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


def iter_records(
    path: str | Path, topics: Iterable[str] | None = None, *, in_time_order: bool = True
) -> Iterator[tuple[Any, Any, Any]]:
    """Every (schema, channel, message) record of an MCAP file in log-time order, streaming.

    The one MCAP reading loop, shared by semnet's own logs (:func:`read_messages`) and ROS
    bags in MCAP storage (:mod:`semnet_cli.io.bags`): chunk CRCs are checked; a log without
    a chunk index is read in file order and must then be in time order (unless
    ``in_time_order`` is off, for a count); whatever the MCAP library trips over is one line
    naming the file.
    """
    p = check_mcap_file(path)
    wanted = list(topics) if topics is not None else None
    with p.open("rb") as f:
        try:
            reader: McapReader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            if summary is not None and not _summary_has_channels(summary):
                f.seek(0)  # channels only in the data section: read it as a stream, as the library does
                reader, summary = NonSeekingReader(f, validate_crcs=True), None
            indexed = summary is not None and len(summary.chunk_indexes) > 0
            last_ns = 0
            if summary is not None and _chunks_follow_in_time(summary.chunk_indexes):
                yield from _iter_chunks_in_turn(f, summary, wanted)  # (in time order by construction)
                return
            for schema, channel, message in reader.iter_messages(topics=wanted, log_time_order=indexed):
                if in_time_order and message.log_time < last_ns:
                    raise SemnetError(
                        f"{channel.topic} at {message.log_time / NS_PER_S:.3f} s comes after a message at "
                        f"{last_ns / NS_PER_S:.3f} s, in a log without a chunk index: re-index it (mcap recover)",
                        p,
                    )
                last_ns = max(last_ns, message.log_time)
                yield schema, channel, message
        except SemnetError:
            raise
        except OSError as exc:
            raise SemnetError(f"cannot read: {exc.strerror or exc}", p) from None
        except Exception as exc:  # whatever the MCAP library trips over (module docstring)
            raise _corrupt(exc, p) from None


def _chunks_follow_in_time(chunks: list[ChunkIndex]) -> bool:
    """Whether the chunks, in file order, follow one another in time (each starts at or
    after the end of the one before): then the library's log-time order is chunk after
    chunk, each chunk's messages in time order, ties in their order in the chunk."""
    if not chunks:
        return False
    offsets = [c.chunk_start_offset for c in chunks]
    if offsets != sorted(offsets):
        return False
    return all(later.message_start_time >= earlier.message_end_time for earlier, later in zip(chunks, chunks[1:]))


def _chunks_with_topics(summary: Summary, topics: list[str] | None) -> list[ChunkIndex]:
    """The chunks the library reads for these topics (its reader's own rule, kept here
    rather than imported from a private name): every chunk when no topic is asked, else
    those whose message indexes name a channel of one of the topics, or that have none."""
    if topics is None:
        return list(summary.chunk_indexes)
    return [
        chunk
        for chunk in summary.chunk_indexes
        if not chunk.message_index_offsets
        or any(summary.channels[channel_id].topic in topics for channel_id in chunk.message_index_offsets)
    ]


def _iter_chunks_in_turn(f: Any, summary: Summary, topics: list[str] | None) -> Iterator[tuple[Any, Any, Any]]:
    """The library's log-time order for chunks that follow one another in time
    (:func:`_chunks_follow_in_time`), without its per-message heap: one chunk at a time,
    its CRC checked by the library (``breakup_chunk``), its messages sorted by time only
    when they are not in order already (a stable sort: ties keep their order, as the
    library's heap keeps them). The chunks read are the ones the library would read
    (:func:`_chunks_with_topics`), and a message whose channel the summary does not hold
    fails as it does there."""
    channels, schemas = summary.channels, summary.schemas
    for chunk_index in _chunks_with_topics(summary, topics):
        f.seek(chunk_index.chunk_start_offset + 1 + 8)
        chunk = Chunk.read(ReadDataStream(f))
        messages = [record for record in breakup_chunk(chunk, validate_crc=True) if isinstance(record, Message)]
        if topics is not None:
            messages = [m for m in messages if channels[m.channel_id].topic in topics]
        times = [m.log_time for m in messages]
        if any(later < earlier for earlier, later in zip(times, times[1:])):
            messages.sort(key=lambda m: m.log_time)
        for message in messages:
            channel = channels[message.channel_id]
            yield (schemas[channel.schema_id] if channel.schema_id else None), channel, message


def read_messages(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[LogMessage]:
    """Stream a log's messages in log-time order, optionally only some topics.

    This reads semnet's own logs: every channel read must declare the ``json`` message
    encoding (docs/model.md §8), so a CDR payload is never parsed as JSON (raw logs and bags
    are read through :mod:`semnet_cli.io.bags`). Chunks are decompressed one at a time as
    the reader reaches them, so memory stays bounded however long the log is.
    """
    checked: set[int] = set()
    origin = str(path)
    for schema, channel, message in iter_records(path, topics):
        if channel.id not in checked:
            if channel.message_encoding != "json":
                name = schema.name if schema is not None else "no schema"
                raise SemnetError(
                    f"{channel.topic} ({name}) has message encoding {channel.message_encoding!r}, not json: "
                    "not a semnet log (read raw logs and bags with record-history, record-demo or perform)",
                    path,
                )
            checked.add(channel.id)
        yield LogMessage(channel.topic, message.log_time, data=message.data, origin=origin)


def _corrupt(exc: Exception, path: Path) -> SemnetError:
    text = str(exc).splitlines()[0][:200] if str(exc) else ""
    return SemnetError(f"corrupt MCAP file ({type(exc).__name__}{': ' + text if text else ''})", path)


_CHUNK_HEAD = struct.Struct("<BQQQQII")  #: opcode, length, start time, end time, uncompressed size, crc, ...
_RECORD_HEAD = struct.Struct("<BQ")  #: opcode, length
_MESSAGE_HEAD = struct.Struct("<HIQQ")  #: channel id, sequence, log time, publish time
_OP_CHUNK, _OP_MESSAGE = 0x06, 0x05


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


@dataclass(frozen=True)
class ChannelRecord:
    """One channel of an MCAP file: its topic, message encoding, schema and message count."""

    id: int
    topic: str
    encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    count: int


@dataclass(frozen=True)
class McapContents:
    """What an MCAP file holds, from its summary section (or one pass when it has none)."""

    channels: list[ChannelRecord]
    message_count: int
    start_ns: int
    end_ns: int
    metadata: dict[str, dict[str, str]]


def read_contents(path: str | Path) -> McapContents:
    """The channels, counts, time span and metadata of an MCAP file.

    The one reading of MCAP summaries, shared by semnet's logs and ROS bags in MCAP
    storage. A log without a statistics record or summary section is counted message by
    message (CRCs checked), so an unfinished recorder's file is still read."""
    p = check_mcap_file(path)
    with p.open("rb") as f:
        try:
            reader = make_reader(f)
            summary = reader.get_summary()
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        except OSError as exc:
            raise SemnetError(f"cannot read: {exc.strerror or exc}", p) from None
        except Exception as exc:  # whatever the MCAP library trips over (module docstring)
            raise _corrupt(exc, p) from None
    if summary is None or summary.statistics is None or not _summary_has_channels(summary):
        return _count_messages(p, metadata)
    stats = summary.statistics
    channels = [
        _channel_record(channel, summary.schemas.get(channel.schema_id), stats.channel_message_counts.get(cid, 0))
        for cid, channel in sorted(summary.channels.items())
    ]
    return McapContents(channels, stats.message_count, stats.message_start_time, stats.message_end_time, metadata)


def _summary_has_channels(summary: Summary) -> bool:
    """Whether the summary names every channel its statistics count: a writer may leave
    channels out of the summary (they are then only in the data section, where the MCAP
    reader finds them; such a log is counted message by message)."""
    stats = summary.statistics
    counted = {cid for cid, n in stats.channel_message_counts.items() if n} if stats is not None else set()
    if stats is not None and stats.message_count and not counted:
        counted = {-1}  # messages counted, none named: no channel to trust
    return counted <= set(summary.channels)


def _channel_record(channel: Any, schema: Any, count: int) -> ChannelRecord:
    return ChannelRecord(
        channel.id,
        channel.topic,
        channel.message_encoding,
        schema.name if schema is not None else "",
        schema.encoding if schema is not None else "",
        schema.data if schema is not None else b"",
        count,
    )


def _count_messages(path: Path, metadata: dict[str, dict[str, str]]) -> McapContents:
    """The contents of a log without a statistics record: one pass over its messages."""
    counts: dict[int, int] = {}
    found: dict[int, tuple[Any, Any]] = {}
    start_ns: int | None = None
    end_ns: int | None = None
    for schema, channel, message in iter_records(path, in_time_order=False):
        counts[channel.id] = counts.get(channel.id, 0) + 1
        found.setdefault(channel.id, (channel, schema))
        start_ns = message.log_time if start_ns is None else min(start_ns, message.log_time)
        end_ns = message.log_time if end_ns is None else max(end_ns, message.log_time)
    channels = [_channel_record(found[i][0], found[i][1], counts[i]) for i in sorted(found)]
    return McapContents(channels, sum(counts.values()), start_ns or 0, end_ns or 0, metadata)


def summarize(path: str | Path) -> LogSummary:
    """Topics, counts, time span and metadata records of a log (:func:`read_contents`)."""
    contents = read_contents(path)
    topics = [
        TopicInfo(c.topic, c.schema_name, c.count) for c in sorted(contents.channels, key=lambda c: (c.topic, c.id))
    ]
    return LogSummary(
        path=str(path),
        topics=topics,
        message_count=contents.message_count,
        start_ns=contents.start_ns,
        end_ns=contents.end_ns,
        metadata=contents.metadata,
    )
