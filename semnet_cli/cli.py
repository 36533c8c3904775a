"""The ``semnet`` command line: parse, call the module that does the work, print.

Errors in the user's input are one line on stderr (``semnet: error: FILE:LINE: ...``)
with exit code 2, never a traceback unless ``--debug``; usage errors too (``semnet:
error: ... (see 'semnet learn --help')``), and file-system errors. Human output (tables,
progress bars) goes to stderr when a command's stdout carries data (``--json``), and
progress bars only appear on a terminal. SIGINT, SIGTERM and SIGHUP end a recording or a
``perform`` as the end of its input does, and abort any other command with every
temporary file removed (:mod:`semnet_cli.io.stop`; exit 128 + the signal's number).
``--out`` (``-o``) is the output of every command (docs/model.md §2).
"""

from __future__ import annotations

import errno
import json
import os
import signal
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn, TimeRemainingColumn
from rich.table import Table

from semnet_cli._version import __version__
from semnet_cli.core.parameters import COMBINE_MODES
from semnet_cli.errors import CheckFailed, SemnetError
from semnet_cli.io.atomic import unfinished_files_removed
from semnet_cli.io.stop import handle_signals, last_abort

if TYPE_CHECKING:
    from semnet_cli.io.topic_map import TopicMap

if TYPE_CHECKING:
    from semnet_cli.core.context import Context
    from semnet_cli.core.network import Network
    from semnet_cli.core.ontology import Ontology
    from semnet_cli.core.parameters import ActivationParams
    from semnet_cli.core.report import ContextReport, Segment
    from semnet_cli.core.statistics import LearnSettings, NodeTest

#: ``--test effective``'s floors (as LearnSettings' defaults; a test checks they agree: the
#: CLI does not import numpy to show its help)
MIN_EFFECT = 0.5
MIN_DIFFERENCE = 0.05

app = typer.Typer(
    name="semnet",
    help="Learn when to run a robot behaviour from demonstrations, through a semantic network.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: no boxes, no <bool> on flags
)
# Wide when piped, so that tables written to files and CI logs are never cut.
stdout = Console(soft_wrap=True, width=None if sys.stdout.isatty() else 200)
stderr = Console(stderr=True, soft_wrap=True)
_state = {"debug": False}


def _version(value: bool) -> None:
    if value:
        print(f"semnet {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: Annotated[bool, typer.Option("--debug", help="Show full tracebacks on errors.")] = False,
    version: Annotated[
        bool | None, typer.Option("--version", callback=_version, is_eager=True, help="Print the version.")
    ] = None,
) -> None:
    _state["debug"] = debug


# ----------------------------------------------------------------------------- shared options

OntologyOpt = Annotated[Path, typer.Option("--ontology", help="Ontology YAML (nodes, links, tags).")]
TagsOpt = Annotated[
    Path | None, typer.Option("--tags", help="Separate tag database (a YAML file with a tags: mapping).")
]
InputOpt = Annotated[
    list[str],
    typer.Option(
        "--input",
        "-i",
        metavar="LOG|-",
        help="Raw log: MCAP, rosbag2 folder, .db3 or ROS 1 .bag (or - for JSON lines on stdin); repeat to pool runs.",
    ),
]
RecordInputOpt = Annotated[
    list[str],
    typer.Option(
        "--input",
        "-i",
        metavar="LOG|-",
        help="Raw log: MCAP, rosbag2 folder, .db3 or ROS 1 .bag (or - for JSON lines on stdin), a glob "
        "('logs/*.mcap') or @LIST (a file of paths, one a line); repeat to pool runs (or see --out-dir).",
    ),
]
TopicOpt = Annotated[
    list[str],
    typer.Option(
        "--topic", help="ROLE=TOPIC: read a role (rfid, cmd, scan, pose, gripper) from this topic; repeatable."
    ),
]
TopicsOpt = Annotated[
    Path | None, typer.Option("--topics", help="Topic map YAML: roles to topics, custom types field by field.")
]
LiveOpt = Annotated[
    str | None,
    typer.Option(
        "--live", metavar="ws://HOST:PORT", help="A running ROS 2 robot, through foxglove_bridge (docs/live.md)."
    ),
]
TimeOpt = Annotated[
    str,
    typer.Option(
        "--time", help="--live: message time, record (the data frame's receive time) | header (the header stamp)."
    ),
]
RateOpt = Annotated[float | None, typer.Option("--rate", help="Samples per second (default: the ontology's, else 10).")]
EnergyOpt = Annotated[
    int | None, typer.Option("--energy", help="Link levels activation spreads (overrides the ontology default).")
]
DelayOpt = Annotated[float | None, typer.Option("--decay-delay", help="Seconds a read node stays a source.")]
HalfLifeOpt = Annotated[float | None, typer.Option("--half-life", help="Seconds for unstimulated activation to halve.")]
OutDirOpt = Annotated[
    Path | None,
    typer.Option(
        "--out-dir", help="Record one session per input into this folder (named after the input) instead of --out."
    ),
]
RecordJobsOpt = Annotated[int, typer.Option("--jobs", "-j", help="With --out-dir: inputs recorded in parallel.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar and no summary line (warnings stay).")]
CombineOpt = Annotated[str | None, typer.Option("--combine", help=f"How sources combine: {' | '.join(COMBINE_MODES)}.")]


