"""``semnet simulate``: a kinematic 2-D apartment robot, its sensors, and scripted tutors.

The robot is a differential-drive disc moved by the exact unicycle arc of its commanded
linear and angular velocity at the physics rate (20 Hz by default). A step that would make
the robot, or the object in its gripper, overlap a wall, a piece of furniture or an object
that cannot be pushed aside is not taken: collisions stop motion, and because every step
is at most a few centimetres nothing ever jumps. A free pushable object in the way is
pushed along. The gripper grasps the nearest graspable object within reach in front of the
bumper and holds it rigidly where it was when the gripper closed (no snapping).

Sensors, each at its own rate (10 Hz by default):

- a laser scanner, ray-cast (vectorised over beams x segments) against walls, furniture
  outlines, boxes (squares) and balls (discs), with Gaussian range noise;
- an RFID reader: point tags within ``range`` are read, each missed independently with
  ``miss_probability``; strength is 1 near the antenna and falls linearly to
  ``min_strength`` at the edge of the range; room tags are area tags (see world.py);
- the pose (ground truth, for plots and checks).

Tele-operation commands use a small discrete action set (:data:`ACTIONS`), which is what
the low-level learner (PSL) learns over; each action has canonical velocities
(:meth:`Simulation.command`), and the scripted tutors only ever send those, except that
``forward`` carries a small steering correction like a joystick held slightly sideways.

Scripts (``--script``): ``explore`` tours every room in depth-first order over the room
graph (the history; by default in the situation ``no-object``); ``moving-object`` drives to
the situation's object, grasps it and pushes it into the task's room (by default in the
situation ``blue-box``, the demonstration). ``--situation`` picks any situation of the
world file for either script (``red-ball``, ``red-box``, ``blue-ball``, ``red-only``,
``ball-only``, ``no-object``, ``blue-box`` in the demo world); with no object placed the
tutor drives the same route through the task's spot without grasping. ``fetch-ball`` is the
demo world's second behaviour: the same kind of plan, but the object is delivered to the
kitchen (:data:`SCRIPT_GOALS`), by default in the situation ``ball-in-bed-room``.

Randomness (start pose, wheel slip, laser noise, missed reads) comes from independent
streams of ``numpy.random.default_rng`` seeded from ``--seed``: the same seed gives a
byte-identical log.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import NS_PER_S, LogWriter
from semnet_cli.sim.world import Door, Placement, World, load_world, point_segment_distance

#: The tele-operation actions (the ``action`` field of ``/cmd``), in a fixed order.
ACTIONS: tuple[str, ...] = ("forward", "left", "right", "stop", "grasp", "release", "forward_left", "forward_right")
#: The scripts ``semnet simulate --script`` knows, with their default situation.
SCRIPTS: dict[str, str] = {"explore": "no-object", "moving-object": "blue-box", "fetch-ball": "ball-in-bed-room"}
#: Where a script delivers the object (None: the world's ``task.deliver_to``).
SCRIPT_GOALS: dict[str, str | None] = {"explore": None, "moving-object": None, "fetch-ball": "kitchen"}
#: Angular speed of ``forward_left`` / ``forward_right``, as a fraction of the turn speed.
STEER_FRACTION = 0.3
GRIPPER_STATES = ("open", "closed")
FOXGLOVE_SCAN_TOPIC = "/scan/foxglove"
FRAME_ID = "world"

FOXGLOVE_LASER_SCAN_SCHEMA: dict[str, Any] = {
    "title": "foxglove.LaserScan",
    "description": "A single scan from a planar laser range-finder",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "title": "time",
            "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
            },
        },
        "frame_id": {"type": "string"},
        "pose": {
            "type": "object",
            "title": "foxglove.Pose",
            "properties": {
                "position": {
                    "type": "object",
                    "title": "foxglove.Vector3",
                    "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
                },
                "orientation": {
                    "type": "object",
                    "title": "foxglove.Quaternion",
                    "properties": {
                        "x": {"type": "number"},
                        "y": {"type": "number"},
                        "z": {"type": "number"},
                        "w": {"type": "number"},
                    },
                },
            },
        },
        "start_angle": {"type": "number"},
        "end_angle": {"type": "number"},
        "ranges": {"type": "array", "items": {"type": "number"}},
        "intensities": {"type": "array", "items": {"type": "number"}},
    },
}

#: Laser return intensity by kind of surface (0 means no return within range_max).
INTENSITY = {"wall": 1.0, "furniture": 2.0, "object": 3.0}
_KIND_CODE = {"wall": 0, "furniture": 1, "object": 2}


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# ------------------------------------------------------------------------------ ray casting
def cast_rays(
    origin: tuple[float, float],
    angles: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray,
    range_max: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Distances along rays from ``origin`` at world ``angles`` to the nearest hit.

    ``segments`` is (M, 4) [xa, ya, xb, yb], ``circles`` (K, 3) [x, y, r]. Returns the
    ranges (range_max where nothing is hit within range) and, per ray, the index of what was
    hit: 0..M-1 a segment, M..M+K-1 a circle, -1 nothing. Fully vectorised: one (N, M) and
    one (N, K) array operation, no Python loop over beams.
    """
    ox, oy = origin
    dx = np.cos(angles)[:, None]
    dy = np.sin(angles)[:, None]
    n = angles.shape[0]
    best = np.full(n, np.inf)
    which = np.full(n, -1, dtype=np.int64)
    if segments.shape[0]:
        ax, ay = segments[None, :, 0], segments[None, :, 1]
        ex, ey = segments[None, :, 2] - ax, segments[None, :, 3] - ay
        wx, wy = ax - ox, ay - oy
        denom = dx * ey - dy * ex  # cross(d, e)
        ok = np.abs(denom) > 1e-12
        safe = np.where(ok, denom, 1.0)
        t = (wx * ey - wy * ex) / safe  # cross(w, e) / cross(d, e)
        u = (wx * dy - wy * dx) / safe  # cross(w, d) / cross(d, e)
        hit = ok & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
        t = np.where(hit, t, np.inf)
        idx = np.argmin(t, axis=1)
        tmin = t[np.arange(n), idx]
        better = tmin < best
        best = np.where(better, tmin, best)
        which = np.where(better, idx, which)
    if circles.shape[0]:
        cx, cy, r = circles[None, :, 0], circles[None, :, 1], circles[None, :, 2]
        fx, fy = ox - cx, oy - cy
        b = dx * fx + dy * fy
        c = fx * fx + fy * fy - r * r
        disc = b * b - c
        root = np.sqrt(np.where(disc >= 0, disc, 0.0))
        t_near = -b - root
        t_far = -b + root
        t = np.where(t_near >= 0, t_near, t_far)  # origin inside a disc: its exit point
        t = np.where((disc >= 0) & (t >= 0), t, np.inf)
        idx = np.argmin(t, axis=1)
        tmin = t[np.arange(n), idx]
        better = tmin < best
        best = np.where(better, tmin, best)
        which = np.where(better, segments.shape[0] + idx, which)
    miss = best > range_max
    return np.where(miss, range_max, best), np.where(miss, -1, which)


