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

from semnet_cli.core.ontology import InhibitoryLinks, Ontology, PassingGraph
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


def _candidates(
    graph: PassingGraph,
    keys: np.ndarray,
    values: np.ndarray,
    nodes: np.ndarray,
    passing: np.ndarray,
    min_activation: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One hop's candidates: for each frontier entry (its (source slot, node) key, value and
    node), the key of each node it passes to, with the entry's value times that edge's
    share, where that stays at or above ``min_activation``. The frontier's values and key
    bases are repeated along the edges rather than gathered through an entry number, and
    the candidates are filtered only when some fall below ``min_activation``.

    ``passing`` is each entry's value times its node's largest share. With even shares
    (:attr:`PassingGraph.even_shares`) that is the very product along each of its edges, so
    the edges' shares are not read, and no candidate falls below ``min_activation`` (the
    entries were kept because ``passing`` is at or above it)."""
    starts = graph.indptr[nodes]
    counts = graph.indptr[nodes + 1] - starts
    ends = counts.cumsum()
    total = int(ends[-1])
    if total == 0:
        return EMPTY_INDEX, EMPTY_VALUES
    edge = (starts - (ends - counts)).repeat(counts) + np.arange(total, dtype=np.int64)
    cand_keys = (keys - nodes).repeat(counts) + graph.targets[edge]
    if graph.even_shares:
        return cand_keys, passing.repeat(counts)
    cand_vals = values.repeat(counts) * graph.share[edge]
    strong = (cand_vals >= min_activation).nonzero()[0]
    if len(strong) < total:
        return cand_keys[strong], cand_vals[strong]
    return cand_keys, cand_vals


def _sort_with_order(keys: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """The keys (0 <= key < ``bound``) ascending, and the permutation that sorts them,
    equal keys in their input order (what a stable argsort gives).

    Each key is shifted up and its position written into the low bits, so that the keys
    become distinct plain integers: one sort of those (numpy's vectorised sort, about 2.5x
    as fast as an argsort on a few thousand keys) gives both the keys and the order. When
    the shifted keys would not fit in 63 bits, a stable argsort."""
    shift = max(1, (len(keys) - 1).bit_length())
    if bound > 1 << (63 - shift):
        order = keys.argsort(kind="stable")
        return keys[order], order
    packed = np.left_shift(keys, shift, dtype=np.int64)  # (in 64 bits, whatever the keys' type)
    packed |= np.arange(len(keys), dtype=np.int64)
    packed.sort()
    return packed >> shift, packed & ((1 << shift) - 1)


def _first_of_runs(ordered: np.ndarray) -> np.ndarray:
    """For ascending keys, whether each is the first of its run of equal keys."""
    first = np.empty(len(ordered), dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return first


def _best_per_key(keys: np.ndarray, values: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique keys (ascending; each below ``bound``) with the largest value each."""
    if len(keys) == 0:
        return keys, values
    keys, order = _sort_with_order(keys, bound)
    starts = _first_of_runs(keys).nonzero()[0]
    return keys[starts], np.maximum.reduceat(values[order], starts)


