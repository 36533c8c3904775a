"""Sensory-motor events: what PSL learns sequences of (docs/model.md §7, docs/psl.md).

An :class:`Event` is one low-level sample, discretised: a sensory part (``sectors``, small
integers, and ``gripper``) and a motor part (``action``). How a sample is binned into one
is :class:`semnet_cli.lowlevel.coding.EventCoding`'s job; how a message stream is sampled
is :mod:`semnet_cli.lowlevel.sampler`'s. This module holds the type and what is computed
from events alone: their motor part, how unlike two are, the action of a velocity command,
and one event per change.

``sectors``
    The binned laser features of the coding (:mod:`semnet_cli.lowlevel.laser_sectors`,
    :mod:`semnet_cli.lowlevel.percepts`), then its RFID features. With no scan at all yet,
    every laser value is ``NO_SCAN`` (-1).
``gripper``
    ``"open"`` / ``"closed"``: the latest gripper state commanded on ``/cmd``
    (``"unknown"`` before any command named it), or ``""`` when the coding leaves it out.
``action``
    The motor command. A ``/cmd`` message's ``"action"`` string is taken verbatim; without
    it the action is derived from the velocities (see :func:`derive_action`). With no
    command yet, the action is ``"stop"``. The action of a *predicted* event is what the
    controller executes.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NamedTuple

#: The safe action: what the robot does when nothing tells it otherwise.
STOP = "stop"
#: Sector value when no scan has been received yet.
NO_SCAN = -1
GRIPPER_STATES = ("open", "closed")
UNKNOWN_GRIPPER = "unknown"


class Event(NamedTuple):
    """One sample's discretised sensory-motor state; hashable, and a plain tuple on disk."""

    sectors: tuple[int, ...]
    gripper: str
    action: str


def action_of(event: Any) -> Any:
    """The motor part of an event.

    For an :class:`Event` (or a plain tuple with the same layout, as read back from a
    file) it is the last element; any other event (e.g. the letters of docs/model.md §7's
    ABCC example) is its own action.
    """
    if isinstance(event, tuple) and event:
        return event[-1]
    return event


def event_distance(a: Event, b: Event) -> tuple[int, int, int]:
    """How unlike two events are, compared lexicographically: a different action first,
    then a different gripper state, then the summed bin difference over the laser sectors.

    Used to stand a known event in for one never seen in training (see
    :meth:`semnet_cli.lowlevel.psl.PSL.nearest_known`): keeping the action and gripper state and
    moving the fewest distance bins is the smallest change to what the robot did and saw.
    """
    if len(a.sectors) != len(b.sectors):
        return (int(a.action != b.action), int(a.gripper != b.gripper), 1 << 30)
    return (
        int(a.action != b.action),
        int(a.gripper != b.gripper),
        sum(abs(x - y) for x, y in zip(a.sectors, b.sectors)),
    )


def sensory_distance(
    a: Event, b: Event, kept: Sequence[int] = (), exact: Sequence[int] = ()
) -> tuple[int, int, int, int, int]:
    """How unlike two events are in what the robot perceived, compared lexicographically: a
    different gripper state, then how many of the ``kept`` sensory values differ in whether
    they are 0 or not, then how many sensory values differ, then their summed bin
    difference, and a different action last. For percept codings, whose values are
    categories (a room, a bearing) more than distances, an unseen event then stands for
    the known event that looks most alike, whatever the robot was doing.

    ``kept`` are the positions of percepts whose presence means something no bin does: an
    object's tag read (0: none). Counted above every bin, a substitute never erases an
    object the robot sees, nor invents one, while a known event that keeps it exists; the
    gripper state (a grasp, a held object) weighs above that. Without ``kept`` the second
    value is 0 (the older ordering: object seen -> not seen cost one bin). ``exact`` are
    positions counted there too whenever their bins differ at all: the object's bearing,
    whose "ahead" or "to a side" decides a grasp."""
    if len(a.sectors) != len(b.sectors):
        far = 1 << 30
        return (int(a.gripper != b.gripper), far if kept or exact else 0, far, far, int(a.action != b.action))
    diff = [abs(x - y) for x, y in zip(a.sectors, b.sectors)]
    presence = sum(1 for i in kept if (a.sectors[i] > 0) != (b.sectors[i] > 0))
    presence += sum(1 for i in exact if a.sectors[i] != b.sectors[i])
    return (int(a.gripper != b.gripper), presence, sum(1 for d in diff if d), sum(diff), int(a.action != b.action))


