"""Closed loop (semnet_cli/pipelines/closedloop.py, ``perform --sim``) and the second behaviour.

One small network is learned once from the demo world: a history tour and one short
demonstration of each behaviour (Moving Object, fetch_ball), sampled at 1 Hz for
activation and 10 Hz for PSL, so that learning two contexts, arbitration and recognition
run end to end.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.io.messages import LogMessage
from semnet_cli.lowlevel.coding import EventCoding
from semnet_cli.lowlevel.events import drop_repeats
from semnet_cli.lowlevel.sampler import EventSampler, events_from_messages
from semnet_cli.pipelines.closedloop import run_closed_loop, task_of
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.perform import perform_log
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.pipelines.train_lowlevel import events_from_log
from semnet_cli.sim.simulation import Simulation
from semnet_cli.sim.tutors import SCRIPT_GOALS
from semnet_cli.sim.world_file import load_world

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
ONT = ROOT / "ontologies" / "apartment.yaml"


@pytest.fixture(scope="module")
def two_behaviours(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("closedloop")
    ontology = load_ontology(ONT)
    params = ontology.params(rate=1.0)
    simulate(WORLD, "explore", d / "raw_history.mcap", seed=0, duration=39.0)
    record_session(ontology, params, [str(d / "raw_history.mcap")], str(d / "history.mcap"), "history")
    demos = []
    for behaviour, script, situation in (
        ("moving_object", "moving-object", "blue-box"),
        ("fetch_ball", "fetch-ball", "ball-in-bed-room"),
    ):
        simulate(WORLD, script, d / f"raw_{behaviour}.mcap", seed=0, situation=situation)
        record_session(
            ontology,
            params,
            [str(d / f"raw_{behaviour}.mcap")],
            str(d / f"{behaviour}.mcap"),
            "demonstration",
            behaviour,
        )
        demos.append(str(d / f"{behaviour}.mcap"))
    learn_network(
        ONT,
        [str(d / "history.mcap")],
        demos,
        d / "net.yaml",
        LearnSettings(),
        overrides=ActivationOverrides(rate=1.0),
        replace=True,
    )
    simulate(WORLD, "moving-object", d / "raw_red_ball.mcap", seed=1, situation="red-ball")
    return d, d / "net.yaml"


def test_fetch_ball_tutor_delivers_the_ball_to_the_kitchen(two_behaviours):
    d, _ = two_behaviours
    assert task_of("ball-in-bed-room") == "fetch-ball" and task_of("red-ball") == "moving-object"
    sim = Simulation(load_world(WORLD), "ball-in-bed-room", 0, SCRIPT_GOALS["fetch-ball"])
    assert sim.deliver_to == "kitchen" and not sim.task_succeeded()
    actions = {m.msg["action"] for m in read_messages(d / "raw_fetch_ball.mcap", ["/cmd"])}
    assert {"grasp", "release", "forward_left", "forward_right"} <= actions
    last_pose = list(read_messages(d / "raw_fetch_ball.mcap", ["/pose"]))[-1].msg
    assert last_pose["room"] == "kitchen"


def test_two_contexts_with_their_own_libraries_and_a_normal_state(two_behaviours):
    _, net_path = two_behaviours
    net = yaml.safe_load(net_path.read_text())
    assert set(net["contexts"]) == {"fetch_ball", "moving_object"}
    low = net["low_level"]
    assert low["rate"] == 10.0 and net["parameters"]["rate"] == 1.0
    for ctx in net["contexts"].values():
        assert ctx["psl"]["hypotheses"] > 10 and ctx["psl"]["events"] > 50
    assert low["normal"]["hypotheses"] > 10
    mo, fb = net["contexts"]["moving_object"]["weights"], net["contexts"]["fetch_ball"]["weights"]
    # different contexts: the box dominates one, the ball the other
    assert mo["box1"] > mo["ball1"] and fb["ball1"] > fb["box1"]


def test_perform_recognises_one_behaviour_at_a_time_at_its_own_rate(two_behaviours, tmp_path):
    d, net_path = two_behaviours
    network = load_network(net_path)
    summary = perform_log(network, [str(d / "raw_red_ball.mcap")], str(tmp_path / "p.mcap"))
    report = summary.to_json()
    assert set(report["contexts"]) == {"fetch_ball", "moving_object"}
    assert report["contexts"]["fetch_ball"]["triggered"] and report["contexts"]["moving_object"]["triggered"]
    fractions = sum(c["active_fraction"] for c in report["contexts"].values())
    assert 0 < fractions <= 1.0 + 1e-9  # at most one context selected per sample
    assert report["recognition"] and {s["context"] for s in report["recognition"]} <= {"fetch_ball", "moving_object"}
    counts = {t.topic: t.count for t in summarize(tmp_path / "p.mcap").topics}
    # activation at 1 Hz, PSL at 10 Hz: one action per 10 Hz sample, exactly the samples learning takes
    ticks = len(events_from_log(d / "raw_red_ball.mcap", 10.0, EventCoding()))
    assert counts["/semnet/action"] == ticks and ticks > 9 * counts["/semnet/activation"]
    # one prediction per new 10 Hz event while a context is in control (the first has no previous one)
    assert report["actions"]["predictions"] == 111


def test_closed_loop_runs_the_robot_and_writes_a_deterministic_log(two_behaviours, tmp_path):
    _, net_path = two_behaviours
    network = load_network(net_path)
    runs = [
        run_closed_loop(network, WORLD, "red-ball", seed=3, max_duration=12.0, out=tmp_path / f"run{i}.mcap")
        for i in (1, 2)
    ]
    assert (tmp_path / "run1.mcap").read_bytes() == (tmp_path / "run2.mcap").read_bytes()
    result = runs[0].to_json()
    assert result["task"] == "moving-object" and result["deliver_to"] == "storage_room"
    assert result["ticks"] == 121 and result["samples"] == 13 and result["duration_s"] == pytest.approx(12.0)
    assert not result["succeeded"] and result["success_s"] is None
    counts = {t.topic: t.count for t in summarize(tmp_path / "run1.mcap").topics}
    # 12 s at the 10 Hz control rate: 121 observations (t = 0 .. 12 s), a command after each but the last,
    # activation at 1 Hz (13 samples) and one PSL tick per observation
    assert counts == {
        "/rfid": 121, "/scan": 121, "/scan/foxglove": 121, "/pose": 121, "/cmd": 120,
        "/semnet/activation": 13, "/semnet/contexts": 13, "/semnet/action": 121,
    }  # fmt: skip
    # every command the robot got is what the controller proposed at that tick
    proposed = {m.t_ns: m.msg["action"] for m in read_messages(tmp_path / "run1.mcap", ["/semnet/action"])}
    commanded = {m.t_ns: m.msg["action"] for m in read_messages(tmp_path / "run1.mcap", ["/cmd"])}
    assert commanded == {t: a for t, a in proposed.items() if t in commanded} and len(commanded) == 120
    run_closed_loop(network, WORLD, "red-ball", seed=4, max_duration=12.0, out=tmp_path / "other.mcap")
    assert (tmp_path / "other.mcap").read_bytes() != (tmp_path / "run1.mcap").read_bytes()  # another seed, other noise


def test_closed_loop_cli(two_behaviours, tmp_path, semnet):
    _, net_path = two_behaviours
    proc = semnet(
        "perform",
        "--network",
        net_path,
        "--sim",
        WORLD,
        "--situation",
        "ball-in-bed-room",
        "--seed",
        "1",
        "--max-duration",
        "5",
        "--json",
        "--out",
        tmp_path / "cl.mcap",
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["task"] == "fetch-ball" and report["deliver_to"] == "kitchen" and report["controller"] == "psl"
    assert set(report["contexts"]) == {"fetch_ball", "moving_object"} and report["samples"] == 6
    assert summarize(tmp_path / "cl.mcap").metadata["semnet.closed_loop"]["situation"] == "ball-in-bed-room"
    human = semnet("perform", "--network", net_path, "--sim", WORLD, "--situation", "red-ball", "--max-duration", "1")
    assert human.returncode == 0 and "task moving-object" in human.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--situation", "red-ball"], "--situation goes with --sim"),
        (["--seed", "3"], "--seed goes with --sim"),
        (["--max-duration", "5", "--task", "fetch-ball"], "--task and --max-duration go with --sim"),
        (["--sim", str(WORLD), "--script", "red-ball"], "perform --script is now --situation"),
        (["--sim", str(WORLD)], "--sim needs --situation"),
        (["--sim", str(WORLD), "--situation", "nowhere"], "unknown situation 'nowhere'"),
        (["--sim", str(WORLD), "--situation", "red-ball", "--task", "explore"], "unknown task 'explore'"),
        (["--sim", str(WORLD), "--situation", "red-ball", "--max-duration", "0"], "--max-duration must be a positive"),
        (["--sim", str(WORLD), "--situation", "red-ball", "--input", "x.mcap"], "either --input"),
    ],
)
def test_closed_loop_bad_usage_is_one_line_exit_2(two_behaviours, semnet, args, message, tmp_path):
    _, net_path = two_behaviours
    proc = semnet("perform", "--network", net_path, *args, "--out", tmp_path / "never.mcap")
    assert proc.returncode == 2 and message in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr
    assert not (tmp_path / "never.mcap").exists()


def test_closed_loop_refuses_a_network_without_libraries(tmp_path):
    ontology = load_ontology(ONT)
    params = ontology.params(rate=1.0)
    from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

    write_raw_log(tmp_path / "h.mcap", ROOM_AND_SOFA, seconds=3.9, cmd=None)
    write_raw_log(tmp_path / "d.mcap", ROOM_AND_SOFA + [BLUE_BOX], seconds=5.9, cmd=None)
    record_session(ontology, params, [str(tmp_path / "h.mcap")], str(tmp_path / "hs.mcap"), "history")
    record_session(
        ontology, params, [str(tmp_path / "d.mcap")], str(tmp_path / "ds.mcap"), "demonstration", "moving_object"
    )
    learn_network(
        ONT,
        [str(tmp_path / "hs.mcap")],
        [str(tmp_path / "ds.mcap")],
        tmp_path / "n.yaml",
        LearnSettings(),
        overrides=ActivationOverrides(rate=1.0),
    )
    with pytest.raises(SemnetError, match="no PSL library"):
        run_closed_loop(load_network(tmp_path / "n.yaml"), WORLD, "red-ball")


def _cmd(t: float, action: str) -> LogMessage:
    return LogMessage("/cmd", round(t * 1e9), {"action": action, "gripper": "open"})


def test_before_sample_timing_pairs_each_scan_with_the_command_that_led_to_it():
    scan = {"ranges": [1.0], "angle_min": 0.0, "angle_increment": 0.1, "range_max": 5.0}
    messages = [
        LogMessage("/scan", 0, scan),
        _cmd(0.0, "forward"),
        LogMessage("/scan", 100_000_000, scan),
        _cmd(0.1, "left"),
        LogMessage("/scan", 200_000_000, scan),
        _cmd(0.2, "left"),
    ]
    at = events_from_messages(messages, 10.0, EventCoding(n_sectors=1))
    before = events_from_messages(messages, 10.0, EventCoding(n_sectors=1, command_timing="before_sample"))
    assert [e.action for e in at] == ["forward", "left", "left"]
    assert [e.action for e in before] == ["stop", "forward", "left"]
    assert before[0].gripper == "unknown" and before[1].gripper == "open"
    sampler = EventSampler(EventCoding(n_sectors=1, command_timing="before_sample"))
    for m in messages[:4]:
        sampler.take(m)
    assert sampler.event(100_000_000).action == "forward" and sampler.event(150_000_000).action == "left"
    assert drop_repeats([1, 1, 2, 2, 2, 1, 3, 3]) == [1, 2, 1, 3]
    with pytest.raises(SemnetError, match="command_timing"):
        EventCoding.from_dict({"command_timing": "later"})


def test_the_run_records_each_grasp_and_release_with_its_room_and_behaviour(two_behaviours):
    from semnet_cli.pipelines.closedloop import ClosedLoop

    _, net_path = two_behaviours
    world = load_world(WORLD)
    loop = ClosedLoop(load_network(net_path), world, "blue-box", 0)
    sim = loop.sim
    box = sim.bodies[0]
    sim.x, sim.y, sim.theta = box.x - (world.robot.radius + box.radius + 0.05), box.y, 0.0
    loop.in_control = "moving_object"
    for action in ("grasp", "release"):
        before = sim.holding
        sim.step(sim.command(action))
        loop._handled(before, sim.t_ns)
    room = world.room_at(box.x, box.y)
    assert room is not None
    assert [(h.kind, h.object, h.room, h.context) for h in loop.handling] == [
        ("grasp", "box1", room, "moving_object"),
        ("release", "box1", room, "moving_object"),
    ]
    result = loop._result(None, sim.t_ns)
    assert result.ever_held and [h.kind for h in result.releases] == ["release"]
    doc = result.to_json()
    assert doc["handling"][0] == {
        "t_s": 0.1,
        "kind": "grasp",
        "object": "box1",
        "room": room,
        "context": "moving_object",
    }
    assert doc["ran"] is None and doc["control"] == {}  # no tick ran: nothing was in control


def test_the_behaviour_that_ran_is_the_one_that_carried_the_object_last():
    from semnet_cli.pipelines.closedloop import ClosedLoopResult

    result = ClosedLoopResult(
        world="w", situation="s", task="moving-object", deliver_to="storage_room", seed=0, succeeded=False,
        success_s=None, distance_m=0.0, blocked_steps=0, holding=None, object_at=None, duration_s=1.0, samples=1,
        ticks=10, contexts={}, recognition=[], actions={}, fallbacks=0, normal_ticks=0,
        control={"(normal)": 6, "moving_object": 3, "fetch_ball": 1},
    )  # fmt: skip
    assert result.ran == "moving_object" and not result.ever_held  # never held: the most ticks in control
    result.carried_by = "fetch_ball"
    assert result.ran == "fetch_ball"
