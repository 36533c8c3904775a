"""The statistics of learning a context (docs/model.md §5): compare History and Learning node by node.

Per phase and node we keep, streaming, the number of samples n, the mean and sample
standard deviation of the node's activation (zeros included), the number N of samples in
which it was above 0, and its largest value. Then, per node (the paper's equation numbers):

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

from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.moments import SessionMoments
from semnet_cli.io.yamlfile import file_float

TESTS = ("effective", "paper", "student", "welch")
CORRECTIONS = ("none", "holm", "bonferroni")


@dataclass(frozen=True)
class PhaseSummary:
    """Per-node statistics of one phase (History or Learning), pooled over its sessions."""

    n: int
    mean: np.ndarray
    std: np.ndarray
    active: np.ndarray  #: N: samples with activation above 0
    maximum: np.ndarray
    #: each session's moments, in order (for ``--test effective``; empty when not formed)
    sessions: tuple[SessionMoments, ...] = ()


@dataclass(frozen=True)
class BatchSums:
    """One batch of samples summed, as :class:`PhaseAccumulator` folds it in: the sample
    count, and for the nodes active in it (``index``, ascending) the sum and sum of squares
    of their values (in sample order), how many samples they were active in, and their
    largest value. A batch of a session can be summed where the session is read (another
    process, another machine) and folded in later to the same bits (docs/performance.md)."""

    n: int
    index: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    active: np.ndarray
    maximum: np.ndarray

    @staticmethod
    def of(samples: Sequence[SparseActivation], size: int) -> BatchSums:
        """The sums of a batch of samples, exactly as the accumulator forms them."""
        index = np.concatenate([s.index for s in samples]) if samples else np.empty(0, dtype=np.int64)
        values = np.concatenate([s.values for s in samples]) if samples else np.empty(0, dtype=np.float64)
        s1 = np.bincount(index, weights=values, minlength=size)
        s2 = np.bincount(index, weights=values * values, minlength=size)
        touched = np.unique(index)
        active = np.bincount(index[values > 0], minlength=size)
        maximum = np.zeros(size)
        np.maximum.at(maximum, index, values)
        return BatchSums(len(samples), touched, s1[touched], s2[touched], active[touched], maximum[touched])

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data (floats round-trip exactly through JSON's shortest repr)."""
        return {
            "n": self.n,
            "index": self.index.tolist(),
            "s1": self.s1.tolist(),
            "s2": self.s2.tolist(),
            "active": self.active.tolist(),
            "maximum": self.maximum.tolist(),
        }

    @staticmethod
    def from_dict(data: dict[str, Any]) -> BatchSums:
        return BatchSums(
            int(data["n"]),
            np.array(data["index"], dtype=np.int64),
            np.array(data["s1"], dtype=np.float64),
            np.array(data["s2"], dtype=np.float64),
            np.array(data["active"], dtype=np.int64),
            np.array(data["maximum"], dtype=np.float64),
        )


