"""Training the low-level controller of a network from session files (docs/model.md §7,
docs/psl.md, docs/closed_loop.md).

``learn`` trains one PSL library per newly learned context from that context's
demonstration sessions (their /scan and /cmd, resampled at the low-level rate, without the
idle end), with the baselines fitted on the same events. The history sessions, too, are
the tutor driving the robot: their events train the *normal-state* library, which drives
the robot when no context is a candidate (see
:class:`semnet_cli.lowlevel.control.ContextController`); with ``attend``, so does the part
of each demonstration before any context was a candidate.

This module reads the sessions and runs activation (to find that part); the fitting
itself is :meth:`semnet_cli.lowlevel.model.LowLevelModel.fit`. It changes nothing it is
given: :func:`train_low_level` returns the network's new ``low_level`` block and the new
``psl`` block of each context, for the caller to store.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from itertools import takewhile
from pathlib import Path
from typing import Any

from semnet_cli.core.context import Context, ContextRecognizer
from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.topics import CMD_TOPIC, RAW_TOPICS
from semnet_cli.lowlevel.coding import PERCEPT_CODING, SECTOR_CODING, EventCoding
from semnet_cli.lowlevel.events import Event, drop_repeats, trim_idle
from semnet_cli.lowlevel.model import DEFAULT_RATE, LowLevelModel, LowLevelSettings, check_rate
from semnet_cli.lowlevel.sampler import events_from_messages
from semnet_cli.pipelines.inputs import InputRun
from semnet_cli.pipelines.stream import RunStats, activation_stream

#: The ontology classes whose tags are rooms and fixed landmarks for :func:`ontology_coding`.
ROOM_CLASS, FIXED_CLASS = "place", "furniture"


@dataclass(frozen=True)
class TrainedLowLevel:
    """What :func:`train_low_level` returns, for the caller to store in the network."""

    low_level: dict[str, Any]  #: the network's new ``low_level`` block
    psl: dict[str, dict[str, Any] | None]  #: each trained context's new ``psl`` block (None: it has no library)
    warnings: list[str] = field(default_factory=list)


def _descends(ontology: Ontology, node: str, cls: str) -> bool:
    parents: dict[str, list[str]] = {}
    for link in ontology.links:
        if link.type == "is-a":
            parents.setdefault(link.a, []).append(link.b)
    seen, todo = set(), [node]
    while todo:
        n = todo.pop()
        if n == cls:
            return True
        if n not in seen:
            seen.add(n)
            todo += parents.get(n, [])
    return False


def ontology_coding(ontology: Ontology) -> EventCoding:
    """The event coding of a new network: :data:`semnet_cli.lowlevel.coding.PERCEPT_CODING`,
    with the room tags (tags of nodes that are-a ``place``, sorted) and the fixed landmarks'
    tags (``furniture``) from the ontology. An ontology without a ``place`` class gets
    :data:`semnet_cli.lowlevel.coding.SECTOR_CODING` (the percept features need to know
    which tags are rooms)."""
    if ROOM_CLASS not in ontology.node_ids:
        return SECTOR_CODING
    rooms = sorted(t for t, nodes in ontology.tags.items() if any(_descends(ontology, n, ROOM_CLASS) for n in nodes))
    fixed = sorted(t for t, nodes in ontology.tags.items() if any(_descends(ontology, n, FIXED_CLASS) for n in nodes))
    if not rooms:
        return SECTOR_CODING
    return replace(PERCEPT_CODING, room_tags=tuple(rooms), fixed_tags=tuple(fixed))


def has_commands(path: str) -> bool:
    """Whether a session log holds a ``/cmd`` message (without one it cannot train PSL)."""
    return any(t.topic == CMD_TOPIC and t.count > 0 for t in summarize(path).topics)


def events_from_log(path: str | Path, rate_hz: float, coding: EventCoding) -> list[Event]:
    """The events of a (raw or session) MCAP log, sampled from its raw topics.

    Only the raw sensor topics are read (:data:`semnet_cli.io.topics.RAW_TOPICS`), so ``t0`` is
    the first raw message, as when the session was recorded.
    """
    return events_from_messages(read_messages(path, RAW_TOPICS), rate_hz, coding)


def session_events(path: str, rate: float, coding: EventCoding, mode: str) -> list[Event]:
    """The low-level events of one session log, as PSL is trained on them (``mode``: the
    ``low_level`` block's ``events``)."""
    events = events_from_log(path, rate, coding)
    return drop_repeats(events) if mode == "changes" else events


def network_settings(network: Network, rate: float | None) -> tuple[LowLevelSettings, LowLevelModel | None]:
    """The low-level settings to train with, and the network's current low-level model
    (None for a network without one yet, which gets the settings of a new network at
    ``rate``, default 10 Hz). An existing network keeps its own rate: another ``rate`` is
    an error."""
    check_rate(rate, "--psl-rate")
    if network.low_level is None:
        coding = ontology_coding(network.ontology)
        return LowLevelSettings(coding, rate=float(DEFAULT_RATE if rate is None else rate)), None
    current = LowLevelModel.from_dict({"low_level": network.low_level}, network.params.rate, network.source)
    if rate is not None and float(rate) != current.rate:
        raise SemnetError(
            f"the network's PSL libraries sample at {current.rate:g} Hz, not {float(rate):g} Hz; "
            "use --replace to learn a new network, or the same --psl-rate"
        )
    return current.settings, current


def train_low_level(
    network: Network,
    contexts: Sequence[Context],
    by_behavior: dict[str, list[str]],
    history: Sequence[str] | None = None,
    rate: float | None = None,
) -> TrainedLowLevel:
    """Train the PSL library of each of ``contexts`` (newly learned, already in ``network``)
    from its demonstration sessions (``by_behavior``: behaviour -> session paths), and the
    normal-state library from the history sessions, at the low-level rate. Returns the new
    blocks and the warnings; neither the network nor the contexts are changed."""
    warnings: list[str] = []
    settings, current = network_settings(network, rate)
    demonstrations: dict[str, list[list[Event]]] = {}
    for context in contexts:
        usable = [p for p in by_behavior.get(context.name, []) if has_commands(p)]
        if not usable:
            warnings.append(f"context '{context.name}': its demonstrations hold no /cmd, so it has no PSL library")
            continue
        demonstrations[context.name] = [
            trim_idle(session_events(p, settings.rate, settings.coding, settings.events)) for p in usable
        ]
    usable_history = [p for p in (history or []) if has_commands(p)]
    normal = [session_events(p, settings.rate, settings.coding, settings.events) for p in usable_history]
    if usable_history and settings.attend:
        demos = [p for ps in by_behavior.values() for p in ps if has_commands(p)]
        normal += before_contexts(network, demos, settings)
    model = LowLevelModel.fit(settings, demonstrations, normal)
    if model.normal is None and current is not None:
        model = replace(model, normal=current.normal)  # no new normal-state library: the network keeps its own
    blocks = model.to_dict()
    return TrainedLowLevel(blocks["low_level"], {c.name: blocks["psl"].get(c.name) for c in contexts}, warnings)


def before_contexts(network: Network, demos: list[str], settings: LowLevelSettings) -> list[list[Event]]:
    """The part of each demonstration before any context of the network was a candidate.

    The tutor was then acting in what the robot would see as the normal state (no context
    triggered yet: for the demo, approaching an object whose tag has just been read), so
    these events train the normal-state library beside the history sessions. Activation
    runs over the session as ``perform`` runs it (:func:`semnet_cli.pipelines.stream.activation_stream`,
    equation 6 through the network's recognizer); the session is read twice, streaming,
    rather than held in memory."""
    recognizer = network.recognizer()
    out = []
    for path in sorted(demos):
        start = _first_candidate_ns(network, recognizer, path)
        if start is None:
            continue
        prefix = takewhile(_before(start), read_messages(path, RAW_TOPICS))
        events = events_from_messages(prefix, settings.rate, settings.coding)
        if events:
            out.append(drop_repeats(events) if settings.changes_only else events)
    return out


def _before(end_ns: int) -> Callable[[LogMessage], bool]:
    """Whether a message comes before ``end_ns``."""
    return lambda message: message.t_ns < end_ns


def _first_candidate_ns(network: Network, recognizer: ContextRecognizer, path: str) -> int | None:
    """The time of a session's first sample in which some context is a candidate, or None."""
    run = InputRun(path, read_messages(path, RAW_TOPICS))
    for item in activation_stream(network.ontology, network.params, [run], RunStats()):
        if any(state.candidate for state in recognizer.evaluate(item.dense)):
            return item.sample.t_ns
    return None