def _overrides(
    rate: float | None, energy: int | None, decay_delay: float | None, half_life: float | None, combine: str | None
) -> dict[str, Any]:
    given = {"rate": rate, "energy": energy, "decay_delay": decay_delay, "half_life": half_life, "combine": combine}
    return {k: v for k, v in given.items() if v is not None}


def _topic_map(topic: list[str], topics: Path | None) -> TopicMap:
    """The topic map of a command that reads raw logs (docs/model.md §8)."""
    from semnet_cli.io.topic_map import build_topic_map

    return build_topic_map(topic, topics)


def _progress(quiet: bool = False) -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[samples]} samples"),
        TimeRemainingColumn(),
        console=stderr,
        transient=True,
        disable=quiet or not stderr.is_terminal,
    )


def _progress_callback(progress: Progress, task_id: TaskID, rate: float) -> Callable[[int, int, int | None], None]:
    """Advance the bar by log time; called once per sample (cheap when disabled)."""
    count = [0]

    def on_sample(run: int, elapsed_ns: int, span_ns: int | None) -> None:
        count[0] += 1
        if count[0] % 256 == 0 and span_ns:
            progress.update(task_id, total=span_ns, completed=elapsed_ns, samples=count[0])

    return on_sample


def _warn(warnings: list[str]) -> None:
    for warning in warnings:
        stderr.print(f"[yellow]semnet: warning:[/yellow] {warning}", highlight=False)


# ----------------------------------------------------------------------------- commands


@app.command()
def validate(
    path: Annotated[Path, typer.Argument(help="Ontology, network or world YAML.")], tags: TagsOpt = None
) -> None:
    """Check an ontology, network or world file as its reader would; report every problem with its line."""
    from semnet_cli.pipelines.validate import validate_file

    result = validate_file(path, tags)
    stdout.print(f"{path}: {result.description}", highlight=False)


def _record(
    kind: str,
    ontology: Path,
    inputs: list[str],
    out: Path | None,
    behavior: str | None,
    tags: Path | None,
    overrides: dict[str, Any],
    topic_map: TopicMap | None = None,
    batch: BatchOptions | None = None,
    live: str | None = None,
    time_mode: str = "record",
) -> None:
    from semnet_cli.core.ontology import load_ontology
    from semnet_cli.io.live import check_time_mode
    from semnet_cli.pipelines.inputs import LiveOptions, expand_inputs
    from semnet_cli.pipelines.record import record_session

    live_options = LiveOptions(check_time_mode(time_mode))
    if live is not None:
        inputs = [*inputs, live]

    batch = batch or BatchOptions()
    if not inputs:
        raise SemnetError("give at least one --input (an MCAP log or a ROS bag, or - for JSON lines on stdin)")
    if batch.out_dir is not None and out is not None:
        raise SemnetError("give --out (one session from all inputs) or --out-dir (one session per input), not both")
    if batch.jobs < 1:
        raise SemnetError(f"--jobs must be at least 1, got {batch.jobs}")
    if batch.jobs > 1 and batch.out_dir is None:
        raise SemnetError("--jobs records inputs in parallel, one session each: it needs --out-dir")
    inputs = expand_inputs(inputs)
    o = load_ontology(ontology, tags)
    params = o.params(**overrides)
    bad = params.problems()
    if bad:
        raise SemnetError(f"--{bad[0][0].replace('_', '-')} {bad[0][1]}")
    if batch.out_dir is not None:
        _record_batch(kind, o, params, inputs, batch, behavior, topic_map)
        return
    out = out or Path("history.mcap" if kind == "history" else "demo.mcap")
    with _progress(batch.quiet) as progress:
        task = progress.add_task(f"recording {kind}", total=None, samples=0)
        stats = record_session(
            o,
            params,
            inputs,
            str(out),
            kind,
            behavior,
            _progress_callback(progress, task, params.rate),
            topic_map,
            live=live_options,
        )
    _warn(stats.warnings)
    if batch.quiet:
        return
    what = f"{kind} of '{behavior}'" if behavior else kind
    stderr.print(
        f"wrote {out}: {what}, {stats.samples} samples at {params.rate:g} Hz from {stats.runs} run(s), "
        f"{stats.rfid_scans} RFID scans",
        highlight=False,
    )


