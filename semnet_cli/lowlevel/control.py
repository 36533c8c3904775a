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
does the same by :func:`semnet_cli.lowlevel.events.sensory_distance`, which suits the
percept codings: the gripper state first, then whether an object is seen (the ``kept``
percepts, 0 or not), then the fewest percepts different, the action last. So a substitute
never erases an object the robot sees, never invents one, and never changes a grasp or a
held object while a known event keeps them. It is the default, :data:`DEFAULT_UNKNOWN`
(docs/psl.md, docs/closed_loop.md). Two others are kept to measure the choice:
``"nearest_looks"``, the same without ``kept`` (object seen -> not seen cost as much as
one bearing bin: the ball was erased and the robot drove past it), and ``"refuse"``: a
substitute must keep the gripper state and the kept percepts, else there is none, the
library proposes nothing and the normal-state library proposes instead. Recognition
still scores every prediction against the event that really came.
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
#: A candidate whose ratio is this many times the ratio of the behaviour that grasped
#: takes control from it (:class:`Hold`). Recognition could prefer it outright as well
#: (:class:`BehaviourRecognizer`'s ``dominance``), but measured, that hands the red ball to
#: fetch_ball in the living room, which its demonstrations never showed it, and it stops
#: there (docs/closed_loop.md); the controller leaves that off.
DOMINANCE = 1.5
#: Events in a row a behaviour that grasped keeps control while its context is no
#: candidate (:class:`Hold`): at 10 Hz and one event per change, a few seconds of driving.
HOLD_GRACE = 30
UNKNOWN_POLICIES = ("stop", "nearest", "nearest_sensory", "nearest_looks", "refuse")
#: The policies that stand a known event in for an unseen one by what the robot perceives.
SENSORY_POLICIES = ("nearest_sensory", "nearest_looks", "refuse")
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

    def __init__(
        self,
        libraries: Mapping[str, PSL],
        half_life: float = 10.0,
        unknown: str = DEFAULT_UNKNOWN,
        kept: tuple[int, ...] = (),
        dominance: float | None = None,
        exact: tuple[int, ...] = (),
    ) -> None:
        if not (math.isfinite(half_life) and half_life > 0):
            raise ValueError(f"half_life must be a positive number of samples, got {half_life}")
        if unknown not in UNKNOWN_POLICIES:
            raise ValueError(f"unknown must be one of {', '.join(UNKNOWN_POLICIES)}, got {unknown!r}")
        self.libraries = dict(libraries)
        self.half_life = half_life
        self.unknown = unknown
        #: positions of the percepts a substitute must keep (module docstring); only the
        #: policies that weigh them use them
        self.kept = kept if unknown in ("nearest_sensory", "refuse") else ()
        self.exact = exact if unknown in ("nearest_sensory", "refuse") else ()  #: ... and whose bin it must keep
        if dominance is not None and not (math.isfinite(dominance) and dominance >= 1):
            raise ValueError(f"dominance must be a number >= 1, got {dominance}")
        self.dominance = dominance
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
            if self.unknown != "stop":
                sensory = self.unknown in SENSORY_POLICIES
                seen = model.nearest_known(event, sensory, self.kept, self.unknown == "refuse", self.exact)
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
        """The candidate whose library predicted best, weighed by how well its context
        matches the situation.

        With ``candidates`` a mapping of weights (the context ratios), each competes with
        its score times its ratio: two libraries that predict the recent events alike (two
        behaviours that begin alike, as the workshop's at one spot) are told apart by the
        situation, and a library far better at predicting still wins over a somewhat
        higher ratio. Ties go to the larger weight, then to the name; without weights,
        the best score wins; candidates without a library score 0. With ``dominance``,
        only the candidates whose ratio is at least the best ratio / ``dominance``
        compete: a situation that matches one context far better than another is done as
        that one, whatever PSL predicted.
        """
        weighed = isinstance(candidates, Mapping)
        weights = dict(candidates) if isinstance(candidates, Mapping) else {c: 0.0 for c in candidates}
        if not weights:
            return None
        if self.dominance is not None and len(weights) > 1:
            best = max(weights.values())
            weights = {c: w for c, w in weights.items() if w * self.dominance >= best}
        scores = self.scores
        if not weighed:
            return max(sorted(weights), key=lambda c: scores.get(c, 0.0))
        return max(sorted(weights), key=lambda c: (scores.get(c, 0.0) * weights[c], weights[c]))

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
        kept: tuple[int, ...] = (),
        dominance: float | None = DOMINANCE,
        hold_grace: int | None = HOLD_GRACE,
        exact: tuple[int, ...] = (),
    ) -> None:
        if arbitration not in ARBITRATIONS:
            raise ValueError(f"arbitration must be one of {', '.join(ARBITRATIONS)}, got {arbitration!r}")
        self.libraries = dict(libraries)
        if normal is not None:
            self.libraries[NORMAL] = normal
        self.has_normal = normal is not None
        self.arbitration = arbitration
        self.fallback_action = fallback_action
        self.unknown = unknown
        self.recognizer = BehaviourRecognizer(self.libraries, half_life, unknown, kept, exact=exact)
        if dominance is not None and not (math.isfinite(dominance) and dominance >= 1):
            raise ValueError(f"dominance must be a number >= 1, got {dominance}")
        #: a candidate with this many times the holder's ratio takes control from it (:class:`Hold`)
        self.dominance = dominance
        if hold_grace is not None and (isinstance(hold_grace, bool) or hold_grace < 0):
            raise ValueError(f"hold_grace must be a whole number of events >= 0, got {hold_grace!r}")
        #: ``hold_grace`` not None: a behaviour that grasped keeps control until the gripper
        #: opens (:class:`Hold`); None: every decision recognises afresh (the older controller)
        self.hold_grace = hold_grace
        self.hold = Hold()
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
        if self.hold_grace is not None:
            self.hold.observe(_gripper_of(event), candidates, self.hold_grace)
        return self.decide(candidates)

    def decide(self, candidates: Mapping[str, float]) -> Decision:
        """Decide again on the events seen so far, for a new set of candidates (no new event:
        with one event per change, the candidates can change while the event does not)."""
        decision = self._decide({name: w for name, w in candidates.items() if name != NORMAL})
        self.hold.last_selected = decision.selected
        return decision

    def _holder(self, candidates: Mapping[str, float]) -> str | None:
        """The behaviour that holds control (:class:`Hold`), unless a candidate whose ratio
        is ``dominance`` times the holder's ends the hold (recognition decides again)."""
        hold = self.hold
        if self.hold_grace is None or hold.holder is None:
            return None
        if hold.holder in candidates:
            hold.ratio = candidates[hold.holder]
        factor = self.dominance or 1.0
        if any(c != hold.holder and w >= factor * hold.ratio and w > hold.ratio for c, w in candidates.items()):
            hold.holder = None
        return hold.holder

    def _decide(self, candidates: dict[str, float]) -> Decision:
        recognition = self.recognizer.scores
        holder = self._holder(candidates)
        if holder is not None:
            return self._proposed(holder, {holder: candidates.get(holder, self.hold.ratio)}, recognition)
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
        return self._proposed(selected, voters, recognition)

    def _proposed(self, selected: str, voters: Mapping[str, float], recognition: dict[str, float]) -> Decision:
        """The voters' proposal, with ``selected`` in control."""
        proposal = propose_action(self.libraries, voters, self.recognizer.histories, self.fallback_action)
        if proposal.fallback and self.unknown == "refuse" and self.has_normal:
            # the behaviour had no substitute that keeps what matters: the normal state proposes
            proposal = propose_action(self.libraries, {NORMAL: 1.0}, self.recognizer.histories, self.fallback_action)
        return Decision(selected, proposal.action, proposal.fallback, proposal, recognition)

    def reset(self) -> None:
        self.recognizer.reset()
        self.hold = Hold()


