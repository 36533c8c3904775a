"""Predictive Sequence Learning (semnet_cli/lowlevel/: psl, psl_format, baselines, evaluation): docs/model.md §7's
semantics, by hand and by property."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.baselines import Baselines, MarkovAction, MostFrequentAction
from semnet_cli.lowlevel.evaluation import action_accuracy, evaluate_actions, psl_actions
from semnet_cli.lowlevel.events import Event
from semnet_cli.lowlevel.psl import PSL

ROOT = Path(__file__).resolve().parent.parent


def table(model: PSL) -> dict[tuple[str, str], tuple[int, int]]:
    """The library as {(context joined, target): (hits, misses)}, for hand-checked asserts."""
    return {("".join(map(str, h.context)), str(h.target)): (h.hits, h.misses) for h in model.hypotheses()}


# --------------------------------------------------------------- docs/model.md §7's example


def test_abcc_library_checked_by_hand() -> None:
    """ABCCABCCA, step by step (selected hypothesis scored; ties go to the older one):

    t0 A->B: nothing matches, add A=>B.  t1 B->C: add B=>C.  t2 C->C: add C=>C.
    t3 C->A: C=>C selected, miss; no matching hypothesis targets A: add C=>A.
    t4, t5: A=>B, B=>C hit.  t6 C->C: C=>A (1/1) beats C=>C (1/2), miss; h_c = C=>C,
    extended: add (B,C)=>C.  t7 C->A: C=>C and C=>A both 1/2: the older C=>C, miss;
    h_c = C=>A, extended: add (C,C)=>A.
    """
    model = PSL(max_length=4).fit(["ABCCABCCA"])
    assert table(model) == {
        ("A", "B"): (2, 0),
        ("B", "C"): (2, 0),
        ("C", "C"): (1, 2),
        ("C", "A"): (1, 1),
        ("BC", "C"): (1, 0),
        ("CC", "A"): (1, 0),
    }
    assert model.size == 6


def test_abcc_learns_the_spec_hypotheses_and_regenerates_from_a() -> None:
    model = PSL().fit(["ABCC" * 6])
    hyps = table(model)
    assert ("BC", "C") in hyps and ("CC", "A") in hyps
    assert hyps[("BC", "C")][1] == 0 and hyps[("CC", "A")][1] == 0  # they never miss
    assert "".join(model.generate("A", 23)) == "ABCC" * 6


@pytest.mark.parametrize("seed", range(12))
def test_abcc_regenerates_whatever_the_tie_break_seed(seed: int) -> None:
    model = PSL(seed=seed).fit(["ABCC" * 6])
    assert "".join(model.generate("A", 23)) == "ABCC" * 6


def test_the_seed_decides_ties() -> None:
    libraries = {json.dumps(psl_format.to_dict(PSL(seed=s).fit(["ABCC" * 6]))["hypotheses"]) for s in range(12)}
    assert len(libraries) > 1  # the t7 tie of the ABCC example goes both ways over seeds


# --------------------------------------------------------------- small libraries by hand


def test_conflicting_demonstrations_and_the_sequence_start() -> None:
    """AB, then AC, then AB (three demonstrations):

    AC: A=>B selected, miss, no h_c: add A=>C.  AB: A=>C (1/1) selected, miss; h_c = A=>B
    but extending it would reach before the demonstration's start: nothing is added.
    """
    model = PSL(max_length=3).fit(["AB", "AC", "AB"])
    assert table(model) == {("A", "B"): (1, 1), ("A", "C"): (1, 1)}
    assert model.predict("A") == "B"  # tie: the older hypothesis
    assert model.predict("XA") == "B"  # an unknown event further back is simply not matched


def test_history_never_runs_across_demonstrations() -> None:
    model = PSL().fit(["AB", "CD"])
    assert table(model) == {("A", "B"): (1, 0), ("C", "D"): (1, 0)}
    assert model.predict("B") is None


def test_max_length_one_is_a_confidence_ranked_transition_table() -> None:
    model = PSL(max_length=1).fit(["ABCCABCCA"])
    assert table(model) == {("A", "B"): (2, 0), ("B", "C"): (2, 0), ("C", "C"): (1, 2), ("C", "A"): (1, 1)}
    assert model.predict("ABC") == "A"  # C=>A 1/2 beats C=>C 1/3


def test_longest_match_beats_a_more_confident_shorter_one() -> None:
    model = PSL().fit(["ABCCABCCA"])
    chosen = model.select("ABC")
    assert chosen is not None
    assert (chosen.context, chosen.target, chosen.confidence) == (("B", "C"), "C", 1.0)
    chosen = model.select("C")  # only one event of history: the best one-event hypothesis
    assert chosen is not None and chosen.context == ("C",) and chosen.target == "A"


def test_unmatched_history_falls_back_to_stop() -> None:
    model = PSL().fit(["ABC"])
    assert model.predict("Z") is None
    assert model.predict([]) is None
    assert model.predict_action("Z") == "stop"
    assert PSL(fallback_action="halt").fit(["AB"]).predict_action("Q") == "halt"


def test_predict_action_is_the_motor_part_of_the_predicted_event() -> None:
    a = Event((3, 3), "open", "forward")
    b = Event((1, 3), "open", "left")
    model = PSL().fit([[a, a, b, a, a, b]])
    assert model.predict([a, b]) == a
    assert model.predict_action([a, b]) == "forward"
    assert model.predict_action([b, a]) == "forward"


def test_unfitted_model_says_so() -> None:
    with pytest.raises(RuntimeError, match="not fitted"):
        PSL().predict("A")
    assert PSL().size == 0


@pytest.mark.parametrize("kwargs", [{"max_length": 0}, {"max_length": 2.5}, {"seed": "one"}, {"seed": True}])
def test_bad_parameters_are_refused_by_fit(kwargs: dict) -> None:
    model = PSL(**kwargs)  # __init__ only stores the parameters
    assert model.get_params() == {**PSL().get_params(), **kwargs}
    name = next(iter(kwargs))
    with pytest.raises(ValueError, match=name):
        model.fit(["AB"])
    with pytest.raises(ValueError, match=name):
        model.partial_fit("AB")


def test_params_are_read_and_set_like_a_scikit_learn_estimator() -> None:
    model = PSL()
    assert model.get_params() == {"max_length": 10, "seed": None, "fallback_action": "stop"}
    assert model.set_params(max_length=2, seed=3) is model
    assert model.get_params() == {"max_length": 2, "seed": 3, "fallback_action": "stop"}
    assert not hasattr(model, "library_")  # nothing is learned before fit
    assert model.fit(["ABCCABCC"]).size > 0 and hasattr(model, "library_")
    assert all(h.length <= 2 for h in model.hypotheses())
    with pytest.raises(ValueError, match="no parameter 'depth'"):
        model.set_params(depth=3)


def test_partial_fit_continues_where_fit_left_off() -> None:
    one = PSL().fit(["ABCAB", "CABBA"])
    two = PSL().partial_fit("ABCAB").partial_fit("CABBA")
    assert psl_format.dumps(one) == psl_format.dumps(two)
    refit = PSL().fit(["ABCAB", "CABBA"]).fit(["XY"])
    assert table(refit) == {("X", "Y"): (1, 0)}  # fit starts afresh


def test_predict_sequence_matches_predict_on_every_prefix() -> None:
    model = PSL(max_length=3).fit(["ABCCABDCCA", "CCABAB"])
    query = "ABCCZABDCCAB"
    assert model.predict_sequence(query) == [model.predict(query[: t + 1]) for t in range(len(query))]


# --------------------------------------------------------------- an independent oracle


def oracle_fit(sequences: list[str], max_length: int) -> dict[tuple[str, str], list[int]]:
    """docs/model.md §7 written the slow, obvious way: a flat dict of hypotheses, every
    context tested against the history directly. Values are [hits, misses, serial]."""
    lib: dict[tuple[str, str], list[int]] = {}
    serial = 0
    for seq in sequences:
        for t in range(len(seq) - 1):
            matching = [(ctx, tgt) for (ctx, tgt) in lib if len(ctx) <= t + 1 and seq[t + 1 - len(ctx) : t + 1] == ctx]
            target = seq[t + 1]
            if not matching:
                lib[(seq[t], target)] = [1, 0, serial]
                serial += 1
                continue
            longest = max(len(ctx) for ctx, _ in matching)
            top = [h for h in matching if len(h[0]) == longest]

            def key(h: tuple[str, str]) -> tuple[float, int, int]:
                hits, misses, s = lib[h]
                return (hits / (hits + misses), hits, -s)

            chosen = max(top, key=key)
            if chosen[1] == target:
                lib[chosen][0] += 1
                continue
            lib[chosen][1] += 1
            correct = [h for h in matching if h[1] == target]
            if not correct:
                lib[(seq[t], target)] = [1, 0, serial]
                serial += 1
                continue
            h_c = max(correct, key=lambda h: len(h[0]))
            k = len(h_c[0])
            if k < max_length and t - k >= 0:
                lib[(seq[t - k : t + 1], target)] = [1, 0, serial]
                serial += 1
    return lib


@settings(max_examples=150, deadline=None)
@given(
    sequences=st.lists(st.text(alphabet="ABCD", max_size=40), min_size=1, max_size=4),
    max_length=st.integers(min_value=1, max_value=6),
)
def test_trie_implementation_agrees_with_the_obvious_one(sequences: list[str], max_length: int) -> None:
    model = PSL(max_length=max_length).fit(sequences)
    expected = {(ctx, tgt): (h, m) for (ctx, tgt), (h, m, _s) in oracle_fit(sequences, max_length).items()}
    assert table(model) == expected
    assert model.size == len(expected)
    assert all(len(h.context) <= max_length for h in model.hypotheses())


# --------------------------------------------------------------- properties


def determining_window(word: list[int]) -> int | None:
    """The smallest k such that all cyclic windows of length k of ``word`` differ, if any."""
    p = len(word)
    for k in range(1, p + 1):
        if len({tuple(word[(i + j) % p] for j in range(k)) for i in range(p)}) == p:
            return k
    return None


@settings(max_examples=200, deadline=None)
@given(word=st.lists(st.integers(min_value=0, max_value=3), min_size=2, max_size=12), extra=st.integers(0, 3))
def test_periodic_sequence_is_regenerated_exactly(word: list[int], extra: int) -> None:
    """If the period has no repeated window of length k (k <= max_length), every k events
    determine the next. Each miss then adds a hypothesis of length <= k that did not exist
    (at most p*k of them), and a period without a miss is stable, so p*k + 2 periods are
    enough for PSL to regenerate the sequence from one period."""
    k = determining_window(word)
    assume(k is not None)
    assert k is not None
    p = len(word)
    model = PSL(max_length=k + extra).fit([word * (p * k + 2)])
    assert model.generate(word, 3 * p) == word * 4
    assert max(h.length for h in model.hypotheses()) <= k


events_strategy = st.one_of(
    st.text(alphabet="abc", min_size=1, max_size=2),
    st.integers(min_value=-3, max_value=3),
    st.builds(
        Event,
        st.tuples(st.integers(-1, 3), st.integers(-1, 3)),
        st.sampled_from(["open", "closed"]),
        st.sampled_from(["forward", "stop", "left"]),
    ),
)


@settings(max_examples=100, deadline=None)
@given(
    first=st.lists(st.lists(events_strategy, max_size=30), min_size=1, max_size=3),
    more=st.lists(events_strategy, max_size=30),
    max_length=st.integers(1, 5),
    seed=st.one_of(st.none(), st.integers(-(2**40), 2**40)),
)
def test_serialisation_round_trip(first: list[list], more: list, max_length: int, seed: int | None) -> None:
    model = PSL(max_length=max_length, seed=seed).fit(first)
    data = json.loads(json.dumps(psl_format.to_dict(model)))
    again = psl_format.from_dict(data)
    assert psl_format.to_dict(again) == psl_format.to_dict(model)
    assert again.get_params() == model.get_params()
    query = [e for seq in first for e in seq] + more
    assert again.predict_sequence(query) == model.predict_sequence(query)
    # a loaded library keeps learning exactly as the original (creation order is kept)
    assert psl_format.dumps(again.partial_fit(more)) == psl_format.dumps(model.partial_fit(more))


def test_loaded_events_are_events_again() -> None:
    a, b = Event((0, 1), "open", "forward"), Event((0, 0), "closed", "grasp")
    again = psl_format.loads(psl_format.dumps(PSL().fit([[a, b, a, b]])))
    predicted = again.predict([a])
    assert isinstance(predicted, Event) and predicted.action == "grasp"


def test_same_data_and_seed_give_identical_bytes_in_other_processes() -> None:
    """Nothing may depend on Python's per-process string hashing (set or hash order)."""
    script = (
        "import random, sys\n"
        "from semnet_cli.lowlevel.psl import PSL\n"
        "from semnet_cli.lowlevel.psl_format import dumps\n"
        "rng = random.Random(7)\n"
        "words = ['fwd', 'left', 'right', 'stop', 'grip']\n"
        "seqs = [[rng.choice(words) for _ in range(300)] for _ in range(3)]\n"
        "for seed in (None, 5):\n"
        "    sys.stdout.write(dumps(PSL(max_length=6, seed=seed).fit(seqs)).decode() + '\\n')\n"
    )
    outputs = set()
    for hash_seed in ("1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed, PYTHONPATH=str(ROOT))
        out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        outputs.add(out.stdout)
    assert len(outputs) == 1


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.update(version=2), "newer"),
        (lambda d: d.update(version="1"), "version"),
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d["params"].update(max_length=1), "longer than max_length"),
        (lambda d: d["params"].update(max_length=0), "max_length"),
        (lambda d: d["nodes"]["parent"].__setitem__(0, 3), "must come before"),
        (lambda d: d["nodes"]["event"].append(0), "entries"),
        (lambda d: d["hypotheses"]["hits"].__setitem__(0, 0), "out of range"),
        (lambda d: d["hypotheses"]["target"].__setitem__(0, 99), "out of range"),
        (lambda d: d["hypotheses"]["node"].__setitem__(1, 0), "duplicate target|holds no hypothesis"),
        (lambda d: d.update(events=["A", "A", "C"]), "distinct"),
        (lambda d: d.update(event_kind="event"), "sectors"),
        (lambda d: d.pop("nodes"), "mappings"),
    ],
)
def test_bad_library_data_is_a_one_line_error(mutate, message: str) -> None:
    data = psl_format.to_dict(PSL(max_length=2).fit(["ABCCABCCA"]))
    mutate(data)
    with pytest.raises(SemnetError, match=message) as info:
        psl_format.from_dict(data, source="net.yaml")
    assert str(info.value).startswith("net.yaml: PSL library: ")
    assert "\n" not in str(info.value)


