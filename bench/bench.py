"""semnet benchmarks (``make bench``): every figure of docs/performance.md, measured side by
side in one run with its floor or its peer, and printed as ratios; never asserted.

1. Pipelines on a robot's raw log (bench/generate.py ``robot_raw_log``: 360-beam ``/scan``,
   ``/cmd``, ``/pose`` at 10 Hz, ``/rfid`` at 5 Hz) of 10^6 messages: ``record-history
   --rate 10``, ``learn`` (history + demonstration) and ``perform --json`` through the real
   CLI, in messages/s beside the floor (the mcap library's reader in log-time order plus
   the standard library's ``json.loads`` of every message of the same logs), and their
   peak memory at 10^6 beside 10^5 messages (``perform`` runs one network, learned at
   10^5, at both sizes: the log's length is what varies).
2. The activation step on random graphs (about 5 links a node): ``spread`` alone, ``step``
   with fresh sources and with unchanged sources while the last ones decay, beside a
   plain-Python dict/list version and a networkx version of the same model.
3. Building the index of a 10^6-node / 5·10^6-link graph beside scipy's CSR build of the
   same edges; loading (and indexing) the 10^5-node / 5·10^5-link YAML ontology.
4. ``learn --jobs 2`` beside ``--jobs 1`` on 8 sessions (and whether the files are the same).
5. PSL's figures (bench_psl.py) and the closed loop's (bench_closedloop.py).
6. The learning sweep (bench_learning.py): rates x demonstrations, per learning method.

Each figure is the median of ``--repeat`` runs (default 3): the machine is shared, so every
figure but ``learn --jobs``'s is CPU time (of this process, or of the CLI's process: user +
system), which leaves out the time slices other jobs take meanwhile; ``learn --jobs``
compares wall times, the point of its processes. Run
``python bench/bench.py --quick`` for 10^4/10^5-message logs, 10^5-node graphs and no PSL
or closed-loop figures; ``--no-psl`` for everything but section 5.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import scipy.sparse as sp
from mcap.reader import make_reader

sys.path.insert(0, str(Path(__file__).resolve().parent))
from generate import large_ontology_yaml, robot_raw_log
from measure import cli_run, run_cli

from semnet_cli.core.activation import ActivationEngine, spread
from semnet_cli.core.ontology import InhibitoryLinks, PassingGraph
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationParams

ROOT = Path(__file__).resolve().parent.parent
APARTMENT = str(ROOT / "ontologies" / "apartment.yaml")

Row = list[str]


def median(fn: Callable[[], Any], repeat: int) -> float:
    """Median CPU seconds of ``repeat`` calls."""
    return float(np.median([once(fn) for _ in range(repeat)]))


def once(fn: Callable[..., Any], *args: Any) -> float:
    """CPU seconds of one call ``fn(*args)`` (this process's time: on a shared machine, wall
    time would also count the slices other jobs take)."""
    t = time.process_time()
    fn(*args)
    return time.process_time() - t


def cli_beside_floor(args: list[str], paths: list[Path], repeat: int) -> tuple[float, float, float]:
    """Median CPU seconds and peak MiB of ``repeat`` CLI runs, and median seconds of the
    floor on ``paths``, the two run alternately: a change in the machine's speed during the
    run (the floor alone has been seen to move by a quarter within minutes) falls on both."""
    runs, floors = [], []
    for _ in range(repeat):
        runs.append(cli_run(args))
        floors.append(once(floor, paths))
    return (
        float(np.median([r.cpu for r in runs])),
        float(np.median([r.peak_mib for r in runs])),
        float(np.median(floors)),
    )


def floor(paths: list[Path]) -> tuple[int, float]:
    """Messages, and seconds to read them with the mcap library (log-time order) and decode
    each with the standard library's json.loads: what any pipeline must at least do."""
    count, t = 0, time.process_time()
    for path in paths:
        with path.open("rb") as f:
            for _schema, _channel, message in make_reader(f).iter_messages(log_time_order=True):
                json.loads(message.data)
                count += 1
    return count, time.process_time() - t


