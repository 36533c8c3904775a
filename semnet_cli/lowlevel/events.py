"""Sensory-motor events: one sample's laser scan, gripper state and motor command, discretised.

PSL (docs/model.md §7) learns sequences of discrete *events*, so the continuous stream of a
robot has to be cut into samples and each sample binned. This module does both, with a
binning that is explicit, configurable and stored in the network file (so that performing
bins exactly as learning did).

An :class:`Event` has a sensory part and a motor part:

``sectors``
    The laser scan split into ``n_sectors`` contiguous sectors of equal beam count, in
    the scan's beam order (increasing angle from ``angle_min``; for a ROS scan that is
    right to left). Each sector is summarised by its *nearest* return, because the nearest
    obstacle is what a controller must react to, and that distance is binned by
    ``range_edges``: bin ``i`` holds distances ``d`` with ``edges[i-1] <= d < edges[i]``
    (bin 0 is closer than the first edge, bin ``len(edges)`` is at or beyond the last).
    A return that is missing, not finite, non-positive or beyond ``range_max`` means
    "nothing seen" and counts as ``range_max`` (or as infinitely far when the scan gives no
    ``range_max``). With no scan at all yet, every sector is ``NO_SCAN`` (-1).
``gripper``
    ``"open"`` / ``"closed"``: the latest gripper state commanded on ``/cmd``
    (``"unknown"`` before any command named it), or ``""`` when ``include_gripper`` is off.
``action``
    The motor command. A ``/cmd`` message's ``"action"`` string is taken verbatim; without
    it the action is derived from the velocities (see :func:`derive_action`). With no
    command yet, the action is ``"stop"``. The action of a *predicted* event is what the
    controller executes.

Which command belongs to a sample (``command_timing``):

``at_sample``
    the latest ``/cmd`` at or before the sample time. A tele-operation log stamps the
    command with the time it was given, so this is the tutor's *reply* to the sample's
    scan: predicting the next event then predicts the next reply from a scan one sample
    old.
``before_sample``
    the latest ``/cmd`` strictly before the sample time: the command in force while the
    robot moved to where it took the sample's scan. An event is then "what the robot did,
    and what it perceived as a result", and the action of the *next* event is the reply
    to the current scan. This is the pairing a closed-loop controller needs (it must act
    on the scan it has now), and the one PSL's authors use (motor, then sensor).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple

from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import RAW_TOPICS, read_messages
from semnet_cli.io.messages import LogMessage

SCAN_TOPIC = "/scan"
RFID_TOPIC = "/rfid"
CMD_TOPIC = "/cmd"

#: The safe action: what the robot does when nothing tells it otherwise.
STOP = "stop"
#: Sector value when no scan has been received yet.
NO_SCAN = -1
GRIPPER_STATES = ("open", "closed")
UNKNOWN_GRIPPER = "unknown"
#: metres: a masked beam whose range moved less than this still sees the held object
HELD_TOLERANCE = 0.05

CODING_FORMAT_VERSION = 1
COMMAND_TIMINGS = ("at_sample", "before_sample")


class Event(NamedTuple):
    """One sample's discretised sensory-motor state; hashable, and a plain tuple on disk."""

    sectors: tuple[int, ...]
    gripper: str
    action: str

    @property
    def sensory(self) -> tuple[tuple[int, ...], str]:
        """The sensory part: what the robot perceived (laser sectors and gripper state)."""
        return (self.sectors, self.gripper)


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


def sensory_distance(a: Event, b: Event) -> tuple[int, int, int, int]:
    """How unlike two events are in what the robot perceived, compared lexicographically: a
    different gripper state, then how many sensory values differ, then their summed bin
    difference, and a different action last. For percept codings, whose values are
    categories (a room, a bearing) more than distances, an unseen event then stands for
    the known event that looks most alike, whatever the robot was doing."""
    if len(a.sectors) != len(b.sectors):
        return (int(a.gripper != b.gripper), 1 << 30, 1 << 30, int(a.action != b.action))
    diff = [abs(x - y) for x, y in zip(a.sectors, b.sectors)]
    return (int(a.gripper != b.gripper), sum(1 for d in diff if d), sum(diff), int(a.action != b.action))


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


