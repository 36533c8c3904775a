"""Fuzzy matching for PSL (Billing, Hellström and Janlert's Fuzzy PSL), docs/psl.md.

Crisp PSL (:mod:`semnet_cli.lowlevel.psl`) matches a hypothesis' context only when every
event of it equals the history's, so two events one front-clearance or bearing bin apart
are as unlike as any two. Fuzzy PSL reads each element of a context as a fuzzy set: the
history event ``x`` belongs to the context event ``c`` with

* per sensory dimension ``d``, a triangular membership
  ``mu_d = max(0, 1 - |x_d - c_d| / w_d)`` with tolerance ``w_d`` (in bins; ``w_d <= 1``,
  or either value <= 0 — nothing seen, no scan — is crisp: 1 if equal, else 0);
* the gripper state and the action crisply (a grasp and a motor command are no distance);
* the event's membership the least of these (min-AND), and a context's match ``m`` the
  least over its events.

Selection: every matched hypothesis has a *reach* ``m² · length`` (its length discounted
by how well it matched: the authors' power ``m² · length · confidence`` without the
confidence) and the largest reach wins, then the highest confidence, then the most
hits, then the library's tie-break order. At zero tolerance every match is 0 or 1, the
reach is the length, and this is crisp PSL's rule (the longest context, then confidence,
docs/model.md §7): fuzzy matching gives crisp PSL's predictions as its tolerances go to 0
(tests/test_psl_fuzzy.py). The power itself, with confidence as a factor, ranks a short
confident context above a long one and so does not reduce to crisp PSL; taking the
deepest fuzzily matched length first (whatever its ``m``) does, but measured on the
apartment's sessions it let weakly matched long contexts steer the robot (blue box 1 / 5
against 5 / 5, docs/psl.md).

Training is PSL's (docs/model.md §7) with two changes: the hypothesis scored at each
step is the one selected as above, and on a miss ``h_c`` is the longest matched
hypothesis whose target is the next event (of those of one length, the closest match).
New hypotheses have crisp contexts: the events as they came. At zero tolerance the
library is crisp PSL's, hypothesis for hypothesis.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from semnet_cli.lowlevel.events import STOP, Event
from semnet_cli.lowlevel.psl import PSL, Hypothesis, Library, Node, _as_sequence

MATCHINGS = ("crisp", "fuzzy")
#: Tolerances (bins) of ``--psl-matching fuzzy`` when none are given: the percept coding's
#: continuous laser percepts, whose neighbouring bins are near in space.
DEFAULT_TOLERANCES: Mapping[str, float] = {"front": 2.0, "nearest": 2.0, "gap": 2.0}


def triangular(delta: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Triangular membership of differences ``delta`` (in bins) at tolerances ``width``:
    1 at 0, falling linearly to 0 at ``width``; a width of 0 is crisp (1 only at 0)."""
    delta = np.abs(delta).astype(np.float64)
    safe = np.where(width > 0, width, 1.0)
    with np.errstate(over="ignore"):  # a width near 0: the quotient is inf, the membership 0
        inside = np.clip(1.0 - delta / safe, 0.0, 1.0)
    return np.where(delta == 0, 1.0, np.where(width > 0, inside, 0.0))


