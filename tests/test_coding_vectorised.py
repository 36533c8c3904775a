"""The vectorised event coding (lowlevel/laser_sectors.py, lowlevel/percepts.py) gives exactly
the events of the per-beam code it replaced, kept here as the reference: on random scans
(inf, nan, negative, beyond range_max, non-numbers, held-object masks) and on simulated logs."""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.io.mcap_log import read_messages
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.topics import RAW_TOPICS, SCAN_TOPIC
from semnet_cli.lowlevel import percepts
from semnet_cli.lowlevel.coding import PERCEPT_CODING, SECTOR_CODING, EventCoding
from semnet_cli.lowlevel.laser_sectors import laser_sectors
from semnet_cli.lowlevel.sampler import EventSampler, events_from_messages
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.lowlevel_model import load_network_checked, network_low_level
from semnet_cli.pipelines.perform import LowLevelPass, perform_log
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.simulate import simulate, world_coding
from semnet_cli.sim.world_file import load_world

WORLD = "demos/moving_object/world.yaml"
ONTOLOGY = "ontologies/apartment.yaml"

# ------------------------------------------------------------------ the per-beam reference


def ref_number(value: Any, default: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return default
    return float(value)


def ref_ranges_and_max(scan: Mapping[str, Any]) -> tuple[list[Any], float]:
    ranges = scan.get("ranges")
    far = ref_number(scan.get("range_max"), math.inf)
    return (ranges if isinstance(ranges, list) else []), (far if far > 0 else math.inf)


def ref_laser_sectors(scan: Mapping[str, Any] | None, n_sectors: int, range_edges: Sequence[float]) -> tuple[int, ...]:
    if scan is None:
        return (-1,) * n_sectors
    ranges, far = ref_ranges_and_max(scan)
    n = len(ranges)
    out = []
    for s in range(n_sectors):
        lo, hi = (s * n) // n_sectors, ((s + 1) * n) // n_sectors
        nearest = far
        for r in ranges[lo:hi]:
            r = ref_number(r, far)
            if 0 < r < nearest:
                nearest = r
        out.append(bisect_right(range_edges, nearest))
    return tuple(out)


def ref_beams(
    scan: Mapping[str, Any], holding: bool, mask: Mapping[int, float] | None
) -> tuple[list[float], list[float], float]:
    ranges, far = ref_ranges_and_max(scan)
    a0 = ref_number(scan.get("angle_min"), 0.0)
    inc = ref_number(scan.get("angle_increment"), 0.0)
    rs: list[float] = []
    angles: list[float] = []
    for i, r in enumerate(ranges):
        r = ref_number(r, far)
        if not (0 < r < far):
            r = far
        angle = a0 + i * inc
        if holding and mask is not None and i in mask and abs(r - mask[i]) <= percepts.HELD_TOLERANCE:
            r = math.nan
        rs.append(r)
        angles.append(angle)
    return rs, angles, far


def ref_front(rs: list[float], angles: list[float], far: float, edges: Sequence[float], width: float) -> int:
    front = min((r for r, a in zip(rs, angles) if abs(a) <= width and r == r), default=far)
    return bisect_right(edges, front)


def ref_nearest(
    rs: list[float], angles: list[float], far: float, bearing_edges: Sequence[float], width: float, range_edges: Any
) -> list[int]:
    best, where = math.inf, None
    for r, a in zip(rs, angles):
        if r == r and abs(a) <= width and r < best:
            best, where = r, a
    out = [0 if where is None or best >= far else 1 + bisect_right(bearing_edges, where)]
    if range_edges:
        out.append(bisect_right(range_edges, best))
    return out


def ref_gap(
    rs: list[float], angles: list[float], bearing_edges: Sequence[float], gap_min: float, window: int, fraction: float
) -> int:
    w = max(1, min(window, len(rs)))
    best, where, where_i = -1.0, None, 0
    for i in range(len(rs) - w + 1):
        values = [r for r in rs[i : i + w] if r == r]
        if 3 * len(values) < w:
            continue
        depth = min(values)
        if depth > best:
            best, where_i = depth, i
            where = 0.0
    if where is not None and best >= gap_min:
        edge = max(gap_min, fraction * best)
        inside = [k for k in range(where_i, where_i + w) if rs[k] == rs[k]]
        lo, hi = inside[0], inside[-1]
        while lo > 0 and rs[lo - 1] >= edge:
            lo -= 1
        while hi < len(rs) - 1 and rs[hi + 1] >= edge:
            hi += 1
        where = (angles[lo] + angles[hi]) / 2
    return 0 if where is None or best < gap_min else 1 + bisect_right(bearing_edges, where)


def ref_laser_features(coding: EventCoding, scan: Any, holding: bool, mask: Any) -> tuple[int, ...]:
    count = (
        (1 if coding.front_edges else 0) + int(coding.nearest) * (2 if coding.nearest_edges else 1) + int(coding.gap)
    )
    if scan is None:
        return (-1,) * count
    rs, angles, far = ref_beams(scan, holding, mask)
    out: list[int] = []
    if coding.front_edges:
        out.append(ref_front(rs, angles, far, coding.front_edges, coding.front_width))
    if coding.nearest:
        out += ref_nearest(rs, angles, far, coding.bearing_edges, coding.nearest_width, coding.nearest_edges)
    if coding.gap:
        out.append(ref_gap(rs, angles, coding.bearing_edges, coding.gap_min, coding.gap_window, coding.gap_fraction))
    return tuple(out)


# ------------------------------------------------------------------ random scans

special = st.sampled_from([math.inf, -math.inf, math.nan, 0.0, -0.0, -1.0, 2.5, 8.0, 1e300])
beam = st.one_of(
    st.floats(min_value=-1.0, max_value=12.0),
    special,
    st.integers(min_value=-3, max_value=12),
    st.sampled_from([None, True, False, "x", [1.0]]),
)
regular = st.floats(min_value=0.05, max_value=10.0).map(lambda r: round(r, 2))
ranges = st.one_of(st.lists(beam, max_size=60), st.lists(st.one_of(regular, special), min_size=20, max_size=400))
number_or_junk = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 10), st.none(), st.just("8"))
scans = st.fixed_dictionaries(
    {"ranges": st.one_of(ranges, st.none(), st.just("bad"))},
    optional={
        "range_max": st.one_of(st.sampled_from([8.0, 5.0, 3.0, 0.0, -1.0, math.inf]), number_or_junk),
        "angle_min": st.one_of(st.floats(-4.0, 0.0), number_or_junk),
        "angle_increment": st.one_of(st.floats(0.0, 0.2), number_or_junk),
    },
)
edges = st.lists(st.floats(0.1, 9.0), max_size=5, unique=True).map(lambda e: tuple(sorted(e)))
bearings = st.lists(st.floats(-1.6, 1.6), min_size=1, max_size=5, unique=True).map(lambda e: tuple(sorted(e)))
codings = st.builds(
    lambda n, r, f, b, ne, gw, gm, gf, fw, nw: EventCoding(
        n_sectors=n,
        range_edges=r,
        front_edges=f,
        bearing_edges=b,
        nearest=True,
        nearest_edges=ne,
        gap=True,
        gap_window=gw,
        gap_min=gm,
        gap_fraction=gf,
        front_width=fw,
        nearest_width=nw,
    ),
    st.integers(0, 9),
    edges.filter(lambda e: all(x > 0 for x in e)),
    edges,
    bearings,
    edges,
    st.integers(1, 40),
    st.floats(0.1, 6.0),
    st.floats(0.1, 1.0),
    st.floats(0.05, 2.0),
    st.floats(0.05, 3.2),
)
masks = st.dictionaries(st.integers(0, 420), st.floats(0.0, 1.0), max_size=30)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scans, codings, st.booleans(), st.one_of(st.none(), masks))
def test_vectorised_laser_coding_equals_the_per_beam_code(
    scan: dict[str, Any], coding: EventCoding, holding: bool, mask: dict[int, float] | None
) -> None:
    assert laser_sectors(scan, coding.n_sectors, coding.range_edges) == ref_laser_sectors(
        scan, coding.n_sectors, coding.range_edges
    )
    assert coding.laser_features(scan, holding, mask) == ref_laser_features(coding, scan, holding, mask)
    assert coding.laser_features(None, holding, mask) == ref_laser_features(coding, None, holding, mask)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(regular, special), min_size=30, max_size=200), st.floats(0.3, 1.0), st.floats(0.5, 1.2))