def _number(value: Any, default: float) -> float:
    """A JSON number as float, or ``default`` for anything else (missing fields are allowed)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return default
    return float(value)


def _ranges_and_max(scan: Mapping[str, Any]) -> tuple[list[Any], float]:
    """A scan's ranges (empty when malformed) and its range_max (infinite when absent or bad)."""
    ranges = scan.get("ranges")
    far = _number(scan.get("range_max"), math.inf)
    return (ranges if isinstance(ranges, list) else []), (far if far > 0 else math.inf)


@dataclass(frozen=True)
class EventCoding:
    """How one sample is binned into an :class:`Event` (see the module docstring)."""

    n_sectors: int = 5  #: laser sectors (equal beam counts, beam order)
    range_edges: tuple[float, ...] = (0.5, 1.0, 2.0)  #: metres; ``len + 1`` distance bins per sector
    include_gripper: bool = True  #: whether the gripper state is part of the event
    linear_threshold: float = 0.05  #: m/s; smaller |linear| is no translation
    angular_threshold: float = 0.2  #: rad/s; smaller |angular| is no rotation
    command_timing: str = "at_sample"  #: which /cmd belongs to a sample (module docstring)
    # -- features that generalise across poses ("Percept features" in docs/psl.md); all off by default
    front_edges: tuple[float, ...] = ()  #: metres; bins the nearest return within +-front_width of the heading
    front_width: float = 0.35  #: radians, half-width of the front cone
    bearing_edges: tuple[float, ...] = ()  #: radians; bins the bearings of ``nearest`` and ``gap``
    nearest: bool = False  #: the bearing bin of the nearest return (within +-nearest_width)
    nearest_width: float = 1.2  #: radians
    nearest_edges: tuple[float, ...] = ()  #: metres; with ``nearest``, also bins the nearest return's range
    gap: bool = False  #: the bearing bin of the largest far gap (0: none)
    gap_min: float = 2.0  #: metres; a gap's beams all reach at least this far
    gap_window: int = 15  #: beams: the width of the window a gap is looked for with
    gap_fraction: float = 0.6  #: the opening around it: beams reaching this fraction of its depth (and gap_min)
    held_ignore: float = 0.0  #: metres; with the gripper closed, returns nearer than this ...
    held_width: float = 0.6  #: ... within +-held_width radians of the heading are the held object
    room_tags: tuple[
        str, ...
    ] = ()  #: the room (area) tags, in order: the room feature is 1 + the index of the last one read
    fixed_tags: tuple[str, ...] = ()  #: landmark tags (furniture): neither a room nor an object
    object_edges: tuple[float, ...] = ()  #: RFID strength bins of the strongest object tag read lately (0: none)
    tag_memory: int = 10  #: RFID reads an object tag read is remembered for
    version: int = field(default=CODING_FORMAT_VERSION, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "range_edges", tuple(float(e) for e in self.range_edges))
        for name in ("front_edges", "bearing_edges", "object_edges", "nearest_edges"):
            object.__setattr__(self, name, tuple(float(e) for e in getattr(self, name)))
        for name in ("room_tags", "fixed_tags"):
            object.__setattr__(self, name, tuple(str(t) for t in getattr(self, name)))
        problems = self.problems()
        if problems:
            raise ValueError("; ".join(problems))

    def problems(self) -> list[str]:
        """Every invalid setting, as short sentences."""
        out = []
        if isinstance(self.n_sectors, bool) or not isinstance(self.n_sectors, int) or self.n_sectors < 0:
            out.append(f"n_sectors must be a whole number >= 0, got {self.n_sectors!r}")
        edges = self.range_edges
        if any(not math.isfinite(e) or e <= 0 for e in edges):
            out.append(f"range_edges must be positive finite metres, got {list(edges)}")
        elif any(b <= a for a, b in zip(edges, edges[1:])):
            out.append(f"range_edges must be strictly increasing, got {list(edges)}")
        for name in ("linear_threshold", "angular_threshold"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                out.append(f"{name} must be a positive number, got {value!r}")
        for name in ("front_edges", "bearing_edges", "object_edges", "nearest_edges"):
            values = getattr(self, name)
            if any(not math.isfinite(e) for e in values) or any(b <= a for a, b in zip(values, values[1:])):
                out.append(f"{name} must be strictly increasing finite numbers, got {list(values)}")
        if isinstance(self.gap_window, bool) or not isinstance(self.gap_window, int) or self.gap_window < 1:
            out.append(f"gap_window must be a whole number >= 1, got {self.gap_window!r}")
        for name in ("front_width", "nearest_width", "gap_min", "gap_fraction", "held_width"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not (math.isfinite(value) and value > 0)
            ):
                out.append(f"{name} must be a positive number, got {value!r}")
        if (
            isinstance(self.held_ignore, bool)
            or not isinstance(self.held_ignore, (int, float))
            or not self.held_ignore >= 0
        ):
            out.append(f"held_ignore must be a number >= 0, got {self.held_ignore!r}")
        if (self.nearest or self.gap) and not self.bearing_edges:
            out.append("nearest and gap need bearing_edges")
        if isinstance(self.tag_memory, bool) or not isinstance(self.tag_memory, int) or self.tag_memory < 1:
            out.append(f"tag_memory must be a whole number >= 1, got {self.tag_memory!r}")
        if self.command_timing not in COMMAND_TIMINGS:
            out.append(f"command_timing must be one of {', '.join(COMMAND_TIMINGS)}, got {self.command_timing!r}")
        if self.version != CODING_FORMAT_VERSION:
            out.append(f"version must be {CODING_FORMAT_VERSION}, got {self.version!r}")
        return out

    @property
    def n_range_bins(self) -> int:
        return len(self.range_edges) + 1

    def sectors(self, scan: Mapping[str, Any] | None) -> tuple[int, ...]:
        """The binned nearest return of each sector (``NO_SCAN`` everywhere without a scan)."""
        if scan is None:
            return (NO_SCAN,) * self.n_sectors
        ranges, far = _ranges_and_max(scan)
        n = len(ranges)
        out = []
        for s in range(self.n_sectors):
            lo, hi = (s * n) // self.n_sectors, ((s + 1) * n) // self.n_sectors
            nearest = far
            for r in ranges[lo:hi]:
                r = _number(r, far)
                if 0 < r < nearest:
                    nearest = r
            out.append(bisect_right(self.range_edges, nearest))
        return tuple(out)

    @property
    def uses_laser_features(self) -> bool:
        return bool(self.front_edges) or self.nearest or self.gap

    def held_mask(self, scan: Mapping[str, Any] | None) -> dict[int, float]:
        """The beams the held object answers, from the first scan after the gripper closed:
        every return nearer than ``held_ignore`` within +-``held_width`` of the heading (an
        object held rigidly answers the same beams at the same ranges from then on)."""
        if scan is None or not self.held_ignore:
            return {}
        ranges = scan.get("ranges")
        if not isinstance(ranges, list):
            return {}
        a0 = _number(scan.get("angle_min"), 0.0)
        inc = _number(scan.get("angle_increment"), 0.0)
        out = {}
        for i, r in enumerate(ranges):
            r = _number(r, math.inf)
            if 0 < r < self.held_ignore and abs(a0 + i * inc) <= self.held_width:
                out[i] = r
        return out

    def laser_features(
        self, scan: Mapping[str, Any] | None, holding: bool, mask: Mapping[int, float] | None = None
    ) -> tuple[int, ...]:
        """The pose-independent laser features: front clearance bin, nearest-return bearing
        bin, largest-gap bearing bin (each only when configured; ``NO_SCAN`` without a scan).

        Bearings are relative to the heading (positive to the left); ``nearest`` and ``gap``
        are ``1 + bisect(bearing_edges, bearing)``, 0 when there is none. With ``holding``
        (the gripper commanded closed), front returns nearer than ``held_ignore`` are the
        held object and are left out.
        """
        count = (1 if self.front_edges else 0) + int(self.nearest) * (2 if self.nearest_edges else 1) + int(self.gap)
        if scan is None:
            return (NO_SCAN,) * count
        ranges, far = _ranges_and_max(scan)
        a0 = _number(scan.get("angle_min"), 0.0)
        inc = _number(scan.get("angle_increment"), 0.0)
        rs: list[float] = []
        angles: list[float] = []
        for i, r in enumerate(ranges):
            r = _number(r, far)
            if not (0 < r < far):
                r = far
            angle = a0 + i * inc
            if holding and mask is not None and i in mask and abs(r - mask[i]) <= HELD_TOLERANCE:
                r = math.nan  # the held object: no information
            rs.append(r)
            angles.append(angle)
        out: list[int] = []
        if self.front_edges:
            front = min((r for r, a in zip(rs, angles) if abs(a) <= self.front_width and r == r), default=far)
            out.append(bisect_right(self.front_edges, front))
        if self.nearest:
            best, where = math.inf, None
            for r, a in zip(rs, angles):
                if r == r and abs(a) <= self.nearest_width and r < best:
                    best, where = r, a
            out.append(0 if where is None or best >= far else 1 + bisect_right(self.bearing_edges, where))
            if self.nearest_edges:
                out.append(bisect_right(self.nearest_edges, best))
        if self.gap:  # the window of gap_window beams whose nearest return is farthest
            w = max(1, min(self.gap_window, len(rs)))
            best, where, where_i = -1.0, None, 0
            for i in range(len(rs) - w + 1):
                window = [r for r in rs[i : i + w] if r == r]  # the held object's beams tell nothing
                if 3 * len(window) < w:
                    continue
                depth = min(window)
                if depth > best:
                    best, where_i = depth, i
                    where = 0.0
            if where is not None and best >= self.gap_min:  # widen it to the whole opening around that window
                edge = max(self.gap_min, self.gap_fraction * best)
                inside = [k for k in range(where_i, where_i + w) if rs[k] == rs[k]]
                lo, hi = inside[0], inside[-1]
                while lo > 0 and rs[lo - 1] >= edge:  # (a held object's beam, NaN, ends it too)
                    lo -= 1
                while hi < len(rs) - 1 and rs[hi + 1] >= edge:
                    hi += 1
                where = (angles[lo] + angles[hi]) / 2
            out.append(0 if where is None or best < self.gap_min else 1 + bisect_right(self.bearing_edges, where))
        return tuple(out)

    @property
    def uses_tags(self) -> bool:
        return bool(self.room_tags) or bool(self.object_edges)

    def tag_features(self, room: str | None, reads: Iterable[Mapping[str, Any]]) -> tuple[int, ...]:
        """The RFID features: the room (1 + index in ``room_tags`` of the last room tag read,
        0 before any) and the strength bin of the strongest object tag (any tag neither a
        room nor a fixed tag) in the remembered reads (0: none)."""
        out: list[int] = []
        if self.room_tags:
            out.append(0 if room is None or room not in self.room_tags else 1 + self.room_tags.index(room))
        if self.object_edges:
            strongest = 0.0
            known = set(self.room_tags) | set(self.fixed_tags)
            for msg in reads:
                tags, strength = msg.get("tags"), msg.get("strength")
                if not isinstance(tags, list):
                    continue
                for k, tag in enumerate(tags):
                    if tag in known:
                        continue
                    value = _number(strength[k], 1.0) if isinstance(strength, list) and k < len(strength) else 1.0
                    strongest = max(strongest, value)
            out.append(0 if strongest <= 0 else 1 + bisect_right(self.object_edges, strongest))
        return tuple(out)

    def action(self, cmd: Mapping[str, Any] | None) -> str:
        """The discrete action of a ``/cmd`` message: its ``action`` field, else derived."""
        if cmd is None:
            return STOP
        named = cmd.get("action")
        if isinstance(named, str) and named:
            return named
        linear = _number(cmd.get("linear"), 0.0)
        angular = _number(cmd.get("angular"), 0.0)
        return derive_action(linear, angular, self.linear_threshold, self.angular_threshold)

    def encode(
        self,
        scan: Mapping[str, Any] | None,
        cmd: Mapping[str, Any] | None,
        gripper: str | None = None,
        room: str | None = None,
        reads: Iterable[Mapping[str, Any]] = (),
        mask: Mapping[int, float] | None = None,
    ) -> Event:
        """The event of one sample.

        ``gripper`` is the gripper state known at the sample (the latest one commanded, which
        a single ``/cmd`` may not repeat); when None, the given ``cmd``'s field is used.
        """
        if self.include_gripper:
            if gripper is None and cmd is not None:
                gripper = cmd.get("gripper") if cmd.get("gripper") in GRIPPER_STATES else None
            grip = gripper if gripper in GRIPPER_STATES else UNKNOWN_GRIPPER
        else:
            grip = ""
        sectors = self.sectors(scan)
        if self.uses_laser_features:
            holding = (gripper if gripper is not None else (cmd or {}).get("gripper")) == "closed"
            sectors += self.laser_features(scan, holding, mask)
        if self.uses_tags:
            sectors += self.tag_features(room, reads)
        return Event(sectors, grip, self.action(cmd))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON/YAML data, for the network file (the percept features only when used)."""
        out = self._base_dict()
        if self.uses_laser_features or self.uses_tags or self.held_ignore:
            for f in fields(self):
                if f.name not in out and f.name != "version":
                    value = getattr(self, f.name)
                    out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    def _base_dict(self) -> dict[str, Any]:
        return {
            "version": self.version,
            "n_sectors": self.n_sectors,
            "range_edges": list(self.range_edges),
            "include_gripper": self.include_gripper,
            "linear_threshold": self.linear_threshold,
            "angular_threshold": self.angular_threshold,
            "command_timing": self.command_timing,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> EventCoding:
        """Read :meth:`to_dict`'s data back; bad data is a one-line SemnetError."""
        if not isinstance(data, Mapping):
            raise SemnetError("event coding must be a mapping", source)
        version = data.get("version", CODING_FORMAT_VERSION)
        if isinstance(version, bool) or not isinstance(version, int):
            raise SemnetError(f"event coding version must be a whole number, got {version!r}", source)
        if version > CODING_FORMAT_VERSION:
            raise SemnetError(
                f"event coding version {version} is newer than this semnet understands ({CODING_FORMAT_VERSION})",
                source,
            )
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SemnetError(f"event coding: unknown key(s) {', '.join(map(str, unknown))}", source)
        kwargs = dict(data)
        edges = kwargs.get("range_edges", cls.range_edges)
        if not isinstance(edges, (list, tuple)) or not all(
            isinstance(e, (int, float)) and not isinstance(e, bool) for e in edges
        ):
            raise SemnetError(f"event coding: range_edges must be a list of numbers, got {edges!r}", source)
        if "command_timing" in kwargs and kwargs["command_timing"] not in COMMAND_TIMINGS:
            raise SemnetError(f"event coding: command_timing must be one of {', '.join(COMMAND_TIMINGS)}", source)
        for name in ("front_edges", "bearing_edges", "object_edges", "nearest_edges", "room_tags", "fixed_tags"):
            if name in kwargs and not isinstance(kwargs[name], (list, tuple)):
                raise SemnetError(f"event coding: {name} must be a list, got {kwargs[name]!r}", source)
        for name in ("nearest", "gap"):
            if name in kwargs and not isinstance(kwargs[name], bool):
                raise SemnetError(f"event coding: {name} must be true or false", source)
        if "include_gripper" in kwargs and not isinstance(kwargs["include_gripper"], bool):
            raise SemnetError("event coding: include_gripper must be true or false", source)
        for name in ("linear_threshold", "angular_threshold"):
            value = kwargs.get(name, 1.0)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SemnetError(f"event coding: {name} must be a number, got {value!r}", source)
        try:
            return cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise SemnetError(f"event coding: {exc}", source) from None


#: The percept coding of new networks (docs/closed_loop.md): no distance sectors; the front
#: clearance (bins at 0.25 / 0.6 m in +-0.35 rad), the bearing of the nearest return
#: (bins at +-0.12 / +-0.9 rad) and whether it is nearer than 0.55 m, the bearing of the
#: largest far gap (2.5 m deep at least), the held object's returns left out, the room tag
#: read last, and whether an object's tag was read in the last second (strength bins at
#: 0.6). ``room_tags`` and ``fixed_tags`` come from the ontology or the world.
PERCEPT_CODING = EventCoding(
    n_sectors=0,
    range_edges=(),
    command_timing="before_sample",
    front_edges=(0.25, 0.6),
    front_width=0.35,
    bearing_edges=(-0.9, -0.12, 0.12, 0.9),
    nearest=True,
    nearest_width=1.2,
    nearest_edges=(0.55,),
    gap=True,
    gap_min=2.5,
    gap_window=15,
    gap_fraction=0.6,
    held_ignore=0.7,
    held_width=1.0,
    object_edges=(0.6,),
    tag_memory=10,
)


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
        elif message.topic == SCAN_TOPIC:
            self.scan = message.msg
            if self.gripper == "closed" and self.mask is None and self.coding.held_ignore:
                self.mask = self.coding.held_mask(message.msg)
        elif message.topic == CMD_TOPIC:
            if self.cmd_t_ns is not None and self.cmd_t_ns < message.t_ns:
                self.before = (self.cmd, self.gripper)
            self.cmd_t_ns = message.t_ns
            self.cmd = message.msg
            if message.msg.get("gripper") in GRIPPER_STATES:
                self.gripper = message.msg["gripper"]
                if self.gripper != "closed":
                    self.mask = None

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
        return self.coding.encode(self.scan, cmd, gripper, self.room, self.reads, self.mask)

    def reset(self) -> None:
        """Forget everything (a new run starts)."""
        self.scan = self.cmd = self.gripper = self.cmd_t_ns = self.room = self.mask = None
        self.reads = []
        self.before = (None, None)


def sample_period_ns(rate_hz: float) -> int:
    """The sampling period in integer nanoseconds, rounded as the activation engine does."""
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate must be a positive number of samples per second, got {rate_hz}")
    return max(1, round(1e9 / rate_hz))


def events_from_messages(messages: Iterable[LogMessage], rate_hz: float, coding: EventCoding) -> list[Event]:
    """Resample a raw message stream at ``rate_hz`` and encode one event per sample.

    Samples fall at ``t0, t0 + T, t0 + 2T, ...`` where ``t0`` is the first message's time
    and ``T`` the period in whole nanoseconds; the last sample is the first one at or after
    the last message, as in the activation engine's sampling
    (:func:`semnet_cli.core.perception.iter_samples`), so a session gives PSL exactly one event
    per activation sample. Each sample uses the latest ``/scan`` and ``/cmd`` at or before
    its time (a message stamped exactly at a sample time counts for it). Other topics only
    extend the time span. Messages must come in time order, as
    :func:`semnet_cli.io.mcap_log.read_messages` gives them.
    """
    period = sample_period_ns(rate_hz)
    sampler = EventSampler(coding)
    events: list[Event] = []
    t0: int | None = None
    next_sample = 0
    last_t: int | None = None
    for message in messages:
        if last_t is not None and message.t_ns < last_t:
            raise SemnetError(
                f"{message.topic} at {message.t_ns / 1e9:.3f} s comes before a message at {last_t / 1e9:.3f} s; "
                "the stream must be in time order"
            )
        last_t = message.t_ns
        if t0 is None:
            t0 = next_sample = message.t_ns
        while next_sample < message.t_ns:
            events.append(sampler.event(next_sample))
            next_sample = t0 + len(events) * period
        sampler.take(message)
    if t0 is not None:  # every sample before the last message is out: add the first one at or after it
        events.append(sampler.event(next_sample))
    return events


def events_from_log(path: str | Path, rate_hz: float, coding: EventCoding) -> list[Event]:
    """The events of a (raw or session) MCAP log, sampled from its raw topics.

    Only the raw sensor topics are read (:data:`semnet_cli.io.mcap_log.RAW_TOPICS`), so ``t0`` is
    the first raw message, as when the session was recorded.
    """
    return events_from_messages(read_messages(path, RAW_TOPICS), rate_hz, coding)


def drop_repeats(events: Iterable[Any]) -> list[Any]:
    """The events with every immediate repetition removed: one event per *change*.

    At 10 Hz one sensory-motor state lasts many samples, so a sampled sequence is mostly
    ``e, e, e, ...`` and a PSL context of ``max_length`` samples sees less than a second
    of the past, nearly always the same event. Keeping only the changes makes every
    hypothesis span the last ``max_length`` *different* states, and makes PSL predict what
    comes next rather than "the same again" (see docs/psl.md, "Events per change").
    """
    out: list[Any] = []
    for event in events:
        if not out or out[-1] != event:
            out.append(event)
    return out


def actions(events: Sequence[Any]) -> list[Any]:
    """The motor part of every event."""
    return [action_of(e) for e in events]
