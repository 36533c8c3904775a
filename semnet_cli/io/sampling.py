"""The one sampling grid of semnet (docs/model.md §4): when samples fall in a stream of messages.

A run is sampled at ``t0 + k * period`` (``t0``: its first message, ``period``: whole
nanoseconds), and its last sample is the first one at or after its last message. Sample k
gathers the messages with times in (t_{k-1}, t_k]. Recording, learning, performing (the
activation grid) and the low-level controller (its own grid, at its own rate) all sample
through :class:`SampleGrid`, so a session gives PSL exactly the events that ``perform``
will see.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.topics import RFID_TOPIC


def period_ns(rate_hz: float) -> int:
    """The sampling period of ``rate_hz`` in whole nanoseconds (at least 1)."""
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate must be a positive number of samples per second, got {rate_hz}")
    return max(1, round(NS_PER_S / rate_hz))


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
        while self.next_ns < t_ns or (inclusive and self.next_ns == t_ns):
            self.last_emitted_ns = self.next_ns
            self.count += 1
            yield self.last_emitted_ns

    def final(self, last_message_ns: int) -> int | None:
        """The run's closing sample (the first at or after its last message), unless given out already."""
        if self.t0_ns is None or (self.last_emitted_ns is not None and self.last_emitted_ns >= last_message_ns):
            return None
        self.last_emitted_ns = self.next_ns
        self.count += 1
        return self.last_emitted_ns


@dataclass
class Sample:
    """One sample: its number, time, the RFID scans of its window, and the latest other messages."""

    index: int
    t_ns: int
    scans: list[LogMessage]
    latest: dict[str, LogMessage]
    window: list[LogMessage] = field(default_factory=list)


def iter_samples(messages: Iterable[LogMessage], period: int) -> Iterator[Sample]:
    """Group a time-ordered message stream into the samples of the grid (module docstring).

    ``latest`` holds, per topic, the newest message at or before the sample time (so the
    low-level learner sees the current /scan and /cmd); ``window`` all messages of the
    sample's window in order.
    """
    grid = SampleGrid(period)
    latest: dict[str, LogMessage] = {}
    window: list[LogMessage] = []
    last_ns = 0
    for message in messages:
        if not grid.started:
            grid.start(message.t_ns)
        for t_ns in grid.due(message.t_ns):
            yield _sample(grid.count - 1, t_ns, window, latest)
            window = []
        window.append(message)
        latest[message.topic] = message
        last_ns = message.t_ns
    closing = grid.final(last_ns)
    if closing is not None:
        yield _sample(grid.count - 1, closing, window, latest)


def _sample(index: int, t_ns: int, window: list[LogMessage], latest: dict[str, LogMessage]) -> Sample:
    return Sample(index, t_ns, [m for m in window if m.topic == RFID_TOPIC], dict(latest), window)
