"""demos/wordnet: the converter (WordNet data lines -> ontology) on the committed excerpt,
its parts on hand-made lines, and the demo's benchmark without WordNet installed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
WORDNET = ROOT / "demos" / "wordnet"
sys.path.insert(0, str(WORDNET))
import convert  # noqa: E402

from semnet_cli.core.activation import ActivationEngine  # noqa: E402
from semnet_cli.core.ontology_file import load_ontology  # noqa: E402
from semnet_cli.errors import SemnetError  # noqa: E402

SOURCE = WORDNET / "excerpt" / "data.noun.excerpt"
EXCERPT = WORDNET / "excerpt" / "wordnet-excerpt.yaml"

# Three data lines in WordNet's format (glosses shortened): a hypernym with its hyponym
# pointing back, a part, a pointer to a verb and one to a synset not given.
LINES = [
    "00000001 03 n 01 animal 0 002 ~ 00000002 n 0000 %p 00000003 n 0000 | a living thing",
    "00000002 05 n 02 dog 0 domestic_dog 0 003 @ 00000001 n 0000 + 01234567 v 0101 @ 09999999 n 0000 | barks",
    "00000003 05 n 01 yes 0 001 #p 00000001 n 0000 | a part",
]


def test_the_committed_excerpt_is_what_the_converter_makes_of_its_source(tmp_path: Path) -> None:
    out = tmp_path / "excerpt.yaml"
    assert convert.main(["--data", str(SOURCE), "--out", str(out), "--name", "wordnet_excerpt"]) == 0
    assert out.read_bytes() == EXCERPT.read_bytes()
    assert (WORDNET / "excerpt" / "LICENSE").read_text().count("Princeton University") >= 2


def test_the_excerpt_loads_as_an_ontology_with_typed_links_and_lemma_tags() -> None:
    ontology = load_ontology(EXCERPT)
    assert ontology.size == 300
    labels = dict(zip(ontology.node_ids, ontology.labels))
    assert labels["n02084071"] == "dog" and labels["n02083346"] == "canine"
    types = {(link.a, link.b): link.type for link in ontology.links}
    assert types[("n02084071", "n02083346")] == "is-a"  # dog is a canine
    assert types[("n08765890", "n08697827")] == "instance-of"  # Sweden is an instance of a European country
    assert types[("n02084071", "n02158846")] == "has-part"  # a dog has a flag (its tail)
    assert {"is-a", "instance-of", "has-part", "has-member"} <= set(types.values())
    assert ontology.tags["dog"] == ("n02084071",) and ontology.tags["domestic dog"] == ("n02084071",)


def test_activation_spreads_along_wordnet_links_as_the_model_says() -> None:
    """docs/model.md §4: dog has 21 links in the excerpt, canine 2 (dog and carnivore), so a
    read of "dog" gives canine 1/21 and carnivore 1/21 · 1/2."""
    ontology = load_ontology(EXCERPT)
    engine = ActivationEngine(ontology, ontology.params())
    index = ontology.index
    dog = index["n02084071"]
    assert sum(dog in (index[link.a], index[link.b]) for link in ontology.links) == 21
    active = engine.step(np.array([dog]), np.ones(1)).to_dense(ontology.size)
    assert active[dog] == 1.0
    assert active[index["n02083346"]] == pytest.approx(1 / 21, rel=1e-12)
    assert active[index["n02075296"]] == pytest.approx(1 / 42, rel=1e-12)


def test_lines_convert_to_links_one_per_pair_and_drop_what_is_not_given() -> None:
    synsets = list(convert.read_synsets(LINES, "lines"))
    assert [s.lemmas for s in synsets] == [["animal"], ["dog", "domestic_dog"], ["yes"]]
    assert synsets[1].pointers[1] == ("+", "01234567", "v")
    # animal ~ dog and dog @ animal are one link (the first type met: ~ is not converted, @ is);
    # animal %p yes and yes #p animal are one has-part link; the verb and 09999999 are dropped
    assert convert.links(synsets) == [("n00000001", "n00000003", "has-part"), ("n00000002", "n00000001", "is-a")]
    tags = {"animal": ["n00000001"], "dog": ["n00000002"], "domestic dog": ["n00000002"], "yes": ["n00000003"]}
    assert convert.tags(synsets) == tags
    assert [convert.label(s.lemmas) for s in synsets] == ["animal", "dog", "yes.n"]  # YAML would read yes as true
    assert convert.label(["Aston_Martin's/x"]) == "Aston Martin s x"


def test_the_license_header_is_skipped_and_a_bad_line_is_named() -> None:
    assert list(convert.read_synsets(["  1 This software and database ...  ", *LINES[:1]], "d")) != []
    with pytest.raises(SemnetError, match="d:2: not a WordNet data line"):
        list(convert.read_synsets([LINES[0], "00000009 03 n zz dog"], "d"))
    with pytest.raises(SemnetError, match="no synset 12345678"):
        convert.excerpt(list(convert.read_synsets(LINES, "d")), ["12345678"], 10)


def test_an_excerpt_is_the_hypernym_chain_then_the_hyponyms() -> None:
    synsets = list(convert.read_synsets(LINES, "lines"))
    assert [s.offset for s in convert.excerpt(synsets, ["00000002"], 2)] == ["00000001", "00000002"]
    assert [s.offset for s in convert.excerpt(synsets, ["00000001"], 10)] == ["00000001", "00000002", "00000003"]


def test_the_benchmark_without_wordnet_says_how_to_install_it_and_exits_2(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(WORDNET / "bench_wordnet.py"), "--data", str(tmp_path / "none" / "data.noun")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert result.stderr.strip().endswith(
        "apt-get update && apt-get install -y wordnet-base (as root, or with sudo before each apt-get)"
    )
    assert result.stderr.count("\n") == 1 and "sudo apt-get" not in result.stderr


def test_a_missing_or_bad_file_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.yaml"
    assert convert.main(["--data", str(tmp_path / "missing"), "--out", str(out)]) == 2
    bad = tmp_path / "data.noun"
    bad.write_text(LINES[0] + "\n00000009 03 n zz dog\n")
    assert convert.main(["--data", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and f"{bad}:2: not a WordNet data line" in err and not out.exists()