def _join_sorted(
    keys: np.ndarray, values: np.ndarray, more_keys: np.ndarray, more_values: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two runs of ascending, distinct keys, with their values, joined in key order by one
    stable sort of the two joined: a single merge pass for numpy's timsort (cheaper than a
    binary search of every key of one run in the other). A key in both then sits as its
    entry of the first run at some position i, followed by its entry of the second at i + 1.

    Returns the keys, the values, where each entry came from (``order``: its position in
    the two runs one after the other, below ``len(keys)`` for the first) and the positions
    i of the keys in both."""
    joined = np.concatenate([keys, more_keys])
    order = joined.argsort(kind="stable")
    joined = joined[order]
    merged = np.concatenate([values, more_values])[order]
    both = (joined[1:] == joined[:-1]).nonzero()[0]
    return joined, merged, order, both


def _merge_best(
    keys: np.ndarray, values: np.ndarray, cand_keys: np.ndarray, cand_values: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One hop's best values merged in: ``keys``/``values`` (the best so far, ascending keys)
    and the hop's candidates (ascending, one per key), by :func:`_join_sorted`. Returns the
    new best (each key's larger value) and the candidates that improve on it (new keys, or
    larger values), in key order: the next frontier."""
    merged_keys, merged_values, order, both = _join_sorted(keys, values, cand_keys, cand_values)
    is_candidate = order >= len(keys)
    if len(both) == 0:
        at = is_candidate.nonzero()[0]
        return merged_keys, merged_values, merged_keys[at], merged_values[at]
    old, new = merged_values[both], merged_values[both + 1]
    is_candidate[both + 1] = new > old
    at = is_candidate.nonzero()[0]
    frontier_keys, frontier_values = merged_keys[at], merged_values[at]
    merged_values[both] = np.maximum(old, new)
    keep = np.empty(len(merged_keys), dtype=bool)
    keep.fill(True)
    keep[both + 1] = False
    at = keep.nonzero()[0]
    return merged_keys[at], merged_values[at], frontier_keys, frontier_values


def spread_parts(
    graph: PassingGraph,
    sources: np.ndarray,
    stimulus: np.ndarray,
    hop_limit: np.ndarray,
    min_activation: float,
) -> list[SparseActivation]:
    """What each source alone spreads (docs/model.md §4 step 2), one part per source in the
    given order (empty for a source whose stimulus is below ``min_activation``).

    All sources run at once, but the search never mixes them (its keys are (source slot,
    node) pairs), so a part is exactly what that source spreads on its own: a part can be
    reused whenever its source comes back with the same stimulus and energy.
    """
    # keys are (source slot, node) pairs as slot << bits | node: a node is a key's low bits
    bits = max(1, (len(graph.indptr) - 2).bit_length())
    low = (1 << bits) - 1
    sources = np.asarray(sources, dtype=np.int64)
    stimulus = np.asarray(stimulus, dtype=np.float64)
    hop_limit = np.asarray(hop_limit, dtype=np.int64)
    live = (stimulus >= min_activation).nonzero()[0]
    parts = [SparseActivation.empty()] * len(sources)
    if len(live) == 0:
        return parts
    slot_energy = hop_limit[live]
    all_energy = int(slot_energy.min())  # up to this hop every source still has energy
    # one key per source, ascending already: slot-major, and each node fits in the low bits
    best_keys, best_vals = (np.arange(len(live), dtype=np.int64) << bits) | sources[live], stimulus[live]
    frontier_keys, frontier_vals = best_keys, best_vals
    for hop in range(1, int(slot_energy.max()) + 1):
        nodes = frontier_keys & low
        # an entry spreads while its source has energy left and some edge keeps it strong enough
        passing = frontier_vals * graph.max_share[nodes]
        may_spread = passing >= min_activation
        if hop > all_energy:
            may_spread &= slot_energy[frontier_keys >> bits] >= hop
        at = may_spread.nonzero()[0]
        if len(at) == 0:
            break
        if len(at) < len(frontier_keys):
            frontier_keys, frontier_vals, nodes, passing = frontier_keys[at], frontier_vals[at], nodes[at], passing[at]
        cand_keys, cand_vals = _candidates(graph, frontier_keys, frontier_vals, nodes, passing, min_activation)
        if len(cand_keys) == 0:
            break
        cand_keys, cand_vals = _best_per_key(cand_keys, cand_vals, len(live) << bits)
        best_keys, best_vals, frontier_keys, frontier_vals = _merge_best(best_keys, best_vals, cand_keys, cand_vals)
    slot_bounds = best_keys.searchsorted(np.arange(len(live) + 1, dtype=np.int64) << bits)
    nodes = best_keys & low
    bounds = slot_bounds.tolist()
    for slot, source in enumerate(live.tolist()):
        lo, hi = bounds[slot], bounds[slot + 1]
        parts[source] = SparseActivation(nodes[lo:hi], best_vals[lo:hi])
    return parts


