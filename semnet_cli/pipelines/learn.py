"""``semnet learn`` from session files: check the sessions, summarise each phase, learn, write.

The statistics and the contexts themselves are the core's (:mod:`semnet_cli.core.statistics`,
:mod:`semnet_cli.core.context`); this module reads the session logs (their recorded
activation, or activation re-derived from their raw topics when a parameter is overridden),
trains the low-level libraries from the same sessions, and writes the network file.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.context import Context
from semnet_cli.core.learner import ContextLearner
from semnet_cli.core.moments import MomentTap, SessionMoments
from semnet_cli.core.network import Network
from semnet_cli.core.network_file import is_network_file, load_network
from semnet_cli.core.ontology import Ontology
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides, ActivationParams
from semnet_cli.core.statistics import LearnSettings, PhaseAccumulator, PhaseSummary, load_tests
from semnet_cli.errors import FitError, InputFileError, ParameterError, SemnetError
from semnet_cli.io.atomic import locked, refuse_inputs, stamp
from semnet_cli.io.input_files import InputStamps, refuse_copies, refuse_repeated, require_text_name
from semnet_cli.lowlevel.fuzzy import MatchingChoice
from semnet_cli.lowlevel.model import LowLevelSettings
from semnet_cli.pipelines.cluster import open_cluster
from semnet_cli.pipelines.sessions import read_session
from semnet_cli.pipelines.summaries import (
    ProcessRunner,
    SessionSummary,
    SessionTask,
    TaskRunner,
    merge_phase,
    run_tasks,
    session_activations,
    summarise_session,
)
from semnet_cli.pipelines.train_lowlevel import network_settings, reads_bearings, train_low_level, with_matching


@dataclass
class SessionSet:
    """The sessions ``learn`` was given, checked against the ontology and each other."""

    history: list[str]
    demos: dict[str, list[str]]  #: behaviour name -> its demonstration sessions
    params: ActivationParams
    recompute: bool  #: activations must be re-derived from raw topics (parameters overridden)
    samples: dict[str, int] = field(default_factory=dict)  #: samples each session records


def check_sessions(
    ontology: Ontology, history: list[str], demos: list[str], overrides: ActivationOverrides
) -> SessionSet:
    """Read every session record; refuse mixed ontologies, kinds or parameters (unless
    ``overrides`` sets them: the sessions are then re-derived with the parameters given)."""
    infos = [
        (path, read_session(path), expected)
        for path, expected in [(h, "history") for h in history] + [(d, "demonstration") for d in demos]
    ]
    by_behavior: dict[str, list[str]] = {}
    first_params: ActivationParams | None = None
    for path, info, expected in infos:
        if info.kind != expected:
            option = "--history" if expected == "history" else "--demo"
            raise ParameterError(f"this is a {info.kind} session, but it was given to {option}", path)
        if info.ontology_digest != ontology.digest:
            raise InputFileError(
                f"recorded with a different ontology ({info.ontology_digest[:19]}…, "
                f"this one is {ontology.digest[:19]}…); "
                "record it again with this ontology",
                path,
            )
        if first_params is None:
            first_params = info.params
        elif info.params != first_params and not overrides:
            raise InputFileError(
                f"recorded with other activation parameters than {infos[0][0]} "
                f"({_param_diff(first_params, info.params)}); "
                "record the sessions alike, or override the parameters on the command line",
                path,
            )
        if expected == "demonstration":
            if not info.behavior:
                raise InputFileError(
                    "demonstration session without a behaviour name (record it with --behavior NAME)", path
                )
            by_behavior.setdefault(info.behavior, []).append(path)
    assert first_params is not None
    params = overrides.apply(first_params)  # checked when made (ActivationOverrides)
    recompute = any(info.params != params for _, info, _ in infos)
    samples = {} if params.rate != first_params.rate else {path: info.samples for path, info, _ in infos}
    return SessionSet(history, by_behavior, params, recompute, samples)


def _param_diff(a: ActivationParams, b: ActivationParams) -> str:
    da, db = a.to_dict(), b.to_dict()
    return ", ".join(f"{k} {da[k]} vs {db[k]}" for k in da if da[k] != db[k])


def _read_phase(ontology: Ontology, paths: list[str], sessions: SessionSet) -> PhaseSummary:
    """One phase's statistics read in this process, sample after sample (with each
    session's moments, formed as :func:`summarise_session` forms them)."""
    accumulator = PhaseAccumulator(ontology.size)
    moments = []
    for path in paths:
        tap = MomentTap(ontology.size)
        for sample in tap.through(session_activations(ontology, path, sessions.params, sessions.recompute)):
            accumulator.add(sample)
        moments.append(tap.result())
    return dataclasses.replace(accumulator.summary(), sessions=tuple(moments))


