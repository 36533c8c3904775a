"""The world model: rooms, doorways, furniture, objects, situations and the robot's specs.

A world is a flat of axis-aligned rectangular rooms. Walls run along every room edge except
where a doorway cuts a gap into a wall shared by two rooms; doorways also give the *room
graph* that the scripted tele-operators plan on. Furniture are static rectangular obstacles
carrying RFID tags; movable objects (boxes, balls) carry tags too and are placed by a
*situation* (which objects stand where), so that one world serves the history (nothing
placed), the demonstration (the blue box) and every test situation (another object in the
box's place).

Room tags are *area tags*: a room's tag is read (subject to the reader's miss probability)
whenever the reader is inside that room, at full strength, as if the floor carried enough
tags that one is always in range. That is how RFID floors identify rooms in practice, and it
makes "which room am I in" as reliable as the reader itself. Furniture and object tags are
*point tags* (at the furniture's ``tag_at`` point, default its centre, and at the object's
centre) read within the reader's range, with a strength that falls with distance.

The classes here are plain, already-validated data (docs/simulator.md, "What is simulated");
reading them from a world file is :mod:`semnet_cli.sim.world_file`'s job.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from semnet_cli.errors import SemnetError
from semnet_cli.sim.geometry import EPS, Rect

#: The shapes of movable objects: a box is a square for the laser, a ball a disc.
SHAPES = ("box", "ball")


@dataclass(frozen=True)
class Room:
    """A room: its floor rectangle and its (area) RFID tag."""

    id: str
    rect: Rect
    tag: str


@dataclass(frozen=True)
class Door:
    """A doorway in the wall shared by two rooms.

    ``vertical`` is True when the shared wall runs along y (a wall at constant x); the gap is
    the interval of ``width`` centred on ``center`` along that wall.
    """

    rooms: tuple[str, str]
    center: tuple[float, float]
    width: float
    vertical: bool

    def normal_from(self, room: Room) -> tuple[float, float]:
        """Unit normal of the doorway pointing out of ``room`` (into the other room)."""
        cx, cy = self.center
        rx, ry = room.rect.center
        if self.vertical:
            return (1.0, 0.0) if cx > rx else (-1.0, 0.0)
        return (0.0, 1.0) if cy > ry else (0.0, -1.0)


@dataclass(frozen=True)
class Furniture:
    """A static obstacle with an RFID tag (at ``tag_at``, by default its centre)."""

    id: str
    rect: Rect
    tag: str
    tag_at: tuple[float, float]


@dataclass(frozen=True)
class ObjectKind:
    """A movable object the situations can place: its shape, size and RFID tag.

    ``size`` is the side of a box or the diameter of a ball. For collisions every object is
    a disc of radius ``size / 2`` (boxes are short enough that their corners do not matter at
    the clearances of the world); the laser sees boxes as squares and balls as discs.
    """

    id: str
    shape: str
    size: float
    tag: str
    label: str
    graspable: bool = True
    pushable: bool = True

    @property
    def radius(self) -> float:
        return self.size / 2.0


@dataclass(frozen=True)
class Placement:
    """One object of a situation, where it stands at the start: on the floor, or on the
    piece of furniture ``on`` (above the laser's plane, near enough to an edge to be
    grasped from the floor; docs/simulator.md)."""

    object: str
    x: float
    y: float
    theta: float = 0.0
    on: str | None = None


@dataclass(frozen=True)
class RobotSpec:
    """The differential-drive robot: body, speeds of the tele-operation commands, gripper.

    ``forward_speed`` and ``turn_speed`` are what the discrete actions ``forward`` and
    ``left``/``right`` command; ``loaded_speed`` is the forward speed while pushing a grasped
    object. ``motion_noise`` is the relative standard deviation of the executed velocities
    (wheel slip), ``start_jitter`` the standard deviations of the start pose (x, y, theta).
    ``reach`` is how far in front of the bumper the gripper can close on an object.
    """

    start: tuple[float, float, float]
    start_jitter: tuple[float, float, float] = (0.1, 0.1, 0.05)
    radius: float = 0.2
    forward_speed: float = 0.4
    loaded_speed: float = 0.25
    turn_speed: float = 1.0
    motion_noise: float = 0.02
    reach: float = 0.12


@dataclass(frozen=True)
class LaserSpec:
    """A planar laser scanner centred on the robot: ``beams`` rays over ``fov`` radians."""

    beams: int = 181
    fov: float = math.pi
    range_max: float = 8.0
    noise: float = 0.01
    rate: float = 10.0

    @property
    def angle_min(self) -> float:
        return -self.fov / 2.0

    @property
    def angle_increment(self) -> float:
        return self.fov / (self.beams - 1) if self.beams > 1 else 0.0


@dataclass(frozen=True)
class RfidSpec:
    """An RFID reader: range, per-read miss probability, read rate, distance-falling strength.

    Strength is 1 up to ``full_strength_range`` and falls linearly to ``min_strength`` at
    ``range``; beyond ``range`` nothing is read. Each tag in range is missed independently
    with ``miss_probability`` in every read.

    ``bearing_noise`` (radians), when set, makes it a reader with an antenna array, as
    angle-of-arrival readers are: each point tag read comes with its bearing from the
    antenna, relative to the heading, with Gaussian noise of that standard deviation
    (None: a plain reader, which gives no bearing, the apartment's and the paper's).
    """

    range: float = 1.5
    full_strength_range: float = 0.5
    min_strength: float = 0.2
    miss_probability: float = 0.2
    rate: float = 10.0
    bearing_noise: float | None = None

    def strength(self, distance: float) -> float:
        """Signal strength of a tag at ``distance`` metres (0 when out of range)."""
        if distance > self.range:
            return 0.0
        if distance <= self.full_strength_range:
            return 1.0
        frac = (distance - self.full_strength_range) / (self.range - self.full_strength_range)
        return 1.0 - (1.0 - self.min_strength) * frac


#: How near a piece of furniture an object delivered to it must lie (metres from its outline).
DELIVERY_RADIUS = 0.5


@dataclass(frozen=True)
class TaskSpec:
    """The Moving Object task: where objects are delivered, and the object's spot.

    ``deliver_to`` names a room (the object must lie wholly inside it) or a piece of
    furniture (the object's centre within ``radius`` of its outline, or on it). ``spot`` is
    where a situation's object stands (and where the tutor drives when a situation places
    nothing, so that every test run follows the same route).
    """

    deliver_to: str
    spot: tuple[float, float]
    radius: float = DELIVERY_RADIUS


@dataclass(frozen=True)
class ScriptSpec:
    """What a world file says of one tutor script (its ``scripts`` block): the situation
    it runs in by default and the room or piece of furniture it delivers the object to,
    with the radius of a furniture delivery (None: not said, the built-in default of the
    script applies)."""

    situation: str | None = None
    deliver_to: str | None = None
    radius: float | None = None


@dataclass
class World:
    """A validated world. Rooms, furniture and objects keep the file's order."""

    name: str
    source: str
    rooms: dict[str, Room]
    doors: list[Door]
    furniture: dict[str, Furniture]
    objects: dict[str, ObjectKind]
    situations: dict[str, tuple[Placement, ...]]
    robot: RobotSpec
    laser: LaserSpec
    rfid: RfidSpec
    task: TaskSpec
    physics_rate: float = 20.0
    control_rate: float = 10.0
    ontology: str | None = None
    scripts: dict[str, ScriptSpec] = field(default_factory=dict)  #: script name -> what the world says of it
    _walls: np.ndarray | None = field(default=None, repr=False)

    # ----------------------------------------------------------------------------- geometry
    def walls(self) -> np.ndarray:
        """Wall segments (K, 4): every room edge, minus doorway gaps, shared walls once."""
        if self._walls is None:
            self._walls = _build_walls(self.rooms.values(), self.doors)
        return self._walls

    def furniture_segments(self) -> np.ndarray:
        """The furniture's outlines as segments (4 per piece), for the laser."""
        if not self.furniture:
            return np.zeros((0, 4))
        return np.concatenate([f.rect.edges() for f in self.furniture.values()])

    def goal_room(self, target: str) -> str:
        """The room a delivery target is in: the room itself, or the room of the piece of
        furniture's centre (a world file's target is one or the other, world_file.py checks)."""
        if target in self.rooms:
            return target
        room = self.room_at(*self.furniture[target].rect.center)
        assert room is not None  # world_file.py checked that every piece stands in a room
        return room

    def delivered(self, target: str, x: float, y: float, radius: float, within: float) -> bool:
        """Whether an object of ``radius`` at (x, y) is delivered to ``target``: wholly
        inside the room, or its centre ``within`` metres of the furniture's outline."""
        if target in self.rooms:
            return self.rooms[target].rect.contains(x, y, margin=radius)
        return self.furniture[target].rect.distance(x, y) <= within

    def room_at(self, x: float, y: float) -> str | None:
        """The room whose floor contains (x, y) (the first in file order on a shared edge)."""
        for room in self.rooms.values():
            if room.rect.contains(x, y):
                return room.id
        return None

    # ----------------------------------------------------------------------------- room graph
    def neighbours(self) -> dict[str, list[tuple[str, Door]]]:
        """Room graph: room -> [(neighbouring room, the doorway between)], in file order."""
        graph: dict[str, list[tuple[str, Door]]] = {r: [] for r in self.rooms}
        for door in self.doors:
            a, b = door.rooms
            graph[a].append((b, door))
            graph[b].append((a, door))
        return graph

    def room_path(self, start: str, goal: str) -> list[tuple[str, Door | None]]:
        """Shortest room sequence from ``start`` to ``goal`` (breadth first, deterministic).

        Returns [(start, None), (room, door entered through), ..., (goal, door)]; raises
        SemnetError when the goal cannot be reached.
        """
        graph = self.neighbours()
        parent: dict[str, tuple[str, Door] | None] = {start: None}
        queue = deque([start])
        while queue:
            room = queue.popleft()
            if room == goal:
                break
            for nxt, door in graph[room]:
                if nxt not in parent:
                    parent[nxt] = (room, door)
                    queue.append(nxt)
        if goal not in parent:
            raise SemnetError(f"room {goal!r} cannot be reached from {start!r} through any doorway", self.source)
        path: list[tuple[str, Door | None]] = []
        at: str | None = goal
        while at is not None:
            link = parent[at]
            path.append((at, link[1] if link else None))
            at = link[0] if link else None
        return path[::-1]

    def tour(self, start: str) -> list[str]:
        """Rooms in depth-first order from ``start`` (neighbours in file order): a tour of all."""
        graph = self.neighbours()
        order: list[str] = []
        stack = [start]
        while stack:
            room = stack.pop()
            if room in order:
                continue
            order.append(room)
            stack.extend(n for n, _ in reversed(graph[room]) if n not in order)
        return order


