"""The closed-loop bench's world setups (bench/bench_closedloop.py --world)."""

from __future__ import annotations

from pathlib import Path


def test_every_closed_loop_bench_setup_names_what_its_world_has():
    import importlib
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
    try:
        bench = importlib.import_module("bench_closedloop")
    finally:
        sys.path.pop(0)
    from semnet_cli.sim.world_file import load_world

    assert set(bench.SETUPS) == {"apartment", "workshop", "depot"}
    for setup in bench.SETUPS.values():
        world = load_world(setup.world)
        assert setup.ontology.exists()
        for script, situation, _seconds in setup.behaviours.values():
            assert situation in world.situations and script in ("moving-object", "fetch-ball")
        for network, situation, _task, expected in setup.closed_loop.values():
            assert situation in world.situations and expected in setup.behaviours
            assert network in ("both", *setup.behaviours)