# --------------------------------------------------------------------------------- messages
@dataclass(frozen=True)
class Command:
    """One tele-operation command (the ``/cmd`` message)."""

    linear: float = 0.0
    angular: float = 0.0
    gripper: str = "open"
    action: str = "stop"

    def to_msg(self) -> dict[str, Any]:
        return {
            "linear": round(self.linear, 4),
            "angular": round(self.angular, 4),
            "gripper": self.gripper,
            "action": self.action,
        }


@dataclass(frozen=True)
class Pose:
    """The robot's ground-truth pose and the room it is in."""

    x: float
    y: float
    theta: float
    room: str | None

    def to_msg(self) -> dict[str, Any]:
        msg: dict[str, Any] = {"x": round(self.x, 4), "y": round(self.y, 4), "theta": round(self.theta, 4)}
        if self.room is not None:
            msg["room"] = self.room
        return msg


@dataclass(frozen=True)
class ScanReading:
    """One laser scan, taken at ``t_ns`` from ``pose``."""

    t_ns: int
    pose: Pose
    ranges: np.ndarray
    intensities: np.ndarray
    angle_min: float
    angle_increment: float
    range_max: float

    def to_msg(self) -> dict[str, Any]:
        """docs/model.md §8's ``/scan`` message."""
        return {
            "ranges": [round(float(v), 3) for v in self.ranges],
            "angle_min": round(self.angle_min, 6),
            "angle_increment": round(self.angle_increment, 6),
            "range_max": self.range_max,
        }

    def to_foxglove(self) -> dict[str, Any]:
        """The same scan as a ``foxglove.LaserScan`` placed at the robot's pose in the world frame."""
        half = self.pose.theta / 2.0
        n = len(self.ranges)
        return {
            "timestamp": {"sec": self.t_ns // NS_PER_S, "nsec": self.t_ns % NS_PER_S},
            "frame_id": FRAME_ID,
            "pose": {
                "position": {"x": round(self.pose.x, 4), "y": round(self.pose.y, 4), "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": round(math.sin(half), 6), "w": round(math.cos(half), 6)},
            },
            "start_angle": round(self.angle_min, 6),
            "end_angle": round(self.angle_min + self.angle_increment * (n - 1), 6),
            "ranges": [round(float(v), 3) for v in self.ranges],
            "intensities": [float(v) for v in self.intensities],
        }


@dataclass(frozen=True)
class RfidReading:
    """One reader scan: the tags read (sorted) and their strengths."""

    t_ns: int
    tags: tuple[str, ...]
    strength: tuple[float, ...]

    def to_msg(self) -> dict[str, Any]:
        return {"tags": list(self.tags), "strength": list(self.strength)}


@dataclass
class Observation:
    """What the robot's sensors produced during one control period (or at reset)."""

    t_ns: int
    pose: Pose
    scans: list[ScanReading]
    rfid: list[RfidReading]
    gripper: str
    holding: str | None

    @property
    def t(self) -> float:
        return self.t_ns / NS_PER_S

    @property
    def tags(self) -> set[str]:
        """Every tag read during the period."""
        return {tag for reading in self.rfid for tag in reading.tags}

    def messages(self, foxglove: bool = True) -> list[tuple[str, int, dict[str, Any]]]:
        """The raw-log messages (topic, t_ns, body) of this period, in time order."""
        out: list[tuple[str, int, dict[str, Any]]] = []
        for r in self.rfid:
            out.append(("/rfid", r.t_ns, r.to_msg()))
        for s in self.scans:
            out.append(("/scan", s.t_ns, s.to_msg()))
            if foxglove:
                out.append((FOXGLOVE_SCAN_TOPIC, s.t_ns, s.to_foxglove()))
        out.append(("/pose", self.t_ns, self.pose.to_msg()))
        out.sort(key=lambda m: m[1])
        return out


@dataclass
class _Body:
    """A movable object in the simulation."""

    kind: str
    x: float
    y: float
    theta: float
    radius: float
    shape: str
    graspable: bool
    pushable: bool


# ------------------------------------------------------------------------------- simulation
class Simulation:
    """The steppable simulator: ``reset(seed)``, then ``step(command)`` per control period.

    An external controller (the tutor scripts here, PSL's closed loop later) reads the
    :class:`Observation` and answers with a command; ``task_succeeded`` says whether the
    situation's first object is inside the task's room.
    """

    def __init__(
        self, world: World, situation: str = "no-object", seed: int = 0, deliver_to: str | None = None
    ) -> None:
        if situation not in world.situations:
            known = ", ".join(sorted(world.situations)) or "none"
            raise SemnetError(f"unknown situation {situation!r} (the world has: {known})", world.source)
        if deliver_to is not None and deliver_to not in world.rooms:
            raise SemnetError(
                f"no room {deliver_to!r} to deliver to (rooms: {', '.join(sorted(world.rooms))})", world.source
            )
        self.world = world
        self.situation = situation
        self.deliver_to = deliver_to or world.task.deliver_to
        self.physics_dt = 1.0 / world.physics_rate
        self.physics_dt_ns = round(NS_PER_S / world.physics_rate)
        self.substeps = round(world.physics_rate / world.control_rate)
        self.laser_every = round(world.physics_rate / world.laser.rate)
        self.rfid_every = round(world.physics_rate / world.rfid.rate)
        self._static = np.concatenate([world.walls(), world.furniture_segments()])
        self._static_kind = np.array([0] * len(world.walls()) + [1] * len(world.furniture_segments()), dtype=np.int64)
        rel = world.laser.angle_min + world.laser.angle_increment * np.arange(world.laser.beams)
        self._beam_angles = rel
        self.reset(seed)

    # -------------------------------------------------------------------------- state
    def reset(self, seed: int | None = None) -> Observation:
        """Put the robot at its (jittered) start and the situation's objects in place."""
        if seed is not None:
            self.seed = int(seed)
        streams = np.random.SeedSequence(self.seed).spawn(4)
        start_rng, self._motion_rng, self._laser_rng, self._rfid_rng = (np.random.default_rng(s) for s in streams)
        spec = self.world.robot
        x0, y0, th0 = spec.start
        sx, sy, sth = spec.start_jitter
        for _ in range(100):  # redraw a jittered start that would overlap something
            x = x0 + sx * float(start_rng.standard_normal())
            y = y0 + sy * float(start_rng.standard_normal())
            th = wrap_angle(th0 + sth * float(start_rng.standard_normal()))
            if not self._blocked_static(x, y, spec.radius):
                break
        else:
            x, y, th = x0, y0, th0
        self.x, self.y, self.theta = x, y, th
        self.bodies: list[_Body] = []
        for p in self.world.situations[self.situation]:
            kind = self.world.objects[p.object]
            self.bodies.append(
                _Body(p.object, p.x, p.y, p.theta, kind.radius, kind.shape, kind.graspable, kind.pushable)
            )
        self.gripper = "open"
        self.held: int | None = None
        self._held_offset = (0.0, 0.0, 0.0)
        self.step_count = 0
        self.t_ns = 0
        self.distance = 0.0
        self.blocked_steps = 0
        return Observation(0, self.pose(), [self._scan()], [self._read_rfid()], self.gripper, self.holding)

    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.theta, self.world.room_at(self.x, self.y))

    @property
    def holding(self) -> str | None:
        return self.bodies[self.held].kind if self.held is not None else None

    @property
    def control_period_ns(self) -> int:
        return self.physics_dt_ns * self.substeps

    def object_pose(self, kind: str) -> tuple[float, float, float]:
        """Where an object of the situation is now."""
        for b in self.bodies:
            if b.kind == kind:
                return (b.x, b.y, b.theta)
        raise KeyError(kind)

    def task_succeeded(self) -> bool:
        """The situation's first object lies wholly inside the delivery room (``deliver_to``:
        the world's task room for Moving Object, the kitchen for fetch-ball)."""
        if not self.bodies:
            return False
        b = self.bodies[0]
        return self.world.rooms[self.deliver_to].rect.contains(b.x, b.y, margin=b.radius)

    # -------------------------------------------------------------------------- commands
    def command(self, action: str) -> Command:
        """The canonical command of a discrete action (what PSL's actions execute as)."""
        spec = self.world.robot
        if action == "forward":
            return Command(
                spec.loaded_speed if self.held is not None else spec.forward_speed, 0.0, self.gripper, action
            )
        if action == "left":
            return Command(0.0, spec.turn_speed, self.gripper, action)
        if action == "right":
            return Command(0.0, -spec.turn_speed, self.gripper, action)
        if action in ("forward_left", "forward_right"):
            sign = 1.0 if action == "forward_left" else -1.0
            speed = spec.loaded_speed if self.held is not None else spec.forward_speed
            return Command(speed, sign * STEER_FRACTION * spec.turn_speed, self.gripper, action)
        if action == "stop":
            return Command(0.0, 0.0, self.gripper, action)
        if action == "grasp":
            return Command(0.0, 0.0, "closed", action)
        if action == "release":
            return Command(0.0, 0.0, "open", action)
        raise SemnetError(f"unknown action {action!r} (known: {', '.join(ACTIONS)})")

    def _coerce(self, command: Command | Mapping[str, Any] | str) -> Command:
        if isinstance(command, Command):
            cmd = command
        elif isinstance(command, str):
            cmd = self.command(command)
        else:
            action = command.get("action", "stop")
            if not isinstance(action, str):
                raise SemnetError(f"action must be one of {', '.join(ACTIONS)}, got {action!r}")
            base = self.command(action)  # raises on an unknown action
            gripper = command.get("gripper", base.gripper)
            if gripper not in GRIPPER_STATES:
                raise SemnetError(f"gripper must be 'open' or 'closed', got {gripper!r}")
            cmd = Command(
                float(command.get("linear", base.linear)),
                float(command.get("angular", base.angular)),
                gripper,
                str(action),
            )
        spec = self.world.robot
        vmax = max(spec.forward_speed, spec.loaded_speed)
        return Command(
            float(np.clip(cmd.linear, -vmax, vmax)),
            float(np.clip(cmd.angular, -spec.turn_speed, spec.turn_speed)),
            cmd.gripper,
            cmd.action,
        )

    def step(self, command: Command | Mapping[str, Any] | str) -> Observation:
        """Apply a command for one control period; return what the sensors produced in it."""
        cmd = self._coerce(command)
        if cmd.gripper != self.gripper:
            self._set_gripper(cmd.gripper)
        scans: list[ScanReading] = []
        reads: list[RfidReading] = []
        for _ in range(self.substeps):
            self._physics(cmd.linear, cmd.angular)
            self.step_count += 1
            self.t_ns = self.step_count * self.physics_dt_ns
            if self.step_count % self.laser_every == 0:
                scans.append(self._scan())
            if self.step_count % self.rfid_every == 0:
                reads.append(self._read_rfid())
        return Observation(self.t_ns, self.pose(), scans, reads, self.gripper, self.holding)

    # -------------------------------------------------------------------------- physics
    def _blocked_static(self, x: float, y: float, radius: float) -> bool:
        if self._static.shape[0] and float(point_segment_distance(np.array([[x, y]]), self._static).min()) < radius:
            return True
        return any(f.rect.contains(x, y) for f in self.world.furniture.values())

    def _held_pose(self, x: float, y: float, th: float) -> tuple[float, float, float]:
        dx, dy, dth = self._held_offset
        c, s = math.cos(th), math.sin(th)
        return (x + c * dx - s * dy, y + s * dx + c * dy, wrap_angle(th + dth))

    def _physics(self, v: float, w: float) -> None:
        if v == 0.0 and w == 0.0:
            return
        spec = self.world.robot
        if spec.motion_noise > 0:
            noise = self._motion_rng.standard_normal(2) * spec.motion_noise
            v *= 1.0 + float(noise[0])
            w *= 1.0 + float(noise[1])
        dt = self.physics_dt
        th = self.theta
        if abs(w) > 1e-9:
            nx = self.x + v / w * (math.sin(th + w * dt) - math.sin(th))
            ny = self.y - v / w * (math.cos(th + w * dt) - math.cos(th))
        else:
            nx = self.x + v * dt * math.cos(th)
            ny = self.y + v * dt * math.sin(th)
        nth = wrap_angle(th + w * dt)
        movers: list[tuple[float, float, float]] = [(nx, ny, spec.radius)]
        held_pose = None
        if self.held is not None:
            held_pose = self._held_pose(nx, ny, nth)
            movers.append((held_pose[0], held_pose[1], self.bodies[self.held].radius))
        if any(self._blocked_static(mx, my, mr) for mx, my, mr in movers):
            self.blocked_steps += 1
            return
        pushes: dict[int, tuple[float, float]] = {}
        for j, body in enumerate(self.bodies):
            if j == self.held:
                continue
            px, py = body.x, body.y
            for mx, my, mr in movers:
                gap = math.hypot(px - mx, py - my)
                need = mr + body.radius
                if gap < need:
                    if not body.pushable:
                        self.blocked_steps += 1
                        return
                    ux, uy = ((px - mx) / gap, (py - my) / gap) if gap > 1e-9 else (math.cos(nth), math.sin(nth))
                    px, py = mx + ux * (need + 1e-4), my + uy * (need + 1e-4)
            if (px, py) != (body.x, body.y):
                if self._blocked_static(px, py, body.radius):
                    self.blocked_steps += 1
                    return
                for k, other in enumerate(self.bodies):
                    if k != j and math.hypot(px - other.x, py - other.y) < body.radius + other.radius:
                        self.blocked_steps += 1
                        return
                pushes[j] = (px, py)
        self.distance += math.hypot(nx - self.x, ny - self.y)
        self.x, self.y, self.theta = nx, ny, nth
        if held_pose is not None and self.held is not None:
            body = self.bodies[self.held]
            body.x, body.y, body.theta = held_pose
        for j, (px, py) in pushes.items():
            self.bodies[j].x, self.bodies[j].y = px, py

    def _set_gripper(self, state: str) -> None:
        self.gripper = state
        if state == "open":
            self.held = None
            return
        spec = self.world.robot
        best: tuple[float, int] | None = None
        for j, body in enumerate(self.bodies):
            if not body.graspable:
                continue
            d = math.hypot(body.x - self.x, body.y - self.y)
            bearing = wrap_angle(math.atan2(body.y - self.y, body.x - self.x) - self.theta)
            if d <= spec.radius + body.radius + spec.reach and abs(bearing) <= 0.6 and (best is None or d < best[0]):
                best = (d, j)
        if best is None:
            return
        j = best[1]
        body = self.bodies[j]
        c, s = math.cos(self.theta), math.sin(self.theta)
        dx, dy = body.x - self.x, body.y - self.y
        self.held = j
        self._held_offset = (c * dx + s * dy, -s * dx + c * dy, wrap_angle(body.theta - self.theta))

    # -------------------------------------------------------------------------- sensors
    def _object_geometry(self) -> tuple[np.ndarray, np.ndarray]:
        segs: list[np.ndarray] = []
        circles: list[list[float]] = []
        for b in self.bodies:
            if b.shape == "ball":
                circles.append([b.x, b.y, b.radius])
                continue
            h = b.radius
            c, s = math.cos(b.theta), math.sin(b.theta)
            corners = np.array(
                [[b.x + c * px - s * py, b.y + s * px + c * py] for px, py in ((h, h), (-h, h), (-h, -h), (h, -h))]
            )
            segs.append(np.hstack([corners, np.roll(corners, -1, axis=0)]))
        seg_arr = np.concatenate(segs) if segs else np.zeros((0, 4))
        return seg_arr, np.array(circles, dtype=float).reshape(-1, 3)

    def _scan(self) -> ScanReading:
        laser = self.world.laser
        obj_segs, circles = self._object_geometry()
        segments = np.concatenate([self._static, obj_segs])
        kinds = np.concatenate([self._static_kind, np.full(len(obj_segs), 2, dtype=np.int64)])
        ranges, which = cast_rays((self.x, self.y), self.theta + self._beam_angles, segments, circles, laser.range_max)
        hit = which >= 0
        if laser.noise > 0:
            ranges = np.where(hit, ranges + laser.noise * self._laser_rng.standard_normal(ranges.shape), ranges)
        ranges = np.clip(ranges, 0.0, laser.range_max)
        kind_of = np.where(
            which < len(segments), kinds[np.clip(which, 0, max(len(segments) - 1, 0))] if len(segments) else 2, 2
        )
        intensity_by_code = np.array([INTENSITY["wall"], INTENSITY["furniture"], INTENSITY["object"]])
        intensities = np.where(hit, intensity_by_code[kind_of], 0.0)
        return ScanReading(
            self.t_ns, self.pose(), ranges, intensities, laser.angle_min, laser.angle_increment, laser.range_max
        )

    def _read_rfid(self) -> RfidReading:
        rfid = self.world.rfid
        candidates: list[tuple[str, float]] = []
        room = self.world.room_at(self.x, self.y)
        for r in self.world.rooms.values():
            if r.id == room:
                candidates.append((r.tag, 0.0))
        for f in self.world.furniture.values():
            candidates.append((f.tag, math.hypot(f.tag_at[0] - self.x, f.tag_at[1] - self.y)))
        for b in self.bodies:
            candidates.append((self.world.objects[b.kind].tag, math.hypot(b.x - self.x, b.y - self.y)))
        read: list[tuple[str, float]] = []
        for tag, d in candidates:
            if d > rfid.range:
                continue
            if float(self._rfid_rng.random()) < rfid.miss_probability:
                continue
            read.append((tag, round(rfid.strength(d), 3)))
        read.sort()
        return RfidReading(self.t_ns, tuple(t for t, _ in read), tuple(s for _, s in read))


