"""PSL throughput and library size on realistic event sequences (target: >= 50,000 events/s).

Sequences imitate what ``learn`` gives PSL: sensory-motor events sampled at 10 Hz, where
one event persists for several samples (the robot drives on while the scan bins stay the
same) and a run of the task repeats with variations. Each workload is timed for training
(``fit``) and for prediction (``predict_sequence`` over the same events, one prediction
per event), best of ``repeats`` runs. Fuzzy PSL (:mod:`semnet_cli.lowlevel.fuzzy`) is
timed beside crisp PSL on the same robot-like events, as a ratio (its floor: 10,000
events/s in training), with both held-out accuracies. Run it alone (``python bench/bench_psl.py``) or
through ``bench/bench.py``, which calls :func:`run`.
"""

from __future__ import annotations

import functools
import random
import sys
import time
from collections.abc import Callable
from typing import Any

from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.control import ContextController
from semnet_cli.lowlevel.evaluation import evaluate_actions
from semnet_cli.lowlevel.events import Event
from semnet_cli.lowlevel.fuzzy import FuzzyPSL
from semnet_cli.lowlevel.psl import PSL

TARGET_EVENTS_PER_S = 50_000
#: fuzzy PSL's floor in training (issue 19)
FUZZY_TARGET_EVENTS_PER_S = 10_000
#: fuzzy tolerances (bins) of the robot-like events' five sectors
FUZZY_TOLERANCES = (2.0,) * 5
N_EVENTS = 100_000


def periodic_with_noise(n: int, period: int, alphabet: int, noise: float, seed: int) -> list[int]:
    """A fixed random period of ``period`` symbols repeated, each symbol replaced by a
    uniformly random one of ``alphabet`` with probability ``noise``."""
    rng = random.Random(seed)
    base = [rng.randrange(alphabet) for _ in range(period)]
    return [rng.randrange(alphabet) if rng.random() < noise else base[i % period] for i in range(n)]


def robot_like(n: int, seed: int, run: int = 0) -> list[Event]:
    """A 10 Hz robot stream with the causality of real tele-operation.

    The task (fixed by ``seed``) is a route of 20 segments; a segment holds one action
    while the robot sees one of 12 places (binned laser sectors and gripper state), so
    places recur along the route with different actions. The robot sees the next place one
    sample before the tutor's command changes (the tutor reacts to what the robot sees).
    The route repeats. Each run (fixed by ``run``) jitters every segment's duration (5-15
    samples) by up to 2 samples and flips one sector's bin in 2% of the samples.
    """
    task = random.Random(seed)
    actions = ["forward", "left", "right", "stop", "grasp", "release"]
    places = [(tuple(task.randrange(4) for _ in range(5)), task.choice(("open", "closed"))) for _ in range(12)]
    route = [(task.choice(places), task.choice(actions), task.randint(5, 15)) for _ in range(20)]
    rng = random.Random(seed * 1_000_003 + run)
    out: list[Event] = []
    while len(out) < n:
        for i, ((sectors, gripper), action, length) in enumerate(route):
            following = route[(i + 1) % len(route)][0]
            duration = max(2, length + rng.randint(-2, 2))
            for k in range(duration):
                seen, grip = following if k == duration - 1 else (sectors, gripper)
                if rng.random() < 0.02:
                    noisy = list(seen)
                    noisy[rng.randrange(len(noisy))] = rng.randrange(4)
                    seen = tuple(noisy)
                out.append(Event(seen, grip, action))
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
        "stored_bytes": len(psl_format.dumps(model)),
    }


def measure_controller(n_samples: int = 20_000) -> dict[str, Any]:
    """Per-sample cost of the full controller (recognition over two libraries, proposal,
    nearest-known-event policy) on a new run of one of the two tasks."""
    libraries = {"a": PSL().fit([robot_like(20_000, seed=11)]), "b": PSL().fit([robot_like(20_000, seed=12)])}
    stream = robot_like(n_samples, seed=11, run=1)
    controller = ContextController(libraries, unknown="nearest")
    start = time.perf_counter()
    for event in stream:
        controller.step(event, {"a": 0.8, "b": 0.7})
    return {"samples_per_s": n_samples / (time.perf_counter() - start), "libraries": 2}


def measure_accuracy(
    n_runs: int = 6, run_length: int = 1_500, tolerances: tuple[float, ...] | None = None
) -> dict[str, Any]:
    """Held-out next-action accuracy on robot-like data: one task, trained on the first
    ``n_runs - 1`` runs (demonstrations), tested on the last one (``tolerances``: fuzzy PSL)."""
    runs = [robot_like(run_length, seed=21, run=r) for r in range(n_runs)]
    model = PSL() if tolerances is None else FuzzyPSL(tolerances=tolerances)
    model.fit(runs[:-1])
    return evaluate_actions(model, runs[:-1], runs[-1]).to_dict()