@dataclass(frozen=True)
class BatchOptions:
    """``--out-dir``, ``--jobs`` and ``--quiet`` of the record commands."""

    out_dir: Path | None = None
    jobs: int = 1
    quiet: bool = False


def _record_batch(
    kind: str,
    ontology: Ontology,
    params: ActivationParams,
    inputs: list[str],
    batch: BatchOptions,
    behavior: str | None,
    topic_map: TopicMap | None,
) -> None:
    """One session per input into ``--out-dir``, in ``--jobs`` processes, with a bar of
    sessions done (on stderr, on a terminal, unless ``--quiet``)."""
    from semnet_cli.pipelines.record import plan_batch, record_sessions

    assert batch.out_dir is not None
    items = plan_batch(ontology, inputs, batch.out_dir)
    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=stderr,
        transient=True,
        disable=batch.quiet or not stderr.is_terminal,
    )
    samples = 0
    with progress:
        task = progress.add_task(f"recording {kind} sessions", total=len(items))
        for item, stats in record_sessions(ontology, params, items, kind, behavior, topic_map, batch.jobs):
            _warn([f"{item.input}: {w}" for w in stats.warnings])
            samples += stats.samples
            progress.advance(task)
    if not batch.quiet:
        stderr.print(
            f"wrote {len(items)} {kind} session(s) to {batch.out_dir}: {samples} samples at {params.rate:g} Hz",
            highlight=False,
        )


@app.command("record-history")
def record_history(
    ontology: OntologyOpt,
    input: RecordInputOpt = [],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Session log to write (MCAP; default history.mcap).")
    ] = None,
    out_dir: OutDirOpt = None,
    jobs: RecordJobsOpt = 1,
    quiet: QuietOpt = False,
    tags: TagsOpt = None,
    rate: RateOpt = None,
    energy: EnergyOpt = None,
    decay_delay: DelayOpt = None,
    half_life: HalfLifeOpt = None,
    combine: CombineOpt = None,
    topic: TopicOpt = [],
    topics: TopicsOpt = None,
    live: LiveOpt = None,
    time_mode: TimeOpt = "record",
) -> None:
    """Sample the high-level sensors in the world's normal state: a history session."""
    topic_map = _topic_map(topic, topics)
    overrides = _overrides(rate, energy, decay_delay, half_life, combine)
    _record(
        "history",
        ontology,
        input,
        out,
        None,
        tags,
        overrides,
        topic_map,
        BatchOptions(out_dir, jobs, quiet),
        live,
        time_mode,
    )


@app.command("record-demo")
def record_demo(
    ontology: OntologyOpt,
    behavior: Annotated[str, typer.Option("--behavior", "-b", help="Name of the demonstrated behaviour.")],
    input: RecordInputOpt = [],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Session log to write (MCAP; default demo.mcap).")
    ] = None,
    out_dir: OutDirOpt = None,
    jobs: RecordJobsOpt = 1,
    quiet: QuietOpt = False,
    tags: TagsOpt = None,
    rate: RateOpt = None,
    energy: EnergyOpt = None,
    decay_delay: DelayOpt = None,
    half_life: HalfLifeOpt = None,
    combine: CombineOpt = None,
    topic: TopicOpt = [],
    topics: TopicsOpt = None,
    live: LiveOpt = None,
    time_mode: TimeOpt = "record",
) -> None:
    """Sample the sensors while the tutor demonstrates a behaviour: a demonstration session."""
    if not behavior.strip() or not behavior.replace("_", "").replace("-", "").isalnum():
        raise SemnetError(f"--behavior must be a name of letters, digits, _ or -, got {behavior!r}")
    topic_map = _topic_map(topic, topics)
    overrides = _overrides(rate, energy, decay_delay, half_life, combine)
    _record(
        "demonstration",
        ontology,
        input,
        out,
        behavior,
        tags,
        overrides,
        topic_map,
        BatchOptions(out_dir, jobs, quiet),
        live,
        time_mode,
    )


def _table1(context: Context, labels: dict[str, str]) -> Table:
    """Table 1 of the paper for one learned context (nodes by their labels), with why each
    tested node was kept or not (the statistic against its threshold, the effect size)."""
    table = Table(
        title=f"context '{context.name}': A_max = {context.a_max:.4f}, threshold = {context.threshold:g}, "
        f"--test {context.settings.test}",
        title_justify="left",
    )
    inhibitors = context.inhibitors or {}
    effective = context.settings.test == "effective"
    headers = ["node", "μ_H", "σ_H", "N_H", "μ_L", "σ_L", "N_L", "t", "DF", "t_crit"]
    headers += ["n'_H", "n'_L", "d", "w", "why"] if effective else ["w", "why"]
    for header in headers:
        table.add_column(header, justify="left" if header in ("node", "why") else "right")
    for r in context.rows:
        weight = f"{r.weight:.4f}" if r.kept else "--"
        if r.node in inhibitors:  # an inhibitory weight, shown negative (docs/model.md §9)
            weight = f"-{inhibitors[r.node]:.4f}"
        t = f"{r.t:.2f}" if r.tested else "."
        cells = [labels.get(r.node, r.node), f"{r.mu_h:.3f}", f"{r.sigma_h:.3f}", str(r.N_h), f"{r.mu_l:.3f}"]
        cells += [f"{r.sigma_l:.3f}", str(r.N_l), t, f"{r.df:.0f}", f"{r.t_crit:.3f}"]
        if effective:
            cells += [f"{r.n_eff_h or 0:.1f}", f"{r.n_eff_l or 0:.1f}", f"{r.effect or 0:.2f}"]
        inhibitor = r.node in inhibitors
        why = why_kept(r, context.settings, inhibitor)
        table.add_row(*cells, weight, why, style="bold" if r.kept or inhibitor else None)
    return table


