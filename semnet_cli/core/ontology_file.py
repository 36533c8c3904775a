"""Reading and validating ontology and tag files (docs/model.md §3), every problem located by line.

Loading checks everything and reports every problem of a file at once, each with its
line; what it builds is a :class:`~semnet_cli.core.ontology.Ontology`, the model. A large
ontology's bulk blocks (io/yamlfile.py's fast path) are checked as whole arrays
(:func:`bulk_links`), smaller ones link by link.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from itertools import repeat
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.core.ontology import (
    DEFAULT_LINK_TYPE,
    FORMAT_VERSION,
    INHIBITS,
    ONTOLOGY_VERSION,
    Link,
    LinkTable,
    Ontology,
)
from semnet_cli.core.parameters import PARAMETER_TYPES, ActivationParams, coerce_parameter
from semnet_cli.errors import InputFileError, ProblemList
from semnet_cli.io.yamlfile import YamlDocument, load_yaml, no_gc

NODE_ID = re.compile(r"^[a-z][a-z0-9_]*$")
TOP_KEYS = {"semnet", "name", "defaults", "nodes", "links", "tags", "description"}
NODE_KEYS = {"label", "energy", "description"}
LINK_KEYS = {"a", "b", "type", "weight", "directed"}
#: The link types with a meaning of their own (docs/model.md §9), spelled exactly as here:
#: any other type is a positive link whatever it is called, so ``Inhibits`` would silently
#: excite what it was written to inhibit.
SPECIAL_LINK_TYPES = (INHIBITS,)
#: The largest link weight (docs/model.md §3): shares w_uv / W_u stay exact far beyond any
#: weight a hand-made ontology needs, where two weights of 1e308 would overflow W_u.
MAX_LINK_WEIGHT = 1e6


def _check_version(doc: YamlDocument, data: dict[str, Any], problems: ProblemList) -> None:
    version = data.get("semnet")
    if version is None:
        problems.add(doc.line(), "missing format version: add 'semnet: 1' at the top")
    elif isinstance(version, bool) or not isinstance(version, int):
        problems.add(doc.line("semnet"), f"'semnet' (format version) must be a whole number, got {version!r}")
    elif version > ONTOLOGY_VERSION:
        raise InputFileError(
            f"format version {version} is newer than this semnet supports ({ONTOLOGY_VERSION}); upgrade semnet",
            doc.path,
            doc.line("semnet"),
        )
    elif version < 1:
        problems.add(doc.line("semnet"), f"unknown format version {version}")


def _parse_defaults(doc: YamlDocument, raw: Any, problems: ProblemList, where: tuple[Any, ...]) -> dict[str, Any]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        problems.add(doc.line(*where), "'defaults' must be a mapping of activation parameters")
        return {}
    defaults: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in PARAMETER_TYPES:
            known = ", ".join(PARAMETER_TYPES)
            problems.add(doc.line(*where, key), f"unknown activation parameter {key!r} (known: {known})")
            continue
        try:
            defaults[key] = coerce_parameter(key, value)
        except ValueError as exc:
            problems.add(doc.line(*where, key), str(exc))
    if not problems.problems:
        for name, why in ActivationParams(**defaults).problems():
            if name in defaults:
                problems.add(doc.line(*where, name), f"{name} {why}")
    return defaults


def _parse_nodes(
    doc: YamlDocument, raw: Any, problems: ProblemList, where: tuple[Any, ...]
) -> tuple[list[str], list[str], dict[str, int], dict[str, str]]:
    node_ids: list[str] = []
    labels: list[str] = []
    energy: dict[str, int] = {}
    descriptions: dict[str, str] = {}
    if not isinstance(raw, dict) or not raw:
        problems.add(doc.line(*where), "'nodes' must be a non-empty mapping of node id -> attributes")
        return node_ids, labels, energy, descriptions
    bulk = doc.blocks.get("nodes") if not where[:-1] else None
    if bulk is not None and raw is doc.data.get("nodes") and all(map(NODE_ID.match, raw)):
        # a bulk block (io/yamlfile.py): every node is {} or {label: words}, nothing else to check
        return list(raw), [attrs.get("label", node) for node, attrs in raw.items()], energy, descriptions
    for node, attrs in raw.items():
        if not isinstance(node, str) or not NODE_ID.match(node):
            problems.add(doc.line(*where, node), f"node id {node!r} is not lower_snake_case")
            continue
        attrs = {} if attrs is None else attrs
        if not isinstance(attrs, dict):
            problems.add(doc.line(*where, node), f"node {node!r}: attributes must be a mapping like {{label: Box}}")
            continue
        for key in sorted(set(attrs) - NODE_KEYS, key=str):
            problems.add(
                doc.line(*where, node, key),
                f"node {node!r}: unknown key {key!r} (known: {', '.join(sorted(NODE_KEYS))})",
            )
        label = attrs.get("label", node)
        if not isinstance(label, (str, int, float)) or isinstance(label, bool):
            problems.add(doc.line(*where, node, "label"), f"node {node!r}: label must be a string")
            label = node
        if "energy" in attrs:
            value = attrs["energy"]
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                problems.add(
                    doc.line(*where, node, "energy"),
                    f"node {node!r}: energy must be a whole number >= 0, got {value!r}",
                )
            else:
                energy[node] = value
        if "description" in attrs:
            descriptions[node] = str(attrs["description"])
        node_ids.append(node)
        labels.append(str(label))
    return node_ids, labels, energy, descriptions


def misspelt_link_type(link_type: str) -> str | None:
    """The special link type that ``link_type`` spells otherwise (in other case, or with
    spaces around it), or None: the one a user meant, for the error that says so."""
    folded = link_type.strip().casefold()
    return next((known for known in SPECIAL_LINK_TYPES if folded == known and link_type != known), None)


def _parse_link(doc: YamlDocument, item: Any, where: tuple[Any, ...], problems: ProblemList) -> Link | None:
    """One link in its short ``[a, b, type]`` or long mapping form (lines looked up only on error)."""
    if (
        isinstance(item, list)
        and len(item) == 3
        and all(isinstance(x, str) for x in item)
        and item[0] != item[1]
        and item[2]
        and item[2].strip().casefold() != INHIBITS  # (inhibits, and its misspellings: the checks below)
    ):
        return Link(item[0], item[1], item[2])  # the common short form, already valid
    if isinstance(item, list):
        if not 2 <= len(item) <= 3:
            problems.add(doc.line(*where), f"link must be [a, b] or [a, b, type], got {item!r}")
            return None
        fields_ = {"a": item[0], "b": item[1], "type": item[2] if len(item) == 3 else DEFAULT_LINK_TYPE}
    elif isinstance(item, dict):
        for key in sorted(set(item) - LINK_KEYS, key=str):
            problems.add(doc.line(*where, key), f"link: unknown key {key!r} (known: {', '.join(sorted(LINK_KEYS))})")
        if "a" not in item or "b" not in item:
            problems.add(doc.line(*where), "link needs both 'a' and 'b'")
            return None
        fields_ = dict(item)
    else:
        problems.add(
            doc.line(*where), f"link must be a list [a, b, type] or a mapping {{a: ..., b: ...}}, got {item!r}"
        )
        return None
    a, b = fields_["a"], fields_["b"]
    link_type = fields_.get("type", DEFAULT_LINK_TYPE)
    weight = fields_.get("weight", 1.0)
    directed = fields_.get("directed", False)
    errors = []
    if not isinstance(a, str) or not isinstance(b, str):
        errors.append(f"link ends must be node ids, got {a!r} and {b!r}")
    if not isinstance(link_type, str) or not link_type:
        errors.append(f"link type must be a non-empty string, got {link_type!r}")
    elif (known := misspelt_link_type(link_type)) is not None:
        errors.append(
            f"unknown link type {link_type!r}: did you mean {known!r}? (link types are case-exact; "
            "any other type is a positive link)"
        )
    if isinstance(weight, bool) or not isinstance(weight, (int, float)):
        errors.append(f"link weight must be a number, got {weight!r}")
    elif not 0 < weight <= MAX_LINK_WEIGHT:  # NaN fails too
        errors.append(f"link weight must be positive and finite, at most {MAX_LINK_WEIGHT:g}, got {weight!r}")
    if not isinstance(directed, bool):
        errors.append(f"link 'directed' must be true or false, got {directed!r}")
    if link_type == INHIBITS and directed is False and "directed" in fields_:
        errors.append("an inhibits link acts from a to b: it cannot be 'directed: false'")
    if not errors and a == b:
        errors.append(f"self link on {a!r}")
    for error in errors:
        problems.add(doc.line(*where), error)
    return None if errors else Link(a, b, link_type, float(weight), directed or link_type == INHIBITS)


def bulk_links(doc: YamlDocument, raw: Any, node_ids: list[str]) -> LinkTable | None:
    """The links of a bulk ``links:`` block (read by the YAML fast path) checked as arrays:
    every end a known node, no self link, no pair twice. None when any check fails: the
    per-link checks then report every problem with its line."""
    bulk = doc.blocks.get("links")
    if bulk is None or raw is not doc.data.get("links"):
        return None
    a, b, types = bulk.columns
    index = {node: i for i, node in enumerate(node_ids)}
    ia = np.fromiter(map(index.get, a, repeat(-1)), dtype=np.int64, count=len(a))
    ib = np.fromiter(map(index.get, b, repeat(-1)), dtype=np.int64, count=len(b))
    special = any(t.casefold() == INHIBITS for t in set(types))  # (or misspelt: the per-link checks say so)
    if (ia < 0).any() or (ib < 0).any() or (ia == ib).any() or special:
        return None
    pair = np.sort(np.minimum(ia, ib) * len(node_ids) + np.maximum(ia, ib))
    if (pair[1:] == pair[:-1]).any():
        return None
    return LinkTable(a, b, [t or DEFAULT_LINK_TYPE for t in types], ia, ib)


def _parse_links(
    doc: YamlDocument, raw: Any, known: set[str], problems: ProblemList, version: Any = FORMAT_VERSION
) -> Sequence[Link]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        problems.add(doc.line("links"), "'links' must be a list")
        return []
    links: list[Link] = []
    seen: dict[tuple[str, str, bool, bool], int] = {}
    for i, item in enumerate(raw):
        link = _parse_link(doc, item, ("links", i), problems)
        if link is None:
            continue
        missing = [end for end in (link.a, link.b) if end not in known]
        for end in missing:
            problems.add(doc.line("links", i), f"link names unknown node {end!r}")
        if missing:
            continue
        key = (
            (link.a, link.b, True, link.type == INHIBITS)
            if link.directed
            else ((link.a, link.b, False, False) if link.a < link.b else (link.b, link.a, False, False))
        )
        if key in seen:
            problems.add(
                doc.line("links", i),
                f"duplicate link {link.a} - {link.b} (first at line {doc.line('links', seen[key])})",
            )
            continue
        seen[key] = i
        links.append(link)
    _check_inhibitory(doc, links, [i for i in seen.values()], problems, version)
    return links


def _check_inhibitory(
    doc: YamlDocument, links: list[Link], where: list[int], problems: ProblemList, version: Any
) -> None:
    """``inhibits`` links need format 2, and may not join a pair a positive link joins."""
    positive = {frozenset((x.a, x.b)): i for x, i in zip(links, where) if x.type != INHIBITS}
    for link, i in zip(links, where):
        if link.type != INHIBITS:
            continue
        if not (isinstance(version, int) and version >= ONTOLOGY_VERSION):
            problems.add(
                doc.line("links", i),
                f"an inhibits link needs 'semnet: {ONTOLOGY_VERSION}' (format 1 readers would take it for a "
                "positive link)",
            )
        other = positive.get(frozenset((link.a, link.b)))
        if other is not None:
            problems.add(
                doc.line("links", i),
                f"inhibits link {link.a} -> {link.b} joins a pair a positive link joins (line "
                f"{doc.line('links', other)}): a node cannot both excite and inhibit another",
            )


def parse_tags(
    doc: YamlDocument, raw: Any, known: set[str], problems: ProblemList, where: tuple[Any, ...] = ("tags",)
) -> dict[str, tuple[str, ...]]:
    """Validate a ``tags:`` mapping (tag id -> list of node ids)."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        problems.add(doc.line(*where), "'tags' must be a mapping of tag id -> list of nodes")
        return {}
    tags: dict[str, tuple[str, ...]] = {}
    for tag, nodes in raw.items():
        line = doc.line(*where, tag)
        nodes = [nodes] if isinstance(nodes, str) else nodes
        if not isinstance(nodes, list) or not nodes or not all(isinstance(n, str) for n in nodes):
            problems.add(line, f"tag {tag!r}: must map to a non-empty list of node ids")
            continue
        unknown = [n for n in nodes if n not in known]
        for n in unknown:
            problems.add(line, f"tag {tag!r} names unknown node {n!r}")
        if not unknown:
            tags[str(tag)] = tuple(dict.fromkeys(nodes))
    return tags