# ------------------------------------------------------------------------------------ tutors
@dataclass(frozen=True)
class Step:
    """One step of a tutor's plan: ``goto``/``face``/``close_in`` a point, ``grasp``, ``release``, ``wait``.

    ``close_in`` drives straight at the point until the robot's centre is ``stop_at`` metres
    from it, as a tutor inches up to an object; ``wait`` stops for ``seconds``.
    """

    kind: str
    x: float = 0.0
    y: float = 0.0
    seconds: float = 0.0
    stop_at: float = 0.0
    note: str = ""


DOOR_CLEARANCE = 0.8  #: how far before and after a doorway the tutor lines up (metres)


def _door_points(door: Door, room_from: str, world: World) -> list[Step]:
    room = world.rooms[room_from]
    nx, ny = door.normal_from(room)
    cx, cy = door.center
    return [
        Step(
            "goto",
            cx - nx * DOOR_CLEARANCE,
            cy - ny * DOOR_CLEARANCE,
            note=f"line up with the door to {_other(door, room_from)}",
        ),
        Step(
            "goto",
            cx + nx * DOOR_CLEARANCE,
            cy + ny * DOOR_CLEARANCE,
            note=f"through the door into {_other(door, room_from)}",
        ),
    ]


def _other(door: Door, room: str) -> str:
    return door.rooms[1] if door.rooms[0] == room else door.rooms[0]


