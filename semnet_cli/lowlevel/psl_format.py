"""Storing a PSL library: the versioned, compact data of the ``library`` key of a network
file's ``psl`` blocks (docs/model.md §7-8, docs/psl.md).

Layout (:func:`to_dict`): ``format`` and ``version``; ``params`` (``max_length``,
``seed``, ``fallback_action``); ``events`` is the codebook (an
:class:`~semnet_cli.lowlevel.events.Event` as ``[sectors, gripper, action]`` when
``event_kind`` is ``"event"``, else the event itself with tuples as lists); ``nodes`` lists
the trie's contexts breadth-first as parallel arrays (``parent``: index of the parent
node, -1 for the root; ``event``: the id of the event one step further back that leads
to it); ``hypotheses`` lists the hypotheses in creation order (which the default
tie-break needs) as parallel arrays (``node``, ``target`` event id, ``hits``, ``misses``).

:func:`from_dict` checks everything and reports the first problem as a one-line
SemnetError; a newer ``version`` is refused. :func:`dumps` / :func:`loads` are the same
data as compact, deterministic JSON bytes.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from typing import Any

from semnet_cli.errors import SemnetError
from semnet_cli.lowlevel.events import STOP, Event
from semnet_cli.lowlevel.psl import PSL, Library, Node

#: Version of the serialised library written by :func:`to_dict`; newer ones are refused.
PSL_FORMAT_VERSION = 1
PSL_FORMAT_NAME = "semnet-psl"


def to_dict(model: PSL) -> dict[str, Any]:
    """A fitted PSL's parameters and library as plain JSON/YAML data (module docstring)."""
    lib = model.fitted_library()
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
            "max_length": model.max_length,
            "seed": model.seed,
            "fallback_action": event_to_json(model.fallback_action),
        },
        "event_kind": kind,
        "events": [event_to_json(e) for e in lib.events],
        "nodes": {"parent": parents, "event": keys},
        "hypotheses": {
            "node": [f[1] for f in found],
            "target": [f[2] for f in found],
            "hits": [f[3] for f in found],
            "misses": [f[4] for f in found],
        },
    }


def from_dict(data: Any, source: str | None = None) -> PSL:
    """Rebuild a fitted PSL from :func:`to_dict`'s data; bad data is a SemnetError."""
    return _LibraryReader(data, source).read()


def dumps(model: PSL) -> bytes:
    """Compact, deterministic JSON bytes of :func:`to_dict` (for a sidecar file)."""
    return json.dumps(to_dict(model), separators=(",", ":"), sort_keys=True, allow_nan=False).encode()


def loads(blob: bytes, source: str | None = None) -> PSL:
    """Read :func:`dumps`'s bytes back."""
    try:
        data = json.loads(blob)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SemnetError(f"PSL library is not JSON ({exc})", source) from None
    return from_dict(data, source)


def event_to_json(event: Any) -> Any:
    """An event as JSON/YAML data: tuples as lists; strings, numbers and None as they are."""
    if isinstance(event, tuple):
        return [event_to_json(e) for e in event]
    if event is None or isinstance(event, (str, int, float, bool)):
        return event
    raise TypeError(f"cannot store event {event!r}: events must be strings, numbers, None or tuples of them")


def event_from_json(value: Any) -> Any:
    """:func:`event_to_json`'s value back (lists as tuples)."""
    if isinstance(value, list):
        return tuple(event_from_json(v) for v in value)
    return value


def as_event(value: Any, fail: Callable[[str], SemnetError]) -> Event:
    """A decoded ``[sectors, gripper, action]`` as an :class:`~semnet_cli.lowlevel.events.Event`
    (``fail`` makes the error for anything else)."""
    if not (isinstance(value, tuple) and len(value) == 3 and isinstance(value[0], tuple)):
        raise fail(f"event {value!r} is not [sectors, gripper, action]")
    return Event(*value)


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
        events = [event_from_json(e) for e in raw]
        if kind == "event":
            events = [as_event(e, self.fail) for e in events]
        try:
            if len(set(events)) != len(events):
                raise self.fail("events must be distinct")
        except TypeError:
            raise self.fail("events must be strings, numbers or lists of them") from None
        return events

    def read(self) -> PSL:
        data = self.header()
        params = data.get("params")
        if not isinstance(params, Mapping):
            raise self.fail("params must be a mapping")
        model = PSL(
            max_length=params.get("max_length"),  # type: ignore[arg-type]
            seed=params.get("seed"),
            fallback_action=event_from_json(params.get("fallback_action", STOP)),
        )
        try:
            model.validate_params()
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
        built: list[Node] = []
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
            node = children[key] = Node()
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
