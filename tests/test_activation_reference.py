"""The activation engine (core/activation.py: sparse state, per-source spread cache,
sorted merges) against the engine it replaced, kept here as the reference: the same
activation after every step, to 1e-12 (and in fact to the bit), on random graphs, random
source schedules (repeated, changed, varying strengths, none) and random parameters."""

from __future__ import annotations

import numpy as np
from combine_reference import combine_by_unique
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.core.activation import EMPTY_INDEX, ActivationEngine, SparseActivation, spread
from semnet_cli.core.ontology import PassingGraph
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationParams


def _expand(graph, nodes):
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


def _best_per_key(keys, values):
    """Unique keys (ascending) with the largest value each."""
    if len(keys) == 0:
        return keys, values
    order = np.argsort(keys)
    keys, values = keys[order], values[order]
    first = np.concatenate(([True], keys[1:] != keys[:-1]))
    starts = np.flatnonzero(first)
    return keys[starts], np.maximum.reduceat(values, starts)


def ref_spread(graph, sources, stimulus, hop_limit, min_activation, combine="sum"):
    """The whole-batch spread as it was (one search for all sources, then summed)."""
    n = len(graph.indptr) - 1
    live = stimulus >= min_activation
    sources, stimulus, hop_limit = sources[live], stimulus[live], hop_limit[live]
    if len(sources) == 0:
        return SparseActivation.empty()
    best_keys, best_vals = _best_per_key(np.arange(len(sources), dtype=np.int64) * n + sources, stimulus)
    frontier_keys, frontier_vals = best_keys, best_vals
    for hop in range(1, int(hop_limit.max()) + 1):
        slots = frontier_keys // n
        may = (hop_limit[slots] >= hop) & (frontier_vals * graph.max_share[frontier_keys - slots * n] >= min_activation)
        frontier_keys, frontier_vals, slots = frontier_keys[may], frontier_vals[may], slots[may]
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
    return combine_by_unique(best_keys % n, best_vals, min_activation, combine)


class RefEngine:
    """The dense engine as it was: decay every active node, union the index sets."""

    def __init__(self, graph, size, energy, params):
        self.graph, self.energy, self.params = graph, energy, params
        self.activation = np.zeros(size)
        self.active = EMPTY_INDEX

    def step(self, sources, stimulus):
        now = ref_spread(
            self.graph, sources, stimulus, self.energy[sources], self.params.min_activation, self.params.combine
        )
        act = self.activation
        act[self.active] *= self.params.decay_factor
        act[now.index] = np.maximum(act[now.index], now.values)
        touched = np.union1d(self.active, now.index)
        faint = act[touched] < self.params.min_activation
        act[touched[faint]] = 0.0
        self.active = touched[~faint]
        return SparseActivation(self.active, act[self.active])


@st.composite
def cases(draw):
    n = draw(st.integers(2, 40))
    m = draw(st.integers(0, 4 * n))
    src = np.array(draw(st.lists(st.integers(0, n - 1), min_size=m, max_size=m)), dtype=np.int64)
    dst = np.array(draw(st.lists(st.integers(0, n - 1), min_size=m, max_size=m)), dtype=np.int64)
    weight = np.array(draw(st.lists(st.floats(0.1, 5.0), min_size=m, max_size=m)), dtype=np.float64)
    ok = src != dst
    pairs = {}
    for a, b, w in zip(src[ok].tolist(), dst[ok].tolist(), weight[ok].tolist()):
        pairs.setdefault((a, b), w)
    edges = np.array(list(pairs) or [(0, 1)], dtype=np.int64).reshape(-1, 2)
    weights = np.array(list(pairs.values()) or [1.0])
    graph = PassingGraph.from_edges(n, edges[:, 0], edges[:, 1], weights)
    params = ActivationParams(
        energy=draw(st.integers(0, 5)),
        min_activation=draw(st.sampled_from([0.001, 0.01, 0.05, 0.2])),
        half_life=draw(st.sampled_from([0.05, 0.5, 3.0])),
        combine=draw(st.sampled_from(["sum", "max"])),
    )
    energy = np.array(draw(st.lists(st.integers(0, 5), min_size=n, max_size=n)), dtype=np.int64)
    strengths = st.sampled_from([1.0, 0.5, 0.25, 0.005, 0.9, 0.3333])
    sets = st.lists(st.tuples(st.integers(0, n - 1), strengths), max_size=6).map(dict)
    schedule = draw(st.lists(st.one_of(sets, st.just("same")), min_size=1, max_size=25))
    return n, graph, params, energy, schedule


