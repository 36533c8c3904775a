"""Learning a context (docs/model.md §5): compare History and Learning node by node.

Per phase and node we keep, streaming, the number of samples n, the mean and sample
standard deviation of the node's activation (zeros included), the number N of samples in
which it was above 0, and its largest value. Then, per node:

- (1) t = (mu_H - mu_L) / sqrt(s_H^2 / n_H + s_L^2 / n_L)
- (4) DF = n_H + n_L - 2, t_crit = two-sided Student t critical value at ``alpha``
- (5) the node is removed when -t_crit <= t <= t_crit (with zero variance in both
  phases: equal means removed, different means kept)
- (2)-(3) w = mu_L * N_L / P over the kept nodes, P the sum of mu_L * N_L over them
- (6) A_max = sum of w * max_L over the kept nodes.

``test="student"`` pools the variances, ``test="welch"`` uses the Welch-Satterthwaite DF
(both through ``scipy.stats.ttest_ind_from_stats``). ``correction`` adjusts the critical
value for testing every node at once: the tested nodes are those active in at least one
phase; ``holm`` is Holm's step-down procedure, ``bonferroni`` divides alpha by their
number, ``none`` applies equation 5 literally.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import ACTIVATION_TOPIC, RAW_TOPICS, read_messages
from semnet_cli.pipelines.record import InputRun, RunStats, activation_stream, read_session

TESTS = ("paper", "student", "welch")
CORRECTIONS = ("none", "holm", "bonferroni")


@dataclass(frozen=True)
class PhaseSummary:
    """Per-node statistics of one phase (History or Learning), pooled over its sessions."""

    n: int
    mean: np.ndarray
    std: np.ndarray
    active: np.ndarray  #: N: samples with activation above 0
    maximum: np.ndarray


class PhaseAccumulator:
    """Streaming per-node mean, variance, active count and maximum over sparse samples.

    Samples are buffered in batches; each batch's sums are formed with ``np.bincount`` and
    merged into the running mean and sum of squared deviations with Chan et al.'s pairwise
    update, so memory is O(nodes + batch) however many samples there are, and the variance
    does not suffer the cancellation of a plain sum of squares.
    """

    def __init__(self, size: int, batch: int = 2048) -> None:
        self.size = size
        self.batch = batch
        self.n = 0
        self._mean = np.zeros(size)
        self._m2 = np.zeros(size)
        self._active = np.zeros(size, dtype=np.int64)
        self._max = np.zeros(size)
        self._index: list[np.ndarray] = []
        self._values: list[np.ndarray] = []

    def add(self, activation: SparseActivation) -> None:
        """Add one sample (nodes not listed had activation 0)."""
        self._index.append(activation.index)
        self._values.append(activation.values)
        if len(self._index) >= self.batch:
            self._flush()

    def _flush(self) -> None:
        nb = len(self._index)
        if nb == 0:
            return
        index = np.concatenate(self._index)
        values = np.concatenate(self._values)
        self._index, self._values = [], []
        s1 = np.bincount(index, weights=values, minlength=self.size)
        s2 = np.bincount(index, weights=values * values, minlength=self.size)
        batch_mean = s1 / nb
        batch_m2 = np.maximum(s2 - nb * batch_mean * batch_mean, 0.0)
        total = self.n + nb
        delta = batch_mean - self._mean
        self._mean += delta * (nb / total)
        self._m2 += batch_m2 + delta * delta * (self.n * nb / total)
        self.n = total
        positive = values > 0
        self._active += np.bincount(index[positive], minlength=self.size)
        np.maximum.at(self._max, index, values)

    def summary(self) -> PhaseSummary:
        self._flush()
        std = np.sqrt(self._m2 / (self.n - 1)) if self.n > 1 else np.zeros(self.size)
        return PhaseSummary(self.n, self._mean.copy(), std, self._active.copy(), self._max.copy())


@dataclass(frozen=True)
class LearnSettings:
    """The parameters of learning (kept apart from what is learned, as in scikit-learn)."""

    alpha: float = 0.05
    test: str = "paper"
    correction: str = "holm"
    threshold: float = 0.6

    def problems(self) -> list[str]:
        out = []
        if not 0 < self.alpha < 1:
            out.append(f"--alpha must be between 0 and 1, got {self.alpha}")
        if self.test not in TESTS:
            out.append(f"--test must be one of {', '.join(TESTS)}, got {self.test!r}")
        if self.correction not in CORRECTIONS:
            out.append(f"--correction must be one of {', '.join(CORRECTIONS)}, got {self.correction!r}")
        if not 0 < self.threshold <= 1:
            out.append(f"--threshold must be in (0, 1], got {self.threshold}")
        return out


@dataclass
class NodeTest:
    """One row of Table 1: a node's statistics in both phases and the test's verdict."""

    node: str
    mu_h: float
    sigma_h: float
    n_h: int
    N_h: int
    max_h: float
    mu_l: float
    sigma_l: float
    n_l: int
    N_l: int
    max_l: float
    tested: bool
    t: float
    df: float
    t_crit: float
    p: float
    kept: bool
    weight: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        del out["node"]
        for key, value in out.items():
            if isinstance(value, float):
                out[key] = _yaml_float(value)
        return out


def _yaml_float(value: float) -> float | str:
    """Floats rounded for the network file (12 significant digits); infinities as strings."""
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if math.isnan(value):
        return "nan"
    return float(f"{value:.12g}")


def _t_and_df(h: PhaseSummary, d: PhaseSummary, test: str) -> tuple[np.ndarray, np.ndarray]:
    """t statistic (History minus Learning) and degrees of freedom for every node."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if test == "paper":
            t = (h.mean - d.mean) / np.sqrt(h.std**2 / h.n + d.std**2 / d.n)
            df = np.full(len(t), float(h.n + d.n - 2))
        else:
            result = stats.ttest_ind_from_stats(h.mean, h.std, h.n, d.mean, d.std, d.n, equal_var=(test == "student"))
            t = np.asarray(result.statistic, dtype=float)
            if test == "student":
                df = np.full(len(t), float(h.n + d.n - 2))
            else:
                vh, vl = h.std**2 / h.n, d.std**2 / d.n
                df = (vh + vl) ** 2 / (vh**2 / (h.n - 1) + vl**2 / (d.n - 1))
    degenerate = (h.std == 0) & (d.std == 0)
    same = degenerate & (h.mean == d.mean)
    t = np.where(same, 0.0, t)
    t = np.where(degenerate & ~same, np.where(h.mean > d.mean, np.inf, -np.inf), t)
    df = np.where(np.isfinite(df), df, float(h.n + d.n - 2))
    return t, df


