"""Network files: the ontology, the activation parameters and the learned contexts (YAML).

A network file is what ``learn`` writes and ``perform`` reads::

    semnet: 1
    kind: network
    ontology: {...}              # the ontology, as in its own file
    parameters: {rate: 10.0, ...}  # activation parameters used when learning
    contexts:
      moving_object:
        threshold: 0.6
        a_max: 0.8214
        learning: {alpha: 0.05, test: paper, correction: holm}
        sessions: {history: [...], demonstration: [...]}
        weights: {box: 0.1986, ...}             # the context node's links (kept nodes)
        nodes: {box: {mu_h: ..., kept: true, weight: ...}, ...}   # every Table-1 column
        psl: {...}                              # the behaviour's PSL library, when learned

It is written atomically (temporary file, then rename) and read with the safe loader.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.core.learning import Context, LearnSettings, NodeTest
from semnet_cli.core.ontology import FORMAT_VERSION, Ontology, ontology_from_document
from semnet_cli.core.parameters import ActivationParams, params_from_dict
from semnet_cli.errors import ProblemList, SemnetError
from semnet_cli.io.atomic import write_text_atomic
from semnet_cli.io.yamlfile import YamlDocument, dump_yaml, load_yaml

NETWORK_KIND = "network"
NETWORK_KEYS = {"semnet", "kind", "ontology", "parameters", "low_level", "contexts"}
CONTEXT_KEYS = {"threshold", "a_max", "learning", "sessions", "weights", "nodes", "psl"}


@dataclass
class Network:
    """An ontology with learned contexts, ready to perform."""

    ontology: Ontology
    params: ActivationParams
    contexts: dict[str, Context] = field(default_factory=dict)
    source: str = "<memory>"
    low_level: dict[str, Any] | None = None  #: PSL settings shared by the contexts' libraries (event coding, ...)

    def weight_arrays(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """A context's kept nodes as (node positions, weights), for equation 6."""
        weights = self.contexts[name].weights
        index = np.array([self.ontology.index[n] for n in weights], dtype=np.int64)
        return index, np.array(list(weights.values()), dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        return {
            "semnet": FORMAT_VERSION,
            "kind": NETWORK_KIND,
            "ontology": self.ontology.to_dict(),
            "parameters": self.params.to_dict(),
            **({"low_level": self.low_level} if self.low_level is not None else {}),
            "contexts": {name: _context_to_dict(ctx) for name, ctx in self.contexts.items()},
        }

    def save(self, path: str | Path) -> None:
        """Write the network file atomically."""
        write_text_atomic(path, dump_yaml(self.to_dict()))


def _round(value: float) -> float:
    return float(f"{value:.12g}")


def _context_to_dict(ctx: Context) -> dict[str, Any]:
    out: dict[str, Any] = {
        "threshold": ctx.threshold,
        "a_max": _round(ctx.a_max),
        "learning": {"alpha": ctx.settings.alpha, "test": ctx.settings.test, "correction": ctx.settings.correction},
        "sessions": ctx.sessions,
        "weights": {node: _round(w) for node, w in ctx.weights.items()},
        "nodes": {row.node: row.to_dict() for row in ctx.rows},
    }
    if ctx.psl is not None:
        out["psl"] = ctx.psl
    return out


def _float(value: Any) -> float:
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {value!r}")
    return float(value)


def _row_from_dict(node: str, data: Any) -> NodeTest:
    if not isinstance(data, dict):
        raise ValueError(f"node {node!r}: expected a mapping of Table-1 columns")
    ints = {"n_h", "N_h", "n_l", "N_l"}
    bools = {"tested", "kept"}
    values: dict[str, Any] = {"node": node}
    for name in NodeTest.__dataclass_fields__:
        if name == "node":
            continue
        if name not in data:
            raise ValueError(f"node {node!r}: missing column {name!r}")
        raw = data[name]
        if name in ints:
            if isinstance(raw, bool) or not isinstance(raw, int):
                raise ValueError(f"node {node!r}: {name} must be a whole number")
            values[name] = raw
        elif name in bools:
            if not isinstance(raw, bool):
                raise ValueError(f"node {node!r}: {name} must be true or false")
            values[name] = raw
        else:
            values[name] = _float(raw)
    return NodeTest(**values)


def _context_from_dict(
    doc: YamlDocument, name: str, data: Any, ontology: Ontology, problems: ProblemList
) -> Context | None:
    where = ("contexts", name)
    if not isinstance(data, dict):
        problems.add(doc.line(*where), f"context {name!r}: expected a mapping")
        return None
    for key in sorted(set(data) - CONTEXT_KEYS, key=str):
        problems.add(doc.line(*where, key), f"context {name!r}: unknown key {key!r}")
    try:
        threshold = _float(data.get("threshold"))
        if not 0 < threshold <= 1:
            raise ValueError(f"threshold must be in (0, 1], got {threshold}")
        amax = _float(data.get("a_max"))
        if not (amax > 0 and math.isfinite(amax)):
            raise ValueError(f"a_max must be positive, got {amax}")
        learning = data.get("learning") or {}
        settings = LearnSettings(
            alpha=_float(learning.get("alpha", 0.05)),
            test=str(learning.get("test", "paper")),
            correction=str(learning.get("correction", "holm")),
            threshold=threshold,
        )
        bad = settings.problems()
        if bad:
            raise ValueError(bad[0])
        nodes = data.get("nodes")
        if not isinstance(nodes, dict) or not nodes:
            raise ValueError("'nodes' must map node ids to their Table-1 columns")
        rows = []
        for node, row in nodes.items():
            if node not in ontology.index:
                problems.add(doc.line(*where, "nodes", node), f"context {name!r} names unknown node {node!r}")
                continue
            rows.append(_row_from_dict(node, row))
        weights = data.get("weights") or {}
        if not isinstance(weights, dict):
            raise ValueError("'weights' must map node ids to weights")
        by_node = {r.node: r for r in rows}
        for node, w in weights.items():
            if node not in by_node:
                problems.add(
                    doc.line(*where, "weights", node), f"context {name!r}: weight for unknown or missing node {node!r}"
                )
                continue
            by_node[node].weight = _float(w)
        sessions = data.get("sessions") or {}
        psl = data.get("psl")
        if psl is not None and not isinstance(psl, dict):
            raise ValueError("'psl' must be a mapping")
    except ValueError as exc:
        problems.add(doc.line(*where), f"context {name!r}: {exc}")
        return None
    return Context(name, threshold, amax, settings, rows, sessions, psl)


def load_network(path: str | Path) -> Network:
    """Read and validate a network file (a newer format version is refused)."""
    doc = load_yaml(path)
    data = doc.data
    if not isinstance(data, dict) or data.get("kind") != NETWORK_KIND:
        raise SemnetError(
            "not a network file (no 'kind: network'); learn one with semnet learn", doc.path, doc.line("kind")
        )
    version = data.get("semnet")
    if isinstance(version, int) and not isinstance(version, bool) and version > FORMAT_VERSION:
        raise SemnetError(
            f"network format version {version} is newer than this semnet supports ({FORMAT_VERSION}); upgrade semnet",
            doc.path,
            doc.line("semnet"),
        )
    if version != FORMAT_VERSION:
        raise SemnetError(f"unknown network format version {version!r}", doc.path, doc.line("semnet"))
    problems = ProblemList(doc.path)
    for key in sorted(set(data) - NETWORK_KEYS, key=str):
        problems.add(doc.line(key), f"unknown key {key!r}")
    ontology = ontology_from_document(doc, ("ontology",))
    try:
        params = params_from_dict(data.get("parameters") or {})
    except ValueError as exc:
        raise SemnetError(f"parameters: {exc}", doc.path, doc.line("parameters")) from None
    contexts_raw = data.get("contexts") or {}
    contexts: dict[str, Context] = {}
    if not isinstance(contexts_raw, dict):
        problems.add(doc.line("contexts"), "'contexts' must be a mapping of behaviour name -> context")
    else:
        for name, raw in contexts_raw.items():
            ctx = _context_from_dict(doc, str(name), raw, ontology, problems)
            if ctx is not None:
                contexts[str(name)] = ctx
    low_level = data.get("low_level")
    if low_level is not None and not isinstance(low_level, dict):
        problems.add(doc.line("low_level"), "'low_level' must be a mapping")
        low_level = None
    problems.raise_if_any()
    return Network(ontology, params, contexts, doc.path, low_level)


def is_network_file(path: str | Path) -> bool:
    """Whether a YAML file says ``kind: network`` (cheap check used by ``validate``/``show``)."""
    doc = load_yaml(path)
    return isinstance(doc.data, dict) and doc.data.get("kind") == NETWORK_KIND


@dataclass
class LearnResult:
    """What ``learn`` produced: the network written and the contexts learned this time."""

    network: Network
    learned: list[Context]
    warnings: list[str] = field(default_factory=list)


def learn_network(
    ontology_path: str | Path,
    history: list[str],
    demos: list[str],
    out: str | Path,
    settings: LearnSettings,
    overrides: dict[str, Any] | None = None,
    tags_path: str | Path | None = None,
    replace: bool = False,
    psl_rate: float | None = None,
) -> LearnResult:
    """Learn contexts from sessions and write them to ``out``.

    When ``out`` already is a network file (and ``replace`` is off), the new contexts are
    added to it; it must then have the same ontology and parameters, and a context of the
    same name is replaced (with a warning). ``psl_rate`` is the low-level (PSL) sampling
    rate of a new network (default 10 Hz); an existing network keeps its own.
    """
    from semnet_cli.core.learning import learn_contexts
    from semnet_cli.core.ontology import load_ontology

    if not history:
        raise SemnetError("give at least one --history session")
    if not demos:
        raise SemnetError("give at least one --demo session")
    ontology = load_ontology(ontology_path, tags_path)
    out_path = Path(out)
    existing = None
    if out_path.exists() and not replace:  # checked before the work of learning, not after
        if out_path.is_dir() or out_path.suffix.lower() not in (".yaml", ".yml") or not is_network_file(out_path):
            raise SemnetError(
                "exists and is not a network file; use --replace to overwrite it, or another --out", out_path
            )
        existing = load_network(out_path)
        if existing.ontology.digest != ontology.digest:
            raise SemnetError(
                "exists with a different ontology; use --replace to overwrite it or another --out", out_path
            )
    params, contexts, demos_by_behavior = learn_contexts(ontology, history, demos, settings, overrides)
    warnings: list[str] = []
    if existing is not None and existing.params != params:
        raise SemnetError(
            "exists with other activation parameters; use --replace to overwrite it or another --out", out_path
        )
    network = existing if existing is not None else Network(ontology, params)
    for context in contexts:
        if context.name in network.contexts:
            warnings.append(f"replaced the existing context '{context.name}' in {out_path}")
        network.contexts[context.name] = context
    network.contexts = dict(sorted(network.contexts.items()))
    from semnet_cli.pipelines.train_lowlevel import train_low_level

    trained = train_low_level(network, contexts, demos_by_behavior, history, psl_rate)
    network.low_level = trained.low_level
    for context in contexts:
        context.psl = trained.psl[context.name]
    warnings += trained.warnings
    network.save(out_path)
    return LearnResult(network, contexts, warnings)
