"""Table 1 of the paper fed straight into the statistics layer (docs/model.md §5)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from semnet_cli.core.statistics import LearnSettings, PhaseSummary, a_max, compare_phases

# Table 1 of the paper (the same file the demo's report compares against).
PAPER_CSV = Path(__file__).resolve().parent.parent / "demos" / "moving_object" / "paper_table1.csv"


def _paper_rows() -> dict[str, tuple]:
    """node -> (mu_H, sigma_H, N_H, mu_L, sigma_L, N_L, paper weight or None)."""
    rows = {}
    for r in csv.DictReader(PAPER_CSV.read_text().splitlines()):
        rows[r["node"]] = (
            float(r["mu_h"]),
            float(r["sigma_h"]),
            int(r["N_h"]),
            float(r["mu_l"]),
            float(r["sigma_l"]),
            int(r["N_l"]),
            float(r["w"]) if r["w"] else None,
        )
    return rows


TABLE1 = _paper_rows()
PAPER_KEPT = {node for node, row in TABLE1.items() if row[6] is not None}
N_H, N_L = 40, 60


def phases() -> tuple[list[str], PhaseSummary, PhaseSummary]:
    nodes = list(TABLE1)
    col = lambda k: np.array([TABLE1[n][k] for n in nodes], dtype=float)  # noqa: E731
    h = PhaseSummary(N_H, col(0), col(1), col(2).astype(int), col(0) * 2)
    d = PhaseSummary(N_L, col(3), col(4), col(5).astype(int), col(3) * 2)
    return nodes, h, d


def run(**settings) -> dict[str, object]:
    nodes, h, d = phases()
    return {r.node: r for r in compare_phases(nodes, h, d, LearnSettings(**{"test": "paper", **settings}))}


def test_holm_keeps_exactly_the_papers_nine_nodes():
    rows = run()
    assert {n for n, r in rows.items() if r.kept} == PAPER_KEPT


def test_holm_reproduces_the_weight_column_within_0_002():
    rows = run()
    for node in PAPER_KEPT:
        assert rows[node].weight == pytest.approx(TABLE1[node][6], abs=0.002), node
    assert sum(r.weight for r in rows.values()) == pytest.approx(1.0)
    # hand computation: P = 2*0.73*44 + 2*0.66*40 + 0.36*44 + 0.21*39 + 0.09*44 + 0.22*40 + 0.18*44 = 161.75
    assert rows["box"].weight == pytest.approx(0.73 * 44 / 161.75, abs=1e-12)


def test_equation_1_and_4_by_hand_for_sofa1():
    rows = run(correction="none")
    expected_t = (0.67 - 0.85) / np.sqrt(0.46**2 / 40 + 0.35**2 / 60)
    assert rows["sofa1"].t == pytest.approx(expected_t, abs=1e-12)
    assert rows["sofa1"].t == pytest.approx(-2.10, abs=0.01)
    assert rows["sofa1"].df == 98
    assert rows["sofa1"].t_crit == pytest.approx(stats.t.isf(0.025, 98), abs=1e-12)
    assert rows["sofa1"].t_crit == pytest.approx(1.9845, abs=1e-4)


def test_uncorrected_paper_test_keeps_sofa1_the_known_discrepancy():
    kept = {n for n, r in run(correction="none").items() if r.kept}
    assert kept == PAPER_KEPT | {"sofa1"}


def test_uncorrected_student_test_also_keeps_table1_and_chair1():
    kept = {n for n, r in run(correction="none", test="student").items() if r.kept}
    assert {"sofa1", "table1", "chair1"} <= kept
    assert kept >= PAPER_KEPT


def test_uncorrected_welch_test_keeps_sofa1_with_welch_df():
    rows = run(correction="none", test="welch")
    assert rows["sofa1"].kept
    vh, vl = 0.46**2 / 40, 0.35**2 / 60
    assert rows["sofa1"].df == pytest.approx((vh + vl) ** 2 / (vh**2 / 39 + vl**2 / 59), rel=1e-12)
    assert {n for n, r in rows.items() if r.kept} >= PAPER_KEPT


def test_zero_variance_rules_of_equation_5():
    nodes = ["same", "different"]
    h = PhaseSummary(10, np.array([0.5, 0.0]), np.zeros(2), np.array([10, 0]), np.array([0.5, 0.0]))
    d = PhaseSummary(10, np.array([0.5, 1.0]), np.zeros(2), np.array([10, 10]), np.array([0.5, 1.0]))
    rows = {r.node: r for r in compare_phases(nodes, h, d, LearnSettings(test="paper", correction="none"))}
    assert not rows["same"].kept and rows["different"].kept
    assert rows["different"].weight == 1.0
    assert a_max(rows.values()) == 1.0


def test_never_active_nodes_are_not_tested_and_do_not_count_for_holm():
    nodes = ["x", "never"]
    h = PhaseSummary(40, np.array([0.0, 0.0]), np.zeros(2), np.array([0, 0]), np.zeros(2))
    d = PhaseSummary(60, np.array([0.5, 0.0]), np.array([0.5, 0.0]), np.array([30, 0]), np.array([1.0, 0.0]))
    rows = {r.node: r for r in compare_phases(nodes, h, d, LearnSettings(test="paper"))}
    assert not rows["never"].tested and not rows["never"].kept
    # one tested node: Holm's level equals alpha itself
    assert rows["x"].t_crit == pytest.approx(stats.t.isf(0.025, 98))
