"""Perception and activation over a pooled stream of runs, sample by sample (docs/model.md §4).

Recording, learning (when it re-derives activation) and performing all stream their inputs
through :func:`activation_stream`: several inputs are pooled, each a run of its own
(perception and activation start afresh), laid one after the other in time. A silence
longer than :data:`semnet_cli.io.sampling.MAX_GAP_NS` within one input is a run boundary
too (with a warning naming the time), so a clock jump never fills the gap with samples.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from semnet_cli.core.activation import ActivationEngine, SparseActivation
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.core.perception import Perception
from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage, encode_json
from semnet_cli.io.sampling import MAX_GAP_NS, MAX_TIME_NS, MAX_TOPICS, MAX_WINDOW_MESSAGES, Sample, iter_samples
from semnet_cli.io.stop import stop_requested
from semnet_cli.io.topics import RFID_TOPIC
from semnet_cli.pipelines.inputs import InputRun

SEMNET_TOPIC_PREFIX = "/semnet/"  #: topics semnet derives; never copied from an input into an output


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
    topics: list[dict[str, Any]] = field(default_factory=list)  #: per run: role -> the topic read


def activation_stream(
    ontology: Ontology,
    params: ActivationParams,
    runs: Iterable[InputRun],
    stats: RunStats,
    on_sample: Callable[[int, int, int | None], None] | None = None,
) -> Iterator[SampleActivation]:
    """Perception and activation over every run, sample by sample (streaming).

    Runs after the first are shifted in time (``offset_ns``) to start one sample period
    after the previous run's last sample, so pooled times only go forward; a gap within an
    input (module docstring) starts a new run the same way. Counts go into ``stats`` as
    the samples pass, so an interrupted stream reports what it read; a requested stop
    (:mod:`semnet_cli.io.stop`) opens no further input.
    """
    engine = ActivationEngine(ontology, params)
    last_pooled_ns: int | None = None
    run_no = -1
    for run in runs:
        if stop_requested():  # the signal came while this input was being opened
            break
        perception = Perception(ontology, params, run.name)
        seen_rfid = False
        first_ns = offset_ns = 0
        segment = -1
        dropped, first_dropped_ns = 0, 0
        for sample in iter_samples(run.messages, params.period_ns, MAX_GAP_NS):
            if sample.dropped:
                first_dropped_ns = first_dropped_ns if dropped else sample.t_ns
                dropped += sample.dropped
            if sample.segment != segment:  # a new run: an input's start, or after a gap
                if segment >= 0:
                    stats.warnings.append(
                        f"{run.name}: no message for {sample.gap_ns / NS_PER_S:.6g} s before "
                        f"{sample.t_ns / NS_PER_S:.6g} s (more than {MAX_GAP_NS / NS_PER_S:g} s): "
                        "a new run starts there"
                    )
                segment = sample.segment
                perception.reset()
                engine.reset()
                run_no += 1
                stats.runs += 1
                first_ns = sample.t_ns
                offset_ns = 0 if last_pooled_ns is None else last_pooled_ns + params.period_ns - first_ns
            seen_rfid = seen_rfid or bool(sample.scans)
            stats.rfid_scans += len(sample.scans)
            sources, stimulus = perception.sources(sample)
            activation = engine.step(sources, stimulus)
            stats.samples += 1
            if on_sample is not None:
                on_sample(run_no, sample.t_ns - first_ns, run.span_ns)
            last_pooled_ns = sample.t_ns + offset_ns
            if last_pooled_ns > MAX_TIME_NS:
                raise SemnetError(
                    f"the pooled inputs reach beyond the latest time semnet handles ({MAX_TIME_NS / NS_PER_S:.6g} s)",
                    run.name,
                )
            yield SampleActivation(run_no, sample, sources, activation, engine.activation, offset_ns)
        if dropped:
            stats.warnings.append(
                f"{run.name}: {dropped} message(s) dropped, "
                f"the first in the sample at {first_dropped_ns / NS_PER_S:.6g} s: "
                f"more than {MAX_WINDOW_MESSAGES} in one sample, or more than {MAX_TOPICS} topics "
                "(do its times advance?)"
            )
        if run.faults is not None:
            if not seen_rfid and run.faults.count:
                raise run.faults.error(f"no valid {RFID_TOPIC} message to perceive")
            stats.warnings += run.faults.warnings()
        if not seen_rfid and not stop_requested():
            raise SemnetError(f"no {RFID_TOPIC} messages in this input: nothing to perceive", run.name)
        stats.topics.append(run.topics)
        stats.warnings.extend(run.warnings)
        warning = perception.unknown.warning(run.name)
        if warning:
            stats.warnings.append(warning)
        if stop_requested():
            break


#: value -> ``round(value, 12)``, for the values met so far (at most :data:`_ROUNDED_MAX`).
_ROUNDED: dict[float, float] = {}
_ROUNDED_MAX = 4096


def _round12(value: float) -> float:
    """``round(value, 12)``, remembered unless it is 0 (so that ``-0.0``, equal to ``0.0`` as
    a key, is never given another zero's result) or the table is full."""
    rounded = round(value, 12)
    if rounded and len(_ROUNDED) < _ROUNDED_MAX:
        _ROUNDED[value] = rounded
    return rounded


def rounded_values(values: list[float]) -> list[float]:
    """Each value rounded to 12 decimals, exactly ``round(v, 12)``. Python's rounding to
    digits goes through a decimal conversion (about a microsecond), and an activation
    takes few distinct values (16 in 575,000 over the bench's 10^5-message bag), so each
    result is looked up once computed; a hit is a key equal to the value, and equal floats
    other than zeros (never kept) round alike."""
    get = _ROUNDED.get
    return [get(v) or _round12(v) for v in values]


#: How many distinct node lists and value lists :class:`ActivationJson` keeps written.
_PIECES_MAX = 4096


class ActivationJson:
    """The /semnet/activation message of each sample as its JSON bytes: those of
    :func:`activation_message` written by :func:`encode_json`, always.

    Its parts are written once each: an activation's nodes, values and sources repeat from
    sample to sample (a node list is met again whenever the same tags are in view), so each
    list's JSON is remembered by the bytes of its array (bits, not values: -0.0 is not 0.0),
    and the message is the keys, in ``encode_json``'s sorted order, around them.
    """

    def __init__(self, ontology: Ontology) -> None:
        self.ids = ontology.node_ids
        self._nodes: dict[bytes, bytes] = {}
        self._values: dict[bytes, bytes] = {}
        self._sources: dict[bytes, bytes] = {}  #: (apart from the nodes: their arrays' types may differ)

    def _piece(self, cache: dict[bytes, bytes], array: np.ndarray, make: Callable[[], Any]) -> bytes:
        key = array.tobytes()
        piece = cache.get(key)
        if piece is None:
            if len(cache) >= _PIECES_MAX:
                cache.clear()
            piece = cache[key] = encode_json(make())
        return piece

    def encode(self, item: SampleActivation, sample_no: int) -> bytes:
        ids, index, values, sources = self.ids, item.activation.index, item.activation.values, item.sources
        nodes_json = self._piece(self._nodes, index, lambda: [ids[i] for i in index.tolist()])
        values_json = self._piece(self._values, values, lambda: rounded_values(values.tolist()))
        sources_json = self._piece(self._sources, sources, lambda: [ids[i] for i in sources.tolist()])
        return b'{"nodes":%b,"run":%d,"sample":%d,"sources":%b,"values":%b}' % (
            nodes_json,
            item.run,
            sample_no,
            sources_json,
            values_json,
        )


def activation_message(ontology: Ontology, item: SampleActivation, sample_no: int) -> dict[str, Any]:
    """The /semnet/activation message of one sample."""
    ids = ontology.node_ids
    return {
        "sample": sample_no,
        "run": item.run,
        "nodes": [ids[i] for i in item.activation.index.tolist()],
        "values": rounded_values(item.activation.values.tolist()),
        "sources": [ids[i] for i in item.sources.tolist()],
    }


def activations(
    ontology: Ontology, messages: Iterable[LogMessage], params: ActivationParams | None = None
) -> Iterator[SparseActivation]:
    """The activation of each sample of one run of messages (time order), as ``record-*``
    would record it: the samples :class:`semnet_cli.core.learner.ContextLearner` learns from."""
    run = InputRun("<messages>", iter(messages))
    for item in activation_stream(ontology, params or ontology.params(), [run], RunStats()):
        yield item.activation