def message_count(paths: list[Path]) -> int:
    total = 0
    for path in paths:
        with path.open("rb") as f:
            summary = make_reader(f).get_summary()
            assert summary is not None and summary.statistics is not None
            total += summary.statistics.message_count
    return total


# ----------------------------------------------------------------------------- 1. pipelines


def pipeline_rows(tmp: Path, sizes: list[int], repeat: int) -> list[Row]:
    rows: list[Row] = []
    peaks: dict[str, dict[int, float]] = {"record-history --rate 10": {}, "learn": {}, "perform --json": {}}
    speeds: dict[str, tuple[float, float]] = {}
    perform_net: Path | None = None  # perform runs the network learned at the smallest size, at every size
    for n in sorted(sizes):
        raw_h, raw_d = tmp / f"raw_h_{n}.mcap", tmp / f"raw_d_{n}.mcap"
        robot_raw_log(raw_h, n, seed=1)
        robot_raw_log(raw_d, n, seed=2, objects=0.6)
        hist, demo, net = tmp / f"h_{n}.mcap", tmp / f"d_{n}.mcap", tmp / f"net_{n}.yaml"
        record = ["record-history", "--ontology", APARTMENT, "--rate", "10", "--input", str(raw_h), "--out", str(hist)]
        secs, peak, fl = cli_beside_floor(record, [raw_h], repeat)
        peaks["record-history --rate 10"][n] = peak
        speeds_n = {"record-history --rate 10": (n / secs, n / fl)}
        run_cli(
            ["record-demo", "--ontology", APARTMENT, "--rate", "10", "--behavior", "b"]
            + ["--input", str(raw_d)]
            + ["--out", str(demo)]
        )
        learn = [
            "learn",
            "--ontology",
            APARTMENT,
            "--history",
            str(hist),
            "--demo",
            str(demo),
            "--out",
            str(net),
            "--replace",
        ]
        secs, peak, fl = cli_beside_floor(learn, [hist, demo], repeat)
        peaks["learn"][n] = peak
        m = message_count([hist, demo])
        speeds_n["learn"] = (m / secs, m / fl)
        perform_net = perform_net or net
        perform = ["perform", "--network", str(perform_net), "--input", str(raw_d), "--json"]
        secs, peak, fl = cli_beside_floor(perform, [raw_d], repeat)
        peaks["perform --json"][n] = peak
        speeds_n["perform --json"] = (n / secs, n / fl)
        speeds = speeds_n  # the largest size's figures are the ones reported
        for path in (raw_h, raw_d, hist, demo):
            path.unlink()
    small, large = min(sizes), max(sizes)
    for stage, (rate, floor_rate) in speeds.items():
        ratio = rate / floor_rate
        p_small, p_large = peaks[stage][small], peaks[stage][large]
        rows.append(
            [
                f"{stage}, {large:,} messages",
                f"{rate:,.0f} msg/s",
                f"floor {floor_rate:,.0f} msg/s",
                f"{ratio:.2f}x floor (target >= 0.5x)",
                f"peak {p_small:.0f} -> {p_large:.0f} MiB = {p_large / p_small:.2f}x (target <= 1.3x)",
            ]
        )
    return rows


# ----------------------------------------------------------------------------- 2. activation step


def random_graph(n: int, links_per_node: int, seed: int) -> tuple[PassingGraph, np.ndarray, np.ndarray]:
    """A random graph of about ``links_per_node`` undirected links a node (weight 1), as
    passing edges (both directions)."""
    rng = np.random.default_rng(seed)
    m = n * links_per_node
    a, b = rng.integers(0, n, m), rng.integers(0, n, m)
    keep = a != b
    a, b = a[keep], b[keep]
    pair = np.unique(np.minimum(a, b) * n + np.maximum(a, b))
    a, b = pair // n, pair % n
    src, dst = np.concatenate([a, b]), np.concatenate([b, a])
    return PassingGraph.from_edges(n, src, dst, np.ones(len(src))), src, dst


