"""``semnet simulate``: a tutor drives the simulated robot, and the raw MCAP log is written.

This is where the simulator (:mod:`semnet_cli.sim`) meets a file: the world file is loaded,
a tutor script runs in it, and every sensor message and command goes to a raw log with the
topics of docs/model.md §8 (plus ``/scan/foxglove``) and a ``semnet.simulation`` metadata
record (docs/simulator.md, "The log"). The same world, script, situation, seed and duration
give a byte-identical file.
"""

from __future__ import annotations

import hashlib
import math
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.errors import InputFileError, SemnetError
from semnet_cli.io.atomic import os_error
from semnet_cli.io.input_files import require_regular
from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.ros2_bag import Ros2BagWriter
from semnet_cli.io.stop import signals_held
from semnet_cli.io.topics import CMD_TOPIC, RAW_TOPICS
from semnet_cli.io.yamlfile import YamlDocument, parse_yaml
from semnet_cli.lowlevel.coding import PERCEPT_CODING, EventCoding, bearing_coding
from semnet_cli.lowlevel.sampler import EventSampler
from semnet_cli.sim.foxglove import FOXGLOVE_LASER_SCAN_SCHEMA, FOXGLOVE_SCAN_TOPIC
from semnet_cli.sim.geometry import wrap_angle
from semnet_cli.sim.sensors import Observation
from semnet_cli.sim.simulation import ACTIONS, Command, Simulation
from semnet_cli.sim.tutors import (
    SCRIPTS,
    Percepts,
    SensingTutor,
    Tutor,
    make_plan,
    script_goal,
    script_radius,
    script_situation,
)
from semnet_cli.sim.world import World
from semnet_cli.sim.world_file import world_from_file

#: The longest simulated run, in seconds (an hour of the demo world takes about 40 s and 17 MB).
MAX_SIM_DURATION_S = 3600.0


def _ontology_tags(path: Path) -> set[str]:
    return set(load_ontology(path).tags)


def load_checked_world(path: str | Path) -> World:
    """Load a world file, its tags checked against the tag database of the ontology it names
    (docs/simulator.md, "World file"): the world ``semnet simulate`` and ``perform --sim`` run in."""
    return read_world(path)[0]


def read_world(path: str | Path) -> tuple[World, str]:
    """:func:`load_checked_world` and the SHA-256 of the file's bytes, from one read of it
    (a regular file only: a pipe would hang or give its bytes to one read of two)."""
    require_regular(path, "world")
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror}", path) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputFileError("not a text file (not UTF-8)", path) from None
    world = world_from_file(parse_yaml(text, str(path)), _ontology_tags)
    return world, hashlib.sha256(data).hexdigest()


def _writer_made_whole(make: Callable[[], LogWriter | Ros2BagWriter]) -> LogWriter | Ros2BagWriter:
    """``make()`` with signals held: a writer cut halfway through its making (its temporary
    folder made, not yet its own) could not be dropped; a signal that came meanwhile
    drops the writer once made."""
    made: list[LogWriter | Ros2BagWriter] = []
    try:
        with signals_held():
            made.append(make())
    except BaseException:
        if made:
            made[0].abort()
        raise
    return made[0]


def checked_world_from_file(doc: YamlDocument) -> World:
    """:func:`load_checked_world` on a world file already read (``semnet validate``)."""
    return world_from_file(doc, _ontology_tags)


def world_files(path: str | Path, world: World) -> list[Path]:
    """The files a world reads: its own and the ontology it names (no output may overwrite them)."""
    return [Path(path), *([Path(path).parent / world.ontology] if world.ontology else [])]


def check_run_length(seconds: float, option: str) -> None:
    """A simulated run lasts a positive number of seconds up to :data:`MAX_SIM_DURATION_S`."""
    if not (math.isfinite(seconds) and 0 < seconds <= MAX_SIM_DURATION_S):
        raise SemnetError(
            f"{option} must be a positive number of seconds up to {MAX_SIM_DURATION_S:g}, got {seconds:g}"
        )


def check_seed(seed: int, option: str = "--seed") -> None:
    """Seeds are whole numbers from 0 (numpy's generators take no negative seed)."""
    if seed < 0:
        raise SemnetError(f"{option} must be a whole number >= 0, got {seed}")


def world_coding(world: World) -> EventCoding:
    """The demo's percept coding (:data:`semnet_cli.lowlevel.coding.PERCEPT_CODING`) with the world's
    room tags (in the world's order) and furniture tags, and the object tag's bearing when
    the world's reader gives one (``rfid.bearing_noise``)."""
    coding = replace(
        PERCEPT_CODING,
        room_tags=tuple(r.tag for r in world.rooms.values()),
        fixed_tags=tuple(f.tag for f in world.furniture.values()),
    )
    return bearing_coding(coding) if world.rfid.bearing_noise is not None else coding


