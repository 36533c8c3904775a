"""``semnet learn`` from session files: check the sessions, summarise each phase, learn, write.

The statistics and the contexts themselves are the core's (:mod:`semnet_cli.core.statistics`,
:mod:`semnet_cli.core.context`); this module reads the session logs (their recorded
activation, or activation re-derived from their raw topics when a parameter is overridden),
trains the low-level libraries from the same sessions, and writes the network file.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.context import Context
from semnet_cli.core.learner import ContextLearner, FitError
from semnet_cli.core.network import Network
from semnet_cli.core.network_file import is_network_file, load_network
from semnet_cli.core.ontology import Ontology, load_ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.core.statistics import LearnSettings
from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import locked, refuse_inputs, stamp
from semnet_cli.io.mcap_log import read_messages
from semnet_cli.io.topics import ACTIVATION_TOPIC, RAW_TOPICS
from semnet_cli.pipelines.inputs import InputRun
from semnet_cli.pipelines.sessions import read_session
from semnet_cli.pipelines.stream import RunStats, activation_stream
from semnet_cli.pipelines.train_lowlevel import train_low_level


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
                f"recorded with a different ontology ({info.ontology_digest[:19]}…, "
                f"this one is {ontology.digest[:19]}…); "
                "record it again with this ontology",
                path,
            )
        if first_params is None:
            first_params = info.params
        elif info.params != first_params and not overrides:
            raise SemnetError(
                f"recorded with other activation parameters than {infos[0][0]} "
                f"({_param_diff(first_params, info.params)}); "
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


def phase_activations(
    ontology: Ontology, paths: list[str], params: ActivationParams, recompute: bool
) -> Iterator[SparseActivation]:
    """The activation samples of one phase: its sessions' samples, one session after another."""
    for path in paths:
        yield from session_activations(ontology, path, params, recompute)


def learn_contexts(
    ontology: Ontology,
    history: list[str],
    demos: list[str],
    settings: LearnSettings,
    overrides: dict[str, Any] | None = None,
) -> tuple[ActivationParams, list[Context], dict[str, list[str]]]:
    """Learn one context per demonstrated behaviour against the pooled history (through
    :class:`ContextLearner`); also returns each behaviour's demonstration sessions (for the
    low-level learner)."""
    bad = settings.problems()
    if bad:
        raise SemnetError(bad[0])
    sessions = check_sessions(ontology, history, demos, overrides or {})
    learner = ContextLearner(
        ontology,
        alpha=settings.alpha,
        test=settings.test,
        correction=settings.correction,
        threshold=settings.threshold,
        params=sessions.params,
    )
    phases = {
        behavior: phase_activations(ontology, paths, sessions.params, sessions.recompute)
        for behavior, paths in sessions.demos.items()
    }
    try:
        learner.fit(phase_activations(ontology, history, sessions.params, sessions.recompute), phases)
    except FitError as exc:
        raise SemnetError(
            exc.message, history[0] if exc.behavior is None else sessions.demos[exc.behavior][0]
        ) from None
    contexts = [
        dataclasses.replace(
            context,
            sessions={
                "history": [Path(p).name for p in history],
                "demonstration": [Path(p).name for p in sessions.demos[context.name]],
            },
        )
        for context in learner.contexts_.values()
    ]
    return sessions.params, contexts, sessions.demos


@dataclass
class LearnResult:
    """What ``learn`` produced: the network written and the contexts learned this time."""

    network: Network
    learned: list[Context]
    warnings: list[str] = field(default_factory=list)


def learn_network(
    ontology_path: str | Path,
    history: list[str],
    demos: list[str],
    out: str | Path,
    settings: LearnSettings,
    overrides: dict[str, Any] | None = None,
    tags_path: str | Path | None = None,
    replace: bool = False,
    psl_rate: float | None = None,
) -> LearnResult:
    """Learn contexts from sessions and write them to ``out``.

    When ``out`` already is a network file (and ``replace`` is off), the new contexts are
    added to it; it must then have the same ontology and parameters, and a context of the
    same name is replaced (with a warning). ``psl_rate`` is the low-level (PSL) sampling
    rate of a new network (default 10 Hz); an existing network keeps its own.

    ``out`` may be none of the files read (ontology, tags, sessions), whatever ``replace``
    says. The update holds a lock (:func:`semnet_cli.io.atomic.locked`) from reading
    ``out`` to writing it, so two ``learn`` runs adding contexts to one network file both
    land: the second waits, then adds to what the first wrote. Where the file system
    cannot lock, a network changed by someone else meanwhile is refused, never overwritten.
    """
    if not history:
        raise SemnetError("give at least one --history session")
    if not demos:
        raise SemnetError("give at least one --demo session")
    ontology = load_ontology(ontology_path, tags_path)
    out_path = Path(out)
    inputs = [*ontology.files, *history, *demos]
    refuse_inputs(out_path, inputs)  # before the work of learning, not after
    with locked(out_path):
        return _learn_into(ontology, history, demos, out_path, inputs, settings, overrides, replace, psl_rate)


def _save_unless_changed(network: Network, out_path: Path, inputs: list[str], before: object) -> None:
    if stamp(out_path) != before:
        raise SemnetError(
            "changed while this learn ran (another semnet learn?); nothing written: run it again", out_path
        )
    network.save(out_path, inputs)


def _learn_into(
    ontology: Ontology,
    history: list[str],
    demos: list[str],
    out_path: Path,
    inputs: list[str],
    settings: LearnSettings,
    overrides: dict[str, Any] | None,
    replace: bool,
    psl_rate: float | None,
) -> LearnResult:
    """:func:`learn_network`'s work, with the lock on ``out_path`` held."""
    before = stamp(out_path)
    existing = None
    if out_path.exists() and not replace:  # checked before the work of learning, not after
        if out_path.is_dir() or out_path.suffix.lower() not in (".yaml", ".yml") or not is_network_file(out_path):
            raise SemnetError(
                "exists and is not a network file; use --replace to overwrite it, or another --out", out_path
            )
        existing = load_network(out_path)
        if existing.ontology.digest != ontology.digest:
            raise SemnetError(
                "exists with a different ontology; use --replace to overwrite it or another --out", out_path
            )
    params, contexts, demos_by_behavior = learn_contexts(ontology, history, demos, settings, overrides)
    warnings: list[str] = []
    if existing is not None and existing.params != params:
        raise SemnetError(
            "exists with other activation parameters; use --replace to overwrite it or another --out", out_path
        )
    base = existing if existing is not None else Network(ontology, params)
    warnings += [f"replaced the existing context '{c.name}' in {out_path}" for c in contexts if c.name in base.contexts]
    trained = train_low_level(base.with_contexts(contexts), contexts, demos_by_behavior, history, psl_rate)
    contexts = [dataclasses.replace(context, psl=trained.psl[context.name]) for context in contexts]
    network = base.with_contexts(contexts, low_level=trained.low_level)
    _save_unless_changed(network, out_path, inputs, before)
    return LearnResult(network, contexts, warnings + trained.warnings)
