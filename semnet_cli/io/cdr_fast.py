"""Direct CDR readers of the standard messages semnet's built-in normalisers read.

rosbags decodes a message into its full object tree, one generated function and one class
per nested type; for the four types of nearly every robot's bag (LaserScan, Odometry,
Twist, String) that is most of the cost of decoding. These readers walk the same CDR
layout (XCDR1: a 4-byte encapsulation header, then each field aligned to its size from
the body's start) and build only the attributes the normalisers read (io/normalize), as
plain namespaces with the values rosbags gives (Python floats, a float32 array of beams).

They are used only where the bag's definition of the type, and of every type in it, is
the standard one (:func:`standard_layout`), and a payload they cannot read (cut short,
not UTF-8, a size that does not match) goes to rosbags' decoder, whose error it raises:
they change how fast a message is read, never what is read or which error is said.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

#: The types read here, and the nested types whose definitions they rely on.
FAST_TYPES: dict[str, tuple[str, ...]] = {
    "std_msgs/msg/String": (),
    "geometry_msgs/msg/Twist": ("geometry_msgs/msg/Vector3",),
    "sensor_msgs/msg/LaserScan": ("std_msgs/msg/Header", "builtin_interfaces/msg/Time"),
    "nav_msgs/msg/Odometry": (
        "std_msgs/msg/Header",
        "builtin_interfaces/msg/Time",
        "geometry_msgs/msg/PoseWithCovariance",
        "geometry_msgs/msg/Pose",
        "geometry_msgs/msg/Point",
        "geometry_msgs/msg/Quaternion",
        "geometry_msgs/msg/TwistWithCovariance",
        "geometry_msgs/msg/Twist",
        "geometry_msgs/msg/Vector3",
    ),
}

_U32 = {"<": struct.Struct("<I"), ">": struct.Struct(">I")}
_I32_U32 = {"<": struct.Struct("<iI"), ">": struct.Struct(">iI")}
_F32X7 = {"<": struct.Struct("<7f"), ">": struct.Struct(">7f")}
_F64X6 = {"<": struct.Struct("<6d"), ">": struct.Struct(">6d")}
_F64X7 = {"<": struct.Struct("<7d"), ">": struct.Struct(">7d")}
_BEAM = {"<": np.dtype("<f4"), ">": np.dtype(">f4")}
_COVARIANCE = 36 * 8
_NATIVE = "<" if np.little_endian else ">"


def standard_layout(fielddefs: dict[str, Any], standard: dict[str, Any], msgtype: str) -> bool:
    """Whether ``msgtype`` and every type in it are defined in ``fielddefs`` (the bag's
    types) exactly as in ``standard`` (rosbags' store of a distro)."""
    if msgtype not in FAST_TYPES:
        return False
    return all(
        name in fielddefs and name in standard and fielddefs[name] == standard[name]
        for name in (msgtype, *FAST_TYPES[msgtype])
    )


def _read_text(data: bytes, pos: int, size_of: struct.Struct) -> tuple[str, int] | None:
    """The CDR string at offset ``pos`` (its length, read with ``size_of``, 4-aligned, counts
    the terminating NUL) and the offset after it; None when it is not one (cut short, no
    NUL, not UTF-8). Offsets from the body's start or the payload's give the same
    alignment: the body starts 4 bytes in."""
    pos = (pos + 3) & -4
    if pos + 4 > len(data):
        return None
    size: int = size_of.unpack_from(data, pos)[0]
    stop = pos + 4 + size
    if size < 1 or stop > len(data) or data[stop - 1] != 0:
        return None
    try:
        return data[pos + 4 : stop - 1].decode(), stop
    except UnicodeDecodeError:
        return None


def _string(body: bytes, pos: int, end: str) -> tuple[str, int]:
    """A CDR string at ``pos`` and the offset after it (:func:`_read_text`), or ValueError."""
    found = _read_text(body, pos, _U32[end])
    if found is None:
        raise ValueError("bad string")
    return found


def _header(body: bytes, end: str) -> tuple[SimpleNamespace, int]:
    sec, nanosec = _I32_U32[end].unpack_from(body, 0)
    frame_id, pos = _string(body, 8, end)
    return SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec), frame_id=frame_id), pos