def _build_walls(rooms: Iterable[Room], doors: list[Door]) -> np.ndarray:
    """Room edges with the doorway gaps cut out; identical segments kept once."""
    seen: set[tuple[float, ...]] = set()
    out: list[list[float]] = []
    for room in rooms:
        for xa, ya, xb, yb in room.rect.edges().tolist():
            vertical = abs(xa - xb) < EPS
            lo, hi = (min(ya, yb), max(ya, yb)) if vertical else (min(xa, xb), max(xa, xb))
            line = xa if vertical else ya
            gaps = sorted(
                (d.center[1] - d.width / 2, d.center[1] + d.width / 2)
                if vertical
                else (d.center[0] - d.width / 2, d.center[0] + d.width / 2)
                for d in doors
                if room.id in d.rooms
                and d.vertical == vertical
                and abs((d.center[0] if vertical else d.center[1]) - line) < EPS
            )
            pieces: list[tuple[float, float]] = []
            cursor = lo
            for g0, g1 in gaps:
                if g0 > cursor + EPS:
                    pieces.append((cursor, min(g0, hi)))
                cursor = max(cursor, g1)
            if hi > cursor + EPS:
                pieces.append((cursor, hi))
            for p0, p1 in pieces:
                seg = (line, p0, line, p1) if vertical else (p0, line, p1, line)
                key = tuple(round(v, 9) for v in seg)
                if key not in seen:
                    seen.add(key)
                    out.append(list(seg))
    return np.array(out, dtype=float).reshape(-1, 4)
