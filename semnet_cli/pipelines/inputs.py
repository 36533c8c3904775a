"""Opening the ``--input``s of a command: any raw log or bag, or ``-`` for JSON lines on stdin.

An input is auto-detected (docs/model.md §8, :mod:`semnet_cli.io.bags`): an MCAP file
(semnet's JSON logs, or a ROS 2 recording with ``cdr`` channels), a rosbag2 folder, a
sqlite3 ``.db3`` file or a ROS 1 ``.bag``. The topic map binds semnet's roles to its
topics before any message is read, so a bad input fails at once with one line, and the
messages come out as semnet's own JSON messages.
"""

from __future__ import annotations

import glob
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.atomic import note_input
from semnet_cli.io.bags import KIND_NAMES, describe, open_log
from semnet_cli.io.input_files import is_live, refuse_copies, refuse_repeated, require_text_name
from semnet_cli.io.jsonl import LineFaults, read_jsonl
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.normalize import try_bind_roles
from semnet_cli.io.topic_map import RECORD, TopicMap, default_map

if TYPE_CHECKING:  # the live client (asyncio, websockets) is loaded only for a live input
    from semnet_cli.io.live import LiveSource


@dataclass
class InputRun:
    """One ``--input``: its name, its message stream and (for files) its time span."""

    name: str
    messages: Iterator[LogMessage]
    span_ns: int | None = None
    kind: str = "jsonl"
    topics: dict[str, Any] = field(default_factory=dict)  #: role -> the topic, type and encoding read
    warnings: list[str] = field(default_factory=list)
    faults: LineFaults | None = None  #: a live stream's malformed lines, skipped (docs/model.md §8)


#: What a ``--input`` glob may hold (a name with any of these is expanded).
_GLOB_CHARS = set("*?[")


def expand_inputs(names: Sequence[str]) -> list[str]:
    """The ``--input``s with globs expanded (sorted) and ``@LIST`` files read: one path a
    line, blank lines and ``#`` comments skipped, relative paths taken from the list's
    folder. A glob that matches nothing, or a list that cannot be read, is an error."""
    out: list[str] = []
    for name in names:
        if name.startswith("@"):
            out += _read_list(Path(name[1:]))
        elif _GLOB_CHARS & set(name) and not os.path.lexists(name):
            matches = sorted(glob.glob(name))
            if not matches:
                raise SemnetError("no file matches this --input pattern", name)
            out += matches
        else:
            out.append(name)
    return out


def _read_list(path: Path) -> list[str]:
    note_input(path)  # an input of the command as the files it lists are: no output may replace it
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SemnetError(f"cannot read this input list ({getattr(exc, 'strerror', None) or exc})", path) from None
    lines = [line.strip() for line in text.splitlines()]
    return [str(path.parent / line) for line in lines if line and not line.startswith("#")]


def check_input_names(names: list[str], topic_map: TopicMap | None = None, pooled: bool = True) -> None:
    """The ``--input``s of one command, checked before any is opened (docs/model.md §8,
    "Inputs"): stdin is read once (``-`` given twice would make the second run empty); a
    file is given once, whatever the spelling of its path (it would be counted twice), nor
    beside a copy of itself when the inputs are ``pooled`` into one session; a file's name
    is text (it is stored in the session); and a topic map
    (``--topic``/``--topics``) needs a log or bag to apply to: stdin's JSON lines carry
    semnet's own topics, so a map given with stdin alone would be ignored without a word."""
    if names.count("-") > 1:
        raise ParameterError("--input - (stdin) can be given once; it is read to its end the first time")
    refuse_repeated(names, "--input")
    if pooled:  # inputs pooled into one session: a copy's runs would be counted twice
        refuse_copies(names, "--input")
    for name in names:
        if name != "-":
            require_text_name(name)
    if not names or any(name != "-" for name in names) or topic_map is None:
        return
    if not topic_map.is_default:
        raise ParameterError(
            f"{topic_map.sources[-1]}: a topic map applies to logs and bags; --input - (JSON lines on stdin) "
            "carries semnet's own topics (/rfid, /cmd, /scan, /pose): drop the map, or convert the topics"
        )
    if topic_map.time != RECORD:
        raise ParameterError(
            f"--time {topic_map.time} applies to logs and bags; --input - (JSON lines on stdin) gives each "
            'message its time in "t": drop --time'
        )


