"""``learn --cluster`` ends (pipelines/cluster.py): a scheduler address where nothing, or
something that is not Dask, answers is a one-line error in bounded time; a signal to the
process group during ``--cluster local:2`` ends the command with one line, no traceback
of any worker, no process left behind and no network written."""

from __future__ import annotations

import os
import signal
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import run_semnet_process
from test_promises_workers import ONTOLOGY, _alive, _end, _no_orphans, _start, _wait_for, long_sessions

pytestmark = pytest.mark.slow

__all__ = ["long_sessions"]  # the fixture, shared with the --jobs tests


def _workers(pid: int) -> list[int]:
    """The cluster's worker processes (multiprocessing's spawned children of ``pid``)."""
    found = []
    for child in _descendants(pid):
        try:
            with open(f"/proc/{child}/cmdline", "rb") as cmdline:
                if b"spawn_main" in cmdline.read():
                    found.append(child)
        except OSError:
            continue
    return found


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (the cluster's nanny processes and their workers)."""
    found: list[int] = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", encoding="ascii") as stat:
                    ppid = int(stat.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            if ppid == pid:
                found += [int(entry), *_descendants(int(entry))]
    return found


@pytest.fixture
def server(request: pytest.FixtureRequest) -> Iterator[int]:
    """A TCP server on this machine that accepts and then says nothing (``silent``) or
    answers HTTP (``http``); its port."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    listener.settimeout(0.2)
    stop = threading.Event()
    held: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except OSError:
                continue
            held.append(conn)
            if request.param == "http":
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 11\r\n\r\nbad request" * 20)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield listener.getsockname()[1]
    stop.set()
    thread.join(5.0)
    for conn in held:
        conn.close()
    listener.close()


@pytest.mark.parametrize(
    ("server", "says"),
    [("silent", "no Dask scheduler answered within"), ("http", "what answers there is not a Dask scheduler")],
    indirect=["server"],
)
def test_a_scheduler_address_that_is_not_dask_ends_in_bounded_time(
    tmp_path: Path, long_sessions: list[str], server: int, says: str
) -> None:
    out = tmp_path / "net.yaml"
    started = time.monotonic()
    proc = run_semnet_process(
        "learn", "--ontology", ONTOLOGY, *long_sessions[:4], "--out", out, "--cluster", f"dask://127.0.0.1:{server}"
    )  # fmt: skip
    assert time.monotonic() - started < 60.0  # 6 s to answer, on a loaded machine
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and says in lines[0], proc.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("signum", "delay"),
    [(signal.SIGINT, 0.0), (signal.SIGINT, 1.5), (signal.SIGHUP, 1.5)],  # 0: workers still starting
)
def test_a_signal_to_the_group_ends_a_local_cluster_cleanly(
    tmp_path: Path, long_sessions: list[str], signum: int, delay: float
) -> None:
    out = tmp_path / "net.yaml"
    proc = _start("learn", "--ontology", ONTOLOGY, *long_sessions, "--out", out, "--rate", "10", "--cluster", "local:2")
    # the moment: both worker processes of the cluster started, and past their start
    _wait_for(lambda: len(_workers(proc.pid)) >= 2, proc)
    time.sleep(delay)
    below = _descendants(proc.pid)
    os.killpg(proc.pid, signum)
    code, err = _end(proc)
    assert code == 128 + signum, err
    name = signal.Signals(signum).name
    assert err.strip().splitlines() == [f"semnet: interrupted ({name}); nothing half-written was left"], err
    _no_orphans(below)
    assert not any(_alive(p) for p in below)
    assert not out.exists()


def test_a_local_cluster_whose_command_is_killed_leaves_no_worker(tmp_path: Path, long_sessions: list[str]) -> None:
    out = tmp_path / "net.yaml"
    proc = _start("learn", "--ontology", ONTOLOGY, *long_sessions, "--out", out, "--rate", "10", "--cluster", "local:2")
    _wait_for(lambda: len(_workers(proc.pid)) >= 2, proc)
    time.sleep(1.5)
    below = _descendants(proc.pid)
    proc.kill()  # SIGKILL to the main process only: its workers must notice alone
    _end(proc)
    _no_orphans(below)
    assert not out.exists()