def _report_duplicates(doc: YamlDocument, problems: ProblemList) -> None:
    for path, line in doc.duplicates:
        what = {"nodes": "node id", "tags": "tag id"}.get(str(path[-2]) if len(path) >= 2 else "", "key")
        problems.add(line, f"duplicate {what} {path[-1]!r}")


def ontology_from_document(doc: YamlDocument, prefix: tuple[Any, ...] = ()) -> Ontology:
    """Validate parsed YAML (at ``prefix`` inside the document) and build an Ontology."""
    problems = ProblemList(doc.path)
    data = doc.data
    for key in prefix:
        data = data.get(key) if isinstance(data, dict) else None
    if not isinstance(data, dict):
        raise InputFileError(
            "not an ontology: expected a mapping with 'semnet', 'nodes', 'links', 'tags'", doc.path, doc.line(*prefix)
        )
    _report_duplicates(doc, problems)
    _check_version(doc, data, problems)
    for key in sorted(set(data) - TOP_KEYS, key=str):
        problems.add(doc.line(*prefix, key), f"unknown key {key!r} (known: {', '.join(sorted(TOP_KEYS))})")
    name = data.get("name", Path(doc.path).stem)
    if not isinstance(name, str):
        problems.add(doc.line(*prefix, "name"), "'name' must be a string")
        name = str(name)
    defaults = _parse_defaults(doc, data.get("defaults"), problems, (*prefix, "defaults"))
    node_ids, labels, energy, descriptions = _parse_nodes(doc, data.get("nodes"), problems, (*prefix, "nodes"))
    known = set(node_ids)
    sub = _Prefixed(doc, prefix)
    bulk = bulk_links(doc, data.get("links"), node_ids) if not prefix and not problems.problems else None
    links = bulk if bulk is not None else _parse_links(sub, data.get("links"), known, problems, data.get("semnet"))
    tags = parse_tags(sub, data.get("tags"), known, problems)
    problems.raise_if_any()
    return Ontology(
        name=name,
        node_ids=node_ids,
        labels=labels,
        node_energy=energy,
        defaults=defaults,
        links=links,
        tags=tags,
        source=doc.path,
        descriptions=descriptions,
    )


