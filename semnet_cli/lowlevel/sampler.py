"""Sampling a message stream into events, as learning and performing both do (docs/model.md §7).

:class:`EventSampler` keeps the latest ``/scan``, ``/cmd``, gripper state and RFID reads of
a stream, and encodes them (with an :class:`~semnet_cli.lowlevel.coding.EventCoding`) at
any sample time; :func:`events_from_messages` samples a whole stream on the low-level grid.
A streaming caller (``perform``, the closed loop) feeds a sampler message by message and
so samples exactly as training did (docs/psl.md, docs/closed_loop.md).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.sampling import SampleGrid, period_ns
from semnet_cli.io.topics import CMD_TOPIC, RFID_TOPIC, SCAN_TOPIC
from semnet_cli.lowlevel import percepts
from semnet_cli.lowlevel.coding import EventCoding
from semnet_cli.lowlevel.events import GRIPPER_STATES, Event
from semnet_cli.lowlevel.fields import number


@dataclass
class EventSampler:
    """The latest ``/scan``, ``/cmd`` and gripper state of a stream, encodable at any time.

    Feed it every message in time order with :meth:`take`; at each sample time,
    :meth:`event` is that sample's event. This is how a streaming caller (``perform``, the
    closed loop) samples exactly as :func:`events_from_messages` does. For
    ``command_timing="before_sample"`` it also remembers the command state in force before
    the latest command's time stamp.
    """

    coding: EventCoding
    scan: Mapping[str, Any] | None = None
    cmd: Mapping[str, Any] | None = None
    gripper: str | None = None
    cmd_t_ns: int | None = None  #: time of the latest /cmd
    before: tuple[Mapping[str, Any] | None, str | None] = (None, None)  #: (cmd, gripper) before cmd_t_ns
    room: str | None = None  #: the last room tag read (``coding.room_tags``)
    reads: list[Mapping[str, Any]] = field(default_factory=list)  #: the last ``coding.tag_memory`` /rfid reads
    mask: dict[int, float] | None = None  #: the held object's beams (None: not taken since the gripper closed)
    #: the RFID features of ``room`` and ``reads`` (None: to be computed; they change only with an /rfid read)
    tags: tuple[int, ...] | None = field(default=None, repr=False)
    #: :func:`~semnet_cli.lowlevel.percepts.read_strength` of each of ``reads`` (with ``coding.object_edges``)
    strengths: list[float] = field(default_factory=list, repr=False)
    #: :func:`~semnet_cli.lowlevel.percepts.read_aim` of each of ``reads`` (with ``coding.object_bearing``)
    aims: list[float | None] = field(default_factory=list, repr=False)
    _known: frozenset[str] | None = field(default=None, repr=False)
    #: laser features coded ahead for a block of scans (:meth:`precode`): id -> (scan, features)
    coded: dict[int, tuple[Mapping[str, Any], tuple[int, ...]]] = field(default_factory=dict, repr=False)
    #: the same with the beams of ``held_for`` (the mask in force when they were coded) left out
    coded_held: dict[int, tuple[Mapping[str, Any], tuple[int, ...]]] = field(default_factory=dict, repr=False)
    held_for: dict[int, float] | None = field(default=None, repr=False)
    #: radians turned as commanded since the gripper closed, up to ``cmd_t_ns`` (``coding.turn_edges``)
    turned: float = 0.0

    def precode(self, scans: Sequence[Mapping[str, Any]]) -> None:
        """Code the laser features of scans about to be fed, together
        (:meth:`EventCoding.laser_features_cases`): with no beam masked, and, while the
        gripper holds an object, with its beams left out too; each is used when its scan is
        the latest at a sample and its case is the one at hand. A caller that reads ahead
        (``perform``) saves numpy's per-call overhead. The features of the latest scan are
        kept (it may be sampled once more)."""
        if not self.coding.uses_laser_features:
            return
        if self.gripper == "closed" and self.mask:
            plain, held = self.coding.laser_features_cases(scans, (None, self.mask))
            self.coded_held = self._ahead(self.coded_held if self.held_for is self.mask else {}, scans, held)
            self.held_for = self.mask
        else:
            plain = self.coding.laser_features_many(scans)
            self.coded_held, self.held_for = {}, None
        self.coded = self._ahead(self.coded, scans, plain)

    def _ahead(
        self,
        coded: dict[int, tuple[Mapping[str, Any], tuple[int, ...]]],
        scans: Sequence[Mapping[str, Any]],
        features: list[tuple[int, ...]],
    ) -> dict[int, tuple[Mapping[str, Any], tuple[int, ...]]]:
        """The features coded ahead, by scan identity, keeping the latest scan's from ``coded``."""
        out = {id(scan): (scan, f) for scan, f in zip(scans, features)}
        latest = coded.get(id(self.scan))
        if latest is not None and latest[0] is self.scan:
            out.setdefault(id(self.scan), latest)
        return out

    def take(self, message: LogMessage) -> None:
        """Remember a message if it is a ``/scan``, a ``/cmd`` or (for the tag features) an
        ``/rfid`` read; others are ignored."""
        if message.topic == RFID_TOPIC:
            if self.coding.uses_tags:
                tags = message.msg.get("tags")
                if isinstance(tags, list):
                    for tag in tags:
                        if tag in self.coding.room_tags:
                            self.room = tag
                self.reads.append(message.msg)
                del self.reads[: -self.coding.tag_memory]
                if self._known is None:
                    self._known = frozenset(self.coding.room_tags) | frozenset(self.coding.fixed_tags)
                if self.coding.object_edges:
                    self.strengths.append(percepts.read_strength(message.msg, self._known))
                    del self.strengths[: -self.coding.tag_memory]
                if self.coding.object_bearing:
                    self.aims.append(percepts.read_aim(message.msg, self._known))
                    del self.aims[: -self.coding.tag_memory]
                self.tags = None
        elif message.topic == SCAN_TOPIC:
            self.scan = message.msg
            if self.gripper == "closed" and self.mask is None and self.coding.held_ignore:
                self.mask = self.coding.held_mask(message.msg)
        elif message.topic == CMD_TOPIC:
            if self.coding.turn_edges:
                self.turned = self.turned_at(message.t_ns)
            if self.cmd_t_ns is not None and self.cmd_t_ns < message.t_ns:
                self.before = (self.cmd, self.gripper)
            self.cmd_t_ns = message.t_ns
            self.cmd = message.msg
            if message.msg.get("gripper") in GRIPPER_STATES:
                if message.msg["gripper"] != self.gripper:
                    self.turned = 0.0  # (closing starts the count; open, it stays 0)
                self.gripper = message.msg["gripper"]
                if self.gripper != "closed":
                    self.mask = None

    def turned_at(self, t_ns: int) -> float:
        """Radians turned as commanded since the gripper closed, up to ``t_ns``: the sum of
        each command's |angular| over the time it was in force (0 while the gripper is open)."""
        if self.gripper != "closed":
            return 0.0
        if self.cmd is None or self.cmd_t_ns is None or t_ns <= self.cmd_t_ns:
            return self.turned
        return self.turned + abs(number(self.cmd.get("angular"), 0.0)) * (t_ns - self.cmd_t_ns) / NS_PER_S

    def event(self, t_ns: int | None = None) -> Event:
        """The event of a sample taken now (at ``t_ns``: needed for ``before_sample``)."""
        cmd, gripper = self.cmd, self.gripper
        if (
            self.coding.command_timing == "before_sample"
            and t_ns is not None
            and self.cmd_t_ns is not None
            and self.cmd_t_ns >= t_ns
        ):
            cmd, gripper = self.before
        if self.tags is None and self.coding.uses_tags:
            strengths = self.strengths if len(self.strengths) == len(self.reads) else None
            aims = self.aims if len(self.aims) == len(self.reads) else None
            self.tags = self.coding.tag_features(self.room, self.reads, strengths, aims)
        laser = _coded(self.coded, self.scan)
        held = _coded(self.coded_held, self.scan) if self.mask is not None and self.mask is self.held_for else None
        turned = self.turned_at(t_ns) if self.coding.turn_edges and t_ns is not None else self.turned
        return self.coding.encode(
            self.scan, cmd, gripper, self.room, self.reads, self.mask, self.tags, laser, held, turned
        )

    def reset(self) -> None:
        """Forget everything (a new run starts)."""
        self.scan = self.cmd = self.gripper = self.cmd_t_ns = self.room = self.mask = None
        self.reads = []
        self.strengths = []
        self.aims = []
        self.before = (None, None)
        self.turned = 0.0
        self.tags = None  # (``coded`` is kept: it holds scans by identity, not the stream's state)


