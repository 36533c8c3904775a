"""Reading and validating network files (docs/model.md §8), with every problem located by line.

The format is written by :meth:`semnet_cli.core.network.Network.to_dict`; a file of a newer
format version is refused with a message saying so. A context's weights must be numbers
from 0 to :data:`MAX_CONTEXT_WEIGHT` (equations 2-3 make them sum to 1): a NaN, an
infinity or a negative weight is refused, never silently dropped from equation 6.

The helpers that check one value (``_float``, ``_weight``, ``_row_from_dict``,
``_context_settings``) raise ValueError with the reason; their callers add it, with its
line, to the file's problems, raised as one InputFileError.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from semnet_cli.core.context import Context
from semnet_cli.core.network import NETWORK_KIND, NETWORK_VERSION, Network
from semnet_cli.core.ontology import FORMAT_VERSION, Ontology
from semnet_cli.core.ontology_file import ontology_from_document
from semnet_cli.core.parameters import params_from_dict
from semnet_cli.core.statistics import OPTIONAL_COLUMNS, LearnSettings, NodeTest
from semnet_cli.errors import InputFileError, ProblemList
from semnet_cli.io.yamlfile import YamlDocument, load_yaml

NETWORK_KEYS = {"semnet", "kind", "ontology", "parameters", "low_level", "contexts"}
CONTEXT_KEYS = {"threshold", "a_max", "learning", "sessions", "weights", "inhibitors", "nodes", "psl"}
#: The largest context weight (docs/model.md §5: w_x = μ_Lx N_Lx / P, so the weights sum to 1).
MAX_CONTEXT_WEIGHT = 1.0


def _float(value: Any) -> float:
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {value!r}")
    return float(value)


def _weight(value: Any) -> float:
    w = _float(value)
    if not (0.0 <= w <= MAX_CONTEXT_WEIGHT + 1e-9):  # NaN fails too
        raise ValueError(
            f"weight must be a number from 0 to {MAX_CONTEXT_WEIGHT:g} (equations 2-3 make a context's weights "
            f"sum to 1), got {value!r}"
        )
    return w


#: The largest inhibitory weight v = A_max / (typical history activation) (docs/model.md §9).
MAX_INHIBITOR_WEIGHT = 1e6


def _inhibitor_weight(value: Any) -> float:
    v = _float(value)
    if not (0.0 < v <= MAX_INHIBITOR_WEIGHT):  # NaN fails too
        raise ValueError(f"inhibitory weight must be positive, at most {MAX_INHIBITOR_WEIGHT:g}, got {value!r}")
    return v


def _inhibitors_from_dict(
    doc: YamlDocument,
    name: str,
    data: dict[str, Any],
    by_node: dict[str, NodeTest],
    version: int,
    problems: ProblemList,
) -> dict[str, float] | None:
    """A context's ``inhibitors`` (format 2): known nodes, positive weights, none also a positive weight."""
    where = ("contexts", name, "inhibitors")
    if "inhibitors" not in data:
        return None
    raw = data["inhibitors"] or {}
    if version < NETWORK_VERSION:
        problems.add(doc.line(*where), f"context {name!r}: inhibitors need network format {NETWORK_VERSION}")
        return None
    if not isinstance(raw, dict):
        problems.add(doc.line(*where), f"context {name!r}: 'inhibitors' must map node ids to inhibitory weights")
        return None
    out: dict[str, float] = {}
    for node, v in raw.items():
        line = doc.line(*where, node)
        if node not in by_node:
            problems.add(line, f"context {name!r}: inhibitor for unknown or missing node {node!r}")
        elif by_node[node].weight > 0:
            problems.add(
                line,
                f"context {name!r}: node {node!r} is both a positive link (weight {by_node[node].weight:g}) and an "
                "inhibitor of the context",
            )
        else:
            try:
                out[str(node)] = _inhibitor_weight(v)
            except ValueError as exc:
                problems.add(line, f"context {name!r}: node {node!r}: {exc}")
    return out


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
            if name in OPTIONAL_COLUMNS:
                continue
            raise ValueError(f"node {node!r}: missing column {name!r}")
        raw = data[name]
        if name == "direction":
            if isinstance(raw, bool) or raw not in (-1, 0, 1):
                raise ValueError(f"node {node!r}: direction must be -1, 0 or 1")
            values[name] = int(raw)
        elif name in ints:
            if isinstance(raw, bool) or not isinstance(raw, int):
                raise ValueError(f"node {node!r}: {name} must be a whole number")
            values[name] = raw
        elif name in bools:
            if not isinstance(raw, bool):
                raise ValueError(f"node {node!r}: {name} must be true or false")
            values[name] = raw
        elif name == "weight":
            values[name] = _weight(raw)
        else:
            values[name] = _float(raw)
    return NodeTest(**values)


def _context_settings(data: dict[str, Any]) -> tuple[float, float, LearnSettings]:
    """A context's threshold, A_max and learning settings; ValueError naming the bad one."""
    threshold = _float(data.get("threshold"))
    if not 0 < threshold <= 1:
        raise ValueError(f"threshold must be in (0, 1], got {threshold}")
    amax = _float(data.get("a_max"))
    if not (amax > 0 and math.isfinite(amax)):
        raise ValueError(f"a_max must be positive, got {amax}")
    learning = data.get("learning") or {}
    if not isinstance(learning, dict):
        raise ValueError("'learning' must be a mapping of how the context was learned")
    settings = LearnSettings(
        alpha=_float(learning.get("alpha", 0.05)),
        test=str(learning.get("test", "paper")),
        correction=str(learning.get("correction", "holm")),
        threshold=threshold,
        min_effect=_float(learning.get("min_effect", LearnSettings.min_effect)),
        min_difference=_float(learning.get("min_difference", LearnSettings.min_difference)),
    )
    bad = settings.problems()
    if bad:
        raise ValueError(bad[0])
    return threshold, amax, settings


