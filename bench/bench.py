"""semnet benchmarks (``make bench``): speed and memory, measured, never asserted.

Prints: the activation step on the apartment and on a generated 100,000-node /
500,000-link ontology (10 sources, energy 4), fresh and with unchanged sources, beside a
plain networkx implementation of the same model; the ontology's load time; record, learn
and perform throughput in samples/s on a 100,000-sample log through the real CLI; peak
memory of record-history for 10^5 and 10^6 samples; PSL's figures (bench_psl.py), the
closed loop's (bench_closedloop.py), and reading ROS 2 bags (bench_bags.py).

Run ``python bench/bench.py --quick`` to skip the 10^6-sample run.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import networkx as nx
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from generate import large_ontology_yaml, long_raw_log

from semnet_cli.core.activation import ActivationEngine, spread
from semnet_cli.core.ontology import Ontology, load_ontology

ROOT = Path(__file__).resolve().parent.parent
SEMNET = str(Path(sys.executable).parent / "semnet")


def networkx_spread(graph: nx.DiGraph, sources: list[int], energy: int, min_act: float) -> dict[int, float]:
    """docs/model.md §4 in plain networkx: per source, hop-bounded strongest paths, then summed."""
    total: dict[int, float] = {}
    for source in sources:
        best = {source: 1.0}
        frontier = {source: 1.0}
        for _ in range(energy):
            nxt: dict[int, float] = {}
            for u, value in frontier.items():
                out_weight = graph.nodes[u]["out_weight"]
                for v, data in graph[u].items():
                    candidate = value * data["weight"] / out_weight
                    if candidate >= min_act and candidate > best.get(v, 0.0) and candidate > nxt.get(v, 0.0):
                        nxt[v] = candidate
            for v, value in nxt.items():
                best[v] = value
            frontier = nxt
        for v, value in best.items():
            total[v] = total.get(v, 0.0) + value
    return total


def to_networkx(ontology: Ontology) -> nx.DiGraph:
    graph = nx.DiGraph()
    graph.add_nodes_from(range(ontology.size))
    index = ontology.index
    for link in ontology.links:
        graph.add_edge(index[link.a], index[link.b], weight=link.weight)
        if not link.directed:
            graph.add_edge(index[link.b], index[link.a], weight=link.weight)
    for u in graph.nodes:
        graph.nodes[u]["out_weight"] = sum(d["weight"] for d in graph[u].values())
    return graph


def timeit(fn, repeat: int) -> float:
    """Median seconds of ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def bench_step(name: str, ontology: Ontology, n_sources: int, rows: list[tuple[str, str]]) -> None:
    rng = np.random.default_rng(1)
    params = ontology.params(energy=4)
    engine = ActivationEngine(ontology, params)
    source_sets = [
        np.sort(rng.choice(ontology.size, size=min(n_sources, ontology.size), replace=False)) for _ in range(50)
    ]
    ones = np.ones(len(source_sets[0]))
    energies = np.full(len(ones), 4)
    fresh = timeit(
        lambda: [spread(engine.graph, s, ones, energies, params.min_activation) for s in source_sets], 5
    ) / len(source_sets)
    engine.step(source_sets[0], ones)
    cached = timeit(lambda: engine.step(source_sets[0], ones), 200)
    reached = len(spread(engine.graph, source_sets[0], ones, energies, params.min_activation).index)
    graph = to_networkx(ontology)
    reference = (
        timeit(lambda: [networkx_spread(graph, s.tolist(), 4, params.min_activation) for s in source_sets[:10]], 3) / 10
    )
    check = networkx_spread(graph, source_sets[0].tolist(), 4, params.min_activation)
    ours = spread(engine.graph, source_sets[0], ones, energies, params.min_activation)
    agree = np.allclose(
        ours.to_dense(ontology.size), [check.get(i, 0.0) for i in range(ontology.size)], rtol=1e-12, atol=1e-15
    )
    rows += [
        (
            f"{name}: fresh activation step ({len(ones)} sources, energy 4, {reached} nodes reached)",
            f"{fresh * 1e3:.3f} ms",
        ),
        (f"{name}: step with unchanged sources", f"{cached * 1e3:.3f} ms"),
        (f"{name}: same step in plain networkx", f"{reference * 1e3:.3f} ms"),
        (f"{name}: semnet speed-up over networkx (fresh step)", f"{reference / fresh:.1f}x (results agree: {agree})"),
    ]