def test_loads_refuses_non_json() -> None:
    with pytest.raises(SemnetError, match="not JSON"):
        psl_format.loads(b"\x00garbage", source="side.psl")


# --------------------------------------------------------------- evaluation and baselines


def test_baselines_checked_by_hand() -> None:
    train = ["AABAB"]  # transitions: A->A, A->B, B->A, A->B
    test = "ABAA"
    assert MostFrequentAction().fit(train).predict_actions(test) == ["A"] * 4  # A: 3 of 5
    markov = MarkovAction("event").fit(train)
    assert markov.table_ == {"A": "B", "B": "A"}
    assert markov.predict_actions(test) == ["B", "A", "B", "B"]
    # targets are B, A, A: Markov gets B and A right
    assert action_accuracy(markov.predict_actions(test), test) == pytest.approx(2 / 3)
    assert MarkovAction("event").fit(train).predict_actions("Z") == ["A"]  # unseen state: most frequent


def test_markov_on_actions_ignores_the_sensory_part() -> None:
    near, far = (0,), (3,)
    train = [[Event(far, "", "forward"), Event(near, "", "left"), Event(far, "", "forward"), Event(far, "", "forward")]]
    on_event = MarkovAction("event").fit(train)
    on_action = MarkovAction("action").fit(train)
    query = [Event(near, "", "forward")]  # an event never seen whole
    assert on_event.predict_actions(query) == ["forward"]  # falls back to the most frequent
    assert on_action.predict_actions(query) == ["left"]  # forward was first followed by left
    with pytest.raises(ValueError, match="on must be"):
        MarkovAction("sensors").fit(train)