def _context_from_dict(
    doc: YamlDocument, name: str, data: Any, ontology: Ontology, problems: ProblemList, version: int = FORMAT_VERSION
) -> Context | None:
    """One context, every problem added to ``problems`` (None when it cannot be built)."""
    where = ("contexts", name)

    def refuse(message: str) -> None:
        problems.add(doc.line(*where), f"context {name!r}: {message}")

    if not isinstance(data, dict):
        refuse("expected a mapping")
        return None
    for key in sorted(set(data) - CONTEXT_KEYS, key=str):
        problems.add(doc.line(*where, key), f"context {name!r}: unknown key {key!r}")
    try:
        threshold, amax, settings = _context_settings(data)
    except ValueError as exc:
        refuse(str(exc))
        return None
    nodes = data.get("nodes")
    if not isinstance(nodes, dict) or not nodes:
        refuse("'nodes' must map node ids to their Table-1 columns")
        return None
    rows = []
    for node, row in nodes.items():
        if node not in ontology.index:
            problems.add(doc.line(*where, "nodes", node), f"context {name!r} names unknown node {node!r}")
            continue
        try:
            rows.append(_row_from_dict(node, row))
        except ValueError as exc:
            problems.add(doc.line(*where, "nodes", node), f"context {name!r}: {exc}")
    weights = data.get("weights") or {}
    if not isinstance(weights, dict):
        refuse("'weights' must map node ids to weights")
        return None
    by_node = {r.node: r for r in rows}
    for node, w in weights.items():
        if node not in by_node:
            problems.add(
                doc.line(*where, "weights", node), f"context {name!r}: weight for unknown or missing node {node!r}"
            )
            continue
        try:
            by_node[node] = replace(by_node[node], weight=_weight(w))
        except ValueError as exc:
            problems.add(doc.line(*where, "weights", node), f"context {name!r}: node {node!r}: {exc}")
    inhibitors = _inhibitors_from_dict(doc, name, data, by_node, version, problems)
    sessions = data.get("sessions") or {}
    psl = data.get("psl")
    if psl is not None and not isinstance(psl, dict):
        refuse("'psl' must be a mapping")
        return None
    return Context(name, threshold, amax, settings, tuple(by_node.values()), sessions, psl, inhibitors)


def load_network(path: str | Path) -> Network:
    """Read and validate a network file (a newer format version is refused)."""
    return network_from_document(load_yaml(path))


def network_from_document(doc: YamlDocument) -> Network:
    """Validate a parsed network file (read once, so a pipe can be given too)."""
    data = doc.data
    if not isinstance(data, dict) or data.get("kind") != NETWORK_KIND:
        raise InputFileError(
            "not a network file (no 'kind: network'); learn one with semnet learn", doc.path, doc.line("kind")
        )
    version = data.get("semnet")
    if isinstance(version, int) and not isinstance(version, bool) and version > NETWORK_VERSION:
        raise InputFileError(
            f"network format version {version} is newer than this semnet supports ({NETWORK_VERSION}); upgrade semnet",
            doc.path,
            doc.line("semnet"),
        )
    if version not in (FORMAT_VERSION, NETWORK_VERSION) or isinstance(version, bool):
        raise InputFileError(f"unknown network format version {version!r}", doc.path, doc.line("semnet"))
    problems = ProblemList(doc.path)
    for key in sorted(set(data) - NETWORK_KEYS, key=str):
        problems.add(doc.line(key), f"unknown key {key!r}")
    ontology = ontology_from_document(doc, ("ontology",))
    try:
        params = params_from_dict(data.get("parameters") or {})
    except ValueError as exc:  # (params_from_dict's documented error: one bad parameter)
        raise InputFileError(f"parameters: {exc}", doc.path, doc.line("parameters")) from exc
    contexts_raw = data.get("contexts") or {}
    contexts: dict[str, Context] = {}
    if not isinstance(contexts_raw, dict):
        problems.add(doc.line("contexts"), "'contexts' must be a mapping of behaviour name -> context")
    else:
        for name, raw in contexts_raw.items():
            ctx = _context_from_dict(doc, str(name), raw, ontology, problems, int(version))
            if ctx is not None:
                contexts[str(name)] = ctx
    low_level = data.get("low_level")
    if low_level is not None and not isinstance(low_level, dict):
        problems.add(doc.line("low_level"), "'low_level' must be a mapping")
        low_level = None
    problems.raise_if_any()
    return Network(ontology, params, contexts, doc.path, low_level)


def is_network_file(path: str | Path) -> bool:
    """Whether a YAML file says ``kind: network`` (reads the file: :func:`is_network_document`
    on a document already read does not)."""
    return is_network_document(load_yaml(path))


def is_network_document(doc: YamlDocument) -> bool:
    """Whether a parsed YAML document says ``kind: network``."""
    return isinstance(doc.data, dict) and doc.data.get("kind") == NETWORK_KIND
