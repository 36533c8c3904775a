"""The command line as a newcomer meets it (docs/model.md §2): usage errors are one line with
exit 2, help shows no boxes and no <bool> on flags, -o is --out everywhere, perform's closed-loop
situation is --situation, validate names what it was given, and explore judges no task."""

from __future__ import annotations

import pytest
from conftest import ROOT
from conftest import assert_one_line_error as one_line_error
from rawlogs import ROOM_AND_SOFA, write_raw_log

from semnet_cli.cli import app

ONT = "ontologies/apartment.yaml"
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
COMMANDS = sorted(command.name or command.callback.__name__ for command in app.registered_commands)


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["learn", "--bogus"], ["No such option: --bogus", "(see 'semnet learn --help')"]),
        (["learn"], ["Missing option '--ontology'"]),
        (["record-history", "--ontology", ONT, "--rate", "fast"], ["Invalid value for '--rate'"]),
        (["no-such-command"], ["No such command 'no-such-command'"]),
        (["perform", "--network"], ["Option '--network' requires an argument"]),
        (["inspect"], ["Missing argument"]),
    ],
)
def test_usage_errors_are_one_line_with_exit_2(semnet, args, fragments):
    one_line_error(semnet(*args), *fragments)


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_is_plain_and_shows_no_bool_on_flags(semnet, command):
    proc = semnet(*([command] if command else []), "--help")
    assert proc.returncode == 0 and proc.stdout.startswith("Usage: semnet")
    assert "<bool>" not in proc.stdout and "╭" not in proc.stdout and "│" not in proc.stdout
    if command in ("record-history", "record-demo", "learn"):
        assert "--ontology <path>" in proc.stdout and "-o, --ontology" not in proc.stdout
    if command not in (None, "inspect", "validate"):
        assert "-o, --out" in proc.stdout  # the output, on every command that writes one


def test_o_is_the_output(tmp_path, semnet):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=0.5)
    proc = semnet("record-history", "--ontology", ONT, "-i", raw, "-o", tmp_path / "h.mcap")
    assert proc.returncode == 0 and (tmp_path / "h.mcap").exists(), proc.stderr
    # the old reading (-o ONTOLOGY) cannot overwrite the ontology: --ontology is then missing
    one_line_error(semnet("record-history", "-o", ONT, "-i", raw), "Missing option '--ontology'")


def test_perform_script_is_now_situation(semnet, steady_workflow):
    proc = semnet("perform", "--network", steady_workflow.network, "--sim", WORLD, "--script", "red-ball")
    one_line_error(proc, "perform --script is now --situation", "--situation red-ball")


def test_validate_names_what_it_was_given(tmp_path, semnet, steady_workflow):
    proc = semnet("validate", WORLD)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith(
        "world 'apartment': 4 rooms, 3 doors, 5 furniture, 6 objects, 8 situations — valid"
    )
    proc = semnet("validate", steady_workflow.network)
    assert proc.returncode == 0 and "network 'apartment'" in proc.stdout and "(with PSL) — valid" in proc.stdout
    tags = tmp_path / "tags.yaml"
    tags.write_text('tags:\n  "E200-9999": [box]\n')
    one_line_error(semnet("validate", tags), "a tag database, not an ontology", f"--tags {tags}")
    assert semnet("validate", ONT, "--tags", tags).returncode == 0
    one_line_error(semnet("validate", steady_workflow.raw_demo), "an MCAP log, not a YAML file: semnet inspect")
    broken = tmp_path / "world.yaml"
    broken.write_text(WORLD.read_text().replace("beams: 181", "beams: many"))
    one_line_error(semnet("validate", broken), f"{broken}:", "laser beams must be a whole number")


def test_explore_judges_no_task(tmp_path, semnet):
    proc = semnet("simulate", "--world", WORLD, "--script", "explore", "--duration", "1", "-o", tmp_path / "r.mcap")
    assert proc.returncode == 0 and "no task to judge" in proc.stderr and "not achieved" not in proc.stderr
    proc = semnet(
        "simulate", "--world", WORLD, "--script", "moving-object", "--duration", "1", "-o", tmp_path / "m.mcap"
    )
    assert proc.returncode == 0 and "task not achieved" in proc.stderr


def test_a_world_or_network_given_as_the_ontology_is_named(tmp_path, semnet, steady_workflow):
    raw = steady_workflow.raw_history
    for wrong, kind in ((WORLD, "world"), (steady_workflow.network, "network")):
        proc = semnet("record-history", "--ontology", wrong, "-i", raw, "-o", tmp_path / "h.mcap")
        one_line_error(proc, f"this is a {kind} file, not an ontology")
    assert not (tmp_path / "h.mcap").exists()
