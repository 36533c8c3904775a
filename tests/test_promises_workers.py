"""Batches and workers that end (pipelines/workers.py, pipelines/record.py): a signal to the
process group, a worker's death or the main process killed end ``learn --jobs`` and
``record-* --out-dir --jobs`` with one line, no process left behind and no session under
its final name that is not whole; an interrupted ``simulate --format ros2`` leaves no bag.

Every wait is for a piece of work to be seen (a worker started, a ``.part`` file), never
for a time; the time limits are generous ceilings for a loaded machine."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import HANG_GUARD_S, ROOT, run_semnet
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.pipelines.sessions import read_session

pytestmark = pytest.mark.slow

ONTOLOGY = "ontologies/apartment.yaml"
SEMNET = str(Path(sys.executable).parent / "semnet")
#: The longest a command may take to end once signalled: the promise is 10 s on an idle
#: machine; the test waits for the end it will see, so its limit is the hang guard, which a
#: loaded machine does not reach.
END_LIMIT_S = HANG_GUARD_S


def _start(*args: object) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [SEMNET, *map(str, args)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal gives a command
    )


def _wait_for(what: Callable[[], bool], proc: subprocess.Popen[str], limit: float = HANG_GUARD_S) -> None:
    deadline = time.monotonic() + limit
    while not what():
        assert proc.poll() is None, f"ended before the moment to signal it: {proc.communicate()}"
        assert time.monotonic() < deadline, "the work to interrupt never started"
        time.sleep(0.02)


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _alive(pid: int) -> bool:
    """Running (a zombie, dead but not yet reaped by an init that does not reap, is not)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _end(proc: subprocess.Popen[str]) -> tuple[int, str]:
    try:
        _, err = proc.communicate(timeout=END_LIMIT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError("the command did not end within the limit") from None
    return proc.returncode, err


def _no_orphans(workers: list[int]) -> None:
    deadline = time.monotonic() + END_LIMIT_S
    while any(_alive(w) for w in workers):
        assert time.monotonic() < deadline, f"workers left behind: {[w for w in workers if _alive(w)]}"
        time.sleep(0.05)


# --------------------------------------------------------------------- record batches


@pytest.fixture(scope="module")
def long_raw_logs(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Path], int]:
    """Four raw logs long enough to be caught while recorded, and the samples of each whole."""
    d = tmp_path_factory.mktemp("raw")
    logs = [write_raw_log(d / f"r{k}.mcap", ROOM_AND_SOFA, seconds=150.0) for k in range(4)]
    run_semnet("record-history", "--ontology", ONTOLOGY, "-i", logs[0], "--out", d / "alone.mcap", check=True)
    return logs, read_session(d / "alone.mcap").samples


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGHUP, signal.SIGTERM])
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_an_interrupted_batch_leaves_only_whole_sessions(
    tmp_path: Path, long_raw_logs: tuple[list[Path], int], signum: int, jobs: str
) -> None:
    logs, whole = long_raw_logs
    out = tmp_path / "s"
    args = ["--ontology", ONTOLOGY, *[a for log in logs for a in ("-i", log)], "--out-dir", out, "--jobs", jobs]
    proc = _start("record-history", *args)
    _wait_for(lambda: out.is_dir() and any(".part" in p.name for p in out.iterdir()), proc)
    workers = _children(proc.pid)
    os.killpg(proc.pid, signum)
    code, err = _end(proc)
    assert code == 128 + signum, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert (len(lines) == 1 and "session(s) were written, each whole" in lines[0]) or "none of the 4" in lines[0], err
    _no_orphans(workers)
    left = sorted(p.name for p in out.iterdir()) if out.exists() else []
    assert not [n for n in left if ".part" in n], left
    for name in left:
        assert read_session(out / name).samples == whole, name
    assert (f"{len(left)} of 4 session(s) were written" if left else "none of the 4 session(s) was written") in err


@pytest.mark.parametrize("victim", ["worker", "main"])
def test_a_batch_whose_process_is_killed_leaves_only_whole_sessions(
    tmp_path: Path, long_raw_logs: tuple[list[Path], int], victim: str
) -> None:
    """SIGKILL of one worker: the batch fails with one line; SIGKILL of the main process:
    its workers notice alone and end. Either way no worker is left and every file under a
    session's name is whole (no ``.part`` file either, once the workers are gone)."""
    logs, whole = long_raw_logs
    out = tmp_path / "s"
    args = ["--ontology", ONTOLOGY, *[a for log in logs for a in ("-i", log)], "--out-dir", out, "--jobs", "2"]
    proc = _start("record-history", *args)
    _wait_for(lambda: out.is_dir() and any(".part" in p.name for p in out.iterdir()), proc)
    workers = _children(proc.pid)
    os.kill(workers[0] if victim == "worker" else proc.pid, signal.SIGKILL)
    code, err = _end(proc)
    if victim == "worker":
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and len(lines) == 1 and "a worker process died" in lines[0], err
        assert "session(s) w" in lines[0], err  # and what was written
    _no_orphans(workers)
    left = sorted(p.name for p in out.iterdir()) if out.exists() else []  # (no session whole: no folder made)
    assert not [n for n in left if ".part" in n], left
    for name in left:
        assert read_session(out / name).samples == whole, name


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_batch_failing_on_one_input_says_which_sessions_were_written(tmp_path: Path, jobs: str) -> None:
    good = [write_raw_log(tmp_path / f"g{k}.mcap", ROOM_AND_SOFA, seconds=2.0) for k in range(2)]
    bad = tmp_path / "z_bad.mcap"
    bad.write_bytes(b"not an mcap file")
    out = tmp_path / "s"
    proc = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "-i", good[0], "-i", good[1], "-i", bad,
        "--out-dir", out, "--jobs", jobs,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and str(bad) in lines[0], proc.stderr
    written = sorted(p.name for p in out.iterdir())
    assert written == ["g0.mcap", "g1.mcap"]
    assert "2 of 3 session(s) were written, each whole" in lines[0] and "g0.mcap" in lines[0]


