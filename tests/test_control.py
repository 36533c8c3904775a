"""Context bias and behaviour recognition (semnet_cli/lowlevel/control.py)."""

from __future__ import annotations

import pytest

from semnet_cli.lowlevel.control import BehaviourRecognizer, ContextController, propose_action
from semnet_cli.lowlevel.events import Event
from semnet_cli.lowlevel.psl import PSL

NEAR, FAR = (0, 0), (3, 3)


def ev(sectors: tuple[int, int], action: str) -> Event:
    return Event(sectors, "open", action)


# Two behaviours that see the same obstacle but answer it differently.
AVOID_LEFT = [ev(FAR, "forward"), ev(NEAR, "left"), ev(FAR, "forward"), ev(NEAR, "left")] * 3
AVOID_RIGHT = [ev(FAR, "forward"), ev(NEAR, "right"), ev(FAR, "forward"), ev(NEAR, "right")] * 3


@pytest.fixture
def libraries() -> dict[str, PSL]:
    return {"go_left": PSL().fit([AVOID_LEFT]), "go_right": PSL().fit([AVOID_RIGHT])}


def test_a_single_candidate_alone_proposes(libraries: dict[str, PSL]) -> None:
    history = [ev(NEAR, "left"), ev(FAR, "forward")]
    for name, action in (("go_left", "left"), ("go_right", "right")):
        proposal = propose_action(libraries, {name: 0.7}, history)
        assert proposal.action == action
        assert proposal.context == name
        assert [v.context for v in proposal.votes] == [name]  # the other library is inhibited
        assert not proposal.fallback


def test_several_candidates_vote_by_activation_times_confidence(libraries: dict[str, PSL]) -> None:
    history = [ev(FAR, "forward")]
    assert propose_action(libraries, {"go_left": 0.7, "go_right": 0.6}, history).action == "left"
    proposal = propose_action(libraries, {"go_left": 0.6, "go_right": 0.7}, history)
    assert proposal.action == "right"
    assert proposal.scores == pytest.approx({"left": 0.6, "right": 0.7})  # both hypotheses 1/1


def test_votes_for_one_action_add_up(libraries: dict[str, PSL]) -> None:
    libraries = dict(libraries, also_right=PSL().fit([AVOID_RIGHT]))
    proposal = propose_action(libraries, {"go_left": 0.7, "go_right": 0.4, "also_right": 0.4}, [ev(FAR, "forward")])
    assert proposal.action == "right"
    assert proposal.scores["right"] == pytest.approx(0.8)


def test_confidence_weighs_in() -> None:
    # "unsure" saw its obstacle answered left, right, left: left=>1/2 (miss on the second
    # demonstration), right=>1/2 (selected as new on the third, missed); the tie goes to
    # the older, left
    demos = [[ev(FAR, "forward"), ev(NEAR, turn)] for turn in ("left", "right", "left")]
    unsure = PSL().fit(demos)
    chosen = unsure.select([ev(FAR, "forward")])
    assert chosen is not None and (chosen.target.action, chosen.confidence) == ("left", 0.5)
    sure = PSL().fit([AVOID_RIGHT])
    proposal = propose_action({"unsure": unsure, "sure": sure}, {"unsure": 1.0, "sure": 0.6}, [ev(FAR, "forward")])
    assert proposal.scores == pytest.approx({"left": 0.5, "right": 0.6})
    assert proposal.action == "right"


def test_nothing_matching_falls_back_to_stop(libraries: dict[str, PSL]) -> None:
    proposal = propose_action(libraries, {"go_left": 1.0}, [ev((1, 1), "forward")])
    assert (proposal.action, proposal.fallback, proposal.context) == ("stop", True, None)
    assert propose_action(libraries, {}, [ev(FAR, "forward")]).fallback
    assert propose_action(libraries, {"unknown": 1.0}, [ev(FAR, "forward")]).fallback


def test_recognition_score_is_an_exponentially_weighted_hit_rate() -> None:
    model = PSL().fit(["ABABAB"])
    recognizer = BehaviourRecognizer({"ab": model}, half_life=1.0)  # each older sample counts half
    # predictions: none, then B (hit), A (C came: miss), none after C (miss), B (hit)
    hits = [0, 1, 0, 0, 1]
    for event in "ABCAB":
        recognizer.observe(event)
    num = sum(h * 0.5 ** (len(hits) - 1 - i) for i, h in enumerate(hits))
    den = sum(0.5 ** (len(hits) - 1 - i) for i in range(len(hits)))
    assert recognizer.scores["ab"] == pytest.approx(num / den)
    assert recognizer.prediction("ab") == "A"


