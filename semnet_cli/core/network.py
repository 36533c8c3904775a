"""A network: the ontology, the activation parameters and the learned contexts (docs/model.md §8).

A network is what ``learn`` produces and ``perform`` reads. In its file (YAML)::

    semnet: 1
    kind: network
    ontology: {...}              # the ontology, as in its own file
    parameters: {rate: 10.0, ...}  # activation parameters used when learning
    low_level: {...}             # the PSL settings shared by the contexts' libraries, when learned
    contexts:
      moving_object:
        threshold: 0.6
        a_max: 0.8214
        learning: {alpha: 0.05, test: paper, correction: holm}
        sessions: {history: [...], demonstration: [...]}
        weights: {box: 0.1986, ...}             # the context node's links (kept nodes)
        inhibitors: {person: 1.02, ...}         # format 2: learned inhibitory weights (docs/model.md §9)
        nodes: {box: {mu_h: ..., kept: true, weight: ...}, ...}   # every Table-1 column
        psl: {...}                              # the behaviour's PSL library, when learned

Reading the file is :mod:`semnet_cli.core.network_file`'s job; this module holds the model
and its serialised form. A network is never changed in place: :meth:`Network.with_contexts`
returns a new one.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from semnet_cli.core.context import Context, ContextRecognizer
from semnet_cli.core.ontology import FORMAT_VERSION, Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.io.atomic import write_text_atomic
from semnet_cli.io.yamlfile import dump_yaml, file_float

NETWORK_KIND = "network"
#: The network format version: 2 stores inhibitors (docs/model.md §9). A network without
#: any (no learned inhibitors, no ``inhibits`` link) is written as version 1, byte for byte
#: what earlier versions wrote, so older semnet versions still read it.
NETWORK_VERSION = 2


@dataclass(frozen=True)
class Network:
    """An ontology with learned contexts, ready to perform."""

    ontology: Ontology
    params: ActivationParams
    contexts: dict[str, Context] = field(default_factory=dict)
    source: str = "<memory>"
    low_level: dict[str, Any] | None = None  #: PSL settings shared by the contexts' libraries (event coding, ...)

    def with_contexts(self, contexts: Iterable[Context], low_level: dict[str, Any] | None = None) -> Network:
        """A new network with these contexts added (one of the same name is replaced),
        sorted by name; ``low_level`` replaces the shared PSL settings when given."""
        merged = dict(self.contexts)
        for context in contexts:
            merged[context.name] = context
        return replace(
            self,
            contexts=dict(sorted(merged.items())),
            low_level=self.low_level if low_level is None else low_level,
        )

    def recognizer(self) -> ContextRecognizer:
        """Equation 6 and the thresholds of every context, over this network's activation vectors."""
        return ContextRecognizer(self.contexts, self.ontology.index)

    @property
    def format_version(self) -> int:
        """The lowest network format that holds this network: 2 with inhibitors, else 1."""
        uses_inhibitors = self.ontology.has_inhibitory_links or any(
            c.inhibitors is not None for c in self.contexts.values()
        )
        return NETWORK_VERSION if uses_inhibitors else FORMAT_VERSION

    def to_dict(self) -> dict[str, Any]:
        """The network file's document."""
        return {
            "semnet": self.format_version,
            "kind": NETWORK_KIND,
            "ontology": self.ontology.to_dict(),
            "parameters": self.params.to_dict(),
            **({"low_level": self.low_level} if self.low_level is not None else {}),
            "contexts": {name: context_to_dict(ctx) for name, ctx in self.contexts.items()},
        }

    def save(self, path: str | Path, inputs: Iterable[str | Path] = ()) -> None:
        """Write the network file atomically (never over one of ``inputs``, the files read to learn it)."""
        write_text_atomic(path, dump_yaml(self.to_dict()), inputs=inputs)


def context_to_dict(ctx: Context) -> dict[str, Any]:
    """One context as the network file stores it."""
    out: dict[str, Any] = {
        "threshold": ctx.threshold,
        "a_max": file_float(ctx.a_max),
        "learning": ctx.settings.learning_dict(),
        "sessions": ctx.sessions,
        "weights": {node: file_float(w) for node, w in ctx.weights.items()},
        **({"inhibitors": {n: file_float(v) for n, v in ctx.inhibitors.items()}} if ctx.inhibitors is not None else {}),
        "nodes": {row.node: row.to_dict() for row in ctx.rows},
    }
    if ctx.psl is not None:
        out["psl"] = ctx.psl
    return out
