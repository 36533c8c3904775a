"""Connecting the low-level learner (PSL) to learning and performing.

``learn`` trains one PSL library per context from that context's demonstration sessions
(their /scan and /cmd, resampled at the low-level rate) and stores it in the context, with
the baselines fitted on the same events; the event coding and the controller's settings
are stored once, in the network's ``low_level`` block, since all libraries must read the
same events to be compared by behaviour recognition.

The low-level block has a sampling ``rate`` of its own (default 10 Hz), apart from the
activation rate: the high-level contexts change over seconds (the paper's demo samples them
at 1 Hz), sensory-motor control needs a tenth of a second. A block without ``rate`` (an
older network file) samples at the activation rate, as it was learned. ``events:
changes`` keeps one event per change of the binned state (:func:`events.drop_repeats`);
``samples`` keeps one per sample.

The history sessions, too, are the tutor driving the robot: their events train the
*normal-state* library (``low_level.normal``), which drives the robot when no context is a
candidate (see :class:`semnet_cli.lowlevel.control.ContextController`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from semnet_cli.core.learning import Context
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import summarize
from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.baselines import Baselines
from semnet_cli.lowlevel.coding import PERCEPT_CODING, SECTOR_CODING, EventCoding
from semnet_cli.lowlevel.control import ContextController, LowLevelModel
from semnet_cli.lowlevel.events import drop_repeats, trim_idle
from semnet_cli.lowlevel.psl import PSL
from semnet_cli.lowlevel.sampler import EventSampler, events_from_log, events_from_messages

DEFAULT_MAX_LENGTH = 10
DEFAULT_RATE = 10.0
LOW_LEVEL_VERSION = 1
EVENT_MODES = ("changes", "samples")
#: The ontology classes whose tags are rooms and fixed landmarks for :func:`ontology_coding`.
ROOM_CLASS, FIXED_CLASS = "place", "furniture"


def _descends(ontology: Any, node: str, cls: str) -> bool:
    parents: dict[str, list[str]] = {}
    for link in ontology.links:
        if link.type == "is-a":
            parents.setdefault(link.a, []).append(link.b)
    seen, todo = set(), [node]
    while todo:
        n = todo.pop()
        if n == cls:
            return True
        if n not in seen:
            seen.add(n)
            todo += parents.get(n, [])
    return False


def ontology_coding(ontology: Any) -> EventCoding:
    """The event coding of a new network: :data:`semnet_cli.lowlevel.coding.PERCEPT_CODING`, with
    the room tags (tags of nodes that are-a ``place``, sorted) and the fixed landmarks'
    tags (``furniture``) from the ontology. An ontology without a ``place`` class gets
    :data:`SECTOR_CODING` (the percept features need to know which tags are rooms)."""
    from dataclasses import replace

    if ontology is None or ROOM_CLASS not in getattr(ontology, "node_ids", ()):
        return SECTOR_CODING
    rooms = sorted(t for t, nodes in ontology.tags.items() if any(_descends(ontology, n, ROOM_CLASS) for n in nodes))
    fixed = sorted(t for t, nodes in ontology.tags.items() if any(_descends(ontology, n, FIXED_CLASS) for n in nodes))
    if not rooms:
        return SECTOR_CODING
    return replace(PERCEPT_CODING, room_tags=tuple(rooms), fixed_tags=tuple(fixed))


def default_low_level(rate: float | None = None, ontology: Any = None) -> dict[str, Any]:
    """The shared low-level settings of a new network."""
    return {
        "version": LOW_LEVEL_VERSION,
        "rate": float(DEFAULT_RATE if rate is None else rate),
        "events": "changes",
        "coding": ontology_coding(ontology).to_dict(),
        "max_length": DEFAULT_MAX_LENGTH,
        "half_life": 10.0,
        "arbitration": "recognised",
        "unknown": "nearest_sensory",
        "attend": True,
    }


def check_rate(rate: float | None, what: str = "--psl-rate") -> None:
    """A low-level rate must be a positive, finite number of samples per second."""
    if rate is not None and (
        isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (math.isfinite(rate) and rate > 0)
    ):
        raise SemnetError(f"{what} must be a positive number of samples per second, got {rate!r}")


def low_level_rate(settings: dict[str, Any], activation_rate: float) -> float:
    """The rate a low-level block samples at (an older block without one: the activation rate)."""
    rate = settings.get("rate", activation_rate)
    check_rate(rate, "low_level rate")
    return float(rate)


def _has_commands(path: str) -> bool:
    return any(t.topic == "/cmd" and t.count > 0 for t in summarize(path).topics)


def session_events(path: str, rate: float, coding: EventCoding, mode: str) -> list[Any]:
    """The low-level events of one session log, as PSL is trained on them."""
    events = events_from_log(path, rate, coding)
    return drop_repeats(events) if mode == "changes" else events


def _settings(network: Any, rate: float | None) -> dict[str, Any]:
    check_rate(rate)
    if network.low_level is None:
        network.low_level = default_low_level(rate, getattr(network, "ontology", None))
        return network.low_level
    settings = network.low_level
    current = low_level_rate(settings, network.params.rate)
    if rate is not None and float(rate) != current:
        raise SemnetError(
            f"the network's PSL libraries sample at {current:g} Hz, not {float(rate):g} Hz; "
            "use --replace to learn a new network, or the same --psl-rate"
        )
    settings.setdefault("rate", current)
    if settings.get("events", "samples") not in EVENT_MODES:
        raise SemnetError(f"low_level events must be one of {', '.join(EVENT_MODES)}", network.source)
    return settings


def train_low_level(
    network: Any,
    contexts: list[Context],
    by_behavior: dict[str, list[str]],
    history: list[str] | None = None,
    rate: float | None = None,
) -> list[str]:
    """Train the PSL library of each newly learned context from its demonstration sessions
    (``by_behavior``: behaviour -> session paths), and the normal-state library from the
    history sessions, at the low-level rate; returns warnings."""
    warnings: list[str] = []
    settings = _settings(network, rate)
    rate_hz = float(settings["rate"])
    mode = str(settings.get("events", "samples"))
    coding = EventCoding.from_dict(settings["coding"], network.source)
    max_length = int(settings["max_length"])
    for context in contexts:
        usable = [p for p in by_behavior.get(context.name, []) if _has_commands(p)]
        if not usable:
            warnings.append(f"context '{context.name}': its demonstrations hold no /cmd, so it has no PSL library")
            context.psl = None
            continue
        context.psl = _library_block([trim_idle(session_events(p, rate_hz, coding, mode)) for p in usable], max_length)
    usable_history = [p for p in (history or []) if _has_commands(p)]
    normal = [session_events(p, rate_hz, coding, mode) for p in usable_history]
    if usable_history and settings.get("attend", False):
        normal += _before_contexts(
            network, [p for ps in by_behavior.values() for p in ps if _has_commands(p)], rate_hz, coding, mode
        )
    if normal:
        settings["normal"] = _library_block(normal, max_length)
    return warnings


def _before_contexts(network: Any, demos: list[str], rate: float, coding: EventCoding, mode: str) -> list[list[Any]]:
    """The part of each demonstration before any context of the network was a candidate.

    The tutor was then acting in what the robot would see as the normal state (no context
    triggered yet: for the demo, approaching an object whose tag has just been read), so
    these events train the normal-state library beside the history sessions. Activation
    runs over the session as ``perform`` would (same parameters and sampling)."""
    from semnet_cli.core.activation import ActivationEngine
    from semnet_cli.core.perception import Perception, iter_samples
    from semnet_cli.io.mcap_log import RAW_TOPICS, read_messages

    arrays = [(network.weight_arrays(n), c.a_max, c.threshold) for n, c in sorted(network.contexts.items())]
    out = []
    for path in sorted(demos):
        messages = list(read_messages(path, RAW_TOPICS))
        if not messages:
            continue
        perception = Perception(network.ontology, network.params, path)
        engine = ActivationEngine(network.ontology, network.params)
        engine.reset()
        start = None
        for sample in iter_samples(iter(messages), network.params.period_ns):
            sources, stimulus = perception.sources(sample)
            engine.step(sources, stimulus)
            if any(
                a_max > 0 and float(weights @ engine.activation[index]) / a_max >= threshold
                for (index, weights), a_max, threshold in arrays
            ):
                start = sample.t_ns
                break
        if start is None:
            continue
        prefix = [m for m in messages if m.t_ns < start]
        if prefix:
            events = events_from_messages(prefix, rate, coding)
            out.append(drop_repeats(events) if mode == "changes" else events)
    return out


def _library_block(sequences: list[list[Any]], max_length: int) -> dict[str, Any]:
    library = PSL(max_length=max_length).fit(sequences)
    return {
        "library": psl_format.to_dict(library),
        "baselines": Baselines.fit(sequences).to_dict(),
        "events": sum(len(s) for s in sequences),
        "hypotheses": library.size,
    }


@dataclass
class LowLevel:
    """What ``perform`` and the closed loop need of the low-level controller."""

    coding: EventCoding
    controller: ContextController
    baselines: dict[str, Baselines]
    sizes: dict[str, int] = field(default_factory=dict)
    rate: float = DEFAULT_RATE  #: samples per second of the low-level events
    changes_only: bool = False  #: True: the controller steps only when the event changes

    @property
    def period_ns(self) -> int:
        return max(1, round(1e9 / self.rate))


def model_from_network(network: Any) -> LowLevel | None:
    """The controller of a network whose every context has a PSL library, else None."""
    if network.low_level is None or not network.contexts:
        return None
    if any(ctx.psl is None for ctx in network.contexts.values()):
        return None
    settings = network.low_level
    try:
        coding = EventCoding.from_dict(settings.get("coding"), network.source)
        libraries = {
            name: psl_format.from_dict(ctx.psl["library"], network.source) for name, ctx in network.contexts.items()
        }
        baselines = {
            name: Baselines.from_dict(ctx.psl["baselines"], network.source) for name, ctx in network.contexts.items()
        }
        normal = psl_format.from_dict(settings["normal"]["library"], network.source) if "normal" in settings else None
    except (KeyError, TypeError) as exc:
        raise SemnetError(f"broken PSL block in network file ({exc})", network.source) from None
    mode = settings.get("events", "samples")
    if mode not in EVENT_MODES:
        raise SemnetError(f"low_level events must be one of {', '.join(EVENT_MODES)}, got {mode!r}", network.source)
    model = LowLevelModel(
        coding,
        libraries,
        next(iter(baselines.values())),
        half_life=float(settings.get("half_life", 10.0)),
        arbitration=str(settings.get("arbitration", "recognised")),
        unknown=str(settings.get("unknown", "nearest")),
        normal=normal,
        attend=1 if settings.get("attend", False) and coding.object_edges else 0,
    )
    sizes = {n: lib.size for n, lib in libraries.items()}
    return LowLevel(
        coding, model.controller(), baselines, sizes, low_level_rate(settings, network.params.rate), mode == "changes"
    )


@dataclass(frozen=True)
class Tick:
    """One low-level sample: its event, the controller's decision, and whether it stepped."""

    t_ns: int
    event: Any
    decision: Any  #: a :class:`semnet_cli.lowlevel.control.Decision`
    new_event: bool  #: False when the event repeated the last one (``events: changes``)


