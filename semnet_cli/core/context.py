"""A learned context node and equation 6, the one place a context's activation is computed (docs/model.md §5-6).

A context links to the nodes kept by learning, with their weights (equations 2-3). Its
activation in a sample is A_c = sum of w_x a_x over those nodes (equation 6); its ratio
A_c / A_max is what the threshold is held to when performing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from semnet_cli.core.statistics import LearnSettings, NodeTest, PhaseSummary, a_max, compare_phases


@dataclass
class Context:
    """A learned context node: its weighted links to the kept nodes, A_max and threshold."""

    name: str
    threshold: float
    a_max: float
    settings: LearnSettings
    rows: tuple[NodeTest, ...]
    sessions: dict[str, list[str]] = field(default_factory=dict)
    psl: dict[str, Any] | None = None

    @property
    def weights(self) -> dict[str, float]:
        return {r.node: r.weight for r in self.rows if r.kept and r.weight > 0}

    def kept_nodes(self) -> list[str]:
        return [r.node for r in self.rows if r.kept]


def fit_context(
    name: str,
    node_ids: list[str],
    history: PhaseSummary,
    demo: PhaseSummary,
    settings: LearnSettings,
    sessions: dict[str, list[str]] | None = None,
) -> Context:
    """Learn one context from the two phases' statistics."""
    rows = compare_phases(node_ids, history, demo, settings)
    return Context(name, settings.threshold, a_max(rows), settings, tuple(rows), sessions or {})


def context_activation(weights_index: np.ndarray, weights: np.ndarray, activation: np.ndarray) -> float:
    """Equation 6: A_c = sum of w_x a_x over the context's kept nodes."""
    return float(np.dot(weights, activation[weights_index]))