class PhaseAccumulator:
    """Streaming per-node mean, variance, active count and maximum over sparse samples.

    Samples are buffered in batches; each batch's sums are formed with ``np.bincount`` and
    merged into the running mean and sum of squared deviations with Chan et al.'s pairwise
    update, so memory is O(nodes + batch) however many samples there are, and the variance
    does not suffer the cancellation of a plain sum of squares. A batch may also come
    already summed (:meth:`add_sums`), from a session read elsewhere.
    """

    def __init__(self, size: int, batch: int = 2048) -> None:
        self.size = size
        self.batch = batch
        self.n = 0
        self._mean = np.zeros(size)
        self._m2 = np.zeros(size)
        self._active = np.zeros(size, dtype=np.int64)
        self._max = np.zeros(size)
        self._samples: list[SparseActivation] = []

    @property
    def pending(self) -> int:
        """Samples buffered, not yet folded in (a batch is folded in when it is full)."""
        return len(self._samples)

    def add(self, activation: SparseActivation) -> None:
        """Add one sample (nodes not listed had activation 0)."""
        self._samples.append(activation)
        if len(self._samples) >= self.batch:
            self._flush()

    def add_sums(self, sums: BatchSums) -> None:
        """Fold in a batch summed elsewhere (:meth:`BatchSums.of`), as if its samples had
        been added one by one; only between batches (nothing pending)."""
        if self._samples:
            raise ValueError("a summed batch can only be folded in between batches")
        self._fold(sums)

    def _flush(self) -> None:
        if self._samples:
            sums = BatchSums.of(self._samples, self.size)
            self._samples = []
            self._fold(sums)

    def _fold(self, sums: BatchSums) -> None:
        nb = sums.n
        if nb == 0:
            return
        s1 = np.zeros(self.size)
        s2 = np.zeros(self.size)
        s1[sums.index], s2[sums.index] = sums.s1, sums.s2
        batch_mean = s1 / nb
        batch_m2 = np.maximum(s2 - nb * batch_mean * batch_mean, 0.0)
        total = self.n + nb
        delta = batch_mean - self._mean
        self._mean += delta * (nb / total)
        self._m2 += batch_m2 + delta * delta * (self.n * nb / total)
        self.n = total
        self._active[sums.index] += sums.active
        self._max[sums.index] = np.maximum(self._max[sums.index], sums.maximum)

    def summary(self) -> PhaseSummary:
        self._flush()
        std = np.sqrt(self._m2 / (self.n - 1)) if self.n > 1 else np.zeros(self.size)
        return PhaseSummary(self.n, self._mean.copy(), std, self._active.copy(), self._max.copy())


@dataclass(frozen=True)
class LearnSettings:
    """The parameters of learning (kept apart from what is learned, as in scikit-learn)."""

    alpha: float = 0.05
    test: str = "effective"
    correction: str = "holm"
    threshold: float = 0.6
    #: ``test="effective"`` only: the smallest standardised difference and mean rise kept
    min_effect: float = 0.5
    min_difference: float = 0.05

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
        if not (0 <= self.min_effect < float("inf")):
            out.append(f"--min-effect must be 0 or more, got {self.min_effect}")
        if not (0 <= self.min_difference < float("inf")):
            out.append(f"--min-difference must be 0 or more, got {self.min_difference}")
        return out

    def learning_dict(self) -> dict[str, Any]:
        """What a network file records of how a context was learned (the effect floors
        only for the test that uses them, so the other tests' files are as before)."""
        out: dict[str, Any] = {"alpha": self.alpha, "test": self.test, "correction": self.correction}
        if self.test == "effective":
            out.update(min_effect=self.min_effect, min_difference=self.min_difference)
        return out


@dataclass(frozen=True)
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
    #: ``--test effective`` only (None otherwise, and then left out of the file): the
    #: effective sample sizes, the standardised difference (mu_L - mu_H) / pooled sd, and
    #: the direction of a significant change (+1 rising, -1 falling, 0 not significant)
    n_eff_h: float | None = None
    n_eff_l: float | None = None
    effect: float | None = None
    direction: int | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {key: value for key, value in asdict(self).items() if value is not None or key not in OPTIONAL_COLUMNS}
        del out["node"]
        for key, value in out.items():
            if isinstance(value, float):
                out[key] = file_float(value)
        return out


#: the columns only some tests fill
OPTIONAL_COLUMNS = ("n_eff_h", "n_eff_l", "effect", "direction")


def load_tests() -> None:
    """Import scipy.stats now (about a second): ``learn --jobs`` does it while its worker
    processes read the sessions, in its main thread once they are started."""
    from scipy import stats  # noqa: F401  (see _t_and_df)


def _t_and_df(h: PhaseSummary, d: PhaseSummary, test: str) -> tuple[np.ndarray, np.ndarray]:
    """t statistic (History minus Learning) and degrees of freedom for every node."""
    from scipy import stats  # 0.6 s to import: only learning pays it, not perform or record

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


