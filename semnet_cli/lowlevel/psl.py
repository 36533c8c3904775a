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
and plain Python objects; ``bench/bench_psl.py`` measures their throughput.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel.events import STOP, Event, action_of, event_distance, sensory_distance

#: Version of the serialised library written by :meth:`PSL.to_dict`; newer ones are refused.
PSL_FORMAT_VERSION = 1
PSL_FORMAT_NAME = "semnet-psl"

_MASK64 = (1 << 64) - 1


def _splitmix64(x: int) -> int:
    """A well-mixed 64-bit hash of ``x`` (stable across processes, unlike ``hash``)."""
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


class _Node:
    """One context of the trie: ``targets`` maps a target event id to ``[hits, misses, serial]``.

    ``serial`` is the hypothesis' creation number (0, 1, ... over the library).
    """

    __slots__ = ("children", "targets")

    def __init__(self) -> None:
        self.children: dict[int, _Node] = {}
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
    root: _Node = field(default_factory=_Node)
    size: int = 0  #: number of hypotheses (also the next creation number)
    nearest: dict[Any, Any] = field(default_factory=dict, repr=False)  #: cache of nearest_known
    nearest_for: int = field(default=0, repr=False)  #: codebook size the cache is valid for

    def intern(self, event: Any) -> int:
        """The id of ``event``, adding it to the codebook when new."""
        i = self.index.get(event)
        if i is None:
            i = len(self.events)
            self.events.append(event)
            self.index[event] = i
        return i

    def nearest_known(self, event: Any, sensory: bool = False) -> Any | None:
        """See :meth:`PSL.nearest_known`. The cache is emptied whenever the codebook grows."""
        if event in self.index and (not sensory or self._predicts(self.index[event])):
            return event
        if not isinstance(event, Event):
            return None
        if self.nearest_for != len(self.events):
            self.nearest, self.nearest_for = {}, len(self.events)
        key = (event, sensory)
        if key not in self.nearest:
            known = [
                e for i, e in enumerate(self.events) if isinstance(e, Event) and (not sensory or self._predicts(i))
            ]
            distance = sensory_distance if sensory else event_distance
            self.nearest[key] = min(known, key=lambda e: distance(event, e)) if known else None
        return self.nearest[key]

    def _predicts(self, i: int) -> bool:
        """Whether event ``i`` ends the context of some hypothesis (a last event of a
        demonstration may not: standing in for an unseen event, it would predict nothing)."""
        node = self.root.children.get(i)
        return node is not None and bool(node.targets)

    def ids(self, events: Iterable[Any]) -> list[int]:
        """Ids of known events; an unknown event becomes -1 (it matches no context)."""
        get = self.index.get
        return [get(e, -1) for e in events]

    def add(self, node: _Node, target: int) -> None:
        """Create hypothesis ``context(node) => target`` with one hit."""
        node.targets[target] = [1, 0, self.size]
        self.size += 1

    def priority(self, serial: int) -> int:
        """Tie-break rank of the hypothesis created as number ``serial`` (larger wins)."""
        if self.seed is None:
            return -serial
        return _splitmix64((self.seed * 0x100000001B3 + serial) & _MASK64)

    def best_target(self, node: _Node) -> int:
        """The selected target among one node's hypotheses (see the module docstring)."""
        best, best_key = -1, None
        for target, (hits, misses, serial) in node.targets.items():
            key = (hits / (hits + misses), hits, self.priority(serial))
            if best_key is None or key > best_key:
                best, best_key = target, key
        return best

    def deepest(self, ids: Sequence[int], end: int, max_length: int) -> tuple[_Node | None, int]:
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

    def walk(self) -> Iterator[tuple[tuple[int, ...], _Node]]:
        """Every node with its reversed context of event ids, breadth-first, in insertion order."""
        level: list[tuple[tuple[int, ...], _Node]] = [((k,), n) for k, n in self.root.children.items()]
        while level:
            yield from level
            level = [(rev + (k,), child) for rev, node in level for k, child in node.children.items()]

    def hypotheses(self) -> Iterator[Hypothesis]:
        """Every hypothesis, shorter contexts first."""
        for rev_ctx, node in self.walk():
            context = tuple(self.events[i] for i in reversed(rev_ctx))
            for target, (hits, misses, _serial) in node.targets.items():
                yield Hypothesis(context, self.events[target], hits, misses)


def _check_seed(seed: Any) -> None:
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise ValueError(f"seed must be a whole number or None, got {seed!r}")