def _route(world: World, start_room: str, goal_room: str, visit_centres: bool) -> list[Step]:
    """Waypoints from inside ``start_room`` to inside ``goal_room`` along the room graph.

    The tutor lines up before each doorway and drives straight through it; with
    ``visit_centres`` it also crosses the middle of every room it enters (a tour), otherwise
    it cuts from door to door.
    """
    steps: list[Step] = []
    path = world.room_path(start_room, goal_room)
    for (prev, _), (room, door) in zip(path, path[1:]):
        assert door is not None
        steps += _door_points(door, prev, world)
        if visit_centres or room == goal_room:
            cx, cy = world.rooms[room].rect.center
            steps.append(Step("goto", cx, cy, note=f"middle of {room}"))
    return steps


def explore_plan(world: World, start: tuple[float, float]) -> list[Step]:
    """A tour of every room (depth first over the room graph), crossing each room's middle."""
    start_room = world.room_at(*start)
    if start_room is None:
        raise SemnetError("the robot starts outside every room", world.source)
    order = world.tour(start_room)
    cx, cy = world.rooms[start_room].rect.center
    steps = [Step("goto", cx, cy, note=f"middle of {start_room}")]
    for a, b in zip(order, order[1:]):
        steps += _route(world, a, b, visit_centres=True)
    steps.append(Step("wait", seconds=0.0, note="tour done"))
    return steps


