"""The one sampling grid of semnet (docs/model.md §4): when samples fall in a stream of messages.

A run is sampled at ``t0 + k * period`` (``t0``: its first message, ``period``: whole
nanoseconds), and its last sample is the first one at or after its last message. Sample k
gathers the messages with times in (t_{k-1}, t_k]. Recording, learning, performing (the
activation grid) and the low-level controller (its own grid, at its own rate) all sample
through :class:`SampleGrid`, so a session gives PSL exactly the events that ``perform``
will see.

Bounds (docs/model.md §4, "Sampling grid"), so that no input makes a run endless: a rate
lies in [:data:`MIN_RATE_HZ`, :data:`MAX_RATE_HZ`]; a message time may not exceed
:data:`MAX_TIME_NS`; and a silence longer than :data:`MAX_GAP_NS` (no message on any
topic) ends the run and starts a new one at the next message (:attr:`Sample.segment`
counts them), instead of one sample per period through the gap: a clock jump from 0 to
1.7e9 s (seconds since the epoch) costs two samples, not seventeen billion. Memory is
bounded whatever the times do: a sample's window holds at most
:data:`MAX_WINDOW_MESSAGES` messages and a run at most :data:`MAX_TOPICS` topics; a
message beyond either is dropped and counted (:attr:`Sample.dropped`), so a live stream
whose ``t`` stops advancing costs a bounded window, not all its messages.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.stop import stop_requested
from semnet_cli.io.topics import RFID_TOPIC

#: Sampling rates semnet accepts, in samples per second: the sensors run at about 10 Hz.
MIN_RATE_HZ = 0.001
MAX_RATE_HZ = 1000.0
#: The longest silence within one run; a longer one starts a new run (module docstring).
MAX_GAP_NS = 600 * NS_PER_S
#: The latest message time semnet handles (2^62 ns, about 146 years after time 0).
MAX_TIME_NS = 2**62
#: The most messages one sample gathers (a 1 kHz topic at the lowest rate is 1,000,000 a
#: sample: such a window is far beyond any robot's; module docstring).
MAX_WINDOW_MESSAGES = 50_000
#: The most distinct topics one run carries.
MAX_TOPICS = 1024


def rate_problem(rate_hz: object) -> str | None:
    """What is wrong with a sampling rate (None: nothing), as the end of a sentence."""
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)) or not math.isfinite(rate_hz):
        return f"must be a number of samples per second, got {rate_hz!r}"
    if not MIN_RATE_HZ <= rate_hz <= MAX_RATE_HZ:
        what = "positive number" if rate_hz <= 0 else "number"
        return f"must be a {what} of samples per second from {MIN_RATE_HZ:g} to {MAX_RATE_HZ:g}, got {rate_hz:g}"
    return None


def period_ns(rate_hz: float) -> int:
    """The sampling period of ``rate_hz`` in whole nanoseconds (rates out of bounds: ValueError)."""
    problem = rate_problem(rate_hz)
    if problem is not None:
        raise ValueError(f"rate {problem}")
    return max(1, round(NS_PER_S / rate_hz))


def check_time(message: LogMessage) -> None:
    """Refuse a message time beyond :data:`MAX_TIME_NS` (a one-line error naming the input)."""
    if message.t_ns > MAX_TIME_NS:
        raise SemnetError(
            f"{message.topic} at {message.t_ns / NS_PER_S:.6g} s: a time beyond the latest semnet handles "
            f"({MAX_TIME_NS / NS_PER_S:.6g} s after time 0)",
            message.origin,
        )


@dataclass
class SampleGrid:
    """The sample times of one run, given out in order: ``t0 + k * period_ns``."""

    period_ns: int
    t0_ns: int | None = None
    count: int = 0  #: samples given out so far
    last_emitted_ns: int | None = None

    @property
    def started(self) -> bool:
        return self.t0_ns is not None

    @property
    def next_ns(self) -> int:
        """The time of the next sample to give out."""
        if self.t0_ns is None:
            raise RuntimeError("the grid has not started: call start() with the run's first message time")
        return self.t0_ns + self.count * self.period_ns

    def start(self, t0_ns: int) -> None:
        """Begin a run whose first message is at ``t0_ns`` (the first sample's time)."""
        self.t0_ns, self.count, self.last_emitted_ns = t0_ns, 0, None

    def due(self, t_ns: int, inclusive: bool = False) -> Iterator[int]:
        """The sample times before ``t_ns`` (or at it, when ``inclusive``) not yet given out."""
        if self.t0_ns is None:
            return
        while self.is_due(t_ns, inclusive):
            yield self.emit()

    def is_due(self, t_ns: int, inclusive: bool = False) -> bool:
        """Whether :meth:`due` would give out a time (a caller can ask before making the
        generator, which most calls would make for nothing)."""
        next_ns = self.next_ns
        return next_ns < t_ns or (inclusive and next_ns == t_ns)

    def emit(self) -> int:
        """Give out the next sample time (the caller has found it due: a loop over
        :attr:`next_ns` costs no generator per sample, which most messages make none due)."""
        self.last_emitted_ns = self.next_ns
        self.count += 1
        return self.last_emitted_ns

    def final(self, last_message_ns: int) -> int | None:
        """The run's closing sample (the first at or after its last message), unless given out already."""
        if self.t0_ns is None or (self.last_emitted_ns is not None and self.last_emitted_ns >= last_message_ns):
            return None
        return self.emit()


@dataclass
class Sample:
    """One sample: its number, time, the RFID scans of its window, and the latest other messages."""

    index: int
    t_ns: int
    scans: list[LogMessage]
    latest: dict[str, LogMessage]
    window: list[LogMessage] = field(default_factory=list)
    segment: int = 0  #: which stretch of the input between gaps longer than MAX_GAP_NS (module docstring)
    gap_ns: int = 0  #: on a segment's first sample, the silence before it
    dropped: int = 0  #: messages of its window dropped: beyond MAX_WINDOW_MESSAGES or MAX_TOPICS


def iter_samples(messages: Iterable[LogMessage], period: int, max_gap_ns: int = MAX_GAP_NS) -> Iterator[Sample]:
    """Group a time-ordered message stream into the samples of the grid (module docstring).

    ``latest`` holds, per topic, the newest message at or before the sample time (so the
    low-level learner sees the current /scan and /cmd); ``window`` all messages of the
    sample's window in order. A silence longer than ``max_gap_ns`` closes the segment
    (its closing sample) and starts the next one, on a fresh grid, at the next message.
    The stream ends early when a stop is requested (:mod:`semnet_cli.io.stop`).
    """
    grid = SampleGrid(period)
    latest: dict[str, LogMessage] = {}
    window: list[LogMessage] = []
    last_ns = 0
    segment, gap_ns, dropped = 0, 0, 0
    next_ns: int | None = None  # grid.next_ns, kept here: only a sample or a new segment moves it
    for message in messages:
        t_ns = message.t_ns
        if t_ns > MAX_TIME_NS:
            check_time(message)
        if next_ns is None:
            grid.start(t_ns)
            next_ns = grid.next_ns
        elif t_ns - last_ns > max_gap_ns:
            closing = grid.final(last_ns)
            if closing is not None:
                yield _sample(grid.count - 1, closing, window, latest, segment, gap_ns, dropped)
            window, latest, dropped = [], {}, 0
            segment, gap_ns = segment + 1, t_ns - last_ns
            grid.start(t_ns)
            next_ns = grid.next_ns
        while next_ns < t_ns:  # (most messages make no sample due)
            yield _sample(grid.count, grid.emit(), window, latest, segment, gap_ns, dropped)
            window, gap_ns, dropped = [], 0, 0
            next_ns = grid.next_ns
        if len(window) >= MAX_WINDOW_MESSAGES or (len(latest) >= MAX_TOPICS and message.topic not in latest):
            dropped += 1
        else:
            window.append(message)
            latest[message.topic] = message
        last_ns = t_ns
        if stop_requested():
            break
    closing = grid.final(last_ns)
    if closing is not None:
        yield _sample(grid.count - 1, closing, window, latest, segment, gap_ns, dropped)


def _sample(
    index: int,
    t_ns: int,
    window: list[LogMessage],
    latest: dict[str, LogMessage],
    segment: int,
    gap_ns: int,
    dropped: int,
) -> Sample:
    scans = [m for m in window if m.topic == RFID_TOPIC]
    return Sample(index, t_ns, scans, dict(latest), window, segment, gap_ns, dropped)
