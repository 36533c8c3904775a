"""A bag's messages normalised a block at a time (docs/performance.md, record-history on a bag).

Reading a bag is mostly normalising it: every message is decoded, turned into semnet's JSON
object (:mod:`semnet_cli.io.normalize`) and written to the session log as JSON. Message by
message, that costs a decoded object, a dict and an encoder call each, a dozen Python
layers for a few numbers. Here a block of the input (:data:`BLOCK` messages in semnet's
order) is taken topic by topic: the standard types (:mod:`semnet_cli.io.cdr_fast`'s block
readers) are read into tuples and arrays, a block's beams are rounded in one numpy pass,
and each message's JSON is made from pieces made once (the keys, a scan's fixed fields) and
its numbers as ``json`` writes them. The bytes are those of the message-by-message path,
always: a block the readers cannot take whole, and every other topic, goes that way
(:meth:`Normalizer.message`), which also says what is wrong with a bad message.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from semnet_cli.io.cdr_fast import read_poses, read_scans, read_strings, read_twists
from semnet_cli.io.foxglove import FOXGLOVE_SCAN_TOPIC, bag_scan_message
from semnet_cli.io.messages import NS_PER_S, LogMessage, SharedJson, encode_json, encode_json_numbers
from semnet_cli.io.normalize import Binding, Normalizer, f32_array, f32_finite, finite, rfid_items
from semnet_cli.io.topics import CMD_TOPIC, POSE_TOPIC, RFID_TOPIC, SCAN_TOPIC

#: How many input messages (in semnet's order) are normalised together.
BLOCK = 256

#: How many distinct pieces (a scan's fixed fields, its Foxglove frame) are kept made; past
#: it they are made afresh (a bag whose fields change at every scan costs time, not memory).
MEMO_MAX = 4096

RawBlock = Sequence[tuple[str, int, bytes]]
#: Makes the messages of one topic's part of a block: (payloads, times) -> for each input
#: message, the messages it becomes (a scan: itself and its Foxglove scan), or None when
#: the block cannot be read whole (the message-by-message path takes it).
BlockReader = Callable[[list[bytes], list[int]], list[tuple[LogMessage, ...]] | None]


def _remember(cache: dict[Any, Any], key: Any, value: Any) -> Any:
    """``cache[key] = value``, the cache emptied first when full (:data:`MEMO_MAX`)."""
    if len(cache) >= MEMO_MAX:
        cache.clear()
    cache[key] = value
    return value


def _split_at(text: bytes, key: bytes) -> tuple[bytes, bytes]:
    """``text`` (a template's key-sorted JSON, its ``key`` member set to 0) cut around that
    0: the parts before and after the value that goes in its place."""
    at = text.rindex(b'"' + key + b'":0') + len(key) + 3
    return text[:at], text[at + 1 :]


class BlockNormalizer:
    """The messages of one input, normalised a block at a time (module docstring); a scan
    read from a bag is followed by its ``foxglove.LaserScan`` on ``/scan/foxglove``
    (``foxglove_of``: the topic whose scans get one; None: none)."""

    def __init__(self, normalizer: Normalizer, foxglove_of: str | None) -> None:
        self.normalizer = normalizer
        self.foxglove_of = foxglove_of
        self.readers: dict[str, BlockReader] = {}
        for topic, binding in normalizer.by_topic.items():
            reader = self._reader(binding)
            if reader is not None:
                self.readers[topic] = reader
        #: a scan's seven float32 fields (bytes) -> its fixed fields and its JSON up to the beams
        self._scan_heads: dict[bytes, tuple[dict[str, Any], bytes]] = {}
        #: (frame, fields, beam count) -> its Foxglove scan's JSON before and after the beams
        self._foxglove_parts: dict[tuple[str, bytes, int], tuple[bytes, bytes]] = {}

    def _reader(self, binding: Binding) -> BlockReader | None:
        """The block reader of a topic read by a built-in normaliser from a standard type,
        unless its messages depend on the ones before (the gripper state merged into /cmd)."""
        if not binding.standard or (self.normalizer.merge_gripper and binding.role in ("cmd", "gripper")):
            return None
        readers: dict[tuple[str, str], BlockReader] = {
            ("rfid", "std_msgs/msg/String"): self._rfid,
            ("cmd", "geometry_msgs/msg/Twist"): self._twists,
            ("scan", "sensor_msgs/msg/LaserScan"): self._scans,
            ("pose", "nav_msgs/msg/Odometry"): self._poses,
        }
        return readers.get((binding.role, binding.channel.msgtype))

    # ------------------------------------------------------------------ the stream

    def messages(self, raw: Iterator[tuple[str, int, bytes]]) -> Iterator[LogMessage]:
        """semnet's messages of the raw stream (in its order), block by block."""
        block: list[tuple[str, int, bytes]] = []
        for item in raw:
            block.append(item)
            if len(block) == BLOCK:
                yield from self.block(block)
                block = []
        if block:
            yield from self.block(block)

    def block(self, block: RawBlock) -> Iterator[LogMessage]:
        """The messages of one block, in its order: each position's made by its topic's
        block reader, else (or when that cannot read the block) one at a time."""
        made: dict[int, tuple[LogMessage, ...]] = {}
        parts: dict[str, list[int]] = {}
        for i, (topic, _, _) in enumerate(block):
            if topic in self.readers:
                parts.setdefault(topic, []).append(i)
        for topic, where in parts.items():
            out = self.readers[topic]([block[i][2] for i in where], [block[i][1] for i in where])
            if out is not None:
                made.update(zip(where, out))
        normalizer = self.normalizer
        scans_left = self.foxglove_of is not None and any(
            topic == self.foxglove_of and i not in made for i, (topic, _, _) in enumerate(block)
        )
        prepared = normalizer.prepare_scans(block) if scans_left else {}
        for i, (topic, t_ns, data) in enumerate(block):
            messages = made.get(i)
            if messages is not None:
                yield from messages
                continue
            message = normalizer.message(topic, t_ns, data, prepared.get(i))
            if message is None:
                continue
            if topic == self.foxglove_of:
                yield from self._with_foxglove(message, normalizer.scan_frame)
            else:
                yield message

    def _with_foxglove(self, message: LogMessage, frame: str) -> Iterator[LogMessage]:
        """A scan normalised on its own, and its Foxglove scan (the beams' JSON made once)."""
        beams = SharedJson(message.msg["ranges"], finite=message.finite)
        message.share("ranges", beams)
        yield message
        body = bag_scan_message(message.t_ns, frame, message.msg)
        foxglove = LogMessage(FOXGLOVE_SCAN_TOPIC, message.t_ns, body, origin=message.origin, finite=True)
        foxglove.share("ranges", beams)
        yield foxglove

    # ------------------------------------------------------------------ the readers

    def _rfid(self, datas: list[bytes], times: list[int]) -> list[tuple[LogMessage, ...]] | None:
        texts = read_strings(datas)
        if texts is None:
            return None
        try:
            msgs = [rfid_items(text) for text in texts]
        except ValueError:  # said, with its place, by the message-by-message path
            return None
        origin = self.normalizer.source
        return [(LogMessage(RFID_TOPIC, t, msg, origin=origin, finite=True),) for t, msg in zip(times, msgs)]

    def _twists(self, datas: list[bytes], times: list[int]) -> list[tuple[LogMessage, ...]] | None:
        twists = read_twists(datas)
        if twists is None:
            return None
        origin = self.normalizer.source
        out: list[tuple[LogMessage, ...]] = []
        for t_ns, (lx, _, _, _, _, az) in zip(times, twists):
            msg = {"linear": finite(lx), "angular": finite(az)}
            if math.isfinite(lx) and math.isfinite(az):
                data = b'{"angular":%r,"linear":%r}' % (az, lx)  # (module docstring: as json writes them)
            else:
                data = encode_json(msg, finite=True)
            out.append((LogMessage(CMD_TOPIC, t_ns, msg, data=data, origin=origin, finite=True),))
        return out

    def _poses(self, datas: list[bytes], times: list[int]) -> list[tuple[LogMessage, ...]] | None:
        poses = read_poses(datas)
        if poses is None:
            return None
        origin = self.normalizer.source
        out: list[tuple[LogMessage, ...]] = []
        for t_ns, (px, py, _, x, y, z, w) in zip(times, poses):
            theta = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))  # (normalize.yaw)
            msg = {"x": finite(px), "y": finite(py), "theta": finite(theta)}
            if math.isfinite(px) and math.isfinite(py) and math.isfinite(theta):
                data = b'{"theta":%r,"x":%r,"y":%r}' % (theta, px, py)
            else:
                data = encode_json(msg, finite=True)
            out.append((LogMessage(POSE_TOPIC, t_ns, msg, data=data, origin=origin, finite=True),))
        return out

    def _scans(self, datas: list[bytes], times: list[int]) -> list[tuple[LogMessage, ...]] | None:
        """The block's scans (their bodies read from their JSON when asked for: most are only
        written), each with its Foxglove scan; the beams rounded and written a block at a time."""
        scans = read_scans(datas)
        if scans is None:
            return None
        origin, heads = self.normalizer.source, self._scan_heads
        rounded = f32_array(scans.beams)
        out: list[tuple[LogMessage, ...]] = []
        start = 0
        for t_ns, frame, raw, fields, count in zip(times, scans.frames, scans.fields_raw, scans.fields, scans.counts):
            beams_json = encode_json_numbers(rounded[start : start + count])
            start += count
            piece = heads.get(raw)
            if piece is None:
                piece = _remember(heads, raw, _scan_head(fields))
            head_msg, head = piece
            scan = LogMessage(SCAN_TOPIC, t_ns, data=head + beams_json + b"}", origin=origin, finite=True)
            if self.foxglove_of is None:
                out.append((scan,))
                continue
            key = (frame, raw, count)
            parts = self._foxglove_parts.get(key)
            if parts is None:
                parts = _remember(self._foxglove_parts, key, _foxglove_parts(frame, head_msg, count))
            before, after = parts
            stamp = b'{"nsec":%d,"sec":%d}}' % (t_ns % NS_PER_S, t_ns // NS_PER_S)
            body = before + beams_json + after + stamp
            out.append((scan, LogMessage(FOXGLOVE_SCAN_TOPIC, t_ns, data=body, origin=origin, finite=True)))
        return out


def _scan_head(fields: tuple[float, ...]) -> tuple[dict[str, Any], bytes]:
    """A /scan's fixed fields (from its seven float32: angle_min, angle_max,
    angle_increment, time_increment, scan_time, range_min, range_max), and its JSON up to
    the beams (``ranges`` is the last key: the rest is the beams and ``}``)."""
    angle_min, _, angle_increment, _, _, _, range_max = fields
    head = {
        "angle_min": f32_finite(angle_min),
        "angle_increment": f32_finite(angle_increment),
        "range_max": f32_finite(range_max),
    }
    return head, _split_at(encode_json({**head, "ranges": 0}, finite=True), b"ranges")[0]


def _foxglove_parts(frame: str, head: dict[str, Any], count: int) -> tuple[bytes, bytes]:
    """The JSON of a ``foxglove.LaserScan`` (:func:`bag_scan_message`) of a scan with these
    fixed fields and ``count`` beams: before its beams, and after them up to its
    timestamp's value (``timestamp`` is the last key)."""
    template = {**bag_scan_message(0, frame, {**head, "ranges": [0.0] * count}), "ranges": 0, "timestamp": 0}
    before, rest = _split_at(encode_json(template, finite=True), b"ranges")
    return before, _split_at(rest, b"timestamp")[0]
