"""semnet on WordNet 3.0's whole noun hierarchy (82,115 synsets), beside networkx.

Needs the Debian package ``wordnet-base`` (``/usr/share/wordnet/data.noun``); without it,
this says how to install it, in one line, and exits 2. Each figure sits beside the
networkx version of the same model in the same run (the peers of bench/bench.py:
``NetworkxEngine``, the model of docs/model.md §4 over a networkx DiGraph):

* converting data.noun to an ontology (demos/wordnet/convert.py);
* loading the ontology (nodes, links and 117,798 lemma tags) with semnet's loader, beside
  PyYAML's safe loader reading the same file into a networkx Graph;
* building the passing graph (the index), beside building the networkx DiGraph of the
  same edges and shares;
* activation steps with 10 and 100 sources (lemma tags drawn at random): fresh sources,
  and unchanged sources while the previous ones decay, beside networkx;
* learning a context over synthetic sessions: a history of random lemma sets and a
  demonstration in which a few fixed lemmas are always perceived, each sample's activation
  stepped by semnet's engine or by the networkx engine, and the same ContextLearner fit on
  both (the weights learned are compared).

Run ``python demos/wordnet/bench_wordnet.py [--repeat 3] [--data PATH]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import networkx as nx
import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent.parent / "bench"))
import convert  # noqa: E402

from bench import NetworkxEngine, median, once  # noqa: E402
from semnet_cli.core.activation import ActivationEngine, SparseActivation  # noqa: E402
from semnet_cli.core.learner import ContextLearner  # noqa: E402
from semnet_cli.core.ontology import Ontology, PassingGraph  # noqa: E402
from semnet_cli.core.ontology_file import load_ontology  # noqa: E402
from semnet_cli.core.parameters import ActivationParams  # noqa: E402

DATA = Path("/usr/share/wordnet/data.noun")
INSTALL = "apt-get update && apt-get install -y wordnet-base (as root, or with sudo before each apt-get)"
#: The lemmas the synthetic demonstration always perceives.
DEMO_LEMMAS = ("dog", "ball", "park")


def networkx_load(path: Path) -> nx.Graph:
    """The networkx way: PyYAML's (C) safe loader, then a Graph of the nodes and links."""
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with path.open() as f:
        doc = yaml.load(f, Loader=loader)
    graph = nx.Graph()
    graph.add_nodes_from((node, attrs or {}) for node, attrs in doc["nodes"].items())
    graph.add_edges_from((a, b, {"type": t}) for a, b, t in doc["links"])
    return graph


def networkx_digraph(graph: PassingGraph) -> nx.DiGraph:
    """The passing graph as a networkx DiGraph with a ``share`` on each edge."""
    out = nx.DiGraph()
    sources = np.repeat(np.arange(len(graph.indptr) - 1), np.diff(graph.indptr))
    out.add_weighted_edges_from(zip(sources.tolist(), graph.targets.tolist(), graph.share.tolist()), weight="share")
    return out


def source_sets(ontology: Ontology, k: int, count: int, seed: int) -> list[np.ndarray]:
    """``count`` sorted sets of the nodes of ``k`` random lemma tags (a perceived word
    activates all its senses)."""
    rng = np.random.default_rng(seed)
    names = list(ontology.tags)
    index = ontology.index
    out = []
    for _ in range(count):
        chosen = rng.choice(len(names), size=k, replace=False)
        nodes = {index[n] for c in chosen for n in ontology.tags[names[c]]}
        out.append(np.array(sorted(nodes), dtype=np.int64))
    return out


def step_rows(ontology: Ontology, nxg: nx.DiGraph, params: ActivationParams, repeat: int) -> list[list[str]]:
    rows = []
    for k in (10, 100):
        sets = source_sets(ontology, k, 2 + 10 * repeat, seed=k)
        engine = ActivationEngine(ontology, params)
        engine.step(sets[0], np.ones(len(sets[0])))
        fresh = float(np.median([once(engine.step, s, np.ones(len(s))) for s in sets[1:]]))
        decaying = []
        for a, b in zip(sets[::2], sets[1::2]):  # sources change from a to b, then stay: a's activation decays
            engine.reset()
            engine.step(a, np.ones(len(a)))
            engine.step(b, np.ones(len(b)))
            decaying += [once(engine.step, b, np.ones(len(b))) for _ in range(3)]
        same = float(np.median(decaying))
        peer = NetworkxEngine(nxg, params)
        peer.step(sets[0].tolist())
        peer_fresh = float(np.median([once(peer.step, s.tolist()) for s in sets[1:4]]))
        rows.append(
            [
                f"activation step, {k} lemma sources ({np.mean([len(s) for s in sets]):.0f} synsets)",
                f"fresh {fresh * 1e3:.2f} ms",
                f"steady (decaying) {same * 1e3:.2f} ms",
                f"networkx fresh {peer_fresh * 1e3:.1f} ms = {peer_fresh / fresh:.0f}x slower",
            ]
        )
    return rows