def why_kept(row: NodeTest, settings: LearnSettings, inhibitor: bool = False) -> str:
    """Why a node is in the context or not, in a few words (the statistic, its threshold,
    the effect size and its floor; ``inhibitor``: the node is one of the context's)."""
    from semnet_cli.core.effective import floors_met

    if not row.tested:
        return "never active"
    beyond = abs(row.t) > row.t_crit
    test = f"|t| {abs(row.t):.2f} {'>' if beyond else '<='} {row.t_crit:.2f}"
    unproven = "not significant (Holm stopped at a node before it)" if beyond else "not significant"
    inhibits = "an inhibitor (in the history, never in a demonstration)"
    if settings.test != "effective":
        return f"{test}: {inhibits if inhibitor else 'kept' if row.kept else unproven}"
    fall = (row.direction or 0) < 0  # a fall's size passes its floor below minus the floor
    passed, failed = ("<=", ">") if fall else (">=", "<")
    sign = -1.0 if fall else 1.0
    effect_ok, diff_ok = floors_met(row, settings)
    sizes = f"d {row.effect or 0.0:.2f} {passed if effect_ok else failed} {sign * settings.min_effect:g}"
    sizes += f", Δμ {row.mu_l - row.mu_h:+.3f} {passed if diff_ok else failed} {sign * settings.min_difference:g}"
    if inhibitor:
        verdict = inhibits
    elif row.kept:
        verdict = "kept"
    elif not beyond or not row.direction:
        verdict = unproven
    elif row.direction < 0:
        verdict = "significantly less active (not kept)"
    else:
        verdict = "too small a change"
    return f"{test}, {sizes}: {verdict}"


@app.command()
def learn(
    ontology: OntologyOpt,
    history: Annotated[
        list[Path], typer.Option("--history", metavar="LOG", help="History session log(s); a glob or @LIST too.")
    ],
    demo: Annotated[
        list[Path],
        typer.Option(
            "--demo", metavar="LOG", help="Demonstration session log(s), a glob or @LIST; one context per behaviour."
        ),
    ],
    out: Annotated[
        Path,
        typer.Option("--out", "-o", help="Network file to write; an existing one gets the new contexts added."),
    ],
    alpha: Annotated[float, typer.Option("--alpha", help="Significance level of the t-test.")] = 0.05,
    test: Annotated[
        str,
        typer.Option(
            "--test",
            help="effective (Welch on effective sample sizes, an effect-size floor, weights by the rise; "
            "docs/learning.md) | paper (eq. 1 with DF = n_H+n_L-2) | student | welch.",
        ),
    ] = "effective",
    correction: Annotated[str, typer.Option("--correction", help="none | holm | bonferroni.")] = "holm",
    threshold: Annotated[float, typer.Option("--threshold", help="Fraction of A_max that triggers the context.")] = 0.6,
    min_effect: Annotated[
        float,
        typer.Option("--min-effect", help="--test effective: smallest standardised rise (mu_L - mu_H) / sd kept."),
    ] = MIN_EFFECT,
    min_difference: Annotated[
        float, typer.Option("--min-difference", help="--test effective: smallest rise of the mean activation kept.")
    ] = MIN_DIFFERENCE,
    replace: Annotated[bool, typer.Option("--replace", help="Write a new network even if --out exists.")] = False,
    psl_rate: Annotated[
        float | None,
        typer.Option("--psl-rate", help="Samples per second of the low-level (PSL) events (default 10)."),
    ] = None,
    tags: TagsOpt = None,
    rate: RateOpt = None,
    energy: EnergyOpt = None,
    decay_delay: DelayOpt = None,
    half_life: HalfLifeOpt = None,
    combine: CombineOpt = None,
    jobs: Annotated[
        int, typer.Option("--jobs", "-j", help="Processes that summarise the sessions (the output is the same).")
    ] = 1,
    inhibitors: Annotated[
        str,
        typer.Option(
            "--inhibitors",
            help="auto | on | off: learn nodes absent from every demonstration as inhibitors "
            "(auto: with every --test but paper).",
        ),
    ] = "auto",
    cluster: Annotated[
        str | None,
        typer.Option(
            "--cluster",
            metavar="dask://HOST:PORT|local:N",
            help="Summarise the sessions on a Dask cluster (pip install 'semnet[cluster]'); the output is the same.",
        ),
    ] = None,
) -> None:
    """Compare history and demonstration node by node; write the learned contexts."""
    from semnet_cli.core.quantity import class_counts
    from semnet_cli.core.statistics import LearnSettings
    from semnet_cli.pipelines.inputs import expand_inputs
    from semnet_cli.pipelines.learn import learn_network

    settings = LearnSettings(
        alpha=alpha,
        test=test,
        correction=correction,
        threshold=threshold,
        min_effect=min_effect,
        min_difference=min_difference,
    )
    overrides = _overrides(rate, energy, decay_delay, half_life, combine)
    result = learn_network(
        ontology,
        expand_inputs([str(h) for h in history]),
        expand_inputs([str(d) for d in demo]),
        out,
        settings,
        overrides,
        tags,
        replace,
        psl_rate,
        jobs,
        inhibitors,
        cluster,
    )
    _warn(result.warnings)
    labels = dict(zip(result.network.ontology.node_ids, result.network.ontology.labels))
    for context in result.learned:
        stdout.print(_table1(context, labels))
        if result.network.params.combine == "sum":  # counts are in the activation only when sources add up
            for count in class_counts(result.network.ontology, context.rows):
                stdout.print(count.describe(), highlight=False)
    stderr.print(
        f"wrote {out}: {len(result.network.contexts)} context(s): {', '.join(result.network.contexts)}", highlight=False
    )