def moving_object_plan(
    world: World, start: tuple[float, float], placed: tuple[Placement, ...], deliver_to: str | None = None
) -> list[Step]:
    """Drive to the object (or the task's spot), grasp it, push it into the delivery room
    (``deliver_to``, by default the task's room; fetch-ball gives the kitchen)."""
    goal = deliver_to or world.task.deliver_to
    start_room = world.room_at(*start)
    if start_room is None:
        raise SemnetError("the robot starts outside every room", world.source)
    if placed:
        target = placed[0]
        tx, ty, radius = target.x, target.y, world.objects[target.object].radius
    else:
        tx, ty = world.task.spot
        radius = max((o.radius for o in world.objects.values()), default=0.15)
    target_room = world.room_at(tx, ty)
    assert target_room is not None  # validated by world.py
    steps = _route(world, start_room, target_room, visit_centres=True)
    if steps and steps[-1].note == f"middle of {target_room}":
        steps.pop()  # the object stands in the way: approach it instead
    last = (steps[-1].x, steps[-1].y) if steps else start
    dx, dy = tx - last[0], ty - last[1]
    norm = math.hypot(dx, dy) or 1.0
    stand_off = world.robot.radius + radius + 0.03
    steps.append(Step("goto", tx - dx / norm * stand_off, ty - dy / norm * stand_off, note="approach the object"))
    steps.append(Step("face", tx, ty, note="face the object"))
    contact = world.robot.radius + radius + world.robot.reach / 2
    steps.append(Step("close_in", tx, ty, stop_at=contact, note="inch forward until the gripper is at the object"))
    if placed:
        steps.append(Step("grasp", note="grasp"))
    steps += _route(world, target_room, goal, visit_centres=True)
    if placed:
        steps.append(Step("release", note=f"release in {goal}"))
    steps.append(Step("wait", seconds=0.0, note="task done"))
    return steps


