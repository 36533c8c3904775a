"""Per-session summaries for ``learn`` (docs/performance.md, "Session summaries"): what a
worker process computes from one session log, and how the summaries merge.

A :class:`SessionSummary` holds everything ``learn`` needs of one session:

* the statistics of its activation samples (:class:`SessionStats`), laid on the phase's
  grid of batches: the session's samples before its first batch boundary and after its
  last one as they are, and every full batch between them summed
  (:class:`semnet_cli.core.statistics.BatchSums`). Merging a phase's sessions in order
  (:func:`merge_phase`) replays exactly what one accumulator reading all of them would
  do (docs/model.md §5): the same batches, the same Chan updates, the same bits;
* its low-level events, as PSL trains on them (docs/model.md §7: sampled at the low-level
  rate, one per change, a demonstration without its idle end), held compactly
  (:class:`semnet_cli.lowlevel.events.EventRun`). PSL itself is trained in one process, in
  session order: its hypotheses depend on the order of its training events.

A session's place on the grid (``offset``: the samples of the phase before it) comes from
the sample counts the sessions record; a session whose count does not match, or a phase
re-derived at another rate, is summed in one process instead (the same bits, no
parallelism). ``learn --jobs N`` computes the summaries in N processes; ``--jobs 1``
computes the same summaries one after the other, so both write the same bytes.
``learn --cluster`` runs the same :func:`summarise_session` per log on a Dask cluster
(:mod:`semnet_cli.pipelines.cluster`), through the same :class:`TaskRunner` interface.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import takewhile
from typing import Any, Protocol, TypeVar

import numpy as np

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.moments import MomentTap, SessionMoments
from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.core.statistics import BatchSums, PhaseAccumulator, PhaseSummary
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.io.stop import signals_held
from semnet_cli.io.topics import ACTIVATION_TOPIC, CMD_TOPIC, RAW_TOPICS
from semnet_cli.lowlevel.events import EventRun, iter_changes, iter_trim_idle
from semnet_cli.lowlevel.model import LowLevelSettings
from semnet_cli.lowlevel.sampler import iter_events
from semnet_cli.pipelines.inputs import InputRun
from semnet_cli.pipelines.stream import RunStats, activation_stream
from semnet_cli.pipelines.workers import WorkerPool

SUMMARY_VERSION = 2


@dataclass(frozen=True)
class SessionTask:
    """What to summarise of one session: its activation statistics always, its low-level
    events when ``low_level`` is given (trimmed of its idle end when ``trim``)."""

    path: str
    params: ActivationParams
    recompute: bool  #: re-derive activation from the raw topics (parameters overridden)
    low_level: LowLevelSettings | None = None
    trim: bool = False
    activation: bool = True  #: whether to read its activation at all
    offset: int = 0  #: samples of its phase before it (its place on the grid of batches)
    batch: int = 2048  #: the accumulator's batch size


def _sample_dict(sample: SparseActivation) -> list[list[Any]]:
    return [sample.index.tolist(), sample.values.tolist()]


def _sample_of(data: list[list[Any]]) -> SparseActivation:
    return SparseActivation(np.array(data[0], dtype=np.int64), np.array(data[1], dtype=np.float64))


@dataclass(frozen=True)
class SessionStats:
    """A session's activation samples on its phase's grid of batches (module docstring):
    ``head`` (the samples before the first boundary at or after ``offset``), ``batches``
    (each full batch summed), ``tail`` (the samples after the last full batch)."""

    offset: int
    samples: int
    head: tuple[SparseActivation, ...]
    batches: tuple[BatchSums, ...]
    tail: tuple[SparseActivation, ...]

    @staticmethod
    def of(samples: Iterable[SparseActivation], size: int, offset: int, batch: int) -> SessionStats:
        head_length = (-offset) % batch
        head: list[SparseActivation] = []
        buffer: list[SparseActivation] = []
        batches: list[BatchSums] = []
        count = 0
        for sample in samples:
            count += 1
            if len(head) < head_length:
                head.append(sample)
                continue
            buffer.append(sample)
            if len(buffer) == batch:
                batches.append(BatchSums.of(buffer, size))
                buffer = []
        return SessionStats(offset, count, tuple(head), tuple(batches), tuple(buffer))

    def to_dict(self) -> dict[str, Any]:
        return {
            "offset": self.offset,
            "samples": self.samples,
            "head": [_sample_dict(s) for s in self.head],
            "batches": [b.to_dict() for b in self.batches],
            "tail": [_sample_dict(s) for s in self.tail],
        }

    @staticmethod
    def from_dict(data: dict[str, Any]) -> SessionStats:
        return SessionStats(
            int(data["offset"]),
            int(data["samples"]),
            tuple(_sample_of(s) for s in data["head"]),
            tuple(BatchSums.from_dict(b) for b in data["batches"]),
            tuple(_sample_of(s) for s in data["tail"]),
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SessionStats) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class SessionSummary:
    """One session, summarised (module docstring); ``events`` is None when the session
    holds no ``/cmd`` (it cannot train PSL) or its events were not asked for."""

    path: str
    activation: SessionStats
    commands: bool
    events: EventRun | None = None
    moments: SessionMoments | None = None  #: the session's moments (``--test effective``)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data, exactly as it reads back (:meth:`from_dict`)."""
        from semnet_cli.lowlevel.psl_format import event_to_json

        events = None
        if self.events is not None:
            events = {
                "codebook": [event_to_json(e) for e in self.events.codebook],
                "ids": self.events.ids.tolist(),
            }
        return {
            "version": SUMMARY_VERSION,
            "path": self.path,
            "activation": self.activation.to_dict(),
            "commands": self.commands,
            "events": events,
            "moments": None if self.moments is None else self.moments.to_dict(),
        }

    @staticmethod
    def from_dict(data: dict[str, Any]) -> SessionSummary:
        from semnet_cli.lowlevel.psl_format import as_event, event_from_json

        events = data.get("events")
        run = None
        if events is not None:
            codebook = tuple(as_event(event_from_json(e), SemnetError) for e in events["codebook"])
            run = EventRun(codebook, np.array(events["ids"], dtype=np.int32))
        moments = data.get("moments")
        return SessionSummary(
            data["path"],
            SessionStats.from_dict(data["activation"]),
            bool(data["commands"]),
            run,
            None if moments is None else SessionMoments.from_dict(moments),
        )


