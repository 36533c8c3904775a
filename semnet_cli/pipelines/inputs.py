"""Opening the ``--input``s of a command: MCAP logs, or ``-`` for JSON lines on stdin."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import dataclass

from semnet_cli.errors import SemnetError
from semnet_cli.io.jsonl import LineFaults, read_jsonl
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.topics import RFID_TOPIC


@dataclass
class InputRun:
    """One ``--input``: its name, its message stream and (for files) its time span."""

    name: str
    messages: Iterator[LogMessage]
    span_ns: int | None = None
    faults: LineFaults | None = None  #: a live stream's malformed lines, skipped (docs/model.md §8)


def check_input_names(names: list[str]) -> None:
    """Stdin can be read once: ``-`` given twice would make the second run empty."""
    if names.count("-") > 1:
        raise SemnetError("--input - (stdin) can be given once; it is read to its end the first time")


def open_input(name: str) -> InputRun:
    """Open one ``--input``: an MCAP file (checked to hold /rfid) or ``-`` for JSON lines
    (read as bytes, so that a line that is not UTF-8 spoils only itself)."""
    if name == "-":
        faults = LineFaults("<stdin>")
        return InputRun("<stdin>", read_jsonl(getattr(sys.stdin, "buffer", sys.stdin), "<stdin>", faults), None, faults)
    summary = summarize(name)
    if not any(t.topic == RFID_TOPIC and t.count > 0 for t in summary.topics):
        topics = ", ".join(t.topic for t in summary.topics) or "none"
        raise SemnetError(f"no {RFID_TOPIC} messages in this log (topics: {topics}): nothing to perceive", name)
    return InputRun(name, read_messages(name), summary.end_ns - summary.start_ns)
