"""``semnet validate`` knows a topic map (io/topic_map.py's format) and checks it as
``--topics`` reads it, instead of reporting it as a broken ontology."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import assert_one_line_error, run_semnet

from semnet_cli.errors import InputFileError
from semnet_cli.io.topic_map import is_topic_map_document, load_topic_map, topic_map_from_document
from semnet_cli.io.yamlfile import parse_yaml
from semnet_cli.pipelines.validate import validate_file

FULL = """semnet: 1
kind: topic-map
rfid:
  topic: /reader/tags
  fields:
    tags: ids
    strength: {field: rssi, range: [-80, -30]}
cmd: /base/cmd_vel
gripper: null
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "map.yaml"
    path.write_text(text)
    return path


def test_a_topic_map_is_validated_as_one(tmp_path: Path) -> None:
    path = write(tmp_path, FULL)
    proc = run_semnet("validate", path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == (
        f"{path}: topic map: rfid /reader/tags (custom fields), cmd /base/cmd_vel, gripper off — valid\n"
    )


def test_a_map_without_kind_is_a_map(tmp_path: Path) -> None:
    result = validate_file(write(tmp_path, "rfid: /reader/tags\nscan: /front/scan\n"))
    assert result.kind == "topic-map"
    assert result.description == "topic map: rfid /reader/tags, scan /front/scan — valid"


@pytest.mark.parametrize(
    "text, where, message",
    [
        ("kind: topic-map\nrfid: /r\nscan: front\n", 3, "scan: a topic is a name starting with '/', got 'front'"),
        ("rfid: /r\nscna: /s\n", 2, "unknown role 'scna' (roles: rfid, cmd, scan, pose, gripper)"),
        ("kind: topic-map\nrfid:\n  topic: /r\n  fields: {strength: rssi}\n", 4, "rfid: fields must name tags"),
        ("semnet: 2\nkind: topic-map\ncmd: /c\n", 1, "semnet: format version must be 1, got 2"),
    ],
)
def test_a_broken_map_is_reported_as_a_map(tmp_path: Path, text: str, where: int, message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(InputFileError) as err:
        validate_file(path)
    assert (err.value.path, err.value.line, err.value.message.split(" (and ")[0]) == (str(path), where, message)
    proc = run_semnet("validate", path)
    assert_one_line_error(proc, f"{path}:{where}: {message}")
    assert "ontology" not in proc.stderr and "'nodes'" not in proc.stderr


def test_tags_do_not_go_with_a_map(tmp_path: Path) -> None:
    path = write(tmp_path, FULL)
    assert_one_line_error(
        run_semnet("validate", path, "--tags", path), "--tags goes with an ontology; this is a topic-map file"
    )


def test_recognising_a_map() -> None:
    def doc(text: str) -> bool:
        return is_topic_map_document(parse_yaml(text))

    assert doc(FULL) and doc("rfid: /r\n") and doc("semnet: 1\ncmd: /c\nfoo: 1\n")
    assert not doc("semnet: 1\nname: x\nnodes: {a: {}}\n")  # an ontology
    assert not doc("rfid: /r\nnodes: {a: {}}\n")  # an ontology with a stray key
    assert not doc("kind: network\nrfid: /r\n") and not doc("- rfid\n") and not doc("semnet: 1\n")


def test_the_document_reader_is_the_file_reader(tmp_path: Path) -> None:
    path = write(tmp_path, FULL)
    assert topic_map_from_document(parse_yaml(FULL, str(path))) == load_topic_map(path)


def test_an_ontology_is_still_an_ontology() -> None:
    assert validate_file("ontologies/apartment.yaml").kind == "ontology"