def _check_size(pos: int, body: bytes) -> None:
    """As rosbags checks: at most 3 bytes of padding after the last field."""
    if pos + 3 < len(body):
        raise ValueError("size mismatch")


def _read_string(body: bytes, end: str) -> Any:
    data, pos = _string(body, 0, end)
    _check_size(pos, body)
    return SimpleNamespace(data=data)


def _read_twist(body: bytes, end: str) -> Any:
    lx, ly, lz, ax, ay, az = _F64X6[end].unpack_from(body, 0)
    _check_size(48, body)
    return SimpleNamespace(linear=SimpleNamespace(x=lx, y=ly, z=lz), angular=SimpleNamespace(x=ax, y=ay, z=az))


def _read_scan(body: bytes, end: str) -> Any:
    header, pos = _header(body, end)
    pos = (pos + 3) & -4
    angle_min, angle_max, angle_increment, time_increment, scan_time, range_min, range_max = _F32X7[end].unpack_from(
        body, pos
    )
    pos += 28
    ranges, pos = _beams(body, pos, end)
    intensities, pos = _beams(body, pos, end)
    _check_size(pos, body)
    return SimpleNamespace(
        header=header,
        angle_min=angle_min,
        angle_max=angle_max,
        angle_increment=angle_increment,
        time_increment=time_increment,
        scan_time=scan_time,
        range_min=range_min,
        range_max=range_max,
        ranges=ranges,
        intensities=intensities,
    )


def _beams(body: bytes, pos: int, end: str) -> tuple[np.ndarray, int]:
    """A float32 sequence at ``pos`` (4-aligned), in the machine's byte order as rosbags gives it."""
    (count,) = _U32[end].unpack_from(body, pos)
    values = np.frombuffer(body, dtype=_BEAM[end], count=count, offset=pos + 4)
    return (values if end == _NATIVE else values.astype(np.float32)), pos + 4 + 4 * count


def _read_odometry(body: bytes, end: str) -> Any:
    header, pos = _header(body, end)
    child_frame_id, pos = _string(body, pos, end)
    pos = (pos + 7) & -8
    px, py, pz, qx, qy, qz, qw = _F64X7[end].unpack_from(body, pos)
    pos += 56 + _COVARIANCE
    lx, ly, lz, ax, ay, az = _F64X6[end].unpack_from(body, pos)  # (8-aligned already)
    pos += 48 + _COVARIANCE
    if pos > len(body):
        raise ValueError("cut short")
    _check_size(pos, body)
    pose = SimpleNamespace(
        position=SimpleNamespace(x=px, y=py, z=pz), orientation=SimpleNamespace(x=qx, y=qy, z=qz, w=qw)
    )
    twist = SimpleNamespace(linear=SimpleNamespace(x=lx, y=ly, z=lz), angular=SimpleNamespace(x=ax, y=ay, z=az))
    return SimpleNamespace(
        header=header,
        child_frame_id=child_frame_id,
        pose=SimpleNamespace(pose=pose),
        twist=SimpleNamespace(twist=twist),
    )


_READERS: dict[str, Callable[[bytes, str], Any]] = {
    "std_msgs/msg/String": _read_string,
    "geometry_msgs/msg/Twist": _read_twist,
    "sensor_msgs/msg/LaserScan": _read_scan,
    "nav_msgs/msg/Odometry": _read_odometry,
}


