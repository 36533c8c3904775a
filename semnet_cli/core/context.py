"""A learned context node and equation 6, the one place a context's activation is computed (docs/model.md §5-6).

A context links to the nodes kept by learning, with their weights (equations 2-3). Its
activation in a sample is A_c = sum of w_x a_x over those nodes (equation 6); its ratio
A_c / A_max is what the threshold is held to when performing. A context may also have
learned inhibitors (:mod:`semnet_cli.core.inhibition`, docs/model.md §9): then
A_c = max(0, sum of w_x a_x - sum of v_y a_y).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from semnet_cli.core.effective import compare_effective
from semnet_cli.core.statistics import LearnSettings, NodeTest, PhaseSummary, a_max, compare_phases


@dataclass(frozen=True)
class Context:
    """A learned context node: its weighted links to the kept nodes, A_max and threshold."""

    name: str
    threshold: float
    a_max: float
    settings: LearnSettings
    rows: tuple[NodeTest, ...]
    sessions: dict[str, list[str]] = field(default_factory=dict)
    psl: dict[str, Any] | None = None
    #: inhibitor node -> its inhibitory weight v (docs/model.md §9); None: not learned (the paper's method)
    inhibitors: dict[str, float] | None = None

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
    compare = compare_effective if settings.test == "effective" else compare_phases
    rows = compare(node_ids, history, demo, settings)
    return Context(name, settings.threshold, a_max(rows), settings, tuple(rows), sessions or {})


def weight_arrays(context: Context, node_index: Mapping[str, int]) -> tuple[np.ndarray, np.ndarray]:
    """A context's kept nodes as (node positions, weights): the operands of equation 6."""
    weights = context.weights
    index = np.array([node_index[n] for n in weights], dtype=np.int64)
    return index, np.array(list(weights.values()), dtype=np.float64)


def inhibitor_arrays(context: Context, node_index: Mapping[str, int]) -> tuple[np.ndarray, np.ndarray]:
    """A context's inhibitors as (node positions, inhibitory weights); empty without any."""
    inhibitors = context.inhibitors or {}
    index = np.array([node_index[n] for n in inhibitors], dtype=np.int64)
    return index, np.array(list(inhibitors.values()), dtype=np.float64)


def context_activation(
    weights_index: np.ndarray,
    weights: np.ndarray,
    activation: np.ndarray,
    inhibitors: tuple[np.ndarray, np.ndarray] | None = None,
) -> float:
    """Equation 6: A_c = sum of w_x a_x over the context's kept nodes; with inhibitors
    (positions, weights v), A_c = max(0, that sum - sum of v_y a_y) (docs/model.md §9)."""
    a_c = float(np.dot(weights, activation[weights_index]))
    if inhibitors is not None and len(inhibitors[0]):
        a_c = max(0.0, a_c - float(np.dot(inhibitors[1], activation[inhibitors[0]])))
    return a_c


@dataclass(frozen=True)
class ContextState:
    """One context in one sample."""

    name: str
    activation: float
    ratio: float
    candidate: bool


class ContextRecognizer:
    """Equation 6 and the threshold test for every context of a network, per sample.

    ``node_index`` maps node ids to their positions in the activation vectors given to
    :meth:`evaluate` (the ontology's index)."""

    def __init__(self, contexts: Mapping[str, Context], node_index: Mapping[str, int]) -> None:
        self.names = sorted(contexts)
        self.arrays = [weight_arrays(contexts[name], node_index) for name in self.names]
        self.inhibitors = [inhibitor_arrays(contexts[name], node_index) for name in self.names]
        self.a_max = [contexts[name].a_max for name in self.names]
        self.threshold = [contexts[name].threshold for name in self.names]

    def evaluate(self, activation: np.ndarray) -> list[ContextState]:
        """Each context's A_c, ratio and candidacy for a dense activation vector."""
        states = []
        for name, (index, weights), inhibitors, amax, threshold in zip(
            self.names, self.arrays, self.inhibitors, self.a_max, self.threshold
        ):
            a_c = context_activation(index, weights, activation, inhibitors)
            ratio = a_c / amax
            states.append(ContextState(name, a_c, ratio, ratio >= threshold))
        return states

    @staticmethod
    def select_by_ratio(states: list[ContextState]) -> str | None:
        """Without a low-level controller: the candidate with the highest ratio."""
        candidates = [s for s in states if s.candidate]
        if not candidates:
            return None
        return min(candidates, key=lambda s: (-s.ratio, s.name)).name
