"""record-history -> record-demo -> learn -> perform on hand-made MCAP logs, via the real CLI.

Steady reads make every activation constant, so every number can be computed by hand:
in the demonstration box1's tag gives box1 = box = blue = color = 1, movable_object = 1/2,
ball = 1/4, ball1 = 1/8, red = green = 1/3 (docs/model.md §4); these nodes are 0 throughout
the history, so zero variance in both phases with different means keeps exactly them
(equation 5), and w_x = a_x / S with S = sum of those nine values (equations 2-3).
"""

from __future__ import annotations

import json

import pytest
import yaml
from rawlogs import BLUE_BOX, RED_BALL, ROOM_AND_SOFA, write_raw_log

from semnet_cli.io.mcap_log import read_messages, summarize

pytestmark = pytest.mark.e2e

ONT = "ontologies/apartment.yaml"
DEMO_VALUES = {
    "box1": 1.0,
    "box": 1.0,
    "movable_object": 0.5,
    "ball": 0.25,
    "ball1": 0.125,
    "blue": 1.0,
    "color": 1.0,
    "red": 1 / 3,
    "green": 1 / 3,
}
S = sum(DEMO_VALUES.values())
A_MAX = sum(v * v for v in DEMO_VALUES.values()) / S
# red ball read steadily: the mirror image (ball1 = ball = red = color = 1, box = 1/4, ...)
RED_BALL_VALUES = {
    "ball1": 1.0,
    "ball": 1.0,
    "movable_object": 0.5,
    "box": 0.25,
    "box1": 0.125,
    "red": 1.0,
    "color": 1.0,
    "blue": 1 / 3,
    "green": 1 / 3,
}
A_RED = sum(DEMO_VALUES[n] * RED_BALL_VALUES[n] for n in DEMO_VALUES) / S


@pytest.fixture(scope="module")
def learned(steady_workflow, tmp_path_factory):
    from conftest import run_semnet

    d = tmp_path_factory.mktemp("workflow")
    for raw in ("raw_history", "raw_demo", "raw_redball", "raw_empty"):  # the shared steady-read logs
        (d / f"{raw}.mcap").symlink_to(steady_workflow.folder / f"{raw}.mcap")
    run_semnet(
        "record-history", "--ontology", ONT, "--input", d / "raw_history.mcap", "--out", d / "history.mcap", check=True
    )
    run_semnet(
        "record-demo",
        "--ontology",
        ONT,
        "--behavior",
        "moving_object",
        "--input",
        d / "raw_demo.mcap",
        "--out",
        d / "demo.mcap",
        check=True,
    )
    proc = run_semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        d / "demo.mcap",
        "--out",
        d / "net.yaml",
        check=True,
    )
    return d, proc


def test_the_cli_learns_the_network_the_api_learns(learned, steady_workflow):
    d, _ = learned
    assert (d / "net.yaml").read_bytes() == steady_workflow.network.read_bytes()


def test_sessions_hold_raw_topics_activation_and_record(learned):
    d, _ = learned
    summary = summarize(d / "demo.mcap")
    topics = {t.topic: t.count for t in summary.topics}
    assert topics["/semnet/activation"] == 60
    assert topics["/rfid"] == topics["/cmd"] == topics["/scan"] == topics["/pose"] == 60
    record = summary.metadata["semnet.session"]
    assert record["kind"] == "demonstration" and record["behavior"] == "moving_object"
    assert record["samples"] == "60" and json.loads(record["parameters"])["rate"] == 10.0
    first = next(iter(read_messages(d / "demo.mcap", ["/semnet/activation"]))).msg
    values = dict(zip(first["nodes"], first["values"]))
    for node, value in DEMO_VALUES.items():
        assert values[node] == pytest.approx(value, abs=1e-9)
    assert summarize(d / "history.mcap").metadata["semnet.session"]["samples"] == "40"


