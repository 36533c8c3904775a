"""Live input: a stream of JSON lines, one message each (docs/model.md §8).

Each line is ``{"t": seconds, "topic": "/rfid", "msg": {...}}``; the same messages as a
raw MCAP log carries, so a robot bridge, a script or CI can pipe into ``--input -``.

A live stream survives its faults: given a :class:`LineFaults`, a malformed line (not
UTF-8, not JSON, nested too deeply, longer than :data:`MAX_LINE_BYTES`, a ``t`` that is not
a finite time from 0 to :data:`~semnet_cli.io.sampling.MAX_TIME_NS`, or earlier than the
line before, a topic that is not text, NaN or Infinity inside the message, an ``/rfid``
message wrong in meaning: :func:`semnet_cli.io.messages.rfid_problem`) is skipped and
reported with its number, and a cut last line (the stream ended mid-line) is dropped with a
warning: what was recorded before is kept. Reading also ends when a stop is requested
(Ctrl-C, SIGTERM, SIGHUP: :mod:`semnet_cli.io.stop`), even while waiting for a line.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import IO, Any

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage, encode_json, rfid_problem
from semnet_cli.io.sampling import MAX_TIME_NS
from semnet_cli.io.stop import InputStopped, blocking_read, stop_requested
from semnet_cli.io.topics import RFID_TOPIC

#: The longest line read whole (16 MiB); a longer one is skipped, never held in memory.
MAX_LINE_BYTES = 16 * 1024 * 1024
#: Malformed lines reported one by one; beyond, they are counted.
MAX_REPORTED_FAULTS = 10
#: The latest ``t`` accepted, in seconds.
MAX_T_S = MAX_TIME_NS / NS_PER_S


@dataclass
class LineFaults:
    """The malformed lines of a live stream, skipped: the first few with their numbers."""

    name: str
    count: int = 0
    first: list[tuple[int, str]] = field(default_factory=list)

    def add(self, line: int, message: str) -> None:
        self.count += 1
        if len(self.first) < MAX_REPORTED_FAULTS:
            self.first.append((line, message))

    def warnings(self) -> list[str]:
        """One warning per reported line, and one for the rest."""
        out = [f"{self.name}:{line}: {message}; line skipped" for line, message in self.first]
        if self.count > len(self.first):
            out.append(f"{self.name}: {self.count - len(self.first)} more malformed line(s) skipped")
        if self.count > 1:
            out.append(f"{self.name}: {self.count} malformed line(s) skipped in all")
        return out

    def error(self, what: str) -> SemnetError:
        """The first fault as a one-line error, for a stream that gave nothing else (``what``)."""
        line, message = self.first[0]
        more = f" ({self.count} malformed line(s) in all)" if self.count > 1 else ""
        return SemnetError(f"{message}{more}; {what}", self.name, line)


def _ends_line(piece: bytes | str) -> bool:
    return piece.endswith(b"\n") if isinstance(piece, bytes) else piece.endswith("\n")


def _lines(stream: IO[Any]) -> Iterator[tuple[bytes | str, bool]]:
    """The stream's lines as (line, too_long), each at most MAX_LINE_BYTES (+1) long; a
    longer line is read to its end in pieces and given as its first piece only."""
    while not stop_requested():
        try:
            with blocking_read():
                line = stream.readline(MAX_LINE_BYTES + 1)
        except InputStopped:
            return
        if not line:
            return
        too_long = len(line) > MAX_LINE_BYTES and not _ends_line(line)
        while too_long:  # skip the rest of it
            try:
                with blocking_read():
                    rest = stream.readline(MAX_LINE_BYTES)
            except InputStopped:
                return
            if not rest or _ends_line(rest):
                break
        yield line, too_long


def _parse(text: str) -> tuple[int, str, dict[str, Any], bytes]:
    """One line's (t_ns, topic, msg, its JSON bytes); ValueError says what is wrong."""
    try:
        record = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not a JSON line ({exc.msg})") from None
    except RecursionError:
        raise ValueError("not a JSON line (nested too deeply)") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise ValueError(f"not a JSON line ({exc})") from None
    if not isinstance(record, dict):
        raise ValueError('expected an object {"t": ..., "topic": ..., "msg": {...}}')
    t, topic, msg = record.get("t"), record.get("topic"), record.get("msg")
    if isinstance(t, bool) or not isinstance(t, (int, float)):
        raise ValueError('"t" must be a number of seconds')
    if not (math.isfinite(t) and 0 <= t <= MAX_T_S):
        raise ValueError(f'"t" must be a time in seconds from 0 to {MAX_T_S:.6g}, got {t!r}')
    if not isinstance(topic, str) or not topic:
        raise ValueError('"topic" must be a non-empty string')
    try:
        topic.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError(f'"topic" is not valid text ({topic!r})') from None
    if not isinstance(msg, dict):
        raise ValueError('"msg" must be a JSON object')
    problem = rfid_problem(msg) if topic == RFID_TOPIC else None
    if problem is not None:  # wrong in meaning is skipped as wrong in syntax is
        raise ValueError(f"{RFID_TOPIC}: {problem}")
    try:
        data = encode_json(msg)
    except (ValueError, RecursionError):
        raise ValueError('"msg" holds NaN or Infinity (not JSON numbers) or is nested too deeply') from None
    return round(t * NS_PER_S), topic, msg, data


def read_jsonl(stream: IO[Any], name: str = "<stdin>", faults: LineFaults | None = None) -> Iterator[LogMessage]:
    """Stream live input: one ``{"t": seconds, "topic": ..., "msg": {...}}`` per line.

    ``stream`` gives text or bytes (bytes are decoded as UTF-8 line by line, so one bad byte
    spoils one line). Blank lines are skipped; times must not go backwards. Without
    ``faults`` the first malformed line is a one-line error; with it, malformed lines are
    skipped and collected there (module docstring).
    """
    last_ns: int | None = None
    for line_no, (raw, too_long) in enumerate(_lines(stream), start=1):
        cut = not too_long and not _ends_line(raw)
        try:
            if too_long:
                raise ValueError(f"line longer than {MAX_LINE_BYTES} bytes")
            try:
                text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
            except UnicodeDecodeError:
                raise ValueError("not UTF-8 text") from None
            if not text.strip():
                continue
            t_ns, topic, msg, data = _parse(text)
            if last_ns is not None and t_ns < last_ns:
                raise ValueError(f'"t" goes backwards ({t_ns / NS_PER_S} s after {last_ns / NS_PER_S} s)')
        except ValueError as exc:
            reason = "the last line is cut off (the input ended mid-line)" if cut else str(exc)
            if faults is None:
                raise SemnetError(reason, name, line_no) from None
            faults.add(line_no, reason)
            continue
        last_ns = t_ns
        yield LogMessage(topic, t_ns, msg, data=data, origin=name)
