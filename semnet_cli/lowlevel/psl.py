"""Predictive Sequence Learning (PSL; Billing, Hellström and Janlert), as docs/model.md §7 states it.

PSL treats control as prediction: it learns, from demonstrated sequences of events,
*hypotheses* ``h: (e[t-k+1], ..., e[t]) => e[t+1]`` and controls by predicting the next
event and executing its motor part.

The library is a trie over *reversed* history: the root's children are keyed by the most
recent event, their children by the event before it, and so on, so a node stands for a
context (a suffix of the history) and matching a history is one walk from the root. One
node may hold several hypotheses: one per target event that has followed its context.
Every hypothesis counts hits and misses; its confidence is ``hits / (hits + misses)``.

Training, at each step ``t`` of a demonstration (docs/model.md §7, with the choices it
leaves open made explicit):

1. Walk the trie along ``e[t], e[t-1], ...`` (at most ``max_length`` events, never before
   the start of this demonstration). No node matched: add ``(e[t]) => e[t+1]``; done.
2. **Select** among the hypotheses of the deepest matched node (the longest context):
   the highest confidence, then the most hits (more evidence), then the tie-break order.
3. Only the selected hypothesis is scored: a hit if its target is ``e[t+1]``, else a miss.
   A new hypothesis is created from the transition that caused it: one hit, no miss.
4. On a miss, ``h_c`` is the longest matched hypothesis whose target is ``e[t+1]`` (a node
   holds one hypothesis per target, so "longest" makes it unique). Add ``h_c``'s context
   extended by the event before it, ``=> e[t+1]``; when that would exceed ``max_length`` or
   reach before the start of the demonstration, add nothing. With no ``h_c``, add
   ``(e[t]) => e[t+1]``.

Why only the selected hypothesis is scored (as docs/model.md §7 says): a hypothesis' score
then changes only when it acts, so once a demonstration is predicted without a miss, the
selections are stable (a hit only raises the selected hypothesis' confidence) and the
library keeps reproducing it. Scoring every matching hypothesis instead makes
confidences at a shared context oscillate with the phase of a periodic demonstration, so
that the library can end up mispredicting a sequence it predicted correctly throughout
training (the property tests found such cases).

Tie-break order: with ``seed=None`` (default), the hypothesis created first wins (the
established one: on docs/model.md §7's ABCC string this is what makes PSL learn
``(C, C) => A``). With an integer seed, a fixed pseudo-random priority per hypothesis
(SplitMix64 of the seed and the hypothesis' creation number) decides instead. Either way
nothing depends on dict order or on Python's per-process string hashing.

Demonstrations are independent: history never runs across two of them. With no matching
hypothesis, :meth:`PSL.predict` returns None and :meth:`PSL.predict_action` the safe
action ``stop``.

The hot loops work on integer event ids (a codebook interns events in first-seen order)
and plain Python objects; ``bench/bench_psl.py`` measures their throughput. Storing a
library is :mod:`semnet_cli.lowlevel.psl_format`'s job, the baselines PSL is compared with
are in :mod:`semnet_cli.lowlevel.baselines`, and the comparison in
:mod:`semnet_cli.lowlevel.evaluation` (docs/psl.md).
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import islice
from typing import Any

import numpy as np

from semnet_cli.lowlevel.events import STOP, Event, action_of

_MASK64 = (1 << 64) - 1


def _splitmix64(x: int) -> int:
    """A well-mixed 64-bit hash of ``x`` (stable across processes, unlike ``hash``)."""
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


class Node:
    """One context of the trie: ``targets`` maps a target event id to ``[hits, misses, serial]``.

    ``serial`` is the hypothesis' creation number (0, 1, ... over the library).
    """

    __slots__ = ("children", "targets")

    def __init__(self) -> None:
        self.children: dict[int, Node] = {}
        self.targets: dict[int, list[int]] = {}


@dataclass(frozen=True)
class Hypothesis:
    """A hypothesis as the user sees it: context oldest-first, target, counts."""

    context: tuple[Any, ...]
    target: Any
    hits: int
    misses: int

    @property
    def confidence(self) -> float:
        return self.hits / (self.hits + self.misses)

    @property
    def length(self) -> int:
        return len(self.context)

    def __str__(self) -> str:
        ctx = ", ".join(map(str, self.context))
        return f"({ctx}) => {self.target}  [{self.hits}/{self.hits + self.misses}]"


@dataclass
class Library:
    """The learned state of a :class:`PSL`: the event codebook and the hypothesis trie."""

    seed: int | None
    events: list[Any] = field(default_factory=list)  #: codebook, first-seen order
    index: dict[Any, int] = field(default_factory=dict)  #: event -> id
    root: Node = field(default_factory=Node)
    size: int = 0  #: number of hypotheses (also the next creation number)
    nearest: dict[Any, Any] = field(default_factory=dict, repr=False)  #: cache of nearest_known
    nearest_for: int = field(default=0, repr=False)  #: codebook size the cache is valid for
    _candidate_cache: dict[bool, tuple[tuple[int, int, bool], _Candidates]] = field(
        default_factory=dict, repr=False, compare=False
    )

    def intern(self, event: Any) -> int:
        """The id of ``event``, adding it to the codebook when new."""
        i = self.index.get(event)
        if i is None:
            i = len(self.events)
            self.events.append(event)
            self.index[event] = i
        return i

    def nearest_known(
        self,
        event: Any,
        sensory: bool = False,
        kept: tuple[int, ...] = (),
        refuse: bool = False,
        exact: tuple[int, ...] = (),
    ) -> Any | None:
        """See :meth:`PSL.nearest_known`. The cache is emptied whenever the codebook grows."""
        if event in self.index and (not sensory or self._predicts(self.index[event])):
            return event
        if not isinstance(event, Event):
            return None
        if self.nearest_for != len(self.events):
            self.nearest, self.nearest_for = {}, len(self.events)
        key = (event, sensory, kept, refuse, exact)
        if key not in self.nearest:
            self.nearest[key] = self._candidates(sensory).nearest(event, sensory, kept, refuse, exact)
        return self.nearest[key]

    def _candidates(self, sensory: bool) -> _Candidates:
        """The known events :meth:`nearest_known` chooses among, as arrays (rebuilt when the
        codebook or the hypotheses grow)."""
        stamp = (len(self.events), self.size, sensory)
        cached = self._candidate_cache.get(sensory)
        if cached is None or cached[0] != stamp:
            known = [
                e for i, e in enumerate(self.events) if isinstance(e, Event) and (not sensory or self._predicts(i))
            ]
            cached = self._candidate_cache[sensory] = (stamp, _Candidates(known))
        return cached[1]

    def _predicts(self, i: int) -> bool:
        """Whether event ``i`` ends the context of some hypothesis (a last event of a
        demonstration may not: standing in for an unseen event, it would predict nothing)."""
        node = self.root.children.get(i)
        return node is not None and bool(node.targets)

    def ids(self, events: Iterable[Any]) -> list[int]:
        """Ids of known events; an unknown event becomes -1 (it matches no context)."""
        get = self.index.get
        return [get(e, -1) for e in events]

    def add(self, node: Node, target: int) -> None:
        """Create hypothesis ``context(node) => target`` with one hit."""
        node.targets[target] = [1, 0, self.size]
        self.size += 1

    def priority(self, serial: int) -> int:
        """Tie-break rank of the hypothesis created as number ``serial`` (larger wins)."""
        if self.seed is None:
            return -serial
        return _splitmix64((self.seed * 0x100000001B3 + serial) & _MASK64)

    def best_target(self, node: Node) -> int:
        """The selected target among one node's hypotheses (see the module docstring)."""
        best, best_key = -1, None
        for target, (hits, misses, serial) in node.targets.items():
            key = (hits / (hits + misses), hits, self.priority(serial))
            if best_key is None or key > best_key:
                best, best_key = target, key
        return best

    def deepest(self, ids: Sequence[int], end: int, max_length: int) -> tuple[Node | None, int]:
        """The deepest node holding hypotheses that matches the history ``ids[:end]``, and its depth."""
        node = self.root.children.get(ids[end - 1]) if end > 0 else None
        found, depth, j, d = None, 0, end - 1, 1
        while node is not None:
            if node.targets:
                found, depth = node, d
            if d >= max_length or j == 0:
                break
            j -= 1
            d += 1
            node = node.children.get(ids[j])
        return found, depth

    def walk(self) -> Iterator[tuple[tuple[int, ...], Node]]:
        """Every node with its reversed context of event ids, breadth-first, in insertion order."""
        level: list[tuple[tuple[int, ...], Node]] = [((k,), n) for k, n in self.root.children.items()]
        while level:
            yield from level
            level = [(rev + (k,), child) for rev, node in level for k, child in node.children.items()]

    def hypotheses(self) -> Iterator[Hypothesis]:
        """Every hypothesis, shorter contexts first."""
        for rev_ctx, node in self.walk():
            context = tuple(self.events[i] for i in reversed(rev_ctx))
            for target, (hits, misses, _serial) in node.targets.items():
                yield Hypothesis(context, self.events[target], hits, misses)


