"""The shortcuts of perform's per-sample steps give what the plain steps gave.

Perception gives the last sources again while nothing was read and nothing expired, and
the sampling grid gives out due times without a generator (``SampleGrid.emit``); each is
compared here with the code it replaced (kept below, not in the package), on random input.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.perception import Perception
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.sampling import Sample, SampleGrid, iter_samples
from semnet_cli.io.topics import RFID_TOPIC

ONTOLOGY = load_ontology("ontologies/apartment.yaml")
PARAMS = ONTOLOGY.params()


class ReferencePerception:
    """``Perception.sources`` before the shortcut: every sample re-derives its sources."""

    def __init__(self) -> None:
        self.delay_ns = round(PARAMS.decay_delay * NS_PER_S)
        self.last_read: dict[int, int] = {}
        self.strength: dict[int, float] = {}
        self.unknown: Counter[str] = Counter()

    def sources(self, t_ns: int, scans: list[dict[str, Any]], scan_times: list[int]) -> tuple[np.ndarray, np.ndarray]:
        read_now: dict[int, float] = {}
        for msg, scan_ns in zip(scans, scan_times):
            strengths = msg.get("strength") or [1.0] * len(msg["tags"])
            for tag, value in zip(msg["tags"], strengths):
                nodes = ONTOLOGY.tag_nodes.get(tag)
                if nodes is None:
                    self.unknown[tag] += 1
                    continue
                for node in nodes.tolist():
                    self.last_read[node] = scan_ns
                    read_now[node] = max(read_now.get(node, 0.0), float(value))
        self.strength.update(read_now)
        expired = [n for n, t in self.last_read.items() if n not in read_now and t_ns - t > self.delay_ns]
        for node in expired:
            del self.last_read[node]
            del self.strength[node]
        index = np.array(sorted(self.last_read), dtype=np.int64)
        return index, np.array([self.strength[n] for n in index.tolist()], dtype=np.float64)


tags = st.sampled_from([*list(ONTOLOGY.tag_nodes)[:8], "E999-UNKNOWN"])
read = st.lists(st.tuples(tags, st.sampled_from([0.0, 0.25, 0.5, 1.0]) | st.floats(0.0, 1.0)), min_size=1, max_size=4)
#: per sample: the gap before it (in periods; long gaps let every source expire) and its reads
samples = st.lists(
    st.tuples(st.sampled_from([1, 1, 1, 2, 5, 12]), st.lists(read, max_size=2), st.booleans()), max_size=60
)


@settings(max_examples=200, deadline=None)
@given(samples)
def test_perception_gives_the_sources_the_per_sample_code_gave(schedule: list[tuple[int, list[Any], bool]]) -> None:
    perception, reference = Perception(ONTOLOGY, PARAMS), ReferencePerception()
    t_ns = 0
    for index, (gap, reads, with_strength) in enumerate(schedule):
        t_ns += gap * PARAMS.period_ns
        scans = [
            {"tags": [tag for tag, _ in r], **({"strength": [s for _, s in r]} if with_strength else {})} for r in reads
        ]
        times = [t_ns - k for k in range(len(scans), 0, -1)]
        messages = [LogMessage(RFID_TOPIC, at, msg) for msg, at in zip(scans, times)]
        sample = one_sample(index, t_ns, messages)
        got, expected = perception.sources(sample), reference.sources(t_ns, scans, times)
        assert np.array_equal(got[0], expected[0]) and got[0].dtype == expected[0].dtype
        assert got[1].tobytes() == expected[1].tobytes()
    assert perception.unknown.counts == reference.unknown


def one_sample(index: int, t_ns: int, scans: list[LogMessage]) -> Sample:
    """One sample holding these /rfid reads (as the grid makes them)."""
    return Sample(index, t_ns, scans, {}, list(scans))


def test_sources_given_again_are_read_only() -> None:
    """A sample without reads gets the very arrays of the last one: nobody may write them."""
    perception = Perception(ONTOLOGY, PARAMS)
    tag = next(iter(ONTOLOGY.tag_nodes))
    first = perception.sources(one_sample(0, 10, [LogMessage(RFID_TOPIC, 5, {"tags": [tag]})]))
    again = perception.sources(one_sample(1, 10 + PARAMS.period_ns, []))
    assert again[0] is first[0] and again[1] is first[1]
    assert not again[0].flags.writeable and not again[1].flags.writeable


@settings(max_examples=300, deadline=None)
@given(
    st.integers(10**7, 10**9),  # (at most 300 due times a step)
    st.integers(0, 10**12),
    st.lists(st.tuples(st.integers(0, 3 * 10**9), st.booleans()), max_size=40),
)
def test_emit_gives_out_what_due_gives(period: int, t0: int, steps: list[tuple[int, bool]]) -> None:
    by_due, by_emit = SampleGrid(period), SampleGrid(period)
    by_due.start(t0)
    by_emit.start(t0)
    t_ns = t0
    for step, inclusive in steps:
        t_ns += step
        expected = list(by_due.due(t_ns, inclusive))
        got = []
        while by_emit.next_ns < t_ns or (inclusive and by_emit.next_ns == t_ns):
            got.append(by_emit.emit())
        assert got == expected
        assert (by_emit.count, by_emit.last_emitted_ns) == (by_due.count, by_due.last_emitted_ns)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 3 * 10**8), min_size=1, max_size=80), st.integers(10**7, 10**9))
def test_samples_are_those_of_the_grid_given_out_by_due(gaps: list[int], period: int) -> None:
    """iter_samples (which gives out due times by emit) against the grid's due() directly."""
    times = np.cumsum(gaps).tolist()
    messages = [LogMessage("/x", t, {}) for t in times]
    got = [(s.index, s.t_ns, [m.t_ns for m in s.window]) for s in iter_samples(messages, period)]
    grid, window, expected = SampleGrid(period), [], []
    grid.start(times[0])
    for t in times:
        for due in grid.due(t):
            expected.append((grid.count - 1, due, window))
            window = []
        window.append(t)
    closing = grid.final(times[-1])
    if closing is not None:
        expected.append((grid.count - 1, closing, window))
    assert got == expected
