"""Next-action accuracy: how often PSL, and its baselines, predict the tutor's next command
(docs/psl.md, "Measured"; docs/model.md §7).

* :func:`evaluate_actions` scores a fitted PSL on a held-out sequence beside both
  baselines fitted on the training sequences (``bench/``, the tests);
* :class:`ActionAccuracy` scores the controller and the baselines of the context in
  control while ``perform`` streams a log, with counters only.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from semnet_cli.lowlevel.baselines import BASELINE_NAMES, Baselines, MarkovAction, MostFrequentAction
from semnet_cli.lowlevel.events import action_of
from semnet_cli.lowlevel.psl import PSL


def action_accuracy(predicted: Sequence[Any], sequence: Sequence[Hashable]) -> float:
    """Share of ``t`` in ``0 .. n-2`` with ``predicted[t] == action(sequence[t + 1])``."""
    n = len(sequence) - 1
    if n <= 0:
        return 0.0
    return sum(1 for p, e in zip(predicted, sequence[1:]) if p == action_of(e)) / n


def psl_actions(model: PSL, sequence: Sequence[Hashable]) -> list[Any]:
    """PSL's next-action predictions along ``sequence`` (the fallback when nothing matches)."""
    fallback = model.fallback_action
    return [fallback if e is None else action_of(e) for e in model.predict_sequence(sequence)]


@dataclass(frozen=True)
class ActionEvaluation:
    """Next-action accuracy on one held-out sequence: PSL beside its baselines."""

    n_predictions: int
    psl: float
    most_frequent: float
    markov_event: float  #: first-order Markov on the whole event e[t]
    markov_action: float  #: first-order Markov on the action a[t] only
    psl_matched: float  #: share of steps where some hypothesis matched (else PSL said stop)
    library_size: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "n_predictions": self.n_predictions,
            "psl": self.psl,
            "most_frequent": self.most_frequent,
            "markov_event": self.markov_event,
            "markov_action": self.markov_action,
            "psl_matched": self.psl_matched,
            "library_size": self.library_size,
        }


def evaluate_actions(model: PSL, train: Iterable[Sequence[Hashable]], test: Sequence[Hashable]) -> ActionEvaluation:
    """Next-action accuracy of a fitted PSL on ``test``, with both baselines fitted on ``train``.

    Every predictor predicts action[t+1] from the test sequence up to and including e[t],
    for ``t = 0 .. n-2``; PSL's history starts at the beginning of ``test``.
    """
    train = [list(s) for s in train]
    test = list(test)
    predictions = model.predict_sequence(test)
    matched = sum(p is not None for p in predictions[:-1])
    n = max(0, len(test) - 1)
    return ActionEvaluation(
        n_predictions=n,
        psl=action_accuracy(psl_actions(model, test), test),
        most_frequent=action_accuracy(MostFrequentAction().fit(train).predict_actions(test), test),
        markov_event=action_accuracy(MarkovAction("event").fit(train).predict_actions(test), test),
        markov_action=action_accuracy(MarkovAction("action").fit(train).predict_actions(test), test),
        psl_matched=matched / n if n else 0.0,
        library_size=model.size,
    )


class ActionAccuracy:
    """Next-action accuracy against the tutor's commands, beside the two baselines.

    At each sample where a context is in control, its PSL proposal and the baselines of
    the same context (fitted on the same demonstrations) predict the action of the next
    sample's event; that event's action is the tutor's command.
    """

    NAMES = ("psl", *BASELINE_NAMES)

    def __init__(self) -> None:
        self.n = 0
        self.correct = dict.fromkeys(self.NAMES, 0)
        self._pending: dict[str, Any] | None = None

    def observe(self, event: Any, proposed: Any, baselines: Baselines | None) -> None:
        """Score the pending predictions against ``event``'s action, then predict from it:
        ``proposed`` is the controller's action for the next sample, ``baselines`` those of
        the context in control (None: no context in control, nothing is predicted)."""
        actual = action_of(event)
        if self._pending is not None:
            self.n += 1
            for name, predicted in self._pending.items():
                self.correct[name] += predicted == actual
        self._pending = None if baselines is None else {"psl": proposed, **baselines.predict_next(event)}

    def reset(self) -> None:
        """Forget the pending predictions (call between two runs; the counts are kept)."""
        self._pending = None

    def summary(self) -> dict[str, Any]:
        """``{"predictions": n, "psl": acc, "most_frequent": acc, "markov_event": acc,
        "markov_action": acc}``, accuracies in [0, 1] (None with no prediction scored)."""
        out: dict[str, Any] = {"predictions": self.n}
        out.update({name: round(self.correct[name] / self.n, 12) if self.n else None for name in self.NAMES})
        return out
