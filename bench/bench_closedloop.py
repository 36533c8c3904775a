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
  demonstrated situations (blue box, ball in the bed room), in the paper's red-ball test
  with a network that holds only Moving Object, and on the red ball with both behaviours
  learned (fetch_ball's own object: it should run as fetch_ball), with the mean time to
  success; per run, the behaviour that ran, whether the object was ever held and where
  it was released (``--runs`` prints them);
- with ``--seed-sets``, all of it for several sets of demonstration seeds, and the spread;
- targets: accuracy above both baselines; success in the demonstrated situation >= 80 %.

With ``--world workshop``, the same for the workshop world's two behaviours, and with
``--world depot`` for a third world (:data:`SETUPS`).

Run alone (``python bench/bench_closedloop.py [--world apartment|workshop|depot] [--seeds N] [--demos N]
[--seed-sets 0,50,60,70] [--runs]``) or through
``bench/bench.py``, which calls :func:`run`.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from semnet_cli.core.network import Network
from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.lowlevel.control import ContextController
from semnet_cli.lowlevel.evaluation import evaluate_actions
from semnet_cli.lowlevel.events import action_of
from semnet_cli.lowlevel.fuzzy import MATCHINGS, MatchingChoice
from semnet_cli.lowlevel.model import LowLevelSettings
from semnet_cli.lowlevel.psl import PSL
from semnet_cli.pipelines.closedloop import run_closed_loop
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.pipelines.train_lowlevel import session_events
from semnet_cli.sim.world_file import load_world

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
#: the networks learned from the same sessions: name -> the behaviours it holds
NETWORKS: dict[str, tuple[str, ...]] = {"both": ("moving_object", "fetch_ball"), "moving_object": ("moving_object",)}
#: closed-loop rows: name -> (network, situation, task judged, the behaviour that should run)
CLOSED_LOOP: dict[str, tuple[str, str, str, str]] = {
    "blue box (demonstrated, Moving Object)": ("both", "blue-box", "moving-object", "moving_object"),
    "ball in the bed room (demonstrated, fetch_ball)": ("both", "ball-in-bed-room", "fetch-ball", "fetch_ball"),
    # the paper's test: only Moving Object learned, the red ball must go to its room
    "red ball, Moving Object alone (the paper's test)": ("moving_object", "red-ball", "moving-object", "moving_object"),
    # both learned: the red ball is fetch_ball's own object (ratio 1.0 against 0.61)
    "red ball, both learned (fetch_ball's object)": ("both", "red-ball", "fetch-ball", "fetch_ball"),
}
HISTORY_S = 39.0  #: seconds logged per history tour (40 samples at 1 Hz)
WORLD_NAME = "apartment"


@dataclass(frozen=True)
class Setup:
    """One world's closed-loop bench: the files, the behaviours and the rows it measures."""

    world: Path
    ontology: Path
    behaviours: dict[str, tuple[str, str, float]]
    closed_loop: dict[str, tuple[str, str, str, str]]
    history_s: float


#: The workshop's behaviours, demonstrated from its situations: its own Moving Object task
#: (the metal crate from the corridor to the loading bay) and the second behaviour its
#: world file names (fetch-ball: the metal can from the crate's spot to the office).
WORKSHOP_BEHAVIOURS = {
    "moving_object": ("moving-object", "metal-crate", 59.0),
    "fetch_ball": ("fetch-ball", "metal-can", 49.0),
}
#: The workshop's closed-loop rows; the wood can takes the crate's place for Moving Object
#: alone (the paper's generalisation test).
WORKSHOP_CLOSED_LOOP = {
    "metal crate (demonstrated, Moving Object)": ("both", "metal-crate", "moving-object", "moving_object"),
    "metal can (demonstrated, fetch_ball, to the office)": ("both", "metal-can", "fetch-ball", "fetch_ball"),
    "wood can, Moving Object alone": ("moving_object", "wood-can", "moving-object", "moving_object"),
}

#: ``--world``: the apartment (the rows above), the workshop, and a third world laid out
#: after the workshop's choices were made and never used to make them: the depot, the
#: workshop's rooms and objects arranged otherwise (so its ontology, behaviours and rows).
SETUPS: dict[str, Setup] = {
    "apartment": Setup(WORLD, ONTOLOGY, BEHAVIOURS, CLOSED_LOOP, HISTORY_S),
    "workshop": Setup(
        ROOT / "demos" / "workshop" / "world.yaml",
        ROOT / "ontologies" / "workshop.yaml",
        WORKSHOP_BEHAVIOURS,
        WORKSHOP_CLOSED_LOOP,
        41.0,
    ),
    "depot": Setup(
        ROOT / "demos" / "depot" / "world.yaml",
        ROOT / "ontologies" / "workshop.yaml",
        WORKSHOP_BEHAVIOURS,
        WORKSHOP_CLOSED_LOOP,
        41.0,
    ),
}


def use(name: str) -> None:
    """Measure world ``name`` of :data:`SETUPS` (the module's settings are its own)."""
    global WORLD_NAME, WORLD, ONTOLOGY, BEHAVIOURS, CLOSED_LOOP, HISTORY_S
    setup = SETUPS[name]
    WORLD_NAME = name
    WORLD, ONTOLOGY, BEHAVIOURS = setup.world, setup.ontology, setup.behaviours
    CLOSED_LOOP, HISTORY_S = setup.closed_loop, setup.history_s


#: the demonstrations' tutor: "sensing" (every command a function of the percepts,
#: simulate.SensingTutor) or "plan" (waypoints on the pose, the CLI's)
TUTOR = "sensing"
HELD_OUT_SEED = 1000
#: how the networks' PSL libraries match events (``--psl-matching``; default: crisp)
MATCHING = MatchingChoice()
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
    return build_networks(tmp, demos, settings, seed0, {"net": behaviours or tuple(BEHAVIOURS)})["net"]


def build_networks(
    tmp: Path,
    demos: int,
    settings: LearnSettings | None,
    seed0: int,
    networks: dict[str, tuple[str, ...]],
) -> dict[str, Path]:
    """Simulate and record the sessions of seeds ``seed0 ..`` once, then learn one network
    per entry of ``networks`` (name -> the behaviours it learns) from them."""
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=ACTIVATION_RATE)
    histories = []
    seeds = range(seed0, seed0 + demos)
    for seed in seeds:  # the tours also train the normal-state library: as many as demonstrations
        simulate(WORLD, "explore", tmp / f"raw_history_{seed}.mcap", seed=seed, duration=HISTORY_S, tutor=TUTOR)
        record_session(
            ontology, params, [str(tmp / f"raw_history_{seed}.mcap")], str(tmp / f"history_{seed}.mcap"), "history"
        )
        histories.append(str(tmp / f"history_{seed}.mcap"))
    wanted = {b for bs in networks.values() for b in bs}
    sessions: dict[str, list[str]] = {}
    for behaviour, (script, situation, seconds) in BEHAVIOURS.items():
        if behaviour not in wanted:
            continue
        for seed in seeds:
            raw = tmp / f"raw_{behaviour}_{seed}.mcap"
            simulate(WORLD, script, raw, seed=seed, duration=seconds, situation=situation, tutor=TUTOR)
            session = tmp / f"{behaviour}_{seed}.mcap"
            record_session(ontology, params, [str(raw)], str(session), "demonstration", behaviour)
            sessions.setdefault(behaviour, []).append(str(session))
    out = {}
    for name, learned in networks.items():
        net = tmp / f"network-{name}.yaml"
        learn_network(
            ONTOLOGY,
            histories,
            [path for behaviour in BEHAVIOURS if behaviour in learned for path in sessions[behaviour]],
            net,
            settings or LearnSettings(),
            overrides=ActivationOverrides(rate=ACTIVATION_RATE),
            replace=True,
            psl_rate=PSL_RATE,
            matching=MATCHING,
        )
        out[name] = net
    return out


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
        library = settings.new_psl().fit(train)  # crisp or fuzzy, as the network matches
        plain = evaluate_actions(library, train, test).to_dict()
        plain["psl_plain"] = plain.pop("psl")
        plain["psl"] = controller_accuracy(library, test, settings.unknown)
        plain["above_baselines"] = plain["psl"] > max(
            plain["most_frequent"], plain["markov_event"], plain["markov_action"]
        )
        out[behaviour] = plain
    return out


