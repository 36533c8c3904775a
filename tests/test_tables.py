"""What learn and perform print fits an 80-column terminal (semnet_cli/terminal/tables.py):
no header or cell is cut, no row wraps; --wide has every column (docs/learning.md's Table 1)."""

from __future__ import annotations

import io
from types import SimpleNamespace
from typing import cast

from rich.console import Console

from semnet_cli.core.network_file import load_network
from semnet_cli.core.table1 import NARROW_COLUMNS, WIDE_COLUMNS, table1
from semnet_cli.pipelines.perform import PerformSummary, perform_log
from semnet_cli.terminal.tables import accuracy_line, contexts_table, print_table
from semnet_cli.terminal.tables import table1 as table1_view


def _rendered(renderable: object, width: int) -> list[str]:
    console = Console(file=io.StringIO(), width=width, color_system=None, soft_wrap=False)
    console.print(renderable)
    return console.file.getvalue().splitlines()  # type: ignore[attr-defined]


def test_learn_table_fits_80_columns_and_wide_has_every_column(steady_workflow) -> None:
    network = load_network(steady_workflow.network)
    labels = dict(zip(network.ontology.node_ids, network.ontology.labels))
    context = next(iter(network.contexts.values()))
    lines = _rendered(table1_view(context, labels), 80)
    assert max(len(line) for line in lines) <= 80
    assert "…" not in "\n".join(lines)  # nothing cut to fit
    assert len(lines) == len(context.rows) + 3  # title, header, rule, one line a node
    wide = table1(context, labels, wide=True)
    assert wide.columns[: len(WIDE_COLUMNS)] == WIDE_COLUMNS and wide.columns[-2:] == ("w", "why")
    assert set(NARROW_COLUMNS) <= set(wide.columns)
    kept = [row for row, bold in zip(table1(context, labels).rows, table1(context, labels).bold) if bold]
    assert kept and all(cells[-1] != "--" for cells in kept)  # a kept node shows its weight


def test_perform_table_fits_80_columns(steady_workflow) -> None:
    network = load_network(steady_workflow.network)
    summary = perform_log(network, [str(steady_workflow.raw_red_ball)])
    lines = _rendered(contexts_table("a run", summary.contexts), 80)
    assert max(len(line) for line in lines) <= 80 and "…" not in "\n".join(lines)
    assert "max ratio" in lines[1] and "A_max" not in lines[1]
    wide = _rendered(contexts_table("a run", summary.contexts, wide=True), 200)
    assert "A_max" in wide[1] and "max A_c" in wide[1]


def test_the_accuracy_line_fits_80_columns() -> None:
    actions = {"predictions": 10_000, "psl": 1.0, "most_frequent": 1.0, "markov_event": 1.0, "markov_action": 1.0}
    line = accuracy_line(cast(PerformSummary, SimpleNamespace(actions=actions)))
    assert line is not None
    lines = line.splitlines()
    assert lines[0] == "next-action accuracy vs the tutor's /cmd over 10000 predictions:"
    assert lines[1] == "PSL 100.0%, most frequent 100.0%, Markov (event) 100.0%, Markov (action) 100.0%"
    assert max(len(x) for x in lines) <= 80


def test_wide_tables_are_printed_whole_past_the_terminal(steady_workflow) -> None:
    """--wide: one line a node however narrow the terminal (no "why" wrapped into a column);
    the narrow table at the terminal's width."""
    network = load_network(steady_workflow.network)
    labels = dict(zip(network.ontology.node_ids, network.ontology.labels))
    context = next(iter(network.contexts.values()))
    for wide, width in ((True, 120), (True, 80), (False, 80)):
        console = Console(file=io.StringIO(), width=width, color_system=None)
        print_table(console, table1_view(context, labels, wide), wide)
        lines = console.file.getvalue().splitlines()  # type: ignore[attr-defined]
        assert len(lines) == len(context.rows) + 3, (wide, width)  # title, header, rule, one line a node
        assert "…" not in "\n".join(lines)
        assert (max(len(line.rstrip()) for line in lines) > width) == wide
        if wide:
            assert all(row[-1] in line for row, line in zip(table1(context, labels, wide=True).rows, lines[3:]))