def merge_phase(stats: Iterable[SessionStats], size: int, batch: int = 2048) -> PhaseSummary | None:
    """A phase's statistics from its sessions' (in order): the replay of one accumulator
    over all their samples. None when a session is not where the grid puts it (its
    recorded sample count was not its real one): the caller then reads the phase itself."""
    accumulator = PhaseAccumulator(size, batch)
    for session in stats:
        if session.offset != accumulator.n + accumulator.pending:
            return None
        for sample in session.head:
            accumulator.add(sample)
        if session.batches and accumulator.pending:
            return None
        for sums in session.batches:
            accumulator.add_sums(sums)
        for sample in session.tail:
            accumulator.add(sample)
    return accumulator.summary()


def has_commands(path: str) -> bool:
    """Whether a session log holds a ``/cmd`` message (without one it cannot train PSL)."""
    return any(t.topic == CMD_TOPIC and t.count > 0 for t in summarize(path).topics)


def session_activations(
    ontology: Ontology, path: str, params: ActivationParams, recompute: bool
) -> Iterator[SparseActivation]:
    """A session's per-sample activations: as recorded, or re-derived from its raw topics."""
    if recompute:
        run = InputRun(path, read_messages(path, RAW_TOPICS))
        for item in activation_stream(ontology, params, [run], RunStats()):
            yield item.activation
        return
    index = ontology.index
    for message in read_messages(path, [ACTIVATION_TOPIC]):
        msg = message.msg
        try:
            positions = np.array([index[n] for n in msg["nodes"]], dtype=np.int64)
            values = np.array(msg["values"], dtype=np.float64)
        except (KeyError, TypeError, ValueError) as exc:
            raise SemnetError(f"{ACTIVATION_TOPIC} sample {msg.get('sample')}: bad message ({exc})", path) from None
        if len(positions) != len(values):
            raise SemnetError(f"{ACTIVATION_TOPIC} sample {msg.get('sample')}: nodes and values differ in length", path)
        order = np.argsort(positions, kind="stable")
        yield SparseActivation(positions[order], values[order])


def session_events(path: str, settings: LowLevelSettings, trim: bool = False) -> Iterator[Any]:
    """A session's low-level events as PSL trains on them, streamed from its raw topics."""
    events = iter_events(read_messages(path, RAW_TOPICS), settings.rate, settings.coding)
    if settings.changes_only:
        events = iter_changes(events)
    return iter_trim_idle(events) if trim else events


# --------------------------------------------------------------------- the workers' side

_ONTOLOGY: Ontology | None = None
_NETWORK: Network | None = None


def _set_context(ontology: Ontology | None, network: Network | None) -> None:
    global _ONTOLOGY, _NETWORK
    _ONTOLOGY, _NETWORK = ontology, network