def test_recognition_picks_the_library_that_predicts_the_running_behaviour(libraries: dict[str, PSL]) -> None:
    recognizer = BehaviourRecognizer(libraries, half_life=5.0)
    for event in AVOID_RIGHT[:6]:
        recognizer.observe(event)
    scores = recognizer.scores
    assert scores["go_right"] > scores["go_left"]
    assert recognizer.recognise({"go_left": 0.9, "go_right": 0.6}) == "go_right"
    assert recognizer.recognise(["go_left"]) == "go_left"  # only candidates are considered
    assert recognizer.recognise([]) is None
    recognizer.reset()
    assert recognizer.scores == {"go_left": 0.0, "go_right": 0.0}
    # equal scores: the larger activation, then the name
    assert recognizer.recognise({"go_left": 0.6, "go_right": 0.9}) == "go_right"
    assert recognizer.recognise(["go_right", "go_left"]) == "go_left"


def test_controller_recognises_then_lets_the_recognised_library_act(libraries: dict[str, PSL]) -> None:
    controller = ContextController(libraries, half_life=5.0)
    decisions = [controller.step(e, {"go_left": 0.9, "go_right": 0.7}) for e in AVOID_RIGHT[:7]]
    last = decisions[-1]
    assert last.selected == "go_right"  # though go_left is more activated
    assert last.action == "right"  # after (FAR, forward) go_right turns right
    assert last.recognition["go_right"] > last.recognition["go_left"]
    assert [v.context for v in last.proposal.votes] == ["go_right"]


def test_weighted_arbitration_lets_all_candidates_vote(libraries: dict[str, PSL]) -> None:
    controller = ContextController(libraries, half_life=5.0, arbitration="weighted")
    for e in AVOID_RIGHT[:7]:
        decision = controller.step(e, {"go_left": 0.9, "go_right": 0.7})
    assert decision.selected == "go_right"
    assert decision.action == "left"  # the more activated context's library outvotes
    assert {v.context for v in decision.proposal.votes} == {"go_left", "go_right"}


def test_controller_without_candidates_stops(libraries: dict[str, PSL]) -> None:
    decision = ContextController(libraries).step(ev(FAR, "forward"), {})
    assert (decision.selected, decision.action, decision.fallback) == (None, "stop", True)
    with pytest.raises(ValueError):
        ContextController(libraries, arbitration="vote")
    with pytest.raises(ValueError):
        BehaviourRecognizer(libraries, half_life=0)


def test_nearest_policy_keeps_an_unseen_state_from_stopping_the_robot(libraries: dict[str, PSL]) -> None:
    almost_far = ev((3, 2), "forward")  # one bin off anything go_right saw
    stopping = ContextController(libraries, unknown="stop")
    nearest = ContextController(libraries, unknown="nearest")
    for controller in (stopping, nearest):
        controller.step(ev(NEAR, "right"), {"go_right": 1.0})
    assert stopping.step(almost_far, {"go_right": 1.0}).action == "stop"
    decision = nearest.step(almost_far, {"go_right": 1.0})
    assert (decision.action, decision.fallback) == ("right", False)
    # recognition still scores against what really came: go_right predicted (3, 3), not
    # (3, 2), so both samples so far are misses (the first had no prediction at all)
    assert nearest.recognizer.scores["go_right"] == 0.0
    assert nearest.recognizer.prediction("go_right") == ev(NEAR, "right")
    with pytest.raises(ValueError):
        ContextController(libraries, unknown="guess")


