"""Ending input early on a signal (docs/model.md §8, "Live input").

Ctrl-C (SIGINT), SIGTERM and SIGHUP end a recording, or a ``perform``, the way the end of
its input does: the sample being read is finished, the run's closing sample is taken, the
log is closed as a valid MCAP file and renamed into place, and the command reports what it
kept. Anywhere else the same signals abort the command, and every temporary ``.part``
file is removed on the way out (:class:`Interrupted` is a KeyboardInterrupt, so every
``with`` block cleans up as for Ctrl-C).

How: :func:`handle_signals` (the CLI installs it) turns the three signals into a call of
:func:`_on_signal`. Inside :func:`stop_input_on_signals` (the pipelines that read input
open it) a first signal only *requests* a stop: the readers check :func:`stop_requested`
between messages, and a reader blocked waiting for input (a quiet stdin) is woken by
:class:`InputStopped`, which it catches and turns into the end of its stream. A second
signal aborts, for a user who does not want to wait.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None)


class Interrupted(KeyboardInterrupt):
    """A signal aborted the command (``signum``: which one); ``notes`` say what it had
    finished by then (a batch's sessions written), for the user."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.notes: list[str] = []


class InputStopped(Interrupted):
    """Raised into a blocking read when a stop is requested; the reader ends its stream."""


_state: dict[str, Any] = {"armed": 0, "requested": None, "blocking": False, "aborted": None, "held": 0, "pending": None}


def stop_requested() -> str | None:
    """The name of the signal that asked input to stop (None: no stop requested)."""
    requested: int | None = _state["requested"]
    return None if requested is None else signal.Signals(requested).name


Handler = Callable[[int, FrameType | None], None]


def held_back(handler: Handler) -> Handler:
    """``handler`` made to wait, when its signal comes during :func:`signals_held`, for the
    hold to end (the first such signal is kept, the rest of the hold's are one Ctrl-C)."""

    def holding(signum: int, frame: FrameType | None) -> None:
        if _state["held"]:
            _state["pending"] = _state["pending"] or (handler, signum)
            return
        handler(signum, frame)

    return holding


@held_back
def _on_signal(signum: int, frame: FrameType | None) -> None:
    if _state["armed"] and _state["requested"] is None:
        _state["requested"] = signum
        if _state["blocking"]:
            raise InputStopped(signum)
        return
    _state["aborted"] = signum
    raise Interrupted(signum)


def reset_signal_state() -> None:
    """Forget any stop asked or armed, any hold and its mask (a forked worker starts afresh:
    its parent's state, made while it forked, is not its own)."""
    _state.update(armed=0, requested=None, blocking=False, aborted=None, held=0, pending=None)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)


@contextmanager
def signals_held(signals: tuple[int, ...] = SIGNALS) -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP (or ``signals``) back for the block (the main thread
    only): a step that must not be cut in two (a temporary file registered, workers ended)
    runs whole, and a signal that came meanwhile acts right after it.

    Two holds, because a mask alone is not enough: the main thread's mask keeps the kernel
    from running a handler there, but a signal to the process (the terminal's, to the whole
    group) may land in another thread (a BLAS pool's) and Python still runs the handler in
    the main thread; so a handler made by :func:`held_back` (semnet's) also keeps a signal
    that comes during a hold for its end."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    _state["held"] += 1
    try:
        yield
    finally:
        _state["held"] -= 1
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
        pending: tuple[Handler, int] | None = _state["pending"]
        if pending is not None and not _state["held"]:
            _state["pending"] = None
            pending[0](pending[1], None)


def last_abort() -> int | None:
    """The signal that last aborted a command (None: none did), for its exit code."""
    aborted: int | None = _state["aborted"]
    return aborted


@contextmanager
def handle_signals() -> Iterator[None]:
    """Route SIGINT, SIGTERM and SIGHUP through this module while the block runs (the
    main thread only; elsewhere, or where a signal is missing, nothing changes)."""
    previous: dict[int, Any] = {}
    _state.update(armed=0, requested=None, blocking=False, aborted=None, held=0, pending=None)
    try:
        for signum in SIGNALS:
            try:
                previous[signum] = signal.signal(signum, _on_signal)
            except (ValueError, OSError):  # not the main thread
                break
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _state.update(armed=0, requested=None, blocking=False, pending=None)  # "aborted" stays, for the exit code


@contextmanager
def stop_input_on_signals() -> Iterator[None]:
    """Within the block a first signal ends the input instead of aborting (module docstring)."""
    _state["armed"] += 1
    try:
        yield
    finally:
        _state["armed"] -= 1


@contextmanager
def blocking_read() -> Iterator[None]:
    """Mark a read that may wait for input: a stop request raises :class:`InputStopped` into it."""
    _state["blocking"] = True
    try:
        if _state["requested"] is not None and _state["armed"]:  # the signal came just before the read
            raise InputStopped(_state["requested"])
        yield
    finally:
        _state["blocking"] = False