class PSL:
    """Predictive Sequence Learning, with a scikit-learn-like interface.

    Parameters (kept apart from what is learned): ``max_length`` — the longest context a
    hypothesis may have; ``seed`` — the tie-break order (None: oldest hypothesis first);
    ``fallback_action`` — what :meth:`predict_action` returns when no hypothesis matches.
    Learned state: ``library_`` (absent until :meth:`fit` or :meth:`partial_fit`).
    """

    def __init__(self, max_length: int = 10, seed: int | None = None, fallback_action: Any = STOP) -> None:
        if isinstance(max_length, bool) or not isinstance(max_length, int) or max_length < 1:
            raise ValueError(f"max_length must be a whole number >= 1, got {max_length!r}")
        _check_seed(seed)
        self.max_length = max_length
        self.seed = seed
        self.fallback_action = fallback_action

    def get_params(self) -> dict[str, Any]:
        return {"max_length": self.max_length, "seed": self.seed, "fallback_action": self.fallback_action}

    def __repr__(self) -> str:
        state = f", size={self.size}" if hasattr(self, "library_") else ""
        return f"PSL(max_length={self.max_length}, seed={self.seed}{state})"

    # ------------------------------------------------------------------ training

    def fit(self, sequences: Iterable[Sequence[Hashable]]) -> PSL:
        """Learn a fresh library from demonstrations (each one a sequence of events)."""
        self.library_ = Library(seed=self.seed)
        for sequence in sequences:
            self.partial_fit(sequence)
        return self

    def partial_fit(self, sequence: Sequence[Hashable]) -> PSL:
        """Learn from one more demonstration, keeping what is already learned."""
        if not hasattr(self, "library_"):
            self.library_ = Library(seed=self.seed)
        lib = self.library_
        self._train(lib, [lib.intern(e) for e in sequence])
        return self

    def _train(self, lib: Library, ids: list[int]) -> None:
        """The training loop of the module docstring over one sequence of event ids."""
        root_children = lib.root.children
        max_length = self.max_length
        best_target, add = lib.best_target, lib.add
        for t in range(len(ids) - 1):
            nxt = ids[t + 1]
            node = root_children.get(ids[t])
            if node is None:  # nothing matches: add (e_t) => e_{t+1}
                node = root_children[ids[t]] = _Node()
                add(node, nxt)
                continue
            path = [node]  # matched nodes at depth 1, 2, ...
            j = t
            while len(path) < max_length and j > 0:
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
            elif depth < max_length and t - depth >= 0:  # extend h_c one event further back
                parent = path[depth - 1]
                key = ids[t - depth]
                child = parent.children.get(key)
                if child is None:
                    child = parent.children[key] = _Node()
                add(child, nxt)

    # ---------------------------------------------------------------- prediction

    def _library(self) -> Library:
        try:
            return self.library_
        except AttributeError:
            raise RuntimeError("this PSL is not fitted yet: call fit() or partial_fit() first") from None

    def select(self, history: Sequence[Hashable]) -> Hypothesis | None:
        """The hypothesis that predicts the event after ``history`` (None if none matches)."""
        lib = self._library()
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
        lib = self._library()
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
        lib = self._library()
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

    def nearest_known(self, event: Hashable, sensory: bool = False) -> Any | None:
        """``event`` if the library has seen it, else the most similar event it has seen.

        Similarity is :func:`semnet_cli.lowlevel.events.event_distance` (same action and gripper
        state preferred, then the fewest laser bins apart; ties: the event seen first).
        Only :class:`~semnet_cli.lowlevel.events.Event` events have a similarity: for others, and for
        an empty library, an unseen event gives None. Answers are cached until the codebook grows.
        ``sensory``: :func:`semnet_cli.lowlevel.events.sensory_distance` instead (what the robot
        perceives first, the action last), among the events that predict something (a
        known event that predicts nothing, e.g. a demonstration's last, is replaced too).
        """
        return self._library().nearest_known(event, sensory)

    @property
    def size(self) -> int:
        """The number of hypotheses in the library (0 before fitting)."""
        return self.library_.size if hasattr(self, "library_") else 0

    def hypotheses(self) -> list[Hypothesis]:
        """Every hypothesis, shorter contexts first."""
        return list(self._library().hypotheses())

    # ------------------------------------------------------------- serialisation

    def to_dict(self) -> dict[str, Any]:
        """The parameters and library as plain JSON/YAML data, compact and versioned.

        Layout: ``events`` is the codebook (an :class:`~semnet_cli.lowlevel.events.Event` as
        ``[sectors, gripper, action]`` when ``event_kind`` is ``"event"``, else the event
        itself with tuples as lists); ``nodes`` lists the trie's contexts breadth-first as
        parallel arrays (``parent``: index of the parent node, -1 for the root; ``event``:
        the id of the event one step further back that leads to it); ``hypotheses`` lists
        the hypotheses in creation order (which the default tie-break needs) as parallel
        arrays (``node``, ``target`` event id, ``hits``, ``misses``).
        """
        lib = self._library()
        parents: list[int] = []
        keys: list[int] = []
        number: dict[tuple[int, ...], int] = {}  # reversed context -> its node's index
        found: list[tuple[int, int, int, int, int]] = []
        for rev_ctx, node in lib.walk():
            me = number[rev_ctx] = len(parents)
            parents.append(number[rev_ctx[:-1]] if len(rev_ctx) > 1 else -1)
            keys.append(rev_ctx[-1])
            found.extend((serial, me, target, hits, misses) for target, (hits, misses, serial) in node.targets.items())
        found.sort()
        kind = "event" if all(isinstance(e, Event) for e in lib.events) else "plain"
        return {
            "format": PSL_FORMAT_NAME,
            "version": PSL_FORMAT_VERSION,
            "params": {
                "max_length": self.max_length,
                "seed": self.seed,
                "fallback_action": _event_to_json(self.fallback_action),
            },
            "event_kind": kind,
            "events": [_event_to_json(e) for e in lib.events],
            "nodes": {"parent": parents, "event": keys},
            "hypotheses": {
                "node": [f[1] for f in found],
                "target": [f[2] for f in found],
                "hits": [f[3] for f in found],
                "misses": [f[4] for f in found],
            },
        }

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> PSL:
        """Rebuild a fitted PSL from :meth:`to_dict`'s data; bad data is a SemnetError."""
        return _LibraryReader(data, source).read(cls)

    def dumps(self) -> bytes:
        """Compact, deterministic JSON bytes of :meth:`to_dict` (for a sidecar file)."""
        return json.dumps(self.to_dict(), separators=(",", ":"), sort_keys=True, allow_nan=False).encode()

    @classmethod
    def loads(cls, blob: bytes, source: str | None = None) -> PSL:
        """Read :meth:`dumps`'s bytes back."""
        try:
            data = json.loads(blob)
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise SemnetError(f"PSL library is not JSON ({exc})", source) from None
        return cls.from_dict(data, source)


