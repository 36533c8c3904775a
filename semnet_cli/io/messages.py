"""One message of a log, and the one JSON encoding of every message semnet writes.

A message is a topic, a time in integer nanoseconds and a JSON object (docs/model.md §8).
Its body is decoded lazily: copying a message from one log to another costs no JSON work.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from semnet_cli.errors import SemnetError

NS_PER_S = 1_000_000_000


class LogMessage:
    """One message of a log: its topic, its time in nanoseconds and its JSON body.

    The body is decoded only when :attr:`msg` is first read, and the original bytes are
    kept in :attr:`data`, so copying a /scan message into a session log costs no JSON work.
    """

    __slots__ = ("_data", "_msg", "_shared", "finite", "origin", "t_ns", "topic")

    def __init__(
        self,
        topic: str,
        t_ns: int,
        msg: dict[str, Any] | None = None,
        *,
        data: bytes | None = None,
        origin: str = "<input>",
        finite: bool = False,
    ) -> None:
        if msg is None and data is None:
            raise ValueError("a LogMessage needs msg or data")
        self.topic = topic
        self.t_ns = t_ns
        self._msg = msg
        self._data = data
        self.origin = origin
        #: every number in ``msg`` is finite (a normaliser's message): :func:`encode_json` may take its fast path
        self.finite = finite
        #: a field whose JSON other messages hold too, encoded once (:meth:`share`)
        self._shared: tuple[str, SharedJson] | None = None

    def share(self, key: str, shared: SharedJson) -> None:
        """Say that ``msg[key]`` is ``shared.value``, whose JSON is written once for every
        message that holds it (a scan's beams, in /scan and in its foxglove.LaserScan)."""
        self._shared = (key, shared)

    @property
    def msg(self) -> dict[str, Any]:
        if self._msg is None:
            self._msg = decode_json_message(self.origin, self.topic, self.t_ns, self._data or b"")
        return self._msg

    @property
    def data(self) -> bytes:
        if self._data is None:
            if self._shared is not None and self._msg is not None:
                self._data = encode_json_with(self._msg, *self._shared, finite=self.finite)
            else:
                self._data = encode_json(self._msg, finite=self.finite)
        return self._data

    def __repr__(self) -> str:
        return f"LogMessage({self.topic!r}, {self.t_ns}, {self.msg!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, LogMessage) and (self.topic, self.t_ns, self.msg) == (
            other.topic,
            other.t_ns,
            other.msg,
        )


def encode_json(msg: Any, *, finite: bool = False) -> bytes:
    """Compact, key-sorted JSON: the one encoding of every message semnet writes.

    The bytes are those of ``json.dumps(msg, separators=(",", ":"), sort_keys=True,
    allow_nan=False)``, always. Encoding is a large part of reading a bag (every message
    is written to the session log), so orjson (5-10x faster) writes it first, and its
    bytes are kept only when nothing in them can differ from json's
    (:func:`_orjson_writes_as_json`, non-ASCII, and ``null``, which may be a NaN json refuses,
    unless the caller says every number is finite); else json writes it, as before.
    """
    try:
        data = orjson.dumps(msg, option=orjson.OPT_SORT_KEYS)
    except TypeError:  # (orjson.JSONEncodeError) an integer beyond 64 bits, a key that is no string
        data = b""
    if data and data.isascii() and (finite or b"null" not in data) and _orjson_writes_as_json(data):
        return data
    return json.dumps(msg, separators=(",", ":"), sort_keys=True, allow_nan=False).encode()


def encode_json_numbers(values: np.ndarray) -> bytes:
    """:func:`encode_json` of a float64 array's values as a list, NaN as ``null``
    (:func:`semnet_cli.io.normalize.f32_array`'s beams): orjson writes an array's numbers
    as it writes floats, without a Python float each, and its bytes are kept on the same
    condition (:func:`_orjson_writes_as_json`)."""
    data = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)
    if _orjson_writes_as_json(data):
        return data
    return encode_json([None if v != v else v for v in values.tolist()], finite=True)


class SharedJson:
    """One value several messages hold, and its JSON (:func:`encode_json`'s bytes), made on
    first use: a scan's beams are most of the bytes of /scan and of its foxglove.LaserScan."""

    __slots__ = ("_data", "finite", "value")

    def __init__(self, value: Any, *, finite: bool = False) -> None:
        self.value = value
        self.finite = finite
        self._data: bytes | None = None

    @property
    def data(self) -> bytes:
        if self._data is None:
            self._data = encode_json(self.value, finite=self.finite)
        return self._data


