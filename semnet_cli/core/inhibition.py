"""Learned inhibitors: nodes whose absence belongs to a context (docs/model.md §9).

The paper's equation 2 gives a node that fell to 0 in the demonstrations the weight
mu_L N_L / P = 0: a person who always sits at the table in the history and never during
the demonstrations ("clear the table only when nobody sits at it") passes the t-test and is
then ignored, so cups with a person at the table score as high as cups without one.

An *inhibitor* is a node the test found changed (kept; with ``--test effective``, which
keeps rises only, a significant fall past the same effect floors) that was active in the
history and in no sample of the demonstrations. It gets an inhibitory weight

    v_x = A_max / abar_Hx,        abar_Hx = mu_Hx n_H / N_Hx

(abar_Hx: the node's mean activation over the history samples it was active in), so that
an inhibitor at its typical level takes away the whole of A_max, and one at a fraction of
that level takes away that fraction. Equation 6 becomes A_c = max(0, sum w a - sum v a)
(:func:`semnet_cli.core.context.context_activation`). The demonstrations never hold an
inhibitor, so their A_max, and the demonstrated situation's ratio of 1, are unchanged.

This is a function of the phases' per-node statistics (n, mean, active counts) and of
which nodes the test kept, whatever test that was: the learner calls
:func:`learn_inhibitors` after the test, as a hook.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from semnet_cli.core.context import Context
from semnet_cli.core.effective import floors_met
from semnet_cli.core.statistics import LearnSettings, NodeTest, PhaseSummary

#: The values ``ContextLearner(inhibitors=...)`` and ``learn --inhibitors`` take.
INHIBITOR_MODES = ("auto", "on", "off")


def inhibitors_enabled(mode: bool | str, test: str) -> bool:
    """Whether to learn inhibitors: ``auto`` means for every test but the paper's (which
    keeps the paper's method bit for bit); ``on``/``off`` (or True/False) say so. Another
    mode is a ValueError (the learner raises it as a ParameterError)."""
    if isinstance(mode, bool):
        return mode
    if mode not in INHIBITOR_MODES:
        raise ValueError(f"--inhibitors must be one of {', '.join(INHIBITOR_MODES)}, got {mode!r}")
    return mode == "on" or (mode == "auto" and test != "paper")


def inhibitor_mask(history: PhaseSummary, demo: PhaseSummary, significant: np.ndarray) -> np.ndarray:
    """The nodes that are inhibitors: significant, active in the history, never in the demonstrations."""
    mask: np.ndarray = np.asarray(significant, dtype=bool) & (history.active > 0) & (demo.active == 0)
    return mask


def inhibitor_weights(
    node_ids: Sequence[str],
    history: PhaseSummary,
    demo: PhaseSummary,
    significant: np.ndarray,
    a_max: float,
) -> dict[str, float]:
    """v_x = A_max / abar_Hx for each inhibitor x (in node order): the weight at which
    the inhibitor at its typical history activation cancels the whole context."""
    mask = inhibitor_mask(history, demo, significant)
    out: dict[str, float] = {}
    for i in np.flatnonzero(mask).tolist():
        typical = float(history.mean[i]) * history.n / int(history.active[i])
        if typical > 0:
            out[node_ids[i]] = a_max / typical
    return out


def changed(row: NodeTest, settings: LearnSettings) -> bool:
    """Whether the test found a change in the node that matters: kept by the test, or, with
    ``--test effective`` (which keeps rises only, docs/model.md §5b), a significant fall whose
    size passes the same effect floors as a rise."""
    if row.kept:
        return True
    if row.direction != -1 or row.effect is None:
        return False
    return all(floors_met(row, settings))


def learn_inhibitors(context: Context, node_ids: Sequence[str], history: PhaseSummary, demo: PhaseSummary) -> Context:
    """The context with its inhibitors learned from the phases it was fitted on."""
    significant = np.array([changed(row, context.settings) for row in context.rows], dtype=bool)
    return replace(context, inhibitors=inhibitor_weights(node_ids, history, demo, significant, context.a_max))