def test_learn_keeps_the_demonstrated_nodes_with_hand_computed_weights(learned):
    d, proc = learned
    net = yaml.safe_load((d / "net.yaml").read_text())
    ctx = net["contexts"]["moving_object"]
    kept = {n for n, row in ctx["nodes"].items() if row["kept"]}
    assert kept == set(DEMO_VALUES)
    for node, value in DEMO_VALUES.items():
        assert ctx["weights"][node] == pytest.approx(value / S, abs=1e-9)
        row = ctx["nodes"][node]
        assert (row["n_h"], row["N_h"], row["n_l"], row["N_l"]) == (40, 0, 60, 60)
        assert row["mu_l"] == pytest.approx(value, abs=1e-9) and row["sigma_l"] == pytest.approx(0, abs=1e-9)
    assert ctx["a_max"] == pytest.approx(A_MAX, abs=1e-9)
    assert ctx["threshold"] == 0.6
    assert net["parameters"]["rate"] == 10.0
    # the Table-1 layout is printed
    assert "moving_object" in proc.stdout and "t_crit" in proc.stdout and "A_max = 0.8211" in proc.stdout


def test_perform_red_ball_generalises_to_the_context(learned, semnet):
    d, _ = learned
    proc = semnet(
        "perform",
        "--network",
        d / "net.yaml",
        "--input",
        d / "raw_redball.mcap",
        "--json",
        "--expect",
        "moving_object",
        "--out",
        d / "perform.mcap",
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["samples"] == 21 and report["duration_s"] == pytest.approx(2.0)
    ctx = report["contexts"]["moving_object"]
    assert ctx["max_activation"] == pytest.approx(A_RED, abs=1e-9)
    assert ctx["max_ratio"] == pytest.approx(A_RED / A_MAX, abs=1e-9)
    assert ctx["max_ratio"] == pytest.approx(0.6105, abs=1e-4)
    assert ctx["triggered"] is True and ctx["first_trigger_s"] == 0.0 and ctx["active_fraction"] == 1.0
    contexts = [m.msg for m in read_messages(d / "perform.mcap", ["/semnet/contexts"])]
    assert len(contexts) == 21 and all(m["selected"] == "moving_object" for m in contexts)


def test_perform_without_object_does_not_trigger_and_expect_exits_1(learned, semnet):
    d, _ = learned
    proc = semnet(
        "perform", "--network", d / "net.yaml", "--input", d / "raw_empty.mcap", "--json", "--expect", "moving_object"
    )
    assert proc.returncode == 1
    report = json.loads(proc.stdout)
    assert report["contexts"]["moving_object"]["triggered"] is False
    assert report["contexts"]["moving_object"]["max_activation"] == 0.0
    assert "not triggered: moving_object" in proc.stderr


def test_perform_reads_live_json_lines_like_the_log(learned, semnet):
    d, _ = learned
    lines = [
        json.dumps({"t": k / 10, "topic": "/rfid", "msg": {"tags": ROOM_AND_SOFA + [RED_BALL]}}) for k in range(21)
    ]
    proc = semnet("perform", "--network", d / "net.yaml", "--input", "-", "--json", input="\n".join(lines) + "\n")
    assert proc.returncode == 0, proc.stderr
    ctx = json.loads(proc.stdout)["contexts"]["moving_object"]
    assert ctx["max_ratio"] == pytest.approx(A_RED / A_MAX, abs=1e-9)


def test_record_from_stdin_writes_a_valid_session(tmp_path, semnet):
    lines = [json.dumps({"t": k / 10, "topic": "/rfid", "msg": {"tags": [BLUE_BOX]}}) for k in range(5)]
    proc = semnet(
        "record-history", "--ontology", ONT, "--input", "-", "--out", tmp_path / "h.mcap", input="\n".join(lines)
    )
    assert proc.returncode == 0, proc.stderr
    assert summarize(tmp_path / "h.mcap").metadata["semnet.session"]["samples"] == "5"


def test_outputs_are_byte_identical_across_runs(learned, tmp_path, semnet):
    d, _ = learned
    for i in (1, 2):
        semnet(
            "record-demo",
            "--ontology",
            ONT,
            "--behavior",
            "moving_object",
            "--input",
            d / "raw_demo.mcap",
            "--out",
            tmp_path / f"demo{i}.mcap",
            check=True,
        )
        semnet(
            "learn",
            "--ontology",
            ONT,
            "--history",
            d / "history.mcap",
            "--demo",
            tmp_path / f"demo{i}.mcap",
            "--out",
            tmp_path / f"net{i}.yaml",
            check=True,
        )
    assert (tmp_path / "demo1.mcap").read_bytes() == (tmp_path / "demo2.mcap").read_bytes()
    assert (tmp_path / "net1.yaml").read_bytes().replace(b"demo1", b"demoX") == (
        tmp_path / "net2.yaml"
    ).read_bytes().replace(b"demo2", b"demoX")


def test_learn_adds_a_second_context_to_an_existing_network(learned, tmp_path, semnet):
    d, _ = learned
    write_raw_log(tmp_path / "raw_ball.mcap", ROOM_AND_SOFA + [RED_BALL], seconds=5.9)
    semnet(
        "record-demo",
        "--ontology",
        ONT,
        "--behavior",
        "fetch_ball",
        "--input",
        tmp_path / "raw_ball.mcap",
        "--out",
        tmp_path / "ball.mcap",
        check=True,
    )
    net = tmp_path / "net.yaml"
    net.write_bytes((d / "net.yaml").read_bytes())
    semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        tmp_path / "ball.mcap",
        "--out",
        net,
        check=True,
    )
    contexts = yaml.safe_load(net.read_text())["contexts"]
    assert set(contexts) == {"fetch_ball", "moving_object"}
    proc = semnet("perform", "--network", net, "--input", d / "raw_redball.mcap", "--json")
    report = json.loads(proc.stdout)["contexts"]
    # both are candidates on the red ball; the fetch_ball context matches it fully and is selected
    assert report["fetch_ball"]["max_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert report["fetch_ball"]["active_fraction"] == 1.0 and report["moving_object"]["active_fraction"] == 0.0
    assert report["moving_object"]["triggered"]


def test_learn_with_energy_override_recomputes_from_raw_topics(learned, tmp_path, semnet):
    d, _ = learned
    semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        d / "demo.mcap",
        "--energy",
        "1",
        "--out",
        tmp_path / "net1.yaml",
        check=True,
    )
    net = yaml.safe_load((tmp_path / "net1.yaml").read_text())
    assert net["parameters"]["energy"] == 1
    kept = {n for n, row in net["contexts"]["moving_object"]["nodes"].items() if row["kept"]}
    assert kept == {"box1", "box", "blue", "color"}


