"""The activation engine against docs/model.md §4: the worked example, hand-computed decay,
and random small graphs against a brute-force path enumeration."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from combine_reference import combine_by_unique
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.core import activation as act
from semnet_cli.core.activation import ActivationEngine, spread
from semnet_cli.core.ontology import PassingGraph
from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
from semnet_cli.core.parameters import ActivationParams

APARTMENT = "ontologies/apartment.yaml"


def values_of(ontology, activation) -> dict[str, float]:
    return {ontology.node_ids[i]: v for i, v in zip(activation.index.tolist(), activation.values.tolist())}


def sources_for(ontology, *nodes):
    index = np.array(sorted(ontology.index[n] for n in nodes), dtype=np.int64)
    return index, np.ones(len(index))


def test_worked_example_of_spec_section_4():
    o = load_ontology(APARTMENT)
    engine = ActivationEngine(o, o.params())
    got = values_of(o, engine.step(*sources_for(o, "box1", "blue")))
    expected = {
        "box1": 1,
        "box": 1,
        "movable_object": 0.5,
        "ball": 0.25,
        "ball1": 0.125,
        "blue": 1,
        "color": 1,
        "red": 1 / 3,
        "green": 1 / 3,
    }
    assert got.keys() == expected.keys()
    for node, value in expected.items():
        assert got[node] == pytest.approx(value, abs=1e-9), node


def test_energy_limits_link_levels():
    o = load_ontology(APARTMENT)
    engine = ActivationEngine(o, o.params(energy=2))
    got = values_of(o, engine.step(*sources_for(o, "box1")))
    assert got == pytest.approx({"box1": 1.0, "box": 1.0, "movable_object": 0.5})


def test_per_node_energy_overrides_the_default():
    data = {
        "semnet": 1,
        "defaults": {"energy": 1},
        "nodes": {"a": {"energy": 3}, "b": {}, "c": {}, "d": {}},
        "links": [["a", "b", "x"], ["b", "c", "x"], ["c", "d", "x"]],
        "tags": {},
    }
    o = ontology_from_dict(data)
    engine = ActivationEngine(o, o.params())
    assert values_of(o, engine.step(*sources_for(o, "a"))) == pytest.approx({"a": 1, "b": 1, "c": 0.5, "d": 0.25})
    engine.reset()
    assert values_of(o, engine.step(*sources_for(o, "b"))) == pytest.approx({"b": 1, "a": 0.5, "c": 0.5})


def test_weights_divide_activation_and_directed_links_pass_one_way():
    data = {
        "semnet": 1,
        "nodes": {"s": {}, "heavy": {}, "light": {}, "back": {}},
        "links": [
            {"a": "s", "b": "heavy", "weight": 3.0},
            {"a": "s", "b": "light", "weight": 1.0},
            {"a": "back", "b": "s", "directed": True},
        ],
        "tags": {},
    }
    o = ontology_from_dict(data)
    engine = ActivationEngine(o, o.params())
    got = values_of(o, engine.step(*sources_for(o, "s")))
    # W_s = 3 + 1 (the directed link back -> s does not count for s); heavy has one link back to s
    assert got == pytest.approx({"s": 1.0, "heavy": 0.75, "light": 0.25})
    engine.reset()
    got = values_of(o, engine.step(*sources_for(o, "back")))
    assert got == pytest.approx({"back": 1.0, "s": 1.0, "heavy": 0.75, "light": 0.25})


def test_combine_sum_and_max():
    data = {"semnet": 1, "nodes": {"a": {}, "b": {}, "m": {}}, "links": [["a", "m", "x"], ["b", "m", "x"]], "tags": {}}
    o = ontology_from_dict(data)
    for mode, expected_m in (("sum", 2.0), ("max", 1.0)):
        engine = ActivationEngine(o, o.params(combine=mode))
        got = values_of(o, engine.step(*sources_for(o, "a", "b")))
        # a gets 1 (itself) + 0.5 (b -> m -> a, m has two links) under sum
        assert got["m"] == pytest.approx(expected_m)
        assert got["a"] == pytest.approx(1.5 if mode == "sum" else 1.0)


def test_min_activation_stops_faint_paths():
    o = load_ontology(APARTMENT)
    engine = ActivationEngine(o, o.params(min_activation=0.2))
    got = values_of(o, engine.step(*sources_for(o, "box1")))
    assert got == pytest.approx({"box1": 1.0, "box": 1.0, "movable_object": 0.5, "ball": 0.25})


def test_half_life_decay_by_hand():
    o = load_ontology(APARTMENT)
    params = o.params(rate=10.0, half_life=0.5)
    engine = ActivationEngine(o, params)
    engine.step(*sources_for(o, "blue"))
    empty = (np.empty(0, dtype=np.int64), np.empty(0))
    for k in range(1, 6):
        got = values_of(o, engine.step(*empty))
        assert got["blue"] == pytest.approx(2 ** (-0.1 * k / 0.5), abs=1e-12)
        assert got["red"] == pytest.approx(2 ** (-0.1 * k / 0.5) / 3, abs=1e-12)
    # spread wins over the decayed value when it is larger, decay wins when it is larger
    got = values_of(o, engine.step(*sources_for(o, "red")))
    assert got["red"] == 1.0
    assert got["blue"] == pytest.approx(2 ** (-0.6 / 0.5), abs=1e-12)  # decayed 1 > spread 1/3


def test_activations_below_min_activation_become_zero():
    o = load_ontology(APARTMENT)
    engine = ActivationEngine(o, o.params(half_life=0.1))
    engine.step(*sources_for(o, "blue"))
    empty = (np.empty(0, dtype=np.int64), np.empty(0))
    steps = 0
    while engine.current().index.size:
        engine.step(*empty)
        steps += 1
    # blue = 1 halves every sample: 2^-k < 0.001 first at k = 10
    assert steps == 10
    assert not engine.activation.any()


def test_unchanged_sources_reuse_the_spread():
    o = load_ontology(APARTMENT)
    engine = ActivationEngine(o, o.params())
    for _ in range(5):
        engine.step(*sources_for(o, "box1", "blue"))
    assert engine.spread_evaluations == 1
    engine.step(*sources_for(o, "ball1"))
    assert engine.spread_evaluations == 2


# ----------------------------------------------------------------------------- brute force


def brute_force(n, links, sources, strengths, energies, min_act, combine):
    """Every walk of at most `energy` links from every source, by explicit enumeration."""
    out_edges = {u: [] for u in range(n)}
    for a, b, w, directed in links:
        out_edges[a].append((b, w))
        if not directed:
            out_edges[b].append((a, w))
    total = {u: sum(w for _, w in out_edges[u]) for u in range(n)}
    result = [0.0] * n
    for s, x, energy in zip(sources, strengths, energies):
        best = [0.0] * n

        def walk(u, value, left, best=best):
            if value < min_act:
                return
            best[u] = max(best[u], value)
            if left == 0:
                return
            for v, w in out_edges[u]:
                walk(v, value * (w / total[u]), left - 1, best)  # times the share w/W, as the model multiplies

        walk(s, x, energy)
        for j in range(n):
            result[j] = result[j] + best[j] if combine == "sum" else max(result[j], best[j])
    return [v if v >= min_act else 0.0 for v in result]


@st.composite
def small_graphs(draw):
    n = draw(st.integers(2, 7))
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
    links = []
    for a, b in chosen:
        if draw(st.booleans()):
            a, b = b, a
        weight = draw(st.floats(0.1, 5.0))
        links.append((a, b, weight, draw(st.booleans())))
    sources = draw(st.lists(st.integers(0, n - 1), unique=True, min_size=1, max_size=n))
    strengths = [draw(st.floats(0.0, 1.0)) for _ in sources]
    energies = [draw(st.integers(0, 5)) for _ in sources]
    min_act = draw(st.sampled_from([0.001, 0.01, 0.1]))
    combine = draw(st.sampled_from(["sum", "max"]))
    return n, links, sources, strengths, energies, min_act, combine


def build(n, links):
    nodes = {f"n{i}": {} for i in range(n)}
    data = {
        "semnet": 1,
        "nodes": nodes,
        "tags": {},
        "links": [{"a": f"n{a}", "b": f"n{b}", "weight": w, "directed": d} for a, b, w, d in links],
    }
    return ontology_from_dict(data)


@settings(max_examples=300, deadline=None)
@given(small_graphs())
def test_spread_equals_brute_force_path_enumeration(case):
    n, links, sources, strengths, energies, min_act, combine = case
    o = build(n, links)
    order = np.argsort(sources)
    got = spread(
        o.graph, np.array(sources)[order], np.array(strengths)[order], np.array(energies)[order], min_act, combine
    )
    dense = got.to_dense(n)
    expected = brute_force(n, links, sources, strengths, energies, min_act, combine)
    assert dense == pytest.approx(expected, rel=1e-12, abs=1e-15)


@settings(max_examples=100, deadline=None)
@given(small_graphs(), st.lists(st.lists(st.booleans(), min_size=7, max_size=7), min_size=1, max_size=8))
def test_engine_is_max_of_spread_and_decayed_previous(case, schedule):
    n, links, _, _, _, min_act, combine = case
    o = build(n, links)
    params = ActivationParams(min_activation=min_act, combine=combine, energy=3)
    engine = ActivationEngine(o, params)
    previous = np.zeros(n)
    for on in schedule:
        src = np.array([i for i in range(n) if on[i]], dtype=np.int64)
        stim = np.ones(len(src))
        now = engine.step(src, stim).to_dense(n)
        fresh = spread(o.graph, src, stim, np.full(len(src), 3), min_act, combine).to_dense(n)
        expected = np.maximum(fresh, previous * math.exp(-math.log(2) * 0.1 / 0.5))
        expected[expected < min_act] = 0.0
        assert now == pytest.approx(expected, rel=1e-12, abs=1e-15)
        previous = now


def unique_combine(parts, floor, combine):
    nodes, values = np.concatenate([p.index for p in parts]), np.concatenate([p.values for p in parts])
    return combine_by_unique(nodes, values, floor, combine)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), combine=st.sampled_from(["sum", "max"]))
def test_dense_combine_matches_the_dict_and_the_general_path_to_the_bit(seed: int, combine: str) -> None:
    """The small network's dense combine gives the same nodes and the same bits as the
    dict combine and as the general (np.unique) path, for random parts under node 256."""
    rng = np.random.default_rng(seed)
    parts = []
    for _ in range(int(rng.integers(2, 6))):
        index = np.sort(rng.choice(act.SMALL_NETWORK, size=int(rng.integers(1, 20)), replace=False)).astype(np.int64)
        parts.append(act.SparseActivation(index, rng.uniform(0.001, 1.0, len(index))))
    floor = float(rng.uniform(0.001, 1.5))
    dense = act._combine_dense(parts, floor, combine)
    small = act._combine_small(parts, floor, combine)
    general = unique_combine(parts, floor, combine)
    for other_index, other_values in ((small.index, small.values), (general.index, general.values)):
        assert dense.index.dtype == np.int64
        assert dense.index.tolist() == other_index.tolist()
        assert dense.values.tobytes() == other_values.tobytes()


def test_a_spread_asked_for_between_steps_does_not_stand_for_the_next_step():
    """``spread`` is public: asking it for other sources between two steps must not make the
    next step on those sources look steady (the state is still the last sources' spread)."""
    o = load_ontology(APARTMENT)
    engine, reference = ActivationEngine(o, o.params()), ActivationEngine(o, o.params())
    first, second = sources_for(o, "box1", "blue"), sources_for(o, "ball1")
    for e in (engine, reference):
        e.step(*first)
    engine.spread(*second)
    after = engine.step(*second)
    expected = reference.step(*second)
    assert after.index.tolist() == expected.index.tolist()
    assert after.values.tobytes() == expected.values.tobytes()


@settings(max_examples=300, deadline=None)
@given(
    keys=st.lists(st.integers(0, 2**62), max_size=300),
    bound_bits=st.integers(0, 63),
)
def test_sort_with_order_is_a_stable_argsort(keys: list[int], bound_bits: int) -> None:
    """The packed sort gives what a stable argsort gives, in both of its paths: keys with
    their positions packed into 63 bits, and the plain argsort when they would not fit
    (bounds up to 2**63, keys up to the bound)."""
    bound = max([1 << bound_bits, *(k + 1 for k in keys)])
    array = np.array(keys, dtype=np.int64)
    if len(array):
        array[-1] = bound - 1  # the largest key the bound admits: the packing's edge
    ordered, order = act._sort_with_order(array, bound)
    expected = array.argsort(kind="stable")
    assert order.tolist() == expected.tolist()
    assert ordered.tolist() == array[expected].tolist()


def test_sort_with_order_takes_both_paths():
    """The edge of the packing: 2**(63 - shift) is the largest bound that still packs."""
    keys = np.array([5, 3, 5, 0], dtype=np.int64)  # four keys: two bits of position
    for bound in (1 << 61, (1 << 61) + 1):
        keys[0] = bound - 1
        ordered, order = act._sort_with_order(keys, bound)
        assert order.tolist() == keys.argsort(kind="stable").tolist()
        assert ordered.tolist() == sorted(keys.tolist())
    narrow = np.array([2**30, 3, 2**30, 5], dtype=np.int32)  # shifted in 64 bits, not in 32
    ordered, order = act._sort_with_order(narrow, 1 << 31)
    assert (ordered.tolist(), order.tolist()) == ([3, 5, 2**30, 2**30], [1, 3, 0, 2])


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), combine=st.sampled_from(["sum", "max"]))
def test_general_combine_matches_np_unique_to_the_bit(seed: int, combine: str) -> None:
    """combine_parts on more than SMALL values over high node numbers (its sorting path)
    gives the nodes and the bits of np.unique with bincount (or maximum.at) in source order."""
    rng = np.random.default_rng(seed)
    parts = []
    for _ in range(int(rng.integers(2, 12))):
        index = np.sort(rng.choice(5_000, size=int(rng.integers(1, 120)), replace=False)).astype(np.int64)
        parts.append(act.SparseActivation(index + 300, rng.uniform(0.001, 1.0, len(index))))
    floor = float(rng.uniform(0.001, 1.5))
    got, expected = act.combine_parts(parts, floor, combine), unique_combine(parts, floor, combine)
    assert got.index.tolist() == expected.index.tolist()
    assert got.values.tobytes() == expected.values.tobytes()


