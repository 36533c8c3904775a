"""PSL's nearest known event (lowlevel/psl.py), now chosen with numpy, is exactly the
``min(known, key=distance)`` it replaced (first known event on ties)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.lowlevel.events import Event, event_distance, sensory_distance
from semnet_cli.lowlevel.psl import PSL

events = st.builds(
    Event,
    st.one_of(st.tuples(*[st.integers(-1, 3)] * 4), st.tuples(*[st.integers(-1, 3)] * 3)),
    st.sampled_from(["open", "closed", "unknown", ""]),
    st.sampled_from(["stop", "forward", "left", "right"]),
)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(events, min_size=2, max_size=30), min_size=1, max_size=3), st.lists(events, max_size=10))
def test_nearest_known_is_the_first_closest_known_event(demos: list[list[Event]], queries: list[Event]) -> None:
    psl = PSL(max_length=3).fit(demos)
    lib = psl.library_
    for sensory in (False, True):
        known = [e for i, e in enumerate(lib.events) if not sensory or lib._predicts(i)]
        distance = sensory_distance if sensory else event_distance
        for event in queries:
            if event in lib.index and (not sensory or lib._predicts(lib.index[event])):
                expected = event
            else:
                expected = min(known, key=lambda e: distance(event, e)) if known else None
            assert psl.nearest_known(event, sensory) == expected


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(events, min_size=2, max_size=30), min_size=1, max_size=3), st.lists(events, max_size=10))
def test_a_substitute_that_keeps_the_object_percept_is_the_first_closest_by_its_distance(
    demos: list[list[Event]], queries: list[Event]
) -> None:
    psl = PSL(max_length=3).fit(demos)
    lib = psl.library_
    known = [e for i, e in enumerate(lib.events) if lib._predicts(i)]
    for event in queries:
        if event in lib.index and lib._predicts(lib.index[event]):
            assert psl.nearest_known(event, True, (-1,)) == event
            assert psl.nearest_known(event, True, (-1,), refuse=True) == event
            continue
        best = min(known, key=lambda e: sensory_distance(event, e, (-1,))) if known else None
        assert psl.nearest_known(event, True, (-1,)) == best
        kept = best is not None and sensory_distance(event, best, (-1,))[:2] == (0, 0)
        assert psl.nearest_known(event, True, (-1,), refuse=True) == (best if kept else None)