class FuzzyMatcher:
    """Memberships of any event in a library's codebook events, by numpy over the codebook.

    The codebook grows while a library trains, so its sensory values are kept in an array
    that grows with it, and each event's memberships (one per codebook event, cached per
    event) are only extended by the events added since they were computed."""

    def __init__(self, library: Library, tolerances: Sequence[float]) -> None:
        self.library = library
        self.tolerances = np.asarray(tolerances, dtype=np.float64)
        self.width = len(self.tolerances)
        self.size = 0
        self._matrix = np.zeros((64, self.width), dtype=np.int64)
        self._fits = np.zeros(64, dtype=bool)  #: an Event of this width (else it matches only itself)
        self._states: dict[tuple[Any, Any], int] = {}
        self._state = np.zeros(64, dtype=np.int64)  #: gripper and action, coded together
        self._cache: dict[Any, tuple[list[float], list[tuple[int, float]]]] = {}

    def _sync(self) -> None:
        """Take in the codebook events added since the last call."""
        events = self.library.events
        n = len(events)
        if n == self.size:
            return
        if n > len(self._fits):
            grow = max(n, 2 * len(self._fits))
            self._matrix = np.resize(self._matrix, (grow, self.width))
            self._fits = np.resize(self._fits, grow)
            self._state = np.resize(self._state, grow)
        for i in range(self.size, n):
            e = events[i]
            fits = isinstance(e, Event) and len(e.sectors) == self.width
            self._fits[i] = fits
            if fits:
                self._matrix[i] = e.sectors
                self._state[i] = self._states.setdefault((e.gripper, e.action), len(self._states))
        self.size = n

    def _memberships(self, event: Any, lo: int, hi: int) -> np.ndarray:
        """``event``'s memberships in codebook events ``lo .. hi - 1``."""
        mu = np.zeros(hi - lo, dtype=np.float64)
        if isinstance(event, Event) and len(event.sectors) == self.width:
            state = self._states.get((event.gripper, event.action), -1)
            same = np.flatnonzero(self._fits[lo:hi] & (self._state[lo:hi] == state))
            if len(same):
                matrix = self._matrix[lo:hi][same]
                seen = np.asarray(event.sectors, dtype=np.int64)
                width = np.where((matrix > 0) & (seen > 0), self.tolerances, 0.0)
                mu[same] = triangular(matrix - seen, width).min(axis=1, initial=1.0)
        exact = self.library.index.get(event)
        if exact is not None and lo <= exact < hi:
            mu[exact - lo] = 1.0
        return mu

    def lookup(self, event: Any) -> tuple[list[float], list[tuple[int, float]]]:
        """``(mu, near)``: ``mu[k]``, how far ``event`` belongs to codebook event ``k``
        (module docstring), and the ``(k, mu[k])`` with ``mu[k] > 0``, in codebook order."""
        self._sync()
        cached = self._cache.get(event)
        if cached is None:
            cached = self._cache[event] = ([], [])
        mu, near = cached
        if len(mu) < self.size:
            lo = len(mu)
            more = self._memberships(event, lo, self.size)
            mu.extend(more.tolist())
            near.extend((lo + int(k), float(more[k])) for k in np.flatnonzero(more))
        return cached

    def membership(self, event: Any) -> np.ndarray:
        """``mu`` of :meth:`lookup`, as an array."""
        return np.asarray(self.lookup(event)[0], dtype=np.float64)


def match_levels(
    lib: Library, matcher: FuzzyMatcher, recent: Sequence[Any], limit: int
) -> list[list[tuple[Node, float]]]:
    """The nodes whose context matches the end of ``recent`` (events, most recent last),
    with their match ``m``, per length ``1 .. limit`` (at most): ``levels[d - 1]``."""
    if not recent or limit < 1:
        return []
    root = lib.root.children
    _mu, near = matcher.lookup(recent[-1])
    frontier = [(node, m) for k, m in near if (node := root.get(k)) is not None]
    levels = []
    depth = 1
    while frontier:
        levels.append(frontier)
        if depth >= limit:
            break
        mu = matcher.lookup(recent[-1 - depth])[0]
        frontier = [
            (child, m if m <= mu[k] else mu[k])
            for node, m in frontier
            for k, child in node.children.items()
            if mu[k] > 0
        ]
        depth += 1
    return levels


def select_in(lib: Library, levels: list[list[tuple[Node, float]]]) -> tuple[Node, int, float, int] | None:
    """The selected hypothesis among every matched node (module docstring): the largest
    matched length ``m² · length``, then confidence, then the most hits, then the
    library's tie-break order. Its node, target, match and length; None without one."""
    chosen, chosen_key = None, None
    for depth, level in enumerate(levels, 1):
        for node, m in level:
            reach = m * m * depth
            if chosen_key is not None and reach < chosen_key[0]:
                continue
            for target, (hits, misses, serial) in node.targets.items():
                key = (reach, hits / (hits + misses), hits, lib.priority(serial))
                if chosen_key is None or key > chosen_key:
                    chosen, chosen_key = (node, target, m, depth), key
    return chosen


