"""``semnet perform --live ws://... --drive``: the learned behaviour drives a live robot (docs/live.md).

The loop is the closed loop of ``perform --sim`` (:mod:`semnet_cli.pipelines.closedloop`)
with the robot's server in place of the simulator: the live source's messages feed
perception and activation on the network's activation grid and the event sampler on the
low-level grid; at each low-level sample the controller's action becomes its canonical
command (:func:`semnet_cli.sim.simulation.action_command`, the speeds of the robot of
``robot``), published on the cmd role's topic (``geometry_msgs/msg/Twist``, or
``TwistStamped`` when the robot advertises that type) and, when the gripper state
changes, on the gripper role's topic (``std_msgs/msg/String``, or ``Bool``).

A sample time g is taken once everything up to g has arrived: when a message later than
g arrives, or, from a robot that publishes the ROS clock (``/clock``, a simulated robot
with ``use_sim_time``), when its clock reaches g (inclusive: the clock is published after
the step's data, in the same ordered stream; the protocol's ``time`` frames may overtake
data and are not used). With a clock every clock message gets a command (the current
one repeated between two low-level samples), which is what a server stepping the robot
by its clients' commands (``simulate --serve``) waits for.

The controller sees what ``perform --sim``'s does: the laser, the RFID reads and the
commands it gave itself (the robot's own command topics are not read). Whatever ends the
loop (the stream's end, Ctrl-C, SIGTERM, an error) the robot is stopped: a zero Twist is
sent before the connection closes.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore

from semnet_cli.core.activation import ActivationEngine
from semnet_cli.core.network import Network
from semnet_cli.core.perception import Perception
from semnet_cli.core.report import ContextReport, Segment, controller_json, extend_recognition, update_reports
from semnet_cli.errors import SemnetError
from semnet_cli.io.live import LiveSource, open_live
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.sampling import Sample, SampleGrid
from semnet_cli.io.stop import stop_input_on_signals, stop_requested
from semnet_cli.io.topic_map import TopicMap, default_map
from semnet_cli.io.topics import CMD_TOPIC, RFID_TOPIC, SCAN_TOPIC
from semnet_cli.lowlevel.driver import LowLevelDriver, Tick
from semnet_cli.pipelines.lowlevel_model import network_low_level
from semnet_cli.pipelines.simulate import check_run_length, load_checked_world
from semnet_cli.sim.simulation import ACTIONS, Command, action_command
from semnet_cli.sim.world import RobotSpec

TWIST, TWIST_STAMPED = "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"
STRING, BOOL = "std_msgs/msg/String", "std_msgs/msg/Bool"
#: How long the closing zero command may take to be sent, in seconds.
STOP_WAIT_S = 2.0


@dataclass
class DriveResult:
    """What ``perform --live --drive`` did."""

    url: str
    samples: int
    ticks: int
    duration_s: float
    contexts: dict[str, ContextReport]
    recognition: list[Segment]
    actions: dict[str, int]
    fallbacks: int
    normal_ticks: int
    commands: int  #: commands published
    stopped: bool  #: the closing zero command was sent
    latency_ms: list[float] = field(default_factory=list)  #: scan arrival -> command sent, per command
    warnings: list[str] = field(default_factory=list)

    def latency_summary(self) -> dict[str, float | None]:
        if not self.latency_ms:
            return {"p50": None, "p99": None, "max": None}
        arr = np.asarray(self.latency_ms)
        return {
            "p50": round(float(np.percentile(arr, 50)), 3),
            "p99": round(float(np.percentile(arr, 99)), 3),
            "max": round(float(arr.max()), 3),
        }

    def to_json(self) -> dict[str, Any]:
        return {
            "url": self.url,
            "samples": self.samples,
            "ticks": self.ticks,
            "duration_s": round(self.duration_s, 9),
            **controller_json(self.contexts, self.recognition, self.actions, self.fallbacks, self.normal_ticks),
            "commands": self.commands,
            "stopped": self.stopped,
            "latency_ms": self.latency_summary(),
        }


def _pick_topic(source: LiveSource, topic_map: TopicMap, role: str, types: tuple[str, ...]) -> tuple[str, str]:
    """The topic (and type) to publish a role on: the first of the map's topics the robot
    advertises with one of ``types``, else the map's last candidate with the first type."""
    advertised = {c.topic: c.schema_name for c in source.client.channels.values()}
    spec = topic_map[role]
    for topic in spec.topics:
        if advertised.get(topic) in types:
            return topic, advertised[topic]
    if not spec.topics:
        raise SemnetError(f"--drive publishes on the {role} role's topic, but the map turns {role} off")
    return spec.topics[-1], types[0]


