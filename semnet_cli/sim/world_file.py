"""Reading a world file: the YAML checked key by key and the layout checked as a whole.

A world file (docs/simulator.md, "World file") is loaded with PyYAML's safe loader (through
:mod:`semnet_cli.io.yamlfile`) and turned into a :class:`semnet_cli.sim.world.World`. Every
problem is reported with its file and line, all of them at once: unknown keys, wrong types,
overlapping rooms, doors off a shared wall, tags carried twice, furniture blocking a door,
objects or the robot on no free floor, rates that do not divide the physics rate, and tags
missing from the ontology the world names.

Bounds keep every world cheap to check and to simulate (docs/simulator.md, "World file"):
at most :data:`MAX_BEAMS` laser beams, a physics rate of at most :data:`MAX_PHYSICS_RATE`
Hz, at most :data:`MAX_ITEMS` rooms, doors, pieces of furniture, objects or situations,
and no number larger in size than :data:`MAX_MAGNITUDE`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.errors import ProblemList, SemnetError
from semnet_cli.io.yamlfile import YamlDocument, load_yaml, parse_yaml
from semnet_cli.sim.geometry import EPS, Rect, point_segment_distance
from semnet_cli.sim.world import (
    DELIVERY_RADIUS,
    SHAPES,
    Door,
    Furniture,
    LaserSpec,
    ObjectKind,
    Placement,
    RfidSpec,
    RobotSpec,
    Room,
    ScriptSpec,
    TaskSpec,
    World,
)

WORLD_VERSION = 1
#: The most laser beams per scan (real scanners have a few hundred to about a thousand).
MAX_BEAMS = 2048
#: The fastest physics step, in steps per second (the demo world steps at 20 Hz).
MAX_PHYSICS_RATE = 1000.0
#: The most rooms, doors, furniture, objects or situations a world may list (the layout checks compare pairs).
MAX_ITEMS = 1000
#: The largest size of any number of a world (metres, m/s, rad/s, seconds): beyond it a
#: world is not an apartment, and the simulation's arithmetic would overflow.
MAX_MAGNITUDE = 1e6
TOP_KEYS = {
    "semnet",
    "kind",
    "name",
    "description",
    "ontology",
    "rooms",
    "doors",
    "furniture",
    "objects",
    "situations",
    "robot",
    "laser",
    "rfid",
    "task",
    "scripts",
    "physics",
}
#: The tutor scripts a world's ``scripts`` block may speak of (sim.tutors.SCRIPTS).
SCRIPT_NAMES = ("explore", "moving-object", "fetch-ball")


class _Reader:
    """Typed access to the parsed YAML that records problems (with lines) instead of raising."""

    def __init__(self, doc: YamlDocument) -> None:
        self.doc = doc
        self.problems = ProblemList(doc.path)

    def add(self, keys: tuple[Any, ...], message: str) -> None:
        self.problems.add(self.doc.line(*keys), message)

    def mapping(self, value: Any, keys: tuple[Any, ...], what: str, allowed: set[str] | None = None) -> dict[str, Any]:
        if value is None:
            return {}
        if not isinstance(value, dict):
            self.add(keys, f"{what} must be a mapping")
            return {}
        if allowed is not None:
            for key in value:
                if key not in allowed:
                    self.add((*keys, key), f"unknown key {key!r} in {what} (known: {', '.join(sorted(allowed))})")
        return value

    def number(
        self,
        value: Any,
        keys: tuple[Any, ...],
        what: str,
        default: float,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
    ) -> float:
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.add(keys, f"{what} must be a number, got {value!r}")
            return default
        v = float(value)
        if positive and v <= 0:
            self.add(keys, f"{what} must be positive, got {value!r}")
            return default
        if minimum is not None and v < minimum:
            self.add(keys, f"{what} must be >= {minimum:g}, got {value!r}")
            return default
        if maximum is not None and v > maximum:
            self.add(keys, f"{what} must be <= {maximum:g}, got {value!r}")
            return default
        if abs(v) > MAX_MAGNITUDE:
            self.add(keys, f"{what} must be at most {MAX_MAGNITUDE:g} in size, got {value!r}")
            return default
        return v

    def integer(
        self, value: Any, keys: tuple[Any, ...], what: str, default: int, minimum: int, maximum: int | None = None
    ) -> int:
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, int):
            self.add(keys, f"{what} must be a whole number, got {value!r}")
            return default
        if value < minimum:
            self.add(keys, f"{what} must be >= {minimum}, got {value!r}")
            return default
        if maximum is not None and value > maximum:
            self.add(keys, f"{what} must be <= {maximum}, got {value!r}")
            return default
        return value

    def string(self, value: Any, keys: tuple[Any, ...], what: str, default: str | None = None) -> str | None:
        if value is None:
            if default is None:
                self.add(keys, f"{what} is missing")
            return default
        if not isinstance(value, str) or not value:
            self.add(keys, f"{what} must be a non-empty string, got {value!r}")
            return default
        return value

    def boolean(self, value: Any, keys: tuple[Any, ...], what: str, default: bool) -> bool:
        if value is None:
            return default
        if not isinstance(value, bool):
            self.add(keys, f"{what} must be true or false, got {value!r}")
            return default
        return value

    def numbers(self, value: Any, keys: tuple[Any, ...], what: str, lengths: tuple[int, ...]) -> list[float] | None:
        ok = (
            isinstance(value, list)
            and len(value) in lengths
            and all(
                not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and abs(v) <= MAX_MAGNITUDE
                for v in value
            )
        )
        if not ok:
            want = " or ".join(str(n) for n in lengths)
            self.add(
                keys, f"{what} must be a list of {want} numbers (each at most {MAX_MAGNITUDE:g} in size), got {value!r}"
            )
            return None
        return [float(v) for v in value]

    def rect(self, value: Any, keys: tuple[Any, ...], what: str) -> Rect | None:
        nums = self.numbers(value, keys, f"{what} (x0, y0, x1, y1)", (4,))
        if nums is None:
            return None
        x0, y0, x1, y1 = nums
        if not (x1 > x0 and y1 > y0):
            self.add(keys, f"{what} must have x1 > x0 and y1 > y0, got {value!r}")
            return None
        return Rect(x0, y0, x1, y1)


def _parse_rooms(r: _Reader, raw: Any) -> dict[str, Room]:
    rooms: dict[str, Room] = {}
    for rid, spec in r.mapping(raw, ("rooms",), "'rooms'").items():
        keys = ("rooms", rid)
        spec = r.mapping(spec, keys, f"room {rid!r}", {"rect", "tag"})
        rect = r.rect(spec.get("rect"), (*keys, "rect"), f"room {rid!r} rect")
        tag = r.string(spec.get("tag"), (*keys, "tag"), f"room {rid!r} tag")
        if rect is not None and tag is not None:
            rooms[str(rid)] = Room(str(rid), rect, tag)
    if not rooms and not r.problems.problems:
        r.add(("rooms",), "a world needs at least one room")
    ids = list(rooms)
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            if rooms[a].rect.overlaps(rooms[b].rect):
                r.add(("rooms", b), f"room {b!r} overlaps room {a!r}")
    return rooms


def _parse_doors(r: _Reader, raw: Any, rooms: dict[str, Room]) -> list[Door]:
    doors: list[Door] = []
    if raw is None:
        return doors
    if not isinstance(raw, list):
        r.add(("doors",), "'doors' must be a list")
        return doors
    for i, spec in enumerate(raw):
        keys = ("doors", i)
        spec = r.mapping(spec, keys, "a door", {"rooms", "at", "width"})
        pair = spec.get("rooms")
        if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
            r.add((*keys, "rooms"), f"door rooms must be a list of two room ids, got {pair!r}")
            continue
        unknown = [p for p in pair if p not in rooms]
        if unknown:
            r.add((*keys, "rooms"), f"door names unknown room {unknown[0]!r}")
            continue
        if pair[0] == pair[1]:
            r.add((*keys, "rooms"), "a door must join two different rooms")
            continue
        at = r.numbers(spec.get("at"), (*keys, "at"), "door position 'at'", (2,))
        width = r.number(spec.get("width"), (*keys, "width"), "door width", 1.0, positive=True)
        if at is None:
            continue
        a, b = rooms[pair[0]].rect, rooms[pair[1]].rect
        x, y = at
        door: Door | None = None
        for vertical, line_a, line_b in ((True, (a.x0, a.x1), (b.x0, b.x1)), (False, (a.y0, a.y1), (b.y0, b.y1))):
            coord = x if vertical else y
            shared = any(abs(coord - la) < EPS and abs(coord - lb) < EPS for la in line_a for lb in line_b)
            if not shared:
                continue
            along = y if vertical else x
            span_a = (a.y0, a.y1) if vertical else (a.x0, a.x1)
            span_b = (b.y0, b.y1) if vertical else (b.x0, b.x1)
            lo, hi = max(span_a[0], span_b[0]), min(span_a[1], span_b[1])
            if along - width / 2 < lo - EPS or along + width / 2 > hi + EPS:
                r.add(
                    (*keys, "at"),
                    f"door between {pair[0]!r} and {pair[1]!r} does not fit in their shared wall ({lo:g}..{hi:g})",
                )
                break
            door = Door((pair[0], pair[1]), (x, y), width, vertical)
            break
        else:
            r.add((*keys, "at"), f"door at {at!r} is not on a wall shared by {pair[0]!r} and {pair[1]!r}")
        if door is not None:
            doors.append(door)
    return doors


def _parse_furniture(r: _Reader, raw: Any, rooms: dict[str, Room]) -> dict[str, Furniture]:
    out: dict[str, Furniture] = {}
    for fid, spec in r.mapping(raw, ("furniture",), "'furniture'").items():
        keys = ("furniture", fid)
        spec = r.mapping(spec, keys, f"furniture {fid!r}", {"rect", "tag", "tag_at"})
        rect = r.rect(spec.get("rect"), (*keys, "rect"), f"furniture {fid!r} rect")
        tag = r.string(spec.get("tag"), (*keys, "tag"), f"furniture {fid!r} tag")
        if rect is None or tag is None:
            continue
        if not any(
            room.rect.contains(rect.x0, rect.y0) and room.rect.contains(rect.x1, rect.y1) for room in rooms.values()
        ):
            r.add((*keys, "rect"), f"furniture {fid!r} does not stand inside one room")
        tag_at = rect.center
        if spec.get("tag_at") is not None:
            nums = r.numbers(spec.get("tag_at"), (*keys, "tag_at"), "tag_at", (2,))
            if nums is not None:
                tag_at = (nums[0], nums[1])
        out[str(fid)] = Furniture(str(fid), rect, tag, tag_at)
    return out


def _parse_objects(r: _Reader, raw: Any) -> dict[str, ObjectKind]:
    out: dict[str, ObjectKind] = {}
    allowed = {"shape", "size", "tag", "label", "graspable", "pushable"}
    for oid, spec in r.mapping(raw, ("objects",), "'objects'").items():
        keys = ("objects", oid)
        spec = r.mapping(spec, keys, f"object {oid!r}", allowed)
        shape = r.string(spec.get("shape"), (*keys, "shape"), f"object {oid!r} shape", "box")
        if shape not in SHAPES:
            r.add((*keys, "shape"), f"object shape must be one of {', '.join(SHAPES)}, got {shape!r}")
            shape = "box"
        size = r.number(spec.get("size"), (*keys, "size"), f"object {oid!r} size", 0.3, positive=True)
        tag = r.string(spec.get("tag"), (*keys, "tag"), f"object {oid!r} tag")
        label = r.string(spec.get("label"), (*keys, "label"), "label", str(oid))
        graspable = r.boolean(spec.get("graspable"), (*keys, "graspable"), "graspable", True)
        pushable = r.boolean(spec.get("pushable"), (*keys, "pushable"), "pushable", True)
        if tag is not None:
            out[str(oid)] = ObjectKind(str(oid), str(shape), size, tag, str(label), graspable, pushable)
    return out


def _parse_situations(r: _Reader, raw: Any, objects: dict[str, ObjectKind]) -> dict[str, tuple[Placement, ...]]:
    out: dict[str, tuple[Placement, ...]] = {}
    for name, spec in r.mapping(raw, ("situations",), "'situations'").items():
        keys = ("situations", name)
        if spec is None:
            spec = []
        if not isinstance(spec, list):
            r.add(keys, f"situation {name!r} must be a list of placements ({{object: ID, at: [x, y]}})")
            continue
        placed: list[Placement] = []
        for i, item in enumerate(spec):
            ik = (*keys, i)
            item = r.mapping(item, ik, "a placement", {"object", "at", "furniture"})
            oid = r.string(item.get("object"), (*ik, "object"), "placement object")
            on = r.string(item.get("furniture"), (*ik, "furniture"), "placement 'furniture'", "") or None
            at = r.numbers(item.get("at"), (*ik, "at"), "placement 'at' ([x, y] or [x, y, theta])", (2, 3))
            if oid is None or at is None:
                continue
            if oid not in objects:
                r.add((*ik, "object"), f"situation {name!r} places unknown object {oid!r}")
                continue
            if any(p.object == oid for p in placed):
                r.add((*ik, "object"), f"situation {name!r} places object {oid!r} twice")
                continue
            placed.append(Placement(oid, at[0], at[1], at[2] if len(at) == 3 else 0.0, on))
        out[str(name)] = tuple(placed)
    return out


def _parse_robot(r: _Reader, raw: Any) -> RobotSpec | None:
    allowed = {
        "start",
        "start_jitter",
        "radius",
        "forward_speed",
        "loaded_speed",
        "turn_speed",
        "motion_noise",
        "reach",
    }
    spec = r.mapping(raw, ("robot",), "'robot'", allowed)
    if raw is None:
        r.add(("robot",), "'robot' is missing (it needs at least a start pose)")
        return None
    start = r.numbers(spec.get("start"), ("robot", "start"), "robot start (x, y, theta)", (3,))
    jitter = (0.1, 0.1, 0.05)
    if spec.get("start_jitter") is not None:
        nums = r.numbers(spec.get("start_jitter"), ("robot", "start_jitter"), "start_jitter (sx, sy, stheta)", (3,))
        if nums is not None:
            if min(nums) < 0:
                r.add(("robot", "start_jitter"), "start_jitter must not be negative")
            else:
                jitter = (nums[0], nums[1], nums[2])

    def num(key: str, default: float, **kw: Any) -> float:
        return r.number(spec.get(key), ("robot", key), f"robot {key}", default, **kw)

    if start is None:
        return None
    return RobotSpec(
        start=(start[0], start[1], start[2]),
        start_jitter=jitter,
        radius=num("radius", 0.2, positive=True),
        forward_speed=num("forward_speed", 0.4, positive=True),
        loaded_speed=num("loaded_speed", 0.25, positive=True),
        turn_speed=num("turn_speed", 1.0, positive=True),
        motion_noise=num("motion_noise", 0.02, minimum=0.0, maximum=0.5),
        reach=num("reach", 0.12, minimum=0.0),
    )


def _parse_laser(r: _Reader, raw: Any) -> LaserSpec:
    spec = r.mapping(raw, ("laser",), "'laser'", {"beams", "fov", "range_max", "noise", "rate"})
    d = LaserSpec()
    return LaserSpec(
        beams=r.integer(spec.get("beams"), ("laser", "beams"), "laser beams", d.beams, 1, MAX_BEAMS),
        fov=r.number(
            spec.get("fov"), ("laser", "fov"), "laser fov (radians)", d.fov, positive=True, maximum=2 * math.pi
        ),
        range_max=r.number(
            spec.get("range_max"), ("laser", "range_max"), "laser range_max", d.range_max, positive=True
        ),
        noise=r.number(spec.get("noise"), ("laser", "noise"), "laser noise", d.noise, minimum=0.0),
        rate=r.number(spec.get("rate"), ("laser", "rate"), "laser rate", d.rate, positive=True),
    )


def _parse_rfid(r: _Reader, raw: Any) -> RfidSpec:
    spec = r.mapping(
        raw,
        ("rfid",),
        "'rfid'",
        {"range", "full_strength_range", "min_strength", "miss_probability", "rate", "bearing_noise"},
    )
    d = RfidSpec()
    rng = r.number(spec.get("range"), ("rfid", "range"), "rfid range", d.range, positive=True)
    full = r.number(
        spec.get("full_strength_range"),
        ("rfid", "full_strength_range"),
        "rfid full_strength_range",
        min(d.full_strength_range, rng),
        minimum=0.0,
    )
    if full > rng:
        r.add(("rfid", "full_strength_range"), f"full_strength_range ({full:g}) must not exceed range ({rng:g})")
        full = rng
    return RfidSpec(
        range=rng,
        full_strength_range=full,
        min_strength=r.number(
            spec.get("min_strength"),
            ("rfid", "min_strength"),
            "rfid min_strength",
            d.min_strength,
            minimum=0.0,
            maximum=1.0,
        ),
        miss_probability=r.number(
            spec.get("miss_probability"),
            ("rfid", "miss_probability"),
            "rfid miss_probability",
            d.miss_probability,
            minimum=0.0,
            maximum=0.99,
        ),
        rate=r.number(spec.get("rate"), ("rfid", "rate"), "rfid rate", d.rate, positive=True),
        bearing_noise=None
        if spec.get("bearing_noise") is None
        else r.number(
            spec.get("bearing_noise"), ("rfid", "bearing_noise"), "rfid bearing_noise", 0.0, minimum=0.0, maximum=1.0
        ),
    )


def _check_rate(r: _Reader, keys: tuple[Any, ...], what: str, rate: float, physics: float) -> None:
    steps = physics / rate
    if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
        r.add(keys, f"{what} ({rate:g} Hz) must divide the physics rate ({physics:g} Hz) into whole steps")


def _check_layout(r: _Reader, world: World) -> None:
    """Cross-checks: unique tags, furniture clear of doorways, placements and start on free floor."""
    owners: dict[str, tuple[Any, ...]] = {}
    things: list[tuple[str, tuple[Any, ...]]] = [(room.tag, ("rooms", room.id, "tag")) for room in world.rooms.values()]
    things += [(f.tag, ("furniture", f.id, "tag")) for f in world.furniture.values()]
    things += [(o.tag, ("objects", o.id, "tag")) for o in world.objects.values()]
    for tag, keys in things:
        if tag in owners:
            r.add(keys, f"tag {tag!r} is already carried by {owners[tag][0]} {owners[tag][1]!r}")
        else:
            owners[tag] = keys
    for door in world.doors:
        for f in world.furniture.values():
            if f.rect.distance(*door.center) < door.width / 2 + world.robot.radius:
                r.add(
                    ("furniture", f.id, "rect"),
                    f"furniture {f.id!r} blocks the door between {door.rooms[0]!r} and {door.rooms[1]!r}",
                )

    def free(x: float, y: float, radius: float) -> str | None:
        room = world.room_at(x, y)
        if room is None:
            return "is outside every room"
        walls = world.walls()
        if len(walls) and float(point_segment_distance(np.array([[x, y]]), walls).min()) < radius - 1e-6:
            return "overlaps a wall"
        for f in world.furniture.values():
            if f.rect.distance(x, y) < radius - 1e-6:
                return f"overlaps furniture {f.id!r}"
        return None

    sx, sy, _ = world.robot.start
    problem = free(sx, sy, world.robot.radius)
    if problem:
        r.add(("robot", "start"), f"robot start {problem}")
    for name, placed in world.situations.items():
        for i, p in enumerate(placed):
            radius = world.objects[p.object].radius
            problem = free(p.x, p.y, radius) if p.on is None else _on_furniture(world, p, radius)
            if problem is None and math.hypot(p.x - sx, p.y - sy) < radius + world.robot.radius:
                problem = "overlaps the robot's start"
            for q in placed[:i]:
                if problem is None and math.hypot(p.x - q.x, p.y - q.y) < radius + world.objects[q.object].radius:
                    problem = f"overlaps object {q.object!r}"
            if problem:
                r.add(("situations", name, i, "at"), f"object {p.object!r} in situation {name!r} {problem}")
    if world.room_at(*world.task.spot) is None:
        r.add(("task", "spot"), "task spot is outside every room")


def _on_furniture(world: World, p: Placement, radius: float) -> str | None:
    """What is wrong with an object standing on a piece of furniture: the piece unknown,
    the object not on its top, or too far from every edge for a gripper on the floor
    (the robot's bumper at the edge, the object's centre within ``radius + reach / 2``)."""
    assert p.on is not None
    piece = world.furniture.get(p.on)
    if piece is None:
        return f"stands on unknown furniture {p.on!r}"
    if not piece.rect.contains(p.x, p.y):
        return f"is not on furniture {p.on!r}'s top"
    reach = radius + world.robot.reach / 2
    if piece.rect.edge_distance(p.x, p.y) > reach:
        return f"stands more than {reach:g} m from every edge of {p.on!r}: no gripper on the floor reaches it"
    return None


def _delivery(
    r: _Reader, fields_: dict[str, Any], keys: tuple[Any, ...], what: str, places: set[str], required: bool
) -> tuple[str | None, float | None]:
    """A ``deliver_to`` (a room or a piece of furniture of the world) and its ``radius``
    (how near the furniture the object must lie), both checked at their lines."""
    deliver_to = r.string(
        fields_.get("deliver_to"), (*keys, "deliver_to"), f"{what} deliver_to", None if required else ""
    )
    if deliver_to and places and deliver_to not in places:
        r.add((*keys, "deliver_to"), f"{what} delivers to {deliver_to!r}, neither a room nor a piece of furniture")
    radius = fields_.get("radius")
    if radius is not None:
        radius = r.number(radius, (*keys, "radius"), f"{what} radius", DELIVERY_RADIUS, positive=True)
    return deliver_to or None, radius


def _parse_scripts(r: _Reader, raw: Any, places: set[str], situations: dict[str, Any]) -> dict[str, ScriptSpec]:
    """The ``scripts`` block: per tutor script, its default ``situation``, the room or piece
    of furniture it delivers to (``deliver_to``) and that delivery's ``radius``, all
    optional, all checked against the world."""
    out: dict[str, ScriptSpec] = {}
    for name, spec in r.mapping(raw, ("scripts",), "'scripts'").items():
        keys = ("scripts", name)
        if name not in SCRIPT_NAMES:
            r.add(keys, f"unknown script {name!r} (known: {', '.join(SCRIPT_NAMES)})")
            continue
        fields_ = r.mapping(spec, keys, f"script {name!r}", {"situation", "deliver_to", "radius"})
        situation = r.string(fields_.get("situation"), (*keys, "situation"), "script situation", "") or None
        if situation is not None and situation not in situations:
            r.add((*keys, "situation"), f"script {name!r} names unknown situation {situation!r}")
        deliver_to, radius = _delivery(r, fields_, keys, f"script {name!r}", places, required=False)
        out[str(name)] = ScriptSpec(situation, deliver_to, radius)
    return out


def world_from_document(doc: YamlDocument, ontology_check: Callable[[str], set[str]] | None = None) -> World:
    """Validate a parsed world document and build the World (every problem reported at once)."""
    r = _Reader(doc)
    data = doc.data
    if not isinstance(data, dict):
        raise SemnetError("not a world file: expected a mapping with 'rooms', 'robot', 'task'", doc.path, doc.line())
    for path, line in doc.duplicates:
        r.problems.add(line, f"duplicate key {path[-1]!r}")
    for key in data:
        if key not in TOP_KEYS:
            r.add((key,), f"unknown key {key!r} (known: {', '.join(sorted(TOP_KEYS))})")
    version = data.get("semnet")
    if version != WORLD_VERSION:
        r.add(("semnet",), f"'semnet' must be the format version {WORLD_VERSION}, got {version!r}")
    if data.get("kind") != "world":
        r.add(("kind",), f"'kind' must be 'world', got {data.get('kind')!r}")
    name = r.string(data.get("name"), ("name",), "'name'", Path(doc.path).stem)
    for section in ("rooms", "doors", "furniture", "objects", "situations"):
        if isinstance(data.get(section), (dict, list)) and len(data[section]) > MAX_ITEMS:
            r.add((section,), f"'{section}' lists {len(data[section])} items, more than the {MAX_ITEMS} allowed")
            r.problems.raise_if_any()
    rooms = _parse_rooms(r, data.get("rooms"))
    doors = _parse_doors(r, data.get("doors"), rooms)
    furniture = _parse_furniture(r, data.get("furniture"), rooms)
    objects = _parse_objects(r, data.get("objects"))
    situations = _parse_situations(r, data.get("situations"), objects)
    robot = _parse_robot(r, data.get("robot"))
    laser = _parse_laser(r, data.get("laser"))
    rfid = _parse_rfid(r, data.get("rfid"))
    physics = r.mapping(data.get("physics"), ("physics",), "'physics'", {"rate", "control_rate"})
    physics_rate = r.number(
        physics.get("rate"), ("physics", "rate"), "physics rate", 20.0, positive=True, maximum=MAX_PHYSICS_RATE
    )
    control_rate = r.number(
        physics.get("control_rate"), ("physics", "control_rate"), "control rate", 10.0, positive=True
    )
    _check_rate(r, ("physics", "control_rate"), "control rate", control_rate, physics_rate)
    _check_rate(r, ("laser", "rate"), "laser rate", laser.rate, physics_rate)
    _check_rate(r, ("rfid", "rate"), "rfid rate", rfid.rate, physics_rate)
    task_raw = r.mapping(data.get("task"), ("task",), "'task'", {"deliver_to", "spot", "radius"})
    places = set(rooms) | set(furniture)
    deliver_to, radius = _delivery(r, task_raw, ("task",), "task", places if rooms else set(), required=True)
    spot = r.numbers(task_raw.get("spot"), ("task", "spot"), "task spot", (2,))
    ontology = r.string(data.get("ontology"), ("ontology",), "'ontology'", "") or None
    scripts = _parse_scripts(r, data.get("scripts"), places if rooms else set(), situations)
    if robot is None or deliver_to is None or spot is None or deliver_to not in places:
        r.problems.raise_if_any()
        raise SemnetError("incomplete world", doc.path)  # unreachable: each None above added a problem
    world = World(
        name=str(name),
        source=doc.path,
        rooms=rooms,
        doors=doors,
        furniture=furniture,
        objects=objects,
        situations=situations,
        robot=robot,
        laser=laser,
        rfid=rfid,
        task=TaskSpec(deliver_to, (spot[0], spot[1]), DELIVERY_RADIUS if radius is None else radius),
        physics_rate=physics_rate,
        control_rate=control_rate,
        ontology=ontology,
        scripts=scripts,
    )
    _check_layout(r, world)
    known: set[str] | None = None
    if ontology_check is not None and ontology is not None:
        try:
            known = ontology_check(ontology)
        except SemnetError as exc:
            r.add(("ontology",), f"cannot use ontology {ontology!r}: {exc.render()}")
    if known is not None:
        for tag, keys in (
            [(room.tag, ("rooms", room.id, "tag")) for room in rooms.values()]
            + [(f.tag, ("furniture", f.id, "tag")) for f in furniture.values()]
            + [(o.tag, ("objects", o.id, "tag")) for o in objects.values()]
        ):
            if tag not in known:
                r.add(keys, f"tag {tag!r} is not in the tag database of ontology {ontology!r}")
    r.problems.raise_if_any()
    return world


def load_world(path: str | Path, ontology_tags: Callable[[Path], set[str]] | None = None) -> World:
    """Load and validate a world file.

    When the world names an ``ontology`` (a path relative to the world file) and
    ``ontology_tags`` is given (it reads an ontology file's tag database: ontologies are the
    learner's, so the caller supplies the reading), every tag of the world must be in that
    database, so a simulated log never carries a tag the learner cannot map.
    """
    return world_from_file(load_yaml(path), ontology_tags)


def world_from_file(doc: YamlDocument, ontology_tags: Callable[[Path], set[str]] | None = None) -> World:
    """:func:`load_world` on a file already read (once, so that a pipe can be given too)."""
    if ontology_tags is None:
        return world_from_document(doc)
    base = Path(doc.path).parent

    def tags_of(rel: str) -> set[str]:
        return ontology_tags(base / rel)

    return world_from_document(doc, tags_of)


def world_from_text(text: str, source: str = "<string>") -> World:
    """Parse and validate world YAML text (tests, generated worlds); no ontology check."""
    return world_from_document(parse_yaml(text, source))