def measure_fuzzy(
    n: int = 20_000, repeats: int = 3, tolerances: tuple[float, ...] = FUZZY_TOLERANCES
) -> dict[str, Any]:
    """Fuzzy PSL beside crisp PSL on the same robot-like events: training and prediction
    throughput of each and their ratio, and held-out next-action accuracy of each."""
    events = robot_like(n, seed=3)
    crisp, fuzzy = PSL(), FuzzyPSL(tolerances=tolerances)
    out: dict[str, Any] = {"events": n, "tolerances": list(tolerances)}
    probe = events[: n // 4]
    for name, model in (("crisp", crisp), ("fuzzy", fuzzy)):
        out[f"{name}_train_events_per_s"] = n / _best_time(functools.partial(model.fit, [events]), repeats)
        predict = functools.partial(model.predict_sequence, probe)
        out[f"{name}_predict_events_per_s"] = len(probe) / _best_time(predict, repeats)
        out[f"{name}_hypotheses"] = model.size
    out["train_ratio"] = out["fuzzy_train_events_per_s"] / out["crisp_train_events_per_s"]
    out["predict_ratio"] = out["fuzzy_predict_events_per_s"] / out["crisp_predict_events_per_s"]
    out["accuracy_crisp"] = measure_accuracy()["psl"]
    out["accuracy_fuzzy"] = measure_accuracy(tolerances=tolerances)["psl"]
    out["ok"] = out["fuzzy_train_events_per_s"] >= FUZZY_TARGET_EVENTS_PER_S
    return out


def workloads(n: int = N_EVENTS) -> list[tuple[str, list[Any], int]]:
    return [
        ("periodic p=50, 5% noise", periodic_with_noise(n, 50, 30, 0.05, seed=1), 10),
        ("periodic p=200, 1% noise", periodic_with_noise(n, 200, 60, 0.01, seed=2), 10),
        ("robot-like 10 Hz", robot_like(n, seed=3), 10),
        ("robot-like 10 Hz, max_length 20", robot_like(n, seed=3), 20),
    ]


def run(print_fn: Callable[[str], Any] = print, n: int = N_EVENTS, repeats: int = 3) -> dict[str, Any]:
    """Measure every workload, print a table, and return the numbers.

    Returns ``{"target_events_per_s": ..., "ok": bool, "rows": [...], "controller": {...},
    "accuracy": {...}}``; ``ok`` is whether every workload met the target in both training
    and prediction.
    """
    rows = [measure(name, events, max_length, repeats) for name, events, max_length in workloads(n)]
    header = (
        f"{'PSL workload':<34} {'events':>8} {'train ev/s':>12} {'predict ev/s':>13} {'hypotheses':>11} {'codebook':>9}"
    )
    print_fn(header)
    print_fn("-" * len(header))
    for r in rows:
        print_fn(
            f"{r['workload']:<34} {r['events']:>8} {r['train_events_per_s']:>12,.0f} "
            f"{r['predict_events_per_s']:>13,.0f} {r['hypotheses']:>11} {r['codebook']:>9}"
        )
    ctl = measure_controller()
    print_fn(
        f"controller step (2 libraries, recognition + proposal, nearest policy): {ctl['samples_per_s']:,.0f} samples/s"
    )
    acc = measure_accuracy()
    print_fn(
        "held-out next-action accuracy, robot-like: "
        f"PSL {acc['psl']:.3f}, most frequent {acc['most_frequent']:.3f}, "
        f"Markov on event {acc['markov_event']:.3f}, Markov on action {acc['markov_action']:.3f} "
        f"({acc['n_predictions']} predictions, {acc['library_size']} hypotheses)"
    )
    fz = measure_fuzzy(repeats=repeats)
    print_fn(
        f"fuzzy PSL (tolerances {fz['tolerances']}) beside crisp, robot-like, {fz['events']:,} events: "
        f"train {fz['fuzzy_train_events_per_s']:,.0f} ev/s ({fz['train_ratio']:.2f} x crisp's "
        f"{fz['crisp_train_events_per_s']:,.0f}), predict {fz['fuzzy_predict_events_per_s']:,.0f} ev/s "
        f"({fz['predict_ratio']:.2f} x crisp's), hypotheses {fz['fuzzy_hypotheses']} vs {fz['crisp_hypotheses']}; "
        f"held-out accuracy fuzzy {fz['accuracy_fuzzy']:.3f} vs crisp {fz['accuracy_crisp']:.3f}; "
        f"floor >= {FUZZY_TARGET_EVENTS_PER_S:,} ev/s in training: {'met' if fz['ok'] else 'MISSED'}"
    )
    ok = all(
        r["train_events_per_s"] >= TARGET_EVENTS_PER_S and r["predict_events_per_s"] >= TARGET_EVENTS_PER_S
        for r in rows
    )
    print_fn(f"target >= {TARGET_EVENTS_PER_S:,} events/s in training and prediction: {'met' if ok else 'MISSED'}")
    return {"target_events_per_s": TARGET_EVENTS_PER_S, "ok": ok and fz["ok"], "rows": rows, "controller": ctl,
            "accuracy": acc, "fuzzy": fz}  # fmt: skip


if __name__ == "__main__":
    sys.exit(0 if run()["ok"] else 1)