def python_adjacency(graph: PassingGraph) -> list[list[tuple[int, float]]]:
    indptr, targets, share = graph.indptr.tolist(), graph.targets.tolist(), graph.share.tolist()
    return [
        list(zip(targets[indptr[u] : indptr[u + 1]], share[indptr[u] : indptr[u + 1]])) for u in range(len(indptr) - 1)
    ]


class PythonEngine:
    """docs/model.md §4 with plain dicts and lists: hop-bounded strongest paths per source,
    summed; then the larger of that and the decayed previous activation."""

    def __init__(self, adjacency: list[list[tuple[int, float]]], params: ActivationParams) -> None:
        self.adj, self.params, self.act = adjacency, params, {}

    def spread(self, sources: list[int]) -> dict[int, float]:
        min_act, total = self.params.min_activation, {}
        for s in sources:
            best, frontier = {s: 1.0}, {s: 1.0}
            for _ in range(self.params.energy):
                nxt: dict[int, float] = {}
                for u, value in frontier.items():
                    for v, share in self.adj[u]:
                        c = value * share
                        if c >= min_act and c > best.get(v, 0.0) and c > nxt.get(v, 0.0):
                            nxt[v] = c
                best.update(nxt)
                frontier = nxt
            for v, value in best.items():
                total[v] = total.get(v, 0.0) + value
        return total

    def step(self, sources: list[int]) -> None:
        d, min_act = self.params.decay_factor, self.params.min_activation
        act = {u: a * d for u, a in self.act.items()}
        for v, value in self.spread(sources).items():
            if value > act.get(v, 0.0):
                act[v] = value
        self.act = {u: a for u, a in act.items() if a >= min_act}


class NetworkxEngine(PythonEngine):
    """The same model over a networkx DiGraph (edge attribute ``share``)."""

    def __init__(self, graph: nx.DiGraph, params: ActivationParams) -> None:
        super().__init__([], params)
        self.g = graph

    def spread(self, sources: list[int]) -> dict[int, float]:
        min_act, total, g = self.params.min_activation, {}, self.g
        for s in sources:
            best, frontier = {s: 1.0}, {s: 1.0}
            for _ in range(self.params.energy):
                nxt: dict[int, float] = {}
                for u, value in frontier.items():
                    for v, data in g[u].items():
                        c = value * data["share"]
                        if c >= min_act and c > best.get(v, 0.0) and c > nxt.get(v, 0.0):
                            nxt[v] = c
                best.update(nxt)
                frontier = nxt
            for v, value in best.items():
                total[v] = total.get(v, 0.0) + value
        return total


