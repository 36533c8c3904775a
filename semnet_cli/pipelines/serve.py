"""``semnet simulate --serve ws://127.0.0.1:PORT``: the simulator as a live ROS 2 robot (docs/live.md).

The simulated robot is served as ``foxglove_bridge`` serves a real one: a Foxglove
WebSocket server (``foxglove-sdk``, the ``semnet-lfd[live]`` extra) advertising ``/rfid``
(``std_msgs/msg/String``), ``/scan`` (``sensor_msgs/msg/LaserScan``), ``/odom``
(``nav_msgs/msg/Odometry``) and ``/gripper`` (``std_msgs/msg/String``), CDR-encoded with
their ``.msg`` schemas, exactly the messages ``simulate --format ros2`` writes to a bag
(:mod:`semnet_cli.io.ros2_bag`: the same conversions, the same header stamps on the
simulated clock from :data:`~semnet_cli.io.ros2_bag.WALL_CLOCK_BASE_NS`); each data
frame's receive time is its header stamp.

Who moves the robot: with ``script`` a tutor does, and its commands are published on
``/cmd_vel`` (``geometry_msgs/msg/Twist``) and ``/gripper`` as a tele-operated robot's
are; without, the robot obeys the clients (``clientPublish``): a Twist on ``/cmd_vel``
and a String (``open`` / ``closed``) or Bool on ``/gripper``.

Besides, ``/rfid/reads`` (``semnet_msgs/msg/RfidReads``: ``string[] tags``, ``float32[]
strength``) carries the reads with their strengths, which a String cannot
(``demos/moving_object/live-topics.yaml`` maps it), and ``/clock``
(``rosgraph_msgs/msg/Clock``, as a simulated ROS robot with ``use_sim_time`` publishes it)
follows each control step's messages (with a tutor, its command of that step too).

Time: the server also has the protocol's ``time`` capability and broadcasts the simulated
clock after each step (for Foxglove's playback bar). When a client drives (it has advertised
``/cmd_vel``) the run is stepped by its commands: each step waits for the client's Twist
(at most ``step_timeout`` seconds, then the robot stops for the step), so a served run is
as fast as the client answers and as deterministic as ``perform --sim``. A run is paced
at ``speed`` times real time at most (0: as fast as it goes). The run starts once a
client is there (subscribed to ``/rfid`` or ``/rfid/reads``; without a tutor, also
advertised ``/cmd_vel``)
and ends when the task is done, at ``duration``, or on Ctrl-C / SIGTERM.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import foxglove
import numpy as np
from foxglove import Capability, Channel, Context, Schema
from foxglove.websocket import ChannelView, Client, ClientChannel
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.live import CLOCK_TOPIC, CLOCK_TYPE
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.ros2_bag import WALL_CLOCK_BASE_NS, Ros2BagWriter
from semnet_cli.io.stop import stop_requested
from semnet_cli.io.topics import CMD_TOPIC, RAW_TOPICS, RFID_TOPIC
from semnet_cli.pipelines.closedloop import SimRunResult, sim_outcome, task_of
from semnet_cli.pipelines.simulate import check_run_length, check_seed, load_checked_world
from semnet_cli.sim.sensors import Observation
from semnet_cli.sim.simulation import Command, Simulation
from semnet_cli.sim.tutors import SCRIPT_GOALS, SCRIPTS, Tutor, make_plan

CMD_VEL = "/cmd_vel"
STRING = "std_msgs/msg/String"
#: The RFID reads with their strengths (a String has none), for a client that maps them
#: (docs/live.md: ``demos/moving_object/live-topics.yaml``).
READS_TOPIC = "/rfid/reads"
READS_TYPE = "semnet_msgs/msg/RfidReads"
READS_DEFINITION = "string[] tags\nfloat32[] strength\n"
GRIPPER = "/gripper"
#: How long a served run lasts at most without ``--duration``, in seconds (as ``perform --sim``'s
#: ``--max-duration``).
DEFAULT_DURATION = 120.0
#: How long a step waits for a driving client's command, in seconds.
DEFAULT_STEP_TIMEOUT = 10.0


def parse_serve_url(url: str) -> tuple[str, int]:
    """``ws://127.0.0.1:PORT`` as (host, port); port 0 lets the system choose one."""
    parts = urlsplit(url)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != "ws" or not parts.hostname or port is None or parts.path not in ("", "/"):
        raise ParameterError(f"--serve takes ws://HOST:PORT (e.g. ws://127.0.0.1:8765), got {url!r}")
    return parts.hostname, port