def run_cli(args: list[str]) -> tuple[float, float]:
    """Wall seconds and peak resident memory (MiB) of one CLI run."""
    t = time.perf_counter()
    proc = subprocess.Popen([SEMNET, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - t
    if status != 0:
        raise SystemExit(f"semnet {' '.join(args)} failed: {proc.stderr.read().decode()}")
    return elapsed, usage.ru_maxrss / 1024


def bench_pipeline(tmp: Path, rows: list[tuple[str, str]], million: bool) -> None:
    ontology = str(ROOT / "ontologies" / "apartment.yaml")
    n = 100_000
    long_raw_log(tmp / "raw.mcap", n, seed=1)
    long_raw_log(tmp / "raw_demo.mcap", n, seed=2)
    secs, mem = run_cli(
        ["record-history", "--ontology", ontology, "--input", str(tmp / "raw.mcap"), "--out", str(tmp / "h.mcap")]
    )
    rows.append(
        (
            "record-history, 100,000 samples (apartment), end to end",
            f"{n / secs:,.0f} samples/s ({secs:.1f} s, peak {mem:.0f} MiB)",
        )
    )
    run_cli(
        [
            "record-demo",
            "--ontology",
            ontology,
            "--behavior",
            "b",
            "--input",
            str(tmp / "raw_demo.mcap"),
            "--out",
            str(tmp / "d.mcap"),
        ]
    )
    secs, mem = run_cli(
        [
            "learn",
            "--ontology",
            ontology,
            "--history",
            str(tmp / "h.mcap"),
            "--demo",
            str(tmp / "d.mcap"),
            "--out",
            str(tmp / "net.yaml"),
        ]
    )
    rows.append(("learn, 2 x 100,000 samples", f"{2 * n / secs:,.0f} samples/s ({secs:.1f} s, peak {mem:.0f} MiB)"))
    secs, mem = run_cli(["perform", "--network", str(tmp / "net.yaml"), "--input", str(tmp / "raw.mcap"), "--json"])
    rows.append(("perform, 100,000 samples", f"{n / secs:,.0f} samples/s ({secs:.1f} s, peak {mem:.0f} MiB)"))
    if million:
        long_raw_log(tmp / "raw_1m.mcap", 1_000_000, seed=3)
        secs, mem = run_cli(
            [
                "record-history",
                "--ontology",
                ontology,
                "--input",
                str(tmp / "raw_1m.mcap"),
                "--out",
                str(tmp / "h1m.mcap"),
            ]
        )
        rows.append(
            ("record-history, 1,000,000 samples", f"{1e6 / secs:,.0f} samples/s ({secs:.1f} s, peak {mem:.0f} MiB)")
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="skip the 10^6-sample run")
    args = parser.parse_args()
    rows: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory(prefix="semnet-bench-") as tmpdir:
        tmp = Path(tmpdir)
        bench_pipeline(tmp, rows, million=not args.quick)  # first, while this process is small (peak RSS of children)
        apartment = load_ontology(ROOT / "ontologies" / "apartment.yaml")
        bench_step("apartment", apartment, 10, rows)
        large_ontology_yaml(tmp / "large.yaml")
        t = time.perf_counter()
        large = load_ontology(tmp / "large.yaml")
        _ = large.graph
        rows.append(("load + index a 100,000-node / 500,000-link ontology", f"{time.perf_counter() - t:.2f} s"))
        bench_step("100k ontology", large, 10, rows)
    width = max(len(r[0]) for r in rows)
    print("\nsemnet benchmarks")
    for label, value in rows:
        print(f"  {label:<{width}}  {value}")
    try:
        import bench_psl
    except ImportError:
        return
    print("\nPSL")
    bench_psl.run(print)
    import bench_closedloop

    print("\nclosed loop (PSL drives the simulated robot)")
    bench_closedloop.run(print)
    import bench_bags

    print("\nROS 2 bags (record-history beside rosbags' own reading)")
    bench_bags.run(print, million=not args.quick)


if __name__ == "__main__":
    main()
