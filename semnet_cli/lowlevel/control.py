"""How the learned contexts steer PSL: context-biased action selection and behaviour recognition.

docs/model.md §7: each learned context owns the PSL library of its demonstrations, and the
active context biases action selection, so that actions uncommon in the present context
are inhibited; among several candidate contexts, the one whose library best predicted the
recent sensory-motor events is chosen.

* :func:`propose_action` — the bias. With one candidate context only its library proposes.
  With several, each candidate ``c`` whose library has a matching hypothesis votes for
  that hypothesis' action with weight ``w_c × confidence``, where ``w_c`` is the weight the
  caller gives the context (semnet passes ``ratio_c = A_c / A_max_c``, comparable across
  contexts, docs/model.md §6); the action with the largest total wins (ties: the larger
  single vote, then the action's name). Libraries of non-candidate contexts never vote.
* :class:`BehaviourRecognizer` — the recognition. After each observed event, every library
  is scored on whether it predicted that event (the whole sensory-motor event, not just
  its action), and the score is an exponentially weighted hit rate
  ``score = Σ λ^(age) hit / Σ λ^(age)`` with ``λ = 2^(-1/half_life)``, ``half_life`` in
  samples; normalising by the weight sum keeps a young score unbiased.
* :class:`ContextController` — both together, one call per sample, as ``perform`` needs.

What a network file stores for the controller (the event coding, one library per context,
the baselines, the settings) is :class:`semnet_cli.lowlevel.model.LowLevelModel`; the
next-action accuracy is :mod:`semnet_cli.lowlevel.evaluation`.

Unseen events (``unknown``). docs/model.md §7 says: with no matching hypothesis, fall back
to the safe action (stop): that is ``unknown="stop"``. A robot meets sensory states its
demonstrations never showed, though, and a stopped robot usually keeps seeing the same
unseen state, so it stays stopped. ``unknown="nearest"`` is an extension for closed-loop
control: each library reads the history with every event it has never seen replaced by
the most similar one it has (:meth:`semnet_cli.lowlevel.psl.PSL.nearest_known`: same action and
gripper state first, then the fewest laser bins apart); ``unknown="nearest_sensory"``
does the same by :func:`semnet_cli.lowlevel.events.sensory_distance` (the fewest percepts
different first, the action last), which suits the percept codings. It is the default,
:data:`DEFAULT_UNKNOWN` (docs/psl.md, docs/closed_loop.md). Recognition still scores every
prediction against the event that really came.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from semnet_cli.lowlevel.events import STOP, action_of
from semnet_cli.lowlevel.psl import PSL

ARBITRATIONS = ("recognised", "weighted")
UNKNOWN_POLICIES = ("stop", "nearest", "nearest_sensory")
#: The one default of the ``unknown`` policy: of the controller here, of a network's
#: ``low_level`` block when new, and when a block does not say (module docstring).
DEFAULT_UNKNOWN = "nearest_sensory"
#: The key of the normal-state library (learned from the history sessions) among the
#: recognizer's libraries. Behaviour names cannot contain parentheses, so it never clashes.
NORMAL = "(normal)"


@dataclass(frozen=True)
class Vote:
    """One context's proposal: the action of its selected hypothesis, and the vote's weight."""

    context: str
    action: Any
    confidence: float
    weight: float

    @property
    def score(self) -> float:
        return self.weight * self.confidence


@dataclass(frozen=True)
class Proposal:
    """The action the candidate contexts' libraries propose, and how it was reached."""

    action: Any
    scores: dict[Any, float]  #: action -> summed weight × confidence
    votes: tuple[Vote, ...]
    fallback: bool  #: True when no candidate library matched the history (action is the fallback)

    @property
    def context(self) -> str | None:
        """The context whose vote for the chosen action was strongest (None on fallback)."""
        best = [v for v in self.votes if v.action == self.action]
        return max(best, key=lambda v: v.score).context if best else None  # ties: first by name


