"""WordNet 3.0 nouns (``data.noun``) -> a semnet ontology (YAML).

Each noun synset becomes a node ``n<offset>`` (its eight-digit byte offset in
``data.noun``, WordNet's own synset id), labelled with its first lemma. Its pointers become
typed links, one per pair of synsets (undirected, weight 1, as docs/model.md §3 reads them):

=============  ==============  ============================================
WordNet        semnet type     direction written
=============  ==============  ============================================
``@``          ``is-a``        [hyponym, hypernym]
``@i``         ``instance-of`` [instance, class]
``%p``         ``has-part``    [whole, part]
``%m``         ``has-member``  [group, member]
``%s``         ``has-substance`` [whole, substance]
``&``          ``similar-to``  [synset, synset]
=============  ==============  ============================================

The inverse pointers (``~`` hyponym, ``#p`` holonym, ...) say the same thing from the
other end and are skipped; a pair linked twice keeps the first type met in file order.
Noun synsets carry no ``&`` (similarity is an adjective relation in WordNet), so on the
noun file that row converts nothing; it is there for a file that has it. Pointers to
synsets outside the input (another part of speech, or lines left out of an excerpt)
are dropped.

Tags: every lemma, lower-cased (``dog``, ``hot dog``), tags the synsets it names, in file
order, so a perceived word activates all its senses.

The output is plain canonical YAML (one short line a node and a link), which semnet's
loader reads by its fast path. Usage::

    python demos/wordnet/convert.py --data /usr/share/wordnet/data.noun --out out/wordnet.yaml
    python demos/wordnet/convert.py --data data.noun --excerpt 02084071,02958343,08765890 --size 300 \\
        --lines-out excerpt/data.noun.excerpt --out excerpt/wordnet-excerpt.yaml
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import write_text_atomic

#: WordNet pointer symbol -> (semnet link type, whether the link is written target first).
LINK_TYPES: dict[str, tuple[str, bool]] = {
    "@": ("is-a", False),
    "@i": ("instance-of", False),
    "%p": ("has-part", False),
    "%m": ("has-member", False),
    "%s": ("has-substance", False),
    "&": ("similar-to", False),
}
#: Characters a label keeps for semnet's fast YAML path (others become spaces).
_LABEL_CHARS = re.compile(r"[^A-Za-z0-9_. ]+")
#: Labels YAML certainly reads as text (a letter first; no yes/no/true/false/on/off/null).
_SURE_TEXT = re.compile(r"[A-Za-z_][A-Za-z0-9_. ]*")
_YAML_WORDS = {"yes", "no", "true", "false", "on", "off", "null", "y", "n"}


@dataclass
class Synset:
    """One line of ``data.noun``: its offset, lemmas and pointers (symbol, target offset, part of speech)."""

    offset: str
    lemmas: list[str]
    pointers: list[tuple[str, str, str]] = field(default_factory=list)

    @property
    def node(self) -> str:
        return f"n{self.offset}"


def parse_line(line: str, where: str, number: int) -> Synset | None:
    """A data line as a :class:`Synset` (None for the license header's lines, which start
    with two spaces); a malformed line is a one-line error naming its place."""
    if line.startswith("  ") or not line.strip():
        return None
    fields = line.split(" | ", 1)[0].split()
    try:
        offset, _lex, _type, w_hex = fields[:4]
        words = int(w_hex, 16)
        lemmas = [fields[4 + 2 * k] for k in range(words)]
        at = 4 + 2 * words
        count = int(fields[at])
        pointers = [(fields[at + 1 + 4 * k], fields[at + 2 + 4 * k], fields[at + 3 + 4 * k]) for k in range(count)]
    except (ValueError, IndexError):
        raise SemnetError("not a WordNet data line (offset, words, pointers)", where, number) from None
    if not (len(offset) == 8 and offset.isdigit()):
        raise SemnetError(f"synset offset {offset!r} is not eight digits", where, number)
    return Synset(offset, lemmas, pointers)


def read_synsets(lines: Iterable[str], where: str) -> Iterator[Synset]:
    for number, line in enumerate(lines, 1):
        synset = parse_line(line, where, number)
        if synset is not None:
            yield synset


def label(lemmas: list[str]) -> str:
    """The first lemma as words (``domestic_dog`` -> ``domestic dog``), in characters the
    fast YAML path reads (others become spaces); a word YAML would read as something else
    than text (``yes``, ``true``, ``1000``) gets WordNet's ``.n`` (``yes.n``)."""
    text = " ".join(_LABEL_CHARS.sub(" ", lemmas[0].replace("_", " ")).split()) or "synset"
    if _SURE_TEXT.fullmatch(text) and text.lower() not in _YAML_WORDS:
        return text
    return text if yaml.safe_load(text) == text else f"{text}.n"


