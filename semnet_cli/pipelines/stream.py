"""Perception and activation over a pooled stream of runs, sample by sample (docs/model.md §4).

Recording, learning (when it re-derives activation) and performing all stream their inputs
through :func:`activation_stream`: several inputs are pooled, each a run of its own
(perception and activation start afresh), laid one after the other in time.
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
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.sampling import Sample, iter_samples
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
        stats.topics.append(run.topics)
        stats.warnings.extend(run.warnings)
        warning = perception.unknown.warning(run.name)
        if warning:
            stats.warnings.append(warning)


def activation_message(ontology: Ontology, item: SampleActivation, sample_no: int) -> dict[str, Any]:
    """The /semnet/activation message of one sample."""
    ids = ontology.node_ids
    return {
        "sample": sample_no,
        "run": item.run,
        "nodes": [ids[i] for i in item.activation.index.tolist()],
        "values": [round(v, 12) for v in item.activation.values.tolist()],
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