# --------------------------------------------------------------------- learn --jobs


@pytest.fixture(scope="module")
def long_sessions(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """Sessions whose re-derivation (--rate) keeps two workers busy for a while."""
    d = tmp_path_factory.mktemp("sessions")
    args: list[str] = []
    for k in range(2):
        write_raw_log(d / f"h{k}.raw.mcap", ROOM_AND_SOFA, seconds=200.0 + k)
        write_raw_log(d / f"d{k}.raw.mcap", [*ROOM_AND_SOFA, BLUE_BOX], seconds=199.0 + k, cmd="left")
        run_semnet("record-history", "--ontology", ONTOLOGY, "--rate", "2", "-i", d / f"h{k}.raw.mcap", "--out",
                   d / f"h{k}.mcap", check=True)  # fmt: skip
        run_semnet("record-demo", "--ontology", ONTOLOGY, "--rate", "2", "--behavior", "move", "-i",
                   d / f"d{k}.raw.mcap", "--out", d / f"d{k}.mcap", check=True)  # fmt: skip
        args += ["--history", str(d / f"h{k}.mcap"), "--demo", str(d / f"d{k}.mcap")]
    return args


def _learn(sessions: list[str], out: Path, *extra: str) -> subprocess.Popen[str]:
    return _start("learn", "--ontology", ONTOLOGY, *sessions, "--out", out, "--rate", "4", *extra)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGHUP, signal.SIGTERM])
def test_learn_jobs_ends_on_a_signal_to_its_group(tmp_path: Path, long_sessions: list[str], signum: int) -> None:
    out = tmp_path / "net.yaml"
    proc = _learn(long_sessions, out, "--jobs", "2")
    _wait_for(lambda: len(_children(proc.pid)) >= 2, proc)
    workers = _children(proc.pid)
    os.killpg(proc.pid, signum)
    code, err = _end(proc)
    assert code == 128 + signum and "Traceback" not in err, err
    assert err.strip().splitlines() == [
        f"semnet: interrupted ({signal.Signals(signum).name}); nothing half-written was left"
    ]
    _no_orphans(workers)
    assert not out.exists()


def test_learn_jobs_fails_in_one_line_when_a_worker_dies(tmp_path: Path, long_sessions: list[str]) -> None:
    out = tmp_path / "net.yaml"
    proc = _learn(long_sessions, out, "--jobs", "2")
    _wait_for(lambda: len(_children(proc.pid)) >= 2, proc)
    workers = _children(proc.pid)
    os.kill(workers[0], signal.SIGKILL)
    code, err = _end(proc)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and "a worker process died" in lines[0], err
    _no_orphans(workers)
    assert not out.exists()


def test_learn_jobs_killed_leaves_no_worker_holding_the_lock(tmp_path: Path, long_sessions: list[str]) -> None:
    out = tmp_path / "net.yaml"
    proc = _learn(long_sessions, out, "--jobs", "2")
    _wait_for(lambda: len(_children(proc.pid)) >= 2, proc)
    workers = _children(proc.pid)
    proc.kill()  # SIGKILL to the main process only: the workers must notice alone
    _end(proc)
    _no_orphans(workers)
    import fcntl

    probe = os.open(tmp_path, os.O_RDONLY)
    try:
        fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the next learn here would not wait
    finally:
        os.close(probe)
    assert not out.exists()


# --------------------------------------------------------------------- simulate --format ros2


@pytest.mark.parametrize("fmt", ["ros2", "mcap"])
def test_an_interrupted_simulation_leaves_no_log(tmp_path: Path, fmt: str) -> None:
    out = tmp_path / ("run" if fmt == "ros2" else "run.mcap")
    proc = _start(
        "simulate", "--world", "demos/moving_object/world.yaml", "-s", "explore", "--duration", "3600",
        "--format", fmt, "--out", out,
    )  # fmt: skip
    _wait_for(lambda: any(p.name.startswith(".run") for p in tmp_path.iterdir()), proc)
    os.killpg(proc.pid, signal.SIGINT)
    code, err = _end(proc)
    assert code == 130 and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []
