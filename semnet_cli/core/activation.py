"""Spreading and decaying activation (docs/model.md §4), vectorised with numpy.

What one source s with stimulus x_s gives node j is the strongest path: the maximum, over
paths of at most ``energy(s)`` links, of x_s times the product of the shares w_uv / W_u
along the path; a path is followed only while its value stays at or above
``min_activation``. Contributions of different sources are summed (or maxed). A node's
activation is then the larger of this spread value and its previous activation decayed by
one sample period of half-life decay; values below ``min_activation`` are 0.

The spread is a hop-bounded max-product Bellman-Ford run for all sources at once: the
state is a sorted array of (source slot, node) keys with their best values, and each hop
expands only the entries that improved on the previous hop and whose strongest edge can
still carry them above ``min_activation`` (a per-node bound precomputed with the graph,
so the pruning never changes a value). Work is therefore
proportional to the part of the network the sources reach, never to the whole network,
and an unchanged set of sources reuses the previous spread outright.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semnet_cli.core.ontology import Ontology, PassingGraph
from semnet_cli.core.parameters import ActivationParams

EMPTY_INDEX = np.empty(0, dtype=np.int64)
EMPTY_VALUES = np.empty(0, dtype=np.float64)


@dataclass(frozen=True)
class SparseActivation:
    """Node positions (ascending) and their activation values; every value is > 0."""

    index: np.ndarray
    values: np.ndarray

    @staticmethod
    def empty() -> SparseActivation:
        return SparseActivation(EMPTY_INDEX, EMPTY_VALUES)

    def to_dense(self, size: int) -> np.ndarray:
        dense = np.zeros(size, dtype=np.float64)
        dense[self.index] = self.values
        return dense


def _expand(graph: PassingGraph, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each frontier entry, the positions of its outgoing edges: (entry, edge) pairs."""
    starts = graph.indptr[nodes]
    counts = graph.indptr[nodes + 1] - starts
    total = int(counts.sum())
    if total == 0:
        return EMPTY_INDEX, EMPTY_INDEX
    entry = np.repeat(np.arange(len(nodes), dtype=np.int64), counts)
    first_edge_of_entry = np.cumsum(counts) - counts
    edge = starts[entry] + (np.arange(total, dtype=np.int64) - first_edge_of_entry[entry])
    return entry, edge