def step_rows(sizes: list[int], repeat: int) -> list[Row]:
    rows: list[Row] = []
    params = ActivationParams(energy=4)
    for n in sizes:
        graph, _, _ = random_graph(n, 5, seed=n)
        adjacency = python_adjacency(graph)
        nxg = nx.DiGraph()
        nxg.add_weighted_edges_from(
            zip(np.repeat(np.arange(n), np.diff(graph.indptr)).tolist(), graph.targets.tolist(), graph.share.tolist()),
            weight="share",
        )
        ontology = _GraphOntology(graph, n)
        for k in (10,) if n < 1_000_000 else (10, 100):
            rng = np.random.default_rng(k)
            sets = [np.sort(rng.choice(n, size=k, replace=False)) for _ in range(2 + 10 * repeat)]
            ones, energy = np.ones(k), np.full(k, params.energy)
            spreads: list[float] = []
            steps: list[float] = []
            python_steps: list[float] = []
            nx_steps: list[float] = []
            # ``repeat`` counted rounds, each a pass of the engine, then of each peer, over the
            # whole schedule from the same first sources: a change in the machine's speed during
            # the run falls on all three alike. Within a round the peers run in passes of their
            # own (interleaved, one engine's passes over its dicts would cool the caches of the
            # next), and each of their steps starts from the same activation as the engine's
            # (the same decaying tail). A first round, for all three, is not counted: it is the
            # first to touch the graph's arrays and the peers' dicts since they were built (the
            # engine's first round was seen to take 1.5x the time of the others after section
            # 3's large graphs, with no page faults).
            for round_no in range(1 + repeat):
                counted = round_no > 0
                engine = ActivationEngine(ontology, params)  # type: ignore[arg-type]
                py, nxe = PythonEngine(adjacency, params), NetworkxEngine(nxg, params)
                engine.step(sets[0], ones)
                py.step(sets[0].tolist())
                nxe.step(sets[0].tolist())
                for s in sets[1:]:  # each spread beside the step on the same sources (the engine's own search)
                    spread_time = once(spread, graph, s, ones, energy, params.min_activation)
                    step_time = once(engine.step, s, ones)
                    if counted:
                        spreads.append(spread_time)
                        steps.append(step_time)
                python_round = [once(py.step, s.tolist()) for s in sets[1:]]
                nx_round = [once(nxe.step, s.tolist()) for s in sets[1:]]
                if counted:
                    python_steps += python_round
                    nx_steps += nx_round
            spread_s, fresh = float(np.median(spreads)), float(np.median(steps))
            python_s, nx_s = float(np.median(python_steps)), float(np.median(nx_steps))
            decaying = []
            for a, b in zip(sets[::2], sets[1::2]):  # sources change from a to b, then stay: a's activation decays
                engine.reset()
                engine.step(a, ones)
                engine.step(b, ones)
                for _ in range(3):
                    decaying.append(once(engine.step, b, ones))
                    assert engine._steady is None  # still decaying
            same = float(np.median(decaying))
            rows.append(
                [
                    f"{n:,} nodes, {k} sources",
                    f"spread {spread_s * 1e3:.2f} ms",
                    f"step fresh {fresh * 1e3:.2f} ms = {fresh / spread_s:.2f}x spread (<= 1.5x)",
                    f"step same, decaying {same * 1e3:.2f} ms = {same / spread_s:.2f}x spread (<= 0.5x)",
                    f"plain Python {python_s * 1e3:.1f} ms = {python_s / fresh:.0f}x slower (>= 10x)",
                    f"networkx {nx_s * 1e3:.1f} ms = {nx_s / fresh:.0f}x slower (>= 30x)",
                ]
            )
        del adjacency, nxg
    return rows


class _GraphOntology:
    """What ActivationEngine reads of an ontology, for a bare graph."""

    def __init__(self, graph: PassingGraph, size: int) -> None:
        self.graph, self.size, self.node_energy, self.index = graph, size, {}, {}
        empty = np.zeros(0, dtype=np.int64)
        self.inhibitory = InhibitoryLinks(empty, empty, np.zeros(0, dtype=np.float64))  # none


# ----------------------------------------------------------------------------- 3. index and loading


def index_rows(tmp: Path, n: int, repeat: int) -> list[Row]:
    _, src, dst = random_graph(n, 5, seed=7)
    weight = np.ones(len(src))
    builds = {
        "ours": lambda: PassingGraph.from_edges(n, src, dst, weight),
        "scipy": lambda: sp.csr_matrix((weight, (src, dst)), shape=(n, n)),
    }
    times: dict[str, list[float]] = {name: [] for name in builds}
    for build in builds.values():  # untimed first calls: the first touch of fresh memory falls on neither
        build()
    for _ in range(repeat):  # alternately, as the other figures are taken side by side
        for name, build in builds.items():
            times[name].append(once(build))
    ours, scipy_s = float(np.median(times["ours"])), float(np.median(times["scipy"]))
    path = large_ontology_yaml(tmp / "large.yaml")
    load = median(lambda: load_ontology(path).graph, repeat)
    return [
        [
            f"index of a {n:,}-node / {len(src) // 2:,}-link graph",
            f"{ours:.2f} s",
            f"scipy CSR {scipy_s:.2f} s",
            f"{ours / scipy_s:.2f}x scipy (target <= 2x)",
        ],
        ["load + index the 100,000-node / 500,000-link YAML ontology", f"{load:.2f} s", "", "(target <= 2 s)"],
    ]


# ----------------------------------------------------------------------------- 4. learn --jobs