def input_files(names: Sequence[str], topic_map: TopicMap | None = None) -> list[str]:
    """Every file the ``--input``s and the topic map name: what no output may overwrite
    (stdin and a live robot are no files)."""
    files = (name for name in names if name != "-" and not is_live(name))
    return [*files, *(topic_map.files if topic_map is not None else [])]


@dataclass(frozen=True)
class LiveOptions:
    """How a live input (``ws://HOST:PORT``, docs/live.md) is read (its message times: the
    topic map's time choice)."""

    connect_timeout: float = 5.0
    reconnect_s: float | None = None
    max_duration_s: float | None = None


def _live_messages(source: LiveSource, run: InputRun) -> Iterator[LogMessage]:
    """The live source's messages; at their end its report joins the run's warnings."""
    try:
        yield from source.messages()
    finally:
        run.warnings.extend(source.warnings())
        source.close()


def open_live_input(name: str, topic_map: TopicMap | None, live: LiveOptions | None) -> InputRun:
    """A live input as a run: the robot's server, the map bound to its advertised topics."""
    from semnet_cli.io.live import open_live

    options = live or LiveOptions()
    source = open_live(
        name,
        topic_map or default_map(),
        max_duration_s=options.max_duration_s,
        connect_timeout=options.connect_timeout,
        reconnect_s=options.reconnect_s,
    )
    run = InputRun(name, iter(()), None, "live", source.bindings.to_json(), faults=source.faults)
    run.messages = _live_messages(source, run)
    return run


def open_input(name: str, topic_map: TopicMap | None = None, live: LiveOptions | None = None) -> InputRun:
    """Open one ``--input`` with the topic map (default: the built-in one); ``-`` reads JSON
    lines of semnet's messages from stdin (the map does not apply to them), as bytes, so that
    a line that is not UTF-8 spoils only itself; ``ws://HOST:PORT`` reads a live robot
    (:mod:`semnet_cli.io.live`, with ``live``'s options)."""
    if is_live(name):
        return open_live_input(name, topic_map, live)
    if name == "-":
        faults = LineFaults("<stdin>")
        stream = read_jsonl(getattr(sys.stdin, "buffer", sys.stdin), "<stdin>", faults)
        return InputRun("<stdin>", stream, faults=faults)
    opened = open_log(name, topic_map or default_map())
    return InputRun(
        name,
        opened.messages(),
        opened.info.end_ns - opened.info.start_ns,
        opened.info.kind,
        opened.bindings.to_json(),
        opened.notices(),
    )


@dataclass
class InputDescription:
    """What ``semnet inspect`` reports: a log's kind, topics (type, encoding, count, role)."""

    path: str
    kind: str
    message_count: int
    duration_s: float
    topics: list[dict[str, Any]]
    metadata: dict[str, dict[str, str]]

    def to_json(self) -> dict[str, Any]:
        return {
            "path": self.path,
            "kind": self.kind,
            "messages": self.message_count,
            "duration_s": self.duration_s,
            "topics": {t["topic"]: {k: v for k, v in t.items() if k != "topic"} for t in self.topics},
            "metadata": self.metadata,
        }


def describe_live(url: str, topic_map: TopicMap | None = None) -> list[dict[str, Any]]:
    """``inspect --live``: what a robot's server advertises (:func:`semnet_cli.io.live.describe_live`)."""
    from semnet_cli.io import live

    return live.describe_live(url, topic_map)


def describe_input(name: str, topic_map: TopicMap | None = None) -> InputDescription:
    """A log's topics with their types, encodings, counts and the role each feeds under
    ``topic_map`` (or why it cannot); nothing is decoded, and a problem is shown, not raised."""
    info, types = describe(name)
    roles = try_bind_roles(topic_map or default_map(), info.channels, types)
    topics = [
        {
            "topic": c.topic,
            "type": c.msgtype,
            "schema": c.msgtype,
            "encoding": c.encoding,
            "count": c.count,
            "role": roles.get(c.topic, ""),
        }
        for c in info.channels
    ]
    return InputDescription(
        info.path, KIND_NAMES[info.kind], info.message_count, info.duration_s, topics, info.metadata
    )