@app.command()
def perform(
    network: Annotated[Path, typer.Option("--network", "-n", help="Network file written by semnet learn.")],
    input: InputOpt = [],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write per-sample contexts (and actions) to this MCAP log.")
    ] = None,
    json_output: Annotated[
        bool, typer.Option("--json", help="Print one JSON summary on stdout and nothing else.")
    ] = False,
    expect: Annotated[
        list[str],
        typer.Option("--expect", metavar="NAME", help="Exit 1 unless this context is triggered; repeatable."),
    ] = [],
    sim: Annotated[
        Path | None,
        typer.Option("--sim", help="Closed loop: run the simulated robot in this world under the network's control."),
    ] = None,
    situation: Annotated[
        str | None,
        typer.Option("--situation", help="Closed loop: the situation to run (objects placed), e.g. red-ball."),
    ] = None,
    old_script: Annotated[str | None, typer.Option("--script", hidden=True)] = None,
    task: Annotated[
        str | None,
        typer.Option(
            "--task", help="Closed loop: the task judged (moving-object | fetch-ball; default: the situation's)."
        ),
    ] = None,
    seed: Annotated[
        int, typer.Option("--seed", help="Closed loop: start-pose jitter, wheel slip and sensor noise.")
    ] = 0,
    max_duration: Annotated[
        float, typer.Option("--max-duration", help="Closed loop: give up after this many seconds.")
    ] = 120.0,
    topic: TopicOpt = [],
    topics: TopicsOpt = None,
    live: LiveOpt = None,
    drive: Annotated[
        bool, typer.Option("--drive", help="--live: publish the commands on the robot's cmd and gripper topics.")
    ] = False,
    world: Annotated[
        Path | None, typer.Option("--world", help="--drive: the world file whose robot's speeds the actions command.")
    ] = None,
    time_mode: TimeOpt = "record",
) -> None:
    """Stream a sensor log through activation, context recognition and PSL, or (--sim) run
    the simulated robot in closed loop under the network's control."""
    from semnet_cli.pipelines.lowlevel_model import load_network_checked

    if drive and (live is None or world is None):
        raise SemnetError("--drive goes with --live ws://HOST:PORT and --world WORLD.yaml (the robot's speeds)")
    if live is not None and not drive:
        input = [*input, live]

    if old_script is not None:
        raise SemnetError(
            f"perform --script is now --situation (--situation {old_script}: the objects placed for the closed "
            "loop); --script names a tutor script, in semnet simulate"
        )
    if sim is None and (situation is not None or task is not None):
        raise SemnetError("--situation and --task go with --sim WORLD.yaml (the closed loop)")
    if sim is not None and input:
        raise SemnetError("give either --input (a log) or --sim (the closed loop), not both")
    if sim is None and not input and live is None:
        raise SemnetError("give at least one --input (an MCAP log, or - for JSON lines on stdin), or --sim WORLD.yaml")
    if sim is not None and situation is None:
        raise SemnetError("--sim needs --situation NAME (e.g. red-ball)")
    if sim is not None and (topic or topics is not None):
        raise SemnetError("--topic and --topics go with --input (a log); the closed loop has no topics to map")
    topic_map = _topic_map(topic, topics)
    net = load_network_checked(network)
    unknown = [name for name in expect if name not in net.contexts]
    if unknown:
        raise SemnetError(
            f"--expect {unknown[0]}: no such context (known: {', '.join(net.contexts) or 'none'})", network
        )
    if sim is not None:
        triggered = _perform_closed_loop(net, sim, situation or "", task, seed, max_duration, out, json_output)
    elif drive:
        triggered = _perform_drive(net, live or "", world or Path(), topic_map, time_mode, max_duration, json_output)
    else:
        triggered = _perform_log(net, network, input, out, json_output, topic_map, time_mode)
    missed = [name for name in expect if not triggered[name]]
    if missed:
        raise CheckFailed(f"expected context(s) not triggered: {', '.join(missed)}")


