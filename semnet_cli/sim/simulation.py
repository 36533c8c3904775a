"""The steppable simulation: a differential-drive robot with a gripper among walls, furniture and objects.

The robot is a differential-drive disc moved by the exact unicycle arc of its commanded
linear and angular velocity at the physics rate (20 Hz by default). A step that would make
the robot, or the object in its gripper, overlap a wall, a piece of furniture or an object
that cannot be pushed aside is not taken: collisions stop motion, and because every step
is at most a few centimetres nothing ever jumps. A free pushable object in the way is
pushed along. The gripper grasps the nearest graspable object within reach in front of the
bumper and holds it rigidly where it was when the gripper closed (no snapping). The
sensors (:mod:`semnet_cli.sim.sensors`) are read each at its own rate (10 Hz by default).

Tele-operation commands use a small discrete action set (:data:`ACTIONS`), which is what
the low-level learner (PSL, docs/model.md §7) learns over; each action has canonical
velocities (:meth:`Simulation.command`). An external controller (a tutor of
:mod:`semnet_cli.sim.tutors`, PSL's closed loop) reads each :class:`Observation` and
answers with a command (docs/simulator.md, "Closed loop").

Randomness (start pose, wheel slip, laser noise, missed reads) comes from independent
streams of ``numpy.random.default_rng`` seeded from the seed: the same seed gives the same
run, step for step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.sim.geometry import nearest_on_segments, point_segment_distance, wrap_angle
from semnet_cli.sim.sensors import (
    FURNITURE,
    OBJECT,
    WALL,
    Observation,
    Pose,
    RfidReading,
    ScanReading,
    read_rfid,
    scan_laser,
)
from semnet_cli.sim.world import RobotSpec, World

#: The tele-operation actions (the ``action`` field of ``/cmd``), in a fixed order.
ACTIONS: tuple[str, ...] = ("forward", "left", "right", "stop", "grasp", "release", "forward_left", "forward_right")
#: Angular speed of ``forward_left`` / ``forward_right``, as a fraction of the turn speed.
STEER_FRACTION = 0.3
#: What the ``gripper`` field of a command may say.
GRIPPER_STATES = ("open", "closed")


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


def action_command(spec: RobotSpec, action: str, gripper: str, loaded: bool) -> Command:
    """The canonical command of a discrete action for a robot of ``spec`` whose gripper is
    ``gripper`` (``loaded``: it holds an object, so it drives at ``loaded_speed``)."""
    speed = spec.loaded_speed if loaded else spec.forward_speed
    if action == "forward":
        return Command(speed, 0.0, gripper, action)
    if action == "left":
        return Command(0.0, spec.turn_speed, gripper, action)
    if action == "right":
        return Command(0.0, -spec.turn_speed, gripper, action)
    if action in ("forward_left", "forward_right"):
        sign = 1.0 if action == "forward_left" else -1.0
        return Command(speed, sign * STEER_FRACTION * spec.turn_speed, gripper, action)
    if action == "stop":
        return Command(0.0, 0.0, gripper, action)
    if action == "grasp":
        return Command(0.0, 0.0, "closed", action)
    if action == "release":
        return Command(0.0, 0.0, "open", action)
    raise SemnetError(f"unknown action {action!r} (known: {', '.join(ACTIONS)})")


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
    on: str | None = None  #: the piece of furniture it stands on (above the laser's plane)
    lifted: bool = False  #: taken off a piece of furniture: carried above the furniture


class Simulation:
    """The steppable simulator: ``reset(seed)``, then ``step(command)`` per control period.

    An external controller (a tutor, PSL's closed loop) reads the :class:`Observation` and
    answers with a command; ``task_succeeded`` says whether the situation's first object is
    delivered: inside the delivery room, or within ``deliver_radius`` of the delivery's
    piece of furniture.

    An object standing on a piece of furniture is above the laser's plane (the laser sees
    the piece, not the object; its tag is read as any other) and out of the robot's way;
    taken off, it is carried lifted, clear of furniture but not of walls, and released
    over a piece of furniture it stands on it, else on the floor.
    """

    def __init__(
        self,
        world: World,
        situation: str = "no-object",
        seed: int = 0,
        deliver_to: str | None = None,
        deliver_radius: float | None = None,
    ) -> None:
        if situation not in world.situations:
            known = ", ".join(sorted(world.situations)) or "none"
            raise SemnetError(f"unknown situation {situation!r} (the world has: {known})", world.source)
        if deliver_to is not None and deliver_to not in world.rooms and deliver_to not in world.furniture:
            places = ", ".join(sorted([*world.rooms, *world.furniture]))
            raise SemnetError(
                f"no room or furniture {deliver_to!r} to deliver to (the world has: {places})", world.source
            )
        self.world = world
        self.situation = situation
        self.deliver_to = deliver_to or world.task.deliver_to
        self.deliver_radius = world.task.radius if deliver_radius is None else deliver_radius
        self.physics_dt = 1.0 / world.physics_rate
        self.physics_dt_ns = round(NS_PER_S / world.physics_rate)
        self.substeps = round(world.physics_rate / world.control_rate)
        self.laser_every = round(world.physics_rate / world.laser.rate)
        self.rfid_every = round(world.physics_rate / world.rfid.rate)
        self._static = np.concatenate([world.walls(), world.furniture_segments()])
        self._static_surface = np.array(
            [WALL] * len(world.walls()) + [FURNITURE] * len(world.furniture_segments()), dtype=np.int64
        )
        self.reset(seed)

    # -------------------------------------------------------------------------- state
    def reset(self, seed: int | None = None) -> Observation:
        """Put the robot at its (jittered) start and the situation's objects in place."""
        if seed is not None:
            self.seed = int(seed)
        streams = np.random.SeedSequence(self.seed).spawn(5)  # (the first four as spawn(4) gives them)
        start_rng, self._motion_rng, self._laser_rng, self._rfid_rng, self._bearing_rng = (
            np.random.default_rng(s) for s in streams
        )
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
                _Body(p.object, p.x, p.y, p.theta, kind.radius, kind.shape, kind.graspable, kind.pushable, p.on)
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
        """The situation's first object is delivered to ``deliver_to`` (the world's task
        target for Moving Object, the script's for fetch-ball): wholly inside the room, or
        within ``deliver_radius`` of the piece of furniture (World.delivered)."""
        if not self.bodies:
            return False
        b = self.bodies[0]
        return self.world.delivered(self.deliver_to, b.x, b.y, b.radius, self.deliver_radius)

    # -------------------------------------------------------------------------- commands
    def command(self, action: str) -> Command:
        """The canonical command of a discrete action (what PSL's actions execute as)."""
        return action_command(self.world.robot, action, self.gripper, self.held is not None)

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
    def _blocked_static(self, x: float, y: float, radius: float, furniture: bool = True) -> bool:
        """Whether a disc at (x, y) hits a wall or (unless ``furniture`` is False: a lifted
        object) a piece of furniture."""
        statics = self._static if furniture else self._static[self._static_surface == WALL]
        if statics.shape[0] and float(point_segment_distance(np.array([[x, y]]), statics).min()) < radius:
            return True
        return furniture and any(f.rect.contains(x, y) for f in self.world.furniture.values())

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
        if self._move_to(nx, ny, nth):
            return
        self.blocked_steps += 1
        slide = self._slide(nx - self.x, ny - self.y, nx, ny, nth)
        if slide is not None and self._move_to(self.x + slide[0], self.y + slide[1], nth):
            return
        if abs(w) > 1e-9:
            self._move_to(self.x, self.y, nth)  # an arc against an obstacle pivots: the free wheel still turns

    def _slide(self, dx: float, dy: float, nx: float, ny: float, nth: float) -> tuple[float, float] | None:
        """The part of a blocked step (dx, dy) along the wall or furniture the robot, or what
        it holds, grazes at the new pose (the step less its component into the contact's
        normal), as a body rubbing along an obstacle slides; None without such a contact."""
        spec = self.world.robot
        discs = [(nx, ny, spec.radius, True)]
        if self.held is not None:
            held = self.bodies[self.held]
            hx, hy, _ = self._held_pose(nx, ny, nth)
            discs.append((hx, hy, held.radius, not held.lifted))
        for x, y, radius, furniture in discs:
            statics = self._static if furniture else self._static[self._static_surface == WALL]
            qx, qy, distance = nearest_on_segments(x, y, statics)
            if distance >= radius or distance < 1e-9:
                continue
            ux, uy = (x - qx) / distance, (y - qy) / distance
            into = dx * ux + dy * uy
            if into >= 0:
                continue
            # slid, the disc would stand at c; kept just clear of the contact point (a slide
            # around a corner would otherwise sink into it at second order)
            cx, cy = x - into * ux, y - into * uy
            gap = math.hypot(cx - qx, cy - qy)
            push = max(0.0, radius + 1e-4 - gap) / gap if gap > 1e-9 else 0.0
            return (dx - into * ux + (cx - qx) * push, dy - into * uy + (cy - qy) * push)
        return None

    def _move_to(self, nx: float, ny: float, nth: float) -> bool:
        """Move the robot (and what it holds, and the objects it pushes) to (nx, ny, nth);
        False, nothing moved, when that hits a wall, furniture or an object it cannot push."""
        spec = self.world.robot
        movers: list[tuple[float, float, float]] = [(nx, ny, spec.radius)]
        held_pose = None
        blocked = self._blocked_static(nx, ny, spec.radius)
        if self.held is not None:
            held = self.bodies[self.held]
            held_pose = self._held_pose(nx, ny, nth)
            movers.append((held_pose[0], held_pose[1], held.radius))
            blocked = blocked or self._blocked_static(held_pose[0], held_pose[1], held.radius, not held.lifted)
        if blocked:
            return False
        pushes: dict[int, tuple[float, float]] = {}
        for j, body in enumerate(self.bodies):
            if j == self.held or body.on is not None:  # an object on furniture is above the robot's way
                continue
            px, py = body.x, body.y
            for mx, my, mr in movers:
                gap = math.hypot(px - mx, py - my)
                need = mr + body.radius
                if gap < need:
                    if not body.pushable:
                        return False
                    ux, uy = ((px - mx) / gap, (py - my) / gap) if gap > 1e-9 else (math.cos(nth), math.sin(nth))
                    px, py = mx + ux * (need + 1e-4), my + uy * (need + 1e-4)
            if (px, py) != (body.x, body.y):
                if self._blocked_static(px, py, body.radius):
                    return False
                for k, other in enumerate(self.bodies):
                    if k != j and math.hypot(px - other.x, py - other.y) < body.radius + other.radius:
                        return False
                pushes[j] = (px, py)
        self.distance += math.hypot(nx - self.x, ny - self.y)
        self.x, self.y, self.theta = nx, ny, nth
        if held_pose is not None and self.held is not None:
            body = self.bodies[self.held]
            body.x, body.y, body.theta = held_pose
        for j, (px, py) in pushes.items():
            self.bodies[j].x, self.bodies[j].y = px, py
        return True

    def _set_gripper(self, state: str) -> None:
        self.gripper = state
        if state == "open":
            if self.held is not None and self.bodies[self.held].lifted:
                body = self.bodies[self.held]
                body.lifted = False
                body.on = next((f.id for f in self.world.furniture.values() if f.rect.contains(body.x, body.y)), None)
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
        if body.on is not None:
            body.on, body.lifted = None, True
        c, s = math.cos(self.theta), math.sin(self.theta)
        dx, dy = body.x - self.x, body.y - self.y
        self.held = j
        self._held_offset = (c * dx + s * dy, -s * dx + c * dy, wrap_angle(body.theta - self.theta))

    # -------------------------------------------------------------------------- sensors
    def _object_geometry(self) -> tuple[np.ndarray, np.ndarray]:
        segs: list[np.ndarray] = []
        circles: list[list[float]] = []
        for b in self.bodies:
            if b.on is not None:
                continue  # above the laser's plane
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
        obj_segs, circles = self._object_geometry()
        segments = np.concatenate([self._static, obj_segs])
        surfaces = np.concatenate([self._static_surface, np.full(len(obj_segs), OBJECT, dtype=np.int64)])
        return scan_laser(self.world.laser, self.t_ns, self.pose(), segments, surfaces, circles, self._laser_rng)

    def _read_rfid(self) -> RfidReading:
        objects = ((self.world.objects[b.kind].tag, b.x, b.y) for b in self.bodies)
        return read_rfid(self.world, self.t_ns, self.x, self.y, objects, self._rfid_rng, self.theta, self._bearing_rng)
