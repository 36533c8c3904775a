"""Worker processes on this machine (``learn --jobs``, ``record-* --out-dir --jobs``) that
always end (docs/scaling.md, "Workers end with the command").

A pool of :class:`WorkerPool` keeps four promises whatever happens to the command:

- **a signal is the command's, not the workers'**: the workers ignore SIGINT and SIGHUP
  (Ctrl-C reaches the whole process group), so only the command decides; it cancels the
  work not started and ends the workers with SIGTERM, on which a worker leaves its task
  as on any error (``SystemExit``: a file being written is removed), then, after
  :data:`GRACE_S`, with SIGKILL;
- **a worker that dies fails the command** at once with one line naming its task, instead
  of a pool waiting for it (:class:`concurrent.futures.process.BrokenProcessPool`);
- **a worker never outlives the command**: each watches its parent, and when the parent
  is gone (``kill -9`` of the command) it ends itself as on SIGTERM. It holds no lock
  of the command's either (:func:`semnet_cli.io.atomic.locked` closes its descriptor in
  every forked child), so the next command in that folder does not wait for an orphan;
- **results come in task order**, each as soon as it and those before it are done.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from types import FrameType, TracebackType
from typing import Any, Generic, TypeVar

from semnet_cli.errors import SemnetError
from semnet_cli.io.stop import held_back, reset_signal_state, signals_held

T = TypeVar("T")
R = TypeVar("R")

#: Seconds a worker has to end after SIGTERM before it is killed.
GRACE_S = 3.0
#: How often a worker looks whether its parent is still there, in seconds.
PARENT_POLL_S = 0.2


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_S)
    os.kill(os.getpid(), signal.SIGTERM)  # abort as on SIGTERM (files being written are removed)
    time.sleep(GRACE_S)
    os._exit(128 + signal.SIGTERM)


@held_back
def _quit(signum: int, frame: FrameType | None) -> None:
    """A worker's SIGTERM: leave quietly (SystemExit: the task's ``with`` blocks remove
    what they were writing, and an idle worker exits without a traceback). Once: a second
    SIGTERM (the group's, then the command's) must not cut that cleaning short."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise SystemExit(128 + signum)


def _start_worker(parent: int, initializer: Callable[..., None] | None, initargs: tuple[Any, ...]) -> None:
    """A worker's first act: the signals as the module docstring says, the parent watched."""
    reset_signal_state()
    for signum in (signal.SIGINT, getattr(signal, "SIGHUP", None)):
        if signum is not None:
            signal.signal(signum, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _quit)
    threading.Thread(target=_watch_parent, args=(parent,), name="semnet-parent-watch", daemon=True).start()
    if initializer is not None:
        initializer(*initargs)


class WorkerPool(Generic[T, R]):
    """``jobs`` worker processes running one function over tasks (module docstring);
    ``describe`` names a task in an error (its input file)."""

    def __init__(
        self,
        jobs: int,
        initializer: Callable[..., None] | None = None,
        initargs: tuple[Any, ...] = (),
        describe: Callable[[Any], str | None] = lambda task: None,
    ) -> None:
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else None)
        self.describe = describe
        self._pool = ProcessPoolExecutor(
            max_workers=jobs,
            mp_context=context,
            initializer=_start_worker,
            initargs=(os.getpid(), initializer, initargs),
        )

    def map(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[R]:
        """``fn`` over the tasks, every one submitted now; the results in task order."""
        futures: list[Future[R]] = [self._pool.submit(fn, task) for task in tasks]
        return self._results(futures, tasks)

    def _results(self, futures: list[Future[R]], tasks: Sequence[T]) -> Iterator[R]:
        for future, task in zip(futures, tasks):
            try:
                yield future.result()
            except BrokenProcessPool:
                raise SemnetError(
                    "a worker process died (killed, or out of memory) while working on this; nothing more written",
                    self.describe(task),
                ) from None

    def close(self, ok: bool) -> None:
        """Wait for the workers to finish (``ok``), or end them now (module docstring)."""
        if ok:
            try:
                self._pool.shutdown(wait=True)
                return
            except BaseException:  # a signal while waiting
                with signals_held():
                    self._end_now()
                raise
        with signals_held():  # a second Ctrl-C must not leave workers behind
            self._end_now()

    def _end_now(self) -> None:
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            if process.is_alive():
                process.terminate()
        deadline = time.monotonic() + GRACE_S
        for process in processes:
            process.join(max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                process.kill()
                process.join()

    def __enter__(self) -> WorkerPool[T, R]:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close(exc_type is None)