def test_held_masks_leave_out_the_same_beams(values: list[float], ignore: float, width: float) -> None:
    scan = {"ranges": values, "angle_min": -1.5, "angle_increment": 3.0 / len(values), "range_max": 8.0}
    mask = percepts.held_mask(scan, ignore, width)
    moved = {
        "ranges": [v + 0.03 if i % 3 else v for i, v in enumerate(values)],
        **{k: scan[k] for k in scan if k != "ranges"},
    }
    assert PERCEPT_CODING.laser_features(moved, True, mask) == ref_laser_features(PERCEPT_CODING, moved, True, mask)


# ------------------------------------------------------------------ simulated logs


def _reference_events(messages: list[Any], coding: EventCoding) -> list[Any]:
    """The events of the new coding's sampler, with the features swapped for the reference's."""
    original = (EventCoding.sectors, EventCoding.laser_features)
    try:
        EventCoding.sectors = lambda self, scan: ref_laser_sectors(scan, self.n_sectors, self.range_edges)  # type: ignore[method-assign]
        EventCoding.laser_features = lambda self, scan, holding, mask=None: ref_laser_features(
            self, scan, holding, mask
        )  # type: ignore[method-assign]
        return events_from_messages(iter(messages), 10.0, coding)
    finally:
        EventCoding.sectors, EventCoding.laser_features = original  # type: ignore[method-assign]


