"""Learning sweep: does the learned context drift with the sampling rate or the number of demonstrations?

For each world (the demo's apartment, and a second world with other rooms and objects),
each activation rate (1, 2, 5, 10 Hz) and each number K of sessions (1, 2, 4, 8, 16: K
history tours and K demonstrations, waypoint tutor, seeds 0..K-1), learn the context with
each method and perform the test situations (seed 100): the table gives the nodes kept and
the largest ratio A_c / A_max in the demonstrated situation, the paper's generalisation
(red ball / its analogue), the object alone and no object. Then the targets of the
learning default are checked on every cell. The closed-loop success (bench_closedloop.py,
20 seeds) with 4 and 8 demonstrations is measured with ``--closed-loop``.

Raw logs and recorded sessions are cached under bench/out/learning/ (delete it to
re-simulate). ``--quick``: rates 1 and 10 Hz, K 1 and 4, the apartment only.

Run alone (``python bench/bench_learning.py [--quick] [--closed-loop]``) or through
``bench/bench.py``, which calls :func:`run`.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from semnet_cli.core.context import Context
from semnet_cli.core.moments import SessionMoments, session_means
from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.statistics import LearnSettings, critical_alphas, holm_step_down
from semnet_cli.io.mcap_log import read_messages
from semnet_cli.io.topics import RAW_TOPICS
from semnet_cli.pipelines.learn import learn_contexts
from semnet_cli.pipelines.perform import perform_messages
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.pipelines.summaries import session_activations

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "bench" / "out" / "learning"
RATES = (1.0, 2.0, 5.0, 10.0)
KS = (1, 2, 4, 8, 16)
TEST_SEED = 100
HISTORY_S = 39.0
DEMO_S = 59.0

#: the learning default's targets, per cell
TARGET_DEMONSTRATED = 0.9
TARGET_OBJECT_ALONE = 0.3
TARGET_NO_OBJECT = 0.1
TARGET_JACCARD = 0.8


@dataclass(frozen=True)
class World:
    """A world to learn in: its files, the demonstration, and the test situations in the
    order their ratios should keep (the first the demonstrated one)."""

    name: str
    world: Path
    ontology: Path
    script: str
    situation: str
    behavior: str
    situations: tuple[str, ...]
    columns: dict[str, str]  #: table column -> situation
    history_s: float = HISTORY_S  #: seconds logged per history tour
    demo_s: float = DEMO_S  #: seconds logged per demonstration


WORLDS = {
    "apartment": World(
        "apartment",
        ROOT / "demos" / "moving_object" / "world.yaml",
        ROOT / "ontologies" / "apartment.yaml",
        "moving-object",
        "blue-box",
        "moving_object",
        ("blue-box", "red-box", "blue-ball", "red-ball", "red-only", "ball-only", "no-object"),
        {"demonstrated": "blue-box", "generalised": "red-ball", "object alone": "ball-only", "no object": "no-object"},
    ),
    "workshop": World(
        "workshop",
        ROOT / "demos" / "workshop" / "world.yaml",
        ROOT / "ontologies" / "workshop.yaml",
        "moving-object",
        "metal-crate",
        "moving_object",
        ("metal-crate", "wood-crate", "metal-can", "wood-can", "wood-only", "can-only", "no-object"),
        {
            "demonstrated": "metal-crate",
            "generalised": "wood-can",
            "object alone": "can-only",
            "no object": "no-object",
        },
        history_s=41.0,
    ),
}

#: method name -> settings (the paper's as ``make demo`` runs it; the default)
METHODS: dict[str, LearnSettings] = {
    "paper": LearnSettings(test="paper", correction="holm"),
    "effective": LearnSettings(),
}
#: a study method that is no ``--test``: Welch's test on the per-session means (K >= 2)
SESSION_MEANS = "session means"
#: the other methods compared in docs/learning.md (``--study``): Welch's test on every
#: sample, and the default's test without its effect floors
STUDY: dict[str, LearnSettings] = {
    "welch": LearnSettings(test="welch", correction="holm"),
    "effective, no floors": LearnSettings(min_effect=0.0, min_difference=0.0),
    SESSION_MEANS: LearnSettings(),
}


def _raw(world: World, kind: str, seed: int, situation: str | None = None) -> Path:
    """A raw simulated log, cached."""
    name = f"{kind}-{situation}-{seed}" if situation else f"{kind}-{seed}"
    path = CACHE / world.name / "raw" / f"{name}.mcap"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        if kind == "history":
            simulate(world.world, "explore", path, seed=seed, duration=world.history_s)
        elif kind == "demo":
            simulate(world.world, world.script, path, seed=seed, duration=world.demo_s, situation=world.situation)
        else:
            simulate(world.world, world.script, path, seed=seed, situation=situation)
    return path


def _session(world: World, ontology: Ontology, kind: str, seed: int, rate: float) -> str:
    """A recorded session at ``rate``, cached."""
    path = CACHE / world.name / f"r{rate:g}" / f"{kind}-{seed}.mcap"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        raw = _raw(world, kind, seed)
        record_session(
            ontology,
            ontology.params(rate=rate),
            [str(raw)],
            str(path),
            "history" if kind == "history" else "demonstration",
            None if kind == "history" else world.behavior,
        )
    return str(path)


def learn(world: World, ontology: Ontology, rate: float, k: int, settings: LearnSettings) -> Network:
    """The world's context learned from K sessions of each phase at ``rate``."""
    history = [_session(world, ontology, "history", s, rate) for s in range(k)]
    demos = [_session(world, ontology, "demo", s, rate) for s in range(k)]
    params, contexts, _, _ = learn_contexts(ontology, history, demos, settings)
    return Network(ontology, params).with_contexts(contexts)