@dataclass
class TickGrid:
    """The low-level sample times of one run: ``t0 + k * period`` (``t0``: the run's first
    message), as :func:`semnet_cli.lowlevel.sampler.events_from_messages` samples for training."""

    period_ns: int
    t0_ns: int | None = None
    count: int = 0
    last_emitted_ns: int | None = None

    @property
    def next_ns(self) -> int:
        assert self.t0_ns is not None
        return self.t0_ns + self.count * self.period_ns

    def start(self, t0_ns: int) -> None:
        self.t0_ns, self.count, self.last_emitted_ns = t0_ns, 0, None

    def due(self, t_ns: int, inclusive: bool) -> Iterator[int]:
        """The sample times before ``t_ns`` (or at it, when ``inclusive``) not yet given out."""
        if self.t0_ns is None:
            return
        while self.next_ns < t_ns or (inclusive and self.next_ns == t_ns):
            self.last_emitted_ns = self.next_ns
            self.count += 1
            yield self.last_emitted_ns

    def final(self, last_message_ns: int) -> int | None:
        """The closing sample (the first at or after the run's last message), when still due."""
        if self.t0_ns is None or (self.last_emitted_ns is not None and self.last_emitted_ns >= last_message_ns):
            return None
        self.last_emitted_ns = self.next_ns
        self.count += 1
        return self.last_emitted_ns