def _contexts_table(title: str, contexts: Mapping[str, ContextReport]) -> Table:
    table = Table(title=title, title_justify="left")
    for header in ("context", "A_max", "threshold", "max A_c", "max ratio", "triggered", "first at (s)", "selected"):
        table.add_column(header, justify="left" if header == "context" else "right")
    for name, report in contexts.items():
        j = report.to_json()
        first = "" if j["first_trigger_s"] is None else f"{j['first_trigger_s']:.1f}"
        table.add_row(
            name,
            f"{j['a_max']:.4f}",
            f"{j['threshold']:g}",
            f"{j['max_activation']:.4f}",
            f"{j['max_ratio']:.1%}",
            "yes" if j["triggered"] else "no",
            first,
            f"{j['active_fraction']:.0%}",
        )
    return table


def _print_recognition(segments: list[Segment], low_level: bool) -> None:
    if segments:
        spans = ", ".join(f"{seg.context} {seg.from_s:.1f}–{seg.to_s:.1f} s" for seg in segments[:12])
        more = f" (+{len(segments) - 12} more)" if len(segments) > 12 else ""
        stdout.print(f"recognised ({'PSL' if low_level else 'highest ratio'}): {spans}{more}", highlight=False)


def _perform_log(
    net: Network,
    network: Path,
    input: list[str],
    out: Path | None,
    json_output: bool,
    topic_map: TopicMap | None = None,
    time_mode: str = "record",
) -> dict[str, bool]:
    from semnet_cli.io.live import check_time_mode
    from semnet_cli.pipelines.inputs import LiveOptions
    from semnet_cli.pipelines.perform import perform_log

    live = LiveOptions(check_time_mode(time_mode))
    with _progress() as progress:
        task = progress.add_task("performing", total=None, samples=0)
        summary = perform_log(
            net, input, str(out) if out else None, _progress_callback(progress, task, net.params.rate), topic_map, live
        )
    _warn(summary.warnings)
    if json_output:
        print(json.dumps(summary.to_json(), indent=2))
    else:
        stdout.print(_contexts_table(f"{summary.samples} samples, {summary.duration_s:.1f} s", summary.contexts))
        _print_recognition(summary.recognition, summary.low_level)
        if summary.actions and summary.actions["predictions"]:
            a = summary.actions
            stdout.print(
                f"next-action accuracy vs the tutor's /cmd over {a['predictions']} predictions: PSL {a['psl']:.1%}, "
                f"most frequent {a['most_frequent']:.1%}, Markov (event) {a['markov_event']:.1%}, "
                f"Markov (action) {a['markov_action']:.1%}",
                highlight=False,
            )
        if out is not None:
            stderr.print(f"wrote {out}", highlight=False)
    return {name: report.triggered for name, report in summary.contexts.items()}


def _perform_drive(
    net: Network,
    url: str,
    world: Path,
    topic_map: TopicMap | None,
    time_mode: str,
    max_duration: float,
    json_output: bool,
) -> dict[str, bool]:
    from semnet_cli.io.live import check_time_mode
    from semnet_cli.pipelines.drive import perform_live_drive

    result = perform_live_drive(net, url, world, topic_map, check_time_mode(time_mode), max_duration)
    _warn(result.warnings)
    if json_output:
        print(json.dumps(result.to_json(), indent=2))
    else:
        stdout.print(_contexts_table(f"drove {url}: {result.samples} samples, {result.ticks} ticks", result.contexts))
        _print_recognition(result.recognition, True)
        lat = result.latency_summary()
        stdout.print(
            f"{result.commands} commands sent, latency scan -> command p50 {lat['p50']} ms, p99 {lat['p99']} ms; "
            f"robot {'stopped' if result.stopped else 'NOT confirmed stopped'}",
            highlight=False,
        )
    return {name: report.triggered for name, report in result.contexts.items()}