def sensing_tutor(sim: Simulation, script: str, coding: EventCoding) -> SensingTutor:
    """A :class:`SensingTutor` that perceives as the learner does: each observation's messages
    go to an event sampler, and its percepts are the features ``coding`` gives them (the
    bins of :data:`semnet_cli.lowlevel.coding.PERCEPT_CODING`, with no distance sectors)."""
    sampler = EventSampler(coding)

    def percepts(obs: Observation) -> Percepts:
        sampler.gripper = obs.gripper  # the gripper state the tutor commanded
        if obs.gripper != "closed":
            sampler.mask = None
        for topic, t, body in obs.messages(foxglove=False):
            sampler.take(LogMessage(topic, t, body))
        turned = sampler.turned_at(obs.t_ns) if coding.turn_edges else 0.0
        event = coding.encode(sampler.scan, None, obs.gripper, sampler.room, sampler.reads, sampler.mask, turned=turned)
        value = dict(zip(coding.dimension_names(), event.sectors))
        return Percepts(
            value["front"],
            value["nearest"],
            value["nearest_range"],
            value["gap"],
            value["room"],
            value["object"],
            value.get("object_bearing", 0),
            value.get("turned", 0),
        )

    def told(t_ns: int, command: Command) -> None:  # the tutor's own commands: its turn since the grasp
        if coding.turn_edges:
            sampler.take(LogMessage(CMD_TOPIC, t_ns, command.to_msg()))

    if sim.deliver_to not in sim.world.rooms:
        raise SemnetError(
            f"the sensing tutor delivers to rooms, and {sim.deliver_to!r} is a piece of furniture "
            "(it reads no percept of furniture): use the plan tutor",
            sim.world.source,
        )
    goal_tag = sim.world.rooms[sim.deliver_to].tag
    goal_room = 1 + coding.room_tags.index(goal_tag) if coding.room_tags else 0
    side, angle = turn_round(sim)
    need = max(0.0, angle - LOOK_AHEAD)
    if coding.turn_edges:  # turn on to the next bin edge: the learner perceives where the turn ends
        until: int | float = bisect_right(coding.turn_edges, need) + 1
    else:
        until = need / (sim.world.robot.turn_speed * sim.control_period_ns / NS_PER_S)
    return SensingTutor(sim, script, percepts, goal_room, side, until, told)


#: radians: the tutor turning round stops counting when the way on is this far from ahead
#: (within the gap's side bins, +-0.9 rad) and then turns on until it sees a far gap there
LOOK_AHEAD = 0.6
#: radians: a way on within this of straight behind may be turned to either way
STRAIGHT_BEHIND = 0.35


def turn_round(sim: Simulation) -> tuple[str, float]:
    """Which way (``left``, ``right``; "" for none) and how far (radians) the tutor turns
    round after the grasp, from the map a tutor knows, as a tele-operator knows the
    building. It turns when the doorway the delivery route leaves the object's room by is
    nearer the robot's way in (the doorway it entered that room by, or its start) than the
    object is: the robot passed it on the way, and the largest far gap ahead after the
    grasp is not the way on (a dead end beyond the object, or the far wall). It turns to
    the side that doorway lies on, seen along the way in to the object (when it is about
    straight behind, away from the room's other doorways, else left), by the angle between
    the way in and the way on."""
    world, placed = sim.world, sim.world.situations[sim.situation]
    start_room = world.room_at(sim.x, sim.y)
    if not placed or start_room is None:
        return "", 0.0
    ox, oy = placed[0].x, placed[0].y
    room = world.room_at(ox, oy)
    goal = world.goal_room(sim.deliver_to)
    if room is None or room == goal:
        return "", 0.0
    way_in = world.room_path(start_room, room)[-1][1]
    ex, ey = way_in.center if way_in is not None else (sim.x, sim.y)
    way_on = world.room_path(room, goal)[1][1]
    assert way_on is not None
    dx, dy = way_on.center
    if math.hypot(dx - ex, dy - ey) >= math.hypot(ox - ex, oy - ey):
        return "", 0.0

    def side(x: float, y: float) -> float:  # > 0: (x, y) lies to the left of the way in, seen from the object
        return (ox - ex) * (y - oy) - (oy - ey) * (x - ox)

    angle = abs(wrap_angle(math.atan2(dy - oy, dx - ox) - math.atan2(oy - ey, ox - ex)))
    turn = side(dx, dy)
    if angle > math.pi - STRAIGHT_BEHIND:  # either way: turn away from the room's other doorways
        turn = -sum(math.copysign(1.0, side(*d.center)) for d in world.doors if room in d.rooms and d is not way_on)
    return ("left" if turn >= 0 else "right"), angle