def test_even_shares_is_found_where_every_node_passes_one_share():
    """Equal weights, or unequal weights that still give each node one share, are even; a
    node with two edges of different weights is not."""
    one = np.array([1.0])

    def graph(src, dst, weight):
        return PassingGraph.from_edges(4, np.array(src), np.array(dst), np.array(weight, dtype=np.float64))

    assert graph([0, 1, 2], [1, 2, 3], [2.0, 2.0, 2.0]).even_shares
    assert graph([0, 2], [1, 3], [1.0, 5.0]).even_shares  # one edge a node
    assert not graph([0, 0], [1, 2], [1.0, 5.0]).even_shares
    assert PassingGraph.from_edges(2, np.array([0]), np.array([1]), one).even_shares


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    weight=st.floats(0.01, 10.0),
    min_activation=st.floats(1e-4, 0.3),
)
def test_even_shares_spread_equals_the_per_edge_spread_to_the_bit(seed: int, weight: float, min_activation: float):
    """With even shares the spread multiplies each entry once by its node's share instead
    of once per edge: the same parts, to the bit, as reading every edge's share."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    m = int(rng.integers(1, 4 * n))
    a, b = rng.integers(0, n, m), rng.integers(0, n, m)
    keep = a != b
    src, dst = np.concatenate([a[keep], b[keep]]), np.concatenate([b[keep], a[keep]])
    graph = PassingGraph.from_edges(n, src, dst, np.full(len(src), weight))
    assert graph.even_shares
    per_edge = dataclasses.replace(graph, even_shares=False)
    k = int(rng.integers(1, min(n, 8) + 1))
    sources = np.sort(rng.choice(n, size=k, replace=False)).astype(np.int64)
    stimulus = rng.uniform(0.0, 1.0, k)
    energy = rng.integers(0, 6, k)
    even_parts = act.spread_parts(graph, sources, stimulus, energy, min_activation)
    edge_parts = act.spread_parts(per_edge, sources, stimulus, energy, min_activation)
    for got, expected in zip(even_parts, edge_parts):
        assert got.index.tolist() == expected.index.tolist()
        assert got.values.tobytes() == expected.values.tobytes()