class _Encoder(Ros2BagWriter):
    """The bag writer's conversions (semnet's raw messages to standard ROS 2 messages, CDR)
    with a channel of the server in place of each bag connection."""

    def __init__(
        self,
        declare: Callable[[str, str], object],
        publish: Callable[[str, str, int, bytes], None],
        stamp_offset_ns: int = WALL_CLOCK_BASE_NS,
    ) -> None:  # (no bag is opened: the bag writer's own set-up is not run)
        self.offset_ns = stamp_offset_ns
        self.store = get_typestore(Stores.ROS2_HUMBLE)
        self._types = self.store.types
        self._gripper: str | None = None
        self.message_count = 0
        self._declare, self._publish = declare, publish

    def _connection(self, topic: str, msgtype: str) -> Any:
        return self._declare(topic, msgtype)

    def _put(self, topic: str, msgtype: str, t_ns: int, message: object) -> None:
        self._publish(topic, msgtype, t_ns, bytes(self.store.serialize_cdr(message, msgtype)))
        self.message_count += 1


@dataclass
class _Received:
    topic: str
    msgtype: str
    data: bytes


class _Listener:
    """The server's callbacks (another thread): clients, their channels and their messages."""

    def __init__(self) -> None:
        self.commands: queue.Queue[_Received] = queue.Queue(maxsize=1024)
        self.client_channels: dict[tuple[int, int], ClientChannel] = {}
        self.subscribed: set[str] = set()
        self.drivers: set[int] = set()
        self.changed = threading.Event()
        self.dropped = 0

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.subscribed.add(channel.topic)
        self.changed.set()

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        return None

    def on_client_advertise(self, client: Client, channel: ClientChannel) -> None:
        self.client_channels[(client.id, channel.id)] = channel
        if channel.topic == CMD_VEL:
            self.drivers.add(client.id)
        self.changed.set()

    def on_client_unadvertise(self, client: Client, client_channel_id: int) -> None:
        channel = self.client_channels.pop((client.id, client_channel_id), None)
        if channel is not None and channel.topic == CMD_VEL:
            self.drivers.discard(client.id)
        self.changed.set()

    def on_message_data(self, client: Client, client_channel_id: int, data: bytes) -> None:
        channel = self.client_channels.get((client.id, client_channel_id))
        if channel is None or channel.topic not in (CMD_VEL, GRIPPER):
            return
        try:
            self.commands.put_nowait(_Received(channel.topic, channel.schema_name, bytes(data)))
        except queue.Full:
            self.dropped += 1


@dataclass
class ServeResult(SimRunResult):
    """What a served run did (``simulate --serve --json``): the fields ``perform --sim --json`` has."""

    duration_s: float
    steps: int
    commands: int  #: Twists obeyed (from clients)
    timeouts: int  #: steps a driving client did not command in time (the robot stopped)
    bad_commands: int
    url: str
    warnings: list[str]

    def to_json(self) -> dict[str, Any]:
        return {
            **self.run_json(),
            "duration_s": round(self.duration_s, 9),
            "steps": self.steps,
            "commands": self.commands,
            "timeouts": self.timeouts,
            "bad_commands": self.bad_commands,
            **self.object_json(),
            "url": self.url,
        }