def summarise_session(task: SessionTask) -> SessionSummary:
    """Summarise one session (the ontology is the worker's, set when it started)."""
    assert _ONTOLOGY is not None
    samples = session_activations(_ONTOLOGY, task.path, task.params, task.recompute) if task.activation else ()
    tap = MomentTap(_ONTOLOGY.size, task.batch)
    stats = SessionStats.of(tap.through(samples), _ONTOLOGY.size, task.offset, task.batch)
    moments = tap.result() if task.activation else None
    commands = has_commands(task.path)
    events = None
    if task.low_level is not None and commands:
        events = EventRun.of(session_events(task.path, task.low_level, task.trim))
    return SessionSummary(task.path, stats, commands, events, moments)


def events_before_contexts(task: tuple[str, LowLevelSettings]) -> EventRun | None:
    """The events of a demonstration before any context of the worker's network was a
    candidate (None when one never was): the session is read twice, streaming."""
    assert _NETWORK is not None
    path, settings = task
    network = _NETWORK
    recognizer = network.recognizer()
    start = None
    run = InputRun(path, read_messages(path, RAW_TOPICS))
    for item in activation_stream(network.ontology, network.params, [run], RunStats()):
        if any(state.candidate for state in recognizer.evaluate(item.dense)):
            start = item.sample.t_ns
            break
    if start is None:
        return None
    prefix = takewhile(lambda m: m.t_ns < start, read_messages(path, RAW_TOPICS))
    events = iter_events(prefix, settings.rate, settings.coding)
    return EventRun.of(iter_changes(events) if settings.changes_only else events)


T = TypeVar("T")
R = TypeVar("R")


def call_with_context(
    fn: Callable[[T], R], task: T, ontology: Ontology | None = None, network: Network | None = None
) -> R:
    """``fn(task)`` with the worker's ontology and network set to these (a cluster's
    workers are not started with them, as :class:`ProcessRunner`'s are: they get them
    with each task, sent once and cached on the worker)."""
    saved = (_ONTOLOGY, _NETWORK)
    _set_context(ontology, network)
    try:
        return fn(task)
    finally:
        _set_context(*saved)


class TaskRunner(Protocol):
    """What runs ``learn``'s per-session work: ``fn`` over the tasks, the results in task
    order, ``fn`` seeing ``ontology`` and ``network`` as its worker's. A process pool
    (:class:`ProcessRunner`, ``--jobs``) or a Dask cluster
    (:class:`semnet_cli.pipelines.cluster.DaskRunner`, ``--cluster``): the same summaries,
    merged the same way, so the same bytes. ``while_waiting``, if given, runs in this
    process once every task is submitted (with the fork start method every worker is
    forked by then, so no fork can catch it halfway, as one could a thread's import)."""

    def map(
        self,
        fn: Callable[[T], R],
        tasks: Sequence[T],
        ontology: Ontology | None,
        network: Network | None,
        while_waiting: Callable[[], None] | None = None,
    ) -> list[R]: ...


@dataclass(frozen=True)
class ProcessRunner:
    """``jobs`` worker processes on this machine (``learn --jobs``); one runs in this process."""

    jobs: int = 1

    def map(
        self,
        fn: Callable[[T], R],
        tasks: Sequence[T],
        ontology: Ontology | None,
        network: Network | None,
        while_waiting: Callable[[], None] | None = None,
    ) -> list[R]:
        if self.jobs <= 1 or len(tasks) <= 1:
            return [call_with_context(fn, task, ontology, network) for task in tasks]
        # the workers end with this call, whatever ends it (pipelines/workers.py)
        with WorkerPool[T, R](min(self.jobs, len(tasks)), _set_context, (ontology, network), task_path) as pool:
            results = pool.map(fn, tasks)
            if while_waiting is not None:
                with signals_held():  # an import cut by a signal would be an ImportError, not an abort
                    while_waiting()
            return list(results)


def task_path(task: object) -> str | None:
    """The session log a task reads (to name it when the task fails)."""
    if isinstance(task, SessionTask):
        return task.path
    if isinstance(task, tuple) and task and isinstance(task[0], str):
        return task[0]
    return None


def run_tasks(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    runner: int | TaskRunner,
    ontology: Ontology | None = None,
    network: Network | None = None,
    while_waiting: Callable[[], None] | None = None,
) -> list[R]:
    """``fn`` over the tasks, in order, on ``runner`` (a number: that many processes on this
    machine, :class:`ProcessRunner`), each worker knowing the ontology and network; this
    process runs ``while_waiting`` meanwhile, once every task is submitted."""
    chosen: TaskRunner = ProcessRunner(runner) if isinstance(runner, int) else runner
    return chosen.map(fn, tasks, ontology, network, while_waiting)
