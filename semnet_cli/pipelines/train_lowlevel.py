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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from semnet_cli.core.context import Context
from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.mcap_log import read_messages
from semnet_cli.io.topics import RAW_TOPICS, RFID_TOPIC
from semnet_cli.lowlevel.coding import PERCEPT_CODING, SECTOR_CODING, EventCoding, bearing_coding
from semnet_cli.lowlevel.events import Event, EventRun, drop_repeats
from semnet_cli.lowlevel.fuzzy import MatchingChoice
from semnet_cli.lowlevel.model import DEFAULT_RATE, LowLevelModel, LowLevelSettings, check_rate
from semnet_cli.lowlevel.sampler import events_from_messages
from semnet_cli.pipelines.summaries import (
    SessionSummary,
    SessionTask,
    TaskRunner,
    events_before_contexts,
    has_commands,
    run_tasks,
    summarise_session,
)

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


def reads_bearings(paths: Sequence[str]) -> bool:
    """Whether every session's RFID reader gives tag bearings (its first ``/rfid`` read has
    a ``bearing`` list, docs/model.md §8: an antenna array): a new network's percept
    coding then has the object bearing (a mixed set would read none in some sessions)."""
    if not paths:
        return False
    for path in paths:
        reads = iter(read_messages(path, [RFID_TOPIC]))
        first = next(reads, None)
        del reads  # (the reader closes as it goes)
        if first is None or not isinstance(first.msg.get("bearing"), list):
            return False
    return True


def network_settings(
    network: Network, rate: float | None, bearings: bool = False
) -> tuple[LowLevelSettings, LowLevelModel | None]:
    """The low-level settings to train with, and the network's current low-level model
    (None for a network without one yet, which gets the settings of a new network at
    ``rate``, default 10 Hz, with the object bearing percept when its sessions'
    reader gives ``bearings``, :func:`reads_bearings`). An existing network keeps its own
    rate and coding: another ``rate`` is an error."""
    check_rate(rate, "--psl-rate")
    if network.low_level is None:
        coding = ontology_coding(network.ontology)
        if bearings and coding.object_edges:
            coding = bearing_coding(coding)
        return LowLevelSettings(coding, rate=float(DEFAULT_RATE if rate is None else rate)), None
    current = LowLevelModel.from_dict({"low_level": network.low_level}, network.params.rate, network.source)
    if rate is not None and float(rate) != current.rate:
        raise SemnetError(
            f"the network's PSL libraries sample at {current.rate:g} Hz, not {float(rate):g} Hz; "
            "use --replace to learn a new network, or the same --psl-rate"
        )
    return current.settings, current


def with_matching(settings: LowLevelSettings, matching: MatchingChoice | None) -> LowLevelSettings:
    """``settings`` with ``learn``'s choice of matching (none: as they are); a choice the
    coding cannot take is a ParameterError."""
    if matching is None:
        return settings
    try:
        chosen = matching.resolve(settings.matching, settings.coding.dimension_names())
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    if chosen is None:
        return settings
    return replace(settings, matching=chosen[0], tolerances=chosen[1])


def train_low_level(
    network: Network,
    contexts: Sequence[Context],
    by_behavior: dict[str, list[str]],
    history: Sequence[str] | None = None,
    rate: float | None = None,
    summaries: Mapping[str, SessionSummary] | None = None,
    jobs: int | TaskRunner = 1,
    matching: MatchingChoice | None = None,
    bearings: bool = False,
) -> TrainedLowLevel:
    """Train the PSL library of each of ``contexts`` (newly learned, already in ``network``)
    from its demonstration sessions (``by_behavior``: behaviour -> session paths), and the
    normal-state library from the history sessions, at the low-level rate. Returns the new
    blocks and the warnings; neither the network nor the contexts are changed.

    The sessions' events come from their summaries (:mod:`semnet_cli.pipelines.summaries`:
    ``summaries``, when ``learn`` has them already, else computed here in ``jobs``
    processes, or on a :class:`TaskRunner`), and PSL trains on them in session order, streaming.
    ``matching``: how the libraries are to be read (:func:`with_matching`); ``bearings``:
    as :func:`network_settings` takes it."""
    warnings: list[str] = []
    settings, current = network_settings(network, rate, bearings)
    settings = with_matching(settings, matching)
    history = list(history or [])
    demo_paths = [p for c in contexts for p in by_behavior.get(c.name, [])]
    summaries = dict(summaries or {})
    missing = [p for p in history + demo_paths if p not in summaries]
    if missing:
        trims = set(demo_paths)
        tasks = [SessionTask(p, network.params, False, settings, trim=p in trims, activation=False) for p in missing]
        summaries.update(zip(missing, run_tasks(summarise_session, tasks, jobs, ontology=network.ontology)))
    demonstrations: dict[str, list[EventRun]] = {}
    for context in contexts:
        runs = [run for p in by_behavior.get(context.name, []) if (run := summaries[p].events) is not None]
        if not runs:
            warnings.append(f"context '{context.name}': its demonstrations hold no /cmd, so it has no PSL library")
            continue
        demonstrations[context.name] = runs
    normal = [run for p in history if (run := summaries[p].events) is not None]
    if normal and settings.attend:
        demos = sorted(p for ps in by_behavior.values() for p in ps if has_commands(p))
        before = run_tasks(events_before_contexts, [(p, settings) for p in demos], jobs, network=network)
        normal += [run for run in before if run is not None and len(run)]
    model = LowLevelModel.fit(settings, demonstrations, normal)
    if model.normal is None and current is not None:
        model = replace(model, normal=current.normal)  # no new normal-state library: the network keeps its own
    blocks = model.to_dict()
    return TrainedLowLevel(blocks["low_level"], {c.name: blocks["psl"].get(c.name) for c in contexts}, warnings)