class FuzzyPSL(PSL):
    """PSL with fuzzy matching (module docstring), in training and in prediction.

    ``tolerances``: one per sensory value of an event, in bins. :meth:`reading` reads a
    library already learned (a stored one) with fuzzy matching."""

    def __init__(
        self,
        max_length: int = 10,
        seed: int | None = None,
        fallback_action: Any = STOP,
        tolerances: Sequence[float] = (),
    ) -> None:
        super().__init__(max_length, seed, fallback_action)
        self.tolerances = tuple(float(w) for w in tolerances)

    @classmethod
    def reading(cls, psl: PSL, tolerances: Sequence[float]) -> FuzzyPSL:
        """A FuzzyPSL sharing ``psl``'s parameters and learned library."""
        out = cls(psl.max_length, psl.seed, psl.fallback_action, tolerances)
        out.library_ = psl.fitted_library()
        return out

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        return {**super().get_params(deep), "tolerances": self.tolerances}

    def validate_params(self) -> None:
        """PSL's checks, and tolerances that are numbers of bins >= 0."""
        super().validate_params()
        if not all(0 <= w < float("inf") for w in self.tolerances):
            raise ValueError(f"tolerances must be numbers of bins >= 0, got {self.tolerances!r}")

    def matcher(self) -> FuzzyMatcher:
        """The matcher of the current library (a new one after :meth:`fit`)."""
        lib = self.fitted_library()
        held = getattr(self, "_matcher", None)
        if held is None or held.library is not lib or list(held.tolerances) != list(self.tolerances):
            held = self._matcher = FuzzyMatcher(lib, self.tolerances)
        return held

    def _train(self, lib: Library, ids: list[int], start: int = 0, origin: int = 0) -> None:
        """PSL's training loop (:meth:`PSL._train`) with fuzzy matching: the selected
        hypothesis is the most powerful of the deepest matched length, and ``h_c`` the
        longest matched hypothesis whose target is the next event (the closest match
        among those of one length)."""
        matcher, events, max_length, add = self.matcher(), lib.events, self.max_length, lib.add
        first = -origin
        for t in range(start, len(ids) - 1):
            nxt = ids[t + 1]
            limit = min(max_length, t - first + 1)
            levels = match_levels(lib, matcher, [events[i] for i in ids[t - limit + 1 : t + 1]], limit)
            if not levels:  # nothing matches: add (e_t) => e_{t+1}
                node = lib.root.children.setdefault(ids[t], Node())
                add(node, nxt)
                continue
            chosen = select_in(lib, levels)
            assert chosen is not None  # every node made in training holds a hypothesis
            node, selected, _m, _depth = chosen
            if selected == nxt:
                node.targets[nxt][0] += 1
                continue
            node.targets[selected][1] += 1
            depth, h_c = len(levels), None
            while depth and h_c is None:
                holding = [(n, m) for n, m in levels[depth - 1] if nxt in n.targets]
                if holding:
                    h_c = max(holding, key=lambda pair: pair[1])[0]
                else:
                    depth -= 1
            if h_c is None:  # no h_c: add (e_t) => e_{t+1}
                add(lib.root.children.setdefault(ids[t], Node()), nxt)
            elif depth < max_length and t - depth >= first:  # extend h_c one event further back
                child = h_c.children.setdefault(ids[t - depth], Node())
                if nxt not in child.targets:
                    add(child, nxt)

    def _select(self, history: Sequence[Hashable]) -> tuple[Node, int, float, int] | None:
        """The selected hypothesis after ``history``: node, target, match and length."""
        lib = self.fitted_library()
        recent = list(history[-self.max_length :])
        return select_in(lib, match_levels(lib, self.matcher(), recent, len(recent)))

    def select(self, history: Sequence[Hashable]) -> Hypothesis | None:
        """The selected hypothesis (its context as learned, not the history it matched)."""
        chosen = self._select(_as_sequence(history))
        if chosen is None:
            return None
        node, target, _m, depth = chosen
        hits, misses, _serial = node.targets[target]
        return Hypothesis(self._context_of(node, depth), self.library_.events[target], hits, misses)

    def _context_of(self, wanted: Node, length: int) -> tuple[Any, ...]:
        """The context (oldest first) of a node, found by walking the trie."""
        for rev, node in self.library_.walk():
            if node is wanted:
                return tuple(self.library_.events[i] for i in reversed(rev))
            if len(rev) > length:
                break
        raise KeyError("node not in the library")

    def predict(self, history: Sequence[Hashable]) -> Any | None:
        chosen = self._select(_as_sequence(history))
        return None if chosen is None else self.fitted_library().events[chosen[1]]

    def predict_sequence(self, sequence: Sequence[Hashable]) -> list[Any | None]:
        sequence = _as_sequence(sequence)
        return [self.predict(sequence[max(0, end - self.max_length) : end]) for end in range(1, len(sequence) + 1)]

    def __repr__(self) -> str:
        return f"FuzzyPSL(max_length={self.max_length}, tolerances={self.tolerances}, size={self.size})"


