"""Connecting the low-level learner (PSL) to learning and performing.

``learn`` trains one PSL library per context from that context's demonstration sessions
(their /scan and /cmd, sampled on the same grid as the activation) and stores it in the
context, with the two baselines fitted on the same events; the event coding and the
controller's settings are stored once, in the network's ``low_level`` block, since all
libraries must read the same events to be compared by behaviour recognition.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from semnet_cli.control import ContextController, LowLevelModel
from semnet_cli.errors import SemnetError
from semnet_cli.events import EventCoding, action_of, events_from_log
from semnet_cli.learning import Context
from semnet_cli.logs import summarize
from semnet_cli.psl import PSL, Baselines
from semnet_cli.record import read_session

DEFAULT_MAX_LENGTH = 10
LOW_LEVEL_VERSION = 1


def default_low_level() -> dict[str, Any]:
    """The shared low-level settings of a new network."""
    return {
        "version": LOW_LEVEL_VERSION,
        "coding": EventCoding().to_dict(),
        "max_length": DEFAULT_MAX_LENGTH,
        "half_life": 10.0,
        "arbitration": "recognised",
        "unknown": "nearest",
    }


def _has_commands(path: str) -> bool:
    return any(t.topic == "/cmd" and t.count > 0 for t in summarize(path).topics)


def train_low_level(network: Any, contexts: list[Context], demos: list[str]) -> list[str]:
    """Train the PSL library of each newly learned context; returns warnings."""
    warnings: list[str] = []
    if network.low_level is None:
        network.low_level = default_low_level()
    settings = network.low_level
    coding = EventCoding.from_dict(settings["coding"], network.source)
    by_behavior: dict[str, list[str]] = {}
    for path in demos:
        by_behavior.setdefault(read_session(path).behavior, []).append(path)
    for context in contexts:
        paths = by_behavior.get(context.name, [])
        usable = [p for p in paths if _has_commands(p)]
        if not usable:
            warnings.append(f"context '{context.name}': its demonstrations hold no /cmd, so it has no PSL library")
            context.psl = None
            continue
        sequences = [events_from_log(p, network.params.rate, coding) for p in usable]
        library = PSL(max_length=int(settings["max_length"])).fit(sequences)
        context.psl = {
            "library": library.to_dict(),
            "baselines": Baselines.fit(sequences).to_dict(),
            "events": sum(len(s) for s in sequences),
            "hypotheses": library.size,
        }
    return warnings


@dataclass
class LowLevel:
    """What ``perform`` needs of the low-level controller."""

    coding: EventCoding
    controller: ContextController
    baselines: dict[str, Baselines]
    sizes: dict[str, int] = field(default_factory=dict)


def model_from_network(network: Any) -> LowLevel | None:
    """The controller of a network whose every context has a PSL library, else None."""
    if network.low_level is None or not network.contexts:
        return None
    if any(ctx.psl is None for ctx in network.contexts.values()):
        return None
    settings = network.low_level
    try:
        coding = EventCoding.from_dict(settings.get("coding"), network.source)
        libraries = {name: PSL.from_dict(ctx.psl["library"], network.source) for name, ctx in network.contexts.items()}
        baselines = {name: Baselines.from_dict(ctx.psl["baselines"], network.source) for name, ctx in network.contexts.items()}
    except (KeyError, TypeError) as exc:
        raise SemnetError(f"broken PSL block in network file ({exc})", network.source) from None
    model = LowLevelModel(
        coding,
        libraries,
        next(iter(baselines.values())),
        half_life=float(settings.get("half_life", 10.0)),
        arbitration=str(settings.get("arbitration", "recognised")),
        unknown=str(settings.get("unknown", "nearest")),
    )
    return LowLevel(coding, model.controller(), baselines, {n: lib.size for n, lib in libraries.items()})


class ActionAccuracy:
    """Next-action accuracy against the tutor's commands, beside the two baselines.

    At each sample where a context is in control, its PSL proposal and the baselines of
    the same context (fitted on the same demonstrations) predict the action of the next
    sample's event; that event's action is the tutor's command.
    """

    NAMES = ("psl", "most_frequent", "markov_event", "markov_action")

    def __init__(self) -> None:
        self.n = 0
        self.correct = dict.fromkeys(self.NAMES, 0)
        self._pending: dict[str, Any] | None = None

    def observe(self, event: Any, proposed: Any, baselines: Baselines | None) -> None:
        actual = action_of(event)
        if self._pending is not None:
            self.n += 1
            for name, predicted in self._pending.items():
                self.correct[name] += predicted == actual
        self._pending = None if baselines is None else {"psl": proposed, **baselines.predict_next(event)}

    def reset(self) -> None:
        self._pending = None

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"predictions": self.n}
        out.update({name: round(self.correct[name] / self.n, 12) if self.n else None for name in self.NAMES})
        return out