def combine_parts(parts: list[SparseActivation], min_activation: float, combine: str = "sum") -> SparseActivation:
    """The spread of several sources from their parts (:func:`spread_parts`): per node, the
    sum (or maximum) of what each source gives it, in source order, then what stays at or
    above ``min_activation``."""
    parts = [p for p in parts if len(p.index)]
    if not parts:
        return SparseActivation.empty()
    if len(parts) == 1:  # one source: its values are its spread (each is >= min_activation)
        return parts[0]
    if sum(len(p.index) for p in parts) <= SMALL:
        if min_activation > 0 and max(int(p.index[-1]) for p in parts) < SMALL_NETWORK:
            return _combine_dense(parts, min_activation, combine)
        return _combine_small(parts, min_activation, combine)
    # the nodes sorted, each node's values then side by side in source order (the sort is
    # stable), so that np.bincount adds them in source order from 0.0 and np.maximum.reduceat
    # takes their maximum (of positive values: as from 0.0)
    ordered, order = _sort_with_order(
        np.concatenate([p.index for p in parts]), 1 + max(int(p.index[-1]) for p in parts)
    )
    first = _first_of_runs(ordered)
    starts = first.nonzero()[0]
    index = ordered[starts]
    in_order = np.concatenate([p.values for p in parts])[order]
    if combine == "max":
        values = np.maximum.reduceat(in_order, starts)
    else:
        values = np.bincount(first.cumsum() - 1, weights=in_order, minlength=len(index))
    keep = values >= min_activation
    return SparseActivation(index[keep], values[keep])


#: Up to this many values, a combination or merge runs on Python floats: on a small network
#: (the 23-node apartment) numpy's per-call overhead is most of a step (docs/performance.md).
#: The arithmetic is the same IEEE double arithmetic in the same order, so the values are too.
SMALL = 96
#: Networks of up to this many nodes are stepped on Python floats altogether (:meth:`ActivationEngine._step_small`).
SMALL_NETWORK = 256


def _combine_dense(parts: list[SparseActivation], min_activation: float, combine: str) -> SparseActivation:
    """:func:`combine_parts` for few values on low node numbers (a small network): a dense
    array as long as the highest node, with no sort. ``np.bincount`` and ``np.maximum.at``
    add (or take the maximum) in input order from 0.0, as the general path does; a node no
    part reaches stays 0.0, below ``min_activation`` (> 0), so it is left out as there."""
    nodes = np.concatenate([p.index for p in parts])
    vals = np.concatenate([p.values for p in parts])
    if combine == "max":
        total: np.ndarray = np.zeros(int(nodes.max()) + 1, dtype=np.float64)
        np.maximum.at(total, nodes, vals)
    else:
        total = np.bincount(nodes, weights=vals)
    index = np.flatnonzero(total >= min_activation)
    return SparseActivation(index.astype(np.int64, copy=False), total[index])


def _combine_small(parts: list[SparseActivation], min_activation: float, combine: str) -> SparseActivation:
    """:func:`combine_parts` for few values: per node, in source order, the running sum
    from 0.0 (what ``np.bincount`` adds) or the running maximum from 0.0."""
    total: dict[int, float] = {}
    get = total.get
    if combine == "max":
        for part in parts:
            for node, value in zip(part.index.tolist(), part.values.tolist()):
                total[node] = max(get(node, 0.0), value)
    else:
        for part in parts:
            for node, value in zip(part.index.tolist(), part.values.tolist()):
                total[node] = get(node, 0.0) + value
    nodes = sorted(n for n, v in total.items() if v >= min_activation)
    return SparseActivation(np.array(nodes, dtype=np.int64), np.array([total[n] for n in nodes], dtype=np.float64))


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
    return combine_parts(spread_parts(graph, sources, stimulus, hop_limit, min_activation), min_activation, combine)


