"""``learn --cluster``: the per-session summaries computed on a Dask cluster (docs/scaling.md).

The work per session log is :func:`semnet_cli.pipelines.summaries.summarise_session`, the
same function ``--jobs`` runs in local processes; the summaries come back in session order
and merge exactly as they do there, so the network file is byte-identical to ``--jobs 1``.
Dask (``dask.distributed``) is an optional dependency (the ``cluster`` extra: ``make install``,
or ``pip install -e '.[cluster]'`` in the checkout):
it is imported only when a cluster is asked for, so ``semnet`` starts as fast without it.

A cluster is ``local:N`` (a ``LocalCluster`` of N worker processes, one thread each, on this
machine, started and stopped by the command) or ``dask://HOST:PORT`` (a scheduler started
with ``dask scheduler``, its workers with ``dask worker``). Workers read the session logs by
path: on a cluster of several machines they must see the same files under the same
absolute paths (a shared file system); the tasks carry absolute paths.

Any failure of a task (a log a worker cannot read, a worker that dies) fails the whole
``learn`` with the log named; nothing is written (the network is only written after every
summary came back).
"""

from __future__ import annotations

import importlib
import logging
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import partial
from typing import Any, TypeVar

from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.errors import SemnetError
from semnet_cli.io.stop import signals_held
from semnet_cli.pipelines.summaries import SessionTask, call_with_context

#: How to install the ``cluster`` extra: from the checkout (no package of this name on the index is this project).
INSTALL = "pip install -e '.[cluster]' in semnet's checkout, or make install there (every extra)"
LOCAL, REMOTE = "local:", "dask://"
#: Seconds to wait for a remote scheduler to answer.
CONNECT_TIMEOUT = 6

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class ClusterSpec:
    """A parsed ``--cluster``: ``workers`` for ``local:N``, else the scheduler's address."""

    workers: int = 0
    address: str = ""


def parse_cluster(spec: str) -> ClusterSpec:
    """``local:N`` or ``dask://HOST:PORT``; anything else is a one-line error."""
    if spec.startswith(LOCAL):
        count = spec[len(LOCAL) :]
        if not count.isdigit() or int(count) < 1:
            raise SemnetError(f"--cluster local:N needs a number of workers of at least 1, got {spec!r}")
        return ClusterSpec(workers=int(count))
    if spec.startswith(REMOTE):
        host, _, port = spec[len(REMOTE) :].rpartition(":")
        if not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise SemnetError(f"--cluster dask://HOST:PORT needs a host and a port, got {spec!r}")
        return ClusterSpec(address=f"tcp://{host}:{port}")
    raise SemnetError(f"--cluster must be local:N or dask://HOST:PORT, got {spec!r}")


def _task_name(task: object) -> str | None:
    """The log a task reads (to name it when the task fails)."""
    if isinstance(task, SessionTask):
        return task.path
    if isinstance(task, tuple) and task and isinstance(task[0], str):
        return task[0]
    return None


def _absolute(task: T) -> T:
    """The task with its log's path made absolute (workers may run in another folder)."""
    if isinstance(task, SessionTask):
        return replace(task, path=os.path.abspath(task.path))
    if isinstance(task, tuple) and task and isinstance(task[0], str):
        return (os.path.abspath(task[0]), *task[1:])  # type: ignore[return-value]
    return task


@dataclass
class DaskRunner:
    """A :class:`semnet_cli.pipelines.summaries.TaskRunner` on a ``dask.distributed`` client."""

    client: Any

    def map(
        self,
        fn: Callable[[T], R],
        tasks: Sequence[T],
        ontology: Ontology | None,
        network: Network | None,
        while_waiting: Callable[[], None] | None = None,
    ) -> list[R]:
        if not tasks:
            return []
        # Sent to every worker once, not with every task; under keys of their own (a key
        # named by content could be the one a previous map is releasing).
        shared = {
            name: self.client.scatter(value, broadcast=True, hash=False)
            for name, value in (("ontology", ontology), ("network", network))
            if value is not None
        }
        futures = self.client.map(
            partial(call_with_context, fn),
            [_absolute(task) for task in tasks],
            pure=False,
            **shared,
        )
        if while_waiting is not None:
            with signals_held():  # an import cut by a signal would be an ImportError, not an abort
                while_waiting()
        try:
            return [_result(future, task) for future, task in zip(futures, tasks)]
        finally:
            self.client.cancel(futures)