class SimServer:
    """The served simulation (module docstring); :meth:`run` serves one run to its end."""

    def __init__(
        self,
        world_path: str | Path,
        url: str,
        situation: str | None = None,
        seed: int = 0,
        script: str | None = None,
        task: str | None = None,
    ) -> None:
        check_seed(seed)
        self.host, port = parse_serve_url(url)
        self.world = load_checked_world(world_path)
        if script is not None and script not in SCRIPTS:
            raise SemnetError(f"unknown script {script!r} (known: {', '.join(SCRIPTS)})")
        self.situation = situation or (SCRIPTS[script] if script else "blue-box")
        self.task = task or (script if script and script != "explore" else task_of(self.situation))
        self.seed, self.script = seed, script
        self.sim = Simulation(self.world, self.situation, seed, SCRIPT_GOALS.get(self.task))
        self.store = get_typestore(Stores.ROS2_HUMBLE)
        self.store.register(get_types_from_msg(READS_DEFINITION, READS_TYPE))
        self.listener = _Listener()
        self.context = Context()
        self.channels: dict[str, Channel] = {}
        self.encoder = _Encoder(self._channel, self._publish)
        for topic in RAW_TOPICS:  # every bag topic, advertised from the start
            if topic != CMD_TOPIC or script is not None:
                self.encoder.register(topic)
        self._channel(GRIPPER, STRING)
        self._channel(READS_TOPIC, READS_TYPE)
        self._channel(CLOCK_TOPIC, CLOCK_TYPE)
        try:
            self.server = foxglove.start_server(
                name="semnet simulator",
                host=self.host,
                port=port,
                capabilities=[Capability.ClientPublish, Capability.Time],
                supported_encodings=["cdr"],
                server_listener=self.listener,  # type: ignore[arg-type]  # (a Protocol the SDK's stubs type nominally)
                context=self.context,
            )
        except RuntimeError as exc:
            raise SemnetError(f"cannot serve on {url} ({exc})") from None
        self.url = f"ws://{self.host}:{self.server.port}"
        self.gripper = "open"
        self.commands = self.timeouts = self.bad = 0

    # ------------------------------------------------------------------ channels
    def _channel(self, topic: str, msgtype: str) -> Channel:
        channel = self.channels.get(topic)
        if channel is None:
            text = READS_DEFINITION if msgtype == READS_TYPE else self.store.generate_msgdef(msgtype, ros_version=2)[0]
            schema = Schema(name=msgtype, encoding="ros2msg", data=text.encode())
            channel = Channel(topic, schema=schema, message_encoding="cdr", context=self.context)
            self.channels[topic] = channel
        return channel

    def _publish(self, topic: str, msgtype: str, t_ns: int, data: bytes) -> None:
        self._channel(topic, msgtype).log(data, log_time=t_ns)

    def _observe(self, obs: Observation) -> None:
        """One control step's messages; then, when no tutor's command is to follow at the
        same time, the clock (:meth:`_clock`)."""
        stamp_ns = obs.t_ns + self.encoder.offset_ns
        for topic, t_ns, msg in obs.messages(foxglove=False):
            self.encoder.write(topic, t_ns, msg)
            if topic == RFID_TOPIC:
                reads = self.store.types[READS_TYPE](
                    tags=list(msg["tags"]), strength=np.asarray(msg["strength"], dtype=np.float32)
                )
                data = bytes(self.store.serialize_cdr(reads, READS_TYPE))
                self._publish(READS_TOPIC, READS_TYPE, t_ns + self.encoder.offset_ns, data)
        if self.script is None:  # the gripper's state, as the robot reports it (a tutor's run: its commands)
            state = self.store.types[STRING](data=obs.gripper)
            self._publish(GRIPPER, STRING, stamp_ns, bytes(self.store.serialize_cdr(state, STRING)))
            self._clock(obs.t_ns)

    def _clock(self, t_ns: int) -> None:
        """The clock at ``t_ns``: every message up to it has been sent (a tutor's command at
        ``t_ns`` included), so a client may take everything up to it."""
        stamp_ns = t_ns + self.encoder.offset_ns
        sec, nanosec = divmod(stamp_ns, NS_PER_S)
        clock = self.store.types[CLOCK_TYPE](
            clock=self.store.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
        )
        self._publish(CLOCK_TOPIC, CLOCK_TYPE, stamp_ns, bytes(self.store.serialize_cdr(clock, CLOCK_TYPE)))
        self.server.broadcast_time(stamp_ns)

    # ------------------------------------------------------------------ commands
    def _decode(self, received: _Received) -> tuple[str, Any] | None:
        try:
            msg: Any = self.store.deserialize_cdr(received.data, received.msgtype)
        except (SerdeError, KeyError, IndexError, ValueError):
            self.bad += 1
            return None
        if received.topic == CMD_VEL:
            twist = msg.twist if received.msgtype.endswith("TwistStamped") else msg
            v, w = float(twist.linear.x), float(twist.angular.z)
            if not (math.isfinite(v) and math.isfinite(w)):
                self.bad += 1
                return None
            return "twist", (v, w)
        data = msg.data
        if isinstance(data, bool):
            return "gripper", "closed" if data else "open"
        state = str(data).strip().lower()
        if state not in ("open", "closed"):
            self.bad += 1
            return None
        return "gripper", state

    def _wait_command(self, timeout: float) -> Command:
        """The next driving command: gripper messages first, then the Twist that ends it."""
        deadline = time.monotonic() + timeout
        while not stop_requested():
            left = deadline - time.monotonic()
            if left <= 0 or not self.listener.drivers:
                break
            try:
                received = self.listener.commands.get(timeout=min(left, 0.1))
            except queue.Empty:
                continue
            decoded = self._decode(received)
            if decoded is None:
                continue
            kind, value = decoded
            if kind == "gripper":
                self.gripper = value
                continue
            self.commands += 1
            return Command(value[0], value[1], self.gripper, "remote")
        self.timeouts += 1
        return Command(0.0, 0.0, self.gripper, "stop")

    def _wait_for_client(self, timeout: float | None) -> bool:
        deadline = None if timeout is None else time.monotonic() + timeout
        while not stop_requested():
            ready = bool({RFID_TOPIC, READS_TOPIC} & self.listener.subscribed) and (
                self.script is not None or self.listener.drivers
            )
            if ready:
                return True
            if deadline is not None and time.monotonic() > deadline:
                return False
            self.listener.changed.wait(0.05)
            self.listener.changed.clear()
        return False

    # ------------------------------------------------------------------ the run
    def run(
        self,
        duration: float = 120.0,
        speed: float = 1.0,
        step_timeout: float = DEFAULT_STEP_TIMEOUT,
        wait_s: float | None = None,
    ) -> ServeResult:
        check_run_length(duration, "--duration")
        if not (math.isfinite(speed) and speed >= 0):
            raise ParameterError(f"--speed must be a number >= 0 (0: as fast as it goes), got {speed:g}")
        warnings: list[str] = []
        sim = self.sim
        end_ns = round(duration * NS_PER_S)
        period = sim.control_period_ns
        tutor = Tutor(sim, make_plan(self.script, sim)) if self.script is not None else None
        success_ns: int | None = None
        steps = 0
        try:
            if not self._wait_for_client(wait_s):
                warnings.append("no client came: nothing was served")
                obs = sim.reset(self.seed)
            else:
                obs = sim.reset(self.seed)
                self._observe(obs)
                started = time.monotonic()
                while not stop_requested():
                    if sim.task_succeeded() and success_ns is None and self.task != "explore":
                        success_ns = obs.t_ns
                        if tutor is None:  # a driven run ends with its task (as perform --sim's)
                            break
                    # a tutor's run covers [0, duration) as simulate's log does; a driven one
                    # ends as perform --sim's
                    if sim.t_ns + period > end_ns or (tutor is not None and sim.t_ns + period == end_ns):
                        break
                    if tutor is not None:
                        command = tutor.command(obs)
                        self.encoder.write(CMD_TOPIC, sim.t_ns, command.to_msg())
                        self._clock(sim.t_ns)
                    elif self.listener.drivers:
                        command = self._wait_command(step_timeout)
                    else:
                        command = Command(0.0, 0.0, self.gripper, "stop")
                    obs = sim.step(command)
                    steps += 1
                    self._observe(obs)
                    if speed > 0:
                        delay = started + obs.t_ns / NS_PER_S / speed - time.monotonic()
                        if delay > 0:
                            time.sleep(delay)
                if tutor is not None:
                    self._clock(obs.t_ns)  # the last step's messages are out (no command follows them)
                if stop_requested():
                    warnings.append(f"interrupted ({stop_requested()}) at {obs.t:.6g} s")
                time.sleep(0.2)  # let the last frames reach the clients before the server closes
        finally:
            self.server.stop()
        if self.listener.dropped:
            warnings.append(f"{self.listener.dropped} client message(s) dropped: sent faster than the robot stepped")
        return ServeResult(
            **sim_outcome(self.world.name, self.situation, self.task, self.seed, sim, success_ns),
            duration_s=obs.t_ns / NS_PER_S,
            steps=steps,
            commands=self.commands,
            timeouts=self.timeouts,
            bad_commands=self.bad,
            url=self.url,
            warnings=warnings,
        )

    def stop(self) -> None:
        self.server.stop()


def serve_simulation(
    world_path: str | Path,
    url: str,
    situation: str | None = None,
    seed: int = 0,
    script: str | None = None,
    duration: float | None = None,
    speed: float = 1.0,
    task: str | None = None,
    on_ready: Callable[[str], None] | None = None,
    out: str | Path | None = None,
) -> ServeResult:
    """``semnet simulate --serve URL``: serve one run (module docstring) of at most
    ``duration`` seconds (default :data:`DEFAULT_DURATION`); ``on_ready`` is told the
    address served (the port chosen when the URL's is 0) before the run starts. A served
    run writes no log (``out`` must be None): a client records it."""
    if out is not None:
        raise ParameterError("--serve serves the run live; record it with semnet record-demo --live, not --out")
    duration = DEFAULT_DURATION if duration is None else duration
    check_run_length(duration, "--duration")
    server = SimServer(world_path, url, situation, seed, script, task)
    if on_ready is not None:
        on_ready(server.url)
    return server.run(duration, speed)
