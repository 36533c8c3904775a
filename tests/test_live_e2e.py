"""The live loop end to end through the real CLI: ``semnet simulate --serve`` in one
process, ``semnet perform --live --drive`` in another, on 127.0.0.1 with a port the
system chooses; the network learned as the demo learns its closed-loop network
(bench/bench_closedloop.py's build: two behaviours, four demonstrations each, the
sensing tutor). The robot delivers the box, as ``perform --sim`` does on the same seed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

import bench_closedloop  # noqa: E402

from semnet_cli.core.network_file import load_network  # noqa: E402
from semnet_cli.pipelines.closedloop import run_closed_loop  # noqa: E402

WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
TOPICS = ROOT / "demos" / "moving_object" / "live-topics.yaml"
SEMNET = [sys.executable, "-m", "semnet_cli.cli"]
SEED = 100  # a held-out seed (no demonstration's)
LIMIT_S = 600  # far beyond a loaded machine's need (the served run is stepped by the drive)


@pytest.mark.slow
@pytest.mark.e2e
def test_served_robot_driven_live_delivers_the_box(tmp_path):
    net = bench_closedloop.build(tmp_path)
    reference = run_closed_loop(load_network(net), WORLD, "blue-box", SEED, 120.0, task="moving-object")
    serve = subprocess.Popen(
        [*SEMNET, "simulate", "--world", str(WORLD), "--serve", "ws://127.0.0.1:0", "--situation", "blue-box"]
        + ["--seed", str(SEED), "--duration", "120", "--speed", "0", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        assert serve.stderr is not None
        first = serve.stderr.readline()  # "serving ws://127.0.0.1:PORT", once the port is bound
        assert first.startswith("serving ws://127.0.0.1:"), first
        url = first.split()[1]
        drive = subprocess.run(
            [*SEMNET, "perform", "--network", str(net), "--live", url, "--drive", "--world", str(WORLD)]
            + ["--topics", str(TOPICS), "--json"],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=LIMIT_S,
        )
        out, err = serve.communicate(timeout=LIMIT_S)
    finally:
        serve.kill()
    assert drive.returncode == 0, drive.stderr
    assert serve.returncode == 0, err
    served = json.loads(out)
    driven = json.loads(drive.stdout)
    assert reference.succeeded and served["succeeded"]
    assert served["success_s"] == reference.success_s and served["timeouts"] == 0
    assert served["commands"] == served["steps"] and driven["commands"] == served["steps"] + 1
    assert driven["ticks"] == reference.ticks


@pytest.mark.slow
@pytest.mark.e2e
def test_sigint_ends_a_live_recording_with_a_valid_log(tmp_path):
    import signal
    import threading
    import time

    from semnet_cli.io.mcap_log import read_messages
    from semnet_cli.pipelines.serve import SimServer

    server = SimServer(WORLD, "ws://127.0.0.1:0", situation="blue-box", seed=0, script="moving-object")
    thread = threading.Thread(target=lambda: server.run(duration=600.0, speed=1.0), daemon=True)
    thread.start()
    out = tmp_path / "demo.mcap"
    proc = subprocess.Popen(
        [*SEMNET, "record-demo", "--ontology", str(ROOT / "ontologies" / "apartment.yaml"), "-b", "mo"]
        + ["--live", server.url, "--rate", "1", "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        for _ in range(LIMIT_S * 10):  # until the robot has run 3 s for the recording
            if server.sim.step_count >= 60 or proc.poll() is not None:
                break
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        _stdout, err = proc.communicate(timeout=LIMIT_S)
    finally:
        proc.kill()
        server.stop()
    assert proc.returncode == 0, err
    assert "interrupted (SIGINT)" in err and "wrote" in err
    samples = list(read_messages(out, ["/semnet/activation"]))
    assert len(samples) >= 3 and not list(tmp_path.glob("*.part"))
