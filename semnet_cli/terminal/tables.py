"""What the commands print, as rich tables and lines: Table 1 of a learned context, the
contexts of a run, what a log holds. Narrow (80 terminal columns) unless ``wide``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from rich import box
from rich.console import Console
from rich.measure import Measurement
from rich.table import Table

if TYPE_CHECKING:
    from semnet_cli.core.context import Context
    from semnet_cli.core.report import ContextReport, Segment
    from semnet_cli.pipelines.closedloop import ClosedLoopResult
    from semnet_cli.pipelines.drive import DriveResult
    from semnet_cli.pipelines.inputs import InputDescription
    from semnet_cli.pipelines.perform import PerformSummary
    from semnet_cli.pipelines.serve import ServeResult
    from semnet_cli.pipelines.simulate import SimulationResult

#: The columns of a run's contexts table: (header, the ``perform --json`` field it shows, its format).
_CONTEXT_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("A_max", "a_max", ".4f"),
    ("threshold", "threshold", "g"),
    ("max A_c", "max_activation", ".4f"),
    ("max ratio", "max_ratio", ".1%"),
    ("triggered", "triggered", ""),
    ("first at (s)", "first_trigger_s", ".1f"),
    ("selected", "active_fraction", ".0%"),
)
#: What the narrow table leaves out (``--wide`` and ``--json`` have them).
_WIDE_ONLY = ("A_max", "max A_c")


def _table(title: str, headers: tuple[str, ...], left: tuple[str, ...]) -> Table:
    table = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False)
    for header in headers:
        table.add_column(header, justify="left" if header in left else "right")
    return table


def table1(context: Context, labels: Mapping[str, str], wide: bool = False) -> Table:
    """Table 1 of the paper for one learned context (:func:`semnet_cli.core.table1.table1`)."""
    from semnet_cli.core.table1 import table1 as table1_text

    text = table1_text(context, labels, wide)
    table = _table(text.title, text.columns, ("node", "why"))
    for cells, bold in zip(text.rows, text.bold):
        table.add_row(*cells, style="bold" if bold else None)
    return table


def contexts_table(title: str, contexts: Mapping[str, ContextReport], wide: bool = False) -> Table:
    """Each context's summary over a run (the fields of ``perform --json``)."""
    columns = [c for c in _CONTEXT_COLUMNS if wide or c[0] not in _WIDE_ONLY]
    table = _table(title, ("context", *(c[0] for c in columns)), ("context",))
    for name, report in contexts.items():
        values = report.to_json()
        table.add_row(name, *(_cell(values[field], fmt) for _, field, fmt in columns))
    return table


def print_table(console: Console, table: Table, wide: bool = False) -> None:
    """Print ``table``: the narrow one to the terminal's width (it fits 80 columns); a wide
    one at the width where no cell wraps, wider than the terminal if need be (its lines are
    then as long as its rows, which ``less -S`` or a wider window shows whole), since a
    "why" wrapped over a column of short lines is unreadable."""
    if not wide:
        console.print(table)
        return
    width = Measurement.get(console, console.options.update_width(_UNBOUNDED), table).maximum
    if width <= console.width:
        console.print(table)
        return
    # A console prints no wider than itself: one as wide as the table, on the same stream.
    Console(
        file=console.file,
        width=width,
        color_system=console.color_system,  # type: ignore[arg-type]  # one of the names it takes
        force_terminal=console.is_terminal,
    ).print(table)


#: A width no table of semnet's reaches, to measure a table's natural width.
_UNBOUNDED = 10_000


def _cell(value: Any, fmt: str) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    return format(value, fmt)


def recognition_line(segments: list[Segment], low_level: bool) -> str | None:
    """The stretches in which each context was selected (the first twelve)."""
    if not segments:
        return None
    spans = ", ".join(f"{seg.context} {seg.from_s:.1f}–{seg.to_s:.1f} s" for seg in segments[:12])
    more = f" (+{len(segments) - 12} more)" if len(segments) > 12 else ""
    return f"recognised ({'PSL' if low_level else 'highest ratio'}): {spans}{more}"


