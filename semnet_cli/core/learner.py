"""Learning contexts from activation samples, in scikit-learn's manner (docs/model.md §5).

:class:`ContextLearner` is what ``semnet learn`` runs once it has read the session files,
and what a researcher calls from a notebook: its parameters are set in the constructor and
only stored there; :meth:`ContextLearner.fit` validates them and learns from iterables of
samples (one activation vector per sample), never from file names; what it learned is in
attributes ending in ``_``.

A sample is any of: a :class:`~semnet_cli.core.activation.SparseActivation`, a dense
vector with one value per ontology node (in the ontology's node order), or a mapping from
node id to activation (nodes left out are 0).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.context import Context, ContextRecognizer, ContextState, fit_context
from semnet_cli.core.inhibition import inhibitors_enabled, learn_inhibitors
from semnet_cli.core.moments import MomentTap
from semnet_cli.core.network import Network
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.core.statistics import LearnSettings, NodeTest, PhaseAccumulator, PhaseSummary
from semnet_cli.errors import FitError, SemnetError

#: One sample's activation: sparse, dense (one value per node) or by node id.
ActivationSample = SparseActivation | np.ndarray | Mapping[str, float]

#: The name a context gets when ``fit`` is given one demonstration phase without a name.
DEFAULT_BEHAVIOR = "context"


class ContextLearner:
    """Learns one context per demonstrated behaviour against a history (equations 1-6).

    Parameters (as ``semnet learn``'s options): ``alpha`` the significance level, ``test``
    ``effective`` (the default, docs/model.md §5b) | ``paper`` | ``student`` | ``welch``,
    ``correction`` ``holm`` | ``bonferroni`` | ``none``, ``threshold`` the fraction of
    A_max at which a context triggers, ``min_effect`` and ``min_difference`` the effect
    floors of ``effective``. ``ontology``
    names the nodes the samples' values belong to; ``params`` are the activation
    parameters the samples were made with (stored in :attr:`network_`; default: the
    ontology's). ``inhibitors`` (``"auto"`` | ``"on"`` | ``"off"``, or a bool) learns
    inhibitory weights for nodes present in the history and absent from every
    demonstration (docs/model.md §9); ``auto`` learns them with every test but ``paper``,
    so the paper's method stays exactly the paper's.

    Learned attributes, after :meth:`fit`: ``contexts_`` (behaviour -> :class:`Context`),
    ``table_`` (behaviour -> its Table-1 rows), ``history_`` and ``demonstrations_`` (the
    phases' per-node statistics) and ``network_`` (a :class:`Network` ready to perform or
    save).
    """

    def __init__(
        self,
        ontology: Ontology,
        *,
        alpha: float = 0.05,
        test: str = "effective",
        correction: str = "holm",
        threshold: float = 0.6,
        min_effect: float = LearnSettings.min_effect,
        min_difference: float = LearnSettings.min_difference,
        params: ActivationParams | None = None,
        inhibitors: bool | str = "auto",
    ) -> None:
        self.ontology = ontology
        self.alpha = alpha
        self.test = test
        self.correction = correction
        self.threshold = threshold
        self.min_effect = min_effect
        self.min_difference = min_difference
        self.params = params
        self.inhibitors = inhibitors

    _PARAMS = (
        "ontology",
        "alpha",
        "test",
        "correction",
        "threshold",
        "min_effect",
        "min_difference",
        "params",
        "inhibitors",
    )

    def get_params(self) -> dict[str, Any]:
        """The constructor's parameters, by name."""
        return {name: getattr(self, name) for name in self._PARAMS}

    def set_params(self, **params: Any) -> ContextLearner:
        """Change parameters (checked by the next :meth:`fit`); returns the learner."""
        for name, value in params.items():
            if name not in self._PARAMS:
                raise ValueError(f"unknown parameter {name!r} (known: {', '.join(self._PARAMS)})")
            setattr(self, name, value)
        return self

    @property
    def settings(self) -> LearnSettings:
        """The learning parameters as stored in a network file."""
        return LearnSettings(
            alpha=self.alpha,
            test=self.test,
            correction=self.correction,
            threshold=self.threshold,
            min_effect=self.min_effect,
            min_difference=self.min_difference,
        )

    def fit(
        self,
        history: Iterable[ActivationSample],
        demonstrations: Mapping[str, Iterable[ActivationSample]] | Iterable[ActivationSample],
    ) -> ContextLearner:
        """Learn a context for each behaviour of ``demonstrations`` (behaviour name ->
        samples; a plain iterable of samples is one behaviour named ``"context"``).

        Raises :class:`FitError` when a phase has fewer than two samples or a behaviour
        changed no node significantly, and :class:`SemnetError` for bad parameters or samples.
        """
        settings = self.settings
        problems = settings.problems()
        if problems:
            raise SemnetError(problems[0])
        phases = demonstrations if isinstance(demonstrations, Mapping) else {DEFAULT_BEHAVIOR: demonstrations}
        return self.fit_summaries(
            self.summarize(history), ((behavior, self.summarize(samples)) for behavior, samples in phases.items())
        )

    def fit_summaries(
        self,
        history: PhaseSummary,
        demonstrations: Mapping[str, PhaseSummary] | Iterable[tuple[str, PhaseSummary]],
    ) -> ContextLearner:
        """:meth:`fit` from the phases' statistics, already summarised (as ``learn --jobs``
        merges them from per-session summaries; docs/performance.md). Raises as :meth:`fit`."""
        settings = self.settings
        problems = settings.problems()
        if problems:
            raise SemnetError(problems[0])
        try:
            with_inhibitors = inhibitors_enabled(self.inhibitors, settings.test)
        except ValueError as exc:
            raise SemnetError(str(exc)) from None
        history_stats = history
        if history_stats.n < 2:
            raise FitError(f"the history has {history_stats.n} sample(s); the t-test needs at least 2", None)
        contexts: dict[str, Context] = {}
        demo_stats: dict[str, PhaseSummary] = {}
        pairs = demonstrations.items() if isinstance(demonstrations, Mapping) else demonstrations
        for behavior, stats in pairs:
            demo_stats[behavior] = stats
            if stats.n < 2:
                raise FitError(f"the demonstration has {stats.n} sample(s); the t-test needs at least 2", behavior)
            context = fit_context(behavior, self.ontology.node_ids, history_stats, stats, settings)
            if context.a_max <= 0:
                raise FitError(
                    f"behaviour {behavior!r}: no node became significantly more active during the demonstration "
                    "than in the history, so there is no context to learn",
                    behavior,
                )
            if with_inhibitors:  # the hook: inhibitors from the phases' statistics and the test's verdicts
                context = learn_inhibitors(context, self.ontology.node_ids, history_stats, stats)
            contexts[behavior] = context
        self.history_ = history_stats
        self.demonstrations_ = demo_stats
        self.contexts_ = contexts
        self.table_: dict[str, tuple[NodeTest, ...]] = {name: ctx.rows for name, ctx in contexts.items()}
        params = self.params if self.params is not None else self.ontology.params()
        self.network_ = Network(self.ontology, params).with_contexts(contexts.values())
        self._recognizer = ContextRecognizer(contexts, self.ontology.index)
        return self

    def summarize(self, samples: Iterable[ActivationSample]) -> PhaseSummary:
        """One phase's per-node statistics (n, mean, standard deviation, N, max), streaming;
        the samples are taken as one session (their moments, for ``test="effective"``)."""
        accumulator = PhaseAccumulator(self.ontology.size)
        tap = MomentTap(self.ontology.size)
        for sample in tap.through(self.sparse(sample) for sample in samples):
            accumulator.add(sample)
        return dataclasses.replace(accumulator.summary(), sessions=(tap.result(),))

    def sparse(self, sample: ActivationSample) -> SparseActivation:
        """A sample as a :class:`SparseActivation` over this learner's ontology."""
        if isinstance(sample, SparseActivation):
            return sample
        if isinstance(sample, np.ndarray):
            if sample.shape != (self.ontology.size,):
                raise SemnetError(f"a dense sample needs {self.ontology.size} values, one per node; got {sample.shape}")
            index = np.flatnonzero(sample > 0)
            return SparseActivation(index.astype(np.int64), sample[index].astype(np.float64))
        positions = self.ontology.index
        unknown = [node for node in sample if node not in positions]
        if unknown:
            raise SemnetError(f"sample names unknown node {unknown[0]!r}")
        pairs = sorted((positions[node], float(value)) for node, value in sample.items() if value > 0)
        return SparseActivation(
            np.array([p for p, _ in pairs], dtype=np.int64), np.array([v for _, v in pairs], dtype=np.float64)
        )

    def evaluate(self, sample: ActivationSample) -> list[ContextState]:
        """Every learned context's A_c (equation 6), ratio and candidacy in one sample."""
        return self._recognizer.evaluate(self.sparse(sample).to_dense(self.ontology.size))

    def activation(self, sample: ActivationSample) -> dict[str, float]:
        """A_c of each learned context in one sample (equation 6)."""
        return {state.name: state.activation for state in self.evaluate(sample)}

    def ratio(self, sample: ActivationSample) -> dict[str, float]:
        """A_c / A_max of each learned context in one sample (docs/model.md §6)."""
        return {state.name: state.ratio for state in self.evaluate(sample)}

    def predict(self, samples: Iterable[ActivationSample]) -> list[str | None]:
        """The context selected in each sample: the candidate with the highest ratio, or None."""
        return [ContextRecognizer.select_by_ratio(self.evaluate(sample)) for sample in samples]

    def score(self, samples: Iterable[ActivationSample], expected: str | Sequence[str | None] | None) -> float:
        """The share of samples whose prediction is ``expected`` (one label for all, or one per sample)."""
        predicted = self.predict(samples)
        labels = [expected] * len(predicted) if expected is None or isinstance(expected, str) else list(expected)
        if len(labels) != len(predicted):
            raise ValueError(f"{len(labels)} expected labels for {len(predicted)} samples")
        return sum(p == e for p, e in zip(predicted, labels)) / len(predicted) if predicted else 0.0
