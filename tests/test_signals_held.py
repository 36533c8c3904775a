"""A hold on signals (io/stop.signals_held) holds even when the signal lands in another
thread: Python runs the handler in the main thread whatever thread the kernel chose, so
the main thread's mask alone would let a Ctrl-C cut the held step in two (a BLAS pool's
threads, say, do not block signals)."""

from __future__ import annotations

import signal
import threading

import pytest

from semnet_cli.io.stop import Interrupted, handle_signals, signals_held


def _signal_from_another_thread(signum: int) -> None:
    """Deliver ``signum`` to a thread that does not block it, and wait until it is there."""
    ready, done = threading.Event(), threading.Event()

    def target() -> None:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, [signum])
        ready.set()
        done.wait(5.0)

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    ready.wait(5.0)
    assert thread.ident is not None
    signal.pthread_kill(thread.ident, signum)
    done.set()
    thread.join(5.0)


def test_a_signal_to_another_thread_waits_for_the_hold_to_end() -> None:
    steps: list[str] = []
    with handle_signals(), pytest.raises(Interrupted) as caught:
        with signals_held():
            _signal_from_another_thread(signal.SIGINT)
            for _ in range(1000):  # many bytecodes: the handler would have run by now
                pass
            steps.append("held step finished")
        steps.append("after the hold")  # never: the signal acts as the hold ends
    assert steps == ["held step finished"]
    assert caught.value.signum == signal.SIGINT


def test_nested_holds_act_once_at_the_outer_end() -> None:
    steps: list[str] = []
    with handle_signals(), pytest.raises(Interrupted):
        with signals_held():
            with signals_held():
                _signal_from_another_thread(signal.SIGTERM)
            steps.append("inner hold ended, outer still held")
        steps.append("after")
    assert steps == ["inner hold ended, outer still held"]
