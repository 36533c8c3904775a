"""Training from streams (lowlevel/psl.py, baselines.py, events.py) equals training from
whole lists: PSL trained block by block, the baselines counted in the same pass, and
the one-per-change and idle-end filters as iterators."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.baselines import Baselines
from semnet_cli.lowlevel.events import STOP, iter_changes, iter_trim_idle
from semnet_cli.lowlevel.model import TrainedLibrary
from semnet_cli.lowlevel.psl import PSL

events = st.sampled_from(["A", "B", "C", "stop", "D"])
demos = st.lists(st.lists(events, max_size=60), min_size=1, max_size=4)


@settings(max_examples=200, deadline=None)
@given(demos, st.integers(1, 6), st.integers(1, 9))
def test_psl_trained_in_blocks_equals_psl_trained_on_lists(sequences, max_length, block) -> None:
    whole = PSL(max_length=max_length)
    whole.BLOCK = 1 << 30
    whole.fit([list(s) for s in sequences])
    streamed = PSL(max_length=max_length)
    streamed.BLOCK = block
    streamed.fit(iter(s) for s in sequences)
    assert psl_format.to_dict(streamed) == psl_format.to_dict(whole)
    assert streamed.hypotheses() == whole.hypotheses()


@settings(max_examples=100, deadline=None)
@given(demos)
def test_one_pass_fit_equals_the_list_fit(sequences) -> None:
    trained = TrainedLibrary.fit((iter(s) for s in sequences), 4)
    assert trained.baselines.to_dict() == Baselines.fit(sequences).to_dict()
    assert trained.events == sum(len(s) for s in sequences)
    assert psl_format.to_dict(trained.psl) == psl_format.to_dict(PSL(max_length=4).fit(sequences))


def drop_repeats(events):
    """The list version these filters replaced (the reference)."""
    out = []
    for event in events:
        if not out or out[-1] != event:
            out.append(event)
    return out


def trim_idle(events):
    end = len(events)
    while end > 1 and events[end - 1] == STOP and events[end - 2] == STOP:
        end -= 1
    return list(events[:end])


@settings(max_examples=200, deadline=None)
@given(st.lists(events, max_size=40))
def test_stream_filters_equal_the_list_filters(sequence) -> None:
    assert list(iter_changes(iter(sequence))) == drop_repeats(sequence)
    assert list(iter_trim_idle(iter(sequence))) == trim_idle(sequence)
