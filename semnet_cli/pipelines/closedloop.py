"""Closed loop: the simulated robot under semnet's control (``semnet perform --sim``).

Every control period (0.1 s in the demo world) the simulator's observation is read the
way a recorded log is read by ``perform``:

1. its messages feed perception and activation on the network's activation grid (the
   paper's demo: 1 Hz) and the event sampler on the low-level grid (10 Hz by default);
2. at an activation sample, equation 6 and the thresholds give the candidate contexts;
3. at a low-level sample, the controller (:class:`semnet_cli.lowlevel.control.ContextController`)
   observes the event, recognises the behaviour among the candidates, and its library
   proposes the action; with no candidate, the normal-state library learned from the
   history sessions proposes (the robot goes about its routine until a context triggers);
4. the action's canonical command (:meth:`semnet_cli.sim.simulation.Simulation.command`) drives
   the robot for the next control period (between two low-level samples it is repeated).

Nothing else moves the robot: no planner, no scripted motion, and the controller sees only
the laser, the gripper state it commanded and the RFID reads (never poses or object
positions). The run ends when the task succeeds (the situation's object lies wholly inside
the delivery room) or at ``max_duration``. The log holds the raw topics, ``/cmd`` (what the
controller commanded), ``/semnet/activation``, ``/semnet/contexts`` and ``/semnet/action``;
the same network, world, situation and seed give a byte-identical file.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from semnet_cli.core.activation import ActivationEngine
from semnet_cli.core.network import Network
from semnet_cli.core.perception import Perception
from semnet_cli.core.report import (
    ContextReport,
    Segment,
    contexts_message,
    controller_json,
    extend_recognition,
    update_reports,
)
from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import refuse_inputs
from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.sampling import Sample, SampleGrid
from semnet_cli.io.topics import ACTION_TOPIC, ACTIVATION_TOPIC, CMD_TOPIC, CONTEXTS_TOPIC, RAW_TOPICS, RFID_TOPIC
from semnet_cli.lowlevel.control import NORMAL
from semnet_cli.lowlevel.driver import LowLevelDriver, Tick
from semnet_cli.pipelines.lowlevel_model import network_low_level
from semnet_cli.pipelines.simulate import check_run_length, check_seed, read_world, world_files
from semnet_cli.pipelines.stream import ActivationJson, SampleActivation
from semnet_cli.sim.foxglove import FOXGLOVE_LASER_SCAN_SCHEMA, FOXGLOVE_SCAN_TOPIC
from semnet_cli.sim.simulation import ACTIONS, Simulation
from semnet_cli.sim.tutors import SCRIPTS, script_goal, script_radius
from semnet_cli.sim.world import World

DEFAULT_MAX_DURATION = 120.0
CLOSED_LOOP_METADATA = "semnet.closed_loop"


def task_of(situation: str, world: World | None = None) -> str:
    """The task a situation is judged by: the script whose default situation it is (the
    world file's ``scripts`` first, then the built-in defaults) and that delivers elsewhere
    than the task's room, else Moving Object (the demo's test situations put their object
    in the box's place)."""
    for script, default in SCRIPTS.items():
        if script in ("explore", "moving-object"):
            continue
        spec = world.scripts.get(script) if world is not None else None
        if spec is not None and spec.situation is not None:
            default = spec.situation
        if default == situation:
            return script
    return "moving-object"


@dataclass(frozen=True)
class Handling:
    """One grasp or release of an object during a run: when, which object, the room the
    object was in at that moment (None outside every room), and the context in control
    (None: the normal state). The bench reads from these whether the object was ever
    held and where it was let go (docs/closed_loop.md)."""

    t_s: float
    kind: str  #: ``grasp`` or ``release``
    object: str
    room: str | None
    context: str | None

    def to_json(self) -> dict[str, Any]:
        return {"t_s": round(self.t_s, 9), "kind": self.kind, "object": self.object, "room": self.room,
                "context": self.context}  # fmt: skip


@dataclass
class SimRunResult:
    """The fields every result of a run of the simulator has (:func:`sim_outcome`): the
    closed loop's (``perform --sim``) and the served run's (``simulate --serve``)."""

    world: str
    situation: str
    task: str
    deliver_to: str
    seed: int
    succeeded: bool
    success_s: float | None
    distance_m: float
    blocked_steps: int
    holding: str | None
    object_at: list[float] | None

    def run_json(self) -> dict[str, Any]:
        """The first fields of the run's JSON summary: which run it was and whether the task
        succeeded (``perform --sim --json`` and ``simulate --serve --json`` alike)."""
        return {
            "world": self.world,
            "situation": self.situation,
            "task": self.task,
            "deliver_to": self.deliver_to,
            "seed": self.seed,
            "succeeded": self.succeeded,
            "success_s": None if self.success_s is None else round(self.success_s, 9),
        }

    def object_json(self) -> dict[str, Any]:
        """What became of the robot and the object, in the run's JSON summary."""
        return {
            "distance_m": round(self.distance_m, 3),
            "blocked_steps": self.blocked_steps,
            "holding": self.holding,
            "object_at": self.object_at,
        }


def sim_outcome(
    world: str, situation: str, task: str, seed: int, sim: Simulation, success_ns: int | None
) -> dict[str, Any]:
    """A simulated run's :class:`SimRunResult` fields, read from its simulation at the end."""
    body = sim.bodies[0] if sim.bodies else None
    return {
        "world": world,
        "situation": situation,
        "task": task,
        "deliver_to": sim.deliver_to,
        "seed": seed,
        "succeeded": success_ns is not None,
        "success_s": None if success_ns is None else success_ns / NS_PER_S,
        "distance_m": sim.distance,
        "blocked_steps": sim.blocked_steps,
        "holding": sim.holding,
        "object_at": None if body is None else [round(body.x, 3), round(body.y, 3)],
    }


@dataclass
class ClosedLoopResult(SimRunResult):
    """What one closed-loop run did (``perform --sim --json``)."""

    duration_s: float
    samples: int
    ticks: int
    contexts: dict[str, ContextReport]
    recognition: list[Segment]
    actions: dict[str, int]
    fallbacks: int
    normal_ticks: int  #: ticks with no candidate context (the normal-state library in control)
    control: dict[str, int] = field(default_factory=dict)  #: ticks each context was in control
    carried_by: str | None = None  #: the context in control at the last tick an object was held
    handling: list[Handling] = field(default_factory=list)
    out: str | None = None
    warnings: list[str] = field(default_factory=list)

    @property
    def ever_held(self) -> bool:
        """Whether the robot grasped an object at some point of the run."""
        return any(h.kind == "grasp" for h in self.handling)

    @property
    def ran(self) -> str | None:
        """The behaviour that ran: the one that carried the object last (in control at the
        last tick it was held: it decides where the object goes), else the one in control
        the most ticks (None: no context was ever in control)."""
        if self.carried_by is not None:
            return self.carried_by
        named = {c: n for c, n in self.control.items() if c != NORMAL}
        return max(sorted(named), key=lambda c: named[c]) if named else None

    @property
    def releases(self) -> list[Handling]:
        return [h for h in self.handling if h.kind == "release"]

    def to_json(self) -> dict[str, Any]:
        return {
            **self.run_json(),
            "samples": self.samples,
            "duration_s": round(self.duration_s, 9),
            "ticks": self.ticks,
            **controller_json(self.contexts, self.recognition, self.actions, self.fallbacks, self.normal_ticks),
            **self.object_json(),
            "ran": self.ran,
            "control": dict(sorted(self.control.items())),
            "handling": [h.to_json() for h in self.handling],
            "out": self.out,
        }


def _check_rate(period_ns: int, control_ns: int, what: str, rate: float, control_rate: float) -> None:
    """A grid may not be finer than the control period: the robot's state changes once per control step."""
    if period_ns < control_ns:
        raise SemnetError(
            f"the network's {what} rate ({rate:g} Hz) must not exceed "
            f"the simulator's control rate ({control_rate:g} Hz)"
        )


def _due(grid: SampleGrid, t_ns: int, control_ns: int) -> int | None:
    """The grid's sample time within this control step, [t_ns, t_ns + control_ns), if one falls in it.

    A sample at time g holds what was observed up to g; in a control step nothing changes
    between t_ns and the next step, so the sample is taken with this step's observation,
    exactly as ``perform`` would sample the run's log."""
    if not grid.started:
        grid.start(t_ns)
    due = list(grid.due(t_ns + control_ns))
    return due[-1] if due else None


class ClosedLoop:
    """One closed-loop run; :meth:`run` steps it to the end (see the module docstring)."""

    def __init__(self, network: Network, world: World, situation: str, seed: int, task: str | None = None) -> None:
        low = network_low_level(network)
        if low is None:
            raise SemnetError(
                "the network has no PSL library for every context: learn it from demonstrations with /cmd",
                network.source,
            )
        self.task = task or task_of(situation, world)
        if self.task not in SCRIPTS or self.task == "explore":
            raise SemnetError(f"unknown task {self.task!r} (known: {', '.join(s for s in SCRIPTS if s != 'explore')})")
        self.network, self.world, self.low, self.seed = network, world, low, seed
        self.sim = Simulation(world, situation, seed, script_goal(world, self.task), script_radius(world, self.task))
        control_ns = self.sim.control_period_ns
        _check_rate(network.params.period_ns, control_ns, "activation", network.params.rate, world.control_rate)
        _check_rate(low.period_ns, control_ns, "PSL", low.rate, world.control_rate)
        self.recognizer = network.recognizer()
        self.reports = {
            n: ContextReport(a_max=network.contexts[n].a_max, threshold=network.contexts[n].threshold)
            for n in self.recognizer.names
        }
        self.segments: list[Segment] = []
        self.activation_json = ActivationJson(network.ontology)  #: the /semnet/activation messages' JSON
        self.perception = Perception(network.ontology, network.params, "<simulation>")
        self.engine = ActivationEngine(network.ontology, network.params)
        self.driver = LowLevelDriver(low)
        self.actions: Counter[str] = Counter()
        self.fallbacks = 0
        self.normal_ticks = 0
        self.control: Counter[str] = Counter()
        self.handling: list[Handling] = []
        self.in_control: str | None = None
        self.carried_by: str | None = None
        self.samples = 0
        self.ticks = 0

    def run(self, max_duration: float, writer: LogWriter | None) -> ClosedLoopResult:
        check_run_length(max_duration, "--max-duration")
        end_ns = round(max_duration * NS_PER_S)
        self.engine.reset()
        self.driver.reset()
        obs = self.sim.reset(self.seed)
        window: list[LogMessage] = []
        latest: dict[str, LogMessage] = {}
        candidates: dict[str, float] = {}
        action = "stop"
        success_ns: int | None = None
        control_ns = self.sim.control_period_ns
        activation_grid, psl_grid = SampleGrid(self.network.params.period_ns), SampleGrid(self.low.period_ns)
        for _ in range(end_ns // control_ns + 1):
            t_ns = obs.t_ns
            for topic, t, body in obs.messages(foxglove=writer is not None):
                if writer is not None:
                    writer.write(topic, t, body)
                if topic == FOXGLOVE_SCAN_TOPIC:
                    continue
                message = LogMessage(topic, t, body)
                window.append(message)
                latest[topic] = message
                self.driver.take(message)
            states = None
            sample_ns = _due(activation_grid, t_ns, control_ns)
            if sample_ns is not None:
                states, candidates, item = self._activation(sample_ns, window, latest)
                window = []
            tick_ns = _due(psl_grid, t_ns, control_ns)
            tick = None if tick_ns is None else self._tick(tick_ns, candidates)
            if tick is not None:
                action = tick.decision.action if tick.decision.action in ACTIONS else "stop"
            if states is not None:
                self._report(states, candidates, tick, item.sample.t_ns, item, writer)
            if tick is not None and writer is not None:
                writer.write(
                    ACTION_TOPIC,
                    tick.t_ns,
                    {
                        "tick": self.ticks - 1,
                        "sample": self.samples - 1,
                        "context": tick.decision.selected,
                        "action": action,
                        "fallback": tick.decision.fallback,
                        "new_event": tick.new_event,
                    },
                )
            if self.sim.task_succeeded():
                success_ns = t_ns
                break
            if t_ns + control_ns > end_ns:
                break
            command = self.sim.command(action)
            self.driver.take(LogMessage(CMD_TOPIC, t_ns, command.to_msg()))  # the events carry the robot's own commands
            if writer is not None:
                writer.write(CMD_TOPIC, t_ns, command.to_msg())
            held = self.sim.holding
            obs = self.sim.step(command)
            self._handled(held, obs.t_ns)
        return self._result(success_ns, obs.t_ns)

    def _activation(
        self, t_ns: int, window: list[LogMessage], latest: dict[str, LogMessage]
    ) -> tuple[Any, dict[str, float], SampleActivation]:
        sample = Sample(self.samples, t_ns, [m for m in window if m.topic == RFID_TOPIC], dict(latest), window)
        sources, stimulus = self.perception.sources(sample)
        activation = self.engine.step(sources, stimulus)
        item = SampleActivation(0, sample, sources, activation, self.engine.activation)
        states = self.recognizer.evaluate(self.engine.activation)
        self.samples += 1
        return states, {s.name: s.ratio for s in states if s.candidate}, item

    def _handled(self, before: str | None, t_ns: int) -> None:
        """Note a grasp or a release that the last step made."""
        after = self.sim.holding
        if after == before:
            return
        for kind, name in (("release", before), ("grasp", after)):
            if name is not None:
                x, y, _ = self.sim.object_pose(name)
                room = self.world.room_at(x, y)
                self.handling.append(Handling(t_ns / NS_PER_S, kind, name, room, self.in_control))

    def _tick(self, t_ns: int, candidates: dict[str, float]) -> Tick:
        tick = self.driver.tick(t_ns, candidates)
        self.in_control = tick.decision.selected
        if self.sim.holding is not None:
            self.carried_by = self.in_control
        self.control[tick.decision.selected or NORMAL] += 1
        self.ticks += 1
        self.actions[str(tick.decision.action)] += 1
        self.fallbacks += bool(tick.decision.fallback)
        self.normal_ticks += tick.decision.selected is None
        return tick

    def _report(
        self,
        states: Any,
        candidates: dict[str, float],
        tick: Tick | None,
        t_ns: int,
        item: SampleActivation,
        writer: LogWriter | None,
    ) -> None:
        selected = tick.decision.selected if tick is not None else self.driver.recognise(candidates)
        update_reports(self.reports, states, selected, t_ns)
        period_s = self.network.params.period_ns / NS_PER_S
        extend_recognition(self.segments, selected, t_ns / NS_PER_S, period_s)
        if writer is not None:
            writer.write_data(ACTIVATION_TOPIC, t_ns, self.activation_json.encode(item, self.samples - 1))
            writer.write(CONTEXTS_TOPIC, t_ns, contexts_message(states, selected, self.samples - 1))

    def _result(self, success_ns: int | None, end_ns: int) -> ClosedLoopResult:
        sim = self.sim
        return ClosedLoopResult(
            **sim_outcome(self.world.name, sim.situation, self.task, self.seed, sim, success_ns),
            duration_s=end_ns / NS_PER_S,
            samples=self.samples,
            ticks=self.ticks,
            contexts=self.reports,
            recognition=self.segments,
            actions=dict(self.actions),
            fallbacks=self.fallbacks,
            normal_ticks=self.normal_ticks,
            control=dict(self.control),
            carried_by=self.carried_by,
            handling=list(self.handling),
        )


def run_closed_loop(
    network: Network,
    world_path: str | Path,
    situation: str,
    seed: int = 0,
    max_duration: float = DEFAULT_MAX_DURATION,
    out: str | Path | None = None,
    task: str | None = None,
) -> ClosedLoopResult:
    """Run the simulated robot under the network's control; optionally write the MCAP log
    (atomically: on any error nothing is left at ``out``, which may be none of the files
    read: the network's, the world's and its ontology's)."""
    check_seed(seed)
    check_run_length(max_duration, "--max-duration")
    world, world_digest = read_world(world_path)
    inputs: list[str | Path] = [network.source, *world_files(world_path, world)]
    if out is not None:
        refuse_inputs(out, inputs)  # before the run, not after it
    loop = ClosedLoop(network, world, situation, seed, task)
    if out is None:
        return loop.run(max_duration, None)
    writer = LogWriter(out, inputs=inputs)
    try:
        for topic in RAW_TOPICS:
            writer.register(topic)
        writer.register(FOXGLOVE_SCAN_TOPIC, FOXGLOVE_LASER_SCAN_SCHEMA, "foxglove.LaserScan")
        for topic in (ACTIVATION_TOPIC, CONTEXTS_TOPIC, ACTION_TOPIC):
            writer.register(topic)
        result = loop.run(max_duration, writer)
        writer.add_metadata(
            CLOSED_LOOP_METADATA,
            {
                "world": world.name,
                "world_sha256": world_digest,
                "network_sha256": _network_digest(network),
                "situation": situation,
                "task": result.task,
                "seed": str(seed),
                "max_duration_s": repr(float(max_duration)),
                "succeeded": str(result.succeeded).lower(),
                "success_s": "" if result.success_s is None else repr(result.success_s),
            },
        )
    except BaseException:
        writer.abort()
        raise
    writer.close()
    result.out = str(out)
    return result


def _network_digest(network: Network) -> str:
    source = Path(network.source)
    return hashlib.sha256(source.read_bytes()).hexdigest() if source.is_file() else ""