class Drive:
    """The live closed loop (module docstring); :meth:`run` drives until the stream ends."""

    def __init__(self, network: Network, source: LiveSource, robot: RobotSpec, topic_map: TopicMap | None) -> None:
        low = network_low_level(network)
        if low is None:
            raise SemnetError(
                "the network has no PSL library for every context: learn it from demonstrations with /cmd",
                network.source,
            )
        self.network, self.source, self.robot, self.low = network, source, robot, low
        topic_map = topic_map or default_map()
        self.cmd_topic, self.cmd_type = _pick_topic(source, topic_map, "cmd", (TWIST, TWIST_STAMPED))
        self.gripper_topic, self.gripper_type = _pick_topic(source, topic_map, "gripper", (STRING, BOOL))
        self.store = get_typestore(Stores.ROS2_HUMBLE)
        self.recognizer = network.recognizer()
        self.reports = {
            n: ContextReport(a_max=network.contexts[n].a_max, threshold=network.contexts[n].threshold)
            for n in self.recognizer.names
        }
        self.segments: list[Segment] = []
        self.perception = Perception(network.ontology, network.params, source.name)
        self.engine = ActivationEngine(network.ontology, network.params)
        self.driver = LowLevelDriver(low)
        self.act_grid, self.psl_grid = SampleGrid(network.params.period_ns), SampleGrid(low.period_ns)
        self.window: list[LogMessage] = []
        self.latest: dict[str, LogMessage] = {}
        self.candidates: dict[str, float] = {}
        self.states: Any = None
        self.command = Command(0.0, 0.0, "open", "stop")
        self.sent_gripper = "open"
        self.commanded_at: int | None = None  #: the time of the last command published
        self.actions: Counter[str] = Counter()
        self.samples = self.ticks = self.fallbacks = self.normal_ticks = self.commands = 0
        self.scan_arrival_s: float | None = None
        self.latency_ms: list[float] = []
        self.last_ns: int | None = None

    # ------------------------------------------------------------------ publishing
    def _twist(self, linear: float, angular: float, t_ns: int) -> bytes:
        t = self.store.types
        vector = t["geometry_msgs/msg/Vector3"]
        twist = t[TWIST](linear=vector(x=linear, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=angular))
        if self.cmd_type == TWIST_STAMPED:
            stamp = t["builtin_interfaces/msg/Time"](sec=t_ns // NS_PER_S, nanosec=t_ns % NS_PER_S)
            header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="base_link")
            return bytes(self.store.serialize_cdr(t[TWIST_STAMPED](header=header, twist=twist), TWIST_STAMPED))
        return bytes(self.store.serialize_cdr(twist, TWIST))

    def _gripper(self, state: str) -> bytes:
        t = self.store.types
        msg = t[BOOL](data=state == "closed") if self.gripper_type == BOOL else t[STRING](data=state)
        return bytes(self.store.serialize_cdr(msg, self.gripper_type))

    def advertise(self) -> None:
        client = self.source.client
        for topic, msgtype in ((self.gripper_topic, self.gripper_type), (self.cmd_topic, self.cmd_type)):
            text, _ = self.store.generate_msgdef(msgtype, ros_version=2)
            client.advertise(topic, "cdr", msgtype, text, "ros2msg")

    def publish(self, t_ns: int) -> None:
        """Send the current command (the gripper first when it changes: the Twist ends a command)."""
        client = self.source.client
        if self.command.gripper != self.sent_gripper:
            client.publish(self.gripper_topic, self._gripper(self.command.gripper))
            self.sent_gripper = self.command.gripper
        client.publish(self.cmd_topic, self._twist(self.command.linear, self.command.angular, t_ns))
        self.commands += 1
        self.commanded_at = t_ns
        if self.scan_arrival_s is not None:
            self.latency_ms.append((time.perf_counter() - self.scan_arrival_s) * 1000.0)

    def stop_robot(self) -> bool:
        """The zero command (the gripper is left as it is), sent and waited for."""
        try:
            return self.source.client.publish(self.cmd_topic, self._twist(0.0, 0.0, self.last_ns or 0), STOP_WAIT_S)
        except (RuntimeError, KeyError):
            return False

    # ------------------------------------------------------------------ the loop
    def _activation(self, g: int) -> None:
        sample = Sample(
            self.samples, g, [m for m in self.window if m.topic == RFID_TOPIC], dict(self.latest), self.window
        )
        sources, stimulus = self.perception.sources(sample)
        self.engine.step(sources, stimulus)
        self.states = self.recognizer.evaluate(self.engine.activation)
        self.candidates = {s.name: s.ratio for s in self.states if s.candidate}
        self.samples += 1
        self.window = []

    def _report(self, g: int, tick: Tick | None) -> None:
        selected = tick.decision.selected if tick is not None else self.driver.recognise(self.candidates)
        update_reports(self.reports, self.states, selected, g)
        extend_recognition(self.segments, selected, g / NS_PER_S, self.network.params.period_ns / NS_PER_S)
        self.states = None

    def _tick(self, g: int) -> Tick:
        tick = self.driver.tick(g, self.candidates)
        self.ticks += 1
        decision = tick.decision
        self.actions[str(decision.action)] += 1
        self.fallbacks += bool(decision.fallback)
        self.normal_ticks += decision.selected is None
        action = decision.action if decision.action in ACTIONS else "stop"
        gripper = self.command.gripper
        self.command = action_command(self.robot, str(action), gripper, gripper == "closed")
        self.driver.take(LogMessage(CMD_TOPIC, g, self.command.to_msg()))  # the events carry its own commands
        self.publish(g)
        return tick

    def _advance(self, t_ns: int, inclusive: bool) -> None:
        """Take every sample and tick due before ``t_ns`` (or at it), in time order; at
        equal times the activation sample first (its candidates are the tick's)."""
        act, psl = self.act_grid, self.psl_grid
        while True:
            a_due, p_due = act.is_due(t_ns, inclusive), psl.is_due(t_ns, inclusive)
            if not (a_due or p_due):
                return
            if a_due and (not p_due or act.next_ns <= psl.next_ns):
                g = act.emit()
                self._activation(g)
                tick = self._tick(psl.emit()) if psl.is_due(g, True) and psl.next_ns == g else None
                self._report(g, tick)
            else:
                self._tick(psl.emit())

    def run(self) -> DriveResult:
        self.advertise()
        for event in self.source.events():
            if isinstance(event, int):  # the robot's clock: everything up to it has arrived
                if self.last_ns is None:
                    continue
                self._advance(event, True)
                if self.commanded_at != event:  # every clock tick is answered (module docstring)
                    self.driver.take(LogMessage(CMD_TOPIC, event, self.command.to_msg()))
                    self.publish(event)
                continue
            t_ns = event.t_ns
            if self.last_ns is None:
                self.act_grid.start(t_ns)
                self.psl_grid.start(t_ns)
            else:
                self._advance(t_ns, False)
            if event.topic == SCAN_TOPIC:
                self.scan_arrival_s = self.source.arrival_s
            self.window.append(event)
            self.latest[event.topic] = event
            self.driver.take(event)
            self.last_ns = t_ns
        return self._result()

    def _result(self) -> DriveResult:
        first = self.act_grid.t0_ns or 0
        end = self.act_grid.last_emitted_ns or first
        return DriveResult(
            url=self.source.name,
            samples=self.samples,
            ticks=self.ticks,
            duration_s=(end - first) / NS_PER_S,
            contexts=self.reports,
            recognition=self.segments,
            actions=dict(self.actions),
            fallbacks=self.fallbacks,
            normal_ticks=self.normal_ticks,
            commands=self.commands,
            stopped=False,
            latency_ms=self.latency_ms,
        )