def links(synsets: list[Synset]) -> list[tuple[str, str, str]]:
    """The typed links (module docstring), one per pair, in file order."""
    known = {s.offset for s in synsets}
    seen: set[tuple[str, str]] = set()
    out = []
    for synset in synsets:
        for symbol, target, pos in synset.pointers:
            if symbol not in LINK_TYPES or pos != "n" or target not in known or target == synset.offset:
                continue
            pair = (min(synset.offset, target), max(synset.offset, target))
            if pair in seen:
                continue
            seen.add(pair)
            kind, reverse = LINK_TYPES[symbol]
            a, b = (target, synset.offset) if reverse else (synset.offset, target)
            out.append((f"n{a}", f"n{b}", kind))
    return out


def tags(synsets: list[Synset]) -> dict[str, list[str]]:
    """Each lower-cased lemma (underscores as spaces) -> the synsets it names, in file order."""
    out: dict[str, list[str]] = {}
    for synset in synsets:
        for lemma in synset.lemmas:
            nodes = out.setdefault(lemma.replace("_", " ").lower(), [])
            if synset.node not in nodes:
                nodes.append(synset.node)
    return out


def ontology_yaml(synsets: list[Synset], name: str) -> str:
    """The ontology as YAML text (canonical lines; tags as JSON strings, which YAML reads)."""
    lines = [
        "# Converted from WordNet 3.0 (data.noun) by demos/wordnet/convert.py; WordNet's license: LICENSE.",
        "semnet: 1",
        f"name: {name}",
        "defaults: {energy: 4}",
        "nodes:",
    ]
    lines += [f"  {s.node}: {{label: {label(s.lemmas)}}}" for s in synsets]
    lines.append("links:")
    lines += [f"  - [{a}, {b}, {kind}]" for a, b, kind in links(synsets)]
    lines.append("tags:")
    lines += [f"  {json.dumps(tag)}: [{', '.join(nodes)}]" for tag, nodes in tags(synsets).items()]
    return "\n".join(lines) + "\n"


def excerpt(synsets: list[Synset], roots: list[str], size: int) -> list[Synset]:
    """At most ``size`` synsets near the ``roots``: their hypernym chains to the top, then
    their hyponyms, instances, parts and members breadth first, in file order (a small,
    connected piece)."""
    by_offset = {s.offset: s for s in synsets}
    missing = [r for r in roots if r not in by_offset]
    if missing:
        raise SemnetError(f"no synset {missing[0]} in the input")
    chosen = set(roots)
    todo = list(roots)
    while todo:  # the hypernym chain
        pointers = by_offset[todo.pop()].pointers
        up = [t for sym, t, pos in pointers if sym in ("@", "@i") and pos == "n" and t in by_offset]
        todo += [t for t in up if t not in chosen]
        chosen.update(up)
    frontier = list(roots)
    while frontier and len(chosen) < size:  # hyponyms, instances and parts, breadth first
        nxt = []
        for offset in frontier:
            for sym, t, pos in by_offset[offset].pointers:
                wanted = sym in ("~", "~i", "%p", "%m", "%s") and pos == "n" and t in by_offset and t not in chosen
                if wanted and len(chosen) < size:
                    chosen.add(t)
                    nxt.append(t)
        frontier = nxt
    return [s for s in synsets if s.offset in chosen]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--data", required=True, help="WordNet's data.noun (or an excerpt of its lines)")
    parser.add_argument("--out", required=True, help="the ontology YAML to write")
    parser.add_argument("--name", default="wordnet_nouns")
    parser.add_argument("--excerpt", metavar="OFFSET,...", help="convert only synsets near these")
    parser.add_argument("--size", type=int, default=300, help="synsets in the excerpt")
    parser.add_argument("--lines-out", help="also write the data lines the excerpt came from")
    args = parser.parse_args(argv)
    try:
        text = Path(args.data).read_text(encoding="utf-8")
        synsets = list(read_synsets(text.splitlines(), args.data))
        if args.excerpt:
            synsets = excerpt(synsets, args.excerpt.split(","), args.size)
            wanted = {s.offset for s in synsets}
            if args.lines_out:
                kept = "".join(f"{line}\n" for line in text.splitlines() if line[:8] in wanted)
                write_text_atomic(args.lines_out, kept, inputs=[args.data])
        write_text_atomic(args.out, ontology_yaml(synsets, args.name), inputs=[args.data])
    except SemnetError as exc:
        print(f"convert: error: {exc.render()}", file=sys.stderr)
        return 2
    except (OSError, UnicodeDecodeError) as exc:
        print(f"convert: error: {args.data}: {getattr(exc, 'strerror', None) or exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