def test_low_level_model_trains_one_library_per_context_and_round_trips() -> None:
    import json

    from semnet_cli.errors import SemnetError
    from semnet_cli.lowlevel.coding import EventCoding
    from semnet_cli.lowlevel.model import LowLevelModel, LowLevelSettings

    coding = EventCoding(n_sectors=2)
    settings = LowLevelSettings(coding, unknown="nearest")
    model = LowLevelModel.fit(settings, {"go_right": [AVOID_RIGHT], "go_left": [AVOID_LEFT, AVOID_LEFT]})
    assert sorted(model.libraries) == ["go_left", "go_right"] and model.normal is None
    assert model.libraries["go_left"].psl.predict_action([ev(FAR, "forward")]) == "left"
    assert model.libraries["go_left"].events == 2 * len(AVOID_LEFT)
    data = json.loads(json.dumps(model.to_dict()))
    assert set(data) == {"low_level", "psl"} and "normal" not in data["low_level"]
    assert set(data["psl"]["go_left"]) == {"library", "baselines", "events", "hypotheses"}
    again = LowLevelModel.from_dict(data, activation_rate=1.0)
    assert again.to_dict() == model.to_dict()
    assert (again.coding, again.settings.unknown, again.settings.arbitration) == (coding, "nearest", "recognised")
    assert again.controller().step(ev(NEAR, "left"), {"go_left": 1.0}).action == "forward"
    with_normal = LowLevelModel.fit(settings, {}, [AVOID_RIGHT])
    assert with_normal.to_dict()["low_level"]["normal"]["hypotheses"] == with_normal.normal.psl.size > 0
    data["low_level"]["version"] = 99
    with pytest.raises(SemnetError, match="newer"):
        LowLevelModel.from_dict(data, 1.0, source="net.yaml")
    data["low_level"]["version"] = 1
    data["psl"]["go_left"]["library"]["version"] = 99
    with pytest.raises(SemnetError, match="newer"):
        LowLevelModel.from_dict(data, 1.0, source="net.yaml")


def test_low_level_settings_of_an_older_block_and_the_one_unknown_default() -> None:
    from semnet_cli.errors import SemnetError
    from semnet_cli.lowlevel.coding import EventCoding
    from semnet_cli.lowlevel.control import DEFAULT_UNKNOWN, BehaviourRecognizer
    from semnet_cli.lowlevel.model import LowLevelSettings

    coding = EventCoding(n_sectors=2)
    new = LowLevelSettings(coding)
    assert (new.rate, new.events, new.unknown, new.attend) == (10.0, "changes", DEFAULT_UNKNOWN, True)
    old = LowLevelSettings.from_dict({"coding": coding.to_dict(), "max_length": 4}, activation_rate=2.0)
    assert (old.rate, old.events, old.unknown, old.attend, old.max_length) == (
        2.0,
        "samples",
        DEFAULT_UNKNOWN,
        False,
        4,
    )
    assert LowLevelSettings.from_dict(new.to_dict(), 1.0) == new
    assert ContextController({}).recognizer.unknown == BehaviourRecognizer({}).unknown == DEFAULT_UNKNOWN
    for bad, message in (
        ({"unknown": "guess"}, "unknown must be one of"),
        ({"events": "all"}, "events must be one of"),
        ({"rate": 0}, "rate must be a positive number"),
        ({"attend": "yes"}, "attend must be true or false"),
        ({"colour": "red"}, "unknown key"),
    ):
        with pytest.raises(SemnetError, match=message):
            LowLevelSettings.from_dict({**new.to_dict(), **bad}, 1.0, source="net.yaml")


def test_action_accuracy_scores_each_proposal_against_the_next_command() -> None:
    from semnet_cli.lowlevel.baselines import Baselines
    from semnet_cli.lowlevel.evaluation import ActionAccuracy

    train = [ev(FAR, "forward"), ev(FAR, "forward"), ev(NEAR, "left"), ev(FAR, "forward")]
    baselines = Baselines.fit([train])  # most frequent: forward; Markov: FAR,forward -> forward, NEAR,left -> forward
    tracker = ActionAccuracy()
    log = [ev(FAR, "forward"), ev(NEAR, "left"), ev(NEAR, "left"), ev(FAR, "forward")]
    proposals = ["left", "left", "forward", "stop"]  # the last one is never scored
    for event, proposed in zip(log, proposals):
        tracker.observe(event, proposed, baselines)
    summary = tracker.summary()
    assert summary["predictions"] == 3
    assert summary["psl"] == pytest.approx(3 / 3)
    assert summary["most_frequent"] == pytest.approx(1 / 3)
    assert summary["markov_event"] == pytest.approx(1 / 3)  # FAR->forward (miss), NEAR->forward (miss), (hit)
    # on the action alone: forward was followed once by forward, once by left (tie: first seen) -> forward
    assert summary["markov_action"] == pytest.approx(1 / 3)
    assert ActionAccuracy().summary()["psl"] is None  # nothing scored yet
    # no context in control (no baselines): nothing is predicted for the next sample
    tracker = ActionAccuracy()
    tracker.observe(log[0], "left", None)
    tracker.observe(log[1], "left", baselines)
    assert tracker.summary()["predictions"] == 0