def _critical_alphas(p: np.ndarray, tested: np.ndarray, alpha: float, correction: str) -> np.ndarray:
    """The per-node significance level each test is held to (two-sided)."""
    m = int(tested.sum())
    levels = np.full(len(p), alpha)
    if correction == "bonferroni" and m:
        levels[:] = alpha / m
    elif correction == "holm" and m:
        order = np.flatnonzero(tested)[np.argsort(p[tested], kind="stable")]
        levels[order] = alpha / (m - np.arange(m))
    return levels


def compare_phases(node_ids: list[str], h: PhaseSummary, d: PhaseSummary, settings: LearnSettings) -> list[NodeTest]:
    """Equations 1, 4 and 5 (with the chosen test and correction), then weights 2-3."""
    t, df = _t_and_df(h, d, settings.test)
    tested = (h.active + d.active) > 0
    p = np.where(np.isinf(t), 0.0, 2.0 * stats.t.sf(np.abs(t), df))
    p = np.where(tested, p, 1.0)
    levels = _critical_alphas(p, tested, settings.alpha, settings.correction)
    t_crit = stats.t.isf(levels / 2.0, df)
    significant = tested & (np.abs(t) > t_crit)
    if settings.correction == "holm":
        significant = _holm_step_down(p, tested, significant)
    rows = [
        NodeTest(
            node=node,
            mu_h=float(h.mean[i]),
            sigma_h=float(h.std[i]),
            n_h=h.n,
            N_h=int(h.active[i]),
            max_h=float(h.maximum[i]),
            mu_l=float(d.mean[i]),
            sigma_l=float(d.std[i]),
            n_l=d.n,
            N_l=int(d.active[i]),
            max_l=float(d.maximum[i]),
            tested=bool(tested[i]),
            t=float(t[i]),
            df=float(df[i]),
            t_crit=float(t_crit[i]),
            p=float(p[i]),
            kept=bool(significant[i]),
        )
        for i, node in enumerate(node_ids)
    ]
    assign_weights(rows)
    return rows