def _as_sequence(history: Sequence[Hashable] | Iterable[Hashable]) -> Sequence[Hashable]:
    """Lists and tuples as they are; anything else (a deque, say) as a list, to be sliced."""
    return history if isinstance(history, (list, tuple)) else list(history)


def _event_to_json(event: Any) -> Any:
    if isinstance(event, tuple):
        return [_event_to_json(e) for e in event]
    if event is None or isinstance(event, (str, int, float, bool)):
        return event
    raise TypeError(f"cannot store event {event!r}: events must be strings, numbers, None or tuples of them")


def _event_from_json(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_event_from_json(v) for v in value)
    return value


class _LibraryReader:
    """Checks and decodes a serialised library, reporting the first problem in one line."""

    def __init__(self, data: Any, source: str | None) -> None:
        self.data = data
        self.source = source

    def fail(self, message: str) -> SemnetError:
        return SemnetError(f"PSL library: {message}", self.source)

    def int_list(self, table: Mapping[str, Any], name: str, n: int | None, lo: int, hi: int | None) -> list[int]:
        values = table.get(name)
        if not isinstance(values, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            raise self.fail(f"{name} must be a list of whole numbers")
        if n is not None and len(values) != n:
            raise self.fail(f"{name} has {len(values)} entries, expected {n}")
        for v in values:
            if v < lo or (hi is not None and v >= hi):
                raise self.fail(f"{name} value {v} out of range")
        return values

    def header(self) -> Mapping[str, Any]:
        data = self.data
        if not isinstance(data, Mapping):
            raise self.fail("must be a mapping")
        if data.get("format") != PSL_FORMAT_NAME:
            raise self.fail(f"format must be {PSL_FORMAT_NAME!r}, got {data.get('format')!r}")
        version = data.get("version")
        if isinstance(version, bool) or not isinstance(version, int) or version < 1:
            raise self.fail(f"version must be a whole number >= 1, got {version!r}")
        if version > PSL_FORMAT_VERSION:
            raise self.fail(f"version {version} is newer than this semnet reads ({PSL_FORMAT_VERSION}); upgrade semnet")
        return data

    def events(self, data: Mapping[str, Any]) -> list[Any]:
        raw = data.get("events")
        if not isinstance(raw, list):
            raise self.fail("events must be a list")
        kind = data.get("event_kind", "plain")
        if kind not in ("event", "plain"):
            raise self.fail(f"event_kind must be 'event' or 'plain', got {kind!r}")
        events = [_event_from_json(e) for e in raw]
        if kind == "event":
            for e in events:
                if not (isinstance(e, tuple) and len(e) == 3 and isinstance(e[0], tuple)):
                    raise self.fail(f"event {e!r} is not [sectors, gripper, action]")
            events = [Event(*e) for e in events]
        try:
            if len(set(events)) != len(events):
                raise self.fail("events must be distinct")
        except TypeError:
            raise self.fail("events must be strings, numbers or lists of them") from None
        return events

    def read(self, cls: type[PSL]) -> PSL:
        data = self.header()
        params = data.get("params")
        if not isinstance(params, Mapping):
            raise self.fail("params must be a mapping")
        try:
            model = cls(
                max_length=params.get("max_length"),  # type: ignore[arg-type]
                seed=params.get("seed"),
                fallback_action=_event_from_json(params.get("fallback_action", STOP)),
            )
        except ValueError as exc:
            raise self.fail(str(exc)) from None
        events = self.events(data)
        nodes, hyps = data.get("nodes"), data.get("hypotheses")
        if not isinstance(nodes, Mapping) or not isinstance(hyps, Mapping):
            raise self.fail("nodes and hypotheses must be mappings of lists")
        parents = self.int_list(nodes, "parent", None, -1, None)
        n = len(parents)
        keys = self.int_list(nodes, "event", n, 0, len(events))
        h_node = self.int_list(hyps, "node", None, 0, n)
        m = len(h_node)
        h_target = self.int_list(hyps, "target", m, 0, len(events))
        h_hits = self.int_list(hyps, "hits", m, 1, None)
        h_misses = self.int_list(hyps, "misses", m, 0, None)

        lib = Library(seed=model.seed)
        for e in events:
            lib.intern(e)
        built: list[_Node] = []
        depth = [0] * n
        for i, (parent, key) in enumerate(zip(parents, keys)):
            if parent >= i:
                raise self.fail(f"node {i}: its parent {parent} must come before it")
            children = lib.root.children if parent < 0 else built[parent].children
            if key in children:
                raise self.fail(f"node {i}: duplicate context")
            depth[i] = 1 if parent < 0 else depth[parent] + 1
            if depth[i] > model.max_length:
                raise self.fail(f"node {i}: context longer than max_length {model.max_length}")
            node = children[key] = _Node()
            built.append(node)
        for serial, (i, target, hits, misses) in enumerate(zip(h_node, h_target, h_hits, h_misses)):
            if target in built[i].targets:
                raise self.fail(f"hypothesis {serial}: duplicate target at node {i}")
            built[i].targets[target] = [hits, misses, serial]
        empty = [i for i, node in enumerate(built) if not node.targets]
        if empty:
            raise self.fail(f"node {empty[0]} holds no hypothesis")
        lib.size = m
        model.library_ = lib
        return model


# ------------------------------------------------------------------ evaluation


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
        if on not in ("event", "action"):
            raise ValueError(f"on must be 'event' or 'action', got {on!r}")
        self.on = on

    def _state(self, event: Any) -> Any:
        return event if self.on == "event" else action_of(event)

    def fit(self, sequences: Iterable[Sequence[Hashable]]) -> MarkovAction:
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

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the Markov tables as ``[state, action]`` pairs in first-seen order."""
        states = list(self.markov_event.table_)
        return {
            "version": PSL_FORMAT_VERSION,
            "most_frequent": _event_to_json(self.most_frequent.action_),
            "event_kind": "event" if all(isinstance(e, Event) for e in states) else "plain",
            "markov_event": [[_event_to_json(k), _event_to_json(v)] for k, v in self.markov_event.table_.items()],
            "markov_action": [[_event_to_json(k), _event_to_json(v)] for k, v in self.markov_action.table_.items()],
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
                state = _event_from_json(state)
                if as_events:
                    if not (isinstance(state, tuple) and len(state) == 3 and isinstance(state[0], tuple)):
                        raise fail(f"state {state!r} is not [sectors, gripper, action]")
                    state = Event(*state)
                table[state] = _event_from_json(action)
            tables.append(table)
        most = MostFrequentAction()
        most.action_ = _event_from_json(data.get("most_frequent", STOP))
        markovs = []
        for on, table in zip(("event", "action"), tables):
            m = MarkovAction(on)
            m.table_, m.default_ = table, most.action_
            markovs.append(m)
        return cls(most, markovs[0], markovs[1])


def action_accuracy(predicted: Sequence[Any], sequence: Sequence[Hashable]) -> float:
    """Share of ``t`` in ``0 .. n-2`` with ``predicted[t] == action(sequence[t + 1])``."""
    n = len(sequence) - 1
    if n <= 0:
        return 0.0
    return sum(p == action_of(e) for p, e in zip(predicted, sequence[1:])) / n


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