def phase_activations(
    ontology: Ontology, paths: list[str], params: ActivationParams, recompute: bool
) -> Iterator[SparseActivation]:
    """The activation samples of one phase: its sessions' samples, one session after another."""
    for path in paths:
        yield from session_activations(ontology, path, params, recompute)


def _with_moments(summary: PhaseSummary | None, moments: list[SessionMoments | None]) -> PhaseSummary | None:
    """A merged phase with its sessions' moments (in session order), or None as merged."""
    if summary is None or any(m is None for m in moments):
        return summary
    return dataclasses.replace(summary, sessions=tuple(m for m in moments if m is not None))


def learn_contexts(
    ontology: Ontology,
    history: list[str],
    demos: list[str],
    settings: LearnSettings,
    overrides: ActivationOverrides | None = None,
    jobs: int | TaskRunner = 1,
    low_level: LowLevelSettings | None = None,
    inhibitors: bool | str = "auto",
) -> tuple[ActivationParams, list[Context], dict[str, list[str]], dict[str, SessionSummary]]:
    """Learn one context per demonstrated behaviour against the pooled history (through
    :class:`ContextLearner`), from per-session summaries computed in ``jobs`` processes (or
    on a :class:`TaskRunner`: a cluster) and merged in session order (docs/performance.md);
    also returns each behaviour's demonstration sessions and the summaries (with each session's low-level events when
    ``low_level`` is given, for the low-level learner)."""
    bad = settings.problems()
    if bad:
        raise ParameterError(bad[0])
    sessions = check_sessions(ontology, history, demos, overrides or ActivationOverrides())
    learner = ContextLearner(ontology, **dataclasses.asdict(settings), params=sessions.params, inhibitors=inhibitors)
    phases: dict[str | None, list[str]] = {None: history}
    phases.update(sessions.demos)
    tasks = []
    for behavior, paths in phases.items():
        offset = 0
        known = all(p in sessions.samples for p in paths)  # (not at another rate than recorded)
        for path in paths:  # each session's place on its phase's grid of batches, from the counts it records
            task = SessionTask(
                path, sessions.params, sessions.recompute, low_level, behavior is not None, known, offset
            )
            tasks.append(task)
            offset += sessions.samples.get(path, 0)
    paths_in_order = [task.path for task in tasks]
    # scipy.stats (the t-tests) is imported while the workers read
    results = run_tasks(summarise_session, tasks, jobs, ontology=ontology, while_waiting=load_tests)
    summaries = dict(zip(paths_in_order, results))
    merged = {
        behavior: _with_moments(
            merge_phase((summaries[p].activation for p in paths), ontology.size)
            if all(p in sessions.samples for p in paths)
            else None,
            [summaries[p].moments for p in paths],
        )
        or _read_phase(ontology, paths, sessions)  # counts unknown or not the sessions' real ones: read it here
        for behavior, paths in phases.items()
    }
    history_stats = merged.pop(None)
    assert history_stats is not None
    try:
        learner.fit_summaries(history_stats, {b: m for b, m in merged.items() if b is not None})
    except FitError as exc:  # with its place: the phase's first session
        path = history[0] if exc.behavior is None else sessions.demos[exc.behavior][0]
        raise FitError(exc.message, exc.behavior, path) from exc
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
    return sessions.params, contexts, sessions.demos, summaries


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
    settings: LearnSettings | None = None,
    *,
    overrides: ActivationOverrides | None = None,
    tags_path: str | Path | None = None,
    replace: bool = False,
    psl_rate: float | None = None,
    jobs: int = 1,
    inhibitors: bool | str = "auto",
    cluster: str | None = None,
    matching: MatchingChoice | None = None,
) -> LearnResult:
    """Learn contexts from sessions and write them to ``out``.

    When ``out`` already is a network file (and ``replace`` is off), the new contexts are
    added to it; it must then have the same ontology and parameters, and a context of the
    same name is replaced (with a warning). ``psl_rate`` is the low-level (PSL) sampling
    rate of a new network (default 10 Hz); an existing network keeps its own.
    ``matching``: how the PSL libraries are read (crisp or fuzzy, with tolerances:
    :mod:`semnet_cli.lowlevel.fuzzy`); None, or a choice of neither, keeps the network's
    (a new network's is crisp).
    ``inhibitors`` (auto | on | off) learns inhibitory weights (docs/model.md §9; ``auto``:
    with every test but ``paper``).

    ``out`` may be none of the files read (ontology, tags, sessions), whatever ``replace``
    says. Each session is given once (any spelling of its path, or a copy of its bytes: a
    repeat is refused, never counted twice), under a name that is text, and none may change while it is read (its
    size, modification time and identity are checked again before writing). The update
    holds a lock (:func:`semnet_cli.io.atomic.locked`) from reading
    ``out`` to writing it, so two ``learn`` runs adding contexts to one network file both
    land: the second waits, then adds to what the first wrote. Where the file system
    cannot lock, a network changed by someone else meanwhile is refused, never overwritten.

    The sessions are summarised in ``jobs`` processes, or on the Dask cluster ``cluster``
    names (``local:N`` or ``dask://HOST:PORT``, :mod:`semnet_cli.pipelines.cluster`); the
    network file is the same bytes whichever runs them.
    """
    settings = settings or LearnSettings()
    overrides = overrides or ActivationOverrides()
    if not history:
        raise ParameterError("give at least one --history session")
    if not demos:
        raise ParameterError("give at least one --demo session")
    refuse_repeated(history, "--history session")  # it would be counted twice
    refuse_repeated(demos, "--demo session")
    refuse_copies(history, "--history session")  # so would a copy of one (across the two,
    refuse_copies(demos, "--demo session")  # a session's kind tells: read_session says so)
    for path in [*history, *demos]:
        require_text_name(path)  # the network file lists the sessions by name
    ontology = load_ontology(ontology_path, tags_path)
    out_path = Path(out)
    inputs = [*ontology.files, *history, *demos]
    refuse_inputs(out_path, inputs)  # before the work of learning, not after
    if jobs < 1:
        raise ParameterError(f"--jobs must be at least 1, got {jobs}")
    if cluster is not None and jobs != 1:
        raise ParameterError("give --jobs or --cluster, not both (the cluster's workers are its processes)")
    with locked(out_path):
        return _learn_into(
            ontology,
            history,
            demos,
            out_path,
            inputs,
            settings=settings,
            overrides=overrides,
            replace=replace,
            psl_rate=psl_rate,
            jobs=jobs,
            cluster=cluster,
            inhibitors=inhibitors,
            matching=matching,
        )