def _holm_step_down(p: np.ndarray, tested: np.ndarray, significant: np.ndarray) -> np.ndarray:
    """Holm stops at the first hypothesis (in ascending p) that is not rejected."""
    order = np.flatnonzero(tested)[np.argsort(p[tested], kind="stable")]
    kept = np.zeros(len(p), dtype=bool)
    for i in order:
        if not significant[i]:
            break
        kept[i] = True
    return kept


def assign_weights(rows: list[NodeTest]) -> float:
    """Equations 2-3: w_x = mu_Lx N_Lx / P over the kept nodes; returns P."""
    total = sum(r.mu_l * r.N_l for r in rows if r.kept)
    for r in rows:
        r.weight = (r.mu_l * r.N_l / total) if (r.kept and total > 0) else 0.0
    return total


def a_max(rows: Iterable[NodeTest]) -> float:
    """Equation 6 with each kept node at its largest Learning activation."""
    return float(sum(r.weight * r.max_l for r in rows if r.kept))


@dataclass
class Context:
    """A learned context node: its weighted links to the kept nodes, A_max and threshold."""

    name: str
    threshold: float
    a_max: float
    settings: LearnSettings
    rows: list[NodeTest]
    sessions: dict[str, list[str]] = field(default_factory=dict)
    psl: dict[str, Any] | None = None

    @property
    def weights(self) -> dict[str, float]:
        return {r.node: r.weight for r in self.rows if r.kept and r.weight > 0}

    def kept_nodes(self) -> list[str]:
        return [r.node for r in self.rows if r.kept]


def fit_context(
    name: str,
    node_ids: list[str],
    history: PhaseSummary,
    demo: PhaseSummary,
    settings: LearnSettings,
    sessions: dict[str, list[str]] | None = None,
) -> Context:
    """Learn one context from the two phases' statistics."""
    rows = compare_phases(node_ids, history, demo, settings)
    return Context(name, settings.threshold, a_max(rows), settings, rows, sessions or {})


def context_activation(weights_index: np.ndarray, weights: np.ndarray, activation: np.ndarray) -> float:
    """Equation 6: A_c = sum of w_x a_x over the context's kept nodes."""
    return float(np.dot(weights, activation[weights_index]))


# ----------------------------------------------------------------------------- from sessions


@dataclass
class SessionSet:
    """The sessions ``learn`` was given, checked against the ontology and each other."""

    history: list[str]
    demos: dict[str, list[str]]  #: behaviour name -> its demonstration sessions
    params: ActivationParams
    recompute: bool  #: activations must be re-derived from raw topics (parameters overridden)


def check_sessions(ontology: Ontology, history: list[str], demos: list[str], overrides: dict[str, Any]) -> SessionSet:
    """Read every session record; refuse mixed ontologies, kinds or parameters."""
    infos = [
        (path, read_session(path), expected)
        for path, expected in [(h, "history") for h in history] + [(d, "demonstration") for d in demos]
    ]
    by_behavior: dict[str, list[str]] = {}
    first_params: ActivationParams | None = None
    for path, info, expected in infos:
        if info.kind != expected:
            option = "--history" if expected == "history" else "--demo"
            raise SemnetError(f"this is a {info.kind} session, but it was given to {option}", path)
        if info.ontology_digest != ontology.digest:
            raise SemnetError(
                f"recorded with a different ontology ({info.ontology_digest[:19]}…, this one is {ontology.digest[:19]}…); "
                "record it again with this ontology",
                path,
            )
        if first_params is None:
            first_params = info.params
        elif info.params != first_params and not overrides:
            raise SemnetError(
                f"recorded with other activation parameters than {infos[0][0]} ({_param_diff(first_params, info.params)}); "
                "record the sessions alike, or override the parameters on the command line",
                path,
            )
        if expected == "demonstration":
            if not info.behavior:
                raise SemnetError(
                    "demonstration session without a behaviour name (record it with --behavior NAME)", path
                )
            by_behavior.setdefault(info.behavior, []).append(path)
    assert first_params is not None
    params = first_params.with_overrides(**overrides)
    bad = params.problems()
    if bad:
        raise SemnetError(f"--{bad[0][0].replace('_', '-')} {bad[0][1]}")
    recompute = any(info.params != params for _, info, _ in infos)
    return SessionSet(history, by_behavior, params, recompute)