def session_means_context(world: World, ontology: Ontology, rate: float, k: int, network: Network) -> Network:
    """The context re-selected by Welch's test on per-session means (Holm, rises only),
    weighted by the rise: the per-session-means alternative of docs/learning.md."""
    from scipy import stats

    def means(kind: str) -> np.ndarray:
        paths = [_session(world, ontology, kind, s, rate) for s in range(k)]
        params = ontology.params(rate=rate)
        moments = [SessionMoments.of(session_activations(ontology, p, params, False), ontology.size) for p in paths]
        return session_means(moments, ontology.size)

    h, d = means("history"), means("demo")
    context = network.contexts[world.behavior]
    with np.errstate(divide="ignore", invalid="ignore"):
        _, p = stats.ttest_ind(d, h, axis=0, equal_var=False)
    diff = d.mean(axis=0) - h.mean(axis=0)
    constant = (d.std(axis=0) == 0) & (h.std(axis=0) == 0)
    p = np.where(constant, np.where(diff != 0, 0.0, 1.0), np.nan_to_num(p, nan=1.0))
    tested = np.array([r.tested for r in context.rows])
    p = np.where(tested, p, 1.0)
    levels = critical_alphas(p, tested, 0.05, "holm")
    significant = holm_step_down(p, tested, tested & (p < levels))
    kept = significant & (diff > 0)
    total = float(diff[kept].sum())
    rows = [
        dataclasses.replace(r, kept=bool(kept[i]), weight=float(diff[i]) / total if kept[i] and total > 0 else 0.0)
        for i, r in enumerate(context.rows)
    ]
    a_max = float(sum(r.weight * r.max_l for r in rows if r.kept))
    return network.with_contexts([dataclasses.replace(context, rows=tuple(rows), a_max=a_max)])


def max_ratios(world: World, network: Network) -> dict[str, float]:
    """The context's largest ratio in each test situation (seed 100)."""
    out = {}
    for situation in world.situations:
        raw = _raw(world, "test", TEST_SEED, situation)
        summary = perform_messages(network, read_messages(str(raw), RAW_TOPICS))
        out[situation] = float(summary.contexts[world.behavior].max_ratio)
    return out


def jaccard(a: set[str], b: set[str]) -> float:
    return len(a & b) / len(a | b) if a | b else 1.0


@dataclass
class Cell:
    method: str
    rate: float
    k: int
    kept: list[str]
    ratios: dict[str, float]
    threshold: float

    def ordered(self, situations: tuple[str, ...]) -> bool:
        """The order the issue asks: each situation at least the next, strictly above
        from the generalised one on (ties allowed only among the first four)."""
        values = [self.ratios[s] for s in situations]
        return all(a >= b for a, b in zip(values[:4], values[1:4])) and all(
            a > b for a, b in zip(values[3:], values[4:])
        )


def sweep(world: World, rates: tuple[float, ...], ks: tuple[int, ...], methods: dict[str, LearnSettings]) -> list[Cell]:
    ontology = load_ontology(world.ontology)
    cells = []
    for method, settings in methods.items():
        for rate in rates:
            for k in ks:
                if method == SESSION_MEANS and k < 2:
                    continue  # K_H + K_L - 2 = 0 degrees of freedom: no test
                network = learn(world, ontology, rate, k, settings)
                if method == SESSION_MEANS:
                    network = session_means_context(world, ontology, rate, k, network)
                context: Context = network.contexts[world.behavior]
                # no node kept (the per-session means with few sessions): no context, nothing triggers
                ratios = max_ratios(world, network) if context.a_max > 0 else dict.fromkeys(world.situations, 0.0)
                cells.append(Cell(method, rate, k, sorted(context.kept_nodes()), ratios, context.threshold))
    return cells