def accuracy_line(summary: PerformSummary) -> str | None:
    """Next-action accuracy of PSL and its baselines against the tutor's commands, on two
    lines that fit 80 columns."""
    a = summary.actions
    if not a or not a["predictions"]:
        return None
    return (
        f"next-action accuracy vs the tutor's /cmd over {a['predictions']} predictions:\n"
        f"PSL {a['psl']:.1%}, most frequent {a['most_frequent']:.1%}, "
        f"Markov (event) {a['markov_event']:.1%}, Markov (action) {a['markov_action']:.1%}"
    )


def closed_loop_line(result: ClosedLoopResult) -> str:
    """The closed loop's verdict: the task, how it ended, the actions taken."""
    verdict = (
        f"succeeded after {result.success_s:.1f} s"
        if result.succeeded
        else f"not achieved in {result.duration_s:.1f} s"
    )
    actions = ", ".join(f"{a} {n}" for a, n in sorted(result.actions.items()))
    return (
        f"task {result.task} (object into {result.deliver_to}): {verdict}; actions: {actions}; "
        f"{result.normal_ticks} ticks without a context, {result.fallbacks} fallbacks"
    )


def inspect_tables(log: str, summary: InputDescription) -> list[Table]:
    """What a log holds: one table of its topics, one per metadata record."""
    table = _table(
        f"{log} ({summary.kind}): {summary.message_count} messages over {summary.duration_s:.2f} s",
        ("topic", "type", "encoding", "messages", "rate (Hz)", "role"),
        ("topic", "type", "encoding", "role"),
    )
    for t in summary.topics:
        rate = t["count"] / summary.duration_s if summary.duration_s > 0 else 0.0
        table.add_row(t["topic"], t["type"], t["encoding"], str(t["count"]), f"{rate:.1f}", t["role"] or "-")
    tables = [table]
    for name, record in summary.metadata.items():
        meta = Table(title=f"metadata {name}", title_justify="left", show_header=False)
        meta.add_column("key")
        meta.add_column("value")
        for key, value in record.items():
            meta.add_row(key, value)
        tables.append(meta)
    return tables


def live_table(url: str, advertised: list[dict[str, str]]) -> Table:
    """What a live robot advertises (``inspect --live``): each topic's type, encoding and role."""
    table = _table(
        f"{url}: {len(advertised)} advertised topics", ("topic", "type", "encoding", "role"), ("topic", "type")
    )
    for t in advertised:
        table.add_row(t["topic"], t["type"], t["encoding"], t["role"] or "-")
    return table


def drive_line(result: DriveResult) -> str:
    """``perform --live --drive``: the commands sent, how fast they followed the scans, and
    whether the robot was stopped at the end."""
    lat = result.latency_summary()
    return (
        f"{result.commands} commands sent, latency scan -> command p50 {lat['p50']} ms, p99 {lat['p99']} ms; "
        f"robot {'stopped' if result.stopped else 'NOT confirmed stopped'}"
    )


def simulate_line(out: object, result: SimulationResult) -> str:
    """``simulate``: what was written, and how the script and its task went."""
    task = (
        "no task to judge (explore tours the rooms)"
        if not result.has_task
        else f"task {'succeeded' if result.task_succeeded else 'not achieved'}"
    )
    return (
        f"wrote {out}: {result.script} in situation {result.situation!r}, seed {result.seed}, "
        f"{result.duration_s:.1f} s, {result.distance_m:.1f} m driven, script "
        f"{'completed' if result.script_completed else 'cut short'}, {task}"
    )


def serve_line(result: ServeResult) -> str:
    """``simulate --serve``: how the served run ended."""
    verdict = f"succeeded after {result.success_s:.1f} s" if result.success_s is not None else "not achieved"
    return (
        f"served {result.url}: {result.situation!r}, seed {result.seed}, task {result.task} {verdict}; "
        f"{result.steps} steps in {result.duration_s:.1f} s, {result.commands} commands obeyed, "
        f"{result.timeouts} steps without one"
    )
