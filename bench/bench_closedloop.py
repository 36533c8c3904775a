"""Closed-loop benchmark: the demo world's two behaviours learned, then run under semnet's control.

The pipeline is the demo's (``demos/moving_object/run.sh``), through the library rather
than the CLI: simulate the history (explore) and several demonstrations of each behaviour
(Moving Object: the blue box to the storage room; fetch_ball: the red ball from the bed
room to the kitchen), record them at the demo's 1 Hz activation rate, learn both contexts
with PSL at its own 10 Hz, then measure

- next-action accuracy of each behaviour's library on a held-out demonstration, beside the
  baselines fitted on the same training events (most frequent action; first-order Markov on
  the event and on the action);
- library size in hypotheses for each behaviour (and the normal-state library);
- closed-loop success over ``SEEDS`` seeds (none of them a demonstration's) in the
  demonstrated situations (blue box, ball in the bed room) and in the paper's red-ball
  test, with the mean time to success;
- targets: accuracy above both baselines; success in the demonstrated situation >= 80 %.

Run alone (``python bench/bench_closedloop.py [--seeds N] [--demos N]``) or through
``bench/bench.py``, which calls :func:`run`.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from semnet_cli.core.network import Network
from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology import load_ontology
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.lowlevel.control import ContextController
from semnet_cli.lowlevel.evaluation import evaluate_actions
from semnet_cli.lowlevel.events import action_of
from semnet_cli.lowlevel.model import LowLevelSettings
from semnet_cli.lowlevel.psl import PSL
from semnet_cli.pipelines.closedloop import run_closed_loop
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.pipelines.train_lowlevel import session_events

ROOT = Path(__file__).resolve().parent.parent

WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
ONTOLOGY = ROOT / "ontologies" / "apartment.yaml"
ACTIVATION_RATE = 1.0  #: the demo's (n_H = 40, n_L = 60 per session)
PSL_RATE = 10.0
SEEDS = 20
DEMOS = 4  #: demonstrations per behaviour
TARGET_SUCCESS = 0.8
#: behaviour -> (tutor script, demonstrated situation, seconds logged per demonstration)
BEHAVIOURS: dict[str, tuple[str, str, float]] = {
    "moving_object": ("moving-object", "blue-box", 59.0),
    "fetch_ball": ("fetch-ball", "ball-in-bed-room", 49.0),
}
#: closed-loop situations: name -> (situation, task judged)
CLOSED_LOOP: dict[str, tuple[str, str]] = {
    "blue box (demonstrated, Moving Object)": ("blue-box", "moving-object"),
    "ball in the bed room (demonstrated, fetch_ball)": ("ball-in-bed-room", "fetch-ball"),
    "red ball (the paper's test, Moving Object)": ("red-ball", "moving-object"),
}
#: the demonstrations' tutor: "sensing" (every command a function of the percepts,
#: simulate.SensingTutor) or "plan" (waypoints on the pose, the CLI's)
TUTOR = "sensing"
HELD_OUT_SEED = 1000
CLOSED_LOOP_SEED0 = 100


def build(
    tmp: Path,
    demos: int = DEMOS,
    settings: LearnSettings | None = None,
    seed0: int = 0,
    behaviours: tuple[str, ...] | None = None,
) -> Path:
    """Simulate, record and learn the two-behaviour network (or only ``behaviours``) from
    the tours and demonstrations of seeds ``seed0 .. seed0 + demos - 1``; returns its path."""
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=ACTIVATION_RATE)
    histories = []
    seeds = range(seed0, seed0 + demos)
    for seed in seeds:  # the tours also train the normal-state library: as many as demonstrations
        simulate(WORLD, "explore", tmp / f"raw_history_{seed}.mcap", seed=seed, duration=39.0, tutor=TUTOR)
        record_session(
            ontology, params, [str(tmp / f"raw_history_{seed}.mcap")], str(tmp / f"history_{seed}.mcap"), "history"
        )
        histories.append(str(tmp / f"history_{seed}.mcap"))
    sessions = []
    for behaviour, (script, situation, seconds) in BEHAVIOURS.items():
        if behaviours is not None and behaviour not in behaviours:
            continue
        for seed in seeds:
            raw = tmp / f"raw_{behaviour}_{seed}.mcap"
            simulate(WORLD, script, raw, seed=seed, duration=seconds, situation=situation, tutor=TUTOR)
            session = tmp / f"{behaviour}_{seed}.mcap"
            record_session(ontology, params, [str(raw)], str(session), "demonstration", behaviour)
            sessions.append(str(session))
    net = tmp / ("network.yaml" if behaviours is None else f"network-{'-'.join(behaviours)}.yaml")
    learn_network(
        ONTOLOGY,
        histories,
        sessions,
        net,
        settings or LearnSettings(),
        {"rate": ACTIVATION_RATE},
        replace=True,
        psl_rate=PSL_RATE,
    )
    return net


def controller_accuracy(library: PSL, test: list[Any], unknown: str) -> float:
    """Next-action accuracy of the controller as ``perform`` runs it (one candidate context,
    the ``unknown`` policy of the network) on one event sequence."""
    controller = ContextController({"c": library}, unknown=unknown)
    correct = 0
    for event, following in zip(test, test[1:]):
        correct += controller.step(event, {"c": 1.0}).action == action_of(following)
    return correct / max(1, len(test) - 1)


def held_out_accuracy(tmp: Path, network: Network, demos: int, seed0: int = 0) -> dict[str, dict[str, Any]]:
    """Each behaviour's library on a demonstration it was not trained on."""
    settings = LowLevelSettings.from_dict(network.low_level, network.params.rate, network.source)
    coding, rate, mode = settings.coding, settings.rate, settings.events
    out: dict[str, dict[str, Any]] = {}
    for behaviour, (script, situation, seconds) in BEHAVIOURS.items():
        raw = tmp / f"held_out_{behaviour}.mcap"
        simulate(WORLD, script, raw, seed=HELD_OUT_SEED, duration=seconds, situation=situation, tutor=TUTOR)
        test = session_events(str(raw), rate, coding, mode)
        train = [
            session_events(str(tmp / f"raw_{behaviour}_{s}.mcap"), rate, coding, mode)
            for s in range(seed0, seed0 + demos)
        ]
        library = PSL(max_length=settings.max_length).fit(train)
        plain = evaluate_actions(library, train, test).to_dict()
        plain["psl_plain"] = plain.pop("psl")
        plain["psl"] = controller_accuracy(library, test, settings.unknown)
        plain["above_baselines"] = plain["psl"] > max(
            plain["most_frequent"], plain["markov_event"], plain["markov_action"]
        )
        out[behaviour] = plain
    return out