def _result(future: Any, task: object) -> Any:
    try:
        return future.result()
    except SemnetError:
        raise
    except Exception as exc:  # a worker died, or the task failed in a way not the input's
        raise SemnetError(
            f"the cluster failed on this log ({type(exc).__name__}: {exc}); nothing written", _task_name(task)
        ) from None


def _import_distributed() -> Any:
    """``dask.distributed``, imported on first use (an optional dependency)."""
    try:
        return importlib.import_module("dask.distributed")
    except ImportError:
        raise SemnetError(f"--cluster needs Dask, which is not installed: {INSTALL}") from None


def _connect(distributed: Any, address: str, spec: str) -> Any:
    """A client of the scheduler at ``address``, within :data:`CONNECT_TIMEOUT` seconds
    whatever answers there: Dask's own timeout does not cover a server that accepts the
    connection and never speaks, and a server that speaks another protocol (HTTP, say)
    makes Dask read a length from its bytes and try to allocate it. So the client is made
    in a thread of its own, waited for a bounded time, and any failure is one line; a
    thread still stuck is a daemon and ends with the command."""
    box: dict[str, Any] = {}

    def connect() -> None:
        try:
            box["client"] = distributed.Client(address, timeout=CONNECT_TIMEOUT - 1)
        except BaseException as exc:
            box["error"] = exc

    thread = threading.Thread(target=connect, name="semnet-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT)
    if thread.is_alive():
        raise SemnetError(
            f"--cluster {spec}: no Dask scheduler answered within {CONNECT_TIMEOUT} s (is it one, and running?)"
        )
    error = box.get("error")
    if isinstance(error, OSError):
        raise SemnetError(f"--cluster {spec}: cannot reach the scheduler ({error})") from None
    if error is not None:
        raise SemnetError(
            f"--cluster {spec}: what answers there is not a Dask scheduler ({type(error).__name__})"
        ) from None
    return box["client"]


@contextmanager
def open_cluster(spec: str) -> Iterator[DaskRunner]:
    """A runner on the cluster ``spec`` names (:func:`parse_cluster`), closed on leaving;
    a ``local:N`` cluster is started here and stopped on leaving."""
    parsed = parse_cluster(spec)
    cluster = None
    distributed = _import_distributed()
    if parsed.workers:
        with signals_held():  # a cluster cut halfway through its start could not be stopped
            cluster = _local_cluster(distributed, parsed.workers)
            client = distributed.Client(cluster)
    else:
        client = _connect(distributed, parsed.address, spec)
    try:
        yield DaskRunner(client)
    finally:
        with signals_held():  # stopping the cluster is not cut short by a second signal
            client.close()
            if cluster is not None:
                cluster.close()


def _local_cluster(distributed: Any, workers: int) -> Any:
    """A ``LocalCluster`` of ``workers`` processes, one thread each, each with this module
    preloaded (:func:`dask_setup`) and its standard error on the null device: a worker's
    failure comes back to the command as its task's error (one line), and a Ctrl-C that
    reaches a worker still starting (before :func:`dask_setup` runs) prints no traceback."""
    with _stderr_for_children(os.devnull):
        return distributed.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
            preload=[__name__],
        )


@contextmanager
def _stderr_for_children(path: str) -> Iterator[None]:
    """File descriptor 2 on ``path`` while the block runs (the processes it starts keep it),
    then back on the command's standard error."""
    sys.stderr.flush()
    saved = os.dup(2)
    target = os.open(path, os.O_WRONLY)
    try:
        os.dup2(target, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(target)


def dask_setup(worker: object) -> None:
    """A ``local:N`` worker process's start (Dask's preload hook): it ignores SIGINT and
    SIGHUP. Ctrl-C reaches the whole process group; the command decides, and stops its
    cluster (its workers with it), instead of each worker printing a KeyboardInterrupt
    traceback of its own (as :mod:`semnet_cli.pipelines.workers` does for ``--jobs``)."""
    for signum in (signal.SIGINT, getattr(signal, "SIGHUP", None)):
        if signum is not None:
            signal.signal(signum, signal.SIG_IGN)