def tolerances_for(names: Sequence[str], given: Mapping[str, float]) -> tuple[float, ...]:
    """Per sensory dimension (named by ``names``), the tolerance ``given`` names (0 for
    the others); a name the coding does not have is a ValueError."""
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise ValueError(f"no percept named {', '.join(unknown)} in the event coding (it has {', '.join(names)})")
    for name, width in given.items():
        if not (isinstance(width, (int, float)) and not isinstance(width, bool) and 0 <= width < float("inf")):
            raise ValueError(f"tolerance of {name} must be a number of bins >= 0, got {width!r}")
    return tuple(float(given.get(name, 0.0)) for name in names)


@dataclass(frozen=True)
class MatchingChoice:
    """``learn``'s choice of matching (``--psl-matching``, ``--psl-tolerance NAME=BINS``),
    as given: :meth:`settings` checks it against a network's event coding."""

    kind: str | None = None  #: ``crisp``, ``fuzzy``, or None: the network's own (new: crisp)
    tolerances: tuple[str, ...] = ()  #: ``NAME=BINS`` items

    def parsed(self) -> dict[str, float]:
        """The tolerances by name (a ValueError names a malformed item)."""
        out: dict[str, float] = {}
        for item in self.tolerances:
            name, sep, value = item.partition("=")
            try:
                out[name.strip()] = float(value)
            except ValueError:
                sep = ""
            if not sep or not name.strip():
                raise ValueError(f"--psl-tolerance takes NAME=BINS (e.g. front=2), got {item!r}")
        return out

    def resolve(self, current: str, names: Sequence[str]) -> tuple[str, tuple[tuple[str, float], ...]] | None:
        """The matching and tolerances to store, for a network whose matching is ``current``
        and whose coding names its percepts ``names``; None: nothing to change. Fuzzy
        without tolerances gets :data:`DEFAULT_TOLERANCES` (those the coding has)."""
        kind = self.kind if self.kind is not None else (current if self.tolerances else None)
        if kind is None:
            return None
        if kind not in MATCHINGS:
            raise ValueError(f"--psl-matching must be one of {', '.join(MATCHINGS)}, got {kind!r}")
        given = self.parsed()
        if kind == "crisp":
            if given:
                raise ValueError("--psl-tolerance needs --psl-matching fuzzy")
            return kind, ()
        given = given or {n: w for n, w in DEFAULT_TOLERANCES.items() if n in names}
        vector = tolerances_for(names, given)
        return kind, tuple((n, w) for n, w in zip(names, vector) if n in given)