def _gripper_of(event: Any) -> Any:
    """The gripper state of an :class:`~semnet_cli.lowlevel.events.Event` (or a tuple of
    its layout), None for any other event."""
    return event[1] if isinstance(event, tuple) and len(event) == 3 else None


@dataclass
class Hold:
    """Which behaviour holds control because it grasped (docs/closed_loop.md).

    When the gripper state of the events turns to ``closed`` while a context is in control,
    that context holds control until the gripper opens again: its library goes on
    proposing even while another candidate's library predicts better, and even while its
    own ratio is below threshold, for up to ``hold_grace`` events in a row (then it lets
    go: the context is gone, not flickering). Only a candidate whose ratio is at least
    ``dominance`` times the holder's last ratio ends the hold, and recognition decides
    again among the candidates: the situation is that context's far more than the
    holder's. (Handing control straight to the stronger context was measured too: on the
    red ball, fetch_ball then carried from the living room, which its demonstrations
    never showed it, and delivered 1 and 3 of 10 runs against 3 and 10 of 10; docs/closed_loop.md.)
    Without the hold, the
    behaviour that had grasped lost control whenever the other library predicted the
    carrying better, and the object went to whichever room the last one chose.
    """

    holder: str | None = None
    ratio: float = 0.0  #: the holder's ratio when it was last a candidate
    away: int = 0  #: events in a row the holder was no candidate
    gripper: Any = None  #: the gripper state of the last event
    last_selected: str | None = None  #: the context the last decision put in control

    def observe(self, gripper: Any, candidates: Mapping[str, float], grace: int) -> None:
        """One new event's gripper state, with the candidates of the moment."""
        if gripper != "closed":
            self.holder = None
        elif self.gripper != "closed" and self.last_selected is not None:
            self.holder, self.ratio, self.away = self.last_selected, candidates.get(self.last_selected, 0.0), 0
        elif self.holder is not None:
            self.away = 0 if self.holder in candidates else self.away + 1
            if self.away > grace:
                self.holder = None
        self.gripper = gripper