def fast_decoder(msgtype: str, full: Callable[[bytes], Any]) -> Callable[[bytes], Any]:
    """A decoder of ``msgtype``'s CDR messages (one of :data:`FAST_TYPES`) that reads them
    directly, and hands a payload it cannot read to ``full`` (rosbags' decoder)."""
    read = _READERS[msgtype]

    def decode(data: bytes) -> Any:
        head = data[:2]
        if len(data) >= 4 and (head == b"\x00\x01" or head == b"\x00\x00"):
            try:
                return read(data[4:], "<" if head == b"\x00\x01" else ">")
            except (struct.error, ValueError, IndexError):  # UnicodeDecodeError is a ValueError
                pass
        return full(data)

    return decode


# ----------------------------------------------------------------------------- blocks of messages
#
# The readers below take many little-endian messages of one type at once (a block of a
# bag's topic) and give only the values semnet's normalisers read, as tuples and arrays:
# no namespace per message. A block they cannot read whole (a big-endian message, one cut
# short, a size that does not match) gives None, and the caller reads it message by
# message with the readers above, whose errors it then says: the checks are theirs.

_LE_HEAD = b"\x00\x01"
_U32_LE = struct.Struct("<I")
_SCAN_LE = struct.Struct("<7fI")  #: the seven float32 fields, then the beams' count
_TWIST_LE = struct.Struct("<6d")
_POSE_LE = struct.Struct("<7d")


def _fits(end: int, data: bytes) -> bool:
    """As :func:`_check_size`: the fields end within the payload, at most 3 bytes before its end."""
    return end <= len(data) and end + 3 >= len(data)


def _rows(datas: Sequence[bytes]) -> np.ndarray | None:
    """Several payloads of one length as the rows of one byte array; None for fewer than
    two, or payloads of other lengths."""
    if len(datas) < 2:
        return None
    size = len(datas[0])
    if any(len(data) != size for data in datas):
        return None
    return np.frombuffer(b"".join(datas), dtype=np.uint8).reshape(len(datas), size)


def _alike(rows: np.ndarray, *spans: tuple[int, int]) -> bool:
    """Whether every row holds the first row's bytes in each span (start, stop): then every
    payload has the first one's layout, and what the first one's checks found holds for all."""
    return all(bool((rows[:, a:b] == rows[0, a:b]).all()) for a, b in spans if b > a)


def _as(rows: np.ndarray, start: int, stop: int, dtype: str) -> np.ndarray:
    """The bytes ``start:stop`` of every row read as ``dtype``: one row of values a payload."""
    return np.ascontiguousarray(rows[:, start:stop]).view(dtype)


@dataclass
class ScanBlock:
    """A block of LaserScans: per scan, its frame, the bytes of its seven float32 fields
    (the key of what is made from them), those fields and its beam count; and every scan's
    beams, one after the other, in one float32 array."""

    frames: list[str]
    fields_raw: list[bytes]
    fields: list[tuple[float, ...]]
    counts: list[int]
    beams: np.ndarray


def _scan_layout(data: bytes) -> tuple[str, int, int, int] | None:
    """A LaserScan's frame, and where its seven float32 fields and its beams lie (fields at
    ``pos``, beams from ``start`` to ``end``), its checks made; None: not one."""
    if data[:2] != _LE_HEAD:
        return None
    found = _read_text(data, 12, _U32_LE)  # header.frame_id
    if found is None:
        return None
    frame, stop = found
    pos = (stop + 3) & -4
    if pos + 32 > len(data):
        return None
    count: int = _U32_LE.unpack_from(data, pos + 28)[0]
    start = pos + 32
    end = start + 4 * count
    if end + 4 > len(data):
        return None
    stop = end + 4 + 4 * _U32_LE.unpack_from(data, end)[0]  # the intensities, which semnet does not read
    return (frame, pos, start, end) if _fits(stop, data) else None