def test_simulated_logs_give_the_same_events(tmp_path: Path) -> None:
    coding = world_coding(load_world(WORLD))
    for script, situation, tutor in [("moving-object", "blue-box", "sensing"), ("fetch-ball", None, "plan")]:
        path = tmp_path / f"{script}.mcap"
        simulate(WORLD, script, path, seed=1, duration=25.0, situation=situation, tutor=tutor)
        messages = list(read_messages(path, RAW_TOPICS))
        for c in (coding, SECTOR_CODING, replace(coding, n_sectors=5, range_edges=(0.5, 1.0, 2.0))):
            new = events_from_messages(iter(messages), 10.0, c)
            assert new == _reference_events(messages, c)
            assert len({e.sectors for e in new}) > 3  # the log exercises the coding
    assert isinstance(EventSampler(coding).event(), tuple)


# ------------------------------------------------------------------ blocks of scans coded at once

geometry = st.tuples(
    st.integers(1, 400),
    st.floats(-3.2, 0.0),
    st.sampled_from([0.0, 0.0087, 0.0175, 0.05]),
    st.sampled_from([8.0, 5.0, 3.0]),
)


@st.composite
def scan_blocks(draw: st.DrawFn) -> list[dict[str, Any]]:
    """Runs of scans sharing a geometry (what block coding takes together), mixed with the
    odd scans of :data:`scans` (coded alone) and with geometries changing between runs."""
    out: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(1, 4))):
        if draw(st.booleans()):
            n, a0, inc, far = draw(geometry)
            values = st.lists(st.one_of(regular, special, st.integers(-1, 9)), min_size=n, max_size=n)
            for _ in range(draw(st.integers(1, 6))):
                out.append({"ranges": draw(values), "angle_min": a0, "angle_increment": inc, "range_max": far})
        else:
            out.append(draw(scans))
    return out


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scan_blocks(), codings, st.booleans(), st.booleans(), st.booleans(), st.one_of(st.none(), masks))
def test_scans_coded_in_blocks_equal_the_per_beam_code(
    block: list[dict[str, Any]],
    coding: EventCoding,
    front: bool,
    nearest: bool,
    gap: bool,
    mask: dict[int, float] | None,
) -> None:
    coding = replace(coding, front_edges=coding.front_edges if front else (), nearest=nearest, gap=gap)
    if not coding.uses_laser_features:
        return
    expected = [ref_laser_features(coding, scan, bool(mask), mask) for scan in block]
    assert coding.laser_features_many(block, mask) == expected


#: beams that are not plain numbers, and the plain ones a bool turns into (1.0, 0.0, 1)
odd_beam = st.sampled_from([True, False, None, "x", "8", [1.0], 2**70, 2**63, 1.0, 0.0, 1])