def jobs_rows(tmp: Path, messages: int, repeat: int) -> list[Row]:
    history, demos = [], []
    for k in range(4):
        for kind, out in (("history", history), ("demo", demos)):
            raw = robot_raw_log(
                tmp / f"jobs_raw_{kind}{k}.mcap", messages, seed=10 + k, objects=0.6 if kind == "demo" else 0.0
            )
            session = tmp / f"jobs_{kind}{k}.mcap"
            command = "record-history" if kind == "history" else "record-demo"
            extra = [] if kind == "history" else ["--behavior", "b"]
            run_cli(
                [command, "--ontology", APARTMENT, "--rate", "10", *extra, "--input", str(raw), "--out", str(session)]
            )
            raw.unlink()
            out.append(session)
    args = ["learn", "--ontology", APARTMENT, "--replace"]
    args += [a for h in history for a in ("--history", str(h))] + [a for d in demos for a in ("--demo", str(d))]
    ones, twos = [], []
    for _ in range(repeat):  # alternately, so a change in the machine's load falls on both
        ones.append(cli_run([*args, "--out", str(tmp / "jobs1.yaml"), "--jobs", "1"]).wall)
        twos.append(cli_run([*args, "--out", str(tmp / "jobs2.yaml"), "--jobs", "2"]).wall)
    one, two = float(np.median(ones)), float(np.median(twos))
    same = filecmp.cmp(tmp / "jobs1.yaml", tmp / "jobs2.yaml", shallow=False)
    return [
        [
            f"learn, 8 sessions of {messages:,} raw messages",
            f"--jobs 2 {two:.1f} s",
            f"--jobs 1 {one:.1f} s",
            f"{one / two:.2f}x faster (target >= 1.6x)",
            f"network files identical: {same}",
        ]
    ]


def print_table(title: str, rows: list[Row]) -> None:
    print(f"\n{title}")
    widths = [max(len(r[i]) for r in rows if i < len(r)) for i in range(max(len(r) for r in rows))]
    for row in rows:
        print("  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="10^5-message logs and 10^5-node graphs only")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (the median is printed)")
    parser.add_argument(
        "--no-psl",
        action="store_true",
        help="only sections 1-4 (skip PSL, closed loop, bags, cluster, WordNet and the learning sweep)",
    )
    args = parser.parse_args()
    million = not args.quick
    with tempfile.TemporaryDirectory(prefix="semnet-bench-") as tmpdir:
        tmp = Path(tmpdir)
        # the CLI runs first, while this process is small (the children's peak memory is their own)
        print_table(
            "1. pipelines on a robot's raw log (messages/s beside the floor: mcap read + json.loads)",
            pipeline_rows(tmp, [100_000, 1_000_000] if million else [10_000, 100_000], args.repeat),
        )
        print_table("4. learn --jobs", jobs_rows(tmp, 50_000 if million else 10_000, args.repeat))
        print_table("3. index and loading", index_rows(tmp, 1_000_000 if million else 100_000, args.repeat))
        print_table(
            "2. activation step (medians, ms)", step_rows([100_000, 1_000_000] if million else [100_000], args.repeat)
        )
    if args.quick or args.no_psl:
        return
    import bench_closedloop
    import bench_psl

    print("\n5. PSL")
    bench_psl.run(print)
    print("\nclosed loop (PSL drives the simulated robot)")
    bench_closedloop.run(print)
    import bench_bags

    print("\nROS 2 bags (record-history beside rosbags' own reading)")
    bench_bags.run(print, million=not args.quick)
    import bench_cluster

    print("\nlearn on a Dask cluster (bench_cluster.py)")
    bench_cluster.run(print)
    sys.path.insert(0, str(ROOT / "demos" / "wordnet"))
    import bench_wordnet

    print("\nWordNet 3.0 nouns beside networkx (demos/wordnet/bench_wordnet.py)")
    bench_wordnet.run(print)

    import bench_learning

    print("\n6. learning: rate x demonstrations sweep, paper's test and the default, closed loop with 4 and 8")
    bench_learning.run(print, closed_loop=True)


if __name__ == "__main__":
    main()
