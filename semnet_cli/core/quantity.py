"""How many instances of a class a phase held, read from the class node's activation (docs/model.md §9).

With ``combine: sum`` a class node's spread value is the sum over the sources of what each
gives it (docs/model.md §4), so k instances read at once give their class k times what one
gives: an instance linked only to its class passes it its whole activation (share 1), so
three cups in view give Cup 3. The count of a phase is the class node's mean activation
over the samples it was active in, divided by what one instance gives it (the mean, over
the nodes linked to it by ``is-a``, of their share of the link to it). It is "about": decay
tails and paths from other nodes blur it; with ``combine: max`` activation holds no count.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from semnet_cli.core.ontology import Ontology
from semnet_cli.core.statistics import NodeTest

IS_A = "is-a"
#: A class whose count stays below this in both phases is not reported (see :func:`class_counts`).
MIN_COUNT = 0.9


@dataclass(frozen=True)
class ClassCount:
    """A class node's typical number of active instances in each phase."""

    node: str
    history: float
    demonstration: float

    def describe(self) -> str:
        """E.g. ``cup: about 3 instances in the demonstrations, 1 in the history``."""
        demo, history = _about(self.demonstration), _about(self.history)
        instances = "instance" if demo == "1" else "instances"
        return f"{self.node}: about {demo} {instances} in the demonstrations, {history} in the history"


def _about(count: float) -> str:
    """A count to one decimal, without it when it is whole."""
    rounded = round(count, 1)
    return f"{rounded:.0f}" if rounded == round(rounded) else f"{rounded:.1f}"


def instance_shares(ontology: Ontology, nodes: Iterable[str]) -> dict[str, float]:
    """What one instance at activation 1 gives each class in ``nodes``: the mean share of
    the edges into it from the nodes that are ``is-a`` it (classes without one left out).
    One pass over the links."""
    wanted = set(nodes)
    index, graph = ontology.index, ontology.graph
    shares: dict[str, list[float]] = {}
    for link in ontology.links:
        if link.type == IS_A and link.b in wanted:
            row, target = index[link.a], index[link.b]
            lo, hi = int(graph.indptr[row]), int(graph.indptr[row + 1])
            hit = np.flatnonzero(graph.targets[lo:hi] == target)
            if len(hit):
                shares.setdefault(link.b, []).append(float(graph.share[lo + hit[0]]))
    return {node: float(np.mean(values)) for node, values in shares.items()}


def typical_count(mean: float, n: int, active: int, unit: float) -> float:
    """The mean activation over the samples a node was active in, in instances."""
    return (mean * n / active) / unit if active and unit > 0 else 0.0


def class_counts(ontology: Ontology, rows: Iterable[NodeTest]) -> list[ClassCount]:
    """The counts of every kept class node of a context (its Table-1 rows), in row order;
    a class never near one instance's worth in either phase (reached only through other
    paths, e.g. Ball through Movable Obj. when a box is seen) is left out."""
    kept = [row for row in rows if row.kept]
    units = instance_shares(ontology, (row.node for row in kept))
    out = []
    for row in kept:
        unit = units.get(row.node, 0.0)
        if unit > 0:
            count = ClassCount(
                row.node,
                typical_count(row.mu_h, row.n_h, row.N_h, unit),
                typical_count(row.mu_l, row.n_l, row.N_l, unit),
            )
            if max(count.history, count.demonstration) >= MIN_COUNT:
                out.append(count)
    return out
