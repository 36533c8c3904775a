from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(autouse=True)
def _run_from_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def run_semnet(*args: str, input: str | None = None, check: bool = False) -> subprocess.CompletedProcess:
    """Run the real ``semnet`` console script, as a user would."""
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
def semnet():
    return run_semnet
