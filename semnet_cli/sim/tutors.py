"""Scripted tele-operators: the plans they follow and the two tutors that drive the robot.

Scripts (``--script``): ``explore`` tours every room in depth-first order over the room
graph (the history; by default in the situation ``no-object``); ``moving-object`` drives to
the situation's object, grasps it and pushes it into the task's room (by default in the
situation ``blue-box``, the demonstration). ``--situation`` picks any situation of the
world file for either script (``red-ball``, ``red-box``, ``blue-ball``, ``red-only``,
``ball-only``, ``no-object``, ``blue-box`` in the demo world); with no object placed the
tutor drives the same route through the task's spot without grasping. ``fetch-ball`` is the
demo world's second behaviour: the same kind of plan, but the object is delivered to the
kitchen (:data:`SCRIPT_GOALS`), by default in the situation ``ball-in-bed-room``. A world
file's ``scripts`` block overrides both per script (:func:`script_situation`,
:func:`script_goal`), so that the scripts run in any world.

The waypoint :class:`Tutor` follows such a plan on the robot's pose; the
:class:`SensingTutor` runs the same scripts from percepts alone, so that a learner can
reproduce it (docs/simulator.md, "Scripts and situations"; docs/closed_loop.md). Both send
only the canonical commands of the discrete actions (:meth:`Simulation.command`), except
that the waypoint tutor's ``close_in`` slows ``forward`` down to stop at the object.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.sim.geometry import Rect, wrap_angle
from semnet_cli.sim.sensors import Observation
from semnet_cli.sim.simulation import Command, Simulation
from semnet_cli.sim.world import Door, Placement, World

#: The scripts ``semnet simulate --script`` knows, with their default situation.
SCRIPTS: dict[str, str] = {"explore": "no-object", "moving-object": "blue-box", "fetch-ball": "ball-in-bed-room"}
#: Where a script delivers the object (None: the world's ``task.deliver_to``).
SCRIPT_GOALS: dict[str, str | None] = {"explore": None, "moving-object": None, "fetch-ball": "kitchen"}


def script_situation(world: World, script: str) -> str:
    """The situation ``script`` runs in by default: the world file's
    ``scripts.<script>.situation``, else the built-in default (:data:`SCRIPTS`, the
    apartment's names), which a world without it is told to declare."""
    spec = world.scripts.get(script)
    if spec is not None and spec.situation is not None:
        return spec.situation
    default = SCRIPTS[script]
    if default not in world.situations and script == "moving-object":
        default = _spot_situation(world) or default
    if default not in world.situations:
        raise SemnetError(
            f"script {script!r} has no default situation in world {world.name!r}: give --situation "
            f"or set scripts.{script}.situation in the world file",
            world.source,
        )
    return default


def _spot_situation(world: World) -> str | None:
    """The first situation (file order) whose object stands at the task's spot: the one
    Moving Object's task is demonstrated in when the world file names none."""
    sx, sy = world.task.spot
    for name, placed in world.situations.items():
        if placed and math.hypot(placed[0].x - sx, placed[0].y - sy) < 1e-6:
            return name
    return None


def script_radius(world: World, script: str) -> float:
    """How near a piece of furniture ``script``'s delivery must lie (the world file's
    ``scripts.<script>.radius``, else the task's)."""
    spec = world.scripts.get(script)
    return spec.radius if spec is not None and spec.radius is not None else world.task.radius


def script_goal(world: World, script: str) -> str | None:
    """The room ``script`` delivers to: the world file's ``scripts.<script>.deliver_to``,
    else the built-in one (:data:`SCRIPT_GOALS`; None: the world's ``task.deliver_to``)."""
    spec = world.scripts.get(script)
    if spec is not None and spec.deliver_to is not None:
        return spec.deliver_to
    goal = SCRIPT_GOALS[script]
    if goal is not None and goal not in world.rooms:
        raise SemnetError(
            f"script {script!r} delivers to {goal!r}, which world {world.name!r} has not: "
            f"set scripts.{script}.deliver_to in the world file",
            world.source,
        )
    return goal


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


def _route(world: World, start_room: str, goal_room: str) -> list[Step]:
    """Waypoints from inside ``start_room`` to inside ``goal_room`` along the room graph.

    The tutor lines up before each doorway, drives straight through it and crosses the
    middle of every room it enters.
    """
    steps: list[Step] = []
    path = world.room_path(start_room, goal_room)
    for (prev, _), (room, door) in zip(path, path[1:]):
        assert door is not None
        steps += _door_points(door, prev, world)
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
        steps += _route(world, a, b)
    steps.append(Step("wait", seconds=0.0, note="tour done"))
    return steps


def moving_object_plan(
    world: World, start: tuple[float, float], placed: tuple[Placement, ...], deliver_to: str | None = None
) -> list[Step]:
    """Drive to the object (or the task's spot), grasp it, push it into the delivery room
    (``deliver_to``, by default the task's; fetch-ball gives the kitchen), or to the front
    of the piece of furniture it names. An object on furniture is approached square to the
    piece's nearest edge, up to that edge."""
    target_name = deliver_to or world.task.deliver_to
    goal = world.goal_room(target_name)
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
    assert target_room is not None  # world_file.py checked that the spot is in a room
    steps = _route(world, start_room, target_room)
    if steps and steps[-1].note == f"middle of {target_room}":
        steps.pop()  # the object stands in the way: approach it instead
    last = (steps[-1].x, steps[-1].y) if steps else start
    dx, dy = tx - last[0], ty - last[1]
    norm = math.hypot(dx, dy) or 1.0
    stand_off = world.robot.radius + radius + 0.03
    contact = world.robot.radius + radius + world.robot.reach / 2
    piece = world.furniture[placed[0].on] if placed and placed[0].on is not None else None
    if piece is not None:  # square to the nearest edge, the bumper stopping at it
        (dx, dy), edge = _edge_normal(piece.rect, tx, ty)
        norm = 1.0
        stand_off = max(stand_off, edge + world.robot.radius + 0.1)
        contact = max(contact, edge + world.robot.radius + 0.01)
    steps.append(Step("goto", tx - dx / norm * stand_off, ty - dy / norm * stand_off, note="approach the object"))
    steps.append(Step("face", tx, ty, note="face the object"))
    steps.append(Step("close_in", tx, ty, stop_at=contact, note="inch forward until the gripper is at the object"))
    if placed:
        steps.append(Step("grasp", note="grasp"))
    steps += _route(world, target_room, goal)
    if target_name in world.furniture:
        steps += _furniture_front(world, target_name, goal, radius)
    if placed:
        steps.append(Step("release", note=f"release at {target_name}"))
    steps.append(Step("wait", seconds=0.0, note="task done"))
    return steps


def _edge_normal(rect: Rect, x: float, y: float) -> tuple[tuple[float, float], float]:
    """The inward unit normal of the rectangle's edge nearest (x, y) inside it, and the distance to it."""
    sides = (
        (x - rect.x0, (1.0, 0.0)),
        (rect.x1 - x, (-1.0, 0.0)),
        (y - rect.y0, (0.0, 1.0)),
        (rect.y1 - y, (0.0, -1.0)),
    )
    edge, normal = min(sides, key=lambda side: side[0])
    return normal, edge


def _furniture_front(world: World, piece_id: str, room: str, radius: float) -> list[Step]:
    """Drive from the middle of ``room`` to face the piece's side nearest that middle, stopping
    where the held object (``radius``, carried at the gripper) is just short of it."""
    rect = world.furniture[piece_id].rect
    cx, cy = world.rooms[room].rect.center
    px, py = min(max(cx, rect.x0), rect.x1), min(max(cy, rect.y0), rect.y1)  # nearest point of the piece
    dx, dy = cx - px, cy - py
    norm = math.hypot(dx, dy) or 1.0
    stand = world.robot.radius + 2 * radius + world.robot.reach + 0.05
    return [
        Step("goto", px + dx / norm * stand, py + dy / norm * stand, note=f"in front of {piece_id}"),
        Step("face", px, py, note=f"face {piece_id}"),
    ]


def make_plan(script: str, sim: Simulation) -> list[Step]:
    """The plan of a named script for the simulation's situation and start pose."""
    start = (sim.x, sim.y)
    if script == "explore":
        return explore_plan(sim.world, start)
    if script in ("moving-object", "fetch-ball"):
        return moving_object_plan(sim.world, start, sim.world.situations[sim.situation], sim.deliver_to)
    raise SemnetError(f"unknown script {script!r} (known: {', '.join(SCRIPTS)})")


class Tutor:
    """A scripted tele-operator: follows its plan with joystick-like discrete commands.

    Far off the bearing to the next waypoint it turns on the spot (``left``/``right``) until
    nearly aligned (hysteresis: turn above 0.35 rad, stop turning below 0.06 rad); otherwise
    it drives ``forward``, or ``forward_left`` / ``forward_right`` (a gentle arc) when more
    than ``STEER_DEADBAND`` off the bearing. Steering is discrete, like a joystick pushed
    slightly sideways, so that every command the tutor gives is an action a learner can
    reproduce: a steering correction hidden in a ``forward`` would be lost to PSL. A
    waypoint is reached within ``tolerance`` metres (or when it is close and already behind
    the robot).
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


class Percepts(NamedTuple):
    """The percept bins the sensing tutor acts on: the learner's percept features
    (docs/closed_loop.md), which the tutor's caller reads with the learner's own coding.

    Bearing bins are 0 for none, 1/2 to the right, 3 straight ahead, 4/5 to the left.
    """

    front: int  #: front clearance: 0 nearer than the first edge (within grasping), then farther
    nearest: int  #: bearing bin of the nearest return
    near: int  #: whether the nearest return is near (0) or not
    gap: int  #: bearing bin of the largest far gap (a doorway seen from inside a room)
    room: int  #: the room whose tag was read last (0: none yet)
    seen: int  #: whether an object's tag was read lately (0: not)
    aim: int = 0  #: bearing bin of the object's tag, from a reader with an antenna array (0: none)
    turned: int = 0  #: bin of the turn since the gripper closed (with an antenna array's coding; else 0)


class SensingTutor:
    """A tutor whose every command is a function of what the robot senses (``simulate(tutor="sensing")``).

    It acts on :class:`Percepts` (front clearance, the bearing of the nearest return and of
    the largest far gap, the room tag read last, whether an object's tag is read), which
    ``percepts`` gives for each observation, and on the gripper state it commanded, never
    on a pose, so that a learner given the same percepts can reproduce it
    (docs/closed_loop.md). ``goal_room`` is the ``room`` bin of the delivery room.

    * with the gripper open and an object's tag read (the moving-object and fetch-ball
      scripts): turn towards the tag's bearing (``aim``, from a reader with an antenna
      array; else towards the nearest return, which is the object only where it stands in
      open floor), drive at it, grasp when it is in front and nearer than the first front
      edge;
    * after the grasp, where the way on lies behind the object (``turn_round``, from the
      map: :func:`semnet_cli.pipelines.simulate.turn_round`): turn that way for
      ``turn_steps`` control periods and on until a far gap shows beside the held object,
      then keep to that side's doorway while in the room (another gap on the far side,
      such as a dead end's, is not it);
    * holding: release as soon as the delivery room's tag is read;
    * otherwise (and always for ``explore``): follow the largest far gap, a doorway
      seen from inside a room, turning on the spot when it is far to a side, arcing
      when it is a little off, and turning towards it when something is right in front.
    """

    def __init__(
        self,
        sim: Simulation,
        script: str,
        percepts: Callable[[Observation], Percepts],
        goal_room: int,
        turn_round: str = "",
        turn_until: float = 0,
        told: Callable[[int, Command], None] | None = None,
    ) -> None:
        self.sim, self.script, self.percepts, self.goal_room = sim, script, percepts, goal_room
        self.turn_round = turn_round  #: the way it turns round after the grasp ("": none; simulate.turn_round)
        #: how far it turns so before it looks for a far gap: the ``turned`` percept bin to
        #: reach, where ``told`` hears its commands (the percept counts them), else control periods
        self.turn_until = turn_until
        self.told = told
        self.done = False
        self.last_gap = 0
        self.leaving = ""  #: just grasped: the way it turns until the largest far gap is ahead
        self.turned = 0  #: control periods turned since the grasp
        self.chosen = False  #: a doorway was chosen after the grasp (until the room changes)
        self.room = 0

    def command(self, obs: Observation) -> Command:
        """The tutor's command for the coming control period, given what it senses now."""
        sim = self.sim
        if self.done:
            return sim.command("stop")
        command = self._command(obs)
        if self.told is not None:
            self.told(obs.t_ns, command)
        return command

    def _command(self, obs: Observation) -> Command:
        sim = self.sim
        front, nearest, near, gap, room, seen, aim, turned = self.percepts(obs)
        if room != self.room:
            self.room, self.chosen = room, False
        if obs.gripper == "closed":
            if room == self.goal_room:
                self.done = True
                return sim.command("release")
        elif self.script != "explore" and seen > 0:
            target = aim or nearest  # the tag's own bearing where the reader gives one
            if target == 3:
                if front == 0:
                    self.last_gap = 0
                    self.leaving, self.turned = self.turn_round, 0
                    return sim.command("grasp")
                return sim.command("forward")
            return sim.command("left" if target in (4, 5, 0) else "right")
        if self.leaving and obs.gripper == "closed":
            self.turned += 1
            progress = turned if self.told is not None else self.turned - 1
            if progress < self.turn_until or gap not in (2, 3, 4):
                return sim.command(self.leaving)
            self.leaving, self.chosen = "", True
        seen_gap = self.last_gap
        if obs.gripper == "closed" and self.chosen and (seen_gap, gap) in ((4, 1), (2, 5)):
            gap = seen_gap  # carrying towards a doorway on one side: another on the far side is not it
        self.last_gap = gap or self.last_gap
        if gap == 0 and obs.gripper == "closed" and seen_gap in (2, 3, 4) and front > 0:
            return sim.command("forward")  # the doorway is behind the held object: keep going
        if front == 0:
            return sim.command("right" if gap in (1, 2) else "left")
        if near == 0 and nearest in (4, 5) and gap in (2, 3, 4):
            return sim.command("forward_right")
        if near == 0 and nearest in (1, 2) and gap in (2, 3, 4):
            return sim.command("forward_left")
        return sim.command({0: "left", 1: "right", 2: "forward_right", 3: "forward", 4: "forward_left", 5: "left"}[gap])