def run_row(network: Network, situation: str, task: str, seeds: int) -> list[dict[str, Any]]:
    """One row's runs over the held-out seeds: per run, whether and when it succeeded, the
    behaviour that ran, whether the object was ever held, and where it was let go."""
    runs = []
    for k in range(seeds):
        r = run_closed_loop(network, WORLD, situation, CLOSED_LOOP_SEED0 + k, task=task)
        runs.append(
            {
                "seed": r.seed,
                "deliver_to": r.deliver_to,
                "succeeded": r.succeeded,
                "success_s": r.success_s,
                "ran": r.ran,
                "ever_held": r.ever_held,
                "released_in": [h.room for h in r.releases],
                "holding": r.holding,
                "object_at": r.object_at,
                "control": dict(sorted(r.control.items())),
            }
        )
    return runs


def closed_loop(networks: dict[str, Network], seeds: int) -> dict[str, dict[str, Any]]:
    """Per row: success rate, time to success, the behaviour that ran and the releases over
    ``seeds`` seeds, with every run's trace."""
    out: dict[str, dict[str, Any]] = {}
    for label, (net, situation, task, expected) in CLOSED_LOOP.items():
        runs = run_row(networks[net], situation, task, seeds)
        times = [r["success_s"] for r in runs if r["success_s"] is not None]
        deliver_to = runs[0]["deliver_to"] if runs else None
        # a piece of furniture's room is where its deliveries are let go
        deliver_room = load_world(WORLD).goal_room(deliver_to) if deliver_to is not None else None
        out[label] = {
            "network": net,
            "situation": situation,
            "task": task,
            "expected": expected,
            "runs": seeds,
            "successes": len(times),
            "success_rate": len(times) / seeds if seeds else 0.0,
            "mean_success_s": statistics.fmean(times) if times else None,
            "ran_expected": sum(r["ran"] == expected for r in runs),
            "ever_held": sum(r["ever_held"] for r in runs),
            "wrong_room_releases": sum(any(room != deliver_room for room in r["released_in"]) for r in runs),
            "deliver_to": deliver_to,
            "deliver_room": deliver_room,
            "per_run": runs,
        }
    return out