def table(world: World, cells: list[Cell], method: str, base: list[str] | None) -> list[str]:
    """One method's table in Markdown (as docs/learning.md shows it)."""
    header = ["rate", "K", "nodes kept", *world.columns, "order kept"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for c in cells:
        if c.method != method:
            continue
        extra = sorted(set(c.kept) - set(base or [])) if base is not None else []
        missing = sorted(set(base or []) - set(c.kept)) if base is not None else []
        note = "".join([f" (+ {', '.join(extra)})" if extra else "", f" (- {', '.join(missing)})" if missing else ""])
        ratios = [f"{c.ratios[s]:.2f}" for s in world.columns.values()]
        order = "yes" if c.ordered(world.situations) else "NO"
        lines.append(f"| {c.rate:g} Hz | {c.k} | {len(c.kept)}{note} | " + " | ".join(ratios) + f" | {order} |")
    return lines


def targets(world: World, cells: list[Cell], method: str) -> list[str]:
    """The default's targets over every cell of the sweep."""
    mine = [c for c in cells if c.method == method]
    col = world.columns
    checks = [
        ("demonstrated >= 0.9", all(c.ratios[col["demonstrated"]] >= TARGET_DEMONSTRATED for c in mine)),
        ("generalised triggers", all(c.ratios[col["generalised"]] >= c.threshold for c in mine)),
        ("object alone <= 0.3", all(c.ratios[col["object alone"]] <= TARGET_OBJECT_ALONE for c in mine)),
        ("no object <= 0.1", all(c.ratios[col["no object"]] <= TARGET_NO_OBJECT for c in mine)),
        ("order kept", all(c.ordered(world.situations) for c in mine)),
    ]
    first = next((c for c in mine if c.rate == min(x.rate for x in mine) and c.k == min(x.k for x in mine)), None)
    last = next((c for c in mine if c.rate == max(x.rate for x in mine) and c.k == max(x.k for x in mine)), None)
    if first is not None and last is not None:
        j = jaccard(set(first.kept), set(last.kept))
        label = f"Jaccard(K={last.k} {last.rate:g} Hz, K={first.k} {first.rate:g} Hz) = {j:.2f} >= 0.8"
        checks.append((label, j >= TARGET_JACCARD))
    return [f"  {method}: {name}: {'met' if ok else 'MISSED'}" for name, ok in checks]


def run(
    print_fn: Callable[[str], Any] = print,
    quick: bool = False,
    closed_loop: bool = False,
    worlds: tuple[str, ...] | None = None,
    methods: dict[str, LearnSettings] | None = None,
) -> dict[str, Any]:
    """The sweep (module docstring); prints each method's table and the targets."""
    started = time.perf_counter()
    rates = (1.0, 10.0) if quick else RATES
    ks = (1, 4) if quick else KS
    names = worlds or (("apartment",) if quick else tuple(WORLDS))
    methods = methods or METHODS
    out: dict[str, Any] = {}
    for name in names:
        world = WORLDS[name]
        cells = sweep(world, rates, ks, methods)
        out[name] = [dataclasses.asdict(c) for c in cells]
        for method in methods:
            base = next(c.kept for c in cells if c.method == method)
            label = methods[method].test + (f" ({method})" if method != methods[method].test else "")
            first = next(c for c in cells if c.method == method)
            print_fn(f"\nlearning sweep, {name}, --test {label}: at {first.rate:g} Hz, K={first.k}: {', '.join(base)}")
            for line in table(world, cells, method, base):
                print_fn(line)
        for method in methods:
            for line in targets(world, cells, method):
                print_fn(line)
    if closed_loop:
        out["closed_loop"] = closed_loop_figures(print_fn, methods=methods)
    print_fn(f"  ({time.perf_counter() - started:.0f} s)")
    return out


def closed_loop_figures(
    print_fn: Callable[[str], Any], seeds: int = 20, methods: dict[str, LearnSettings] | None = None
) -> dict[str, Any]:
    """The closed loop (bench_closedloop.py) with 4 and 8 demonstrations, per method."""
    import bench_closedloop

    out: dict[str, Any] = {}
    for method, settings in (methods or METHODS).items():
        for demos in (4, 8):
            print_fn(f"\nclosed loop, --test {settings.test}, {demos} demonstrations per behaviour:")
            result = bench_closedloop.run(print_fn, seeds, demos, settings)
            out[f"{method}-{demos}"] = {
                label: f"{r['successes']}/{r['runs']}" for label, r in result["closed_loop"].items()
            } | {"contexts": result["contexts"]}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="rates 1 and 10 Hz, K 1 and 4, the apartment only")
    parser.add_argument("--closed-loop", action="store_true", help="also the closed loop with 4 and 8 demonstrations")
    parser.add_argument("--world", action="append", choices=sorted(WORLDS), help="only this world (repeatable)")
    parser.add_argument("--study", action="store_true", help="the other methods of docs/learning.md instead")
    args = parser.parse_args()
    run(print, args.quick, args.closed_loop, tuple(args.world) if args.world else None, STUDY if args.study else None)


if __name__ == "__main__":
    main()
