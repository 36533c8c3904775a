"""Stepping the low-level controller tick by tick over a message stream (docs/model.md §7,
docs/closed_loop.md).

``perform`` and the closed loop read messages in time order; at each low-level sample
time (:class:`semnet_cli.io.sampling.SampleGrid`) the :class:`LowLevelDriver` encodes the sample's event exactly as
training sampled it and lets the controller decide (:class:`Tick`).
"""

from __future__ import annotations

from dataclasses import dataclass

from semnet_cli.io.messages import LogMessage
from semnet_cli.lowlevel.control import Decision
from semnet_cli.lowlevel.events import Event
from semnet_cli.lowlevel.model import LowLevelModel
from semnet_cli.lowlevel.sampler import EventSampler


@dataclass(frozen=True)
class Tick:
    """One low-level sample: its event, the controller's decision, and whether it stepped."""

    t_ns: int
    event: Event
    decision: Decision
    new_event: bool  #: False when the event repeated the last one (``events: changes``)


class LowLevelDriver:
    """Runs the controller of a :class:`~semnet_cli.lowlevel.model.LowLevelModel` tick by
    tick, as ``learn`` sampled its events.

    Feed every message with :meth:`take` (time order); at each low-level sample call
    :meth:`tick` with the candidate contexts of the latest activation sample. With one
    event per change, a repeated event does not step the controller: the last decision
    stands, unless the candidate contexts changed (then it is taken again on the same
    events), so a context that triggers while the robot's state stays the same still
    takes over at once.
    """

    def __init__(self, model: LowLevelModel) -> None:
        self.model = model
        self.controller = model.controller()
        self.sampler = EventSampler(model.coding)
        self._changes_only = model.changes_only  # (asked at every tick)
        self._last_event: Event | None = None
        self._last_candidates: tuple[str, ...] | None = None
        self._decision: Decision | None = None

    def reset(self) -> None:
        """A new run: forget the stream and the controller's history."""
        self.sampler.reset()
        self.controller.reset()
        self._last_event = self._decision = self._last_candidates = None

    def take(self, message: LogMessage) -> None:
        self.sampler.take(message)

    def tick(self, t_ns: int, candidates: dict[str, float]) -> Tick:
        event = self.sampler.event(t_ns)
        names = tuple(sorted(candidates))
        new = self._decision is None or not self._changes_only or event != self._last_event
        if new:
            self._decision = self.controller.step(event, candidates)
        elif names != self._last_candidates:
            self._decision = self.controller.decide(candidates)
        assert self._decision is not None
        self._last_event, self._last_candidates = event, names
        return Tick(t_ns, event, self._decision, new)

    def recognise(self, candidates: dict[str, float]) -> str | None:
        """The candidate whose library predicted best so far (None without candidates)."""
        return self.controller.recognizer.recognise(candidates) if candidates else None
