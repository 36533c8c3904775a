"""Timing one run of the real ``semnet`` command line, for the benchmarks."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

SEMNET = str(Path(sys.executable).parent / "semnet")


def run_cli(args: list[str]) -> tuple[float, float]:
    """Wall seconds and peak resident memory (MiB) of one CLI run."""
    t = time.perf_counter()
    proc = subprocess.Popen([SEMNET, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - t
    if status != 0:
        assert proc.stderr is not None
        raise SystemExit(f"semnet {' '.join(args)} failed: {proc.stderr.read().decode()}")
    return elapsed, usage.ru_maxrss / 1024