def sessions(ontology: Ontology, samples: int, seed: int, demo: bool) -> list[np.ndarray]:
    """A synthetic session: 10 random lemmas perceived, changing every 5 samples, plus
    (in a demonstration) the :data:`DEMO_LEMMAS` all along."""
    sets = source_sets(ontology, 10, samples // 5 + 1, seed)
    extra = [ontology.index[n] for lemma in DEMO_LEMMAS for n in ontology.tags[lemma]] if demo else []
    return [np.union1d(sets[i // 5], extra).astype(np.int64) for i in range(samples)]


def learn_ours(ontology: Ontology, params: ActivationParams, phases: dict[str, list[np.ndarray]]) -> ContextLearner:
    def run(sets: list[np.ndarray]) -> list[SparseActivation]:
        engine = ActivationEngine(ontology, params)
        return [engine.step(s, np.ones(len(s))) for s in sets]

    learner = ContextLearner(ontology, params=params)
    return learner.fit(run(phases["history"]), {"demo": run(phases["demo"])})


def learn_networkx(
    ontology: Ontology, nxg: nx.DiGraph, params: ActivationParams, phases: dict[str, list[np.ndarray]]
) -> ContextLearner:
    ids = ontology.node_ids

    def run(sets: list[np.ndarray]) -> list[dict[str, float]]:
        engine = NetworkxEngine(nxg, params)
        out = []
        for s in sets:
            engine.step(s.tolist())
            out.append({ids[u]: a for u, a in engine.act.items()})
        return out

    learner = ContextLearner(ontology, params=params)
    return learner.fit(run(phases["history"]), {"demo": run(phases["demo"])})


def learn_rows(ontology: Ontology, nxg: nx.DiGraph, params: ActivationParams) -> list[list[str]]:
    phases = {"history": sessions(ontology, 400, 1, False), "demo": sessions(ontology, 200, 2, True)}
    t = time.perf_counter()
    ours = learn_ours(ontology, params, phases)
    ours_s = time.perf_counter() - t
    t = time.perf_counter()
    peer = learn_networkx(ontology, nxg, params, phases)
    peer_s = time.perf_counter() - t
    a, b = ours.contexts_["demo"].weights, peer.contexts_["demo"].weights
    diff = max(abs(a[n] - b.get(n, 0.0)) for n in a) if a else 0.0
    return [
        [
            "learn a context: 400 history + 200 demonstration samples",
            f"{ours_s:.2f} s",
            f"networkx {peer_s:.2f} s = {peer_s / ours_s:.0f}x slower",
            f"{len(a)} nodes weighted, same nodes: {set(a) == set(b)}, largest weight difference {diff:.1e}",
        ]
    ]


def run(out: Callable[[str], None], data: Path = DATA, repeat: int = 3) -> int:
    """Print every figure; 2 (and the install line) when WordNet is absent."""
    if not data.is_file():
        out(f"WordNet's {data} is not installed: {INSTALL}")
        return 2
    rows: list[list[str]] = []
    with tempfile.TemporaryDirectory(prefix="semnet-wordnet-") as tmp:
        yaml_path = Path(tmp) / "wordnet.yaml"
        convert_s = once(convert.main, ["--data", str(data), "--out", str(yaml_path)])
        load_s = median(lambda: load_ontology(yaml_path), repeat)
        peer_load = median(lambda: networkx_load(yaml_path), repeat)
        ontology = load_ontology(yaml_path)
        links = len(ontology.links)
        rows.append([f"convert data.noun: {ontology.size:,} synsets, {links:,} links", f"{convert_s:.2f} s", "", ""])
        rows.append(
            [
                f"load the ontology ({len(ontology.tags):,} lemma tags)",
                f"{load_s:.2f} s",
                f"PyYAML + networkx Graph {peer_load:.2f} s",
                f"{peer_load / load_s:.1f}x semnet's time",
            ]
        )
        src = np.concatenate([ontology.links.ia, ontology.links.ib])
        dst = np.concatenate([ontology.links.ib, ontology.links.ia])
        ones = np.ones(len(src))
        index_s = median(lambda: PassingGraph.from_edges(ontology.size, src, dst, ones), repeat)
        graph = ontology.graph
        peer_index = median(lambda: networkx_digraph(graph), repeat)
        rows.append(
            [
                "index (passing graph)",
                f"{index_s * 1e3:.0f} ms",
                f"networkx DiGraph {peer_index * 1e3:.0f} ms",
                f"{peer_index / index_s:.0f}x slower",
            ]
        )
        nxg = networkx_digraph(graph)
        params = ontology.params()
        rows += step_rows(ontology, nxg, params, repeat)
        rows += learn_rows(ontology, nxg, params)
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for row in rows:
        out("  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--data", type=Path, default=DATA, help="WordNet's data.noun")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (the median is printed)")
    args = parser.parse_args()
    if not args.data.is_file():
        return run(lambda line: print(line, file=sys.stderr), args.data)
    return run(print, args.data, args.repeat)


if __name__ == "__main__":
    sys.exit(main())