@st.composite
def junk_in_runs(draw: st.DrawFn) -> list[dict[str, Any]]:
    """Runs of one geometry in which some scans hold odd beams (a bool, ``None``, a string,
    a list, an integer beyond 64 bits) among regular ones: block coding converts a run at
    once and must still read each odd scan as the per-scan code does."""
    n, a0, inc, far = draw(geometry.filter(lambda g: g[0] >= 2))
    out = []
    for _ in range(draw(st.integers(1, 6))):
        ranges = draw(st.lists(st.one_of(regular, special), min_size=n, max_size=n))
        for i in draw(st.lists(st.integers(0, n - 1), max_size=3)):
            ranges[i] = draw(odd_beam)
        out.append({"ranges": ranges, "angle_min": a0, "angle_increment": inc, "range_max": far})
    return out


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(junk_in_runs(), codings, st.one_of(st.none(), masks))
def test_odd_beams_within_a_run_are_read_as_the_per_beam_code_reads_them(
    block: list[dict[str, Any]], coding: EventCoding, mask: dict[int, float] | None
) -> None:
    plain, held = coding.laser_features_cases(block, (None, mask))
    assert plain == [ref_laser_features(coding, scan, False, None) for scan in block]
    assert held == [ref_laser_features(coding, scan, bool(mask), mask) for scan in block]


def test_a_true_among_the_ranges_is_no_return_of_one_metre() -> None:
    """A bool is no number (the per-scan code reads it as range_max); the block's one
    conversion would read True as 1.0, so such rows are checked."""
    coding = replace(PERCEPT_CODING, front_width=3.2)
    near = {"ranges": [3.0, 1.0, 3.0, 3.0], "angle_min": -0.1, "angle_increment": 0.05, "range_max": 8.0}
    odd = {**near, "ranges": [3.0, True, 3.0, 3.0]}
    got = coding.laser_features_many([near, odd, near])
    assert got == [ref_laser_features(coding, scan, False, None) for scan in (near, odd, near)]
    assert got[0] != got[1]


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(regular, special), min_size=30, max_size=200), st.floats(0.3, 1.0), st.integers(1, 6))
def test_held_scans_coded_in_blocks_leave_out_the_same_beams(values: list[float], ignore: float, k: int) -> None:
    """Masks taken as the sampler takes them (the beams answering the held object), then
    scans where some of those beams moved and some did not."""
    scan = {"ranges": values, "angle_min": -1.5, "angle_increment": 3.0 / len(values), "range_max": 8.0}
    mask = percepts.held_mask(scan, ignore, 1.0)
    moved = [{**scan, "ranges": [v + 0.03 * j if (i + j) % 3 else v for i, v in enumerate(values)]} for j in range(k)]
    expected = [ref_laser_features(PERCEPT_CODING, m, True, mask) for m in moved]
    assert PERCEPT_CODING.laser_features_many(moved, mask) == expected


def test_a_block_without_beams_ahead_or_in_reach_codes_as_alone() -> None:
    """No beam within the front or nearest widths (the whole scan behind the robot)."""
    scan = {"ranges": [1.0, 2.0, 9.0, 0.5], "angle_min": 2.9, "angle_increment": 0.05, "range_max": 8.0}
    coding = replace(PERCEPT_CODING, front_width=0.1, nearest_width=0.1)
    assert coding.laser_features_many([scan, scan]) == [ref_laser_features(coding, scan, False, None)] * 2


