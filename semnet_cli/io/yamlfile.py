"""Safe YAML loading that remembers where every value stood, for one-line errors.

PyYAML's safe loader is the only loader used anywhere in semnet: nothing a file contains
is ever executed. Besides the plain data, :func:`load_yaml` returns the line of every key
and list item, and reports duplicate mapping keys (which PyYAML would silently merge).

Three guards make sure no file of a few hundred bytes can exhaust time or memory
(docs/model.md §8): aliases may add at most :data:`MAX_ALIAS_EXPANSION` nodes to a
document ("billion laughs"), an alias may not refer to a node that contains it (a
recursive alias), and collections nest at most :data:`MAX_DEPTH` levels; each is a
one-line error naming the line. And a number written ``1.0e12`` is a number, as YAML 1.2
says, not the string PyYAML's YAML 1.1 rules make of it (they want ``1.0e+12``).
"""

from __future__ import annotations

import gc
import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from semnet_cli.errors import InputFileError, existing_file

YamlPath = tuple[Any, ...]

#: libyaml's safe loader when PyYAML was built with it (much faster on large ontologies).
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: How many nodes aliases may add to a document beyond the nodes it spells out.
MAX_ALIAS_EXPANSION = 100_000
#: How deep collections may nest (semnet's own files nest about ten levels).
MAX_DEPTH = 100

_FLOAT_TAG = "tag:yaml.org,2002:float"
#: YAML 1.2 floats with an exponent that YAML 1.1 (PyYAML) reads as strings: 1e12, 1.0e12, .5E-3.
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")


class _Loader(_SafeLoader):  # type: ignore[misc,valid-type]
    """The safe loader, reading ``1.0e12`` as a number (module docstring)."""


