"""The percept features of the event coding (lowlevel/coding.py, lowlevel/percepts.py), the
sensing tutor (simulate.py), the sensory nearest-event policy and the normal state's
attention (lowlevel/control.py), and the normal-state library's demonstration prefixes
(pipelines/train_lowlevel.py)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import LogMessage
from semnet_cli.lowlevel.coding import PERCEPT_CODING, EventCoding
from semnet_cli.lowlevel.control import ContextController
from semnet_cli.lowlevel.events import Event, sensory_distance
from semnet_cli.lowlevel.psl import PSL
from semnet_cli.lowlevel.sampler import EventSampler
from semnet_cli.pipelines.simulate import sensing_tutor, simulate, world_coding
from semnet_cli.sim.simulation import Simulation
from semnet_cli.sim.world_file import load_world

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
S = 1_000_000_000


def scan(ranges: list[float], range_max: float = 8.0) -> dict:
    """A scan of len(ranges) beams over [-pi/2, pi/2]."""
    n = len(ranges)
    return {"ranges": ranges, "angle_min": -math.pi / 2, "angle_increment": math.pi / (n - 1), "range_max": range_max}


CODING = EventCoding(
    n_sectors=0,
    range_edges=(),
    front_edges=(0.25, 0.6),
    bearing_edges=(-0.9, -0.12, 0.12, 0.9),
    nearest=True,
    nearest_edges=(0.55,),
    gap=True,
    gap_min=2.5,
    gap_window=3,
    held_ignore=0.7,
    held_width=1.0,
    room_tags=("R1", "R2"),
    fixed_tags=("F1",),
    object_edges=(0.6,),
    tag_memory=3,
    command_timing="before_sample",
)


def test_front_nearest_and_gap_bins() -> None:
    ranges = [2.0] * 19  # 10 degrees apart, beam 9 straight ahead
    ranges[9] = 0.5  # something 0.5 m ahead
    ranges[15:18] = [6.0, 6.0, 6.0]  # an opening at +60..+80 degrees (left)
    front, nearest, near, gap = CODING.laser_features(scan(ranges), holding=False)
    assert front == 1  # 0.25 <= 0.5 < 0.6
    assert nearest == 3  # straight ahead (within +-0.12 rad)
    assert near == 0  # nearer than 0.55 m
    assert gap == 5  # beyond +0.9 rad: far left


def test_no_gap_when_nothing_is_deep_enough_and_no_scan_is_marked() -> None:
    assert CODING.laser_features(scan([2.0] * 19), holding=False)[3] == 0
    assert CODING.laser_features(None, holding=False) == (-1, -1, -1, -1)


def test_held_object_returns_are_left_out_by_the_mask_taken_after_closing() -> None:
    ranges = [3.0] * 19
    ranges[8:11] = [0.3, 0.28, 0.3]  # the held object, right in front
    mask = CODING.held_mask(scan(ranges))
    assert sorted(mask) == [8, 9, 10]
    front, _nearest, near, _ = CODING.laser_features(scan(ranges), holding=True, mask=mask)
    assert front == 2 and near == 1  # nothing in front but the held object
    ranges[4] = 0.4  # a door jamb at the right is not the held object
    assert CODING.laser_features(scan(ranges), holding=True, mask=mask)[1:3] == (2, 0)
    # without the gripper closed the object counts
    assert CODING.laser_features(scan(ranges), holding=False, mask=mask)[0] == 1


def test_tag_features_room_held_and_strongest_object_remembered() -> None:
    sampler = EventSampler(CODING)
    sampler.take(LogMessage("/rfid", 0, {"tags": ["F1", "R2"], "strength": [1.0, 1.0]}))
    assert sampler.event(1).sectors[-2:] == (2, 0)  # in R2, a fixed tag is no object
    sampler.take(LogMessage("/rfid", 2, {"tags": ["X"], "strength": [0.7]}))
    assert sampler.event(3).sectors[-2:] == (2, 2)  # the room is held, an object at >= 0.6
    for t in (4, 5, 6):
        sampler.take(LogMessage("/rfid", t, {"tags": [], "strength": []}))
    assert sampler.event(7).sectors[-2:] == (2, 0)  # forgotten after tag_memory reads


def test_percept_coding_round_trips_and_old_codings_keep_their_dict() -> None:
    again = EventCoding.from_dict(CODING.to_dict())
    assert again == CODING
    assert set(EventCoding(n_sectors=3).to_dict()) == {
        "version",
        "n_sectors",
        "range_edges",
        "include_gripper",
        "linear_threshold",
        "angular_threshold",
        "command_timing",
    }
    with pytest.raises(SemnetError, match="nearest must be true or false"):
        EventCoding.from_dict({**CODING.to_dict(), "nearest": 1})
    with pytest.raises(SemnetError, match="bearing_edges"):
        EventCoding.from_dict({**CODING.to_dict(), "bearing_edges": [0.5, 0.1]})


def test_sensory_distance_puts_what_is_perceived_before_the_action() -> None:
    seen = Event((1, 3, 1), "open", "left")
    other_action = Event((1, 3, 1), "open", "right")
    other_percept = Event((1, 2, 1), "open", "left")
    unseen = Event((1, 3, 1), "open", "forward")
    assert sensory_distance(unseen, other_action) < sensory_distance(unseen, other_percept)
    assert min([other_percept, other_action], key=lambda e: sensory_distance(unseen, e)) == other_action
    library = PSL().fit([[seen, other_percept, other_action]])
    assert library.nearest_known(Event((1, 3, 1), "open", "stop"), sensory=True) == seen


def test_the_normal_state_stops_at_a_percept_it_never_saw() -> None:
    a, b = Event((0, 0), "open", "forward"), Event((1, 0), "open", "left")
    normal = PSL().fit([[a, b, a, b]])
    controller = ContextController({}, unknown="nearest_sensory", normal=normal, attend=1)
    assert controller.step(a, {}).action == "left"
    novel = Event((0, 1), "open", "forward")  # the last value (an object's tag) never seen
    decision = controller.step(novel, {})
    assert decision.action == "stop" and decision.fallback
    plain = ContextController({}, unknown="nearest_sensory", normal=normal)
    assert plain.step(novel, {}).action == "left"


def test_sensing_tutor_delivers_the_box_from_percepts_alone() -> None:
    world = load_world(WORLD)
    sim = Simulation(world, "blue-box", 3)
    obs = sim.reset(3)
    tutor = sensing_tutor(sim, "moving-object", world_coding(world))
    while obs.t < 60 and not tutor.done:
        obs = sim.step(tutor.command(obs))
    assert sim.task_succeeded() and sim.holding is None  # released in the storage room


def test_sensing_tutor_logs_are_deterministic_and_its_events_are_what_it_saw(tmp_path: Path) -> None:
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    simulate(WORLD, "fetch-ball", a, seed=2, duration=10.0, tutor="sensing")
    simulate(WORLD, "fetch-ball", b, seed=2, duration=10.0, tutor="sensing")
    assert a.read_bytes() == b.read_bytes()
    with pytest.raises(SemnetError, match="unknown tutor"):
        simulate(WORLD, "fetch-ball", a, seed=2, duration=1.0, tutor="joystick")


def test_percept_coding_defaults() -> None:
    assert PERCEPT_CODING.n_sectors == 0 and PERCEPT_CODING.nearest and PERCEPT_CODING.gap
    coding = world_coding(load_world(WORLD))
    assert len(coding.room_tags) == 4 and len(coding.fixed_tags) == 5
    assert replace(coding, room_tags=()).uses_tags  # the object feature alone still reads tags


def test_trim_idle_keeps_the_first_stop_of_the_end() -> None:
    from semnet_cli.lowlevel.events import trim_idle

    go, stop = Event((0,), "open", "forward"), Event((1,), "open", "stop")
    assert trim_idle([go, stop, Event((2,), "open", "stop"), stop]) == [go, stop]
    assert trim_idle([go, go]) == [go, go]
    assert trim_idle([]) == []


def test_sensory_nearest_skips_events_that_predict_nothing() -> None:
    a, b, end = Event((0, 0), "open", "forward"), Event((0, 1), "open", "left"), Event((5, 5), "open", "stop")
    library = PSL().fit([[a, b, a, end]])
    unseen = Event((5, 4), "open", "stop")
    assert library.nearest_known(unseen) == end  # the plain policy: same action first
    assert library.nearest_known(unseen, sensory=True) in (a, b)  # end is last: it predicts nothing
    assert library.nearest_known(end, sensory=True) in (a, b)


def test_psl_drives_the_demonstrated_task_in_closed_loop(tmp_path: Path) -> None:
    """Sensing-tutor tours and demonstrations, learned with the percept coding: PSL alone
    delivers the box from a start pose no demonstration had (bench_closedloop in small)."""
    from semnet_cli.core.network_file import load_network
    from semnet_cli.core.ontology_file import load_ontology
    from semnet_cli.core.statistics import LearnSettings
    from semnet_cli.pipelines.closedloop import run_closed_loop
    from semnet_cli.pipelines.learn import learn_network
    from semnet_cli.pipelines.record import record_session

    ontology_path = ROOT / "ontologies" / "apartment.yaml"
    ontology = load_ontology(ontology_path)
    params = ontology.params(rate=1.0)
    histories, demos = [], []
    for seed in range(3):
        raw = tmp_path / f"raw_h{seed}.mcap"
        simulate(WORLD, "explore", raw, seed=seed, duration=39.0, tutor="sensing")
        record_session(ontology, params, [str(raw)], str(tmp_path / f"h{seed}.mcap"), "history")
        histories.append(str(tmp_path / f"h{seed}.mcap"))
        raw = tmp_path / f"raw_d{seed}.mcap"
        simulate(WORLD, "moving-object", raw, seed=seed, duration=59.0, situation="blue-box", tutor="sensing")
        record_session(ontology, params, [str(raw)], str(tmp_path / f"d{seed}.mcap"), "demonstration", "moving_object")
        demos.append(str(tmp_path / f"d{seed}.mcap"))
    net = tmp_path / "net.yaml"
    learn_network(
        ontology_path,
        histories,
        demos,
        net,
        LearnSettings(),
        overrides=ActivationOverrides(rate=1.0),
        replace=True,
        psl_rate=10.0,
    )
    network = load_network(net)
    assert network.low_level["coding"]["nearest"] and network.low_level["unknown"] == "nearest_sensory"
    result = run_closed_loop(network, WORLD, "blue-box", 104, task="moving-object")
    assert result.succeeded and result.actions.get("grasp", 0) >= 1


def test_a_substitute_never_erases_nor_invents_the_object_while_one_that_keeps_it_exists() -> None:
    # the traced failure: the ball seen (last value 1) at a bearing never shown; the known
    # event one bin away has no object, the known event with the object is two bins away
    no_object = Event((1, 2, 0), "open", "forward")
    object_far_bins = Event((1, 0, 1), "open", "left")
    unseen = Event((1, 2, 1), "open", "forward")
    assert sensory_distance(unseen, no_object) == (0, 0, 1, 1, 0)  # without kept: one bin, as cheap as a turn
    assert sensory_distance(unseen, no_object, (-1,)) == (0, 1, 1, 1, 0)
    assert sensory_distance(unseen, object_far_bins, (-1,)) == (0, 0, 1, 2, 1)
    library = PSL().fit([[object_far_bins, no_object, object_far_bins, no_object]])
    assert library.nearest_known(unseen, sensory=True) == no_object  # the older choice: the object erased
    assert library.nearest_known(unseen, sensory=True, kept=(-1,)) == object_far_bins
    invented = Event((1, 3, 0), "open", "forward")  # nothing seen: the substitute must not see the ball
    assert library.nearest_known(invented, sensory=True, kept=(-1,)) == no_object
    closed = Event((1, 2, 1), "closed", "forward")  # no known event holds: refused, or the gripper changes
    assert library.nearest_known(closed, sensory=True, kept=(-1,), refuse=True) is None
    assert library.nearest_known(closed, sensory=True, kept=(-1,)).gripper == "open"


def test_the_controller_keeps_the_object_in_its_substitutes_by_default() -> None:
    seen, other = Event((0, 1), "open", "forward"), Event((1, 0), "open", "left")
    library = PSL().fit([[seen, other, seen, other]])
    unseen = Event((1, 1), "open", "forward")  # one bin from both: the object decides
    looks = ContextController({"c": library}, unknown="nearest_looks", kept=(-1,))
    keeps = ContextController({"c": library}, kept=(-1,))
    looks.step(unseen, {"c": 1.0})
    keeps.step(unseen, {"c": 1.0})
    assert looks.recognizer.histories["c"][-1] == seen  # first known on ties: here by luck
    assert keeps.recognizer.histories["c"][-1] == seen
    unseen = Event((1, 2), "open", "forward")  # other: 2 bins and the object lost; seen: 2 values off
    looks.step(unseen, {"c": 1.0})
    keeps.step(unseen, {"c": 1.0})
    assert looks.recognizer.histories["c"][-1] == other
    assert keeps.recognizer.histories["c"][-1] == seen


def test_refuse_lets_the_normal_state_propose_when_no_substitute_keeps_the_object() -> None:
    a, b = Event((0, 1), "open", "forward"), Event((1, 1), "open", "left")
    behaviour = PSL().fit([[a, b, a, b]])
    normal = PSL().fit([[Event((0, 0), "closed", "right"), Event((1, 0), "closed", "forward")] * 2])
    refusing = ContextController({"c": behaviour}, unknown="refuse", normal=normal, kept=(-1,))
    decision = refusing.step(Event((0, 0), "closed", "forward"), {"c": 1.0})  # no known event is closed
    assert decision.selected == "c" and decision.proposal is not None
    assert [v.context for v in decision.proposal.votes] == ["(normal)"] and decision.action == "forward"
    keeping = ContextController({"c": behaviour}, normal=normal, kept=(-1,))  # the default: the gripper changes
    decision = keeping.step(Event((0, 0), "closed", "forward"), {"c": 1.0})
    assert decision.proposal is not None and [v.context for v in decision.proposal.votes] == ["c"]
