"""Bad input: one-line errors with file and place, exit code 2, no partial output."""

from __future__ import annotations

import pytest
from conftest import assert_one_line_error
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.io.mcap_log import LogWriter

ONT = "ontologies/apartment.yaml"


def write(path, text):
    path.write_text(text)
    return path


BASE = """semnet: 1
name: t
nodes:
  a: {label: A}
  b: {}
links:
  - [a, b, is-a]
tags:
  "T1": [a]
"""


@pytest.mark.parametrize(
    "text, fragments",
    [
        ("semnet: 1\nnodes: {a: {}\n", [":3:", "malformed YAML"]),
        (BASE.replace("[a, b, is-a]", "[a, zz, is-a]"), [":7:", "unknown node 'zz'"]),
        (BASE.replace('"T1": [a]', '"T1": [nope]'), [":9:", "tag 'T1' names unknown node 'nope'"]),
        (BASE.replace("  b: {}", "  b: {}\n  a: {}"), [":6:", "duplicate node id 'a'"]),
        (BASE.replace("[a, b, is-a]", "[a, a, is-a]"), [":7:", "self link on 'a'"]),
        (BASE.replace("[a, b, is-a]", "{a: a, b: b, weight: -1}"), [":7:", "weight must be positive"]),
        (BASE.replace("  b: {}", "  b: {colour: red}"), [":5:", "unknown key 'colour'"]),
        (BASE.replace("  b: {}", "  b: {energy: two}"), [":5:", "energy must be a whole number"]),
        (BASE.replace("  b: {}", "  B-x: {}"), [":5:", "not lower_snake_case"]),
        (BASE.replace("semnet: 1", "semnet: 7"), [":1:", "newer than this semnet supports"]),
        (BASE + "defaults: {rate: 0}\n", [":10:", "rate must be a positive"]),
        (BASE + "colour: red\n", [":10:", "unknown key 'colour'"]),
    ],
)
def test_ontology_problems_are_reported_with_file_and_line(tmp_path, semnet, text, fragments):
    path = write(tmp_path / "o.yaml", text)
    assert_one_line_error(semnet("validate", path), str(path), *fragments)


def test_every_problem_is_reported_at_once(tmp_path, semnet):
    text = BASE.replace("[a, b, is-a]", "[a, zz, is-a]").replace('"T1": [a]', '"T1": [nope]')
    proc = semnet("validate", write(tmp_path / "o.yaml", text))
    assert_one_line_error(proc, "unknown node 'zz'", "and 1 more", "line 9")


def test_yaml_tags_are_never_executed(tmp_path, semnet):
    marker = tmp_path / "pwned"
    text = f"semnet: 1\nnodes: !!python/object/apply:os.system ['touch {marker}']\n"
    proc = semnet("validate", write(tmp_path / "o.yaml", text))
    assert_one_line_error(proc, "malformed YAML")
    assert not marker.exists()


def test_valid_ontology(semnet):
    proc = semnet("validate", ONT)
    assert proc.returncode == 0 and "23 nodes, 19 links" in proc.stdout


@pytest.mark.parametrize("kind", ["missing", "empty", "text", "truncated"])
def test_bad_log_files(tmp_path, semnet, kind):
    path = tmp_path / "raw.mcap"
    expected = {
        "missing": "no such file",
        "empty": "empty file",
        "text": "not an MCAP file",
        "truncated": "truncated MCAP file",
    }
    if kind == "empty":
        path.write_bytes(b"")
    elif kind == "text":
        path.write_text("hello, robot\n")
    elif kind == "truncated":
        write_raw_log(tmp_path / "full.mcap", ROOM_AND_SOFA, seconds=1.0)
        data = (tmp_path / "full.mcap").read_bytes()
        path.write_bytes(data[: len(data) // 2])
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", path, "--out", out)
    assert_one_line_error(proc, str(path), expected[kind])
    assert not out.exists() and list(tmp_path.glob(".h.mcap*")) == []


def test_log_without_rfid(tmp_path, semnet):
    path = tmp_path / "raw.mcap"
    with LogWriter(path) as log:
        log.write("/cmd", 1, {"action": "forward"})
    out = tmp_path / "h.mcap"
    assert_one_line_error(
        semnet("record-history", "--ontology", ONT, "--input", path, "--out", out), "no /rfid messages"
    )
    assert not out.exists()


def test_unknown_tags_warn_with_counts_and_carry_on(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA + ["E999-DEAD"], seconds=1.0)
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap")
    assert proc.returncode == 0
    assert "warning" in proc.stderr and "11 read(s) of 1 unknown tag(s) ignored: E999-DEAD (11)" in proc.stderr
    assert (tmp_path / "h.mcap").exists()


@pytest.mark.parametrize("rate", ["0", "-5"])
def test_rate_must_be_positive(tmp_path, semnet, rate):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", out, "--rate", rate)
    assert_one_line_error(proc, "--rate must be a positive number")
    assert not out.exists()


def test_bad_rfid_strength_names_the_place(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", [BLUE_BOX], seconds=0.5, strength=[1.5])
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap")
    assert_one_line_error(proc, str(raw), "/rfid at", "must be in [0, 1]")


def test_network_of_a_newer_format_version(tmp_path, semnet):
    net = write(tmp_path / "net.yaml", "semnet: 3\nkind: network\n")
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=0.5)
    assert_one_line_error(
        semnet("perform", "--network", net, "--input", raw), str(net), ":1:", "newer than this semnet"
    )


def test_raw_log_given_to_learn(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=0.5)
    out = tmp_path / "net.yaml"
    proc = semnet("learn", "--ontology", ONT, "--history", raw, "--demo", raw, "--out", out)
    assert_one_line_error(proc, "not a session log")
    assert not out.exists()


def test_sessions_swapped(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=0.5)
    semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap", check=True)
    proc = semnet(
        "learn",
        "--ontology",
        ONT,
        "--history",
        tmp_path / "h.mcap",
        "--demo",
        tmp_path / "h.mcap",
        "--out",
        tmp_path / "n.yaml",
    )
    assert_one_line_error(proc, "history session, but it was given to --demo")


def test_usage_errors_exit_2(semnet):
    proc = semnet("learn", "--bogus")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    proc = semnet("perform", "--network", ONT, "--input", "x.mcap")
    assert_one_line_error(proc, "not a network file")


def test_learn_refuses_to_overwrite_a_file_that_is_not_a_network(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    demo_raw = write_raw_log(tmp_path / "demo_raw.mcap", ROOM_AND_SOFA + [BLUE_BOX], seconds=1.0)
    semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap", check=True)
    semnet(
        "record-demo",
        "--ontology",
        ONT,
        "--behavior",
        "b",
        "--input",
        demo_raw,
        "--out",
        tmp_path / "d.mcap",
        check=True,
    )
    out = write(tmp_path / "notes.yaml", "just: notes\n")
    proc = semnet(
        "learn", "--ontology", ONT, "--history", tmp_path / "h.mcap", "--demo", tmp_path / "d.mcap", "--out", out
    )
    assert_one_line_error(proc, "is not a network file; use --replace")
    assert out.read_text() == "just: notes\n"
