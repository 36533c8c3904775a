"""Link types are case-exact: a spelling of ``inhibits`` in other case or with spaces is an
error naming its file, line and the known spelling (docs/model.md §3, §9), never a silent
positive link; other types are free names."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import assert_one_line_error, run_semnet

from semnet_cli.core.ontology import INHIBITS, LinkTable
from semnet_cli.core.ontology_file import load_ontology, misspelt_link_type
from semnet_cli.errors import InputFileError, SemnetError


def ontology_text(link: str, version: int = 2) -> str:
    return f"semnet: {version}\nname: t\nnodes:\n  a: {{}}\n  b: {{}}\n  c: {{}}\nlinks:\n  - [a, c, is-a]\n{link}\n"


MISSPELT = ["Inhibits", "INHIBITS", " inhibits", "inhibits ", "iNhIbItS", "\tinhibits"]


@pytest.mark.parametrize("spelling", MISSPELT)
@pytest.mark.parametrize("form", ["short", "long"])
def test_a_misspelt_inhibits_is_an_error_with_file_line_and_spelling(tmp_path: Path, spelling: str, form: str) -> None:
    quoted = '"' + spelling.replace("\t", "\\t") + '"'
    link = f"  - [b, a, {quoted}]" if form == "short" else f"  - {{a: b, b: a, type: {quoted}, weight: 0.5}}"
    path = tmp_path / "o.yaml"
    path.write_text(ontology_text(link))
    with pytest.raises(InputFileError) as err:
        load_ontology(path)
    assert err.value.path == str(path) and err.value.line == 9
    assert f"unknown link type {spelling!r}: did you mean 'inhibits'?" in err.value.message
    assert "case-exact" in err.value.message


@pytest.mark.parametrize("form", ["  - [b, a, inhibits]", "  - {a: b, b: a, type: inhibits, weight: 0.5}"])
def test_the_exact_spelling_is_an_inhibitory_link(tmp_path: Path, form: str) -> None:
    path = tmp_path / "o.yaml"
    path.write_text(ontology_text(form))
    ontology = load_ontology(path)
    assert [link.type for link in ontology.links] == ["is-a", INHIBITS]
    assert ontology.links[1].directed and len(ontology.inhibitory) == 1


@pytest.mark.parametrize("name", ["Is-A", "related-to", "Related-To", "part-of", "inhibits-not", "uninhibits"])
def test_other_types_are_free_names(tmp_path: Path, name: str) -> None:
    path = tmp_path / "o.yaml"
    path.write_text(ontology_text(f"  - [b, a, {name}]", version=1))
    ontology = load_ontology(path)
    assert ontology.links[1].type == name and len(ontology.inhibitory) == 0


def test_misspelt_link_type_names_only_near_spellings() -> None:
    assert [misspelt_link_type(s) for s in MISSPELT] == [INHIBITS] * len(MISSPELT)
    assert misspelt_link_type(INHIBITS) is None
    assert misspelt_link_type("is-a") is None and misspelt_link_type("inhibit") is None


def test_a_misspelling_in_a_bulk_block_is_reported_with_its_line(tmp_path: Path) -> None:
    """The fast path of a large ontology hands the block to the per-link checks."""
    n = 1200
    links = [f"  - [n{i}, n{i + 1}, related-to]" for i in range(n - 1)]
    links[500] = "  - [n500, n501, Inhibits]"
    lines = ["semnet: 2", "name: big", "nodes:", *(f"  n{i}: {{}}" for i in range(n)), "links:", *links]
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n# " + "x" * 200_000 + "\n")
    with pytest.raises(SemnetError, match="unknown link type 'Inhibits'") as err:
        load_ontology(path)
    assert err.value.line == 3 + n + 1 + 501
    links[500] = "  - [n500, n501, related-to]"
    path.write_text("\n".join(lines[: 4 + n] + links) + "\n# " + "x" * 200_000 + "\n")
    assert isinstance(load_ontology(path).links, LinkTable)  # and without it, the bulk path


def test_the_cli_prints_one_line(tmp_path: Path) -> None:
    path = tmp_path / "o.yaml"
    path.write_text(ontology_text("  - [b, a, Inhibits]"))
    proc = run_semnet("validate", path)
    assert_one_line_error(proc, f"{path}:9: unknown link type 'Inhibits': did you mean 'inhibits'?")