class Tutor:
    """A scripted tele-operator: follows its plan with joystick-like discrete commands.

    Far off the bearing to the next waypoint it turns on the spot (``left``/``right``) until
    nearly aligned (hysteresis: turn above 0.35 rad, stop turning below 0.06 rad); otherwise
    it drives ``forward``, or ``forward_left`` / ``forward_right`` (a gentle arc) when more
    than ``STEER_DEADBAND`` off the bearing. Steering is discrete, like a joystick pushed
    slightly sideways, so that every command the tutor gives is an action a learner can
    reproduce: a steering correction hidden in a ``forward`` would be lost to PSL. A waypoint is reached within
    ``tolerance`` metres (or when it is close and already behind the robot).
    """

    TURN_START = 0.35
    TURN_STOP = 0.06
    STEER_DEADBAND = 0.05
    FACE_TOLERANCE = 0.05

    def __init__(self, sim: Simulation, plan: list[Step], tolerance: float = 0.1) -> None:
        self.sim = sim
        self.plan = list(plan)
        self.index = 0
        self.tolerance = tolerance
        self._turning = False
        self._wait_left = 0
        self._waiting = False

    @property
    def done(self) -> bool:
        return self.index >= len(self.plan)

    @property
    def current(self) -> Step | None:
        return self.plan[self.index] if not self.done else None

    def command(self, obs: Observation) -> Command:
        """The tutor's command for the coming control period, given what it sees now."""
        sim = self.sim
        while not self.done:
            step = self.plan[self.index]
            if step.kind == "grasp":
                self.index += 1
                return sim.command("grasp")
            if step.kind == "release":
                self.index += 1
                return sim.command("release")
            if step.kind == "wait":
                if not self._waiting:
                    self._waiting = True
                    self._wait_left = round(step.seconds * NS_PER_S / sim.control_period_ns)
                if self._wait_left > 0:
                    self._wait_left -= 1
                    return sim.command("stop")
                self._waiting = False
                self.index += 1
                continue
            pose = obs.pose
            dx, dy = step.x - pose.x, step.y - pose.y
            dist = math.hypot(dx, dy)
            err = wrap_angle(math.atan2(dy, dx) - pose.theta)
            if step.kind == "close_in":
                if dist <= step.stop_at or abs(err) > math.pi / 2:
                    self.index += 1
                    continue
                base = sim.command("forward")
                return Command(
                    min(base.linear, max(0.05, dist - step.stop_at) / (sim.control_period_ns / NS_PER_S)),
                    0.0,
                    base.gripper,
                    "forward",
                )
            if step.kind == "face":
                if abs(err) <= self.FACE_TOLERANCE or dist < 1e-6:
                    self.index += 1
                    continue
                return sim.command("left" if err > 0 else "right")
            if dist < self.tolerance or (dist < 0.3 and abs(err) > math.pi / 2):
                self.index += 1
                self._turning = False
                continue
            if self._turning and abs(err) < self.TURN_STOP:
                self._turning = False
            elif not self._turning and abs(err) > self.TURN_START:
                self._turning = True
            if self._turning:
                return sim.command("left" if err > 0 else "right")
            if abs(err) <= self.STEER_DEADBAND:
                return sim.command("forward")
            return sim.command("forward_left" if err > 0 else "forward_right")
        return sim.command("stop")