def held(sectors: tuple[int, int], action: str) -> Event:
    return Event(sectors, "closed", action)


# Two behaviours that grasp at the same obstacle, then carry the object away differently.
CARRY_LEFT = [ev(FAR, "forward"), ev(NEAR, "grasp"), held(NEAR, "left"), held(FAR, "left")] * 2
CARRY_RIGHT = [ev(FAR, "forward"), ev(NEAR, "grasp"), held(NEAR, "right"), held(FAR, "right")] * 2


def test_recognition_prefers_a_context_whose_ratio_is_far_higher(libraries: dict[str, PSL]) -> None:
    recognizer = BehaviourRecognizer(libraries, half_life=5.0, dominance=1.5)
    for event in AVOID_RIGHT[:7]:
        recognizer.observe(event)
    assert recognizer.recognise({"go_left": 0.9, "go_right": 0.7}) == "go_right"  # 0.9 < 1.5 x 0.7: PSL decides
    assert recognizer.recognise({"go_left": 1.0, "go_right": 0.6}) == "go_left"  # far higher: the ratio decides
    assert BehaviourRecognizer(libraries, half_life=5.0).recognise({"go_left": 1.0, "go_right": 0.6}) == "go_left"
    with pytest.raises(ValueError, match="dominance"):
        BehaviourRecognizer(libraries, dominance=0.5)


def test_a_behaviour_that_grasped_keeps_control_until_it_releases() -> None:
    libraries = {"left": PSL().fit([CARRY_LEFT]), "right": PSL().fit([CARRY_RIGHT])}
    controller = ContextController(libraries, half_life=2.0, hold_grace=3)
    both = {"left": 0.8, "right": 0.7}
    for event in (ev(FAR, "forward"), ev(NEAR, "grasp")):
        assert controller.step(event, {"left": 0.8}).selected == "left"
    # the events now are the right behaviour's: without the hold it would be recognised
    free = ContextController(libraries, half_life=2.0, hold_grace=None)
    for event in (ev(FAR, "forward"), ev(NEAR, "grasp")):
        free.step(event, {"left": 0.8})
    for event in (held(NEAR, "right"), held(FAR, "right"), held(NEAR, "right")):
        assert free.step(event, both).selected == "right"
        decision = controller.step(event, both)
        assert decision.selected == "left" and decision.action != "right"  # the left library proposes
    assert controller.hold.holder == "left"
    # below threshold for up to hold_grace events it still holds; then it lets go
    for _ in range(3):
        assert controller.step(held(FAR, "right"), {"right": 0.7}).selected == "left"
    assert controller.step(held(NEAR, "right"), {"right": 0.7}).selected == "right"
    assert controller.hold.holder is None


def test_a_far_stronger_context_takes_over_and_opening_the_gripper_ends_the_hold() -> None:
    libraries = {"left": PSL().fit([CARRY_LEFT]), "right": PSL().fit([CARRY_RIGHT])}
    controller = ContextController(libraries, half_life=2.0)
    for event in (ev(FAR, "forward"), ev(NEAR, "grasp"), held(NEAR, "left")):
        controller.step(event, {"left": 0.6})
    assert controller.hold.holder == "left"
    assert controller.step(held(FAR, "left"), {"left": 0.6, "right": 0.85}).selected == "left"  # < 1.5 x 0.6
    decision = controller.step(held(NEAR, "left"), {"left": 0.6, "right": 0.95})  # >= 1.5 x 0.6: the hold ends
    assert controller.hold.holder is None and decision.selected == "left"  # recognition decides: left predicts
    again = ContextController(libraries, half_life=2.0)
    for event in (ev(FAR, "forward"), ev(NEAR, "grasp"), held(NEAR, "left"), ev(NEAR, "release")):
        again.step(event, {"left": 0.6})
    assert again.hold.holder is None
    assert again.step(ev(FAR, "forward"), {"left": 0.6, "right": 0.6}).selected in ("left", "right")