def test_inspect_reports_topics_and_session(learned, semnet):
    d, _ = learned
    proc = semnet("inspect", d / "demo.mcap", "--json", check=True)
    info = json.loads(proc.stdout)
    assert info["topics"]["/semnet/activation"]["count"] == 60
    assert info["metadata"]["semnet.session"]["behavior"] == "moving_object"
    human = semnet("inspect", d / "demo.mcap", check=True).stdout
    assert "/rfid" in human and "semnet.session" in human


def test_learn_trains_a_psl_library_and_perform_proposes_actions(learned, semnet):
    d, _ = learned
    net = yaml.safe_load((d / "net.yaml").read_text())
    low = net["low_level"]
    assert low["rate"] == 10.0 and low["events"] == "changes" and low["coding"]["command_timing"] == "before_sample"
    psl = net["contexts"]["moving_object"]["psl"]
    # 60 samples, one change: (no command yet, stop) then (open, forward) for good -> 2 events, (e0) => e1
    assert psl["events"] == 2 and psl["hypotheses"] == 1
    assert low["normal"]["events"] == 2  # the history's commands train the normal-state library
    proc = semnet(
        "perform",
        "--network",
        d / "net.yaml",
        "--input",
        d / "raw_redball.mcap",
        "--json",
        "--out",
        d / "perf_psl.mcap",
    )
    report = json.loads(proc.stdout)
    assert report["controller"] == "psl"
    assert report["recognition"] == [{"context": "moving_object", "from_s": 0.0, "to_s": 2.0, "samples": 21}]
    # one change, so one prediction: from e0 PSL predicts e1's forward, as the tutor did
    assert report["actions"]["predictions"] == 1 and report["actions"]["psl"] == 1.0
    actions = [m.msg for m in read_messages(d / "perf_psl.mcap", ["/semnet/action"])]
    assert len(actions) == 21 and all(a["context"] == "moving_object" for a in actions)
    assert actions[0]["action"] == "forward" and not actions[0]["fallback"]
    # nothing ever followed e1 in the demonstration, so it predicts nothing: with the default
    # unknown policy (nearest_sensory) the known event that does, e0, stands in for it
    assert all(a["action"] == "forward" and not a["fallback"] for a in actions[1:])
    assert [a["new_event"] for a in actions[:3]] == [True, True, False]