class LowLevelDriver:
    """Runs a :class:`LowLevel` controller tick by tick, as ``learn`` sampled its events.

    Feed every message with :meth:`take` (time order); at each low-level sample call
    :meth:`tick` with the candidate contexts of the latest activation sample. With one
    event per change, a repeated event does not step the controller: the last decision
    stands, unless the candidate contexts changed (then it is taken again on the same
    events), so a context that triggers while the robot's state stays the same still
    takes over at once.
    """

    def __init__(self, low: LowLevel) -> None:
        self.low = low
        self.sampler = EventSampler(low.coding)
        self._last_event: Any = None
        self._last_candidates: tuple[str, ...] | None = None
        self._decision: Any = None

    def reset(self) -> None:
        """A new run: forget the stream and the controller's history."""
        self.sampler.reset()
        self.low.controller.reset()
        self._last_event = self._decision = self._last_candidates = None

    def take(self, message: Any) -> None:
        self.sampler.take(message)

    def tick(self, t_ns: int, candidates: dict[str, float]) -> Tick:
        event = self.sampler.event(t_ns)
        names = tuple(sorted(candidates))
        new = self._decision is None or not self.low.changes_only or event != self._last_event
        if new:
            self._decision = self.low.controller.step(event, candidates)
        elif names != self._last_candidates:
            self._decision = self.low.controller.decide(candidates)
        self._last_event, self._last_candidates = event, names
        return Tick(t_ns, event, self._decision, new)
