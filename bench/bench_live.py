"""The live closed loop over the Foxglove WebSocket protocol, beside ``perform --sim``.

The bench's network (:func:`bench_closedloop.build`: two behaviours, four demonstrations
each) performs the Moving Object task on held-out seeds twice: in process
(``run_closed_loop``, what ``perform --sim`` runs) and live (``SimServer``, what
``simulate --serve`` runs, on 127.0.0.1 with a port the system chooses, driven by
``drive_live``, what ``perform --live --drive`` runs, reading the served robot through
``demos/moving_object/live-topics.yaml``). It prints

- the success count of each on the same seeds (the target: equal), the served runs
  stepped as fast as the drive answers;
- the latency from a scan's arrival to the command it causes (p50, p99, max), with the
  server paced at real time (10 Hz), beside the in-process loop's mean step time, as a ratio
  (the target: p99 <= 20 ms).

Run: ``python bench/bench_live.py [--seeds N] [--latency-seeds N]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_closedloop

from semnet_cli.core.network import Network
from semnet_cli.core.network_file import load_network
from semnet_cli.io.live import open_live
from semnet_cli.io.topic_map import load_topic_map
from semnet_cli.pipelines.closedloop import run_closed_loop
from semnet_cli.pipelines.drive import DriveResult, drive_live
from semnet_cli.pipelines.serve import ServeResult, SimServer
from semnet_cli.sim.world_file import load_world

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
TOPICS = ROOT / "demos" / "moving_object" / "live-topics.yaml"
SITUATION = "blue-box"
SEED0 = bench_closedloop.CLOSED_LOOP_SEED0
MAX_DURATION = 120.0
TARGET_P99_MS = 20.0


def live_run(network: Network, seed: int, speed: float) -> tuple[ServeResult, DriveResult]:
    """One served run driven live to its end."""
    server = SimServer(WORLD, "ws://127.0.0.1:0", situation=SITUATION, seed=seed)
    out: dict[str, ServeResult] = {}
    thread = threading.Thread(target=lambda: out.setdefault("r", server.run(MAX_DURATION, speed)), daemon=True)
    thread.start()
    source = open_live(server.url, load_topic_map(TOPICS), skip_roles=("cmd", "gripper"), reconnect_s=0.5)
    drive = drive_live(network, source, load_world(WORLD).robot)
    thread.join()
    return out["r"], drive


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--latency-seeds", type=int, default=2)
    parser.add_argument("--demos", type=int, default=bench_closedloop.DEMOS)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="semnet-live-") as tmp:
        network = load_network(bench_closedloop.build(Path(tmp), args.demos))
    seeds = [SEED0 + k for k in range(args.seeds)]
    sim_ok, live_ok, same = 0, 0, 0
    step_s: list[float] = []
    for seed in seeds:
        started = time.perf_counter()
        ref = run_closed_loop(network, WORLD, SITUATION, seed, MAX_DURATION, task="moving-object")
        step_s.append((time.perf_counter() - started) / max(1, ref.ticks))
        served, drive = live_run(network, seed, 0.0)
        sim_ok += ref.succeeded
        live_ok += served.succeeded
        same += (ref.succeeded, ref.success_s) == (served.succeeded, served.success_s)
        print(
            f"seed {seed}: perform --sim {'delivered' if ref.succeeded else 'failed'} ({ref.success_s}), "
            f"live {'delivered' if served.succeeded else 'failed'} ({served.success_s}); "
            f"{served.steps} steps, {served.timeouts} timeouts, {drive.commands} commands",
            flush=True,
        )
    latency: list[float] = []
    for seed in seeds[: args.latency_seeds]:
        _served, drive = live_run(network, seed, 1.0)
        latency += drive.latency_ms
    arr = np.asarray(latency) if latency else np.zeros(1)
    step_ms = statistics.fmean(step_s) * 1000.0
    p50, p99, worst = (float(np.percentile(arr, q)) for q in (50, 99, 100))
    print(f"success on {len(seeds)} held-out seeds ({SITUATION}): perform --sim {sim_ok}, live {live_ok}")
    print(f"runs with the same outcome and time to success: {same}/{len(seeds)}")
    print(
        f"latency scan -> command at 10 Hz ({len(latency)} commands): p50 {p50:.2f} ms, p99 {p99:.2f} ms, "
        f"max {worst:.2f} ms (target p99 <= {TARGET_P99_MS:g} ms); in-process closed loop step {step_ms:.2f} ms; "
        f"p99 / step = {p99 / step_ms:.1f}x"
    )
    return {"sim": sim_ok, "live": live_ok, "same": same, "p99_ms": p99, "step_ms": step_ms}


if __name__ == "__main__":
    main()