def critical_alphas(p: np.ndarray, tested: np.ndarray, alpha: float, correction: str) -> np.ndarray:
    """The per-node significance level each test is held to (two-sided)."""
    m = int(tested.sum())
    levels = np.full(len(p), alpha)
    if correction == "bonferroni" and m:
        levels[:] = alpha / m
    elif correction == "holm" and m:
        order = np.flatnonzero(tested)[np.argsort(p[tested], kind="stable")]
        levels[order] = alpha / (m - np.arange(m))
    return levels


class Significance(NamedTuple):
    """One test's verdict per node: whether it was tested, its p value, its critical |t| and
    whether it is significant (after the correction; Holm's step-down included)."""

    tested: np.ndarray
    p: np.ndarray
    t_crit: np.ndarray
    significant: np.ndarray


def significance(
    h: PhaseSummary, d: PhaseSummary, t: np.ndarray, df: np.ndarray, settings: LearnSettings
) -> Significance:
    """Equation 5 with the correction, for any test's t and DF: a node active in neither
    phase is not tested (p = 1); an infinite t has p = 0 (a change of a constant node)."""
    from scipy import stats  # see _t_and_df

    tested = (h.active + d.active) > 0
    p = np.where(np.isinf(t), 0.0, 2.0 * stats.t.sf(np.abs(t), df))
    p = np.where(tested, p, 1.0)
    levels = critical_alphas(p, tested, settings.alpha, settings.correction)
    t_crit = stats.t.isf(levels / 2.0, df)
    significant = tested & (np.abs(t) > t_crit)
    if settings.correction == "holm":
        significant = holm_step_down(p, tested, significant)
    return Significance(tested, p, t_crit, significant)


def node_rows(
    node_ids: list[str],
    h: PhaseSummary,
    d: PhaseSummary,
    tested: np.ndarray,
    t: np.ndarray,
    df: np.ndarray,
    t_crit: np.ndarray,
    p: np.ndarray,
    kept: np.ndarray,
    **columns: np.ndarray,
) -> list[NodeTest]:
    """The Table-1 row of every node (weights still 0), with any optional columns
    (:data:`OPTIONAL_COLUMNS`) given as arrays."""
    return [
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
            kept=bool(kept[i]),
            **{name: values[i].item() for name, values in columns.items()},
        )
        for i, node in enumerate(node_ids)
    ]


def compare_phases(node_ids: list[str], h: PhaseSummary, d: PhaseSummary, settings: LearnSettings) -> list[NodeTest]:
    """Equations 1, 4 and 5 (with the chosen test and correction), then weights 2-3.
    ``test="effective"`` is :func:`semnet_cli.core.effective.compare_effective`'s."""

    if settings.test not in ("paper", "student", "welch"):
        raise ValueError(f"compare_phases runs the paper's, Student's and Welch's tests, not {settings.test!r}")

    t, df = _t_and_df(h, d, settings.test)
    tested, p, t_crit, significant = significance(h, d, t, df, settings)
    rows = node_rows(node_ids, h, d, tested, t, df, t_crit, p, kept=significant)
    return [replace(row, weight=w) for row, w in zip(rows, weights(rows))]


def holm_step_down(p: np.ndarray, tested: np.ndarray, significant: np.ndarray) -> np.ndarray:
    """Holm stops at the first hypothesis (in ascending p) that is not rejected."""
    order = np.flatnonzero(tested)[np.argsort(p[tested], kind="stable")]
    kept = np.zeros(len(p), dtype=bool)
    for i in order:
        if not significant[i]:
            break
        kept[i] = True
    return kept


def weights(rows: Sequence[NodeTest]) -> list[float]:
    """Equations 2-3: w_x = mu_Lx N_Lx / P for each kept node (0 for the others), with
    P = the sum of mu_Ly N_Ly over the kept nodes y."""
    total = sum(r.mu_l * r.N_l for r in rows if r.kept)
    return [(r.mu_l * r.N_l / total) if (r.kept and total > 0) else 0.0 for r in rows]


def a_max(rows: Iterable[NodeTest]) -> float:
    """Equation 6 with each kept node at its largest Learning activation."""
    return float(sum(r.weight * r.max_l for r in rows if r.kept))