def world_coding(world: World) -> Any:
    """The demo's percept coding (:data:`semnet_cli.lowlevel.events.PERCEPT_CODING`) with the world's
    room tags (in the world's order) and furniture tags."""
    from dataclasses import replace

    from semnet_cli.lowlevel.coding import PERCEPT_CODING

    return replace(
        PERCEPT_CODING,
        room_tags=tuple(r.tag for r in world.rooms.values()),
        fixed_tags=tuple(f.tag for f in world.furniture.values()),
    )


class SensingTutor:
    """A tutor whose every command is a function of what the robot senses (``simulate(tutor="sensing")``).

    It reads the percept features of an :class:`semnet_cli.lowlevel.events.EventCoding` (front
    clearance, the bearing of the nearest return and of the largest far gap, the room tag
    read last, whether an object's tag is read) and the gripper state it commanded, never a
    pose, so that a learner given the same features can reproduce it (docs/closed_loop.md).
    It reads the bins of :data:`semnet_cli.lowlevel.events.PERCEPT_CODING` (bearing bin 3 is
    straight ahead, 4/5 to the left, 1/2 to the right; its room and object features last):

    * with the gripper open and an object's tag read (the moving-object and fetch-ball
      scripts): turn towards the nearest return, drive at it, grasp when it is in front
      and nearer than the first front edge;
    * holding: release as soon as the delivery room's tag is read;
    * otherwise (and always for ``explore``): follow the largest far gap, a doorway
      seen from inside a room, turning on the spot when it is far to a side, arcing
      when it is a little off, and turning towards it when something is right in front.
    """

    def __init__(self, sim: Simulation, script: str, coding: Any) -> None:
        from semnet_cli.lowlevel.sampler import EventSampler

        self.sim, self.script, self.coding = sim, script, coding
        self.sampler = EventSampler(coding)
        self.done = False
        self.last_gap = 0
        self.goal_index = 1 + coding.room_tags.index(sim.world.rooms[sim.deliver_to].tag) if coding.room_tags else 0

    def features(self, obs: Observation) -> tuple[int, ...]:
        from semnet_cli.io.mcap_log import LogMessage

        sampler = self.sampler
        sampler.gripper = obs.gripper
        if obs.gripper != "closed":
            sampler.mask = None
        for topic, t, body in obs.messages(foxglove=False):
            sampler.take(LogMessage(topic, t, body))
        event = sampler.coding.encode(sampler.scan, None, obs.gripper, sampler.room, sampler.reads, sampler.mask)
        return event.sectors[self.coding.n_sectors :]

    def command(self, obs: Observation) -> Command:
        sim = self.sim
        if self.done:
            return sim.command("stop")
        front, nearest, near, gap, room, seen = self.features(obs)
        if obs.gripper == "closed":
            if room == self.goal_index:
                self.done = True
                return sim.command("release")
        elif self.script != "explore" and seen > 0:
            if nearest == 3:
                if front == 0:
                    self.last_gap = 0
                    return sim.command("grasp")
                return sim.command("forward")
            return sim.command("left" if nearest in (4, 5, 0) else "right")
        seen_gap, self.last_gap = self.last_gap, gap or self.last_gap
        if gap == 0 and obs.gripper == "closed" and seen_gap in (2, 3, 4) and front > 0:
            return sim.command("forward")  # the doorway is behind the held object: keep going
        if front == 0:
            return sim.command("right" if gap in (1, 2) else "left")
        if near == 0 and nearest in (4, 5) and gap in (2, 3, 4):
            return sim.command("forward_right")
        if near == 0 and nearest in (1, 2) and gap in (2, 3, 4):
            return sim.command("forward_left")
        return sim.command({0: "left", 1: "right", 2: "forward_right", 3: "forward", 4: "forward_left", 5: "left"}[gap])