def _param_diff(a: ActivationParams, b: ActivationParams) -> str:
    da, db = a.to_dict(), b.to_dict()
    return ", ".join(f"{k} {da[k]} vs {db[k]}" for k in da if da[k] != db[k])


def session_activations(
    ontology: Ontology, path: str, params: ActivationParams, recompute: bool
) -> Iterable[SparseActivation]:
    """A session's per-sample activations: as recorded, or re-derived from its raw topics."""
    if recompute:
        run = InputRun(path, read_messages(path, RAW_TOPICS))
        for item in activation_stream(ontology, params, [run], RunStats()):
            yield item.activation
        return
    index = ontology.index
    for message in read_messages(path, [ACTIVATION_TOPIC]):
        msg = message.msg
        try:
            positions = np.array([index[n] for n in msg["nodes"]], dtype=np.int64)
            values = np.array(msg["values"], dtype=np.float64)
        except (KeyError, TypeError, ValueError) as exc:
            raise SemnetError(f"{ACTIVATION_TOPIC} sample {msg.get('sample')}: bad message ({exc})", path) from None
        if len(positions) != len(values):
            raise SemnetError(f"{ACTIVATION_TOPIC} sample {msg.get('sample')}: nodes and values differ in length", path)
        order = np.argsort(positions, kind="stable")
        yield SparseActivation(positions[order], values[order])


def accumulate(ontology: Ontology, paths: list[str], params: ActivationParams, recompute: bool) -> PhaseSummary:
    """Pool the per-node statistics of several sessions (one phase)."""
    acc = PhaseAccumulator(ontology.size)
    for path in paths:
        for activation in session_activations(ontology, path, params, recompute):
            acc.add(activation)
    return acc.summary()


def learn_contexts(
    ontology: Ontology,
    history: list[str],
    demos: list[str],
    settings: LearnSettings,
    overrides: dict[str, Any] | None = None,
) -> tuple[ActivationParams, list[Context], dict[str, list[str]]]:
    """Learn one context per demonstrated behaviour against the pooled history; also
    returns each behaviour's demonstration sessions (for the low-level learner)."""
    bad = settings.problems()
    if bad:
        raise SemnetError(bad[0])
    sessions = check_sessions(ontology, history, demos, overrides or {})
    history_stats = accumulate(ontology, history, sessions.params, sessions.recompute)
    if history_stats.n < 2:
        raise SemnetError(f"the history has {history_stats.n} sample(s); the t-test needs at least 2", history[0])
    contexts = []
    for behavior, paths in sessions.demos.items():
        demo_stats = accumulate(ontology, paths, sessions.params, sessions.recompute)
        if demo_stats.n < 2:
            raise SemnetError(f"the demonstration has {demo_stats.n} sample(s); the t-test needs at least 2", paths[0])
        record = {"history": [Path(p).name for p in history], "demonstration": [Path(p).name for p in paths]}
        context = fit_context(behavior, ontology.node_ids, history_stats, demo_stats, settings, record)
        if context.a_max <= 0:
            raise SemnetError(
                f"behaviour {behavior!r}: no node became significantly more active during the demonstration "
                "than in the history, so there is no context to learn",
                paths[0],
            )
        contexts.append(context)
    return sessions.params, contexts, sessions.demos