def encode_json_with(msg: dict[str, Any], key: str, shared: SharedJson, *, finite: bool = False) -> bytes:
    """:func:`encode_json` of ``msg``, whose ``msg[key]`` is ``shared.value``: the rest is
    encoded (and checked) with the key alone and ``shared.data`` set in as it is. The bytes are
    json.dumps' all the same: its compact, key-sorted output of an object is its members'
    outputs in key order, and each part is json's (else the whole goes to encode_json)."""
    if msg.get(key) is not shared.value:
        return encode_json(msg, finite=finite)
    rest = {**msg, key: 0}  # the other members and the key, checked as encode_json checks a message
    try:
        head = orjson.dumps(rest, option=orjson.OPT_SORT_KEYS)
    except TypeError:
        return encode_json(msg, finite=finite)
    if not (head.isascii() and (finite or b"null" not in head) and _orjson_writes_as_json(head)):
        return encode_json(msg, finite=finite)
    rest[key] = orjson.Fragment(shared.data)
    return orjson.dumps(rest, option=orjson.OPT_SORT_KEYS)


#: Maps every digit to ``0``: a run of 19 zeros after it is an integer orjson might read as a float.
_DIGITS = bytes.maketrans(b"123456789", b"000000000")
_LONG_NUMBER = b"0" * 19


def _orjson_writes_as_json(data: bytes) -> bool:
    """Whether orjson's ASCII output holds nothing it writes otherwise than ``json.dumps``:
    a number with an exponent (``1e-7`` against ``1e-07``), one in [1e-5, 1e-4) without one
    (``0.00001`` against ``1e-05``), DEL (raw against ``\\u007f``). Found by substrings (a
    digit before ``e`` is ``0e`` once every digit is ``0``): a string that merely looks
    like one sends the message to json, which costs time only. Text without any ``e`` (a
    scan's beams, shared) has no exponent and skips the translation."""
    if b"0.0000" in data or b"\x7f" in data:
        return False
    return b"e" not in data or b"0e" not in data.translate(_DIGITS)


def decode_json(data: bytes) -> Any:
    """A JSON text as Python data, exactly as the standard library's ``json.loads`` reads it.

    Reading every message is the floor of every pipeline (docs/performance.md), so the body
    goes through orjson (3-5x faster on a laser scan) whenever orjson reads it the same way:
    always, except for what it refuses (NaN and Infinity, lone surrogates, not UTF-8) and
    for integers of 19 digits or more, which it may turn into floats. Those go to ``json``.
    """
    if _LONG_NUMBER not in data.translate(_DIGITS):
        try:
            return orjson.loads(data)
        except orjson.JSONDecodeError:
            pass
    return json.loads(data)


def decode_json_message(path: str | Path, topic: str, t_ns: int, data: bytes) -> dict[str, Any]:
    """A message body as a JSON object, or a one-line error naming the log, topic and time."""
    try:
        msg = decode_json(data)
    except RecursionError:  # deeply nested JSON: the decoder's recursion limit
        raise SemnetError(f"{topic} at {t_ns / NS_PER_S:.3f} s: message is nested too deeply", path) from None
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError among them, and over-long integers
        raise SemnetError(f"{topic} at {t_ns / NS_PER_S:.3f} s: message is not JSON ({exc})", path) from None
    if not isinstance(msg, dict):
        raise SemnetError(f"{topic} at {t_ns / NS_PER_S:.3f} s: message is not a JSON object", path)
    return msg


def rfid_problem(msg: dict[str, Any]) -> str | None:
    """What is wrong in meaning with an ``/rfid`` message (None: nothing): ``tags`` a list of
    tag ids, ``strength`` (optional) a list as long, each a number in [0, 1], ``bearing``
    (optional) likewise, each radians in [-pi, pi] or null. One rule for
    every reader: a log's bad read is an error, a live stream's is skipped
    (:mod:`semnet_cli.io.jsonl`)."""
    tags = msg.get("tags")
    if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
        return '"tags" must be a list of tag ids'
    strength = msg.get("strength")
    if strength is not None:
        if not isinstance(strength, list) or len(strength) != len(tags):
            return '"strength" must be a list as long as "tags"'
        for tag, value in zip(tags, strength):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                return f"strength of {tag} must be in [0, 1], got {value!r}"  # (NaN fails the comparison)
    return bearing_problem(tags, msg.get("bearing"))


def bearing_problem(tags: list[str], bearing: Any) -> str | None:
    """What is wrong with an ``/rfid`` message's optional ``bearing`` (an antenna array's
    angle of arrival): a list as long as ``tags``, each radians in [-pi, pi] or null (a tag
    read without one, such as a room's area tag)."""
    if bearing is None:
        return None
    if not isinstance(bearing, list) or len(bearing) != len(tags):
        return '"bearing" must be a list as long as "tags"'
    for tag, value in zip(tags, bearing):
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not -math.pi <= value <= math.pi:
            return f"bearing of {tag} must be radians in [-pi, pi] or null, got {value!r}"
    return None