def derive_action(linear: float, angular: float, linear_threshold: float, angular_threshold: float) -> str:
    """The discrete action of a velocity command.

    The translation part is ``forward`` when ``linear >= linear_threshold``, ``backward``
    when ``linear <= -linear_threshold``, else none; the rotation part is ``left`` when
    ``angular >= angular_threshold`` (counter-clockwise, the ROS convention), ``right``
    when ``angular <= -angular_threshold``, else none. The action joins the present parts
    with ``_`` (``forward_left``, ``right``, ...), or is ``stop`` when both are none.
    Thresholds keep sensor-noise-sized commands from counting as motion.
    """
    parts = []
    if linear >= linear_threshold:
        parts.append("forward")
    elif linear <= -linear_threshold:
        parts.append("backward")
    if angular >= angular_threshold:
        parts.append("left")
    elif angular <= -angular_threshold:
        parts.append("right")
    return "_".join(parts) if parts else STOP


def drop_repeats(events: Iterable[Any]) -> list[Any]:
    """The events with every immediate repetition removed: one event per *change*.

    At 10 Hz one sensory-motor state lasts many samples, so a sampled sequence is mostly
    ``e, e, e, ...`` and a PSL context of ``max_length`` samples sees less than a second
    of the past, nearly always the same event. Keeping only the changes makes every
    hypothesis span the last ``max_length`` *different* states, and makes PSL predict what
    comes next rather than "the same again" (see docs/psl.md, "Events per change").
    """
    return list(iter_changes(events))


def iter_changes(events: Iterable[Any]) -> Iterator[Any]:
    """:func:`drop_repeats` as a stream: each event that differs from the one before."""
    last: Any = _NOTHING
    for event in events:
        if last is _NOTHING or last != event:
            yield event
        last = event


def trim_idle(events: Sequence[Any]) -> list[Any]:
    """A demonstration without its idle end: the events after the first of the final run
    of ``stop`` commands (the tutor done, the log still running) are left out, so that a
    behaviour's library does not learn to stand still wherever it looks like the end of
    its task. A demonstration that never stops is kept whole."""
    return list(iter_trim_idle(events))


def iter_trim_idle(events: Iterable[Any]) -> Iterator[Any]:
    """:func:`trim_idle` as a stream: a ``stop`` that follows a ``stop`` is held back until
    an event that is not a ``stop`` comes (so at most one run of stops is ever held), and
    what is held when the stream ends is its idle end."""
    held: list[Any] = []
    previous_stop = False
    for event in events:
        stop = action_of(event) == STOP
        if stop and previous_stop:
            held.append(event)
            continue
        if held:
            yield from held
            held.clear()
        yield event
        previous_stop = stop


_NOTHING = object()


class EventRun:
    """A sequence of events held compactly: its distinct events in first-seen order and one
    codebook index per event (4 bytes each), for moving a session's events between
    processes (``learn --jobs``, docs/performance.md) without a Python object per event.
    Iterating gives the events back, in order."""

    __slots__ = ("codebook", "ids")

    def __init__(self, codebook: tuple[Any, ...], ids: Any) -> None:
        self.codebook = codebook
        self.ids = ids

    @classmethod
    def of(cls, events: Iterable[Any]) -> EventRun:
        import numpy as np

        index: dict[Any, int] = {}
        ids = np.fromiter((index.setdefault(e, len(index)) for e in events), dtype=np.int32)
        return cls(tuple(index), ids)

    def __iter__(self) -> Iterator[Any]:
        codebook = self.codebook
        return (codebook[i] for i in self.ids.tolist())

    def __len__(self) -> int:
        return len(self.ids)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, EventRun) and list(self) == list(other)

    __hash__ = None  # type: ignore[assignment]
