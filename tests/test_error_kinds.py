"""Every error has a kind (semnet_cli/errors.py), each a SemnetError printed as one line:
a file's content is an InputFileError with its path and line, a log's undecodable content a
LogFormatError, an option's value a ParameterError, learning that cannot go on a FitError;
chained to the error that revealed them where there was one."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ONTOLOGY, assert_one_line_error, run_semnet
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli import ContextLearner, FitError, InputFileError, LogFormatError, ParameterError, SemnetError
from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.core.perception import Perception
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.errors import NotFittedError
from semnet_cli.io.atomic import AtomicFile
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.topic_map import build_topic_map
from semnet_cli.io.yamlfile import load_yaml
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.show import build_scene


@pytest.mark.parametrize("kind", [InputFileError, LogFormatError, ParameterError, FitError, NotFittedError])
def test_every_kind_is_a_semnet_error(kind: type[Exception]) -> None:
    assert issubclass(kind, SemnetError)


def test_a_bad_ontology_line_is_an_input_file_error_with_path_and_line(tmp_path: Path) -> None:
    path = tmp_path / "o.yaml"
    path.write_text("semnet: 1\nname: x\nnodes:\n  a: {}\n  b: {}\nlinks:\n  - [a, b]\n  - [a, zz]\n")
    with pytest.raises(InputFileError) as err:
        load_ontology(path)
    assert (err.value.path, err.value.line, err.value.message) == (str(path), 8, "link names unknown node 'zz'")


def test_malformed_yaml_is_an_input_file_error_chained_to_the_parser(tmp_path: Path) -> None:
    path = tmp_path / "o.yaml"
    path.write_text("semnet: 1\nnodes: [a\n")
    with pytest.raises(InputFileError) as err:
        load_yaml(path)
    assert err.value.path == str(path) and err.value.line == 3
    assert err.value.__cause__ is not None and type(err.value.__cause__).__module__.startswith("yaml")


def test_a_missing_file_is_an_input_file_error(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="no such file"):
        load_ontology(tmp_path / "none.yaml")


def test_bad_network_parameters_are_an_input_file_error_chained(tmp_path: Path, steady_workflow) -> None:  # type: ignore[no-untyped-def]
    text = steady_workflow.network.read_text().replace("  rate: 10.0", "  rate: -1.0", 1)
    assert "rate: -1.0" in text
    path = tmp_path / "n.yaml"
    path.write_text(text)
    with pytest.raises(InputFileError, match="parameters: rate must be") as err:
        load_network(path)
    assert err.value.line is not None and isinstance(err.value.__cause__, ValueError)


def test_a_bad_rfid_read_is_a_log_format_error() -> None:
    ontology = load_ontology(ONTOLOGY)
    perception = Perception(ontology, ontology.params(), "run.mcap")
    with pytest.raises(LogFormatError, match='"tags" must be a list of tag ids') as err:
        perception._scan_strengths(LogMessage("/rfid", 0, {"tags": "E200-0001"}))
    assert err.value.path == "run.mcap"


def test_rate_zero_is_a_parameter_error(steady_workflow, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    history, demo = [str(steady_workflow.history)], [str(steady_workflow.demo)]
    with pytest.raises(ParameterError, match="--rate must be"):
        learn_network(
            ONTOLOGY, history, demo, tmp_path / "n.yaml", LearnSettings(), overrides=ActivationOverrides(rate=0.0)
        )
    proc = run_semnet("learn", "--ontology", ONTOLOGY, "--history", *history, "--demo", *demo, "--rate", "0",
                      "--out", tmp_path / "n.yaml")  # fmt: skip
    assert_one_line_error(proc, "--rate must be")
    assert not (tmp_path / "n.yaml").exists()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: build_topic_map(["rfid"]), "--topic rfid: give ROLE=TOPIC"),
        (lambda: build_topic_map(["rfid=reader"]), "a topic is a name starting with '/'"),
        (lambda: build_scene(ONTOLOGY, at_s=1.0), "--at needs --activation"),
        (lambda: ContextLearner(load_ontology(ONTOLOGY), alpha=2.0).fit([], []), "--alpha must be between 0 and 1"),
        (lambda: ContextLearner(load_ontology(ONTOLOGY), inhibitors="maybe").fit([], []), "--inhibitors must be"),
        (lambda: AtomicFile(ONTOLOGY, inputs=[ONTOLOGY]), "this output is an input of the command"),
        (lambda: AtomicFile(Path("ontologies")), "is a folder; give a file name"),
    ],
)
def test_bad_parameters_are_parameter_errors(call, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=message):
        call()


def test_too_few_samples_is_a_fit_error_naming_the_session(tmp_path: Path) -> None:
    raw_history, raw_demo = tmp_path / "raw_h.mcap", tmp_path / "raw_d.mcap"
    write_raw_log(raw_history, ROOM_AND_SOFA, seconds=0.0)  # one read: one sample
    write_raw_log(raw_demo, [*ROOM_AND_SOFA, BLUE_BOX], seconds=2.0)
    history, demo = tmp_path / "h.mcap", tmp_path / "d.mcap"
    run_semnet("record-history", "--ontology", ONTOLOGY, "--input", raw_history, "--out", history, check=True)
    run_semnet("record-demo", "--ontology", ONTOLOGY, "--behavior", "moving_object", "--input", raw_demo,
               "--out", demo, check=True)  # fmt: skip
    with pytest.raises(FitError, match=r"the history has 1 sample\(s\); the t-test needs at least 2") as err:
        learn_network(ONTOLOGY, [str(history)], [str(demo)], tmp_path / "n.yaml", LearnSettings())
    assert err.value.path == str(history) and err.value.behavior is None
    assert isinstance(err.value.__cause__, FitError) and err.value.__cause__.path is None
    proc = run_semnet(
        "learn", "--ontology", ONTOLOGY, "--history", history, "--demo", demo, "--out", tmp_path / "n.yaml"
    )
    assert_one_line_error(proc, f"{history}: the history has 1 sample(s)")


def test_fit_error_from_the_learner_names_the_behaviour() -> None:
    ontology = load_ontology(ONTOLOGY)
    sample = {"living_room": 1.0}
    with pytest.raises(FitError) as err:
        ContextLearner(ontology).fit([sample, sample], {"idle": [sample]})
    assert err.value.behavior == "idle" and err.value.path is None