def closed_loop(network: Network, seeds: int) -> dict[str, dict[str, Any]]:
    """Success rate and time to success over ``seeds`` seeds, per situation."""
    out: dict[str, dict[str, Any]] = {}
    for label, (situation, task) in CLOSED_LOOP.items():
        runs = [run_closed_loop(network, WORLD, situation, CLOSED_LOOP_SEED0 + k, task=task) for k in range(seeds)]
        times = [r.success_s for r in runs if r.success_s is not None]
        recognised = {}
        for r in runs:
            for segment in r.recognition:
                recognised[segment.context] = recognised.get(segment.context, 0) + segment.samples
        out[label] = {
            "situation": situation,
            "task": task,
            "runs": seeds,
            "successes": len(times),
            "success_rate": len(times) / seeds if seeds else 0.0,
            "mean_success_s": statistics.fmean(times) if times else None,
            "grasped": sum(r.holding is not None or r.succeeded for r in runs),
            "recognised_samples": recognised,
            "failures": [
                {"seed": r.seed, "object_at": r.object_at, "holding": r.holding} for r in runs if not r.succeeded
            ][:5],
        }
    return out


def run(
    print_fn: Callable[[str], Any] = print,
    seeds: int = SEEDS,
    demos: int = DEMOS,
    settings: LearnSettings | None = None,
) -> dict[str, Any]:
    """Build, measure, print a summary and return every number (see the module docstring)."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="semnet-closedloop-") as tmpdir:
        tmp = Path(tmpdir)
        network = load_network(build(tmp, demos, settings))
        libraries = {name: ctx.psl["hypotheses"] for name, ctx in network.contexts.items() if ctx.psl}
        normal = (network.low_level or {}).get("normal", {}).get("hypotheses")
        accuracy = held_out_accuracy(tmp, network, demos)
        loops = closed_loop(network, seeds)
    kept = {name: sorted(n for n, w in ctx.weights.items() if w > 0) for name, ctx in network.contexts.items()}
    print_fn(
        f"closed loop: {len(BEHAVIOURS)} behaviours x {demos} demonstrations ({TUTOR} tutor), PSL at {PSL_RATE:g} Hz, "
        f"activation at {ACTIVATION_RATE:g} Hz, {seeds} seeds per situation"
    )
    for name, nodes in kept.items():
        print_fn(f"  context {name}: {', '.join(nodes)}")
    print_fn(
        f"  library size (hypotheses): {', '.join(f'{n} {h}' for n, h in libraries.items())}, normal state {normal}"
    )
    for name, acc in accuracy.items():
        print_fn(
            f"  held-out next-action accuracy, {name} ({acc['n_predictions']} predictions): PSL {acc['psl']:.3f} "
            f"(plain, unknown=stop: {acc['psl_plain']:.3f}), most frequent {acc['most_frequent']:.3f}, "
            f"Markov event {acc['markov_event']:.3f}, Markov action {acc['markov_action']:.3f} -> "
            f"{'above both baselines' if acc['above_baselines'] else 'NOT above the baselines'}"
        )
    for label, r in loops.items():
        mean = f", mean {r['mean_success_s']:.1f} s" if r["mean_success_s"] is not None else ""
        print_fn(
            f"  closed loop, {label}: {r['successes']}/{r['runs']} succeeded ({r['success_rate']:.0%}{mean}); "
            f"object grasped in {r['grasped']}"
        )
    demonstrated = [r for label, r in loops.items() if "demonstrated" in label]
    ok_success = all(r["success_rate"] >= TARGET_SUCCESS for r in demonstrated)
    ok_accuracy = all(a["above_baselines"] for a in accuracy.values())
    print_fn(
        f"  target: success >= {TARGET_SUCCESS:.0%} in the demonstrated situations: "
        f"{'met' if ok_success else 'MISSED'}; "
        f"accuracy above both baselines: {'met' if ok_accuracy else 'MISSED'} ({time.perf_counter() - started:.0f} s)"
    )
    return {
        "seeds": seeds,
        "demos": demos,
        "tutor": TUTOR,
        "psl_rate": PSL_RATE,
        "activation_rate": ACTIVATION_RATE,
        "contexts": kept,
        "library_size": libraries,
        "normal_library_size": normal,
        "accuracy": accuracy,
        "closed_loop": loops,
        "ok_success": ok_success,
        "ok_accuracy": ok_accuracy,
    }


def main() -> None:
    global TUTOR
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=SEEDS)
    parser.add_argument("--demos", type=int, default=DEMOS)
    parser.add_argument(
        "--tutor",
        choices=("sensing", "plan"),
        default=TUTOR,
        help="the tutor of the history tours and demonstrations (default: sensing)",
    )
    args = parser.parse_args()
    TUTOR = args.tutor
    run(print, args.seeds, args.demos)


if __name__ == "__main__":
    main()