def _best_per_key(keys: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique keys (ascending) with the largest value each."""
    if len(keys) == 0:
        return keys, values
    order = np.argsort(keys)  # any order among equal keys: reduceat takes their maximum
    keys, values = keys[order], values[order]
    first = np.empty(len(keys), dtype=bool)
    first[0] = True
    np.not_equal(keys[1:], keys[:-1], out=first[1:])
    starts = np.flatnonzero(first)
    return keys[starts], np.maximum.reduceat(values, starts)


def spread(
    graph: PassingGraph,
    sources: np.ndarray,
    stimulus: np.ndarray,
    hop_limit: np.ndarray,
    min_activation: float,
    combine: str = "sum",
) -> SparseActivation:
    """The spread values of docs/model.md §4 step 2 for the given sources.

    ``sources`` are distinct node positions, ``stimulus`` their values in [0, 1],
    ``hop_limit`` the energy of each source (link levels it may spread).
    """
    n = len(graph.indptr) - 1
    sources = np.asarray(sources, dtype=np.int64)
    stimulus = np.asarray(stimulus, dtype=np.float64)
    hop_limit = np.asarray(hop_limit, dtype=np.int64)
    live = stimulus >= min_activation
    sources, stimulus, hop_limit = sources[live], stimulus[live], hop_limit[live]
    if len(sources) == 0:
        return SparseActivation.empty()
    slot_energy = hop_limit
    best_keys, best_vals = _best_per_key(np.arange(len(sources), dtype=np.int64) * n + sources, stimulus)
    frontier_keys, frontier_vals = best_keys, best_vals
    for hop in range(1, int(slot_energy.max()) + 1):
        slots = frontier_keys // n
        # an entry spreads while its source has energy left and some edge keeps it strong enough
        may_spread = (slot_energy[slots] >= hop) & (
            frontier_vals * graph.max_share[frontier_keys - slots * n] >= min_activation
        )
        if not may_spread.all():
            frontier_keys, frontier_vals, slots = (
                frontier_keys[may_spread],
                frontier_vals[may_spread],
                slots[may_spread],
            )
        if len(frontier_keys) == 0:
            break
        entry, edge = _expand(graph, frontier_keys - slots * n)
        cand_vals = frontier_vals[entry] * graph.share[edge]
        strong = cand_vals >= min_activation
        cand_keys = slots[entry[strong]] * n + graph.targets[edge[strong]]
        cand_keys, cand_vals = _best_per_key(cand_keys, cand_vals[strong])
        pos = np.searchsorted(best_keys, cand_keys)
        at = np.minimum(pos, len(best_keys) - 1)
        known = best_keys[at] == cand_keys
        improved = ~known | (cand_vals > best_vals[at])
        cand_keys, cand_vals, known, pos = cand_keys[improved], cand_vals[improved], known[improved], pos[improved]
        best_vals[pos[known]] = cand_vals[known]
        fresh = ~known
        if fresh.any():
            best_keys = np.insert(best_keys, pos[fresh], cand_keys[fresh])
            best_vals = np.insert(best_vals, pos[fresh], cand_vals[fresh])
        frontier_keys, frontier_vals = cand_keys, cand_vals
    nodes = best_keys % n
    index, inverse = np.unique(nodes, return_inverse=True)
    if combine == "max":
        values: np.ndarray = np.zeros(len(index), dtype=np.float64)
        np.maximum.at(values, inverse, best_vals)
    else:
        values = np.bincount(inverse, weights=best_vals, minlength=len(index))
    keep = values >= min_activation
    return SparseActivation(index[keep], values[keep])


class ActivationEngine:
    """The network's activation state, advanced one sample at a time.

    ``step`` takes this sample's sources (from :class:`semnet_cli.core.perception.Perception`)
    and updates :attr:`activation` (dense, one value per node) touching only the nodes that
    are active or reached.
    """

    def __init__(self, ontology: Ontology, params: ActivationParams) -> None:
        self.ontology = ontology
        self.params = params
        self.graph = ontology.graph
        self.size = ontology.size
        self.energy = np.full(self.size, params.energy, dtype=np.int64)
        for node, energy in ontology.node_energy.items():
            self.energy[ontology.index[node]] = energy
        self.decay = params.decay_factor
        self.activation = np.zeros(self.size, dtype=np.float64)
        self._active = EMPTY_INDEX
        self._last_sources: tuple[bytes, bytes] | None = None
        self._last_spread = SparseActivation.empty()
        self._steady: SparseActivation | None = None
        self.spread_evaluations = 0

    def reset(self) -> None:
        """Forget all activation (a new run starts)."""
        self.activation[self._active] = 0.0
        self._active = EMPTY_INDEX
        self._last_sources = None
        self._last_spread = SparseActivation.empty()
        self._steady = None

    def spread(self, sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        """Spread values for these sources; reuses the last result when they are unchanged."""
        key = (sources.tobytes(), stimulus.tobytes())
        if key != self._last_sources:
            self._last_spread = spread(
                self.graph, sources, stimulus, self.energy[sources], self.params.min_activation, self.params.combine
            )
            self._last_sources = key
            self.spread_evaluations += 1
        return self._last_spread

    def step(self, sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        """Advance one sample: spread from the sources, then decay what is not stimulated.

        When the sources are unchanged and the activation already equals their spread
        (nothing left decaying), the next state is the same again: it is returned at once.
        """
        sources = np.asarray(sources, dtype=np.int64)
        stimulus = np.asarray(stimulus, dtype=np.float64)
        if self._steady is not None and (sources.tobytes(), stimulus.tobytes()) == self._last_sources:
            return self._steady
        self._steady = None
        spread_now = self.spread(sources, stimulus)
        act = self.activation
        act[self._active] *= self.decay
        act[spread_now.index] = np.maximum(act[spread_now.index], spread_now.values)
        touched = np.union1d(self._active, spread_now.index)
        faint = act[touched] < self.params.min_activation
        act[touched[faint]] = 0.0
        self._active = touched[~faint]
        now = self.current()
        if np.array_equal(now.index, spread_now.index) and np.array_equal(now.values, spread_now.values):
            self._steady = now
        return now

    def current(self) -> SparseActivation:
        """The nodes with non-zero activation now, ascending, with their values."""
        return SparseActivation(self._active, self.activation[self._active])
