"""How one low-level sample is binned into an :class:`~semnet_cli.lowlevel.events.Event`.

PSL (docs/model.md §7) learns sequences of discrete events, so each sample of the robot's
stream has to be binned. :class:`EventCoding` holds the binning: explicit, configurable,
validated, and stored in the network file (``low_level.coding``) so that performing bins
exactly as learning did. Its two feature families are computed elsewhere, as pure
functions of a scan: the laser sectors (:mod:`semnet_cli.lowlevel.laser_sectors`) and the
pose-independent percepts (:mod:`semnet_cli.lowlevel.percepts`); docs/psl.md, "Events",
describes both. Two codings have names: :data:`SECTOR_CODING` (sectors only) and
:data:`PERCEPT_CODING` (percepts only, the default of new networks).

An event's sensory values are, in this order: the ``n_sectors`` laser sectors, then the
laser percepts that are configured (front clearance, nearest-return bearing and range,
largest-gap bearing), then the RFID percepts (room, object bearing, object). Its gripper state is the
latest one commanded (when ``include_gripper``), its action that of the sample's ``/cmd``.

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
from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from typing import Any

import numpy as np

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel import percepts
from semnet_cli.lowlevel.events import GRIPPER_STATES, NO_SCAN, STOP, UNKNOWN_GRIPPER, Event, derive_action
from semnet_cli.lowlevel.fields import number, plain_numbers, ranges_and_max
from semnet_cli.lowlevel.laser_sectors import laser_sectors

CODING_FORMAT_VERSION = 1
COMMAND_TIMINGS = ("at_sample", "before_sample")


@dataclass(frozen=True)
class EventCoding:
    """How one sample is binned into an :class:`~semnet_cli.lowlevel.events.Event` (see the module docstring)."""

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
    #: the bearing bin (``bearing_edges``) of the object tag from a reader with an antenna
    #: array (docs/model.md §8's optional ``bearing``); 0 when no read gave one, and while
    #: the gripper is closed (the held object's tag, at the gripper, tells nothing)
    object_bearing: bool = False
    #: radians: bins how far the robot has turned (the commanded rotation, summed) since
    #: the gripper closed, 0 while it is open: dead reckoning of the heading from the
    #: robot's own commands, so that a turn of a given size after a grasp is perceived
    turn_edges: tuple[float, ...] = ()
    version: int = field(default=CODING_FORMAT_VERSION, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "range_edges", tuple(float(e) for e in self.range_edges))
        for name in ("front_edges", "bearing_edges", "object_edges", "nearest_edges", "turn_edges"):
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
        for name in ("front_edges", "bearing_edges", "object_edges", "nearest_edges", "turn_edges"):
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
        if (self.nearest or self.gap or self.object_bearing) and not self.bearing_edges:
            out.append("nearest, gap and object_bearing need bearing_edges")
        if isinstance(self.tag_memory, bool) or not isinstance(self.tag_memory, int) or self.tag_memory < 1:
            out.append(f"tag_memory must be a whole number >= 1, got {self.tag_memory!r}")
        if self.command_timing not in COMMAND_TIMINGS:
            out.append(f"command_timing must be one of {', '.join(COMMAND_TIMINGS)}, got {self.command_timing!r}")
        if self.version != CODING_FORMAT_VERSION:
            out.append(f"version must be {CODING_FORMAT_VERSION}, got {self.version!r}")
        return out

    def sectors(self, scan: Mapping[str, Any] | None) -> tuple[int, ...]:
        """The binned nearest return of each laser sector (:func:`~semnet_cli.lowlevel.laser_sectors.laser_sectors`)."""
        return laser_sectors(scan, self.n_sectors, self.range_edges)

    @cached_property
    def uses_laser_features(self) -> bool:  # (cached: asked for every message and every tick)
        return bool(self.front_edges) or self.nearest or self.gap

    def held_mask(self, scan: Mapping[str, Any] | None) -> dict[int, float]:
        """The beams the held object answers (:func:`semnet_cli.lowlevel.percepts.held_mask`)."""
        return percepts.held_mask(scan, self.held_ignore, self.held_width)

    def laser_features(
        self, scan: Mapping[str, Any] | None, holding: bool, mask: Mapping[int, float] | None = None
    ) -> tuple[int, ...]:
        """The pose-independent laser features: front clearance bin, nearest-return bearing
        bin (and range bin), largest-gap bearing bin, each only when configured
        (:mod:`semnet_cli.lowlevel.percepts`); ``NO_SCAN`` without a scan. With ``holding``
        (the gripper commanded closed), the beams of ``mask`` that still see the held
        object are left out.
        """
        count = (1 if self.front_edges else 0) + int(self.nearest) * (2 if self.nearest_edges else 1) + int(self.gap)
        if scan is None:
            return (NO_SCAN,) * count
        rs, angles, far = percepts.beams(scan, holding, mask)
        clean = not (holding and mask)  # no beam masked: none is NaN
        out: list[int] = []
        if self.front_edges:
            out.append(percepts.front_clearance(rs, angles, far, self.front_edges, self.front_width, clean))
        if self.nearest:
            out += percepts.nearest_return(
                rs, angles, far, self.bearing_edges, self.nearest_width, self.nearest_edges, clean
            )
        if self.gap:
            out.append(
                percepts.largest_gap(
                    rs, angles, self.bearing_edges, self.gap_min, self.gap_window, self.gap_fraction, clean
                )
            )
        return tuple(out)

    def laser_features_many(
        self, scans: Sequence[Mapping[str, Any]], mask: Mapping[int, float] | None = None
    ) -> list[tuple[int, ...]]:
        """:meth:`laser_features` of each scan (holding the object of ``mask``, when given),
        for a block of scans at once: consecutive scans of one geometry (beam count, first
        bearing, increment, finite ``range_max``) whose ranges are all plain numbers are
        coded together by :func:`~semnet_cli.lowlevel.percepts.block_features`; any other
        scan alone."""
        return self.laser_features_cases(scans, (mask,))[0]

    def laser_features_cases(
        self, scans: Sequence[Mapping[str, Any]], masks: Sequence[Mapping[int, float] | None]
    ) -> list[list[tuple[int, ...]]]:
        """:meth:`laser_features_many` of the same scans for each of ``masks`` (None: no
        beam masked), one list per mask. A sampler holding an object codes a block both
        ways; the scans' geometry checks and their 2-D array, most of the cost, are then
        made once for both."""
        outs: list[list[tuple[int, ...]]] = [[] for _ in masks]
        run: list[Mapping[str, Any]] = []
        key: Geometry | None = None
        for scan in scans:
            this = _geometry(scan)
            if this is None or this != key:
                self._code_run(run, key, masks, outs)
                run, key = [], this
            if this is None:
                self._code_alone(scan, masks, outs)
            else:
                run.append(scan)
        self._code_run(run, key, masks, outs)
        return outs

    def _code_alone(
        self, scan: Mapping[str, Any], masks: Sequence[Mapping[int, float] | None], outs: list[list[tuple[int, ...]]]
    ) -> None:
        for out, mask in zip(outs, masks):
            out.append(self.laser_features(scan, bool(mask), mask))

    def _code_run(
        self,
        run: list[Mapping[str, Any]],
        key: Geometry | None,
        masks: Sequence[Mapping[int, float] | None],
        outs: list[list[tuple[int, ...]]],
    ) -> None:
        """Code a run of scans of one geometry. Its ranges are converted in one go with the
        element type left to numpy: a float64 2-D result means every range is an ``int``, a
        ``float`` or a ``bool`` (a string, ``None``, a list or an integer beyond 64 bits gives
        another type, or fails), and a ``bool`` shows as 1.0 or 0.0; 0.0 reads as ``range_max``
        either way (as a non-number does), so only the rows holding a 1.0 have their
        element types checked. Anything else is sorted out scan by scan
        (:func:`~semnet_cli.lowlevel.fields.plain_numbers`), as the per-scan coding reads it."""
        if not run or key is None:
            return
        rows = [scan["ranges"] for scan in run]
        try:
            block = np.array(rows)
        except (ValueError, TypeError, OverflowError):
            block = None
        if (
            block is not None
            and block.dtype == np.float64
            and block.ndim == 2
            and all(plain_numbers(rows[i]) for i in np.flatnonzero((block == 1.0).any(axis=1)).tolist())
        ):
            self._code_block(block, key, masks, outs)
            return
        plain: list[Mapping[str, Any]] = []
        for scan in run:
            if plain_numbers(scan["ranges"]):
                plain.append(scan)
                continue
            self._code_converted(plain, key, masks, outs)
            plain = []
            self._code_alone(scan, masks, outs)
        self._code_converted(plain, key, masks, outs)

    def _code_converted(
        self,
        run: list[Mapping[str, Any]],
        key: Geometry,
        masks: Sequence[Mapping[int, float] | None],
        outs: list[list[tuple[int, ...]]],
    ) -> None:
        """Code a run of scans of one geometry whose ranges are all plain numbers."""
        if not run:
            return
        try:
            block = np.array([scan["ranges"] for scan in run], dtype=np.float64)
        except OverflowError:  # an integer too large for numpy's conversion: scan by scan
            for scan in run:
                self._code_alone(scan, masks, outs)
            return
        self._code_block(block, key, masks, outs)

    def _code_block(
        self,
        block: np.ndarray,
        key: Geometry,
        masks: Sequence[Mapping[int, float] | None],
        outs: list[list[tuple[int, ...]]],
    ) -> None:
        """Code the rows of ``block`` (the ranges of scans of one geometry, as float64; it is
        clamped in place) for each mask, adding to ``outs``."""
        n, a0, inc, far = key
        block[~((block > 0) & (block < far))] = far  # as clamped_ranges does
        angles = percepts.bearings(a0, inc, n)
        for out, mask in zip(outs, masks):
            rs = block
            if mask:
                rs = block.copy()  # (block_features reads its rows and never writes them)
                percepts.mask_block(rs, mask)
            out += percepts.block_features(
                rs,
                angles,
                far,
                (self.front_edges, self.front_width) if self.front_edges else None,
                (self.bearing_edges, self.nearest_width, self.nearest_edges) if self.nearest else None,
                (self.bearing_edges, self.gap_min, self.gap_window, self.gap_fraction) if self.gap else None,
                clean=not mask,
            )

    def dimension_names(self) -> tuple[str, ...]:
        """A name for each sensory value of an event, in order (``sector1`` ..., ``front``,
        ``nearest``, ``nearest_range``, ``gap``, ``room``, ``object_bearing``, ``object``, as configured): how
        ``learn --psl-tolerance`` names a percept (:mod:`semnet_cli.lowlevel.fuzzy`)."""
        names = [f"sector{i + 1}" for i in range(self.n_sectors)]
        names += ["front"] if self.front_edges else []
        names += (["nearest"] + (["nearest_range"] if self.nearest_edges else [])) if self.nearest else []
        names += ["gap"] if self.gap else []
        names += ["turned"] if self.turn_edges else []
        names += ["room"] if self.room_tags else []
        names += ["object_bearing"] if self.object_bearing else []
        names += ["object"] if self.object_edges else []
        return tuple(names)

    @cached_property
    def uses_tags(self) -> bool:  # (cached, as uses_laser_features)
        return bool(self.room_tags) or bool(self.object_edges) or self.object_bearing

    def tag_features(
        self,
        room: str | None,
        reads: Iterable[Mapping[str, Any]],
        strengths: Iterable[float] | None = None,
        aims: Sequence[float | None] | None = None,
    ) -> tuple[int, ...]:
        """The RFID features (:func:`semnet_cli.lowlevel.percepts.tag_features`): the room,
        the strength bin of the strongest object tag read lately and its bearing bin."""
        return percepts.tag_features(
            room,
            reads,
            self.room_tags,
            self.fixed_tags,
            self.object_edges,
            strengths,
            self.bearing_edges if self.object_bearing else (),
            aims,
        )

    def action(self, cmd: Mapping[str, Any] | None) -> str:
        """The discrete action of a ``/cmd`` message: its ``action`` field, else derived."""
        if cmd is None:
            return STOP
        named = cmd.get("action")
        if isinstance(named, str) and named:
            return named
        linear = number(cmd.get("linear"), 0.0)
        angular = number(cmd.get("angular"), 0.0)
        return derive_action(linear, angular, self.linear_threshold, self.angular_threshold)

    def encode(
        self,
        scan: Mapping[str, Any] | None,
        cmd: Mapping[str, Any] | None,
        gripper: str | None = None,
        room: str | None = None,
        reads: Iterable[Mapping[str, Any]] = (),
        mask: Mapping[int, float] | None = None,
        tags: tuple[int, ...] | None = None,
        laser: tuple[int, ...] | None = None,
        laser_held: tuple[int, ...] | None = None,
        turned: float = 0.0,
    ) -> Event:
        """The event of one sample.

        ``gripper`` is the gripper state known at the sample (the latest one commanded, which
        a single ``/cmd`` may not repeat); when None, the given ``cmd``'s field is used.
        ``tags``, when given, are :meth:`tag_features` of ``room`` and ``reads`` already
        computed (a sampler keeps them from one /rfid read to the next); ``laser`` and
        ``laser_held``, when given, are :meth:`laser_features` of ``scan`` coded ahead
        (:meth:`laser_features_many`) with no beam masked and with ``mask``'s beams left
        out, each used when it is the case at hand.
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
            ahead = laser_held if holding and mask else laser
            sectors += ahead if ahead is not None else self.laser_features(scan, holding, mask)
        if self.turn_edges:
            sectors += (bisect_right(self.turn_edges, abs(turned)),)
        if self.uses_tags:
            found = self.tag_features(room, reads) if tags is None else tags
            if self.object_bearing and (gripper if gripper is not None else (cmd or {}).get("gripper")) == "closed":
                at = 1 if self.room_tags else 0  # the held object's tag is at the gripper: its bearing tells nothing
                found = (*found[:at], 0, *found[at + 1 :])
            sectors += found
        return Event(sectors, grip, self.action(cmd))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON/YAML data, for the network file (the percept features only when used)."""
        out = self._base_dict()
        if self.uses_laser_features or self.uses_tags or self.held_ignore or self.turn_edges:
            for f in fields(self):
                if (f.name == "object_bearing" and not self.object_bearing) or (
                    f.name == "turn_edges" and not self.turn_edges
                ):
                    continue  # (written only when used: networks without them keep their bytes)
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
        for name in (
            "front_edges",
            "bearing_edges",
            "object_edges",
            "nearest_edges",
            "turn_edges",
            "room_tags",
            "fixed_tags",
        ):
            if name in kwargs and not isinstance(kwargs[name], (list, tuple)):
                raise SemnetError(f"event coding: {name} must be a list, got {kwargs[name]!r}", source)
        for name in ("nearest", "gap", "object_bearing"):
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


#: The event coding of networks learned before the percept features (and of ontologies
#: without rooms): 7 laser sectors (about 26 degrees each) binned at 0.3 / 0.6 / 1.0 / 1.5 /
#: 2.5 m, and the command in force before each sample (docs/closed_loop.md gives the
#: measurements behind these choices).
SECTOR_CODING = EventCoding(n_sectors=7, range_edges=(0.3, 0.6, 1.0, 1.5, 2.5), command_timing="before_sample")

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


#: Bins of the turn since the gripper closed (radians, every 0.4 up to 3.2): the coding of
#: readers with an antenna array has them (:func:`bearing_coding`).
TURN_EDGES = tuple(round(0.4 * k, 1) for k in range(1, 9))


def bearing_coding(coding: EventCoding) -> EventCoding:
    """``coding`` for a robot whose reader gives tag bearings (an antenna array): the
    object's bearing, and the turn since the gripper closed (dead reckoning from its own
    commands), which together let a learner steer to an object beside a wall and turn
    round with it by a given angle (docs/closed_loop.md, "The workshop"). The apartment's
    plain reader keeps the coding without them."""
    return replace(coding, object_bearing=True, turn_edges=TURN_EDGES)


#: The geometry scans are coded with in a block: beam count, first bearing, increment, range_max.
Geometry = tuple[int, float, float, float]


def _geometry(scan: Mapping[str, Any]) -> Geometry | None:
    """The geometry a scan is coded with in a block, or None when it must be coded alone:
    no beams, an infinite ``range_max``, or bearings that are not all finite. (Whether its
    ranges are plain numbers is checked for the whole block, :meth:`EventCoding._code_run`.)"""
    ranges, far = ranges_and_max(scan)
    if not ranges or far == math.inf:
        return None
    a0, inc = number(scan.get("angle_min"), 0.0), number(scan.get("angle_increment"), 0.0)
    if not (math.isfinite(a0) and math.isfinite(inc) and math.isfinite(a0 + (len(ranges) - 1) * inc)):
        return None
    return len(ranges), a0, inc, far
