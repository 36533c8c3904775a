"""The fast reader for the bulk blocks of large ontologies must agree with PyYAML's safe loader."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.io.yamlfile import _parse_with_loader, parse_yaml

TOKENS = st.sampled_from(
    ["a", "b_1", "yes", "no", "on", "null", "1e3", "0x1f", "12", "n.5", "~", "Off", "x-y", "true", "3.5"]
)


#: tag keys as an ontology may write them: plain (some of them YAML bools, nulls or
#: numbers, which must send the block to the safe loader) and double-quoted words
TAG_KEYS = st.sampled_from(
    ["cup", "yes", "12", "1e3", "~", "x-y", '"hot dog"', '"o\'clock"', '"yes"', '"12"', '"a: b"', '"#1"', '"T"']
)


def ontology_text(ids: list[str], types: list[str], labels: list[str | None], tag_keys: list[str] | None = None) -> str:
    lines = ["semnet: 1", "nodes:"]
    for node, label in zip(ids, labels):
        lines.append(f"  {node}: {{}}" if label is None else f"  {node}: {{label: {label}}}")
    lines.append("links:")
    for i, t in enumerate(types):
        lines.append(f"  - [{ids[i % len(ids)]}, {ids[(i * 7 + 1) % len(ids)]}, {t}]")
    if tag_keys is None:
        lines.append('tags:\n  "T": [a]')
    else:
        lines.append("tags:")
        for i, key in enumerate(tag_keys):
            lines.append(f"  {key}: [{', '.join(ids[(i * 3 + k) % len(ids)] for k in range(1 + i % 3))}]")
    return "\n".join(lines) + "\n"


@settings(max_examples=25, deadline=None)
@given(
    st.lists(TOKENS, min_size=1, max_size=5),
    st.lists(TOKENS, min_size=1, max_size=4),
    st.lists(st.one_of(st.none(), TOKENS, st.just("Living Room")), min_size=1, max_size=3),
    st.lists(TAG_KEYS, min_size=1, max_size=4),
)
def test_fast_path_equals_the_safe_loader(id_pool, type_pool, label_pool, tag_pool):
    n = 1500
    ids = [f"{id_pool[i % len(id_pool)]}" if i < len(id_pool) else f"n{i}" for i in range(n)]
    types = [type_pool[i % len(type_pool)] for i in range(n)]
    labels = [label_pool[i % len(label_pool)] for i in range(n)]
    tag_keys = [tag_pool[i % len(tag_pool)] if i < 2 * len(tag_pool) else f"w{i}" for i in range(n)]
    text = ontology_text(ids, types, labels, tag_keys) + "# " + "x" * 200_000 + "\n"  # large enough for the fast path
    fast = parse_yaml(text, "f.yaml")
    slow = _parse_with_loader(text, "f.yaml")
    assert fast.data == slow.data
    assert sorted(fast.duplicates) == sorted(slow.duplicates)
    first_tag = tag_keys[0].strip('"')
    for key in [("nodes", ids[-1]), ("links", 0), ("links", n - 1), ("tags", first_tag), ("tags", f"w{n - 1}")]:
        assert fast.line(*key) == slow.line(*key), key


def test_fast_path_is_taken_for_canonical_large_blocks(monkeypatch):
    import semnet_cli.io.yamlfile as yamlio

    ids = [f"n{i}" for i in range(2000)]
    keys = [f'"word {i}"' for i in range(2000)]
    text = ontology_text(ids, ["is-a"] * 2000, [None] * 2000, keys) + "# " + "x" * 200_000 + "\n"
    calls = []
    original = yamlio._parse_block
    monkeypatch.setattr(yamlio, "_parse_block", lambda *a: calls.append(a[0]) or original(*a))
    doc = parse_yaml(text)
    assert calls == ["nodes", "links", "tags"]
    assert doc.data["tags"]["word 1999"] == [f"n{(1999 * 3 + k) % 2000}" for k in range(1 + 1999 % 3)]
    assert len(doc.data["links"]) == 2000 and doc.line("links", 1999) == 2000 + 2 + 1 + 2000