def inhibit(spread_values: SparseActivation, links: InhibitoryLinks, min_activation: float) -> SparseActivation:
    """The subtraction pass of ``inhibits`` links (docs/model.md §9), after the positive spread:
    each target b keeps S_b - sum of w_ab S_a over its inhibitors a, where S is the positive
    spread (never an inhibited value, so a cycle of inhibitions is one simultaneous pass and
    every value stays in [0, S_b]); what falls below ``min_activation`` is 0."""
    index, values = spread_values.index, spread_values.values
    if len(links) == 0 or len(index) == 0:
        return spread_values
    at = np.minimum(np.searchsorted(index, links.src), len(index) - 1)
    live = index[at] == links.src  # links whose inhibitor has a positive spread
    to = np.minimum(np.searchsorted(index, links.dst), len(index) - 1)
    live &= index[to] == links.dst  # and whose target has one to lose
    if not live.any():
        return spread_values
    loss = np.zeros(len(index), dtype=np.float64)
    np.add.at(loss, to[live], links.weight[live] * values[at[live]])
    kept = values - loss
    keep = kept >= min_activation
    return SparseActivation(index[keep], kept[keep])


def _decay_merge(
    index: np.ndarray, values: np.ndarray, decay: float, floor: float, now: SparseActivation
) -> tuple[np.ndarray, np.ndarray]:
    """The next state from the active nodes (sorted, no repeats) and this sample's spread:
    each active value decayed, a node in both taking the larger value, what falls below
    ``floor`` dropped (only decayed values can: spread values never do).

    The two sorted runs joined by :func:`_join_sorted`, then one compaction for the faint
    values and the repeats together, by positions (``.nonzero()`` then a gather is
    cheaper than boolean indexing of two arrays), so the cost is linear in the nodes
    touched."""
    decayed = values * decay
    if floor > 0 and len(index) + len(now.index) >= MERGE_IN_SCIPY:
        return _merge_maximum(index, decayed, floor, now)
    if len(index) + len(now.index) <= SMALL:
        state = {node: value for node, value in zip(index.tolist(), decayed.tolist()) if value >= floor}
        for node, value in zip(now.index.tolist(), now.values.tolist()):
            old = state.get(node)
            state[node] = value if old is None else (old if old >= value else value)
        nodes = sorted(state)
        return np.array(nodes, dtype=np.int64), np.array([state[n] for n in nodes], dtype=np.float64)
    # a node in both: its decayed entry at first, then its spread entry
    joined, merged, _, first = _join_sorted(index, decayed, now.index, now.values)
    keep = merged >= floor
    if len(first):
        merged[first] = np.maximum(merged[first], merged[first + 1])
        keep[first] = True  # the larger of the two is at least the spread value
        keep[first + 1] = False
    at = keep.nonzero()[0]
    return joined[at], merged[at]


#: From this many entries on, the decay merge is scipy.sparse's compiled merge of two sparse
#: vectors (:func:`_merge_maximum`): about 50 µs of fixed cost, and the arrays it builds, are
#: then well below what it saves (in the engine it broke even at about 2·10^4 entries and
#: took a sixth off a step at 2·10^5: 10^6 nodes, 100 fresh sources a sample).
MERGE_IN_SCIPY = 1 << 15


