"""The command line's options reach the pipelines as one typed object each
(semnet_cli/terminal/options.py): the activation parameters as an ActivationOverrides,
checked when made, the same for every command that takes them."""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from typer.testing import CliRunner

from semnet_cli.cli import app, main
from semnet_cli.core.parameters import ActivationOverrides, ActivationParams
from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.pipelines import learn as learn_pipeline
from semnet_cli.pipelines import record as record_pipeline
from semnet_cli.pipelines.record import Recording
from semnet_cli.pipelines.stream import RunStats

ACTIVATION_ARGS = ["--rate", "5", "--energy", "3", "--decay-delay", "0.5", "--half-life", "0.25", "--combine", "max"]
EXPECTED = ActivationOverrides(rate=5.0, energy=3, decay_delay=0.5, half_life=0.25, combine="max")


@pytest.fixture
def received(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """What the record and learn pipelines were called with (they do no work here)."""
    calls: dict[str, Any] = {}

    def fake_record(ontology: Any, inputs: Any, kind: str, **options: Any) -> Recording:
        calls[kind] = options
        return Recording(ActivationParams(), Path("x.mcap"), 1, RunStats())

    def fake_learn(*args: Any, **options: Any) -> Any:
        calls["learn"] = options
        ontology = SimpleNamespace(node_ids=[], labels=[])
        return SimpleNamespace(warnings=[], learned=[], network=SimpleNamespace(ontology=ontology, contexts={}))

    monkeypatch.setattr(record_pipeline, "record", fake_record)
    monkeypatch.setattr(learn_pipeline, "learn_network", fake_learn)
    return calls


@pytest.mark.parametrize(
    ("command", "key"),
    [
        (["record-history", "--ontology", "o.yaml", "-i", "raw.mcap"], "history"),
        (["record-demo", "--ontology", "o.yaml", "-b", "go", "-i", "raw.mcap"], "demonstration"),
        (["learn", "--ontology", "o.yaml", "--history", "h.mcap", "--demo", "d.mcap", "-o", "n.yaml"], "learn"),
    ],
)
def test_every_command_hands_the_pipeline_one_typed_object(received: dict[str, Any], command, key) -> None:
    assert main([*command, *ACTIVATION_ARGS, "-q"] if key != "learn" else [*command, *ACTIVATION_ARGS]) == 0
    overrides = received[key]["overrides"]
    assert type(overrides) is ActivationOverrides and overrides == EXPECTED
    received.clear()
    assert main(command) == 0
    assert received[key]["overrides"] == ActivationOverrides() and not received[key]["overrides"]


def test_topic_options_arrive_as_a_map(received: dict[str, Any]) -> None:
    assert main(["record-history", "--ontology", "o.yaml", "-i", "raw.mcap", "--topic", "scan=/front/scan"]) == 0
    topic_map = received["history"]["topic_map"]
    assert topic_map.roles["scan"].topics == ("/front/scan",) and not topic_map.is_default
    assert topic_map.time == "record"


def test_help_lists_the_simulators_scripts_and_names_arguments() -> None:
    from semnet_cli.sim.tutors import SCRIPTS as SIM_SCRIPTS
    from semnet_cli.terminal.options import SCRIPTS

    assert tuple(SIM_SCRIPTS) == SCRIPTS
    runner = CliRunner()
    simulate = runner.invoke(app, ["simulate", "--help"], env={"COLUMNS": "80"}).output
    assert "--script explore|moving-object|fetch-ball" in simulate
    for command, usage in (("validate", "{PATH}"), ("inspect", "[LOG]"), ("show", "{PATH}")):
        output = runner.invoke(app, [command, "--help"], env={"COLUMNS": "80"}).output
        # typer braces a required argument, brackets an optional one (inspect --live needs no LOG)
        assert f"[OPTIONS] {usage}" in output, output
    for command in ("validate", "record-history", "record-demo", "learn", "perform", "inspect", "simulate", "show"):
        output = runner.invoke(app, [command, "--help"], env={"COLUMNS": "80"}).output
        assert not re.search(r"<(str|text|list)", output), (command, output)


def test_the_command_summaries_are_whole_at_80_columns() -> None:
    output = CliRunner().invoke(app, ["--help"], env={"COLUMNS": "80"}).output
    commands = output.split("Commands:", 1)[1]
    assert "…" not in output and "..." not in commands, output
    assert "  show            Draw an ontology or network (.dot, .svg, .png)." in output.splitlines()
    assert max(len(line) for line in output.splitlines()) <= 80


def test_time_arrives_in_the_topic_map(received: dict[str, Any]) -> None:
    from semnet_cli.io.topic_map import TIME_CHOICES
    from semnet_cli.terminal.options import TIMES

    assert TIMES == TIME_CHOICES
    assert main(["record-demo", "--ontology", "o.yaml", "-b", "go", "-i", "raw.mcap", "--time", "header", "-q"]) == 0
    topic_map = received["demonstration"]["topic_map"]
    assert topic_map.time == "header" and topic_map.is_default


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("rate", 0.0, "--rate"),
        ("energy", -1, "--energy must be a whole number >= 0"),
        ("energy", 2.5, "--energy must be a whole number, got 2.5"),
        ("half_life", 0.0, "--half-life must be a positive number"),
        ("decay_delay", float("nan"), "--decay-delay must be from 0"),
        ("combine", "mean", "--combine must be one of sum, max"),
        ("min_activation", 1.5, "--min-activation must be between 0 and 1"),
    ],
)
def test_overrides_are_checked_when_made(field: str, value: Any, message: str) -> None:
    with pytest.raises(ParameterError, match=message) as caught:
        ActivationOverrides(**{field: value})
    assert isinstance(caught.value, SemnetError)


def test_a_bad_override_is_refused_before_any_file_is_read(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    missing = tmp_path / "absent.yaml"
    code = main(["record-history", "--ontology", str(missing), "-i", str(tmp_path / "raw.mcap"), "--rate", "0"])
    assert code == 2 and "semnet: error: --rate" in capsys.readouterr().err


def test_overrides_lay_over_parameters_and_only_where_given() -> None:
    base = ActivationParams(rate=2.0, energy=5)
    assert ActivationOverrides(energy=3).apply(base) == ActivationParams(rate=2.0, energy=3)
    assert ActivationOverrides().apply(base) == base
    assert ActivationOverrides(rate=1.0).given() == {"rate": 1.0}


def test_the_activation_options_are_declared_once() -> None:
    """Each option name appears in one declaration in the package's command-line layer."""
    root = Path(__file__).resolve().parent.parent / "semnet_cli"
    sources = [root / "cli.py", *sorted((root / "terminal").glob("*.py"))]
    for option in ("--rate", "--energy", "--decay-delay", "--half-life", "--combine", "--topic", "--topics"):
        count = sum(path.read_text().count(f'"{option}"') for path in sources)
        assert count == 1, (option, count)
