"""Recording sessions (``record-history``, ``record-demo``): raw input -> session log.

A session log holds the raw topics it was made from, unchanged, plus one
``/semnet/activation`` message per sample (the nodes with non-zero activation) and a
``semnet.session`` metadata record saying what it is and with which ontology and
parameters it was made. Several inputs are pooled into one session: each is a run of its
own (perception and activation start afresh), laid one after the other in time.

Ctrl-C, SIGTERM and SIGHUP end a recording as the end of its input does
(:mod:`semnet_cli.io.stop`): the run's closing sample is taken and the log is finished,
valid and complete up to there, with its session record; nothing else is left behind.
"""

from __future__ import annotations

import json
from collections.abc import Callable

from semnet_cli._version import __version__
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import SESSION_METADATA, LogWriter
from semnet_cli.io.stop import stop_input_on_signals, stop_requested
from semnet_cli.io.topic_map import TopicMap, default_map
from semnet_cli.io.topics import ACTIVATION_TOPIC
from semnet_cli.pipelines.inputs import check_input_names, open_input
from semnet_cli.pipelines.sessions import SESSION_KINDS
from semnet_cli.pipelines.stream import SEMNET_TOPIC_PREFIX, RunStats, activation_message, activation_stream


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
) -> RunStats:
    """Record a session log from raw inputs; returns its counts.

    Inputs are read with ``topic_map`` (any raw log or bag, :mod:`semnet_cli.pipelines.inputs`),
    and the session holds semnet's JSON topics made from them (docs/model.md §8). Runs are
    laid one after the other in time (see :func:`activation_stream`). On bad input nothing is
    left at ``out``; on a signal or the end of stdin the samples so far are kept, as a valid
    log (module docstring). ``inputs`` other than ``-`` (and the ontology's files) are never
    overwritten: ``out`` may not be any of them.
    """
    if kind not in SESSION_KINDS:
        raise ValueError(f"unknown session kind {kind!r}")
    check_input_names(inputs)
    stats = RunStats()
    runs = (open_input(name, topic_map) for name in inputs)
    protected = [*ontology.files, *(name for name in inputs if name != "-")]
    with stop_input_on_signals(), LogWriter(out, inputs=protected, keep_on_interrupt=True) as writer:
        try:
            for item in activation_stream(ontology, params, runs, stats, on_sample):
                for message in item.sample.window:
                    if not message.topic.startswith(SEMNET_TOPIC_PREFIX):
                        writer.write_data(message.topic, message.t_ns + item.offset_ns, message.data)
                writer.write(ACTIVATION_TOPIC, item.pooled_ns, activation_message(ontology, item, stats.samples - 1))
        except KeyboardInterrupt as exc:  # a second signal, or one the readers did not see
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
