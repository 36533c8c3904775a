"""Fuzzy matching for PSL (semnet_cli.lowlevel.fuzzy): hand-computed memberships and
selections, the limit of zero tolerance (crisp PSL's predictions), and the network file."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import ONTOLOGY as ONTOLOGY_PATH
from conftest import assert_one_line_error
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.coding import PERCEPT_CODING
from semnet_cli.lowlevel.events import Event
from semnet_cli.lowlevel.fuzzy import FuzzyMatcher, FuzzyPSL, tolerances_for, triangular
from semnet_cli.lowlevel.model import LowLevelModel, LowLevelSettings
from semnet_cli.lowlevel.psl import PSL


def ev(a: int, b: int, action: str = "forward", gripper: str = "open") -> Event:
    return Event((a, b), gripper, action)


def test_triangular_membership_by_hand() -> None:
    delta = np.array([0, 1, 2, 3, -1, 1])
    width = np.array([2.0, 2.0, 2.0, 2.0, 4.0, 0.0])
    assert triangular(delta, width).tolist() == [1.0, 0.5, 0.0, 0.0, 0.75, 0.0]


def test_membership_is_the_least_dimension_and_crisp_on_action_gripper_and_zero() -> None:
    known = [ev(3, 3), ev(4, 3), ev(4, 5), ev(3, 3, "left"), ev(3, 3, gripper="closed"), ev(0, 3)]
    model = PSL().fit([known])
    matcher = FuzzyMatcher(model.fitted_library(), (2.0, 4.0))
    mu = matcher.membership(ev(3, 3))
    # (4,3): dimension 0 one bin of 2 -> 0.5; (4,5): min(0.5, 1 - 2/4) = 0.5; other action,
    # other gripper: 0; (0,3): value 0 (nothing seen) is crisp -> 0
    assert mu.tolist() == [1.0, 0.5, 0.5, 0.0, 0.0, 0.0]
    assert matcher.membership(ev(2, 4)).tolist()[:3] == [0.5, 0.0, 0.0]  # (3,3): min(0.5, 0.75)


def test_fuzzy_matches_a_history_crisp_psl_has_never_seen() -> None:
    demo = [ev(2, 3), ev(3, 3, "left"), ev(2, 3), ev(3, 3, "left")]
    crisp = PSL().fit([demo])
    fuzzy = FuzzyPSL.reading(crisp, (2.0, 2.0))
    unseen = ev(2, 4)  # one bin from (2, 3) in dimension 1
    assert crisp.predict([unseen]) is None
    assert fuzzy.predict([unseen]) == ev(3, 3, "left")
    chosen = fuzzy.select([unseen])
    assert chosen is not None and chosen.context == (ev(2, 3),)


def test_power_prefers_the_closer_context_of_the_deepest_length() -> None:
    """At tolerance 4, (2,3) and (2,5) are each other's m = 0.5 (power 0.25 against 1 for
    the exact one); (2,4) is one bin from both (m = 0.75 each): the older hypothesis."""
    demo_a = [ev(2, 3), ev(1, 1, "right")]
    demo_b = [ev(2, 5), ev(1, 1, "left")]
    fuzzy = FuzzyPSL.reading(PSL().fit([demo_a, demo_b]), (4.0, 4.0))
    assert fuzzy.predict([ev(2, 3)]) == ev(1, 1, "right")
    assert fuzzy.predict([ev(2, 5)]) == ev(1, 1, "left")
    assert fuzzy.predict([ev(2, 4)]) == ev(1, 1, "right")


def test_a_near_longer_context_beats_a_shorter_exact_one_only_when_its_reach_is_larger() -> None:
    """Reach m² · length: (a, b) matched at m = 0.75 from (1, 2) reaches 0.5625 · 2 = 1.125 > 1,
    (b) exact; at m = 0.5 (tolerance 2) it reaches 0.5 < 1 and the exact (b) is selected."""
    a, b, c = ev(1, 1), ev(2, 2), ev(5, 5)
    left, right = ev(3, 3, "left"), ev(4, 4, "right")
    crisp = PSL().fit([[a, b, left], [c, b, right], [a, b, left], [c, b, right]])
    # by hand: (b) => left [1/3], (b) => right [1/2], (a, b) => left [1/1], (c, b) => right [1/1]
    assert {(h.context, h.target): (h.hits, h.misses) for h in crisp.hypotheses()}[((b,), left)] == (1, 2)
    history = [ev(1, 2), b]  # (1, 2) is unseen: crisp matches only (b), whose best is right
    assert crisp.predict(history) == right
    assert FuzzyPSL.reading(crisp, (2.0, 2.0)).predict(history) == right
    wide = FuzzyPSL.reading(crisp, (4.0, 4.0))
    assert wide.predict(history) == left
    chosen = wide.select(history)
    assert chosen is not None and chosen.context == (a, b)


events_strategy = st.lists(
    st.builds(
        Event,
        st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(-1, 2)),
        st.sampled_from(("open", "closed")),
        st.sampled_from(("forward", "left", "stop")),
    ),
    min_size=1,
    max_size=30,
)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(events_strategy, min_size=1, max_size=3),
    events_strategy,
    st.integers(1, 4),
    st.tuples(*(st.floats(0.0, 1.0) for _ in range(3))),
)
def test_fuzzy_gives_crisp_predictions_as_tolerances_go_to_zero(
    demos: list[list[Event]], test: list[Event], max_length: int, tolerances: tuple[float, float, float]
) -> None:
    """At tolerances <= 1 bin every membership of integer bins is 0 or 1: fuzzy PSL then
    predicts (and selects) exactly as crisp PSL, on seen and unseen histories alike."""
    crisp = PSL(max_length=max_length).fit(demos)
    for fuzzy in (
        FuzzyPSL.reading(crisp, tolerances),
        FuzzyPSL(max_length=max_length, tolerances=tolerances).fit(demos),
    ):
        assert fuzzy.predict_sequence(test) == crisp.predict_sequence(test)
        for end in range(1, len(test) + 1):
            assert fuzzy.select(test[:end]) == crisp.select(test[:end])
    trained = FuzzyPSL(max_length=max_length, tolerances=tolerances).fit(demos)
    assert psl_format.dumps(trained) == psl_format.dumps(crisp)  # the same library, hypothesis for hypothesis


def test_tolerances_by_name_and_bad_names() -> None:
    assert tolerances_for(("front", "nearest", "gap"), {"gap": 1.5}) == (0.0, 0.0, 1.5)
    with pytest.raises(ValueError, match="no percept named bearing"):
        tolerances_for(("front", "gap"), {"bearing": 1.0})
    with pytest.raises(ValueError, match="tolerance of gap"):
        tolerances_for(("gap",), {"gap": -1.0})


def _model(settings: LowLevelSettings) -> LowLevelModel:
    demo = [Event((1, 2, 0, 3, 1), "open", "forward"), Event((2, 2, 0, 3, 1), "open", "left")] * 3
    return LowLevelModel.fit(settings, {"task": [demo]})


def test_crisp_block_keeps_its_keys_and_fuzzy_is_stored_and_read_back() -> None:
    coding = PERCEPT_CODING
    crisp = _model(LowLevelSettings(coding)).to_dict()
    assert "matching" not in crisp["low_level"] and "tolerances" not in crisp["low_level"]
    fuzzy_settings = LowLevelSettings(coding, matching="fuzzy", tolerances=(("front", 2.0), ("gap", 1.5)))
    stored = _model(fuzzy_settings).to_dict()
    assert stored["low_level"]["matching"] == "fuzzy"
    assert stored["low_level"]["tolerances"] == {"front": 2.0, "gap": 1.5}
    back = LowLevelModel.from_dict(stored, 10.0)
    assert back.settings == fuzzy_settings
    library = back.controller().libraries["task"]
    assert isinstance(library, FuzzyPSL)
    assert library.tolerances == (2.0, 0.0, 0.0, 1.5, 0.0)
    assert not isinstance(LowLevelModel.from_dict(crisp, 10.0).controller().libraries["task"], FuzzyPSL)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"matching": "blurry"}, "matching must be one of crisp, fuzzy"),
        ({"tolerances": {"bearing": 1.0}}, "no percept named bearing"),
        ({"tolerances": [1.0]}, "tolerances must be a mapping"),
        ({"matching": "fuzzy", "tolerances": {"front": "wide"}}, "tolerance of front"),
    ],
)
def test_bad_matching_in_a_network_file_is_one_line_error(change: dict, message: str) -> None:
    stored = _model(LowLevelSettings(PERCEPT_CODING)).to_dict()
    stored["low_level"].update(change)
    with pytest.raises(SemnetError, match=message):
        LowLevelModel.from_dict(stored, 10.0)


def test_learn_stores_fuzzy_matching_and_crisp_files_stay_the_same(steady_workflow, semnet, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """``learn --psl-matching fuzzy`` writes matching and tolerances into low_level (the
    libraries as crisp's); the default writes the same bytes as the workflow's network."""
    w = steady_workflow
    base = ("learn", "--ontology", ONTOLOGY_PATH, "--history", w.history, "--demo", w.demo)
    crisp = tmp_path / "crisp.yaml"
    semnet(*base, "--out", crisp, check=True)
    assert crisp.read_bytes() == w.network.read_bytes()
    fuzzy = tmp_path / "fuzzy.yaml"
    semnet(*base, "--out", fuzzy, "--psl-matching", "fuzzy", "--psl-tolerance", "front=1.5", check=True)
    crisp_blocks = yaml.safe_load(crisp.read_text())
    blocks = yaml.safe_load(fuzzy.read_text())
    assert blocks["low_level"]["matching"] == "fuzzy"
    assert blocks["low_level"]["tolerances"] == {"front": 1.5}
    settings_only = ("matching", "tolerances", "normal")
    assert {k: v for k, v in blocks["low_level"].items() if k not in settings_only} == {
        k: v for k, v in crisp_blocks["low_level"].items() if k not in settings_only
    }
    # adding a context without the option keeps the network's matching
    semnet(*base, "--out", fuzzy, check=True)
    assert yaml.safe_load(fuzzy.read_text())["low_level"]["tolerances"] == {"front": 1.5}


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        (("--psl-matching", "blurry"), "--psl-matching must be one of crisp, fuzzy"),
        (("--psl-matching", "fuzzy", "--psl-tolerance", "bearing=1"), "no percept named bearing"),
        (("--psl-matching", "fuzzy", "--psl-tolerance", "front"), "NAME=BINS"),
        (("--psl-tolerance", "front=1"), "--psl-tolerance needs --psl-matching fuzzy"),
    ],
)
def test_learn_refuses_a_bad_matching_before_writing(steady_workflow, semnet, tmp_path, options, fragment) -> None:  # type: ignore[no-untyped-def]
    w = steady_workflow
    out = tmp_path / "n.yaml"
    proc = semnet(
        "learn", "--ontology", ONTOLOGY_PATH, "--history", w.history, "--demo", w.demo, "--out", out, *options
    )
    assert_one_line_error(proc, fragment)
    assert not out.exists()


def test_bad_tolerances_are_refused_by_fit() -> None:
    with pytest.raises(ValueError, match="tolerances must be numbers of bins >= 0"):
        FuzzyPSL(tolerances=(1.0, -0.5)).fit([[ev(1, 1), ev(2, 2)]])


def test_fuzzy_training_generalises_a_near_event_by_hand() -> None:
    """Trained fuzzily, (2,4) after (2,3)'s demonstration is read as (2,3): the selected
    (2,3) => left predicts it (m = 0.5) and scores a hit, so no hypothesis is added;
    crisp PSL adds (2,4) => left."""
    demos = [[ev(2, 3), ev(3, 3, "left")], [ev(2, 4), ev(3, 3, "left")]]
    fuzzy = FuzzyPSL(tolerances=(2.0, 2.0)).fit(demos)
    crisp = PSL().fit(demos)
    assert [(h.context, h.hits, h.misses) for h in fuzzy.hypotheses()] == [((ev(2, 3),), 2, 0)]
    assert len(crisp.hypotheses()) == 2


@settings(max_examples=60, deadline=None)
@given(events_strategy, st.integers(1, 4), st.integers(1, 9))
def test_fuzzy_training_streamed_in_blocks_is_training_at_once(
    events: list[Event], max_length: int, block: int
) -> None:
    """partial_fit trains block by block with the last max_length events before each:
    the library is the same as from one block (PSL's streaming, docs/performance.md)."""
    whole = FuzzyPSL(max_length=max_length, tolerances=(2.0, 2.0, 3.0)).fit([events])
    streamed = FuzzyPSL(max_length=max_length, tolerances=(2.0, 2.0, 3.0))
    streamed.BLOCK = block
    streamed.fit([iter(events)])
    assert psl_format.dumps(streamed) == psl_format.dumps(whole)