def _merge_maximum(
    index: np.ndarray, decayed: np.ndarray, floor: float, now: SparseActivation
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_decay_merge` for many entries (``floor`` > 0): the element-wise maximum of the
    decayed values and the spread as two sparse row vectors, which scipy computes in one
    compiled pass over both sorted index arrays (a third of the sort-based merge's time at
    2·10^5 entries). ``decayed`` is this merge's own array: it is changed.

    The same values: a node in both takes the larger (a maximum is exact). A decayed value
    below ``floor`` is set to 0 first (multiplied by False: the others by True, unchanged),
    and scipy's merge leaves out every 0 it would write. So it is dropped in the merge
    rather than after it, which changes nothing (where the spread also has the node, the
    spread value, at least ``floor``, is the larger); no other value is 0. That costs a
    sixth of selecting the strong values beforehand."""
    import scipy.sparse as sp

    np.multiply(decayed, decayed >= floor, out=decayed)
    size = 1 + max(int(index[-1]) if len(index) else 0, int(now.index[-1]) if len(now.index) else 0)
    old = sp.csr_array((decayed, index, np.array([0, len(index)])), shape=(1, size))
    new = sp.csr_array((now.values, now.index, np.array([0, len(now.index)])), shape=(1, size))
    old.has_canonical_format = new.has_canonical_format = True  # ascending, no repeats: the linear merge
    both = old.maximum(new)
    return both.indices.astype(np.int64, copy=False), both.data


class ActivationEngine:
    """The network's activation state, advanced one sample at a time.

    ``step`` takes this sample's sources (from :class:`semnet_cli.core.perception.Perception`)
    and updates the activation. The state is sparse: the active nodes (ascending) and
    their values, so that a step costs what its spread costs plus work in proportion to
    the active nodes, never to the whole network:

    * each source's part of the spread is kept (keyed by node, stimulus and energy) and
      reused when it comes back, so a sample whose sources are mostly the last ones'
      (RFID strengths that vary between reads of the same tags) runs the search only
      for the sources that changed;
    * decay is one multiplication of the active values, and the spread is merged into
      the active nodes in one pass over both sorted arrays (no set union);
    * :attr:`activation`, the dense vector the recognizer reads, is written only when it
      is read, and then only where it changed.

    The arithmetic is the one docs/model.md §4 gives, in the same order as before, so the
    values are the same to the last bit.
    """

    #: how many spread values the per-source cache may hold before it is emptied
    CACHE_VALUES = 1 << 21

    def __init__(self, ontology: Ontology, params: ActivationParams) -> None:
        self.ontology = ontology
        self.params = params
        self.graph = ontology.graph
        self.inhibitory = ontology.inhibitory
        self.size = ontology.size
        self.energy = np.full(self.size, params.energy, dtype=np.int64)
        for node, energy in ontology.node_energy.items():
            self.energy[ontology.index[node]] = energy
        self.decay = params.decay_factor
        self._dense = np.zeros(self.size, dtype=np.float64)
        self._dense_index = EMPTY_INDEX  #: where _dense is non-zero
        self._dense_valid = True
        self._active = EMPTY_INDEX
        self._values = EMPTY_VALUES
        self._last_sources: tuple[bytes, bytes] | None = None
        self._last_spread = SparseActivation.empty()
        self._steady: SparseActivation | None = None
        self._steady_sources: tuple[bytes, bytes] | None = None  #: the sources _steady is the state of
        self._parts: dict[tuple[int, float, int], SparseActivation] = {}
        self._cached_values = 0
        self.spread_evaluations = 0
        #: a small network's state as a dict (node -> value) too, stepped on Python floats
        self._small: dict[int, float] | None = {} if self.size <= SMALL_NETWORK else None
        self._last_spread_dict: dict[int, float] = {}

    @property
    def activation(self) -> np.ndarray:
        """The activation of every node (dense); valid until the next :meth:`step`."""
        if not self._dense_valid:
            self._dense[self._dense_index] = 0.0
            self._dense[self._active] = self._values
            self._dense_index = self._active
            self._dense_valid = True
        return self._dense

    def reset(self) -> None:
        """Forget all activation (a new run starts)."""
        self._set_state(EMPTY_INDEX, EMPTY_VALUES)
        self._last_sources = None
        self._last_spread = SparseActivation.empty()
        self._steady = None
        if self._small is not None:
            self._small = {}

    def _set_state(self, index: np.ndarray, values: np.ndarray) -> None:
        self._active, self._values = index, values
        self._dense_valid = False

    def spread(self, sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        """Spread values for these sources; reuses the last result when they are unchanged,
        and each source's part when that source comes back with the same stimulus."""
        return self._spread_keyed((sources.tobytes(), stimulus.tobytes()), sources, stimulus)

    def _spread_keyed(self, key: tuple[bytes, bytes], sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        """:meth:`spread`, with the sources' key already formed (:meth:`step` forms it once for both)."""
        if key != self._last_sources:
            self._last_spread = self._spread(sources, stimulus)
            self._last_sources = key
            self.spread_evaluations += 1
            if self._small is not None:
                self._last_spread_dict = dict(zip(self._last_spread.index.tolist(), self._last_spread.values.tolist()))
        return self._last_spread

    def _spread(self, sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        energy = self.energy[sources]
        keys = list(zip(sources.tolist(), stimulus.tolist(), energy.tolist()))
        parts = [self._parts.get(k) for k in keys]
        missing = [i for i, part in enumerate(parts) if part is None]
        if missing:
            at = np.array(missing, dtype=np.int64)
            fresh = spread_parts(self.graph, sources[at], stimulus[at], energy[at], self.params.min_activation)
            if self._cached_values > self.CACHE_VALUES:
                self._parts.clear()
                self._cached_values = 0
            for i, part in zip(missing, fresh):
                parts[i] = self._parts[keys[i]] = part
                self._cached_values += len(part.index) + 1
        combined = combine_parts([p for p in parts if p is not None], self.params.min_activation, self.params.combine)
        return inhibit(combined, self.inhibitory, self.params.min_activation) if len(self.inhibitory) else combined

    def step(self, sources: np.ndarray, stimulus: np.ndarray) -> SparseActivation:
        """Advance one sample: spread from the sources, then decay what is not stimulated.

        Each node's activation becomes the larger of its spread value and its previous
        activation decayed by one sample (docs/model.md §4); values below
        ``min_activation`` become 0. When the sources are unchanged and the activation
        already equals their spread (nothing left decaying), the next state is the same
        again: it is returned at once.
        """
        sources = np.asarray(sources, dtype=np.int64)
        stimulus = np.asarray(stimulus, dtype=np.float64)
        key = (sources.tobytes(), stimulus.tobytes())
        if self._steady is not None and key == self._steady_sources:
            return self._steady
        self._steady = None
        self._steady_sources = key
        now = self._spread_keyed(key, sources, stimulus)
        if self._small is not None:
            return self._step_small()
        if len(self._active) == 0:
            index, values = now.index, now.values
        else:
            index, values = _decay_merge(self._active, self._values, self.decay, self.params.min_activation, now)
        self._set_state(index, values)
        current = SparseActivation(index, values)
        if np.array_equal(index, now.index) and np.array_equal(values, now.values):
            self._steady = current
        return current

    def _step_small(self) -> SparseActivation:
        """:meth:`step` on Python floats, for a small network (the same products, the same
        maxima, in the same order: the same values)."""
        assert self._small is not None
        decay, floor = self.decay, self.params.min_activation
        state = {node: decayed for node, value in self._small.items() if (decayed := value * decay) >= floor}
        spread_now = self._last_spread_dict
        get = state.get
        for node, value in spread_now.items():
            old = get(node)
            if old is None or old < value:
                state[node] = value
        self._small = state
        nodes = sorted(state)
        current = SparseActivation(
            np.array(nodes, dtype=np.int64), np.array([state[n] for n in nodes], dtype=np.float64)
        )
        self._set_state(current.index, current.values)
        if state == spread_now:
            self._steady = current
        return current

    def current(self) -> SparseActivation:
        """The nodes with non-zero activation now, ascending, with their values."""
        return SparseActivation(self._active, self._values)