SIM_FORMATS = ("mcap", "ros2")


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

    @property
    def has_task(self) -> bool:
        """Whether the script has a task to judge (``explore`` only tours the rooms)."""
        return self.script != "explore"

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
    coding: EventCoding | None = None,
    fmt: str = "mcap",
) -> SimulationResult:
    """Run a scripted tutor in a world and write the raw MCAP log (docs/model.md §8).

    With ``duration`` the log covers exactly [0, duration) seconds: the tutor stops when its
    plan is done and the robot idles until the end, or the run is cut when the plan takes
    longer. Without it the run ends ``idle_after`` seconds after the plan is done (at most
    ``max_duration``). ``tutor`` is ``plan`` (the waypoint :class:`Tutor`) or ``sensing``
    (:func:`sensing_tutor`, perceiving with ``coding``, by default :func:`world_coding`).
    ``fmt`` is ``mcap`` (semnet's JSON log) or ``ros2`` (a rosbag2 folder of standard ROS 2
    messages, :mod:`semnet_cli.io.ros2_bag`, as a robot would have recorded the run).
    """
    if fmt not in SIM_FORMATS:
        raise SemnetError(f"unknown --format {fmt!r} (known: {', '.join(SIM_FORMATS)})")
    if script not in SCRIPTS:
        raise SemnetError(f"unknown script {script!r} (known: {', '.join(SCRIPTS)})")
    if duration is not None:
        check_run_length(duration, "--duration")
    check_seed(seed)
    world, digest = read_world(world_path)
    situation = situation or script_situation(world, script)
    sim = Simulation(world, situation, seed, script_goal(world, script), script_radius(world, script))
    obs = sim.reset(seed)
    teacher: Tutor | SensingTutor
    if tutor == "sensing":
        teacher = sensing_tutor(sim, script, coding if coding is not None else world_coding(world))
    elif tutor == "plan":
        teacher = Tutor(sim, make_plan(script, sim))
    else:
        raise SemnetError(f"unknown tutor {tutor!r} (known: plan, sensing)")
    period = sim.control_period_ns
    end_ns = round(duration * NS_PER_S) if duration is not None else round(max_duration * NS_PER_S)
    idle_steps = max(0, round(idle_after * NS_PER_S / period))
    counts: dict[str, int] = {}
    tags: dict[str, int] = {}
    last_ns = 0

    def emit(writer: LogWriter | Ros2BagWriter, o: Observation) -> None:
        nonlocal last_ns
        for topic, t_ns, msg in o.messages(foxglove and fmt == "mcap"):
            writer.write(topic, t_ns, msg)
            counts[topic] = counts.get(topic, 0) + 1
            last_ns = max(last_ns, t_ns)
        for reading in o.rfid:
            for tag in reading.tags:
                tags[tag] = tags.get(tag, 0) + 1

    writer: LogWriter | Ros2BagWriter
    protected = world_files(world_path, world)
    made = _writer_made_whole(
        lambda: LogWriter(out_path, inputs=protected) if fmt == "mcap" else Ros2BagWriter(out_path)
    )
    with made as writer:
        try:
            for topic in RAW_TOPICS:
                writer.register(topic)
            if foxglove and isinstance(writer, LogWriter):
                writer.register(FOXGLOVE_SCAN_TOPIC, FOXGLOVE_LASER_SCAN_SCHEMA, "foxglove.LaserScan")
            writer.add_metadata(
                "semnet.simulation",
                {
                    "world": world.name,
                    "world_sha256": digest,
                    "script": script,
                    "situation": situation,
                    "seed": str(seed),
                    "duration_s": "" if duration is None else str(duration),
                    "physics_rate": str(world.physics_rate),
                    "control_rate": str(world.control_rate),
                    "actions": ",".join(ACTIONS),
                    **({"tutor": tutor} if tutor != "plan" else {}),
                },
            )
            emit(writer, obs)
            idle = 0
            while sim.t_ns + period < end_ns:
                cmd = teacher.command(obs)
                if teacher.done:
                    if duration is None and idle >= idle_steps:
                        break
                    idle += 1
                writer.write(CMD_TOPIC, sim.t_ns, cmd.to_msg())
                counts[CMD_TOPIC] = counts.get(CMD_TOPIC, 0) + 1
                obs = sim.step(cmd)
                emit(writer, obs)
        except BaseException as exc:  # an interrupted bag is dropped, not closed as if whole
            writer.abort()
            if isinstance(exc, OSError):  # a full disk, say: one line naming the output
                raise os_error(exc, out_path) from None
            raise
    return SimulationResult(
        out_path=str(out_path),
        world=world.name,
        script=script,
        situation=situation,
        seed=seed,
        duration_s=last_ns / NS_PER_S,
        messages=dict(sorted(counts.items())),
        script_completed=teacher.done,
        task_succeeded=sim.task_succeeded(),
        distance_m=sim.distance,
        blocked_steps=sim.blocked_steps,
        tags_read=dict(sorted(tags.items())),
        final_pose=sim.pose().to_msg(),
        objects={b.kind: [round(b.x, 3), round(b.y, 3)] for b in sim.bodies},
    )