def _save_unless_changed(
    network: Network, out_path: Path, inputs: list[str], before: object, read: InputStamps
) -> None:
    read.check()  # a session rewritten while it was read: neither the old nor the new one was learned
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
    *,
    settings: LearnSettings,
    overrides: ActivationOverrides,
    replace: bool,
    psl_rate: float | None,
    jobs: int,
    cluster: str | None,
    inhibitors: bool | str,
    matching: MatchingChoice | None = None,
) -> LearnResult:
    """:func:`learn_network`'s work, with the lock on ``out_path`` held."""
    before = stamp(out_path)
    read = InputStamps.of(inputs)
    existing = None
    if out_path.exists() and not replace:  # checked before the work of learning, not after
        if out_path.is_dir() or out_path.suffix.lower() not in (".yaml", ".yml") or not is_network_file(out_path):
            raise ParameterError(
                "exists and is not a network file; use --replace to overwrite it, or another --out", out_path
            )
        existing = load_network(out_path)
        if existing.ontology.digest != ontology.digest:
            raise ParameterError(
                "exists with a different ontology; use --replace to overwrite it or another --out", out_path
            )
    bad = settings.problems()
    if bad:
        raise ParameterError(bad[0])
    first = check_sessions(ontology, history, demos, overrides)
    base = existing if existing is not None else Network(ontology, first.params)
    bearings = base.low_level is None and reads_bearings(history + demos)
    low_settings, _current = network_settings(base, psl_rate, bearings)
    with_matching(low_settings, matching)  # a choice the coding cannot take: refused before the work
    with _runner(jobs, cluster) as runner:
        params, contexts, demos_by_behavior, summaries = learn_contexts(
            ontology, history, demos, settings, overrides, runner, low_settings, inhibitors
        )
        if existing is not None and existing.params != params:
            raise ParameterError(
                "exists with other activation parameters; use --replace to overwrite it or another --out", out_path
            )
        learned = base.with_contexts(contexts)
        trained = train_low_level(
            learned,
            contexts,
            demos_by_behavior,
            history,
            psl_rate,
            summaries=summaries,
            jobs=runner,
            matching=matching,
            bearings=bearings,
        )
    warnings: list[str] = []
    warnings += [f"replaced the existing context '{c.name}' in {out_path}" for c in contexts if c.name in base.contexts]
    contexts = [dataclasses.replace(context, psl=trained.psl[context.name]) for context in contexts]
    network = base.with_contexts(contexts, low_level=trained.low_level)
    _save_unless_changed(network, out_path, inputs, before, read)
    return LearnResult(network, contexts, warnings + trained.warnings)


def _runner(jobs: int, cluster: str | None) -> AbstractContextManager[TaskRunner]:
    """Where the sessions are summarised: ``jobs`` local processes, or the cluster."""
    return open_cluster(cluster) if cluster is not None else nullcontext(ProcessRunner(jobs))