class _Candidates:
    """Known events as arrays, so that the nearest one to an unseen event is a few numpy
    operations instead of a Python distance per known event: performing meets unseen
    events often, and each one used to cost a pass over the whole codebook
    (docs/performance.md). The choice is exactly ``min(known, key=distance)``: the
    smallest key of :func:`~semnet_cli.lowlevel.events.event_distance` (or
    :func:`~semnet_cli.lowlevel.events.sensory_distance`), the first known event on ties."""

    FAR = 1 << 30  #: the distances' stand-in for sensory parts of another length

    def __init__(self, known: list[Event]) -> None:
        self.events = known
        self.action_code: dict[Any, int] = {}
        self.gripper_code: dict[Any, int] = {}
        self.actions = np.array([self.action_code.setdefault(e.action, len(self.action_code)) for e in known])
        self.grippers = np.array([self.gripper_code.setdefault(e.gripper, len(self.gripper_code)) for e in known])
        rows: dict[int, list[int]] = {}
        for i, e in enumerate(known):
            rows.setdefault(len(e.sectors), []).append(i)
        self.by_length = {
            d: (np.array(r, dtype=np.int64), np.array([known[i].sectors for i in r], dtype=np.int64).reshape(len(r), d))
            for d, r in rows.items()
        }

    def nearest(
        self,
        event: Event,
        sensory: bool,
        kept: tuple[int, ...] = (),
        refuse: bool = False,
        exact: tuple[int, ...] = (),
    ) -> Event | None:
        """The first closest known event; ``refuse``: None when even that one has another
        gripper state, another presence at ``kept`` or another bin at ``exact`` (the first
        two keys of :func:`~semnet_cli.lowlevel.events.sensory_distance`)."""
        k = len(self.events)
        if k == 0:
            return None
        action = (self.actions != self.action_code.get(event.action, -1)).astype(np.int64)
        gripper = (self.grippers != self.gripper_code.get(event.gripper, -1)).astype(np.int64)
        total = np.full(k, self.FAR, dtype=np.int64)
        differing = np.full(k, self.FAR, dtype=np.int64)
        presence = np.full(k, self.FAR if kept or exact else 0, dtype=np.int64)
        same = self.by_length.get(len(event.sectors))
        if same is not None:
            rows, matrix = same
            seen = np.array(event.sectors, dtype=np.int64).reshape(1, -1)
            diff = np.abs(matrix - seen)
            total[rows] = diff.sum(axis=1)
            differing[rows] = (diff != 0).sum(axis=1)
            if kept or exact:
                columns, same_bin = list(kept), list(exact)
                presence[rows] = ((matrix[:, columns] > 0) != (seen[:, columns] > 0)).sum(axis=1)
                presence[rows] += (matrix[:, same_bin] != seen[:, same_bin]).sum(axis=1)
        keys = (gripper, presence, differing, total, action) if sensory else (action, gripper, total)
        chosen = np.arange(k)
        for key in keys:
            values = key[chosen]
            chosen = chosen[values == values.min()]
            if len(chosen) == 1:
                break
        best = int(chosen[0])
        if refuse and (gripper[best] or presence[best]):
            return None
        return self.events[best]


