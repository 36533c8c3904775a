"""README.md's shell examples run as written (the workflow, and the closed loop on the
sensing tutor's demonstrations): copied from the README, run with bash from a folder that
looks like the repository's root, with the installed semnet on PATH."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import HANG_GUARD_S, ROOT

pytestmark = pytest.mark.e2e

README = (ROOT / "README.md").read_text()


def block_after(heading: str, nth: int = 0) -> str:
    """The ``nth`` ```sh block after a README heading."""
    section = README.split(heading, 1)[1]
    return re.findall(r"```sh\n(.*?)```", section, re.S)[nth]


@pytest.fixture
def root_like(tmp_path: Path) -> Path:
    for name in ("ontologies", "demos"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def run(script: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    return subprocess.run(
        ["bash", "-euo", "pipefail", "-c", script],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD_S,
    )


def test_the_workflow_runs_as_written_and_gives_the_numbers_it_explains(root_like):
    proc = run(block_after("## The workflow"), root_like)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout[proc.stdout.index('{\n  "samples"') :])
    report = summary["contexts"]["moving_object"]
    assert (round(report["a_max"], 4), round(report["max_activation"], 4)) == (0.8211, 0.5013)
    assert (f"{report['max_ratio']:.3f}", report["first_trigger_s"], summary["samples"]) == ("0.610", 11.0, 48)
    assert f"{report['active_fraction']:.0%}" == "77%" and report["triggered"]
    actions = {k: f"{v:.0%}" for k, v in summary["actions"].items() if k != "predictions"}
    assert actions == {"psl": "52%", "most_frequent": "64%", "markov_event": "49%", "markov_action": "69%"}
    assert "40 samples at 1 Hz" in proc.stderr and "60 samples at 1 Hz" in proc.stderr


def test_the_closed_loop_example_runs_as_written_and_succeeds(root_like):
    proc = run(block_after("## Low-level control"), root_like)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout[proc.stdout.index('{\n  "world"') :])  # after learn's Table 1
    assert (result["succeeded"], result["success_s"]) == (True, 31.3)
    assert (root_like / "out" / "closed_loop" / "run.mcap").exists()