def _perform_closed_loop(
    net: Network,
    world: Path,
    situation: str,
    task: str | None,
    seed: int,
    max_duration: float,
    out: Path | None,
    json_output: bool,
) -> dict[str, bool]:
    from semnet_cli.pipelines.closedloop import run_closed_loop

    result = run_closed_loop(net, world, situation, seed, max_duration, out, task)
    if json_output:
        print(json.dumps(result.to_json(), indent=2))
    else:
        verdict = (
            f"succeeded after {result.success_s:.1f} s"
            if result.succeeded
            else f"not achieved in {result.duration_s:.1f} s"
        )
        stdout.print(
            _contexts_table(
                f"closed loop in {situation!r}, seed {seed}: {result.samples} samples, {result.ticks} PSL ticks",
                result.contexts,
            )
        )
        _print_recognition(result.recognition, True)
        actions = ", ".join(f"{a} {n}" for a, n in sorted(result.actions.items()))
        stdout.print(
            f"task {result.task} (object into {result.deliver_to}): {verdict}; actions: {actions}; "
            f"{result.normal_ticks} ticks without a context, {result.fallbacks} fallbacks",
            highlight=False,
        )
        if out is not None:
            stderr.print(f"wrote {out}", highlight=False)
    return {name: report.triggered for name, report in result.contexts.items()}


@app.command()
def inspect(
    log: Annotated[
        Path | None, typer.Argument(help="An MCAP log, a rosbag2 folder, a .db3 file or a ROS 1 .bag.")
    ] = None,
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    topic: TopicOpt = [],
    topics: TopicsOpt = None,
    live: LiveOpt = None,
) -> None:
    """What a log holds: topics, types, encodings, message counts, the role each topic feeds
    under the topic map, duration and session information."""
    from semnet_cli.pipelines.inputs import describe_input

    if live is not None:
        from semnet_cli.io.live import describe_live

        advertised = describe_live(live, _topic_map(topic, topics))
        if json_output:
            print(json.dumps({"url": live, "topics": advertised}, indent=2, sort_keys=True))
            return
        live_table = Table(title=f"{live}: {len(advertised)} advertised topics", title_justify="left")
        for header in ("topic", "type", "encoding", "role"):
            live_table.add_column(header)
        for t in advertised:
            live_table.add_row(t["topic"], t["type"], t["encoding"], t["role"] or "-")
        stdout.print(live_table)
        return
    if log is None:
        raise SemnetError("Missing argument 'LOG': give a log to inspect, or --live ws://HOST:PORT")

    summary = describe_input(str(log), _topic_map(topic, topics))
    if json_output:
        print(json.dumps(summary.to_json(), indent=2, sort_keys=True))
        return
    table = Table(
        title=f"{log} ({summary.kind}): {summary.message_count} messages over {summary.duration_s:.2f} s",
        title_justify="left",
    )
    for header in ("topic", "type", "encoding", "messages", "rate (Hz)", "role"):
        table.add_column(header, justify="right" if header in ("messages", "rate (Hz)") else "left")
    for t in summary.topics:
        rate = t["count"] / summary.duration_s if summary.duration_s > 0 else 0.0
        table.add_row(t["topic"], t["type"], t["encoding"], str(t["count"]), f"{rate:.1f}", t["role"] or "-")
    stdout.print(table)
    for name, record in summary.metadata.items():
        meta = Table(title=f"metadata {name}", title_justify="left", show_header=False)
        meta.add_column("key")
        meta.add_column("value")
        for key, value in record.items():
            meta.add_row(key, value)
        stdout.print(meta)


