"""Recording sessions (``record-history``, ``record-demo``): raw input -> session log.

A session log holds the raw topics it was made from, unchanged, plus one
``/semnet/activation`` message per sample (the nodes with non-zero activation) and a
``semnet.session`` metadata record saying what it is and with which ontology and
parameters it was made. Several inputs are pooled into one session: each is a run of its
own (perception and activation start afresh), laid one after the other in time.

Ctrl-C, SIGTERM and SIGHUP end a recording as the end of its input does
(:mod:`semnet_cli.io.stop`): the run's closing sample is taken and the log is finished,
valid and complete up to there, with its session record; nothing else is left behind.

Many inputs at once (:func:`record_sessions`, ``--out-dir``): one session per input,
recorded in parallel processes, each as if recorded alone (docs/scaling.md).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

from semnet_cli._version import __version__
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides, ActivationParams
from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.atomic import refuse_inputs, remove_temporaries_of, stamp
from semnet_cli.io.input_files import is_live
from semnet_cli.io.mcap_log import SESSION_METADATA, LogWriter
from semnet_cli.io.stop import Interrupted, stop_input_on_signals, stop_requested
from semnet_cli.io.topic_map import TopicMap, default_map
from semnet_cli.io.topics import ACTIVATION_TOPIC
from semnet_cli.pipelines.inputs import LiveOptions, check_input_names, expand_inputs, input_files, open_input
from semnet_cli.pipelines.sessions import SESSION_KINDS
from semnet_cli.pipelines.stream import SEMNET_TOPIC_PREFIX, ActivationJson, RunStats, activation_stream
from semnet_cli.pipelines.workers import WorkerPool


def session_record(
    ontology: Ontology,
    params: ActivationParams,
    kind: str,
    behavior: str | None,
    inputs: list[str],
    stats: RunStats,
    topic_map: TopicMap | None = None,
) -> dict[str, str]:
    """The ``semnet.session`` metadata record (strings only, as MCAP metadata requires);
    ``topic_map`` is the map the inputs were read with, ``topics`` what it bound in each."""
    return {
        "topic_map": (topic_map or default_map()).to_record(),
        "topics": json.dumps(stats.topics, sort_keys=True),
        "kind": kind,
        "behavior": behavior or "",
        "ontology": ontology.name,
        "ontology_digest": ontology.digest,
        "parameters": json.dumps(params.to_dict(), sort_keys=True),
        "rate": repr(params.rate),
        "samples": str(stats.samples),
        "runs": str(stats.runs),
        "inputs": json.dumps(inputs),
        "semnet_version": __version__,
    }


def record_session(
    ontology: Ontology,
    params: ActivationParams,
    inputs: list[str],
    out: str,
    kind: str,
    behavior: str | None = None,
    on_sample: Callable[[int, int, int | None], None] | None = None,
    topic_map: TopicMap | None = None,
    protect: Sequence[str] = (),
    whole_only: bool = False,
    live: LiveOptions | None = None,
) -> RunStats:
    """Record a session log from raw inputs; returns its counts.

    Inputs are read with ``topic_map`` (any raw log or bag, :mod:`semnet_cli.pipelines.inputs`),
    and the session holds semnet's JSON topics made from them (docs/model.md §8). Runs are
    laid one after the other in time (see :func:`activation_stream`). On bad input nothing is
    left at ``out``; on a signal or the end of stdin the samples so far are kept, as a valid
    log (module docstring). ``inputs`` other than ``-`` (and the ontology's files) are never
    overwritten: ``out`` may not be any of them, nor the topic map's file, nor any of
    ``protect`` (the other inputs of a batch, :func:`record_sessions`). ``whole_only`` (a
    batch's session): a signal aborts the session instead of ending its input, so that no
    session is left under its final name cut short.
    """
    if kind not in SESSION_KINDS:
        raise ValueError(f"unknown session kind {kind!r}")
    check_input_names(inputs, topic_map)
    stats = RunStats()
    runs = (open_input(name, topic_map, live) for name in inputs)
    protected = [*ontology.files, *input_files([*inputs, *protect], topic_map)]
    signals = nullcontext() if whole_only else stop_input_on_signals()
    with signals, LogWriter(out, inputs=protected, keep_on_interrupt=not whole_only) as writer:
        activation_json = ActivationJson(ontology)
        try:
            for item in activation_stream(ontology, params, runs, stats, on_sample):
                offset_ns = item.offset_ns
                rows = [
                    (m.topic, m.t_ns + offset_ns, m.data)
                    for m in item.sample.window
                    if not m.topic.startswith(SEMNET_TOPIC_PREFIX)
                ]
                rows.append((ACTIVATION_TOPIC, item.pooled_ns, activation_json.encode(item, stats.samples - 1)))
                writer.write_many(rows)
        except KeyboardInterrupt as exc:  # a second signal, or one the readers did not see
            if whole_only:
                raise
            stats.warnings.append(f"interrupted ({exc}): kept the {stats.samples} sample(s) recorded so far")
        else:
            if stop_requested():
                stats.warnings.append(
                    f"interrupted ({stop_requested()}): kept the {stats.samples} sample(s) recorded so far"
                )
        if stats.samples == 0:
            raise SemnetError("no samples: the input holds no messages", inputs[0] if inputs else None)
        writer.add_metadata(
            SESSION_METADATA, session_record(ontology, params, kind, behavior, inputs, stats, topic_map)
        )
    return stats


# --------------------------------------------------------------------- many inputs at once


def session_names(inputs: Sequence[str]) -> list[str]:
    """One session file name per input: its name without suffix (``run3.mcap`` ->
    ``run3.mcap``, a rosbag2 folder ``day1/`` -> ``day1.mcap``); when two inputs share a
    name, every name is the input's path from the inputs' common folder, ``-`` for ``/``
    (``robot1/day1.mcap`` -> ``robot1-day1.mcap``), and when that is still shared, with
    its suffix (``tour.bag``, ``tour.db3`` -> ``tour.bag.mcap``, ``tour.db3.mcap``)."""
    stems = [Path(name).stem for name in inputs]
    if len(set(stems)) < len(stems):
        paths = [Path(os.path.abspath(name)) for name in inputs]
        common = Path(os.path.commonpath([str(p) for p in paths]))
        relative = [p.relative_to(common) for p in paths]
        stems = ["-".join(r.with_suffix("").parts) if r.parts else p.stem for r, p in zip(relative, paths)]
        if len(set(stems)) < len(stems):  # tour.bag and tour.db3: the suffix tells them apart
            stems = ["-".join(r.parts) if r.parts else p.name for r, p in zip(relative, paths)]
    seen: dict[str, str] = {}
    for name, stem in zip(inputs, stems):
        if stem in seen:
            if os.path.abspath(seen[stem]) == os.path.abspath(name):
                raise ParameterError(f"given twice (also as {seen[stem]})", name)
            raise ParameterError(f"would be recorded to the same session as {seen[stem]}: rename one of them", name)
        seen[stem] = name
    return [f"{stem}.mcap" for stem in stems]


@dataclass(frozen=True)
class BatchItem:
    """One input of a batch and the session it becomes."""

    input: str
    out: str


@dataclass(frozen=True)
class _BatchJob:
    ontology: Ontology
    params: ActivationParams
    kind: str
    behavior: str | None
    topic_map: TopicMap | None
    protect: tuple[str, ...]


_JOB: _BatchJob | None = None


def _set_job(job: _BatchJob | None) -> None:
    global _JOB
    _JOB = job


def _record_one(item: BatchItem) -> RunStats:
    job = _JOB
    assert job is not None
    return record_session(
        job.ontology,
        job.params,
        [item.input],
        item.out,
        job.kind,
        job.behavior,
        None,
        job.topic_map,
        job.protect,
        whole_only=True,
    )


def plan_batch(
    ontology: Ontology, inputs: Sequence[str], out_dir: str | Path, topic_map: TopicMap | None = None
) -> list[BatchItem]:
    """The sessions a batch writes (:func:`session_names`), checked before any is recorded:
    stdin cannot be one of many, each input is given once, and no session may be an input,
    the ontology or the topic map's file."""
    if "-" in inputs:
        raise ParameterError("--input - (stdin) cannot be recorded with --out-dir; give files")
    if not inputs:
        raise ParameterError("give at least one --input (an MCAP log or a ROS bag, a glob, or @LIST)")
    check_input_names(list(inputs), topic_map, pooled=False)  # each its own session: copies may be
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise ParameterError("is not a folder; --out-dir needs a folder for the sessions", folder)
    items = [BatchItem(name, str(folder / out)) for name, out in zip(inputs, session_names(inputs))]
    protected = [*ontology.files, *input_files(inputs, topic_map)]
    for item in items:
        refuse_inputs(item.out, protected)
    return items


def record_sessions(
    ontology: Ontology,
    params: ActivationParams,
    items: Sequence[BatchItem],
    kind: str,
    behavior: str | None = None,
    topic_map: TopicMap | None = None,
    jobs: int = 1,
) -> Iterator[tuple[BatchItem, RunStats]]:
    """Record each item's input as a session of its own, in ``jobs`` processes; yields each
    item with its counts, in order, as they finish.

    Only whole sessions get their final names (docs/scaling.md, "A batch that stops"): a
    signal aborts the sessions being recorded (none is kept cut short) and the batch; an
    input that fails stops the batch with its one-line error, and the sessions being
    recorded meanwhile are aborted. The sessions finished by then are whole and stay, and
    the error, or the interruption's report, says which they are.
    """
    for item in items:  # a batch planned without the map: the map's file is an input too
        refuse_inputs(item.out, topic_map.files if topic_map is not None else [])
    job = _BatchJob(ontology, params, kind, behavior, topic_map, tuple(item.input for item in items))
    before = {item.out: stamp(item.out) for item in items}
    try:
        if jobs <= 1 or len(items) <= 1:
            saved = _JOB
            _set_job(job)
            try:
                for item in items:
                    yield item, _record_one(item)
            finally:
                _set_job(saved)
            return
        with WorkerPool[BatchItem, RunStats](min(jobs, len(items)), _set_job, (job,), lambda item: item.input) as pool:
            yield from zip(items, pool.map(_record_one, items))
    except SemnetError as exc:
        _drop_orphans(items)
        exc.message = f"{exc.message}; {_written(items, before)}"
        raise
    except Interrupted as exc:
        _drop_orphans(items)
        exc.notes.append(_written(items, before))
        raise


def _drop_orphans(items: Sequence[BatchItem]) -> None:
    """The temporary files of a stopped batch's sessions that a worker killed mid-session
    left behind (its own cleaning never ran); every worker has ended by now."""
    for item in items:
        remove_temporaries_of(item.out)


def _written(items: Sequence[BatchItem], before: Mapping[str, object]) -> str:
    """Which sessions of a stopped batch were written (each whole): those whose file is
    new or changed since the batch began."""
    done = [item.out for item in items if stamp(item.out) is not None and stamp(item.out) != before[item.out]]
    if not done:
        return f"none of the {len(items)} session(s) was written"
    shown = ", ".join(done[:3]) + (f" and {len(done) - 3} more" if len(done) > 3 else "")
    return f"{len(done)} of {len(items)} session(s) were written, each whole ({shown}); the others were not"


# --------------------------------------------------------------------- the commands' entry


#: Called once per sample of a single session: (run, time into the input, the input's span or None).
SampleHook = Callable[[int, int, int | None], None]
#: Called as each session of a batch finishes: (sessions done, sessions in all).
SessionHook = Callable[[int, int], None]


@dataclass(frozen=True)
class Recording:
    """What ``record-history`` / ``record-demo`` recorded: the parameters used, the
    session(s) written and their pooled counts (``sessions`` > 1 with ``out_dir``)."""

    params: ActivationParams
    out: Path  #: the session file, or the folder of a batch's sessions
    sessions: int
    stats: RunStats


def check_behavior_name(behavior: str) -> None:
    """A behaviour name becomes a context node's name and a key of the network file."""
    if not behavior.strip() or not behavior.replace("_", "").replace("-", "").isalnum():
        raise ParameterError(f"--behavior must be a name of letters, digits, _ or -, got {behavior!r}")


def record(
    ontology_path: str | Path,
    inputs: Sequence[str],
    kind: str,
    *,
    out: str | Path | None = None,
    behavior: str | None = None,
    tags_path: str | Path | None = None,
    overrides: ActivationOverrides | None = None,
    topic_map: TopicMap | None = None,
    out_dir: str | Path | None = None,
    jobs: int = 1,
    on_sample: SampleHook | None = None,
    on_session: SessionHook | None = None,
) -> Recording:
    """``record-history`` (``kind`` history) or ``record-demo`` (demonstration): the
    ontology read, its parameters with ``overrides`` laid over them, and one session from
    all ``inputs`` written to ``out`` (default ``history.mcap`` / ``demo.mcap``), or one
    session per input into ``out_dir`` in ``jobs`` processes (:func:`record_sessions`).
    Inputs may be globs and ``@LIST`` files (:func:`semnet_cli.pipelines.inputs.expand_inputs`)."""
    if behavior is not None:
        check_behavior_name(behavior)
    if not inputs:
        raise SemnetError("give at least one --input (an MCAP log or a ROS bag, or - for JSON lines on stdin)")
    if out_dir is not None and out is not None:
        raise ParameterError("give --out (one session from all inputs) or --out-dir (one session per input), not both")
    if jobs < 1:
        raise ParameterError(f"--jobs must be at least 1, got {jobs}")
    if jobs > 1 and out_dir is None:
        raise ParameterError("--jobs records inputs in parallel, one session each: it needs --out-dir")
    names = expand_inputs(list(inputs))
    if out_dir is not None and any(is_live(name) for name in names):
        raise ParameterError("--live records one session from the robot: give --out, not --out-dir")
    ontology = load_ontology(ontology_path, tags_path)
    params = ontology.params(overrides)
    if out_dir is not None:
        total = RunStats()
        items = plan_batch(ontology, names, out_dir, topic_map)
        for done, (item, stats) in enumerate(record_sessions(ontology, params, items, kind, behavior, topic_map, jobs)):
            total.samples += stats.samples
            total.runs += stats.runs
            total.rfid_scans += stats.rfid_scans
            total.warnings += [f"{item.input}: {w}" for w in stats.warnings]
            if on_session is not None:
                on_session(done + 1, len(items))
        return Recording(params, Path(out_dir), len(items), total)
    target = Path(out) if out is not None else Path("history.mcap" if kind == "history" else "demo.mcap")
    stats = record_session(ontology, params, names, str(target), kind, behavior, on_sample, topic_map)
    return Recording(params, target, 1, stats)
