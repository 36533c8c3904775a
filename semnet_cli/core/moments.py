"""Per-session moments of each node's activation series (docs/model.md §5b).

The paper's t-test counts every sample as an independent observation. Samples of one
session are not: at 10 Hz a robot standing still gives long runs of nearly equal values.
What the learning default (``--test effective``) needs to correct for that is, per session
and node, a handful of sums that can be formed where the session is read and added up
later in any grouping (so the summaries can be computed on other processes or machines):

- ``n``, ``s1 = sum x_t``, ``s2 = sum x_t^2`` (the session's mean and spread),
- ``lag = sum x_t x_{t+1}`` over consecutive samples of the session,
- ``first`` and ``last``, the first and last values (to centre ``lag`` on the mean).

From them :func:`lag1_autocorrelation` gives the lag-1 autocorrelation pooled within
sessions, and :func:`effective_size` the effective number of independent samples of a
phase under an AR(1) model (n (1 - r) / (1 + r)). Pairs never straddle two sessions: the
sessions are taken as independent of each other.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from semnet_cli.core.activation import SparseActivation

#: the largest lag-1 autocorrelation used (a constant series would give n_eff = 0)
MAX_AUTOCORRELATION = 0.999


@dataclass(frozen=True)
class SessionMoments:
    """One session's sums (module docstring) for the nodes active in it (``index``, ascending)."""

    n: int
    index: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    lag: np.ndarray
    first: np.ndarray
    last: np.ndarray

    @staticmethod
    def of(samples: Iterable[SparseActivation], size: int, batch: int = 2048) -> SessionMoments:
        """The sums of one session's samples (see :class:`MomentTap`)."""
        tap = MomentTap(size, batch)
        for _ in tap.through(samples):
            pass
        return tap.result()

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data (floats round-trip exactly through JSON's shortest repr)."""
        return {
            "n": self.n,
            "index": self.index.tolist(),
            "s1": self.s1.tolist(),
            "s2": self.s2.tolist(),
            "lag": self.lag.tolist(),
            "first": self.first.tolist(),
            "last": self.last.tolist(),
        }

    @staticmethod
    def from_dict(data: dict[str, Any]) -> SessionMoments:
        def floats(key: str) -> np.ndarray:
            return np.array(data[key], dtype=np.float64)

        return SessionMoments(
            int(data["n"]),
            np.array(data["index"], dtype=np.int64),
            floats("s1"),
            floats("s2"),
            floats("lag"),
            floats("first"),
            floats("last"),
        )

    def dense(self, field: str, size: int) -> np.ndarray:
        """One of the sums as a vector over every node (0 for nodes never active)."""
        out = np.zeros(size)
        out[self.index] = getattr(self, field)
        return out

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SessionMoments) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]


class MomentTap:
    """Forms a session's :class:`SessionMoments` from samples on their way elsewhere
    (:meth:`through`), so a session is read once for all its statistics. Batches of
    samples are summed with ``np.bincount``; consecutive samples' pairs are matched by
    their (sample, node) keys, not by a Python loop over nodes."""

    def __init__(self, size: int, batch: int = 2048) -> None:
        self.batch = batch
        self._builder = _MomentBuilder(size)
        self._buffer: list[SparseActivation] = []

    def through(self, samples: Iterable[SparseActivation]) -> Iterator[SparseActivation]:
        """Yields the samples unchanged, summing them as they pass."""
        for sample in samples:
            self._buffer.append(sample)
            if len(self._buffer) >= self.batch:
                self._builder.add(self._buffer)
                self._buffer = []
            yield sample

    def result(self) -> SessionMoments:
        """The moments of every sample that went through."""
        self._builder.add(self._buffer)
        self._buffer = []
        return self._builder.result()


class _MomentBuilder:
    """The running sums of one session, fed a batch of samples at a time."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.n = 0
        self.s1 = np.zeros(size)
        self.s2 = np.zeros(size)
        self.lag = np.zeros(size)
        self.first = np.zeros(size)
        self.last: SparseActivation | None = None

    def add(self, samples: Sequence[SparseActivation]) -> None:
        if not samples:
            return
        if self.last is None:
            self.first[samples[0].index] = samples[0].values
        rows = ([self.last] if self.last is not None else []) + list(samples)
        counts = np.array([len(s.index) for s in rows], dtype=np.int64)
        index = np.concatenate([s.index for s in rows]).astype(np.int64)
        values = np.concatenate([s.values for s in rows]).astype(np.float64)
        row = np.repeat(np.arange(len(rows), dtype=np.int64), counts)
        own = row >= (1 if self.last is not None else 0)  # the previous batch's last sample is counted already
        self.s1 += np.bincount(index[own], weights=values[own], minlength=self.size)
        self.s2 += np.bincount(index[own], weights=values[own] ** 2, minlength=self.size)
        keys = row * self.size + index  # ascending: rows in order, each row's index ascending
        following = np.searchsorted(keys, keys + self.size)
        found = following < len(keys)
        found[found] = keys[following[found]] == keys[found] + self.size
        self.lag += np.bincount(index[found], weights=values[found] * values[following[found]], minlength=self.size)
        self.n += len(samples)
        self.last = samples[-1]

    def result(self) -> SessionMoments:
        last = np.zeros(self.size)
        if self.last is not None:
            last[self.last.index] = self.last.values
        touched = np.flatnonzero((self.s2 > 0) | (self.first > 0) | (last > 0))
        return SessionMoments(
            self.n,
            touched,
            self.s1[touched],
            self.s2[touched],
            self.lag[touched],
            self.first[touched],
            last[touched],
        )


def session_means(sessions: Sequence[SessionMoments], size: int) -> np.ndarray:
    """Each session's mean activation of every node: shape (sessions, nodes)."""
    out = np.zeros((len(sessions), size))
    for k, session in enumerate(sessions):
        if session.n:
            out[k, session.index] = session.s1 / session.n
    return out


def lag1_autocorrelation(sessions: Sequence[SessionMoments], size: int) -> np.ndarray:
    """Each node's lag-1 autocorrelation, pooled within sessions: the sum over sessions of
    sum (x_t - m)(x_{t+1} - m) divided by the sum of sum (x_t - m)^2 (m the session's
    mean). 0 for a node that never varies within a session."""
    numerator = np.zeros(size)
    denominator = np.zeros(size)
    for s in sessions:
        if s.n < 2:
            continue
        mean = s.s1 / s.n
        m2 = np.maximum(s.s2 - s.n * mean * mean, 0.0)
        cross = s.lag - mean * (2.0 * s.s1 - s.first - s.last) + (s.n - 1) * mean * mean
        numerator[s.index] += cross
        denominator[s.index] += m2
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(denominator > 0, numerator / denominator, 0.0)
    return np.asarray(np.clip(r, 0.0, MAX_AUTOCORRELATION))


def effective_size(n: int, r: np.ndarray, sessions: int) -> np.ndarray:
    """Effective number of independent samples of a phase of ``n`` samples whose nodes
    have lag-1 autocorrelation ``r`` (AR(1): n (1 - r) / (1 + r)); at least one per session
    and at most ``n``. Negative autocorrelation is taken as none (clipped at 0)."""
    n_eff = n * (1.0 - r) / (1.0 + r)
    return np.asarray(np.clip(n_eff, min(max(sessions, 2), n), n))