@app.command()
def simulate(
    world: Annotated[
        Path, typer.Option("--world", "-w", help="World YAML (rooms, doors, furniture, objects, situations).")
    ],
    script: Annotated[
        str | None, typer.Option("--script", "-s", help="Tutor script: explore | moving-object | fetch-ball.")
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Raw log to write (MCAP, or a bag folder with --format ros2).")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Start-pose jitter, wheel slip and sensor noise.")] = 0,
    duration: Annotated[
        float | None, typer.Option("--duration", help="Seconds to log (default: until the script is done).")
    ] = None,
    situation: Annotated[
        str | None,
        typer.Option(
            "--situation", help="Objects placed (default: no-object for explore, blue-box for moving-object)."
        ),
    ] = None,
    tutor: Annotated[
        str,
        typer.Option(
            "--tutor",
            help="plan: waypoints on the pose | sensing: every command a function of what the robot senses "
            "(learnable by PSL).",
        ),
    ] = "plan",
    json_output: Annotated[bool, typer.Option("--json", help="Print the run's summary as JSON on stdout.")] = False,
    fmt: Annotated[
        str,
        typer.Option(
            "--format",
            help="mcap: semnet's JSON log | ros2: a rosbag2 folder (MCAP storage, CDR, standard ROS 2 types).",
        ),
    ] = "mcap",
    serve: Annotated[
        str | None,
        typer.Option(
            "--serve",
            metavar="ws://127.0.0.1:PORT",
            help="Serve the robot live as a ROS 2 robot (Foxglove WebSocket); without --script clients drive it.",
        ),
    ] = None,
    speed: Annotated[
        float, typer.Option("--speed", help="--serve: at most this many times real time (0: as fast as it goes).")
    ] = 1.0,
) -> None:
    """Run a scripted tele-operator in the simulated apartment; write a raw sensor log."""
    from semnet_cli.pipelines.simulate import simulate as run_simulation

    if serve is not None:
        from semnet_cli.pipelines.serve import serve_simulation

        if out is not None:
            raise SemnetError("--serve serves the run live; record it with semnet record-demo --live, not --out")
        served = serve_simulation(
            world,
            serve,
            situation,
            seed,
            script,
            duration or 120.0,
            speed,
            on_ready=lambda url: stderr.print(f"serving {url}", highlight=False),
        )
        _warn(served.warnings)
        if json_output:
            print(json.dumps(served.to_json(), indent=2))
        return
    if script is None or out is None:
        raise SemnetError("give --script and --out (or --serve ws://127.0.0.1:PORT)")
    result = run_simulation(world, script, out, seed=seed, duration=duration, situation=situation, tutor=tutor, fmt=fmt)
    if json_output:
        print(json.dumps(result.to_dict(), indent=2))
        return
    task = (
        "no task to judge (explore tours the rooms)"
        if not result.has_task
        else f"task {'succeeded' if result.task_succeeded else 'not achieved'}"
    )
    stderr.print(
        f"wrote {out}: {result.script} in situation {result.situation!r}, seed {result.seed}, "
        f"{result.duration_s:.1f} s, {result.distance_m:.1f} m driven, script "
        f"{'completed' if result.script_completed else 'cut short'}, {task}",
        highlight=False,
    )


@app.command()
def show(
    path: Annotated[Path, typer.Argument(help="Ontology or network YAML.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write: .dot, .svg or .png.")],
    activation: Annotated[
        Path | None,
        typer.Option(
            "--activation", help="Session or perform log (or a raw log or bag) whose activation fills the nodes."
        ),
    ] = None,
    at: Annotated[
        float | None, typer.Option("--at", help="Seconds from the log's start (default: the peak of the context).")
    ] = None,
    topic: TopicOpt = [],
    topics: TopicsOpt = None,
) -> None:
    """Draw an ontology or network: nodes, typed links, context weights, activation levels
    (from a session or perform log, or derived from a raw log or bag)."""
    from semnet_cli.pipelines.show import render

    result = render(path, out, activation, at, _topic_map(topic, topics))
    when = f", activation at {result.at_s:.1f} s (sample {result.sample})" if result.at_s is not None else ""
    stderr.print(
        f"wrote {out}: {result.nodes} nodes, {result.links} links, {result.contexts} context(s){when}", highlight=False
    )


# ----------------------------------------------------------------------------- entry point


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 a requested check failed, 2 bad usage or
    input, 128 + N when signal N aborted the command).

    The option parser runs here, not in typer's standalone mode, so that every error,
    usage errors included, is one line (module docstring)."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    command = typer.main.get_command(app)
    with handle_signals(), unfinished_files_removed():
        try:
            with command.make_context("semnet", args or ["--help"]) as ctx:
                command.invoke(ctx)
        except SemnetError as exc:
            if debug:
                raise
            return _error(exc.render())
        except CheckFailed as exc:
            stderr.print(f"semnet: {exc}", highlight=False, markup=False)
            return 1
        except typer.Exit as exc:
            return exc.exit_code
        except typer.TyperException as exc:  # the option parser's errors: one line, with where to look
            if debug:
                raise
            context = getattr(exc, "ctx", None)
            where = f" (see '{context.command_path} --help')" if context is not None else ""
            message = " ".join(exc.format_message().split()).rstrip(".")
            return _error(f"{message}{where}", getattr(exc, "exit_code", 2))
        except KeyboardInterrupt as exc:
            if debug:
                raise
            signum = getattr(exc, "signum", last_abort() or signal.SIGINT)
            stderr.print(
                f"semnet: interrupted ({signal.Signals(signum).name}); nothing half-written was left",
                highlight=False,
                markup=False,
            )
            return 128 + signum
        except BrokenPipeError:  # stdout closed early (| head): quietly, as other tools do
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + signal.SIGPIPE
        except OSError as exc:  # a file-system error not met where the file is named
            if debug:
                raise
            where = f"{exc.filename}: " if exc.filename else ""
            return _error(f"{where}{exc.strerror or errno.errorcode.get(exc.errno or 0, str(exc))}")
    return 0


def _error(message: str, code: int = 2) -> int:
    stderr.print(f"semnet: error: {message}", highlight=False, markup=False, soft_wrap=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
