"""``semnet validate``: say what a file is, and check it as the command that reads it would.

A YAML file is read once (so a pipe can be validated too) and checked by its kind
(docs/model.md §2): a network (``kind: network``) as ``perform`` reads it, low-level (PSL)
blocks included; a world (``kind: world``) as ``simulate`` reads it, its tags checked
against the ontology it names; a topic map (``kind: topic-map``, or roles alone) as
``--topics`` reads it; otherwise an ontology, with an optional ``--tags`` database.
A tag database alone, or an MCAP log, is named as such, with the command that checks it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from semnet_cli.core.network_file import is_network_document, network_from_document
from semnet_cli.core.ontology_file import ontology_from_file
from semnet_cli.errors import InputFileError, ParameterError, existing_file
from semnet_cli.io.mcap_log import MCAP_MAGIC
from semnet_cli.io.topic_map import MAP_KIND, ROLES, is_topic_map_document, topic_map_from_document
from semnet_cli.io.yamlfile import YamlDocument, load_yaml
from semnet_cli.pipelines.lowlevel_model import check_low_level
from semnet_cli.pipelines.simulate import checked_world_from_file


@dataclass(frozen=True)
class Validation:
    """What ``validate`` found: the file's kind and a one-line description of it."""

    kind: str  #: ontology | network | world | topic-map
    description: str


def _starts_like_mcap(path: Path) -> bool:
    if not path.is_file():  # a pipe: peeking would consume it
        return False
    with path.open("rb") as f:
        return f.read(len(MCAP_MAGIC)) == MCAP_MAGIC


def validate_file(path: str | Path, tags: str | Path | None = None) -> Validation:
    """Check a file by its kind (module docstring); every problem is a one-line error."""
    p = existing_file(path, "a YAML file")
    if _starts_like_mcap(p):
        raise InputFileError("an MCAP log, not a YAML file: semnet inspect shows what it holds", p)
    doc = load_yaml(p)
    kind = doc.data.get("kind") if isinstance(doc.data, dict) else None
    if tags is not None and kind in ("network", "world", MAP_KIND):
        raise ParameterError(f"--tags goes with an ontology; this is a {kind} file", p, doc.line("kind"))
    if is_network_document(doc):
        network = network_from_document(doc)
        check_low_level(network, doc)
        o = network.ontology
        names = ", ".join(network.contexts) or "none"
        return Validation(
            "network",
            f"network '{o.name}': {o.size} nodes, {len(o.links)} links, {len(o.tags)} tags, "
            f"{len(network.contexts)} context(s): {names}" + (" (with PSL)" if network.low_level else "") + " — valid",
        )
    if kind == "world":
        world = checked_world_from_file(doc)
        return Validation(
            "world",
            f"world '{world.name}': {len(world.rooms)} rooms, {len(world.doors)} doors, "
            f"{len(world.furniture)} furniture, {len(world.objects)} objects, "
            f"{len(world.situations)} situations — valid",
        )
    if is_topic_map_document(doc):
        if tags is not None:
            raise ParameterError(f"--tags goes with an ontology; this is a {MAP_KIND} file", p, doc.line())
        return _topic_map_validation(doc)
    if isinstance(doc.data, dict) and "tags" in doc.data and "nodes" not in doc.data:
        raise InputFileError(
            f"a tag database, not an ontology: check it against one with semnet validate ONTOLOGY.yaml --tags {p}",
            p,
            doc.line("tags"),
        )
    o = ontology_from_file(doc, tags)
    return Validation(
        "ontology", f"ontology '{o.name}': {o.size} nodes, {len(o.links)} links, {len(o.tags)} tags — valid"
    )


def _topic_map_validation(doc: YamlDocument) -> Validation:
    """A topic map checked as ``--topics`` reads it: each role it sets, and what to."""
    topic_map = topic_map_from_document(doc)
    named = [role for role in ROLES if role in doc.data]
    shown = ", ".join(
        f"{role} {' '.join(topic_map[role].topics) or 'off'}" + (" (custom fields)" if topic_map[role].fields else "")
        for role in named
    )
    return Validation("topic-map", f"topic map: {shown} — valid")