def test_psl_beats_both_baselines_where_history_matters() -> None:
    """In ABCC, what follows C depends on the event before it: a first-order predictor
    cannot know, PSL can."""
    evaluation = evaluate_actions(PSL().fit(["ABCC" * 10]), ["ABCC" * 10], "ABCC" * 5)
    assert evaluation.psl == 1.0
    assert evaluation.markov_event == pytest.approx(15 / 19)  # misses every C->A or every C->C
    assert evaluation.most_frequent == pytest.approx(10 / 19)
    assert evaluation.psl_matched == 1.0
    assert evaluation.n_predictions == 19
    assert evaluation.to_dict()["library_size"] == evaluation.library_size > 0


def test_psl_accuracy_counts_the_fallback_as_stop() -> None:
    model = PSL().fit(["AB"])
    assert psl_actions(model, "ZA") == ["stop", "B"]
    assert action_accuracy(["stop", "B"], ["Z", "stop", "B"]) == 1.0
    assert action_accuracy([], ["A"]) == 0.0


def test_nearest_known_event_stands_in_for_an_unseen_one() -> None:
    fwd_far = Event((3, 3), "open", "forward")
    fwd_mid = Event((2, 3), "open", "forward")
    left_near = Event((0, 0), "open", "left")
    model = PSL().fit([[fwd_far, fwd_far, left_near]])
    assert model.nearest_known(fwd_far) is fwd_far
    assert model.nearest_known(Event((0, 1), "open", "forward")) == fwd_far  # same action beats closer bins
    assert model.nearest_known(Event((0, 1), "open", "stop")) == left_near  # no stop event: nearest bins
    model.partial_fit([fwd_mid, left_near])  # the codebook grew: the cache must not answer from before
    assert model.nearest_known(Event((1, 3), "open", "forward")) == fwd_mid
    assert PSL().fit(["AB"]).nearest_known("Z") is None


def test_baselines_round_trip_and_refuse_newer_versions() -> None:
    a, b = Event((0,), "open", "forward"), Event((1,), "closed", "grasp")
    baselines = Baselines.fit([[a, a, b, a], [b, b]])
    again = Baselines.from_dict(json.loads(json.dumps(baselines.to_dict())))
    assert again.to_dict() == baselines.to_dict()
    for event in (a, b, Event((2,), "open", "stop")):
        assert again.predict_next(event) == baselines.predict_next(event)
    assert isinstance(next(iter(again.markov_event.table_)), Event)
    data = baselines.to_dict()
    data["version"] = 2
    with pytest.raises(SemnetError, match="newer"):
        Baselines.from_dict(data)
