"""Performing (docs/model.md §6): recognise learned contexts in a sensor stream.

Every sample goes through the same perception and activation as when learning (the
network file stores the parameters, sampling rate included); then, for each context c,
A_c (equation 6) and ratio_c = A_c / A_max_c. A context is a candidate when its ratio
reaches its threshold. Among candidates the low-level controller decides; without PSL
libraries the highest ratio wins (ties: the name that sorts first). The low-level
controller runs at its own rate (:class:`LowLevelPass`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from semnet_cli.core.context import ContextState
from semnet_cli.core.network import Network
from semnet_cli.core.report import ContextReport, Segment, contexts_message, extend_recognition, update_reports
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S, LogMessage, encode_json
from semnet_cli.io.sampling import Sample, SampleGrid
from semnet_cli.io.stop import stop_input_on_signals, stop_requested
from semnet_cli.io.topic_map import TopicMap
from semnet_cli.io.topics import ACTION_TOPIC, ACTIVATION_TOPIC, CMD_TOPIC, CONTEXTS_TOPIC, SCAN_TOPIC
from semnet_cli.lowlevel.driver import LowLevelDriver, Tick
from semnet_cli.lowlevel.evaluation import ActionAccuracy
from semnet_cli.lowlevel.model import LowLevelModel
from semnet_cli.pipelines.inputs import InputRun, LiveOptions, check_input_names, input_files, open_input
from semnet_cli.pipelines.lowlevel_model import network_low_level
from semnet_cli.pipelines.stream import SEMNET_TOPIC_PREFIX, ActivationJson, RunStats, activation_stream


@dataclass
class PerformSummary:
    """What ``perform`` found over the whole input."""

    samples: int
    duration_s: float
    contexts: dict[str, ContextReport]
    warnings: list[str] = field(default_factory=list)
    recognition: list[Segment] = field(default_factory=list)
    actions: dict[str, Any] | None = None  #: next-action accuracy vs the tutor's /cmd (PSL and baselines)
    low_level: bool = False

    def to_json(self) -> dict[str, Any]:
        return {
            "samples": self.samples,
            "duration_s": round(self.duration_s, 9),
            "contexts": {name: report.to_json() for name, report in self.contexts.items()},
            "controller": "psl" if self.low_level else "ratio",
            "recognition": [segment.to_json() for segment in self.recognition],
            "actions": self.actions,
        }


#: samples evaluated ahead of the low-level pass, whose scans are then coded together
BLOCK_SAMPLES = 64


@dataclass
class _Evaluated:
    """One activation sample as the low-level pass and the writer need it, once its
    contexts are evaluated (``activation``: its /semnet/activation message, when written)."""

    run: int
    offset_ns: int
    sample: Sample
    sample_no: int
    states: list[ContextState]
    activation: bytes | None


class LowLevelPass:
    """``perform``'s low-level side over a pooled input: PSL at its own rate.

    The controller steps on the low-level grid (``low_level.rate``, 10 Hz by default),
    which need not be the activation grid (the paper's demo samples activation at 1 Hz).
    Between two activation samples a tick uses the candidate contexts of the latest
    activation sample at or before it. A tick at time t is taken once every message up to
    t has been read, exactly as :func:`semnet_cli.lowlevel.sampler.events_from_messages` sampled the
    demonstrations for training; the run's last tick is the first at or after its last
    message.
    """

    def __init__(self, low: LowLevelModel, log_actions: bool = True) -> None:
        self.low = low
        self.log_actions = log_actions  #: form each tick's /semnet/action message (only a writer reads them)
        self.driver = LowLevelDriver(low)
        self.grid = SampleGrid(low.period_ns)
        self.accuracy = ActionAccuracy()
        self.commands_seen = False
        self.ticks = 0
        self.offset_ns = 0
        self.last_message_ns: int | None = None
        self.samples: deque[tuple[int, int, dict[str, float]]] = deque(maxlen=8)  #: (t_ns, sample no, candidates)
        self.last_tick: Tick | None = None
        self.pending: list[tuple[int, dict[str, Any]]] = []  #: /semnet/action messages not yet written

    def start_run(self, offset_ns: int) -> None:
        """A new run: fresh controller history, grid and pending prediction (counts are kept)."""
        self.driver.reset()
        self.accuracy.reset()
        self.grid = SampleGrid(self.low.period_ns)
        self.offset_ns = offset_ns
        self.last_message_ns = None
        self.samples.clear()
        self.last_tick = None

    def end_run(self) -> None:
        """Take the run's closing tick, if it is still due."""
        if self.last_message_ns is not None:
            t = self.grid.final(self.last_message_ns)
            if t is not None:
                self._tick(t)

    def precode(self, block: list[_Evaluated]) -> None:
        """Code the laser features of every scan of the block's samples at once
        (:meth:`EventSampler.precode`); a scan whose message does not decode is left to be
        read, and to fail, where it is taken."""
        scans = []
        for done in block:
            for message in done.sample.window:
                if message.topic != SCAN_TOPIC:
                    continue
                try:
                    msg = message.msg
                except SemnetError:  # (no context manager per scan: this runs for every one)
                    continue
                scans.append(msg)
        self.driver.sampler.precode(scans)

    def sample(self, sample: Any, sample_no: int, candidates: dict[str, float]) -> str | None:
        """Read one activation sample's messages, taking every tick they make due; returns
        the context selected at the sample (the decision of a tick at the same time, else
        the candidate whose library predicted best so far)."""
        grid, take = self.grid, self.driver.sampler.take
        next_ns = grid.next_ns if grid.started else None  # kept here: only a tick or the start moves it
        for message in sample.window:
            t_ns = message.t_ns
            if next_ns is None:
                grid.start(t_ns)
                next_ns = grid.next_ns
            while next_ns < t_ns:  # (most messages make no tick due)
                self._tick(grid.emit())
                next_ns = grid.next_ns
            take(message)
            if not self.commands_seen and message.topic == CMD_TOPIC:
                self.commands_seen = True
            self.last_message_ns = t_ns
        if self.last_message_ns is None:
            return None
        # the ticks up to the sample (or its last message), then at the sample itself: most
        # samples make none due, so the grid is asked only when its next time is reached
        before_sample = self.last_message_ns < sample.t_ns
        upto = min(self.last_message_ns, sample.t_ns)
        if grid.is_due(upto, inclusive=before_sample):
            for t in grid.due(upto, inclusive=before_sample):
                self._tick(t)
        self.samples.append((sample.t_ns, sample_no, candidates))
        # a tick at the sample's own time uses its candidates
        if not before_sample and grid.is_due(sample.t_ns, inclusive=True):
            for t in grid.due(sample.t_ns, inclusive=True):
                self._tick(t)
        if self.last_tick is not None and self.last_tick.t_ns == sample.t_ns:
            return self.last_tick.decision.selected
        return self.driver.recognise(candidates)

    def _candidates_at(self, t_ns: int) -> tuple[int, dict[str, float]]:
        for t, no, candidates in reversed(self.samples):
            if t <= t_ns:
                return no, candidates
        return -1, {}

    def _tick(self, t_ns: int) -> None:
        sample_no, candidates = self._candidates_at(t_ns)
        tick = self.driver.tick(t_ns, candidates)
        decision = tick.decision
        selected = decision.selected
        if tick.new_event and self.commands_seen:
            self.accuracy.observe(
                tick.event,
                decision.action if selected else None,
                self.low.baselines(selected) if selected else None,
            )
        if self.log_actions:
            self.pending.append(
                (
                    t_ns + self.offset_ns,
                    {
                        "tick": self.ticks,
                        "sample": sample_no,
                        "context": selected,
                        "action": _json_action(decision.action),
                        "fallback": decision.fallback,
                        "new_event": tick.new_event,
                    },
                )
            )
        self.ticks += 1
        self.last_tick = tick

    def take_pending(self) -> list[tuple[int, dict[str, Any]]]:
        out, self.pending = self.pending, []
        return out


def perform_runs(
    network: Network,
    runs: Iterable[InputRun],
    writer: LogWriter | None = None,
    on_sample: Callable[[int, int, int | None], None] | None = None,
) -> PerformSummary:
    """Stream runs through activation, context recognition and (with PSL libraries) the
    low-level controller at its own rate; optionally log every sample to ``writer``."""
    recognizer = network.recognizer()
    reports = {
        name: ContextReport(a_max=network.contexts[name].a_max, threshold=network.contexts[name].threshold)
        for name in recognizer.names
    }
    stats = RunStats()
    low = network_low_level(network)
    lowpass = LowLevelPass(low, log_actions=writer is not None) if low is not None else None
    segments: list[Segment] = []
    period_s = network.params.period_ns / NS_PER_S
    current_run = -1
    origin_ns: int | None = None  # perform's times count from the start of the pooled input
    shift_ns = 0
    sample_ns = 0

    def flush(block: list[_Evaluated]) -> None:
        nonlocal current_run, shift_ns, sample_ns
        if lowpass is not None:
            lowpass.precode(block)
        for done in block:
            if done.run != current_run:
                shift_ns = done.offset_ns - (origin_ns or 0)
                if lowpass is not None:
                    lowpass.end_run()
                    lowpass.start_run(shift_ns)
                current_run = done.run
            sample_ns = done.sample.t_ns + shift_ns
            states = done.states
            if lowpass is None:
                selected = recognizer.select_by_ratio(states)
            else:
                selected = lowpass.sample(
                    done.sample, done.sample_no, {st.name: st.ratio for st in states if st.candidate}
                )
            update_reports(reports, states, selected, sample_ns)
            extend_recognition(segments, selected, sample_ns / NS_PER_S, period_s)
            pending = lowpass.take_pending() if lowpass is not None else []  # drained every sample: bounded memory
            if writer is not None:
                _write_sample(writer, done, selected, sample_ns, pending)
        block.clear()

    block: list[_Evaluated] = []
    activation_json = ActivationJson(network.ontology)
    for item in activation_stream(network.ontology, network.params, runs, stats, on_sample):
        if origin_ns is None:
            origin_ns = item.pooled_ns
        sample_no = stats.samples - 1
        activation = activation_json.encode(item, sample_no) if writer is not None else None
        states = recognizer.evaluate(item.dense)  # (the dense vector is valid until the next sample)
        block.append(_Evaluated(item.run, item.offset_ns, item.sample, sample_no, states, activation))
        if len(block) == BLOCK_SAMPLES:
            flush(block)
    flush(block)
    if lowpass is not None:
        lowpass.end_run()
        if writer is not None:
            for t_ns, action in lowpass.take_pending():
                writer.write(ACTION_TOPIC, t_ns, action)
    actions = lowpass.accuracy.summary() if (lowpass is not None and lowpass.commands_seen) else None
    return PerformSummary(
        stats.samples, sample_ns / NS_PER_S, reports, stats.warnings, segments, actions, low is not None
    )


def perform_messages(network: Network, messages: Iterable[LogMessage]) -> PerformSummary:
    """Perform one run given as time-ordered messages (the Python API; nothing is written)."""
    return perform_runs(network, [InputRun("<messages>", iter(messages))])


def perform_log(
    network: Network,
    inputs: list[str],
    out: str | None = None,
    on_sample: Callable[[int, int, int | None], None] | None = None,
    topic_map: TopicMap | None = None,
    live: LiveOptions | None = None,
) -> PerformSummary:
    """Perform the ``--input``s (pooled; any raw log or bag, read with ``topic_map``); with
    ``out``, log every sample there (atomically; ``out`` may be neither an input nor the
    network file), its raw topics as semnet's JSON messages. A signal ends the input as its
    end would (:mod:`semnet_cli.io.stop`): what was performed is kept, and summarised."""
    check_input_names(inputs, topic_map, pooled=False)  # runs recognised one by one
    runs = (open_input(name, topic_map, live) for name in inputs)
    with stop_input_on_signals():
        if out is None:
            summary = perform_runs(network, runs, None, on_sample)
        else:
            with LogWriter(
                out, inputs=[network.source, *input_files(inputs, topic_map)], keep_on_interrupt=True
            ) as writer:
                summary = perform_runs(network, runs, writer, on_sample)
        if stop_requested():
            summary.warnings.append(f"interrupted ({stop_requested()}): performed the {summary.samples} sample(s) read")
    return summary


def _json_action(action: Any) -> Any:
    """Actions are strings in the standard coding; anything else is written as its text."""
    return action if action is None or isinstance(action, (str, int, float, bool)) else str(action)


def _write_sample(
    writer: LogWriter,
    item: _Evaluated,
    selected: str | None,
    sample_ns: int,
    actions: list[tuple[int, dict[str, Any]]],
) -> None:
    """The sample's raw messages and the actions of its ticks, merged in time order, then
    its activation and contexts."""
    offset = sample_ns - item.sample.t_ns
    raw = [
        (m.t_ns + offset, 0, i) for i, m in enumerate(item.sample.window) if not m.topic.startswith(SEMNET_TOPIC_PREFIX)
    ]
    ticks = [(t, 1, i) for i, (t, _) in enumerate(actions)]
    window = item.sample.window
    rows = [
        (window[i].topic, t_ns, window[i].data) if kind == 0 else (ACTION_TOPIC, t_ns, encode_json(actions[i][1]))
        for t_ns, kind, i in sorted(raw + ticks)
    ]
    assert item.activation is not None  # (formed when a writer is given)
    rows.append((ACTIVATION_TOPIC, sample_ns, item.activation))
    rows.append((CONTEXTS_TOPIC, sample_ns, encode_json(contexts_message(item.states, selected, item.sample_no))))
    writer.write_many(rows)