class _Ontology:
    """Just what ActivationEngine reads of an ontology."""

    def __init__(self, graph, size, params):
        from semnet_cli.core.ontology import InhibitoryLinks

        self.graph, self.size, self.node_energy, self.index = graph, size, {}, {}
        empty = np.empty(0, dtype=np.int64)
        self.inhibitory = InhibitoryLinks(empty, empty, np.empty(0))  # no inhibits links


@settings(max_examples=150, deadline=None)
@given(cases())
def test_engine_equals_the_reference_engine(case) -> None:
    from semnet_cli.core import activation

    small, network, in_scipy = activation.SMALL, activation.SMALL_NETWORK, activation.MERGE_IN_SCIPY
    try:  # numpy throughout (with every decay merge in scipy, and none); numpy with small combinations
        # on Python floats; a small network on Python floats
        for activation.SMALL, activation.SMALL_NETWORK, activation.MERGE_IN_SCIPY in (
            (0, 0, 0),
            (0, 0, 1 << 62),
            (small, 0, in_scipy),
            (small, network, in_scipy),
        ):
            _engine_equals_the_reference(case)
    finally:
        activation.SMALL, activation.SMALL_NETWORK, activation.MERGE_IN_SCIPY = small, network, in_scipy


def _engine_equals_the_reference(case) -> None:
    n, graph, params, energy, schedule = case
    engine = ActivationEngine(_Ontology(graph, n, params), params)  # type: ignore[arg-type]
    engine.energy = energy
    ref = RefEngine(graph, n, energy, params)
    current: dict[int, float] = {}
    for k, item in enumerate(schedule):
        if item != "same":
            current = item
        if k == len(schedule) // 2 and k % 3 == 0:
            engine.reset()
            ref = RefEngine(graph, n, energy, params)
        sources = np.array(sorted(current), dtype=np.int64)
        stimulus = np.array([current[s] for s in sorted(current)], dtype=np.float64)
        got, want = engine.step(sources, stimulus), ref.step(sources, stimulus)
        assert np.array_equal(got.index, want.index)
        assert np.max(np.abs(got.values - want.values), initial=0.0) <= 1e-12
        assert np.array_equal(got.values, want.values)  # in fact the same to the bit
        assert np.array_equal(engine.activation, ref.activation)


@settings(max_examples=80, deadline=None)
@given(cases())
def test_spread_equals_the_whole_batch_spread(case) -> None:
    _n, graph, params, energy, schedule = case
    for item in schedule:
        if item == "same":
            continue
        sources = np.array(sorted(item), dtype=np.int64)
        stimulus = np.array([item[s] for s in sorted(item)], dtype=np.float64)
        got = spread(graph, sources, stimulus, energy[sources], params.min_activation, params.combine)
        want = ref_spread(graph, sources, stimulus, energy[sources], params.min_activation, params.combine)
        assert np.array_equal(got.index, want.index) and np.array_equal(got.values, want.values)