def propose_action(
    libraries: Mapping[str, PSL],
    weights: Mapping[str, float],
    history: Sequence[Hashable] | Mapping[str, Sequence[Hashable]],
    fallback_action: Any = STOP,
) -> Proposal:
    """The next action, proposed by the libraries of the candidate contexts in ``weights``.

    ``weights`` maps each candidate context to its activation weight (contexts absent from
    it do not vote; a candidate without a library is skipped). ``history`` is the recent
    events, most recent last, or a mapping from context to the history its library should
    read (see ``unknown="nearest"``). See the module docstring.
    """
    shared = None if isinstance(history, Mapping) else list(history)
    votes = []
    for name in sorted(weights):
        model = libraries.get(name)
        if model is None:
            continue
        own = shared if shared is not None else list(history.get(name, ()))  # type: ignore[union-attr]
        h = model.select(own)
        if h is not None:
            votes.append(Vote(name, action_of(h.target), h.confidence, float(weights[name])))
    if not votes:
        return Proposal(fallback_action, {}, (), True)
    scores: dict[Any, float] = {}
    strongest: dict[Any, float] = {}
    for v in votes:
        scores[v.action] = scores.get(v.action, 0.0) + v.score
        strongest[v.action] = max(strongest.get(v.action, 0.0), v.score)
    action = max(scores, key=lambda a: (scores[a], strongest[a], str(a)))
    return Proposal(action, scores, tuple(votes), False)


@dataclass
class _Score:
    """Exponentially weighted hit count and weight sum of one library."""

    hits: float = 0.0
    weight: float = 0.0
    last_prediction: Any = None

    @property
    def value(self) -> float:
        return self.hits / self.weight if self.weight > 0 else 0.0


class BehaviourRecognizer:
    """Running score per library of how well it predicted the recent events (module docstring).

    ``unknown="nearest"`` makes each library read the history with its nearest known
    event in place of every event it has never seen.
    """

    def __init__(self, libraries: Mapping[str, PSL], half_life: float = 10.0, unknown: str = DEFAULT_UNKNOWN) -> None:
        if not (math.isfinite(half_life) and half_life > 0):
            raise ValueError(f"half_life must be a positive number of samples, got {half_life}")
        if unknown not in UNKNOWN_POLICIES:
            raise ValueError(f"unknown must be one of {', '.join(UNKNOWN_POLICIES)}, got {unknown!r}")
        self.libraries = dict(libraries)
        self.half_life = half_life
        self.unknown = unknown
        self.decay = 2.0 ** (-1.0 / half_life)
        longest = max((m.max_length for m in self.libraries.values()), default=1)
        self.history: deque[Hashable] = deque(maxlen=longest)
        self.histories: dict[str, deque[Hashable]] = {name: deque(maxlen=longest) for name in self.libraries}
        self._scores = {name: _Score() for name in self.libraries}
        self._predictions: dict[str, Any] = {name: None for name in self.libraries}

    def observe(self, event: Hashable) -> None:
        """Score every library's prediction of ``event``, then append it to the history."""
        for name, score in self._scores.items():
            predicted = self._predictions[name]
            score.hits = score.hits * self.decay + (1.0 if predicted is not None and predicted == event else 0.0)
            score.weight = score.weight * self.decay + 1.0
        self.history.append(event)
        for name, model in self.libraries.items():
            seen = event
            if self.unknown in ("nearest", "nearest_sensory"):
                seen = model.nearest_known(event, self.unknown == "nearest_sensory")
                if seen is None:
                    seen = event
            own = self.histories[name]
            own.append(seen)
            self._predictions[name] = model.predict(list(own))

    def prediction(self, name: str) -> Any | None:
        """What library ``name`` predicts the next event to be."""
        return self._predictions[name]

    @property
    def scores(self) -> dict[str, float]:
        """Each library's weighted hit rate in [0, 1] (0 before any event)."""
        return {name: s.value for name, s in self._scores.items()}

    def recognise(self, candidates: Mapping[str, float] | Iterable[str]) -> str | None:
        """The candidate whose library predicted best.

        Ties go to the larger candidate weight when ``candidates`` is a mapping of
        weights, then to the name; candidates without a library score 0.
        """
        weights = dict(candidates) if isinstance(candidates, Mapping) else {c: 0.0 for c in candidates}
        if not weights:
            return None
        scores = self.scores
        return max(sorted(weights), key=lambda c: (scores.get(c, 0.0), weights[c]))

    def reset(self) -> None:
        """Forget the history and all scores (e.g. between two runs)."""
        self.history.clear()
        for own in self.histories.values():
            own.clear()
        self._scores = {name: _Score() for name in self.libraries}
        self._predictions = {name: None for name in self.libraries}