class PSL:
    """Predictive Sequence Learning, as a scikit-learn-style estimator.

    Parameters, only stored by ``__init__`` and validated by :meth:`fit` (a ValueError
    names the bad one): ``max_length`` — the longest context a hypothesis may have;
    ``seed`` — the tie-break order (None: oldest hypothesis first); ``fallback_action`` —
    what :meth:`predict_action` returns when no hypothesis matches. :meth:`get_params` and
    :meth:`set_params` read and change them; the calls after a change use the new values.
    Learned state: ``library_`` (absent until :meth:`fit` or :meth:`partial_fit`), read
    through :attr:`size`, :meth:`hypotheses` and the predictions.
    """

    def __init__(self, max_length: int = 10, seed: int | None = None, fallback_action: Any = STOP) -> None:
        self.max_length = max_length
        self.seed = seed
        self.fallback_action = fallback_action

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The parameters, as ``__init__`` takes them (``deep`` as in scikit-learn: no
        parameter is an estimator, so there is nothing deeper)."""
        return {"max_length": self.max_length, "seed": self.seed, "fallback_action": self.fallback_action}

    def set_params(self, **params: Any) -> PSL:
        """Change parameters by name (an unknown name is a ValueError); returns this PSL."""
        valid = self.get_params()
        for name, value in params.items():
            if name not in valid:
                raise ValueError(f"PSL has no parameter {name!r} (its parameters: {', '.join(valid)})")
            setattr(self, name, value)
        return self

    def validate_params(self) -> None:
        """Raise ValueError, naming the parameter, when one is invalid (:meth:`fit` calls it)."""
        max_length = self.max_length
        if isinstance(max_length, bool) or not isinstance(max_length, int) or max_length < 1:
            raise ValueError(f"max_length must be a whole number >= 1, got {max_length!r}")
        seed = self.seed
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
            raise ValueError(f"seed must be a whole number or None, got {seed!r}")

    def __repr__(self) -> str:
        state = f", size={self.size}" if hasattr(self, "library_") else ""
        return f"PSL(max_length={self.max_length}, seed={self.seed}{state})"

    # ------------------------------------------------------------------ training

    def fit(self, sequences: Iterable[Iterable[Hashable]]) -> PSL:
        """Learn a fresh library from demonstrations (each one a sequence of events)."""
        self.validate_params()
        self.library_ = Library(seed=self.seed)
        for sequence in sequences:
            self.partial_fit(sequence)
        return self

    #: events interned and trained per block when a demonstration is streamed
    BLOCK = 4096

    def partial_fit(self, sequence: Iterable[Hashable]) -> PSL:
        """Learn from one more demonstration, keeping what is already learned.

        The demonstration may be any iterable, read once: it is trained block by block,
        each block with the last ``max_length`` events before it (all that a training step
        looks back on), so a long demonstration is never held whole and trains exactly as
        the same events in one list would (docs/performance.md).
        """
        self.validate_params()
        if not hasattr(self, "library_"):
            self.library_ = Library(seed=self.seed)
        lib = self.library_
        intern = lib.intern
        events = iter(sequence)
        prefix: list[int] = []
        origin = 0  #: the position in the demonstration of ``ids[0]``
        while True:
            block = [intern(e) for e in islice(events, self.BLOCK)]
            if not block:
                return self
            ids = prefix + block
            self._train(lib, ids, max(len(prefix) - 1, 0), origin)
            keep = min(len(ids), self.max_length)
            origin += len(ids) - keep
            prefix = ids[len(ids) - keep :]

    def _train(self, lib: Library, ids: list[int], start: int = 0, origin: int = 0) -> None:
        """The training loop of the module docstring over the steps ``start, ...`` of a
        list of event ids whose first one is event ``origin`` of its demonstration (the
        walk back never reaches before the demonstration's start)."""
        root_children = lib.root.children
        max_length = self.max_length
        best_target, add = lib.best_target, lib.add
        first = -origin  #: where the demonstration starts, in ``ids``
        for t in range(start, len(ids) - 1):
            nxt = ids[t + 1]
            node = root_children.get(ids[t])
            if node is None:  # nothing matches: add (e_t) => e_{t+1}
                node = root_children[ids[t]] = Node()
                add(node, nxt)
                continue
            path = [node]  # matched nodes at depth 1, 2, ...
            j = t
            while len(path) < max_length and j > first:
                j -= 1
                node = node.children.get(ids[j])
                if node is None:
                    break
                path.append(node)
            deepest = path[-1]
            if len(deepest.targets) == 1 and nxt in deepest.targets:  # the common case: sole, right
                deepest.targets[nxt][0] += 1
                continue
            selected = best_target(deepest)
            if selected == nxt:
                deepest.targets[nxt][0] += 1
                continue
            deepest.targets[selected][1] += 1
            depth = len(path)
            while depth and nxt not in path[depth - 1].targets:
                depth -= 1
            if depth == 0:  # no h_c: add (e_t) => e_{t+1}
                add(path[0], nxt)
            elif depth < max_length and t - depth >= first:  # extend h_c one event further back
                parent = path[depth - 1]
                key = ids[t - depth]
                child = parent.children.get(key)
                if child is None:
                    child = parent.children[key] = Node()
                add(child, nxt)

    # ---------------------------------------------------------------- prediction

    def fitted_library(self) -> Library:
        """The learned library (a RuntimeError before :meth:`fit` or :meth:`partial_fit`)."""
        try:
            return self.library_
        except AttributeError:
            raise RuntimeError("this PSL is not fitted yet: call fit() or partial_fit() first") from None

    def select(self, history: Sequence[Hashable]) -> Hypothesis | None:
        """The hypothesis that predicts the event after ``history`` (None if none matches)."""
        lib = self.fitted_library()
        history = _as_sequence(history)
        ids = lib.ids(history[-self.max_length :])
        node, depth = lib.deepest(ids, len(ids), self.max_length)
        if node is None:
            return None
        target = lib.best_target(node)
        hits, misses, _serial = node.targets[target]
        return Hypothesis(tuple(history[len(history) - depth :]), lib.events[target], hits, misses)

    def predict(self, history: Sequence[Hashable]) -> Any | None:
        """The predicted next event after ``history`` (most recent last), or None."""
        lib = self.fitted_library()
        history = _as_sequence(history)
        ids = lib.ids(history[-self.max_length :])
        node, _ = lib.deepest(ids, len(ids), self.max_length)
        return None if node is None else lib.events[lib.best_target(node)]

    def predict_action(self, history: Sequence[Hashable]) -> Any:
        """The motor part of the predicted next event, or the fallback action (``stop``)."""
        event = self.predict(history)
        return self.fallback_action if event is None else action_of(event)

    def predict_sequence(self, sequence: Sequence[Hashable]) -> list[Any | None]:
        """``out[t]`` = the prediction of ``sequence[t + 1]`` from ``sequence[: t + 1]``.

        The same as calling :meth:`predict` on every prefix, in one pass.
        """
        lib = self.fitted_library()
        ids = lib.ids(sequence)
        deepest, best_target, events, max_length = lib.deepest, lib.best_target, lib.events, self.max_length
        out: list[Any | None] = []
        for end in range(1, len(ids) + 1):
            node, _ = deepest(ids, end, max_length)
            out.append(None if node is None else events[best_target(node)])
        return out

    def generate(self, start: Sequence[Hashable], n: int) -> list[Any]:
        """Run the library on its own predictions: ``start`` followed by up to ``n`` events.

        Stops early when nothing matches. This is how docs/model.md §7's example
        "regenerates the string from A".
        """
        out = list(start)
        for _ in range(n):
            event = self.predict(out)
            if event is None:
                break
            out.append(event)
        return out

    def nearest_known(
        self,
        event: Hashable,
        sensory: bool = False,
        kept: tuple[int, ...] = (),
        refuse: bool = False,
        exact: tuple[int, ...] = (),
    ) -> Any | None:
        """``event`` if the library has seen it, else the most similar event it has seen.

        Similarity is :func:`semnet_cli.lowlevel.events.event_distance` (same action and gripper
        state preferred, then the fewest laser bins apart; ties: the event seen first).
        Only :class:`~semnet_cli.lowlevel.events.Event` events have a similarity: for others, and for
        an empty library, an unseen event gives None. Answers are cached until the codebook grows.
        ``sensory``: :func:`semnet_cli.lowlevel.events.sensory_distance` instead (what the robot
        perceives first, the action last), among the events that predict something (a
        known event that predicts nothing, e.g. a demonstration's last, is replaced too).
        ``kept``: with ``sensory``, the positions of percepts whose presence (0 or not) a
        substitute must keep, weighed above every bin (sensory_distance), and ``exact`` those
        whose very bin it must keep; ``refuse``: None when no known event keeps them and the
        gripper state.
        """
        return self.fitted_library().nearest_known(event, sensory, kept, refuse, exact)

    @property
    def size(self) -> int:
        """The number of hypotheses in the library (0 before fitting)."""
        return self.library_.size if hasattr(self, "library_") else 0

    def hypotheses(self) -> list[Hypothesis]:
        """Every hypothesis, shorter contexts first."""
        return list(self.fitted_library().hypotheses())


def _as_sequence(history: Sequence[Hashable] | Iterable[Hashable]) -> Sequence[Hashable]:
    """Lists and tuples as they are; anything else (a deque, say) as a list, to be sliced."""
    return history if isinstance(history, (list, tuple)) else list(history)
