"""Recording sessions (``record-history``, ``record-demo``): raw input -> session log.

A session log holds the raw topics it was made from, unchanged, plus one
``/semnet/activation`` message per sample (the nodes with non-zero activation) and a
``semnet.session`` metadata record saying what it is and with which ontology and
parameters it was made. Several inputs are pooled into one session: each is a run of its
own (perception and activation start afresh), laid one after the other in time.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

import numpy as np

from semnet_cli._version import __version__
from semnet_cli.core.activation import ActivationEngine, SparseActivation
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams, params_from_dict
from semnet_cli.core.perception import RFID_TOPIC, Perception, Sample, iter_samples
from semnet_cli.errors import SemnetError
from semnet_cli.io.jsonl import read_jsonl
from semnet_cli.io.mcap_log import ACTIVATION_TOPIC, SESSION_METADATA, LogWriter, read_messages, summarize
from semnet_cli.io.messages import LogMessage

SESSION_KINDS = ("history", "demonstration")
SEMNET_TOPIC_PREFIX = "/semnet/"


@dataclass
class InputRun:
    """One ``--input``: its name, its message stream and (for files) its time span."""

    name: str
    messages: Iterator[LogMessage]
    span_ns: int | None = None


def open_input(name: str) -> InputRun:
    """Open one ``--input``: an MCAP file (checked to hold /rfid) or ``-`` for JSON lines."""
    if name == "-":
        return InputRun("<stdin>", read_jsonl(sys.stdin))
    summary = summarize(name)
    if not any(t.topic == RFID_TOPIC and t.count > 0 for t in summary.topics):
        topics = ", ".join(t.topic for t in summary.topics) or "none"
        raise SemnetError(f"no {RFID_TOPIC} messages in this log (topics: {topics}): nothing to perceive", name)
    return InputRun(name, read_messages(name), summary.end_ns - summary.start_ns)


@dataclass
class SampleActivation:
    """What one sample yields: the sample itself, its sources and the resulting activation."""

    run: int
    sample: Sample
    sources: np.ndarray
    activation: SparseActivation
    dense: np.ndarray  #: the engine's dense activation vector; valid until the next sample
    offset_ns: int = 0  #: added to this run's times to lay it after the earlier runs (pooled time)

    @property
    def pooled_ns(self) -> int:
        """The sample's time in the pooled input: runs follow one another, one period apart."""
        return self.sample.t_ns + self.offset_ns


@dataclass
class RunStats:
    """Counts of a pooled stream of runs, for the session record and the user."""

    samples: int = 0
    runs: int = 0
    rfid_scans: int = 0
    warnings: list[str] = field(default_factory=list)


def activation_stream(
    ontology: Ontology,
    params: ActivationParams,
    runs: Iterable[InputRun],
    stats: RunStats,
    on_sample: Callable[[int, int, int | None], None] | None = None,
) -> Iterator[SampleActivation]:
    """Perception and activation over every run, sample by sample (streaming).

    Runs after the first are shifted in time (``offset_ns``) to start one sample period
    after the previous run's last sample, so pooled times only go forward.
    """
    engine = ActivationEngine(ontology, params)
    last_pooled_ns: int | None = None
    for run_no, run in enumerate(runs):
        perception = Perception(ontology, params, run.name)
        engine.reset()
        stats.runs += 1
        seen_rfid = False
        first_ns: int | None = None
        offset_ns = 0
        for sample in iter_samples(run.messages, params.period_ns):
            if first_ns is None:
                first_ns = sample.t_ns
                offset_ns = 0 if last_pooled_ns is None else last_pooled_ns + params.period_ns - first_ns
            seen_rfid = seen_rfid or bool(sample.scans)
            sources, stimulus = perception.sources(sample)
            activation = engine.step(sources, stimulus)
            stats.samples += 1
            if on_sample is not None:
                on_sample(run_no, sample.t_ns - first_ns, run.span_ns)
            last_pooled_ns = sample.t_ns + offset_ns
            yield SampleActivation(run_no, sample, sources, activation, engine.activation, offset_ns)
        if not seen_rfid:
            raise SemnetError(f"no {RFID_TOPIC} messages in this input: nothing to perceive", run.name)
        stats.rfid_scans += perception.scans_seen
        warning = perception.unknown.warning(run.name)
        if warning:
            stats.warnings.append(warning)


def activation_message(ontology: Ontology, item: SampleActivation, sample_no: int) -> dict:
    """The /semnet/activation message of one sample."""
    ids = ontology.node_ids
    return {
        "sample": sample_no,
        "run": item.run,
        "nodes": [ids[i] for i in item.activation.index.tolist()],
        "values": [round(v, 12) for v in item.activation.values.tolist()],
        "sources": [ids[i] for i in item.sources.tolist()],
    }


def session_record(
    ontology: Ontology, params: ActivationParams, kind: str, behavior: str | None, inputs: list[str], stats: RunStats
) -> dict[str, str]:
    """The ``semnet.session`` metadata record (strings only, as MCAP metadata requires)."""
    return {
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
) -> RunStats:
    """Record a session log from raw inputs; returns its counts.

    Runs are laid one after the other in time (see :func:`activation_stream`). On bad input nothing is
    left at ``out``; on Ctrl-C or end of stdin the samples so far are kept, as a valid log.
    """
    if kind not in SESSION_KINDS:
        raise ValueError(f"unknown session kind {kind!r}")
    stats = RunStats()
    runs = (open_input(name) for name in inputs)
    with LogWriter(out) as writer:
        try:
            for item in activation_stream(ontology, params, runs, stats, on_sample):
                for message in item.sample.window:
                    if not message.topic.startswith(SEMNET_TOPIC_PREFIX):
                        writer.write_data(message.topic, message.t_ns + item.offset_ns, message.data)
                writer.write(ACTIVATION_TOPIC, item.pooled_ns, activation_message(ontology, item, stats.samples - 1))
        except KeyboardInterrupt:
            stats.warnings.append(f"interrupted: kept the {stats.samples} sample(s) recorded so far")
        if stats.samples == 0:
            raise SemnetError("no samples: the input holds no messages", inputs[0] if inputs else None)
        writer.add_metadata(SESSION_METADATA, session_record(ontology, params, kind, behavior, inputs, stats))
    return stats


@dataclass
class SessionInfo:
    """What a session log says about itself (its ``semnet.session`` record, parsed)."""

    path: str
    kind: str
    behavior: str
    ontology_digest: str
    params: ActivationParams
    samples: int


def read_session(path: str) -> SessionInfo:
    """Read and check a session log's record; a raw log or a broken record is an error."""
    summary = summarize(path)
    record = summary.metadata.get(SESSION_METADATA)
    if record is None:
        raise SemnetError(
            "not a session log (no semnet.session record): record it first with semnet record-history/record-demo", path
        )
    try:
        params = params_from_dict(json.loads(record["parameters"]))
        info = SessionInfo(
            path=path,
            kind=record["kind"],
            behavior=record.get("behavior", ""),
            ontology_digest=record["ontology_digest"],
            params=params,
            samples=int(record["samples"]),
        )
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise SemnetError(f"broken semnet.session record ({exc})", path) from None
    if info.kind not in SESSION_KINDS:
        raise SemnetError(f"unknown session kind {info.kind!r}", path)
    return info
