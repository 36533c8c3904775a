"""PSL throughput and library size on realistic event sequences (target: >= 50,000 events/s).

Sequences imitate what ``learn`` gives PSL: sensory-motor events sampled at 10 Hz, where
one event persists for several samples (the robot drives on while the scan bins stay the
same) and a run of the task repeats with variations. Each workload is timed for training
(``fit``) and for prediction (``predict_sequence`` over the same events, one prediction
per event), best of ``repeats`` runs. Run it alone (``python bench/bench_psl.py``) or
through ``bench/bench.py``, which calls :func:`run`.
"""

from __future__ import annotations

import random
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from semnet_cli.events import Event  # noqa: E402
from semnet_cli.psl import PSL  # noqa: E402

TARGET_EVENTS_PER_S = 50_000
N_EVENTS = 100_000


def periodic_with_noise(n: int, period: int, alphabet: int, noise: float, seed: int) -> list[int]:
    """A fixed random period of ``period`` symbols repeated, each symbol replaced by a
    uniformly random one of ``alphabet`` with probability ``noise``."""
    rng = random.Random(seed)
    base = [rng.randrange(alphabet) for _ in range(period)]
    return [rng.randrange(alphabet) if rng.random() < noise else base[i % period] for i in range(n)]


def robot_like(n: int, seed: int) -> list[Event]:
    """A 10 Hz robot stream: a task of ~20 segments (an action held while the laser
    sectors stay binned the same), each lasting 5-15 samples with jittered durations,
    repeated; 2% of samples get one sector's bin flipped (sensor noise)."""
    rng = random.Random(seed)
    actions = ["forward", "forward_left", "forward_right", "left", "right", "stop", "grasp", "release"]
    segments = []
    for _ in range(20):
        sectors = tuple(rng.randrange(4) for _ in range(5))
        segments.append((Event(sectors, rng.choice(("open", "closed")), rng.choice(actions)), rng.randint(5, 15)))
    out: list[Event] = []
    while len(out) < n:
        for event, length in segments:
            for _ in range(max(1, length + rng.randint(-2, 2))):
                if rng.random() < 0.02:
                    s = list(event.sectors)
                    s[rng.randrange(len(s))] = rng.randrange(4)
                    out.append(Event(tuple(s), event.gripper, event.action))
                else:
                    out.append(event)
    return out[:n]


def _best_time(fn: Callable[[], Any], repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def measure(name: str, events: list[Any], max_length: int, repeats: int = 3) -> dict[str, Any]:
    """Training and prediction throughput of PSL on one sequence."""
    model = PSL(max_length=max_length)
    train_s = _best_time(lambda: model.fit([events]), repeats)
    predict_s = _best_time(lambda: model.predict_sequence(events), repeats)
    return {
        "workload": name,
        "events": len(events),
        "max_length": max_length,
        "train_events_per_s": len(events) / train_s,
        "predict_events_per_s": len(events) / predict_s,
        "hypotheses": model.size,
        "codebook": len(model.library_.events),
    }


def workloads(n: int = N_EVENTS) -> list[tuple[str, list[Any], int]]:
    return [
        ("periodic p=50, 5% noise", periodic_with_noise(n, 50, 30, 0.05, seed=1), 10),
        ("periodic p=200, 1% noise", periodic_with_noise(n, 200, 60, 0.01, seed=2), 10),
        ("robot-like 10 Hz", robot_like(n, seed=3), 10),
        ("robot-like 10 Hz, max_length 20", robot_like(n, seed=3), 20),
    ]


def run(print_fn: Callable[[str], Any] = print, n: int = N_EVENTS, repeats: int = 3) -> dict[str, Any]:
    """Measure every workload, print a table, and return the numbers.

    Returns ``{"target_events_per_s": ..., "ok": bool, "rows": [...]}``; ``ok`` is whether
    every workload met the target in both training and prediction.
    """
    rows = [measure(name, events, max_length, repeats) for name, events, max_length in workloads(n)]
    header = f"{'PSL workload':<34} {'events':>8} {'train ev/s':>12} {'predict ev/s':>13} {'hypotheses':>11} {'codebook':>9}"
    print_fn(header)
    print_fn("-" * len(header))
    for r in rows:
        print_fn(
            f"{r['workload']:<34} {r['events']:>8} {r['train_events_per_s']:>12,.0f} "
            f"{r['predict_events_per_s']:>13,.0f} {r['hypotheses']:>11} {r['codebook']:>9}"
        )
    ok = all(
        r["train_events_per_s"] >= TARGET_EVENTS_PER_S and r["predict_events_per_s"] >= TARGET_EVENTS_PER_S
        for r in rows
    )
    print_fn(f"target >= {TARGET_EVENTS_PER_S:,} events/s in training and prediction: {'met' if ok else 'MISSED'}")
    return {"target_events_per_s": TARGET_EVENTS_PER_S, "ok": ok, "rows": rows}


if __name__ == "__main__":
    sys.exit(0 if run()["ok"] else 1)
