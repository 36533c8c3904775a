"""The learning default, ``--test effective`` (docs/model.md §5b): keep a node when its rise
from History to Learning is both real and large enough to matter.

Per node, from the phases' statistics and their sessions' moments (:mod:`semnet_cli.core.moments`):

- r: the node's lag-1 autocorrelation in the history, within sessions (the dependence
  of successive samples under the null hypothesis that the demonstration behaves like
  the history); n'_H = n_H (1 - r) / (1 + r) and n'_L = n_L (1 - r) / (1 + r), the
  effective numbers of independent samples (at least one per session);
- t = (mu_H - mu_L) / sqrt(s_H^2 / n'_H + s_L^2 / n'_L), Welch-Satterthwaite DF on n' - 1;
  Holm's step-down over the nodes active in either phase, at ``alpha``. History minus
  Learning, as equation 1 and every other test (:mod:`semnet_cli.core.statistics`) sign
  it: a rise has a negative t (docs/learning.md, "The sign of t"); the verdict reads |t|;
- d = (mu_L - mu_H) / sqrt((s_H^2 + s_L^2) / 2), the standardised difference (an effect
  size, free of the number of samples);
- kept: significant, rising (mu_L > mu_H), d >= ``min_effect`` and mu_L - mu_H >=
  ``min_difference``;
- w = (mu_L - mu_H) / sum of (mu_L - mu_H) over the kept nodes: a node weighs by how much
  more active the demonstration made it, not by its presence alone.

A node significant in the other direction (less active in Learning, ``direction`` -1) is
never kept in the context; its row still records the test, for a later use of such nodes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from semnet_cli.core.moments import effective_size, lag1_autocorrelation
from semnet_cli.core.statistics import LearnSettings, NodeTest, PhaseSummary, node_rows, significance


def null_autocorrelation(history: PhaseSummary, size: int) -> np.ndarray:
    """Each node's lag-1 autocorrelation under the null hypothesis (the demonstration
    behaves like the history): the history's, pooled within its sessions; 0 (independent
    samples, as the paper assumes) for a node that never varies in the history, or when the
    history's session moments were not formed."""
    if not history.sessions:
        return np.zeros(size)
    return lag1_autocorrelation(history.sessions, size)


def _effective_n(phase: PhaseSummary, r: np.ndarray) -> np.ndarray:
    """A phase's effective sample size per node, for autocorrelation ``r``."""
    return effective_size(phase.n, r, max(len(phase.sessions), 1))


def standardised_difference(h: PhaseSummary, d: PhaseSummary) -> np.ndarray:
    """(mu_L - mu_H) / sqrt((s_H^2 + s_L^2) / 2); +-inf for a change of a constant node."""
    diff = d.mean - h.mean
    spread = np.sqrt((h.std**2 + d.std**2) / 2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(spread > 0, diff / spread, _signed_infinity(diff))
    return np.asarray(out)


def _signed_infinity(diff: np.ndarray) -> np.ndarray:
    """+inf for a rise, -inf for a fall, 0 for no change (a node constant in both phases)."""
    return np.where(diff > 0, np.inf, np.where(diff < 0, -np.inf, 0.0))


def floors_met(row: NodeTest, settings: LearnSettings) -> tuple[bool, bool]:
    """Whether a node's change passes the effect floors (d against ``min_effect``, the mean
    change against ``min_difference``), each compared by its size in the direction of the
    change: a rise at least the floors, a fall (``direction`` -1) at most minus them."""
    sign = -1.0 if (row.direction or 0) < 0 else 1.0
    effect, diff = row.effect or 0.0, row.mu_l - row.mu_h
    return sign * effect >= settings.min_effect, sign * diff >= settings.min_difference


def compare_effective(node_ids: list[str], h: PhaseSummary, d: PhaseSummary, settings: LearnSettings) -> list[NodeTest]:
    """The rows of every node under ``--test effective`` (module docstring)."""

    r = null_autocorrelation(h, len(node_ids))
    neff_h, neff_l = _effective_n(h, r), _effective_n(d, r)
    vh, vl = h.std**2 / neff_h, d.std**2 / neff_l
    diff = d.mean - h.mean  # the rise: direction, effect size and weights are signed by it
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (h.mean - d.mean) / np.sqrt(vh + vl)  # equation 1's sign: History minus Learning
        df = (vh + vl) ** 2 / (vh**2 / np.maximum(neff_h - 1, 1) + vl**2 / np.maximum(neff_l - 1, 1))
    degenerate = (vh + vl) == 0
    t = np.where(degenerate, _signed_infinity(h.mean - d.mean), t)
    df = np.where(np.isfinite(df) & (df > 0), df, np.maximum(neff_h + neff_l - 2, 1))
    tested, p, t_crit, significant = significance(h, d, t, df, settings)
    effect = standardised_difference(h, d)
    direction = np.sign(diff).astype(np.int64)
    kept = significant & (direction > 0) & (effect >= settings.min_effect) & (diff >= settings.min_difference)
    total = float(diff[kept].sum())
    rows = node_rows(
        node_ids,
        h,
        d,
        tested,
        t,
        df,
        t_crit,
        p,
        kept,
        n_eff_h=neff_h.astype(float),
        n_eff_l=neff_l.astype(float),
        effect=effect.astype(float),
        direction=np.where(significant, direction, 0),
    )
    return [replace(r, weight=float(diff[i]) / total if (r.kept and total > 0) else 0.0) for i, r in enumerate(rows)]
