"""What a figure shows, independent of its format: the ontology, the contexts, the activation.

A context is drawn as a square node with one link to each kept node, labelled with the
node's weight w_x (equations 2-3), and one red link with a flat bar head to each learned
inhibitor, labelled -v_y (docs/model.md §9); with an activation log it also shows A_c
(equation 6) and A_c / A_max (docs/model.md §5-6).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semnet_cli.core.ontology import Ontology

IS_A = "is-a"


@dataclass
class ContextView:
    """A context as drawn: its weights, A_max, threshold and (with a log) A_c."""

    name: str
    weights: dict[str, float]
    a_max: float
    threshold: float
    activation: float | None = None
    inhibitors: dict[str, float] = field(default_factory=dict)  #: node -> inhibitory weight v

    def activation_of(self, values: dict[str, float]) -> float:
        """A_c for these node activations: equation 6, less the inhibitors' part, at least 0."""
        positive = sum(w * values.get(n, 0.0) for n, w in self.weights.items())
        if not self.inhibitors:
            return positive
        return max(0.0, positive - sum(v * values.get(n, 0.0) for n, v in self.inhibitors.items()))

    @property
    def ratio(self) -> float | None:
        if self.activation is None or self.a_max <= 0:
            return None
        return self.activation / self.a_max

    @property
    def node_id(self) -> str:
        return f"context:{self.name}"

    @property
    def label(self) -> str:
        return " ".join(w.capitalize() for w in self.name.replace("-", "_").split("_"))


@dataclass
class Scene:
    """Everything to draw, independent of the output format."""

    title: str
    ontology: Ontology
    contexts: list[ContextView] = field(default_factory=list)
    activation: dict[str, float] | None = None
    at_s: float | None = None
    sample: int | None = None