def drive_live(
    network: Network, source: LiveSource, robot: RobotSpec, topic_map: TopicMap | None = None
) -> DriveResult:
    """Drive the robot behind ``source`` until its stream ends; the robot is stopped on
    every way out (module docstring). A signal ends the drive as the end of the stream."""
    drive: Drive | None = None
    try:
        drive = Drive(network, source, robot, topic_map)
        with stop_input_on_signals():
            result = drive.run()
            if stop_requested():
                result.warnings.append(f"interrupted ({stop_requested()}): the robot was stopped")
        result.stopped = drive.stop_robot()
        if not result.stopped:
            result.warnings.append(f"{source.name}: the zero command could not be sent (the connection is gone)")
        result.warnings += source.faults.warnings() + source.warnings()
        return result
    except BaseException:
        if drive is not None and drive.source.client.advertised(drive.cmd_topic):
            drive.stop_robot()
        raise
    finally:
        source.close()


def perform_live_drive(
    network: Network,
    url: str,
    world_path: str | Path,
    topic_map: TopicMap | None = None,
    max_duration: float | None = None,
    reconnect_s: float | None = None,
) -> DriveResult:
    """``perform --live URL --drive --world WORLD``: drive the robot at ``url`` with the
    speeds of ``world_path``'s robot (its forward, loaded and turn speeds); message times
    by ``topic_map``'s time choice."""
    robot = load_checked_world(world_path).robot
    if max_duration is not None:
        check_run_length(max_duration, "--max-duration")
    source = open_live(
        url,
        topic_map,
        skip_roles=("cmd", "gripper"),
        max_duration_s=max_duration,
        reconnect_s=reconnect_s,
    )
    return drive_live(network, source, robot, topic_map)
