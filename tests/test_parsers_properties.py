"""Property-based tests of the parsers and the streaming pieces: ontology YAML round trip,
JSON lines, sampling, perception's decay delay, and the streaming statistics."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
from semnet_cli.core.perception import Perception
from semnet_cli.core.statistics import PhaseAccumulator
from semnet_cli.io.jsonl import LineFaults, read_jsonl
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.sampling import iter_samples
from semnet_cli.io.yamlfile import dump_yaml, parse_yaml

NODE_IDS = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)


@st.composite
def ontologies(draw):
    ids = draw(st.lists(NODE_IDS, min_size=2, max_size=8, unique=True))
    nodes = {}
    for node in ids:
        attrs = {"label": draw(st.text(min_size=1, max_size=10))}
        if draw(st.booleans()):
            attrs["energy"] = draw(st.integers(0, 6))
        nodes[node] = attrs
    pairs = [(a, b) for i, a in enumerate(ids) for b in ids[i + 1 :]]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=10))
    links = []
    for a, b in chosen:
        weight = draw(st.sampled_from([1.0, 0.5, 2.0, 3.25]))
        directed = draw(st.booleans())
        link = {"a": a, "b": b, "type": draw(st.sampled_from(["is-a", "has-part", "related-to"])), "weight": weight}
        if directed:
            link["directed"] = True
        links.append(link if (weight != 1.0 or directed) else [a, b, link["type"]])
    tags = {
        f"T{i}": draw(st.lists(st.sampled_from(ids), min_size=1, max_size=3, unique=True))
        for i in range(draw(st.integers(0, 4)))
    }
    return {
        "semnet": 1,
        "name": "p",
        "defaults": {"energy": draw(st.integers(0, 5))},
        "nodes": nodes,
        "links": links,
        "tags": tags,
    }


@settings(max_examples=80, deadline=None)
@given(ontologies())
def test_ontology_yaml_round_trip(data):
    first = ontology_from_dict(data)
    text = dump_yaml(first.to_dict())
    again = ontology_from_dict(parse_yaml(text).data)
    assert again.to_dict() == first.to_dict()
    assert again.digest == first.digest


def test_apartment_round_trip(tmp_path):
    o = load_ontology("ontologies/apartment.yaml")
    path = tmp_path / "a.yaml"
    path.write_text(dump_yaml(o.to_dict()))
    assert load_ontology(path).digest == o.digest


#: A message that is right in meaning on its topic, or (``False``) an /rfid message that is
#: not: its "tags" an integer, or missing.
GOOD_RFID = st.fixed_dictionaries({"tags": st.lists(st.sampled_from(["a", "b"]), max_size=3)})
ANY_MSG = st.dictionaries(st.sampled_from(["a", "tags", "v"]), st.integers(-5, 5), max_size=3)
RECORDS = st.lists(
    st.one_of(
        st.tuples(st.integers(0, 10_000), st.sampled_from(["/cmd", "/x"]), ANY_MSG, st.just(True)),
        st.tuples(st.integers(0, 10_000), st.just("/rfid"), GOOD_RFID, st.just(True)),
        st.tuples(st.integers(0, 10_000), st.just("/rfid"), ANY_MSG, st.just(False)),  # no list of tags
    ),
    max_size=30,
)


@settings(max_examples=100, deadline=None)
@given(RECORDS)
def test_json_lines_round_trip(records):
    """Every line right in meaning comes back as written; an /rfid line wrong in meaning is
    skipped and counted, as a line wrong in syntax is (live input never ends on one)."""
    records = sorted(records, key=lambda r: r[0])
    text = "".join(json.dumps({"t": t / 1000, "topic": topic, "msg": msg}) + "\n\n" for t, topic, msg, _ in records)
    faults = LineFaults("<stdin>")
    got = list(read_jsonl(io.StringIO(text), faults=faults))
    kept = [(t * 1_000_000, topic, msg) for t, topic, msg, good in records if good]
    assert [(m.t_ns, m.topic, m.msg) for m in got] == kept
    assert faults.count == len(records) - len(kept)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 5_000), min_size=1, max_size=40), st.integers(1, 700))
def test_samples_partition_the_stream(times, period):
    times = sorted(times)
    messages = [LogMessage("/rfid", t, {"tags": [str(i)]}) for i, t in enumerate(times)]
    samples = list(iter_samples(messages, period))
    t0 = times[0]
    # samples at t0 + k * period, up to the first one at or after the last message
    assert [s.t_ns for s in samples] == [t0 + k * period for k in range(len(samples))]
    assert samples[-1].t_ns >= times[-1] and (len(samples) == 1 or samples[-2].t_ns < times[-1])
    # every message in exactly one sample, in the window (t_{k-1}, t_k]
    flattened = [m for s in samples for m in s.window]
    assert flattened == messages
    for k, s in enumerate(samples):
        for m in s.window:
            assert m.t_ns <= s.t_ns and (k == 0 or m.t_ns > samples[k - 1].t_ns)


def test_decay_delay_keeps_a_missed_read_a_source():
    o = load_ontology("ontologies/apartment.yaml")
    params = o.params(rate=10.0, decay_delay=0.25)
    perception = Perception(o, params)
    period = params.period_ns
    reads = {0: ["E200-0005"], 1: [], 2: [], 3: [], 4: []}  # one read of "red" at t = 0
    messages = [LogMessage("/rfid", k * period, {"tags": tags}) for k, tags in reads.items()]
    red = o.index["red"]
    alive = [red in perception.sources(s)[0].tolist() for s in iter_samples(messages, period)]
    # 0.1 s and 0.2 s after the read: still a source; 0.3 s: gone (0.3 > 0.25)
    assert alive == [True, True, True, False, False]


def test_strength_is_the_stimulus():
    o = load_ontology("ontologies/apartment.yaml")
    perception = Perception(o, o.params())
    scan = LogMessage("/rfid", 0, {"tags": ["E200-0005", "E200-0005"], "strength": [0.4, 0.7]})
    (sample,) = iter_samples([scan], o.params().period_ns)
    index, stimulus = perception.sources(sample)
    assert index.tolist() == [o.index["red"]] and stimulus.tolist() == [0.7]


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(2, 60), st.integers(1, 9), st.integers(0, 2**32 - 1))
def test_streaming_statistics_equal_numpy(size, n, batch, seed):
    rng = np.random.default_rng(seed)
    dense = rng.random((n, size)) * (rng.random((n, size)) < 0.5) * rng.choice([1.0, 1e3], size=(1, size))
    acc = PhaseAccumulator(size, batch=batch)
    for row in dense:
        index = np.flatnonzero(row)
        acc.add(SparseActivation(index, row[index]))
    summary = acc.summary()
    assert summary.n == n
    assert summary.mean == pytest.approx(dense.mean(axis=0), rel=1e-12, abs=1e-12)
    assert summary.std == pytest.approx(dense.std(axis=0, ddof=1), rel=1e-9, abs=1e-9)
    assert summary.active.tolist() == (dense > 0).sum(axis=0).tolist()
    assert summary.maximum.tolist() == dense.max(axis=0).tolist()
