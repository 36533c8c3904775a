"""Live input: a stream of JSON lines, one message each (docs/model.md §8).

Each line is ``{"t": seconds, "topic": "/rfid", "msg": {...}}``; the same messages as a
raw MCAP log carries, so a robot bridge, a script or CI can pipe into ``--input -``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import IO

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage


def read_jsonl(stream: IO[str], name: str = "<stdin>") -> Iterator[LogMessage]:
    """Stream live input: one ``{"t": seconds, "topic": ..., "msg": {...}}`` per line.

    Blank lines are skipped; times must not go backwards (a live source is in time order).
    """
    last_ns: int | None = None
    for line_no, line in enumerate(stream, start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise SemnetError(f"not a JSON line ({exc.msg})", name, line_no) from None
        if not isinstance(record, dict):
            raise SemnetError('expected an object {"t": ..., "topic": ..., "msg": {...}}', name, line_no)
        t, topic, msg = record.get("t"), record.get("topic"), record.get("msg")
        if isinstance(t, bool) or not isinstance(t, (int, float)):
            raise SemnetError('"t" must be a number of seconds', name, line_no)
        if not isinstance(topic, str) or not topic:
            raise SemnetError('"topic" must be a non-empty string', name, line_no)
        if not isinstance(msg, dict):
            raise SemnetError('"msg" must be a JSON object', name, line_no)
        t_ns = round(t * NS_PER_S)
        if last_ns is not None and t_ns < last_ns:
            raise SemnetError(f'"t" goes backwards ({t} s after {last_ns / NS_PER_S} s)', name, line_no)
        last_ns = t_ns
        yield LogMessage(topic, t_ns, msg, origin=name)
