"""Large ontologies load through whole-block checks (io/yamlfile.py bulk blocks, checked by
core/ontology_file.py's bulk_links into a core/ontology.py LinkTable): the same ontology,
graph, digest and errors as the per-link path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from semnet_cli.core.ontology import LinkTable, PassingGraph
from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
from semnet_cli.errors import SemnetError


def text(n: int, pairs: list[tuple[int, int]]) -> str:
    """An ontology file large enough for the YAML fast path (a long comment at its end)."""
    lines = ["semnet: 1", "name: big", "nodes:"] + [f"  n{i}: {{}}" for i in range(n)] + ["links:"]
    lines += [f"  - [n{a}, n{b}, related-to]" for a, b in pairs] + ['tags:\n  "T1": [n3]', "# " + "x" * 200_000]
    return "\n".join(lines) + "\n"


def pairs(n: int, m: int) -> list[tuple[int, int]]:
    rng = np.random.default_rng(0)
    out: dict[tuple[int, int], None] = {}
    while len(out) < m:
        a, b = (int(x) for x in rng.integers(0, n, 2))
        if a != b and (b, a) not in out:
            out[(a, b)] = None
    return list(out)


def test_bulk_loading_gives_the_per_link_ontology(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(text(1500, pairs(1500, 4000)))
    fast = load_ontology(path)
    assert isinstance(fast.links, LinkTable)
    data = fast.to_dict()
    slow = ontology_from_dict(data, str(path))  # plain data: the per-link checks
    assert not isinstance(slow.links, LinkTable)
    assert list(fast.links) == list(slow.links) and fast.digest == slow.digest
    for name in ("indptr", "targets", "share", "max_share"):
        assert np.array_equal(getattr(fast.graph, name), getattr(PassingGraph.build(slow), name))


@pytest.mark.parametrize(
    "bad, message",
    [((5, 5), "self link"), ((7, 2000), "unknown node"), (None, "duplicate link")],
)
def test_bulk_problems_are_reported_as_the_per_link_checks_report_them(tmp_path: Path, bad, message) -> None:
    links = pairs(1500, 3000)
    links.append(links[10] if bad is None else bad)
    path = tmp_path / "bad.yaml"
    path.write_text(text(1500, links))
    with pytest.raises(SemnetError, match=message) as err:
        load_ontology(path)
    assert f":{1500 + 5 + len(links) - 1}:" in str(err.value)  # the line of the bad link
