"""``semnet show``: draw an ontology or a learned network, optionally with activation levels.

What is drawn: every concept node (its label), every typed link (its type next to it), and
for a network every learned context as a square node with one link to each kept node,
labelled with the node's weight w_x (equations 2-3). Given a session or perform log
(``--activation``), nodes are filled by their activation at the sample nearest to
``--at SECONDS`` from the log's start (white = 0, dark red = 1 or more; the value is printed
under the label) and each context shows A_c = sum w_x a_x (equation 6) and A_c / A_max. Without
``--at`` the sample with the highest context activation (a network) or the highest total
activation (an ontology) is shown, i.e. the most telling moment of the log.

Output by the file extension: ``.dot`` (Graphviz text, written by hand here, no Graphviz
needed), ``.svg`` and ``.png`` (laid out here, drawn with matplotlib's Agg/SVG backends).
The layout is deterministic: when the is-a links form a forest (as in the paper's
apartment) each tree is drawn top-down with its root on top; otherwise networkx's spring
layout with a fixed seed is used. SVG ids are salted with a constant and no dates are
embedded, so the same inputs give byte-identical files.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from semnet_cli.core.network_file import is_network_document, network_from_document
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.ontology_file import ontology_from_file
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.errors import InputFileError, LogFormatError, ParameterError
from semnet_cli.io.atomic import refuse_inputs, write_atomic, write_text_atomic
from semnet_cli.io.bags import MCAP, detect_kind
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.topic_map import TopicMap
from semnet_cli.io.topics import ACTIVATION_TOPIC
from semnet_cli.io.yamlfile import load_yaml
from semnet_cli.pipelines.inputs import open_input
from semnet_cli.pipelines.stream import RunStats, activation_stream
from semnet_cli.viz.dot import to_dot
from semnet_cli.viz.figure import draw_figure
from semnet_cli.viz.scene import ContextView, Scene

FORMATS = (".dot", ".svg", ".png")
MAX_DRAWN_NODES = 400  #: beyond this a picture is unreadable; DOT has no limit
AT_TOLERANCE_S = 0.05  #: how far past the log's last sample --at may ask (half the 0.1 s the span is shown in)


@dataclass
class ShowResult:
    """What ``render`` wrote."""

    out_path: str
    format: str
    nodes: int
    links: int
    contexts: int
    at_s: float | None
    sample: int | None


def _load(path_in: str | Path) -> tuple[Ontology, list[ContextView], ActivationParams]:
    """The ontology, contexts and activation parameters of an ontology or network file, read once."""
    doc = load_yaml(path_in)
    if is_network_document(doc):
        network = network_from_document(doc)
        views = [
            ContextView(name, dict(c.weights), c.a_max, c.threshold, inhibitors=dict(c.inhibitors or {}))
            for name, c in network.contexts.items()
        ]
        return network.ontology, views, network.params
    ontology = ontology_from_file(doc)
    return ontology, [], ontology.params()


def _is_session_log(log: str | Path) -> bool:
    """Whether ``log`` is a semnet log with recorded activation (else: a raw log or bag)."""
    if detect_kind(log) != MCAP:
        return False
    return any(t.topic == ACTIVATION_TOPIC for t in summarize(log).topics)


def _activation_samples(
    log: str | Path, ontology: Ontology, params: ActivationParams | None, topic_map: TopicMap | None
) -> tuple[int, Iterator[tuple[int, int, Any, Any]]]:
    """The log's start and its activation samples (t_ns, sample, nodes, values): recorded in a
    session or perform log, or derived from a raw log or bag (docs/model.md §8) with ``params``."""
    if params is None or _is_session_log(log):

        def recorded() -> Iterator[tuple[int, int, Any, Any]]:
            for message in read_messages(log, [ACTIVATION_TOPIC]):
                msg = message.msg
                yield message.t_ns, int(msg.get("sample", 0)), msg.get("nodes"), msg.get("values")

        return summarize(log).start_ns, recorded()
    run = open_input(str(log), topic_map)
    ids = ontology.node_ids

    def derived() -> Iterator[tuple[int, int, Any, Any]]:
        for item in activation_stream(ontology, params, [run], RunStats()):
            a = item.activation
            yield item.sample.t_ns, item.sample.index, [ids[i] for i in a.index.tolist()], a.values.tolist()

    return -1, derived()


def read_activation(
    log: str | Path,
    ontology: Ontology,
    contexts: list[ContextView],
    at_s: float | None,
    params: ActivationParams | None = None,
    topic_map: TopicMap | None = None,
) -> tuple[dict[str, float], float, int]:
    """The activation sample of ``log`` nearest to ``at_s`` seconds from the log's start.

    Returns (node -> activation, the sample's time from the start, its sample number). With
    ``at_s`` None, the sample where the first context (or, without contexts, the total
    activation) peaks. Streams the log: memory stays bounded. With ``params``, a raw log or
    bag is read too: its activation is derived as ``record-history`` would record it. An
    ``at_s`` after the log's last sample (by more than the 0.1 s its span is shown in) is an
    error: the nearest sample, the last, would silently show another moment than the one asked.
    """
    start_ns, samples = _activation_samples(log, ontology, params, topic_map)
    known = ontology.index
    weights = contexts[0].weights if contexts else None
    best: tuple[float, int, int, dict[str, float]] | None = None  # (score, t_ns, sample, values)
    found = False
    last_ns = 0
    for t_ns, sample_no, nodes, values in samples:
        if start_ns < 0:
            start_ns = t_ns
        found = True
        last_ns = t_ns
        if not isinstance(nodes, list) or not isinstance(values, list) or len(nodes) != len(values):
            raise LogFormatError(
                f"{ACTIVATION_TOPIC} at {(t_ns - start_ns) / NS_PER_S:.3f} s: "
                "'nodes' and 'values' must be lists of equal length",
                log,
            )
        unknown = [n for n in nodes if n not in known]
        if unknown:
            raise InputFileError(
                f"activation of node {unknown[0]!r}, which the ontology {ontology.name!r} does not have: "
                "was the log recorded with another ontology?",
                log,
            )
        t_s = (t_ns - start_ns) / NS_PER_S
        if at_s is not None:
            score = -abs(t_s - at_s)
        elif weights is not None:
            score = sum(weights.get(n, 0.0) * float(v) for n, v in zip(nodes, values))
        else:
            score = float(sum(float(v) for v in values))
        if best is None or score > best[0]:
            best = (score, t_ns, sample_no, {n: float(v) for n, v in zip(nodes, values)})
    if not found or best is None:
        raise InputFileError(
            f"no {ACTIVATION_TOPIC} messages: give a session log (record-history, record-demo) "
            "or a log written by perform --out",
            log,
        )
    end_s = (last_ns - start_ns) / NS_PER_S
    if at_s is not None and at_s >= end_s + AT_TOLERANCE_S:
        raise ParameterError(f"--at {at_s:g} s is after the log's end: its samples span 0.0–{end_s:.1f} s", log)
    return best[3], (best[1] - start_ns) / NS_PER_S, best[2]


def build_scene(
    path_in: str | Path,
    activation_log: str | Path | None = None,
    at_s: float | None = None,
    topic_map: TopicMap | None = None,
) -> Scene:
    """Load what ``render`` draws: the ontology, its contexts, and optionally one activation sample."""
    if at_s is not None and activation_log is None:
        raise ParameterError("--at needs --activation LOG.mcap (the log whose activation to show)")
    if at_s is not None and (not math.isfinite(at_s) or at_s < 0):
        raise ParameterError(f"--at must be a time in seconds from the log's start, got {at_s}")
    ontology, contexts, params = _load(path_in)
    title = f"{'network' if contexts else 'ontology'} {ontology.name!r}"
    scene = Scene(title, ontology, contexts)
    if activation_log is not None:
        values, t_s, sample = read_activation(activation_log, ontology, contexts, at_s, params, topic_map)
        scene.activation, scene.at_s, scene.sample = values, t_s, sample
        for ctx in contexts:
            ctx.activation = ctx.activation_of(values)
        scene.title += f" — activation at t = {t_s:.1f} s of {Path(activation_log).name} (sample {sample})"
    return scene


def render(
    path_in: str | Path,
    out_path: str | Path,
    activation_log: str | Path | None = None,
    at_s: float | None = None,
    topic_map: TopicMap | None = None,
) -> ShowResult:
    """Draw an ontology or network file to ``out_path`` (.dot, .svg or .png); see the module doc.
    ``out_path`` may be neither of the files read."""
    out = Path(out_path)
    suffix = out.suffix.lower()
    inputs = [
        path_in,
        *([activation_log] if activation_log is not None else []),
        *(topic_map.files if topic_map else []),
    ]
    refuse_inputs(out, inputs)
    if suffix not in FORMATS:
        raise ParameterError(f"--out must end in {', '.join(FORMATS)} (the format is taken from the extension)", out)
    scene = build_scene(path_in, activation_log, at_s, topic_map)
    if suffix == ".dot":
        text = to_dot(scene)
        write_text_atomic(out, text, inputs=inputs)
    else:
        if scene.ontology.size > MAX_DRAWN_NODES:
            raise ParameterError(
                f"{scene.ontology.size} nodes are too many to draw legibly (at most {MAX_DRAWN_NODES}); "
                "write .dot and use a graph viewer",
                path_in,
            )
        write_atomic(out, lambda p: draw_figure(scene, p, suffix), inputs=inputs, keep_suffix=True)
    return ShowResult(
        str(out),
        suffix[1:],
        scene.ontology.size,
        len(scene.ontology.links),
        len(scene.contexts),
        scene.at_s,
        scene.sample,
    )