def test_large_decay_merges_equal_the_reference() -> None:
    """Steps whose decaying tail is tens of thousands of nodes, so the decay merge runs in
    scipy at the default threshold (10^5 nodes, 100 fresh sources a sample): the reference's
    activation after every step, to the bit."""
    from semnet_cli.core import activation

    rng = np.random.default_rng(1)
    n = 100_000
    a, b = rng.integers(0, n, 5 * n), rng.integers(0, n, 5 * n)
    keep = a != b
    graph = PassingGraph.from_edges(
        n, np.concatenate([a[keep], b[keep]]), np.concatenate([b[keep], a[keep]]), np.ones(2 * int(keep.sum()))
    )
    params = ActivationParams(energy=4, min_activation=0.001, half_life=3.0)
    engine = ActivationEngine(_Ontology(graph, n, params), params)  # type: ignore[arg-type]
    ref = RefEngine(graph, n, np.full(n, 4), params)
    merged_in_scipy = 0
    for _ in range(30):
        sources = np.sort(rng.choice(n, size=100, replace=False))
        stimulus = rng.choice([1.0, 0.5, 0.25], size=100)
        merged_in_scipy += len(engine.current().index) >= activation.MERGE_IN_SCIPY
        got, want = engine.step(sources, stimulus), ref.step(sources, stimulus)
        assert np.array_equal(got.index, want.index) and np.array_equal(got.values, want.values)
    assert merged_in_scipy >= 10  # the path under test was taken


def test_apartment_engine_equals_the_reference_over_a_long_schedule() -> None:
    o = load_ontology("ontologies/apartment.yaml")
    params = o.params()
    engine, ref = ActivationEngine(o, params), RefEngine(o.graph, o.size, np.full(o.size, params.energy), params)
    rng = np.random.default_rng(0)
    for _ in range(400):
        sources = np.sort(rng.choice(o.size, size=int(rng.integers(0, 5)), replace=False))
        stimulus = np.round(rng.random(len(sources)), 1)
        got, want = engine.step(sources, stimulus), ref.step(sources, stimulus)
        assert np.array_equal(got.index, want.index) and np.array_equal(got.values, want.values)


def ref_from_edges(n, src, dst, weight):
    order = np.lexsort((dst, src))
    src, dst, weight = src[order], dst[order], weight[order]
    out_weight = np.bincount(src, weights=weight, minlength=n)
    share = weight / out_weight[src] if len(src) else weight
    return dst, share, out_weight


@settings(max_examples=100, deadline=None)
@given(
    st.integers(1, 30), st.lists(st.tuples(st.integers(0, 29), st.integers(0, 29), st.floats(0.1, 5.0)), max_size=80)
)
def test_graph_build_orders_edges_as_a_stable_sort_does(n, edges) -> None:
    edges = [(a % n, b % n, w) for a, b, w in edges]
    edges += [(a, b, w * 1.37 + 0.01) for a, b, w in edges]  # every pair twice, with other weights: ties
    src = np.array([e[0] for e in edges], dtype=np.int64)
    dst = np.array([e[1] for e in edges], dtype=np.int64)
    weight = np.array([e[2] for e in edges], dtype=np.float64)
    graph = PassingGraph.from_edges(n, src, dst, weight)
    want_dst, want_share, _ = ref_from_edges(n, src, dst, weight)
    assert np.array_equal(graph.targets, want_dst) and np.array_equal(graph.share, want_share)


def test_large_graph_build_orders_edges_as_a_stable_sort_does() -> None:
    rng = np.random.default_rng(5)
    n, m = 5000, 80_000
    src, dst = rng.integers(0, n, m), rng.integers(0, n, m)
    weight = rng.random(m) + 0.1
    for with_repeats, equal in ((False, False), (False, True), (True, False)):
        if not with_repeats:
            keep = np.unique(src * n + dst, return_index=True)[1]
            s, d, w = src[keep], dst[keep], weight[keep]
        else:
            s, d, w = src, dst, weight  # (random pairs repeat: the sort path)
        if equal:
            w = np.ones(len(s))
        graph = PassingGraph.from_edges(n, s, d, w)
        want_dst, want_share, _ = ref_from_edges(n, s, d, w)
        assert np.array_equal(graph.targets, want_dst) and np.array_equal(graph.share, want_share)
        assert np.array_equal(graph.indptr, np.concatenate([[0], np.cumsum(np.bincount(s, minlength=n))]))
        rows = np.repeat(np.arange(n), np.diff(graph.indptr))
        want_max = np.zeros(n)
        for row, value in zip(rows.tolist(), want_share.tolist()):
            want_max[row] = max(want_max[row], value)
        assert np.array_equal(graph.max_share, want_max)
