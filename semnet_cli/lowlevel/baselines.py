"""The baselines PSL's next-action accuracy is compared with (docs/psl.md, docs/model.md §7).

* :class:`MostFrequentAction` always predicts the action seen most often in training;
* :class:`MarkovAction` is a first-order Markov predictor of the next action, on the
  whole event e[t] (``on="event"``) or on the action a[t] alone (``on="action"``).

:class:`Baselines` fits all three on the same demonstrations as a context's PSL library
and is stored beside it (the ``baselines`` key of a ``psl`` block), so that ``perform``
scores all of them on a new log.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel.events import STOP, Event, action_of
from semnet_cli.lowlevel.psl_format import PSL_FORMAT_VERSION, event_from_json, event_to_json

ON_STATES = ("event", "action")


class MostFrequentAction:
    """Baseline: always predict the action seen most often in training (ties: first seen)."""

    def fit(self, sequences: Iterable[Sequence[Hashable]]) -> MostFrequentAction:
        counts: Counter[Any] = Counter()
        for sequence in sequences:
            counts.update(action_of(e) for e in sequence)
        self.action_ = counts.most_common(1)[0][0] if counts else STOP
        return self

    def predict_actions(self, sequence: Sequence[Hashable]) -> list[Any]:
        """``out[t]`` predicts the action of ``sequence[t + 1]``."""
        return [self.action_] * len(sequence)


class MarkovAction:
    """Baseline: a first-order Markov predictor of the next action.

    ``on="event"`` (default) predicts action[t+1] from the whole event e[t] (its sensory
    part and action), the same information PSL's one-event hypotheses use; ``on="action"``
    from action[t] alone. Each state predicts the action that most often followed it in
    training (ties: the one seen first); an unseen state predicts the most frequent action.
    """

    def __init__(self, on: str = "event") -> None:
        self.on = on

    def validate_params(self) -> None:
        """Raise ValueError when ``on`` is neither ``"event"`` nor ``"action"`` (:meth:`fit` calls it)."""
        if self.on not in ON_STATES:
            raise ValueError(f"on must be 'event' or 'action', got {self.on!r}")

    def _state(self, event: Any) -> Any:
        return event if self.on == "event" else action_of(event)

    def fit(self, sequences: Iterable[Sequence[Hashable]]) -> MarkovAction:
        self.validate_params()
        sequences = [list(s) for s in sequences]
        table: dict[Any, Counter[Any]] = {}
        for sequence in sequences:
            for a, b in zip(sequence, sequence[1:]):
                table.setdefault(self._state(a), Counter())[action_of(b)] += 1
        self.table_ = {state: counts.most_common(1)[0][0] for state, counts in table.items()}
        self.default_ = MostFrequentAction().fit(sequences).action_
        return self

    def predict_actions(self, sequence: Sequence[Hashable]) -> list[Any]:
        """``out[t]`` predicts the action of ``sequence[t + 1]``."""
        return [self.predict_next(e) for e in sequence]

    def predict_next(self, event: Hashable) -> Any:
        """The action predicted to follow ``event``."""
        return self.table_.get(self._state(event), self.default_)


class BaselineCounts:
    """What the baselines count, gathered as the events stream past (:meth:`observe`), so
    that they are fitted in the same single pass as PSL (docs/performance.md)."""

    def __init__(self) -> None:
        self.actions: Counter[Any] = Counter()
        self.by_event: dict[Any, Counter[Any]] = {}
        self.by_action: dict[Any, Counter[Any]] = {}
        self.events = 0

    def observe(self, sequence: Iterable[Hashable]) -> Iterator[Hashable]:
        """The events of one demonstration, passed through while counted."""
        previous: Any = None
        first = True
        for event in sequence:
            action = action_of(event)
            self.actions[action] += 1
            if not first:
                self.by_event.setdefault(previous, Counter())[action] += 1
                self.by_action.setdefault(action_of(previous), Counter())[action] += 1
            previous, first = event, False
            self.events += 1
            yield event


BASELINE_NAMES = ("most_frequent", "markov_event", "markov_action")


@dataclass
class Baselines:
    """The two baselines of the next-action accuracy, fitted on the same demonstrations as
    PSL and storable beside it, so that ``perform`` can score all three on a new log."""

    most_frequent: MostFrequentAction
    markov_event: MarkovAction
    markov_action: MarkovAction

    @classmethod
    def fit(cls, sequences: Iterable[Sequence[Hashable]]) -> Baselines:
        sequences = [list(s) for s in sequences]
        return cls(
            MostFrequentAction().fit(sequences),
            MarkovAction("event").fit(sequences),
            MarkovAction("action").fit(sequences),
        )

    def predict_next(self, event: Hashable) -> dict[str, Any]:
        """Each baseline's prediction of the action after ``event``."""
        return {
            "most_frequent": self.most_frequent.action_,
            "markov_event": self.markov_event.predict_next(event),
            "markov_action": self.markov_action.predict_next(event),
        }

    @classmethod
    def from_counts(cls, counts: BaselineCounts) -> Baselines:
        """The baselines of the events a :class:`BaselineCounts` has seen: exactly
        :meth:`fit` on the same sequences, without holding them."""
        most = MostFrequentAction()
        most.action_ = counts.actions.most_common(1)[0][0] if counts.actions else STOP
        markov = []
        for on, table in (("event", counts.by_event), ("action", counts.by_action)):
            m = MarkovAction(on)
            m.table_ = {state: c.most_common(1)[0][0] for state, c in table.items()}
            m.default_ = most.action_
            markov.append(m)
        return cls(most, markov[0], markov[1])

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the Markov tables as ``[state, action]`` pairs in first-seen order."""
        states = list(self.markov_event.table_)
        return {
            "version": PSL_FORMAT_VERSION,
            "most_frequent": event_to_json(self.most_frequent.action_),
            "event_kind": "event" if all(isinstance(e, Event) for e in states) else "plain",
            "markov_event": [[event_to_json(k), event_to_json(v)] for k, v in self.markov_event.table_.items()],
            "markov_action": [[event_to_json(k), event_to_json(v)] for k, v in self.markov_action.table_.items()],
        }

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> Baselines:
        def fail(message: str) -> SemnetError:
            return SemnetError(f"PSL baselines: {message}", source)

        if not isinstance(data, Mapping):
            raise fail("must be a mapping")
        version = data.get("version")
        if isinstance(version, bool) or not isinstance(version, int) or version < 1:
            raise fail(f"version must be a whole number >= 1, got {version!r}")
        if version > PSL_FORMAT_VERSION:
            raise fail(f"version {version} is newer than this semnet reads ({PSL_FORMAT_VERSION}); upgrade semnet")
        kind = data.get("event_kind", "plain")
        tables = []
        for name, as_events in (("markov_event", kind == "event"), ("markov_action", False)):
            pairs = data.get(name)
            if not isinstance(pairs, list) or not all(isinstance(p, list) and len(p) == 2 for p in pairs):
                raise fail(f"{name} must be a list of [state, action] pairs")
            table = {}
            for state, action in pairs:
                state = event_from_json(state)
                if as_events:
                    if not (isinstance(state, tuple) and len(state) == 3 and isinstance(state[0], tuple)):
                        raise fail(f"state {state!r} is not [sectors, gripper, action]")
                    state = Event(*state)
                table[state] = event_from_json(action)
            tables.append(table)
        most = MostFrequentAction()
        most.action_ = event_from_json(data.get("most_frequent", STOP))
        markovs = []
        for on, table in zip(("event", "action"), tables):
            m = MarkovAction(on)
            m.table_, m.default_ = table, most.action_
            markovs.append(m)
        return cls(most, markovs[0], markovs[1])
