"""Where the command line writes: stdout for data and tables, stderr for progress,
warnings and summaries (docs/model.md §2), and the progress bars (on a terminal only)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn, TimeRemainingColumn

# Wide when piped, so that tables written to files and CI logs are never cut.
stdout = Console(soft_wrap=True, width=None if sys.stdout.isatty() else 200)
stderr = Console(stderr=True, soft_wrap=True)

#: Called once per sample: (run, time into the input, the input's span or None).
SampleHook = Callable[[int, int, int | None], None]


def say(text: str) -> None:
    """One line of human output on stderr (a summary: what was written)."""
    stderr.print(text, highlight=False, markup=False)


def say_serving(url: str) -> None:
    """``simulate --serve``: the address served, once its port is bound (a client, or a
    test, reads this line to learn the port chosen for port 0)."""
    say(f"serving {url}")


def warn(warnings: list[str]) -> None:
    for warning in warnings:
        stderr.print(f"[yellow]semnet: warning:[/yellow] {warning}", highlight=False)


def _bar(count: ProgressColumn, quiet: bool) -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        count,
        TimeRemainingColumn(),
        console=stderr,
        transient=True,
        disable=quiet or not stderr.is_terminal,
    )


@contextmanager
def sample_progress(description: str, quiet: bool = False) -> Iterator[SampleHook]:
    """A bar that advances by log time; yields the hook a pipeline calls once per sample
    (cheap when the bar is off)."""
    progress = _bar(TextColumn("{task.fields[samples]} samples"), quiet)
    with progress:
        task = progress.add_task(description, total=None, samples=0)
        count = [0]

        def on_sample(run: int, elapsed_ns: int, span_ns: int | None) -> None:
            count[0] += 1
            if count[0] % 256 == 0 and span_ns:
                progress.update(task, total=span_ns, completed=elapsed_ns, samples=count[0])

        yield on_sample


@contextmanager
def count_progress(description: str, quiet: bool = False) -> Iterator[Callable[[int, int], None]]:
    """A bar of items done out of all (sessions of a batch); yields the hook a pipeline
    calls with (done, all) as each item finishes."""
    progress = _bar(MofNCompleteColumn(), quiet)
    with progress:
        task = progress.add_task(description, total=None)

        def on_done(done: int, total: int) -> None:
            progress.update(task, total=total, completed=done)

        yield on_done