def test_training_the_low_level_returns_new_blocks_and_changes_nothing(learned):
    """pipelines.train_lowlevel gives learn the blocks it stores; the network and its
    contexts are left as they were (learn assigns the returned blocks itself)."""
    import copy

    from semnet_cli.core.network_file import load_network
    from semnet_cli.pipelines.lowlevel_model import network_low_level
    from semnet_cli.pipelines.train_lowlevel import train_low_level

    d, _ = learned
    network = load_network(d / "net.yaml")
    before = copy.deepcopy(network.to_dict())
    demos = {"moving_object": [str(d / "demo.mcap")]}
    trained = train_low_level(network, list(network.contexts.values()), demos, [str(d / "history.mcap")])
    assert network.to_dict() == before
    assert trained.low_level == before["low_level"] and trained.warnings == []
    assert trained.psl == {"moving_object": before["contexts"]["moving_object"]["psl"]}
    model = network_low_level(network)
    assert model is not None and model.to_dict() == {"low_level": before["low_level"], "psl": trained.psl}


def test_psl_rate_of_its_own(learned, tmp_path, semnet):
    """--psl-rate 5 with activation at 10 Hz: 11 low-level ticks (every 0.2 s) over 21 activation samples."""
    d, _ = learned
    net = tmp_path / "net5.yaml"
    semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        d / "demo.mcap",
        "--psl-rate",
        "5",
        "--out",
        net,
        check=True,
    )
    assert yaml.safe_load(net.read_text())["low_level"]["rate"] == 5.0
    proc = semnet(
        "perform", "--network", net, "--input", d / "raw_redball.mcap", "--json", "--out", tmp_path / "p.mcap"
    )
    report = json.loads(proc.stdout)
    assert report["samples"] == 21 and report["contexts"]["moving_object"]["active_fraction"] == 1.0
    actions = list(read_messages(tmp_path / "p.mcap", ["/semnet/action"]))
    assert [m.t_ns for m in actions] == [k * 200_000_000 for k in range(11)]
    assert [m.msg["sample"] for m in actions] == list(range(0, 21, 2))  # the activation sample at the same time
    # adding a context with another PSL rate is refused (libraries must read the same events)
    bad = semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        d / "demo.mcap",
        "--psl-rate",
        "10",
        "--out",
        net,
    )
    assert bad.returncode == 2 and "5 Hz, not 10 Hz" in bad.stderr and bad.stderr.count("\n") == 1
    zero = semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        d / "history.mcap",
        "--demo",
        d / "demo.mcap",
        "--psl-rate",
        "0",
        "--out",
        tmp_path / "n0.yaml",
    )
    assert zero.returncode == 2 and "--psl-rate must be a positive number" in zero.stderr


def test_several_inputs_are_pooled_one_period_apart(learned, tmp_path, semnet):
    d, _ = learned
    semnet(
        "record-history",
        "--ontology",
        ONT,
        "--input",
        d / "raw_empty.mcap",
        "--input",
        d / "raw_redball.mcap",
        "--out",
        tmp_path / "pooled.mcap",
        check=True,
    )
    times = [m.t_ns for m in read_messages(tmp_path / "pooled.mcap", ["/semnet/activation"])]
    runs = [m.msg["run"] for m in read_messages(tmp_path / "pooled.mcap", ["/semnet/activation"])]
    assert len(times) == 42 and runs == [0] * 21 + [1] * 21
    assert all(b - a == 100_000_000 for a, b in zip(times, times[1:]))  # the second run starts one period later
    # the second run starts afresh: its first sample holds only its own reads
    first_of_run2 = list(read_messages(tmp_path / "pooled.mcap", ["/semnet/activation"]))[21].msg
    assert "ball1" in first_of_run2["nodes"] and "box1" in first_of_run2["nodes"]
    proc = semnet(
        "perform",
        "--network",
        d / "net.yaml",
        "--input",
        d / "raw_empty.mcap",
        "--input",
        d / "raw_redball.mcap",
        "--json",
    )
    report = json.loads(proc.stdout)
    assert report["samples"] == 42 and report["duration_s"] == pytest.approx(4.1)
    assert report["contexts"]["moving_object"]["first_trigger_s"] == pytest.approx(2.1)
    assert report["contexts"]["moving_object"]["active_fraction"] == pytest.approx(0.5)
