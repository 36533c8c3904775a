"""The live options through the command line (semnet_cli/terminal/options.py): declared
once, checked to go together before anything connects, and ``inspect --live`` against a
real server of the protocol on 127.0.0.1 (foxglove-sdk, port 0)."""

from __future__ import annotations

import json
from pathlib import Path

import foxglove
import pytest
from foxglove import Capability, Channel, Context, Schema
from rosbags.typesys import Stores, get_typestore

from semnet_cli.cli import main

ROOT = Path(__file__).resolve().parent.parent
STORE = get_typestore(Stores.ROS2_HUMBLE)


def _schema(msgtype: str) -> Schema:
    text, _ = STORE.generate_msgdef(msgtype, ros_version=2)
    return Schema(name=msgtype, encoding="ros2msg", data=text.encode())


def test_the_live_options_are_declared_once() -> None:
    root = ROOT / "semnet_cli"
    sources = [root / "cli.py", *sorted((root / "terminal").glob("*.py"))]
    for option in ("--live", "--drive", "--world", "--serve", "--speed", "--time"):
        count = sum(path.read_text().count(f'"{option}"') for path in sources)
        assert count == 1, (option, count)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--live", "ws://127.0.0.1:9", "--world", "w.yaml"], "--world goes with --live ws://HOST:PORT --drive"),
        (["--drive", "--world", "w.yaml"], "--drive goes with --live ws://HOST:PORT and --world"),
        (["--live", "ws://127.0.0.1:9", "--drive"], "--drive goes with --live ws://HOST:PORT and --world"),
        (["--live", "ws://127.0.0.1:9", "--sim", "w.yaml"], "not two"),
        (["--live", "ws://127.0.0.1:9", "--drive", "--world", "w.yaml", "-i", "x.mcap"], "--drive drives the"),
        (["--live", "ws://127.0.0.1:9", "--drive", "--world", "w.yaml", "-o", "o.mcap"], "--drive writes no --out"),
        ([], "give at least one --input"),
    ],
)
def test_perform_refuses_live_options_that_do_not_go_together(args, message, capsys) -> None:
    # checked before the network is read (n.yaml does not exist) and before any connection
    assert main(["perform", "--network", "n.yaml", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err


def test_simulate_needs_script_and_out_or_serve(capsys) -> None:
    assert main(["simulate", "--world", str(ROOT / "demos" / "moving_object" / "world.yaml")]) == 2
    assert "give --script and --out (or --serve" in capsys.readouterr().err


def test_record_live_with_out_dir_is_refused(tmp_path, capsys) -> None:
    ontology = ROOT / "ontologies" / "apartment.yaml"
    args = ["record-history", "--ontology", str(ontology), "--live", "ws://127.0.0.1:9", "--out-dir", str(tmp_path)]
    assert main(args) == 2
    assert "--live records one session from the robot" in capsys.readouterr().err


def test_inspect_live_lists_the_advertised_topics_with_their_roles(capsys) -> None:
    ctx = Context()
    channels = [
        Channel("/rfid", schema=_schema("std_msgs/msg/String"), message_encoding="cdr", context=ctx),
        Channel("/front/scan", schema=_schema("sensor_msgs/msg/LaserScan"), message_encoding="cdr", context=ctx),
        Channel("/camera", schema=_schema("std_msgs/msg/Header"), message_encoding="cdr", context=ctx),
    ]
    server = foxglove.start_server(host="127.0.0.1", port=0, context=ctx, capabilities=[Capability.Time])
    try:
        url = f"ws://127.0.0.1:{server.port}"
        assert main(["inspect", "--live", url, "--topic", "scan=/front/scan", "--json"]) == 0
        document = json.loads(capsys.readouterr().out)
        roles = {t["topic"]: (t["type"], t["role"]) for t in document["topics"]}
        assert document["url"] == url
        assert roles == {
            "/camera": ("std_msgs/msg/Header", ""),
            "/front/scan": ("sensor_msgs/msg/LaserScan", "scan"),
            "/rfid": ("std_msgs/msg/String", "rfid"),
        }
        assert main(["inspect", "--live", url]) == 0
        table = capsys.readouterr().out
        assert "3 advertised topics" in table and "/front/scan" in table
    finally:
        server.stop()
        del channels


def test_inspect_without_log_nor_live_names_the_missing_argument(capsys) -> None:
    assert main(["inspect"]) == 2
    assert "Missing argument 'LOG'" in capsys.readouterr().err


@pytest.mark.slow
def test_a_robot_that_never_answers_is_one_line_exit_2_within_the_timeout(tmp_path, capsys) -> None:
    import socket
    import time

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)  # accepts the TCP connection, never answers the handshake
    try:
        url = f"ws://127.0.0.1:{listener.getsockname()[1]}"
        ontology = ROOT / "ontologies" / "apartment.yaml"
        out = tmp_path / "h.mcap"
        started = time.monotonic()
        assert main(["record-history", "--ontology", str(ontology), "--live", url, "-o", str(out), "-q"]) == 2
        took = time.monotonic() - started
    finally:
        listener.close()
    err = capsys.readouterr().err
    assert err.startswith("semnet: error:") and err.count("\n") == 1 and "cannot connect" in err, err
    assert took < 5.0 + 3.0 and not out.exists() and list(tmp_path.iterdir()) == []
