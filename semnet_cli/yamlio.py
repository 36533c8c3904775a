"""Safe YAML loading that remembers where every value stood, for one-line errors.

PyYAML's safe loader is the only loader used anywhere in semnet: nothing a file contains
is ever executed. Besides the plain data, :func:`load_yaml` returns the line of every key
and list item, and reports duplicate mapping keys (which PyYAML would silently merge).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from semnet_cli.errors import SemnetError

YamlPath = tuple[Any, ...]

#: libyaml's safe loader when PyYAML was built with it (much faster on large ontologies).
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass
class YamlDocument:
    """A loaded YAML document: its data, and the 1-based line of each key path."""

    path: str
    data: Any
    lines: dict[YamlPath, int] = field(default_factory=dict)
    duplicates: list[tuple[YamlPath, int]] = field(default_factory=list)

    def line(self, *keys: Any) -> int | None:
        """Line of the deepest known prefix of ``keys`` (so a bad value points near itself)."""
        for end in range(len(keys), -1, -1):
            found = self.lines.get(tuple(keys[:end]))
            if found is not None:
                return found
        return None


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


def parse_yaml(text: str, path: str = "<string>") -> YamlDocument:
    """Parse YAML text safely; a syntax error becomes a SemnetError with its line."""
    loader = _SafeLoader(text)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise SemnetError(f"malformed YAML: {exc.problem or exc.context}", path, line) from None
    except yaml.YAMLError as exc:
        raise SemnetError(f"malformed YAML: {exc}", path) from None
    finally:
        loader.dispose()
    doc = YamlDocument(path=path, data=data)
    if node is not None:
        _walk(node, (), doc)
    return doc


def load_yaml(path: str | Path) -> YamlDocument:
    """Read and parse a YAML file; missing or unreadable files are one-line errors."""
    p = Path(path)
    if not p.exists():
        raise SemnetError("no such file", p)
    if p.is_dir():
        raise SemnetError("is a folder, not a YAML file", p)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SemnetError("not a text file (not UTF-8)", p) from None
    except OSError as exc:
        raise SemnetError(f"cannot read: {exc.strerror}", p) from None
    return parse_yaml(text, str(p))


def dump_yaml(data: Any) -> str:
    """Deterministic YAML text (keys in insertion order, no aliases, plain Python types)."""

    class _NoAliasDumper(yaml.SafeDumper):
        def ignore_aliases(self, data: Any) -> bool:
            return True

    return yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False, allow_unicode=True, width=120)