@dataclass(frozen=True)
class Decision:
    """What the controller decided at one sample."""

    selected: str | None  #: the context in control (None when no context is a candidate)
    action: Any  #: the action to execute next (the fallback when nothing proposed one)
    fallback: bool  #: True when no library proposed the action
    proposal: Proposal | None
    recognition: dict[str, float] = field(default_factory=dict)  #: each library's score


class ContextController:
    """Per sample: observe the event, recognise the behaviour, propose the next action.

    ``arbitration`` decides who proposes when several contexts are candidates:
    ``"recognised"`` (default) — only the library of the recognised context (the
    candidate that best predicted the recent events), so the behaviour being performed
    is carried through; ``"weighted"`` — all candidate libraries vote, weighted by context
    activation (:func:`propose_action`), while ``selected`` still names the recognised one.
    With a single candidate both are the same: only its library proposes. ``unknown``:
    what an event no library has seen does (module docstring).

    ``normal`` is the library of the robot's normal activity (learned from the history
    sessions, where the tutor drove the robot with no task's object about): it proposes
    when no context is a candidate, so that the robot goes about its routine until a
    learned context is recognised, instead of standing still where nothing can ever be
    perceived. Without it, no candidate means the fallback action (``stop``).
    """

    def __init__(
        self,
        libraries: Mapping[str, PSL],
        half_life: float = 10.0,
        arbitration: str = "recognised",
        fallback_action: Any = STOP,
        unknown: str = DEFAULT_UNKNOWN,
        normal: PSL | None = None,
        attend: int = 0,
    ) -> None:
        if arbitration not in ARBITRATIONS:
            raise ValueError(f"arbitration must be one of {', '.join(ARBITRATIONS)}, got {arbitration!r}")
        self.libraries = dict(libraries)
        if normal is not None:
            self.libraries[NORMAL] = normal
        self.has_normal = normal is not None
        self.arbitration = arbitration
        self.fallback_action = fallback_action
        self.recognizer = BehaviourRecognizer(self.libraries, half_life, unknown)
        #: ``attend`` > 0: the last ``attend`` sensory values of an event are percepts the
        #: normal state must know (semnet: whether an object's tag is read); an event whose
        #: values there the normal-state library never saw stops the robot (it attends to
        #: the novelty) until a context becomes a candidate, instead of driving on.
        self.attend = attend
        self._normal_tails: set[Any] = set()
        if normal is not None and attend > 0:
            self._normal_tails = {self._tail(e) for e in normal.fitted_library().events}

    def _tail(self, event: Any) -> Any:
        sectors = event[0] if isinstance(event, tuple) and event and isinstance(event[0], tuple) else None
        return None if sectors is None else tuple(sectors[-self.attend :])

    def step(self, event: Hashable, candidates: Mapping[str, float]) -> Decision:
        """Take this sample's event and the candidate contexts (name -> weight)."""
        self.recognizer.observe(event)
        return self.decide(candidates)

    def decide(self, candidates: Mapping[str, float]) -> Decision:
        """Decide again on the events seen so far, for a new set of candidates (no new event:
        with one event per change, the candidates can change while the event does not)."""
        recognition = self.recognizer.scores
        candidates = {name: w for name, w in candidates.items() if name != NORMAL}
        if not candidates:
            if not self.has_normal:
                return Decision(None, self.fallback_action, True, None, recognition)
            if (
                self.attend > 0
                and self.recognizer.history
                and self._tail(self.recognizer.history[-1]) not in self._normal_tails
            ):
                return Decision(None, self.fallback_action, True, None, recognition)
            proposal = propose_action(self.libraries, {NORMAL: 1.0}, self.recognizer.histories, self.fallback_action)
            return Decision(None, proposal.action, proposal.fallback, proposal, recognition)
        selected = self.recognizer.recognise(candidates)
        assert selected is not None  # there are candidates
        voters = candidates if self.arbitration == "weighted" else {selected: candidates[selected]}
        proposal = propose_action(self.libraries, voters, self.recognizer.histories, self.fallback_action)
        return Decision(selected, proposal.action, proposal.fallback, proposal, recognition)

    def reset(self) -> None:
        self.recognizer.reset()
