"""Timing one run of the real ``semnet`` command line, for the benchmarks."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

SEMNET = str(Path(sys.executable).parent / "semnet")


@dataclass(frozen=True)
class CliRun:
    """One CLI run: wall seconds, CPU seconds (user + system: what the run itself used,
    without the time slices other jobs on a shared machine took meanwhile) and peak
    resident memory (MiB)."""

    wall: float
    cpu: float
    peak_mib: float


def process_run(argv: list[str]) -> CliRun:
    """Run a command once and measure it; a failure ends the benchmark with its error."""
    t = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - t
    if status != 0:
        assert proc.stderr is not None
        raise SystemExit(f"{' '.join(argv)} failed: {proc.stderr.read().decode()}")
    return CliRun(elapsed, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024)


def cli_run(args: list[str]) -> CliRun:
    """Run ``semnet args`` once and measure it (:func:`process_run`)."""
    return process_run([SEMNET, *args])


def run_cli(args: list[str]) -> tuple[float, float]:
    """Wall seconds and peak resident memory (MiB) of one CLI run."""
    run = cli_run(args)
    return run.wall, run.peak_mib
