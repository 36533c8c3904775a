"""Discretisation of sensory-motor samples into PSL events (semnet_cli/lowlevel/: events, coding, sampler)."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import LogMessage
from semnet_cli.lowlevel.coding import EventCoding
from semnet_cli.lowlevel.events import NO_SCAN, STOP, Event, action_of, derive_action
from semnet_cli.lowlevel.sampler import events_from_messages

S = 1_000_000_000


def scan(ranges: list[float], range_max: float = 4.0) -> dict:
    return {"ranges": ranges, "angle_min": -1.0, "angle_increment": 0.1, "range_max": range_max}


# ---------------------------------------------------------------- binning


def test_sectors_take_the_nearest_return_of_each_equal_share_of_beams() -> None:
    coding = EventCoding(n_sectors=3, range_edges=(0.5, 1.0, 2.0))
    # beams 0-1 | 2-3 | 4-5 (6 beams into 3 sectors)
    e = coding.encode(scan([3.0, 0.4, 1.5, 1.2, 2.5, 9.0]), None)
    assert e.sectors == (0, 2, 3)


def test_bin_edges_are_lower_inclusive() -> None:
    coding = EventCoding(n_sectors=1, range_edges=(0.5, 1.0))
    assert coding.encode(scan([0.49]), None).sectors == (0,)
    assert coding.encode(scan([0.5]), None).sectors == (1,)
    assert coding.encode(scan([0.99]), None).sectors == (1,)
    assert coding.encode(scan([1.0]), None).sectors == (2,)


def test_missing_and_invalid_returns_count_as_nothing_seen() -> None:
    coding = EventCoding(n_sectors=2, range_edges=(0.5, 1.0))
    e = coding.encode(scan([0.0, float("inf"), -1.0, None, 0.7], range_max=4.0), None)  # type: ignore[list-item]
    # sector 0 = beams 0-1 (0.0 and inf: nothing), sector 1 = beams 2-4 (nearest valid 0.7)
    assert e.sectors == (2, 1)
    assert coding.encode(scan([float("nan")]), None).sectors == (2, 2)


def test_uneven_beam_counts_are_split_by_index() -> None:
    coding = EventCoding(n_sectors=2, range_edges=(1.0,))
    # 5 beams: sector 0 = beams 0-1, sector 1 = beams 2-4
    assert coding.encode(scan([5, 5, 0.5, 5, 5]), None).sectors == (1, 0)
    assert coding.encode(scan([5, 0.5, 5, 5, 5]), None).sectors == (0, 1)


def test_no_scan_yet_is_marked() -> None:
    coding = EventCoding(n_sectors=4)
    assert coding.encode(None, None) == Event((NO_SCAN,) * 4, "unknown", STOP)


# ---------------------------------------------------------------- actions


@pytest.mark.parametrize(
    ("linear", "angular", "expected"),
    [
        (0.0, 0.0, "stop"),
        (0.04, 0.19, "stop"),
        (0.05, 0.0, "forward"),
        (-0.3, 0.0, "backward"),
        (0.0, 0.2, "left"),
        (0.0, -0.5, "right"),
        (0.3, 0.5, "forward_left"),
        (-0.3, -0.5, "backward_right"),
    ],
)
def test_derived_actions_use_documented_thresholds(linear: float, angular: float, expected: str) -> None:
    assert derive_action(linear, angular, 0.05, 0.2) == expected


def test_named_action_wins_over_velocities() -> None:
    coding = EventCoding()
    assert coding.action({"linear": 0.5, "action": "grasp"}) == "grasp"
    assert coding.action({"linear": 0.5}) == "forward"
    assert coding.action({"linear": 0.5, "action": ""}) == "forward"
    assert coding.action(None) == STOP
    assert coding.action({"linear": "fast"}) == STOP  # non-numbers are ignored, not guessed


def test_gripper_state_is_optional_and_sticky() -> None:
    with_grip = EventCoding(n_sectors=1)
    without = EventCoding(n_sectors=1, include_gripper=False)
    cmd = {"linear": 0.2, "gripper": "closed"}
    assert with_grip.encode(None, cmd).gripper == "closed"
    assert without.encode(None, cmd).gripper == ""
    # a later /cmd without the field keeps the last known state when it is passed in
    assert with_grip.encode(None, {"linear": 0.2}, gripper="closed").gripper == "closed"
    assert with_grip.encode(None, {"linear": 0.2}).gripper == "unknown"


def test_action_of_events_and_plain_symbols() -> None:
    assert action_of(Event((1, 2), "open", "left")) == "left"
    assert action_of(((1, 2), "open", "left")) == "left"  # as read back from a file
    assert action_of("A") == "A"


# ---------------------------------------------------------------- coding (de)serialisation


def test_coding_round_trips_through_json() -> None:
    coding = EventCoding(n_sectors=7, range_edges=(0.2, 0.4), include_gripper=False, angular_threshold=0.3)
    again = EventCoding.from_dict(json.loads(json.dumps(coding.to_dict())))
    assert again == coding


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"version": 2}, "newer"),
        ({"n_sectors": -1}, "n_sectors"),
        ({"range_edges": [1.0, 0.5]}, "strictly increasing"),
        ({"range_edges": [0.0]}, "positive"),
        ({"range_edges": "far"}, "list of numbers"),
        ({"bins": 3}, "unknown key"),
        ({"include_gripper": "yes"}, "true or false"),
        ({"linear_threshold": 0}, "positive"),
        ([1, 2], "mapping"),
    ],
)
def test_bad_coding_is_a_one_line_error(data: object, message: str) -> None:
    with pytest.raises(SemnetError, match=message) as info:
        EventCoding.from_dict(data, source="net.yaml")
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("net.yaml: ")


# ---------------------------------------------------------------- resampling a stream


def msg(topic: str, t: float, **body: object) -> LogMessage:
    return LogMessage(topic, round(t * S), dict(body))


def test_resampling_uses_latest_messages_at_or_before_each_sample() -> None:
    coding = EventCoding(n_sectors=1, range_edges=(1.0,))
    stream = [
        msg("/scan", 0.0, ranges=[0.5]),  # t0 = 0: sample 0 sees this scan, no command
        msg("/cmd", 0.1, linear=0.3, gripper="open"),  # exactly at sample 1
        msg("/rfid", 0.15, tags=[]),
        msg("/scan", 0.25, ranges=[2.0]),  # between samples 2 and 3
        msg("/cmd", 0.3, angular=1.0),  # gripper not repeated: stays open
        msg("/pose", 0.42, x=0.0),  # last message: the last sample is the first at or after it, 0.5
    ]
    events = events_from_messages(stream, 10.0, coding)
    assert events == [
        Event((0,), "unknown", "stop"),
        Event((0,), "open", "forward"),
        Event((0,), "open", "forward"),
        Event((1,), "open", "left"),
        Event((1,), "open", "left"),
        Event((1,), "open", "left"),
    ]


def test_resampling_an_empty_stream_gives_no_events() -> None:
    assert events_from_messages([], 10.0, EventCoding()) == []


def test_resampling_refuses_out_of_order_streams() -> None:
    stream = [msg("/cmd", 1.0, linear=0.1), msg("/cmd", 0.5, linear=0.1)]
    with pytest.raises(SemnetError, match="time order"):
        events_from_messages(stream, 10.0, EventCoding())


@settings(max_examples=60, deadline=None)
@given(
    times=st.lists(st.integers(min_value=0, max_value=5 * S), min_size=1, max_size=30),
    rate=st.sampled_from([1.0, 3.0, 10.0, 30.0]),
)
def test_resampling_gives_one_event_per_period_of_the_span(times: list[int], rate: float) -> None:
    times.sort()
    stream = [LogMessage("/cmd", t, {"linear": 0.1 * (i % 3)}) for i, t in enumerate(times)]
    events = events_from_messages(stream, rate, EventCoding())
    period = round(1e9 / rate)
    assert len(events) == -(-(times[-1] - times[0]) // period) + 1  # up to the first sample >= the last message
    # each sample holds the action of the latest command at or before its time
    for k, event in enumerate(events):
        t = times[0] + k * period
        latest = max(i for i, ti in enumerate(times) if ti <= t)
        assert event.action == ("stop", "forward", "forward")[latest % 3]


def test_bad_rate_is_refused() -> None:
    with pytest.raises(ValueError):
        events_from_messages([], 0.0, EventCoding())
    with pytest.raises(ValueError):
        events_from_messages([], math.inf, EventCoding())


def test_event_distance_prefers_same_action_then_gripper_then_fewest_bins() -> None:
    from semnet_cli.lowlevel.events import event_distance

    here = Event((0, 2, 3), "open", "forward")
    assert event_distance(here, here) == (0, 0, 0)
    assert event_distance(here, Event((1, 2, 1), "open", "forward")) == (0, 0, 3)
    assert event_distance(here, Event((0, 2, 3), "closed", "forward")) == (0, 1, 0)
    assert event_distance(here, Event((0, 2, 3), "open", "left")) == (1, 0, 0)
    assert event_distance(here, Event((3, 3, 3), "open", "forward")) < event_distance(
        here, Event((0, 2, 3), "closed", "forward")
    )


@settings(max_examples=40, deadline=None)
@given(
    stamps=st.lists(
        st.tuples(st.integers(min_value=0, max_value=3 * S), st.sampled_from(["/scan", "/cmd", "/rfid"])),
        min_size=1,
        max_size=25,
    )
)
def test_one_event_per_activation_sample_from_each_samples_latest_messages(stamps: list[tuple[int, str]]) -> None:
    """The same sample grid as the activation engine (semnet_cli.core.perception.iter_samples)."""
    from semnet_cli.io.sampling import iter_samples
    from semnet_cli.lowlevel.sampler import EventSampler

    stamps.sort()
    bodies = {"/scan": lambda i: {"ranges": [0.3 * (i % 5)]}, "/cmd": lambda i: {"linear": 0.1 * (i % 2)}}
    stream = [LogMessage(topic, t, bodies.get(topic, lambda i: {"tags": []})(i)) for i, (t, topic) in enumerate(stamps)]
    coding = EventCoding(n_sectors=1)
    events = events_from_messages(stream, 10.0, coding)
    samples = list(iter_samples(stream, round(1e9 / 10.0)))
    assert len(events) == len(samples)
    sampler = EventSampler(coding)
    for event, sample in zip(events, samples):
        for m in sample.window:
            sampler.take(m)
        assert event == sampler.event()
        latest = sample.latest
        expected = coding.encode(
            latest["/scan"].msg if "/scan" in latest else None, latest["/cmd"].msg if "/cmd" in latest else None
        )
        assert event == expected


def test_events_from_a_logged_run(tmp_path) -> None:
    from semnet_cli.io.mcap_log import LogWriter
    from semnet_cli.pipelines.train_lowlevel import events_from_log

    path = tmp_path / "run.mcap"
    with LogWriter(path) as log:
        log.write("/rfid", 0, {"tags": ["E200-0001"]})
        log.write("/scan", 50_000_000, {"ranges": [0.4, 3.0], "range_max": 8.0})
        log.write("/cmd", 50_000_000, {"linear": 0.4, "angular": 0.0, "gripper": "open", "action": "forward"})
        log.write("/semnet/activation", 100_000_000, {"sample": 0, "nodes": [], "values": []})
        log.write("/cmd", 200_000_000, {"linear": 0.0, "angular": 0.0, "gripper": "closed", "action": "grasp"})
    events = events_from_log(path, 10.0, EventCoding(n_sectors=2))
    assert events == [
        Event((NO_SCAN, NO_SCAN), "unknown", "stop"),
        Event((0, 3), "open", "forward"),
        Event((0, 3), "closed", "grasp"),
    ]
