"""What a run of performing reports per context (docs/model.md §6): the fields of ``perform --json``.

Shared by ``perform`` on logs and the closed loop, which summarise a run the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from semnet_cli.core.context import ContextState
from semnet_cli.io.messages import NS_PER_S


@dataclass
class ContextReport:
    """A context's summary over a run: the fields of ``perform --json``."""

    a_max: float
    threshold: float
    max_activation: float = 0.0
    max_ratio: float = 0.0
    triggered: bool = False
    first_trigger_s: float | None = None
    selected_samples: int = 0
    samples: int = 0

    def to_json(self) -> dict[str, Any]:
        return {
            "a_max": self.a_max,
            "threshold": self.threshold,
            "max_activation": round(self.max_activation, 12),
            "max_ratio": round(self.max_ratio, 12),
            "triggered": self.triggered,
            "first_trigger_s": None if self.first_trigger_s is None else round(self.first_trigger_s, 9),
            "active_fraction": round(self.selected_samples / self.samples, 12) if self.samples else 0.0,
        }


@dataclass
class Segment:
    """A stretch of samples during which one context was selected (recognised)."""

    context: str
    from_s: float
    to_s: float
    samples: int = 1

    def to_json(self) -> dict[str, Any]:
        return {
            "context": self.context,
            "from_s": round(self.from_s, 9),
            "to_s": round(self.to_s, 9),
            "samples": self.samples,
        }


def extend_recognition(segments: list[Segment], selected: str | None, sample_s: float, period_s: float) -> None:
    if selected is None:
        return
    last = segments[-1] if segments else None
    if last is not None and last.context == selected and abs(sample_s - last.to_s - period_s) < period_s / 2:
        last.to_s = sample_s
        last.samples += 1
    else:
        segments.append(Segment(selected, sample_s, sample_s))


def update_reports(
    reports: dict[str, ContextReport], states: list[ContextState], selected: str | None, sample_ns: int
) -> None:
    for state in states:
        report = reports[state.name]
        report.samples += 1
        report.max_activation = max(report.max_activation, state.activation)
        report.max_ratio = max(report.max_ratio, state.ratio)
        if state.candidate and not report.triggered:
            report.triggered = True
            report.first_trigger_s = sample_ns / NS_PER_S
        if state.name == selected:
            report.selected_samples += 1


def controller_json(
    contexts: dict[str, ContextReport],
    recognition: list[Segment],
    actions: dict[str, int],
    fallbacks: int,
    normal_ticks: int,
) -> dict[str, Any]:
    """The controller's part of a driven run's summary, in the order ``perform --sim --json``
    and ``perform --live --drive --json`` print it: the contexts, which behaviour was
    recognised when, the actions taken, and how often the normal state or a fallback acted."""
    return {
        "contexts": {name: report.to_json() for name, report in contexts.items()},
        "controller": "psl",
        "recognition": [segment.to_json() for segment in recognition],
        "actions": dict(sorted(actions.items())),
        "fallbacks": fallbacks,
        "normal_ticks": normal_ticks,
    }


def contexts_message(states: list[ContextState], selected: str | None, sample_no: int) -> dict[str, Any]:
    """The /semnet/contexts message of one activation sample."""
    return {
        "sample": sample_no,
        "selected": selected,
        "contexts": {
            s.name: {
                "activation": round(s.activation, 12),
                "ratio": round(s.ratio, 12),
                "candidate": s.candidate,
                "selected": s.name == selected,
            }
            for s in states
        },
    }