class _Prefixed(YamlDocument):
    """A view of a document whose key paths start below ``prefix`` (for embedded ontologies)."""

    def __init__(self, doc: YamlDocument, prefix: tuple[Any, ...]) -> None:
        super().__init__(path=doc.path, data=doc.data, lines=doc.lines, duplicates=doc.duplicates, blocks=doc.blocks)
        self._prefix = prefix

    def line(self, *keys: Any) -> int | None:
        return super().line(*self._prefix, *keys)


def load_tag_file(path: str | Path, ontology: Ontology) -> dict[str, tuple[str, ...]]:
    """Read a separate tag database (a file with a ``tags:`` mapping) against an ontology."""
    doc = load_yaml(path)
    problems = ProblemList(doc.path)
    _report_duplicates(doc, problems)
    if not isinstance(doc.data, dict) or "tags" not in doc.data:
        raise InputFileError("not a tag database: expected a mapping with a 'tags:' key", doc.path, doc.line())
    for key in sorted(set(doc.data) - {"semnet", "tags", "name", "description"}, key=str):
        problems.add(doc.line(key), f"unknown key {key!r} in tag database")
    tags = parse_tags(doc, doc.data["tags"], set(ontology.node_ids), problems)
    problems.raise_if_any()
    return tags


def load_ontology(path: str | Path, tags_path: str | Path | None = None) -> Ontology:
    """Load and validate an ontology file; ``tags_path`` adds (and overrides) tags."""
    with no_gc():
        return ontology_from_file(load_yaml(path), tags_path)


def ontology_from_file(doc: YamlDocument, tags_path: str | Path | None = None) -> Ontology:
    """:func:`load_ontology` on a file already read (once, so that a pipe can be given too)."""
    if isinstance(doc.data, dict) and doc.data.get("kind") in ("network", "world"):
        option = "--network" if doc.data["kind"] == "network" else "--world or --sim"
        raise InputFileError(
            f"this is a {doc.data['kind']} file, not an ontology (give it to {option})", doc.path, doc.line("kind")
        )
    ontology = ontology_from_document(doc)
    ontology.files = (doc.path,)
    if tags_path is not None:
        ontology.files += (str(tags_path),)
        ontology.tags = {**ontology.tags, **load_tag_file(tags_path, ontology)}
        ontology.__dict__.pop("tag_nodes", None)
        ontology.__dict__.pop("digest", None)
    return ontology


def ontology_from_dict(data: dict[str, Any], source: str = "<memory>") -> Ontology:
    """Build an Ontology from plain data (tests, generators), with the same validation."""
    return ontology_from_document(YamlDocument(path=source, data=data))