def test_perform_codes_each_block_of_scans_at_once_with_the_same_results(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """perform codes the scans of a block of samples together (LowLevelPass.precode): its
    summary and its --out log are byte for byte those of coding every scan alone, and the
    scans really are coded ahead (only the held object's scans are left to the per-scan path)."""
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params()
    raw = {name: tmp_path / f"{name}.mcap" for name in ("history", "demo", "test")}
    simulate(WORLD, "explore", raw["history"], seed=1, duration=20.0)
    simulate(WORLD, "moving-object", raw["demo"], seed=1, duration=25.0, situation="blue-box", tutor="sensing")
    simulate(WORLD, "moving-object", raw["test"], seed=2, duration=25.0, situation="blue-box", tutor="sensing")
    record_session(ontology, params, [str(raw["history"])], str(tmp_path / "h.mcap"), "history")
    record_session(ontology, params, [str(raw["demo"])], str(tmp_path / "d.mcap"), "demonstration", "moving_object")
    sessions = [str(tmp_path / "h.mcap")], [str(tmp_path / "d.mcap")]
    learn_network(ONTOLOGY, *sessions, tmp_path / "n.yaml", LearnSettings())
    network = load_network_checked(tmp_path / "n.yaml")
    assert network_low_level(network) is not None
    alone = EventCoding.laser_features
    calls = [0]

    def counted(self: EventCoding, *args: Any, **kwargs: Any) -> tuple[int, ...]:
        calls[0] += 1
        return alone(self, *args, **kwargs)

    monkeypatch.setattr(EventCoding, "laser_features", counted)
    ahead = perform_log(network, [str(raw["test"])], str(tmp_path / "ahead.mcap"))
    ahead_calls, calls[0] = calls[0], 0
    # without a writer no /semnet/action message is formed; the summary is the same
    assert perform_log(network, [str(raw["test"])]).to_json() == ahead.to_json()
    calls[0] = 0
    monkeypatch.setattr(LowLevelPass, "precode", lambda self, block: None)
    each = perform_log(network, [str(raw["test"])], str(tmp_path / "each.mcap"))
    assert ahead.to_json() == each.to_json()
    assert (tmp_path / "ahead.mcap").read_bytes() == (tmp_path / "each.mcap").read_bytes()
    # every tick codes its scan alone without precode; with it, only the ticks holding the box
    # (about half of this run: its beams are masked) do
    assert calls[0] >= 200 and calls[0] - ahead_calls >= 100


def test_a_sampler_coding_ahead_gives_the_events_of_one_coding_each_scan(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """EventSampler.precode on the scans of the next few messages, through a run that holds
    an object: every event is the plain sampler's, and the held scans are coded ahead too."""
    coding = world_coding(load_world(WORLD))
    path = tmp_path / "run.mcap"
    simulate(WORLD, "moving-object", path, seed=2, duration=25.0, situation="blue-box", tutor="sensing")
    messages = list(read_messages(path, RAW_TOPICS))
    ahead, plain = EventSampler(coding), EventSampler(coding)
    alone = EventCoding.laser_features
    calls = [0]

    def counted(self: EventCoding, *args: Any, **kwargs: Any) -> tuple[int, ...]:
        calls[0] += 1
        return alone(self, *args, **kwargs)

    monkeypatch.setattr(EventCoding, "laser_features", counted)
    held = scans = ahead_calls = 0
    for i, message in enumerate(messages):
        if i % 20 == 0:
            ahead.precode([m.msg for m in messages[i : i + 20] if m.topic == SCAN_TOPIC])
        ahead.take(message)
        plain.take(message)
        if message.topic == SCAN_TOPIC:
            before = calls[0]
            got = ahead.event(message.t_ns + 1)
            ahead_calls += calls[0] - before
            assert got == plain.event(message.t_ns + 1)
            scans += 1
            held += bool(plain.gripper == "closed" and plain.mask)
    assert held >= 50 and scans - held >= 50  # both cases are met
    assert ahead_calls <= 10  # (the first scan of each block of 20 messages after a change of mask)


def ref_object_strength(reads: list[dict[str, Any]], known: set[str]) -> float:
    """The strongest object tag over all remembered reads, in one pass (the code before each
    read's strength was taken once)."""
    strongest = 0.0
    for msg in reads:
        tags, strength = msg.get("tags"), msg.get("strength")
        if not isinstance(tags, list):
            continue
        for k, tag in enumerate(tags):
            if tag in known:
                continue
            value = ref_number(strength[k], 1.0) if isinstance(strength, list) and k < len(strength) else 1.0
            strongest = max(strongest, value)
    return strongest


reads = st.lists(
    st.fixed_dictionaries(
        {},
        optional={
            "tags": st.one_of(st.lists(st.sampled_from(["room", "fixed", "a", "b"]), max_size=4), st.none()),
            "strength": st.one_of(
                st.lists(st.one_of(st.floats(allow_nan=True), st.none(), st.booleans()), max_size=5), st.just("x")
            ),
        },
    ),
    max_size=8,
)


@settings(max_examples=300, deadline=None)
@given(reads, st.integers(1, 4))
def test_a_sampler_keeps_each_reads_strength_as_one_pass_over_the_reads(
    messages: list[dict[str, Any]], memory: int
) -> None:
    tags = {"room_tags": ("room",), "fixed_tags": ("fixed",), "object_edges": (0.3, 0.6), "tag_memory": memory}
    coding = replace(PERCEPT_CODING, **tags)
    sampler = EventSampler(coding)
    for i, msg in enumerate(messages):
        sampler.take(LogMessage("/rfid", i, msg))
        kept = messages[max(0, i + 1 - memory) : i + 1]
        strongest = ref_object_strength(kept, {"room", "fixed"})
        expected = 0 if strongest <= 0 else 1 + bisect_right(coding.object_edges, strongest)
        assert sampler.event(i).sectors[-1] == expected
        assert coding.tag_features(sampler.room, kept)[-1] == expected