def print_runs(print_fn: Callable[[str], Any], label: str, row: dict[str, Any]) -> None:
    """The row's runs, one line each: what the bench tells (docs/closed_loop.md)."""
    print_fn(f"    {label}: seed: result, behaviour that ran, ever held, released in")
    for r in row["per_run"]:
        result = f"{r['success_s']:.1f} s" if r["succeeded"] else "FAIL"
        released = ", ".join(str(room) for room in r["released_in"]) or "-"
        print_fn(
            f"      {r['seed']}: {result}, {r['ran']}, {'held' if r['ever_held'] else 'never held'}, "
            f"released in {released}"
            + ("" if r["succeeded"] else f", holding {r['holding']}, object at {r['object_at']}")
        )


def measure_set(
    print_fn: Callable[[str], Any], seeds: int, demos: int, settings: LearnSettings | None, seed0: int, verbose: bool
) -> dict[str, Any]:
    """One set of demonstrations (seeds ``seed0 ..``): build, measure and print."""
    with tempfile.TemporaryDirectory(prefix="semnet-closedloop-") as tmpdir:
        tmp = Path(tmpdir)
        paths = build_networks(tmp, demos, settings, seed0, NETWORKS)
        networks = {name: load_network(path) for name, path in paths.items()}
        network = networks["both"]
        libraries = {name: ctx.psl["hypotheses"] for name, ctx in network.contexts.items() if ctx.psl}
        normal = (network.low_level or {}).get("normal", {}).get("hypotheses")
        accuracy = held_out_accuracy(tmp, network, demos, seed0)
        loops = closed_loop(networks, seeds)
    kept = {name: sorted(n for n, w in ctx.weights.items() if w > 0) for name, ctx in network.contexts.items()}
    block = network.low_level or {}
    print_fn(
        f"closed loop ({WORLD_NAME}): {len(BEHAVIOURS)} behaviours x {demos} demonstrations "
        f"(seeds {seed0}-{seed0 + demos - 1}, "
        f"{TUTOR} tutor), PSL at {PSL_RATE:g} Hz ({block.get('matching', 'crisp')} matching "
        f"{block.get('tolerances', {})}), "
        f"activation at {ACTIVATION_RATE:g} Hz, {seeds} seeds per row"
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
            f"ran as {r['expected']} {r['ran_expected']}/{r['runs']}; object ever held in {r['ever_held']}; "
            f"runs with a release outside {r['deliver_room']}: {r['wrong_room_releases']}"
        )
        if verbose:
            print_runs(print_fn, label, r)
    return {"seed0": seed0, "contexts": kept, "library_size": libraries, "normal_library_size": normal,
            "accuracy": accuracy, "closed_loop": loops}  # fmt: skip