def read_scans(datas: Sequence[bytes]) -> ScanBlock | None:
    """The LaserScans of ``datas`` (module section comment), or None. Payloads that all
    share the first one's layout (frame, beam count: a laser's usual stream) are read as
    the rows of one array."""
    first = _scan_layout(datas[0]) if datas else None
    if first is None:
        return None
    rows = _rows(datas)
    frame, pos, start, end = first
    if rows is not None and _alike(rows, (0, 4), (12, pos), (pos + 28, start), (end, end + 4)):
        n = len(datas)
        fields = rows[:, pos : pos + 28]
        if _alike(fields, (0, 28)):
            fields_raw, values = [bytes(fields[0])] * n, [_SCAN_LE.unpack_from(datas[0], pos)[:7]] * n
        else:
            fields_raw = [row.tobytes() for row in fields]
            values = [tuple(v) for v in _as(rows, pos, pos + 28, "<f4").tolist()]
        beams = _as(rows, start, end, "<f4").reshape(-1) if end > start else np.zeros(0, dtype="<f4")
        return ScanBlock([frame] * n, fields_raw, values, [(end - start) // 4] * n, beams)
    frames, fields_raw, values, counts, beams_parts = [], [], [], [], []
    for data in datas:
        layout = _scan_layout(data)
        if layout is None:
            return None
        frame, pos, start, end = layout
        frames.append(frame)
        fields_raw.append(data[pos : pos + 28])
        values.append(_SCAN_LE.unpack_from(data, pos)[:7])
        counts.append((end - start) // 4)
        beams_parts.append(data[start:end])
    return ScanBlock(frames, fields_raw, values, counts, np.frombuffer(b"".join(beams_parts), dtype="<f4"))


def _pose_layout(data: bytes) -> int | None:
    """Where an Odometry message's pose (seven float64) lies, its checks made; None: not one."""
    if data[:2] != _LE_HEAD:
        return None
    frame = _read_text(data, 12, _U32_LE)  # header.frame_id
    child = _read_text(data, frame[1], _U32_LE) if frame is not None else None  # child_frame_id
    if child is None:
        return None
    stop = child[1]
    pos = ((stop - 4 + 7) & -8) + 4
    return pos if _fits(pos + 56 + _COVARIANCE + 48 + _COVARIANCE, data) else None


def read_poses(datas: Sequence[bytes]) -> list[Sequence[float]] | None:
    """The Odometry messages of ``datas``: each pose's position and orientation (x, y, z,
    qx, qy, qz, qw), or None (module section comment); payloads of the first one's layout
    (its frames) are read as the rows of one array."""
    first = _pose_layout(datas[0]) if datas else None
    if first is None:
        return None
    rows = _rows(datas)
    if rows is not None and _alike(rows, (0, 4), (12, first)):
        values: list[Sequence[float]] = _as(rows, first, first + 56, "<f8").tolist()
        return values
    out: list[Sequence[float]] = []
    for data in datas:
        pos = _pose_layout(data)
        if pos is None:
            return None
        out.append(_POSE_LE.unpack_from(data, pos))
    return out


def read_twists(datas: Sequence[bytes]) -> list[Sequence[float]] | None:
    """The Twists of ``datas``: each one's six float64 (linear x, y, z, angular x, y, z), or None."""
    rows = _rows(datas)
    if rows is not None and _fits(52, datas[0]) and datas[0][:2] == _LE_HEAD and _alike(rows, (0, 4)):
        values: list[Sequence[float]] = _as(rows, 4, 52, "<f8").tolist()
        return values
    out: list[Sequence[float]] = []
    for data in datas:
        if data[:2] != _LE_HEAD or not _fits(52, data):
            return None
        out.append(_TWIST_LE.unpack_from(data, 4))
    return out


def read_strings(datas: Sequence[bytes]) -> list[str] | None:
    """The Strings of ``datas``, or None."""
    out = []
    for data in datas:
        if data[:2] != _LE_HEAD:
            return None
        found = _read_text(data, 4, _U32_LE)
        if found is None or not _fits(found[1], data):
            return None
        out.append(found[0])
    return out
