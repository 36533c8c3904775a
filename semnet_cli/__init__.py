"""semnet: learning high-level robot behaviours from demonstration through semantic networks.

The Python API (docs/model.md; README's "Use from Python")::

    from semnet_cli import ContextLearner, activations, load_ontology, perform

    ontology = load_ontology("ontologies/apartment.yaml")
    learner = ContextLearner(ontology)
    learner.fit(activations(ontology, history), {"moving_object": activations(ontology, demo)})
    summary = perform(learner.network_, test_messages)

Names are imported on first use, so that ``import semnet_cli`` (and the CLI) stays quick.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from semnet_cli._version import __version__

if TYPE_CHECKING:
    from semnet_cli.core.activation import ActivationEngine, SparseActivation
    from semnet_cli.core.context import Context
    from semnet_cli.core.learner import ContextLearner
    from semnet_cli.core.network import Network
    from semnet_cli.core.network_file import load_network
    from semnet_cli.core.ontology import Ontology
    from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
    from semnet_cli.core.parameters import ActivationOverrides, ActivationParams
    from semnet_cli.core.statistics import NodeTest
    from semnet_cli.errors import (
        FitError,
        InputFileError,
        LogFormatError,
        NotFittedError,
        ParameterError,
        SemnetError,
    )
    from semnet_cli.io.mcap_log import LogWriter, read_messages
    from semnet_cli.io.messages import LogMessage
    from semnet_cli.lowlevel.psl import PSL
    from semnet_cli.pipelines.learn import learn_network
    from semnet_cli.pipelines.perform import PerformSummary, perform_log
    from semnet_cli.pipelines.perform import perform_messages as perform
    from semnet_cli.pipelines.record import record_session
    from semnet_cli.pipelines.stream import activations

#: public name -> (module, name in the module)
_EXPORTS: dict[str, tuple[str, str]] = {
    "ActivationEngine": ("semnet_cli.core.activation", "ActivationEngine"),
    "ActivationOverrides": ("semnet_cli.core.parameters", "ActivationOverrides"),
    "ActivationParams": ("semnet_cli.core.parameters", "ActivationParams"),
    "Context": ("semnet_cli.core.context", "Context"),
    "ContextLearner": ("semnet_cli.core.learner", "ContextLearner"),
    "LogMessage": ("semnet_cli.io.messages", "LogMessage"),
    "LogWriter": ("semnet_cli.io.mcap_log", "LogWriter"),
    "Network": ("semnet_cli.core.network", "Network"),
    "NodeTest": ("semnet_cli.core.statistics", "NodeTest"),
    "Ontology": ("semnet_cli.core.ontology", "Ontology"),
    "PSL": ("semnet_cli.lowlevel.psl", "PSL"),
    "PerformSummary": ("semnet_cli.pipelines.perform", "PerformSummary"),
    "SemnetError": ("semnet_cli.errors", "SemnetError"),
    "InputFileError": ("semnet_cli.errors", "InputFileError"),
    "LogFormatError": ("semnet_cli.errors", "LogFormatError"),
    "ParameterError": ("semnet_cli.errors", "ParameterError"),
    "FitError": ("semnet_cli.errors", "FitError"),
    "NotFittedError": ("semnet_cli.errors", "NotFittedError"),
    "SparseActivation": ("semnet_cli.core.activation", "SparseActivation"),
    "activations": ("semnet_cli.pipelines.stream", "activations"),
    "learn_network": ("semnet_cli.pipelines.learn", "learn_network"),
    "load_network": ("semnet_cli.core.network_file", "load_network"),
    "load_ontology": ("semnet_cli.core.ontology_file", "load_ontology"),
    "ontology_from_dict": ("semnet_cli.core.ontology_file", "ontology_from_dict"),
    "perform": ("semnet_cli.pipelines.perform", "perform_messages"),
    "perform_log": ("semnet_cli.pipelines.perform", "perform_log"),
    "read_messages": ("semnet_cli.io.mcap_log", "read_messages"),
    "record_session": ("semnet_cli.pipelines.record", "record_session"),
}

__all__ = [
    "PSL",
    "ActivationEngine",
    "ActivationOverrides",
    "ActivationParams",
    "Context",
    "ContextLearner",
    "FitError",
    "InputFileError",
    "LogFormatError",
    "LogMessage",
    "LogWriter",
    "Network",
    "NodeTest",
    "NotFittedError",
    "Ontology",
    "ParameterError",
    "PerformSummary",
    "SemnetError",
    "SparseActivation",
    "__version__",
    "activations",
    "learn_network",
    "load_network",
    "load_ontology",
    "ontology_from_dict",
    "perform",
    "perform_log",
    "read_messages",
    "record_session",
]


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use (PEP 562)."""
    try:
        module, attribute = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'semnet_cli' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