def run(
    print_fn: Callable[[str], Any] = print,
    seeds: int = SEEDS,
    demos: int = DEMOS,
    settings: LearnSettings | None = None,
    seed_sets: tuple[int, ...] = (0,),
    verbose: bool = False,
) -> dict[str, Any]:
    """Build, measure, print a summary and return every number (see the module docstring),
    for each set of demonstration seeds (``seed_sets``: each set's first seed); with more
    than one set, the spread of each row over the sets."""
    started = time.perf_counter()
    sets = [measure_set(print_fn, seeds, demos, settings, seed0, verbose) for seed0 in seed_sets]
    first = sets[0]
    loops, accuracy = first["closed_loop"], first["accuracy"]
    if len(sets) > 1:
        print_fn(f"  spread over the {len(sets)} sets of demonstration seeds ({', '.join(map(str, seed_sets))}):")
        for label in CLOSED_LOOP:
            counts = [s["closed_loop"][label]["successes"] for s in sets]
            print_fn(f"    {label}: {min(counts)}-{max(counts)} / {seeds} ({', '.join(map(str, counts))})")
    demonstrated = [s["closed_loop"][label] for s in sets for label in CLOSED_LOOP if "demonstrated" in label]
    ok_success = all(r["success_rate"] >= TARGET_SUCCESS for r in demonstrated)
    ok_accuracy = all(a["above_baselines"] for s in sets for a in s["accuracy"].values())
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
        "contexts": first["contexts"],
        "library_size": first["library_size"],
        "normal_library_size": first["normal_library_size"],
        "accuracy": accuracy,
        "closed_loop": loops,
        "sets": sets,
        "ok_success": ok_success,
        "ok_accuracy": ok_accuracy,
    }


def main() -> None:
    global TUTOR, MATCHING
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=SEEDS)
    parser.add_argument("--demos", type=int, default=DEMOS)
    parser.add_argument(
        "--tutor",
        choices=("sensing", "plan"),
        default=TUTOR,
        help="the tutor of the history tours and demonstrations (default: sensing)",
    )
    parser.add_argument(
        "--seed-sets",
        default="0",
        help="first seeds of the sets of demonstrations, comma-separated (default 0: seeds 0..demos-1)",
    )
    parser.add_argument("--runs", action="store_true", help="print every run: result, behaviour, held, released in")
    parser.add_argument("--world", choices=tuple(SETUPS), default="apartment", help="the world measured")
    parser.add_argument("--psl-matching", choices=MATCHINGS, default=None, help="crisp (default) or fuzzy PSL")
    parser.add_argument("--psl-tolerance", action="append", default=[], metavar="NAME=BINS", help="fuzzy tolerances")
    args = parser.parse_args()
    TUTOR = args.tutor
    MATCHING = MatchingChoice(args.psl_matching, tuple(args.psl_tolerance))
    use(args.world)
    run(print, args.seeds, args.demos, seed_sets=tuple(int(x) for x in args.seed_sets.split(",")), verbose=args.runs)


if __name__ == "__main__":
    main()