def make_plan(script: str, sim: Simulation) -> list[Step]:
    """The plan of a named script for the simulation's situation and start pose."""
    start = (sim.x, sim.y)
    if script == "explore":
        return explore_plan(sim.world, start)
    if script in ("moving-object", "fetch-ball"):
        return moving_object_plan(sim.world, start, sim.world.situations[sim.situation], sim.deliver_to)
    raise SemnetError(f"unknown script {script!r} (known: {', '.join(SCRIPTS)})")


# ------------------------------------------------------------------------------------ runner
@dataclass
class SimulationResult:
    """What one simulated run did, for the CLI's summary and the demo's checks."""

    out_path: str
    world: str
    script: str
    situation: str
    seed: int
    duration_s: float
    messages: dict[str, int]
    script_completed: bool
    task_succeeded: bool
    distance_m: float
    blocked_steps: int
    tags_read: dict[str, int]
    final_pose: dict[str, Any]
    objects: dict[str, list[float]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "out": self.out_path,
            "world": self.world,
            "script": self.script,
            "situation": self.situation,
            "seed": self.seed,
            "duration_s": self.duration_s,
            "messages": self.messages,
            "script_completed": self.script_completed,
            "task_succeeded": self.task_succeeded,
            "distance_m": round(self.distance_m, 3),
            "blocked_steps": self.blocked_steps,
            "tags_read": self.tags_read,
            "final_pose": self.final_pose,
            "objects": self.objects,
        }


def simulate(
    world_path: str | Path,
    script: str,
    out_path: str | Path,
    seed: int = 0,
    duration: float | None = None,
    situation: str | None = None,
    foxglove: bool = True,
    max_duration: float = 600.0,
    idle_after: float = 1.0,
    tutor: str = "plan",
    coding: Any = None,
) -> SimulationResult:
    """Run a scripted tutor in a world and write the raw MCAP log (docs/model.md §8).

    With ``duration`` the log covers exactly [0, duration) seconds: the tutor stops when its
    plan is done and the robot idles until the end, or the run is cut when the plan takes
    longer. Without it the run ends ``idle_after`` seconds after the plan is done (at most
    ``max_duration``).
    """
    if script not in SCRIPTS:
        raise SemnetError(f"unknown script {script!r} (known: {', '.join(SCRIPTS)})")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise SemnetError(f"--duration must be a positive number of seconds, got {duration}")
    world = load_world(world_path)
    situation = situation or SCRIPTS[script]
    sim = Simulation(world, situation, seed, SCRIPT_GOALS[script])
    obs = sim.reset(seed)
    tutor_kind = tutor
    if tutor == "sensing":
        tutor = SensingTutor(sim, script, coding if coding is not None else world_coding(world))
    elif tutor == "plan":
        tutor = Tutor(sim, make_plan(script, sim))
    else:
        raise SemnetError(f"unknown tutor {tutor!r} (known: plan, sensing)")
    period = sim.control_period_ns
    end_ns = round(duration * NS_PER_S) if duration is not None else round(max_duration * NS_PER_S)
    idle_steps = max(0, round(idle_after * NS_PER_S / period))
    counts: dict[str, int] = {}
    tags: dict[str, int] = {}
    digest = hashlib.sha256(Path(world_path).read_bytes()).hexdigest()
    last_ns = 0

    def emit(writer: LogWriter, o: Observation) -> None:
        nonlocal last_ns
        for topic, t_ns, msg in o.messages(foxglove):
            writer.write(topic, t_ns, msg)
            counts[topic] = counts.get(topic, 0) + 1
            last_ns = max(last_ns, t_ns)
        for reading in o.rfid:
            for tag in reading.tags:
                tags[tag] = tags.get(tag, 0) + 1

    with LogWriter(out_path) as writer:
        for topic in ("/rfid", "/cmd", "/scan", "/pose"):
            writer.register(topic)
        if foxglove:
            writer.register(FOXGLOVE_SCAN_TOPIC, FOXGLOVE_LASER_SCAN_SCHEMA, "foxglove.LaserScan")
        writer.add_metadata(
            "semnet.simulation",
            {
                "world": world.name,
                "world_sha256": digest,
                "script": script,
                "situation": situation,
                "seed": seed,
                "duration_s": "" if duration is None else duration,
                "physics_rate": world.physics_rate,
                "control_rate": world.control_rate,
                "actions": ",".join(ACTIONS),
                **({"tutor": tutor_kind} if tutor_kind != "plan" else {}),
            },
        )
        emit(writer, obs)
        idle = 0
        while sim.t_ns + period < end_ns:
            cmd = tutor.command(obs)
            if tutor.done:
                if duration is None and idle >= idle_steps:
                    break
                idle += 1
            writer.write("/cmd", sim.t_ns, cmd.to_msg())
            counts["/cmd"] = counts.get("/cmd", 0) + 1
            obs = sim.step(cmd)
            emit(writer, obs)
    return SimulationResult(
        out_path=str(out_path),
        world=world.name,
        script=script,
        situation=situation,
        seed=seed,
        duration_s=last_ns / NS_PER_S,
        messages=dict(sorted(counts.items())),
        script_completed=tutor.done,
        task_succeeded=sim.task_succeeded(),
        distance_m=sim.distance,
        blocked_steps=sim.blocked_steps,
        tags_read=dict(sorted(tags.items())),
        final_pose=sim.pose().to_msg(),
        objects={b.kind: [round(b.x, 3), round(b.y, 3)] for b in sim.bodies},
    )
