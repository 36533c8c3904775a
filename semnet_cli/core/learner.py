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
import inspect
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
from semnet_cli.errors import FitError, NotFittedError, ParameterError, SemnetError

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
    phases' per-node statistics), ``network_`` (a :class:`Network` ready to perform or
    save) and ``recognizer_`` (equation 6 over the learned contexts). Before :meth:`fit`
    there are none, and :meth:`predict`, :meth:`ratio`, :meth:`activation`,
    :meth:`evaluate` and :meth:`score` raise :class:`~semnet_cli.errors.NotFittedError`.

    As a scikit-learn estimator: :meth:`get_params` / :meth:`set_params` read the
    parameters from the constructor's signature, ``sklearn.base.clone`` makes an unfitted
    copy, and the repr shows the parameters that differ from their defaults; scikit-learn
    itself is not needed for any of it.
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

    @classmethod
    def _get_param_names(cls) -> list[str]:
        """The constructor's parameters, read from its signature (scikit-learn's rule: every
        parameter is a named argument of ``__init__``, stored under its own name), sorted."""
        parameters = inspect.signature(cls.__init__).parameters.values()
        if any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in parameters):
            raise TypeError(f"{cls.__name__}.__init__ may not take *args: its parameters must have names")
        return sorted(p.name for p in parameters if p.name != "self" and p.kind is not inspect.Parameter.VAR_KEYWORD)

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor's parameters, by name; with ``deep``, also those of any parameter
        that is an estimator itself, as ``name__param`` (scikit-learn's ``get_params``)."""
        out: dict[str, Any] = {}
        for name in self._get_param_names():
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                out.update((f"{name}__{key}", item) for key, item in value.get_params().items())
            out[name] = value
        return out

    def set_params(self, **params: Any) -> ContextLearner:
        """Change parameters (``name`` or ``name__param`` of an estimator parameter), checked
        by the next :meth:`fit`; returns the learner. An unknown name is a ValueError, as in
        scikit-learn (a programming error, not a user's input)."""
        valid = self.get_params(deep=True)
        nested: dict[str, dict[str, Any]] = {}
        for key, value in params.items():
            name, delimiter, sub_key = key.partition("__")
            if name not in valid:
                known = self._get_param_names()
                raise ValueError(f"Invalid parameter {name!r} for estimator {self}. Valid parameters are: {known!r}.")
            if delimiter:
                if not hasattr(valid[name], "set_params"):
                    raise ValueError(f"Invalid parameter {key!r} for estimator {self}: {name!r} has no parameters.")
                nested.setdefault(name, {})[sub_key] = value
            else:
                setattr(self, name, value)
                valid[name] = value
        for name, sub_params in nested.items():
            valid[name].set_params(**sub_params)
        return self

    def __repr__(self) -> str:
        """``ContextLearner(alpha=0.01, ontology=..., test='paper')``: the parameters that
        differ from their defaults (all that have none), by name, as scikit-learn shows them."""
        defaults = {
            p.name: p.default for p in inspect.signature(type(self).__init__).parameters.values() if p.name != "self"
        }
        shown = (
            f"{name}={value!r}"
            for name, value in self.get_params(deep=False).items()
            if defaults.get(name, inspect.Parameter.empty) is inspect.Parameter.empty
            or repr(value) != repr(defaults[name])
        )
        return f"{type(self).__name__}({', '.join(shown)})"

    def __sklearn_is_fitted__(self) -> bool:
        """Whether :meth:`fit` has run (what scikit-learn's ``check_is_fitted`` asks)."""
        return hasattr(self, "contexts_")

    def __sklearn_tags__(self) -> Any:
        """scikit-learn's tags (its ``check_is_fitted`` and checks ask for them): fitting
        needs the demonstrations (its ``y``), and takes samples, not a numeric matrix it
        could validate. Only scikit-learn calls this, so scikit-learn is imported here, on
        that call: semnet does not depend on it."""
        from sklearn.utils import Tags, TargetTags

        return Tags(estimator_type=None, target_tags=TargetTags(required=True), no_validation=True)

    def _check_fitted(self) -> None:
        if not self.__sklearn_is_fitted__():
            raise NotFittedError.of(self)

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
        changed no node significantly, :class:`ParameterError` for bad parameters and
        :class:`SemnetError` for bad samples.
        """
        self._check_params()
        phases = demonstrations if isinstance(demonstrations, Mapping) else {DEFAULT_BEHAVIOR: demonstrations}
        return self.fit_summaries(
            self.summarize(history), ((behavior, self.summarize(samples)) for behavior, samples in phases.items())
        )

    def _check_params(self) -> bool:
        """Refuse bad parameters (scikit-learn checks them in ``fit``, not in the
        constructor); returns whether inhibitors are learned."""
        problems = self.settings.problems()
        if problems:
            raise ParameterError(problems[0])
        try:
            return inhibitors_enabled(self.inhibitors, self.test)
        except ValueError as exc:
            raise ParameterError(str(exc)) from exc

    def fit_summaries(
        self,
        history: PhaseSummary,
        demonstrations: Mapping[str, PhaseSummary] | Iterable[tuple[str, PhaseSummary]],
    ) -> ContextLearner:
        """:meth:`fit` from the phases' statistics, already summarised (as ``learn --jobs``
        merges them from per-session summaries; docs/performance.md). Raises as :meth:`fit`."""
        settings = self.settings
        with_inhibitors = self._check_params()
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
        self.recognizer_ = ContextRecognizer(contexts, self.ontology.index)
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
        """Every learned context's A_c (equation 6), ratio and candidacy in one sample;
        :class:`NotFittedError` before :meth:`fit`."""
        self._check_fitted()
        return self.recognizer_.evaluate(self.sparse(sample).to_dense(self.ontology.size))

    def activation(self, sample: ActivationSample) -> dict[str, float]:
        """A_c of each learned context in one sample (equation 6)."""
        return {state.name: state.activation for state in self.evaluate(sample)}

    def ratio(self, sample: ActivationSample) -> dict[str, float]:
        """A_c / A_max of each learned context in one sample (docs/model.md §6)."""
        return {state.name: state.ratio for state in self.evaluate(sample)}

    def predict(self, samples: Iterable[ActivationSample]) -> list[str | None]:
        """The context selected in each sample: the candidate with the highest ratio, or None."""
        self._check_fitted()
        return [ContextRecognizer.select_by_ratio(self.evaluate(sample)) for sample in samples]

    def score(self, samples: Iterable[ActivationSample], expected: str | Sequence[str | None] | None) -> float:
        """The share of samples whose prediction is ``expected`` (one label for all, or one per sample)."""
        predicted = self.predict(samples)
        labels = [expected] * len(predicted) if expected is None or isinstance(expected, str) else list(expected)
        if len(labels) != len(predicted):
            raise ValueError(f"{len(labels)} expected labels for {len(predicted)} samples")
        return sum(p == e for p, e in zip(predicted, labels)) / len(predicted) if predicted else 0.0
