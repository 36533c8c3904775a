"""Shared fixtures: the CLI run in-process (and as a real process for smoke tests), and the
steady-read workflow recorded and learned once per test run through the Python API."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import settings

# CI runs the property tests on a fixed sequence of examples (reproducible, never flaky);
# a developer's run draws new ones each time and so keeps finding new edge cases.
settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from rawlogs import BLUE_BOX, RED_BALL, ROOM_AND_SOFA, write_raw_log  # noqa: E402

from semnet_cli.cli import main  # noqa: E402
from semnet_cli.core.ontology_file import load_ontology  # noqa: E402
from semnet_cli.core.statistics import LearnSettings  # noqa: E402
from semnet_cli.pipelines.learn import learn_network  # noqa: E402
from semnet_cli.pipelines.record import record_session  # noqa: E402

ONTOLOGY = ROOT / "ontologies" / "apartment.yaml"


@pytest.fixture(autouse=True)
def _run_from_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def run_semnet(
    *args: object, input: str | bytes | None = None, check: bool = False
) -> subprocess.CompletedProcess[str]:
    """Run the CLI in this process (``semnet_cli.cli.main``, as the console script does),
    with its own stdin (bytes, when given, as a real stdin's ``buffer``), stdout and stderr;
    the result looks like a finished process."""
    argv = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    stdin = (
        io.TextIOWrapper(io.BytesIO(input), encoding="utf-8") if isinstance(input, bytes) else io.StringIO(input or "")
    )
    saved_stdin = sys.stdin
    sys.stdin = stdin
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    finally:
        sys.stdin = saved_stdin
    proc = subprocess.CompletedProcess(["semnet", *argv], code, out.getvalue(), err.getvalue())
    if check and code != 0:
        raise AssertionError(f"semnet {' '.join(argv)} exited {code}:\n{proc.stderr}")
    return proc


def run_semnet_process(
    *args: object, input: str | None = None, check: bool = False
) -> subprocess.CompletedProcess[str]:
    """Run the real ``semnet`` console script as a separate process, as a user would."""
    exe = Path(sys.executable).parent / "semnet"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "semnet_cli.cli"]
    proc = subprocess.run(
        [*cmd, *map(str, args)],
        input=input,
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "COLUMNS": "200"},
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"semnet {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stderr}")
    return proc


@pytest.fixture
def semnet():  # type: ignore[no-untyped-def]
    return run_semnet


@dataclass(frozen=True)
class SteadyWorkflow:
    """Steady RFID reads (tests/rawlogs.py) recorded and learned once: the history (the living
    room and its sofa, 40 samples at 10 Hz), the blue-box demonstration (60 samples), the
    network learned from them, and raw test runs of the red ball and of the empty room."""

    folder: Path
    raw_history: Path
    raw_demo: Path
    raw_red_ball: Path
    raw_empty: Path
    history: Path
    demo: Path
    network: Path


@pytest.fixture(scope="session")
def steady_workflow(tmp_path_factory: pytest.TempPathFactory) -> SteadyWorkflow:
    d = tmp_path_factory.mktemp("steady")
    write_raw_log(d / "raw_history.mcap", ROOM_AND_SOFA, seconds=3.9)  # 40 samples
    write_raw_log(d / "raw_demo.mcap", [*ROOM_AND_SOFA, BLUE_BOX], seconds=5.9)  # 60 samples
    write_raw_log(d / "raw_redball.mcap", [*ROOM_AND_SOFA, RED_BALL], seconds=2.0)
    write_raw_log(d / "raw_empty.mcap", ROOM_AND_SOFA, seconds=2.0)
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params()
    record_session(ontology, params, [str(d / "raw_history.mcap")], str(d / "history.mcap"), "history")
    record_session(ontology, params, [str(d / "raw_demo.mcap")], str(d / "demo.mcap"), "demonstration", "moving_object")
    learn_network(ONTOLOGY, [str(d / "history.mcap")], [str(d / "demo.mcap")], d / "network.yaml", LearnSettings())
    return SteadyWorkflow(
        d,
        d / "raw_history.mcap",
        d / "raw_demo.mcap",
        d / "raw_redball.mcap",
        d / "raw_empty.mcap",
        d / "history.mcap",
        d / "demo.mcap",
        d / "network.yaml",
    )


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    """A usage or input error as every command must give one: exit 2, one line on stderr
    that starts ``semnet: error:`` and holds each fragment."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("semnet: error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