class _Dumper(yaml.SafeDumper):
    """The safe dumper without aliases, quoting strings the loader would read as numbers."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


for _cls in (_Loader, _Dumper):
    _cls.add_implicit_resolver(_FLOAT_TAG, _EXPONENT_FLOAT, list("-+0123456789."))


@dataclass
class YamlDocument:
    """A loaded YAML document: its data, and the 1-based line of each key path."""

    path: str
    data: Any
    lines: dict[YamlPath, int] = field(default_factory=dict)
    duplicates: list[tuple[YamlPath, int]] = field(default_factory=list)
    #: the bulk blocks read by the fast path (:func:`_fast_blocks`): their lines, found only
    #: when an error needs one, and their columns (``links``: the ends and types as lists)
    blocks: dict[str, BulkBlock] = field(default_factory=dict)

    def line(self, *keys: Any) -> int | None:
        """Line of the deepest known prefix of ``keys`` (so a bad value points near itself)."""
        for end in range(len(keys), -1, -1):
            prefix = tuple(keys[:end])
            found = self.lines.get(prefix)
            if found is None and end == 2 and prefix[0] in self.blocks:
                found = self.blocks[prefix[0]].line(prefix[1])
            if found is not None:
                return found
        return None


class BulkBlock:
    """A ``links:`` or ``nodes:`` block read by the fast path: the line of each item or
    key is looked up in the block's text only when asked (an error message needs it), so
    loading a large ontology builds no per-item line table."""

    def __init__(self, name: str, block: list[str], first_line: int, columns: tuple[list[str], ...]) -> None:
        self.name = name
        self.columns = columns
        self._block = block
        self._first = first_line
        self._index: dict[Any, int] | None = None

    def line(self, key: Any) -> int | None:
        if self._index is None:
            numbers = [self._first + k for k, text in enumerate(self._block) if text.strip()]
            if self.name == "links":
                self._index = dict(enumerate(numbers))
            else:
                self._index = {}
                for number, node in zip(numbers, self.columns[0]):
                    self._index.setdefault(node, number)
        return self._index.get(key)


def _walk(node: yaml.Node, prefix: YamlPath, doc: YamlDocument) -> None:
    doc.lines.setdefault(prefix, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: set[Any] = set()
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else repr(key_node)
            path = prefix + (key,)
            if key in seen:
                doc.duplicates.append((path, key_node.start_mark.line + 1))
                continue
            seen.add(key)
            doc.lines[path] = key_node.start_mark.line + 1
            _walk(value_node, path, doc)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            path = prefix + (index,)
            doc.lines[path] = item.start_mark.line + 1
            _walk(item, path, doc)


# Lines of the two bulk blocks of an ontology in their plain canonical shapes:
#   "  - [a, b, type]" under "links:" and "  node_id: {}" / "  node_id: {label: Word words}" under "nodes:".
_LINK_LINE = re.compile(r"^  - \[([A-Za-z0-9_.-]+), ([A-Za-z0-9_.-]+)(?:, ([A-Za-z0-9_.-]+))?\]$")
_NODE_LINE = re.compile(
    r"^  ([A-Za-z0-9_]+): \{(?:label: ([A-Za-z0-9_.][A-Za-z0-9_. ]*[A-Za-z0-9_.]|[A-Za-z0-9_.]))?\}$"
)
#: and "  word: [node, node]" / '  "some words": [node]' under "tags:" (a double-quoted key of
#: printable ASCII with no quote or backslash is the same string unquoted: nothing to unescape).
_TAG_LINE = re.compile(r'^  (?:"([ !#-\[\]-~]*)"|([A-Za-z0-9_.-]+)): \[([A-Za-z0-9_.-]+(?:, [A-Za-z0-9_.-]+)*)\]$')
_STR_TAG = "tag:yaml.org,2002:str"


def _plain_strings(tokens: set[str]) -> bool:
    """Whether YAML reads every token as a plain string (not a bool, null, number, ...)."""
    sure = _SURE_STRING.fullmatch
    tokens = {t for t in tokens if not sure(t) or t.lower() in _YAML_WORDS}  # the rest: ask the resolver
    loader = _Loader("")
    try:
        return all(loader.resolve(yaml.ScalarNode, token, (True, False)) == _STR_TAG for token in tokens)
    finally:
        loader.dispose()


#: The same shapes, matched over a whole block at once.
_LINK_LINES = re.compile(_LINK_LINE.pattern, re.M)
_NODE_LINES = re.compile(_NODE_LINE.pattern, re.M)
_TAG_LINES = re.compile(_TAG_LINE.pattern, re.M)
#: the bulk blocks, by name: each item's pattern, and what the safe loader reads for the blanked block
_BULK_BLOCKS = {"links": (_LINK_LINES, "[]"), "nodes": (_NODE_LINES, "{}"), "tags": (_TAG_LINES, "{}")}
#: Plain scalars that YAML reads as strings for certain: a letter or ``_`` first, then
#: letters, digits, ``_``, ``.``, ``-`` (and no bool or null word, checked apart).
_SURE_STRING = re.compile(r"[A-Za-z_][A-Za-z0-9_.-]*")
_YAML_WORDS = {"yes", "no", "true", "false", "on", "off", "null", "y", "n"}


def _fast_blocks(text: str) -> tuple[str, dict[str, tuple[Any, BulkBlock]]]:
    """Parse the bulk ``links:`` / ``nodes:`` / ``tags:`` blocks of a large ontology without PyYAML.

    A block is taken only when every one of its lines has the canonical shape above and
    every token resolves to a plain YAML string, so the result is exactly what the safe
    loader would build; the block is then blanked (same line count) for the safe loader to
    parse the rest. Anything else is left to the safe loader untouched.
    """
    lines = text.split("\n")
    taken: dict[str, tuple[Any, BulkBlock]] = {}
    i = 0
    while i < len(lines):
        key = lines[i].rstrip()
        if key[:-1] not in _BULK_BLOCKS or not key.endswith(":"):
            i += 1
            continue
        j = i + 1
        while j < len(lines) and (lines[j].startswith("  ") or not lines[j].strip()):
            j += 1
        parsed = _parse_block(key[:-1], lines[i + 1 : j], i + 2)
        if parsed is not None and key[:-1] not in taken:
            taken[key[:-1]] = parsed
            lines[i] = key + " " + _BULK_BLOCKS[key[:-1]][1]
            for k in range(i + 1, j):
                lines[k] = ""
        i = j
    return "\n".join(lines), taken


def _parse_block(name: str, block: list[str], first_line: int) -> tuple[Any, BulkBlock] | None:
    """One bulk block in a few whole-block operations: a multi-line regex finds every item,
    and the block is taken only when it found one per non-blank line."""
    text = "\n".join(block)
    items = _BULK_BLOCKS[name][0].findall(text)
    filled = len(block) - block.count("")  # (lines of spaces alone, rare, are counted exactly below)
    if len(items) < 1000 or (len(items) != filled and len(items) != sum(1 for line in block if line.strip())):
        return None  # small blocks, or a line of another shape: the safe loader reads them and reports everything
    if name == "tags":
        return _tags_block(block, first_line, items)
    columns = tuple(list(column) for column in zip(*items))
    tokens = set(columns[0]).union(*columns[1:])
    tokens.discard("")
    if not _plain_strings(tokens):
        return None
    if name == "links":
        a, b, types = columns
        data: Any = [[x, y, t] if t else [x, y] for x, y, t in zip(a, b, types)]
        return data, BulkBlock(name, block, first_line, (a, b, types))
    nodes, labels = columns
    data = {}
    for node, label in zip(nodes, labels):
        data[node] = {"label": label} if label else {}  # a repeated id's last value wins, as with the safe loader
    bulk = BulkBlock(name, block, first_line, (nodes, labels))
    return data, bulk


def _tags_block(block: list[str], first_line: int, items: list[tuple[str, str, str]]) -> tuple[Any, BulkBlock] | None:
    """A ``tags:`` block: tag -> its node ids. A quoted key is taken as it stands; a plain key
    and every id must resolve to a plain string, as for the other blocks."""
    keys = [quoted or plain for quoted, plain, _ids in items]
    lists = [ids.split(", ") for _quoted, _plain, ids in items]
    tokens = {plain for _quoted, plain, _ids in items if plain}.union(*lists)
    if not _plain_strings(tokens):
        return None
    data = dict(zip(keys, lists))  # a repeated tag's last value wins, as with the safe loader
    return data, BulkBlock("tags", block, first_line, (keys,))


def _key_duplicates(bulk: BulkBlock) -> list[tuple[YamlPath, int]]:
    """The repeated keys of a nodes or tags block, with their lines (as the safe loader's walk reports them)."""
    seen: set[str] = set()
    out: list[tuple[YamlPath, int]] = []
    numbers = [bulk._first + k for k, text in enumerate(bulk._block) if text.strip()]
    for number, key in zip(numbers, bulk.columns[0]):
        if key in seen:
            out.append(((bulk.name, key), number))
        seen.add(key)
    return out


def parse_yaml(text: str, path: str = "<string>") -> YamlDocument:
    """Parse YAML text safely; a syntax error becomes an InputFileError with its line."""
    text, fast = _fast_blocks(text) if len(text) > 200_000 else (text, {})
    doc = _parse_with_loader(text, path)
    if fast and isinstance(doc.data, dict):
        for name, (data, bulk) in fast.items():
            if doc.data.get(name) in ([], {}):
                doc.data[name] = data
                doc.blocks[name] = bulk
                if name != "links" and len(data) != len(bulk.columns[0]):
                    doc.duplicates.extend(_key_duplicates(bulk))
    return doc


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _check_structure(root: yaml.Node, path: str) -> None:
    """Refuse recursive aliases, aliases expanding beyond :data:`MAX_ALIAS_EXPANSION` extra
    nodes, and nesting deeper than :data:`MAX_DEPTH`, naming the line (module docstring).

    An alias is the very node its anchor names, so the composed document is a graph; one
    depth-first pass computes every node's size with aliases expanded (memoised, so an
    alias-free document costs one visit per node), and a node met again while it is still
    being visited is a cycle.
    """
    expanded: dict[int, int] = {}  # id(node) -> its size with aliases expanded
    visiting = {id(root)}
    stack = [(root, iter(_children(root)))]
    spelled = 0  # distinct nodes finished so far
    while stack:
        node, pending = stack[-1]
        child = next(pending, None)
        if child is None:
            stack.pop()
            visiting.discard(id(node))
            spelled += 1
            size = expanded[id(node)] = 1 + sum(expanded[id(c)] for c in _children(node))
            if size > spelled + MAX_ALIAS_EXPANSION:
                raise InputFileError(
                    f"aliases expand this to {size:,} nodes, more than {MAX_ALIAS_EXPANSION:,} beyond "
                    "what the file spells out (a YAML alias bomb?)",
                    path,
                    node.start_mark.line + 1,
                )
            continue
        if id(child) in visiting:
            raise InputFileError(
                f"recursive alias: the node anchored at line {child.start_mark.line + 1} contains itself",
                path,
                node.start_mark.line + 1,
            )
        if id(child) in expanded:
            continue  # an alias of a node already measured
        if len(stack) >= MAX_DEPTH:
            raise InputFileError(f"nested more than {MAX_DEPTH} levels deep", path, child.start_mark.line + 1)
        visiting.add(id(child))
        stack.append((child, iter(_children(child))))


def _parse_with_loader(text: str, path: str) -> YamlDocument:
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is not None:
            _check_structure(node, path)
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise InputFileError(f"malformed YAML: {exc.problem or exc.context}", path, line) from exc
    except yaml.YAMLError as exc:
        raise InputFileError(f"malformed YAML: {exc}", path) from exc
    except RecursionError:  # the pure-Python composer, without libyaml, recurses per level
        raise InputFileError(f"malformed YAML: nested more than {MAX_DEPTH} levels deep", path) from None
    finally:
        loader.dispose()
    doc = YamlDocument(path=path, data=data)
    if node is not None:
        _walk(node, (), doc)
    return doc


@contextmanager
def no_gc() -> Iterator[None]:
    """The cyclic garbage collector paused: loading a large file makes millions of small
    containers and no cycles, and the collector's passes over them (each one over all that
    survived the last) cost more than the parse itself (docs/performance.md)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def load_yaml(path: str | Path) -> YamlDocument:
    """Read and parse a YAML file; missing or unreadable files are one-line errors."""
    p = existing_file(path, "a YAML file")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError("not a text file (not UTF-8)", p) from exc
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror}", p) from exc
    return parse_yaml(text, str(p))


def dump_yaml(data: Any) -> str:
    """Deterministic YAML text (keys in insertion order, no aliases, plain Python types)."""

    # allow_unicode=False: PyYAML writes some characters (U+0085) raw that it then cannot read back.
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=False, width=120)


def file_float(value: float) -> float | str:
    """A float as semnet's YAML files store it: 12 significant digits (enough for every
    printed figure, and stable across platforms); infinities and NaN as the strings
    ``inf``, ``-inf`` and ``nan``, which every reader of the format accepts."""
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if math.isnan(value):
        return "nan"
    return float(f"{value:.12g}")
