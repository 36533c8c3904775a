"""A learned context as the paper's Table 1: one row of text cells per tested node, and why
each node is in the context or not (docs/learning.md).

The cells are plain strings so that any front end (the terminal's tables, a report) shows
the same figures, each from a field of :class:`~semnet_cli.core.statistics.NodeTest`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from semnet_cli.core.context import Context
from semnet_cli.core.effective import floors_met
from semnet_cli.core.statistics import LearnSettings, NodeTest

#: The columns that fit an 80-column terminal, and what ``wide`` adds after ``t_crit``.
NARROW_COLUMNS = ("node", "μ_H", "σ_H", "μ_L", "σ_L", "N_L", "t", "t_crit", "w")
WIDE_COLUMNS = ("node", "μ_H", "σ_H", "N_H", "μ_L", "σ_L", "N_L", "t", "DF", "t_crit")
EFFECTIVE_COLUMNS = ("n'_H", "n'_L", "d")


@dataclass(frozen=True)
class Table1:
    """A context's Table 1 as text: a title, the column names and the rows' cells; ``bold``
    marks the rows of nodes in the context (kept, or inhibitors)."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    bold: tuple[bool, ...]


def table1(context: Context, labels: Mapping[str, str], wide: bool = False) -> Table1:
    """Table 1 for one learned context (nodes by their labels). Narrow: the columns that fit
    80 terminal columns; ``wide``: N_H, DF, the effective sample sizes and effect size of
    ``--test effective``, and why each node was kept or not."""
    effective = context.settings.test == "effective"
    columns = WIDE_COLUMNS + (EFFECTIVE_COLUMNS if effective else ()) + ("w", "why") if wide else NARROW_COLUMNS
    inhibitors = context.inhibitors or {}
    rows: list[tuple[str, ...]] = []
    bold: list[bool] = []
    for row in context.rows:
        cells = _cells(row, labels, inhibitors)
        if wide:
            cells["why"] = why_kept(row, context.settings, row.node in inhibitors)
        rows.append(tuple(cells[column] for column in columns))
        bold.append(row.kept or row.node in inhibitors)
    title = (
        f"context '{context.name}': A_max = {context.a_max:.4f}, threshold = {context.threshold:g}, "
        f"--test {context.settings.test}"
    )
    return Table1(title, columns, tuple(rows), tuple(bold))


def _cells(row: NodeTest, labels: Mapping[str, str], inhibitors: Mapping[str, float]) -> dict[str, str]:
    weight = f"{row.weight:.4f}" if row.kept else "--"
    if row.node in inhibitors:  # an inhibitory weight, shown negative (docs/model.md §9)
        weight = f"-{inhibitors[row.node]:.4f}"
    return {
        "node": labels.get(row.node, row.node),
        "μ_H": f"{row.mu_h:.3f}",
        "σ_H": f"{row.sigma_h:.3f}",
        "N_H": str(row.N_h),
        "μ_L": f"{row.mu_l:.3f}",
        "σ_L": f"{row.sigma_l:.3f}",
        "N_L": str(row.N_l),
        "t": f"{row.t:.2f}" if row.tested else ".",
        "DF": f"{row.df:.0f}",
        "t_crit": f"{row.t_crit:.3f}",
        "n'_H": f"{row.n_eff_h or 0:.1f}",
        "n'_L": f"{row.n_eff_l or 0:.1f}",
        "d": f"{row.effect or 0:.2f}",
        "w": weight,
    }


def why_kept(row: NodeTest, settings: LearnSettings, inhibitor: bool = False) -> str:
    """Why a node is in the context or not, in a few words (the statistic, its threshold,
    the effect size and its floor; ``inhibitor``: the node is one of the context's)."""
    if not row.tested:
        return "never active"
    beyond = abs(row.t) > row.t_crit
    test = f"|t| {abs(row.t):.2f} {'>' if beyond else '<='} {row.t_crit:.2f}"
    unproven = "not significant (Holm stopped at a node before it)" if beyond else "not significant"
    inhibits = "an inhibitor (in the history, never in a demonstration)"
    if settings.test != "effective":
        return f"{test}: {inhibits if inhibitor else 'kept' if row.kept else unproven}"
    fall = (row.direction or 0) < 0  # a fall's size passes its floor below minus the floor
    passed, failed = ("<=", ">") if fall else (">=", "<")
    sign = -1.0 if fall else 1.0
    effect_ok, diff_ok = floors_met(row, settings)
    sizes = f"d {row.effect or 0.0:.2f} {passed if effect_ok else failed} {sign * settings.min_effect:g}"
    sizes += f", Δμ {row.mu_l - row.mu_h:+.3f} {passed if diff_ok else failed} {sign * settings.min_difference:g}"
    if inhibitor:
        verdict = inhibits
    elif row.kept:
        verdict = "kept"
    elif not beyond or not row.direction:
        verdict = unproven
    elif row.direction < 0:
        verdict = "significantly less active (not kept)"
    else:
        verdict = "too small a change"
    return f"{test}, {sizes}: {verdict}"