def _coded(
    coded: dict[int, tuple[Mapping[str, Any], tuple[int, ...]]], scan: Mapping[str, Any] | None
) -> tuple[int, ...] | None:
    """The features coded ahead for this very scan, if any."""
    found = coded.get(id(scan)) if coded else None
    return found[1] if found is not None and found[0] is scan else None


def events_from_messages(messages: Iterable[LogMessage], rate_hz: float, coding: EventCoding) -> list[Event]:
    """The events of :func:`iter_events`, as a list."""
    return list(iter_events(messages, rate_hz, coding))


def iter_events(messages: Iterable[LogMessage], rate_hz: float, coding: EventCoding) -> Iterator[Event]:
    """Resample a raw message stream at ``rate_hz`` and encode one event per sample.

    Samples fall at ``t0, t0 + T, t0 + 2T, ...`` where ``t0`` is the first message's time
    and ``T`` the period in whole nanoseconds; the last sample is the first one at or after
    the last message, as in the activation engine's sampling
    (:class:`semnet_cli.io.sampling.SampleGrid`), so a session gives PSL exactly one event
    per activation sample. Each sample uses the latest ``/scan`` and ``/cmd`` at or before
    its time (a message stamped exactly at a sample time counts for it). Other topics only
    extend the time span. Messages must come in time order, as
    :func:`semnet_cli.io.mcap_log.read_messages` gives them.
    """
    grid = SampleGrid(period_ns(rate_hz))
    sampler = EventSampler(coding)
    last_t: int | None = None
    for message in messages:
        if last_t is not None and message.t_ns < last_t:
            raise SemnetError(
                f"{message.topic} at {message.t_ns / 1e9:.3f} s comes before a message at {last_t / 1e9:.3f} s; "
                "the stream must be in time order"
            )
        last_t = message.t_ns
        if not grid.started:
            grid.start(message.t_ns)
        for t_ns in grid.due(message.t_ns):
            yield sampler.event(t_ns)
        sampler.take(message)
    closing = None if last_t is None else grid.final(last_t)
    if closing is not None:  # every sample before the last message is out: add the first one at or after it
        yield sampler.event(closing)
