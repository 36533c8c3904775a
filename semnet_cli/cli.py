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

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from semnet_cli._version import __version__
from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.errors import CheckFailed, ParameterError
from semnet_cli.terminal.console import count_progress, sample_progress, say, say_serving, stdout, warn
from semnet_cli.terminal.exits import run_command
from semnet_cli.terminal.options import (
    INHIBITOR_MODES,
    LOG_FORMATS,
    SCRIPTS,
    TUTORS,
    ClosedLoopOptions,
    InputOpt,
    JsonOpt,
    LiveOpt,
    LiveRobot,
    OntologyOpt,
    PslOptions,
    Recording,
    ServeOpt,
    SpeedOpt,
    TagsOpt,
    WideOpt,
    WorldOpt,
    activation_options,
    closed_loop_options,
    learn_options,
    live_options,
    one_of,
    perform_mode,
    recording_options,
    topic_options,
)

if TYPE_CHECKING:
    from semnet_cli.core.statistics import LearnSettings
    from semnet_cli.io.topic_map import TopicMap

app = typer.Typer(
    name="semnet",
    help="Learn when to run a robot behaviour from demonstrations, through a semantic network.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: no boxes, no <bool> on flags
)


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
    """(--debug is read by main before the parser runs.)"""


# ----------------------------------------------------------------------------- commands


@app.command(short_help="Check an ontology, network or world file.")
def validate(
    path: Annotated[Path, typer.Argument(metavar="PATH", help="Ontology, network, world or topic map YAML.")],
    tags: TagsOpt = None,
) -> None:
    """Check an ontology, network, world or topic map file as its reader would; report every problem with its line."""
    from semnet_cli.pipelines.validate import validate_file

    result = validate_file(path, tags)
    stdout.print(f"{path}: {result.description}", highlight=False)


def _record(
    kind: str,
    ontology: Path,
    recording: Recording,
    behavior: str | None,
    overrides: ActivationOverrides,
    topic_map: TopicMap,
) -> None:
    """record-history and record-demo: one session, or one per input with --out-dir."""
    from semnet_cli.pipelines.record import record

    quiet = recording.quiet
    bar, batch_bar = sample_progress(f"recording {kind}", quiet), count_progress(f"recording {kind} sessions", quiet)
    with bar as on_sample, batch_bar as on_session:
        done = record(
            ontology,
            recording.inputs,
            kind,
            out=recording.out,
            behavior=behavior,
            tags_path=recording.tags,
            overrides=overrides,
            topic_map=topic_map,
            out_dir=recording.out_dir,
            jobs=recording.jobs,
            on_sample=on_sample,
            on_session=on_session,
        )
    warn(done.stats.warnings)
    if quiet:
        return
    rate = f"{done.stats.samples} samples at {done.params.rate:g} Hz"
    if recording.out_dir is not None:
        say(f"wrote {done.sessions} {kind} session(s) to {done.out}: {rate}")
        return
    what = f"{kind} of '{behavior}'" if behavior else kind
    say(f"wrote {done.out}: {what}, {rate} from {done.stats.runs} run(s), {done.stats.rfid_scans} RFID scans")


@app.command("record-history", short_help="Record a history session (the normal state).")
@recording_options
@activation_options
@topic_options
def record_history(
    ontology: OntologyOpt, recording: Recording, overrides: ActivationOverrides, topic_map: TopicMap
) -> None:
    """Sample the high-level sensors in the world's normal state: a history session."""
    _record("history", ontology, recording, None, overrides, topic_map)


@app.command("record-demo", short_help="Record a demonstration session of a behaviour.")
@recording_options
@activation_options
@topic_options
def record_demo(
    ontology: OntologyOpt,
    behavior: Annotated[
        str, typer.Option("--behavior", "-b", metavar="NAME", help="Name of the demonstrated behaviour.")
    ],
    recording: Recording,
    overrides: ActivationOverrides,
    topic_map: TopicMap,
) -> None:
    """Sample the sensors while the tutor demonstrates a behaviour: a demonstration session."""
    _record("demonstration", ontology, recording, behavior, overrides, topic_map)


@app.command(short_help="Learn contexts from history and demonstrations.")
@learn_options
@activation_options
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
    overrides: ActivationOverrides,
    settings: LearnSettings,
    psl: PslOptions,
    replace: Annotated[bool, typer.Option("--replace", help="Write a new network even if --out exists.")] = False,
    tags: TagsOpt = None,
    jobs: Annotated[
        int, typer.Option("--jobs", "-j", help="Processes that summarise the sessions (the output is the same).")
    ] = 1,
    inhibitors: Annotated[
        str,
        one_of(
            "--inhibitors",
            INHIBITOR_MODES,
            "Learn nodes absent from every demonstration as inhibitors (auto: with every --test but paper).",
        ),
    ] = "auto",
    cluster: Annotated[
        str | None,
        typer.Option(
            "--cluster",
            metavar="dask://HOST:PORT|local:N",
            help="Summarise the sessions on a Dask cluster; the output is the same (the cluster extra).",
        ),
    ] = None,
    wide: WideOpt = False,
) -> None:
    """Compare history and demonstration node by node; write the learned contexts."""
    from semnet_cli.core.quantity import class_counts
    from semnet_cli.pipelines.inputs import expand_inputs
    from semnet_cli.pipelines.learn import learn_network
    from semnet_cli.terminal.tables import print_table, table1

    result = learn_network(
        ontology,
        expand_inputs([str(h) for h in history]),
        expand_inputs([str(d) for d in demo]),
        out,
        settings,
        overrides=overrides,
        tags_path=tags,
        replace=replace,
        psl_rate=psl.rate,
        matching=psl.matching,
        jobs=jobs,
        inhibitors=inhibitors,
        cluster=cluster,
    )
    warn(result.warnings)
    labels = dict(zip(result.network.ontology.node_ids, result.network.ontology.labels))
    for context in result.learned:
        print_table(stdout, table1(context, labels, wide), wide)
        if result.network.params.combine == "sum":  # counts are in the activation only when sources add up
            for count in class_counts(result.network.ontology, context.rows):
                stdout.print(count.describe(), highlight=False)
    say(f"wrote {out}: {len(result.network.contexts)} context(s): {', '.join(result.network.contexts)}")


@app.command(short_help="Recognise contexts in a log, or drive the simulator or a live robot.")
@closed_loop_options
@topic_options
@live_options
def perform(
    network: Annotated[Path, typer.Option("--network", "-n", help="Network file written by semnet learn.")],
    topic_map: TopicMap,
    closed_loop: ClosedLoopOptions,
    robot: LiveRobot,
    input: InputOpt = [],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write per-sample contexts (and actions) to this MCAP log.")
    ] = None,
    json_output: JsonOpt = False,
    expect: Annotated[
        list[str],
        typer.Option("--expect", metavar="NAME", help="Exit 1 unless this context is triggered; repeatable."),
    ] = [],
    old_script: Annotated[str | None, typer.Option("--script", hidden=True)] = None,
    wide: WideOpt = False,
) -> None:
    """Stream a sensor log or a --live robot through activation, context recognition and PSL,
    or drive the simulated robot (--sim) or the live one (--live --drive) in closed loop."""
    from semnet_cli.pipelines.lowlevel_model import load_network_checked
    from semnet_cli.terminal.tables import closed_loop_line, contexts_table, drive_line, print_table, recognition_line

    mode = perform_mode(closed_loop, robot, input, topic_map, out, old_script)
    sim, situation, seed = closed_loop.sim, closed_loop.situation, closed_loop.seed
    net = load_network_checked(network)
    unknown = [name for name in expect if name not in net.contexts]
    if unknown:
        raise ParameterError(
            f"--expect {unknown[0]}: no such context (known: {', '.join(net.contexts) or 'none'})", network
        )
    if sim is not None:
        from semnet_cli.pipelines.closedloop import run_closed_loop

        result = run_closed_loop(net, sim, situation or "", seed, closed_loop.max_duration, out, closed_loop.task)
        contexts, title = result.contexts, f"closed loop in {situation!r}, seed {seed}: {result.samples} samples"
        lines = [recognition_line(result.recognition, True), closed_loop_line(result)]
        document = result.to_json()
        title += f", {result.ticks} PSL ticks"
    elif mode == "drive":
        from semnet_cli.pipelines.drive import perform_live_drive

        drove = perform_live_drive(net, robot.live or "", robot.world or Path(), topic_map, closed_loop.max_duration)
        warn(drove.warnings)
        contexts, title = drove.contexts, f"drove {robot.live}: {drove.samples} samples, {drove.ticks} ticks"
        lines, document = [recognition_line(drove.recognition, True), drive_line(drove)], drove.to_json()
    else:
        from semnet_cli.pipelines.perform import perform_log
        from semnet_cli.terminal.tables import accuracy_line

        inputs = [*input, *([robot.live] if robot.live is not None else [])]
        with sample_progress("performing") as on_sample:
            summary = perform_log(net, inputs, str(out) if out else None, on_sample, topic_map)
        warn(summary.warnings)
        contexts, title = summary.contexts, f"{summary.samples} samples, {summary.duration_s:.1f} s"
        lines = [recognition_line(summary.recognition, summary.low_level), accuracy_line(summary)]
        document = summary.to_json()
    if json_output:
        print(json.dumps(document, indent=2))
    else:
        print_table(stdout, contexts_table(title, contexts, wide), wide)
        for line in lines:
            if line is not None:
                stdout.print(line, highlight=False)
        if out is not None:
            say(f"wrote {out}")
    missed = [name for name in expect if not contexts[name].triggered]
    if missed:
        raise CheckFailed(f"expected context(s) not triggered: {', '.join(missed)}")


@app.command(short_help="What a log or bag holds: topics, types, roles.")
@topic_options
def inspect(
    topic_map: TopicMap,
    log: Annotated[
        Path | None,
        typer.Argument(metavar="LOG", help="An MCAP log, a rosbag2 folder, a .db3 file or a ROS 1 .bag."),
    ] = None,
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    live: LiveOpt = None,
) -> None:
    """What a log holds: topics, types, encodings, message counts, the role each topic feeds
    under the topic map, duration and session information; or (--live) what a robot advertises."""
    from semnet_cli.pipelines.inputs import describe_input, describe_live
    from semnet_cli.terminal.tables import inspect_tables, live_table

    if live is not None:
        advertised = describe_live(live, topic_map)
        if json_output:
            print(json.dumps({"url": live, "topics": advertised}, indent=2, sort_keys=True))
        else:
            stdout.print(live_table(live, advertised))
        return
    if log is None:
        raise ParameterError("Missing argument 'LOG': give a log to inspect, or --live ws://HOST:PORT")
    summary = describe_input(str(log), topic_map)
    if json_output:
        print(json.dumps(summary.to_json(), indent=2, sort_keys=True))
        return
    for table in inspect_tables(str(log), summary):
        stdout.print(table)


@app.command(short_help="Simulate a tutor in a world; write a raw log.")
def simulate(
    world: WorldOpt,
    script: Annotated[
        str | None, one_of("--script", SCRIPTS, "Tutor script (--serve: none, clients drive).", "-s")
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
            "--situation",
            metavar="NAME",
            help="Objects placed (default: no-object for explore, blue-box for moving-object).",
        ),
    ] = None,
    tutor: Annotated[
        str,
        one_of(
            "--tutor",
            TUTORS,
            "plan: waypoints on the pose; sensing: every command a function of what the robot senses "
            "(learnable by PSL).",
        ),
    ] = "plan",
    json_output: Annotated[bool, typer.Option("--json", help="Print the run's summary as JSON on stdout.")] = False,
    fmt: Annotated[
        str,
        one_of(
            "--format",
            LOG_FORMATS,
            "mcap: semnet's JSON log; ros2: a rosbag2 folder (MCAP storage, CDR, standard ROS 2 types).",
        ),
    ] = "mcap",
    serve: ServeOpt = None,
    speed: SpeedOpt = 1.0,
) -> None:
    """Run a scripted tele-operator in the simulated apartment; write a raw log (or --serve it live)."""
    from semnet_cli.pipelines.simulate import simulate as run_simulation
    from semnet_cli.terminal.tables import serve_line, simulate_line

    if serve is not None:
        from semnet_cli.pipelines.serve import serve_simulation

        served = serve_simulation(world, serve, situation, seed, script, duration, speed, on_ready=say_serving, out=out)
        warn(served.warnings)
        if json_output:
            print(json.dumps(served.to_json(), indent=2))
        else:
            say(serve_line(served))
        return
    if script is None or out is None:
        raise ParameterError("give --script and --out (or --serve ws://127.0.0.1:PORT)")
    result = run_simulation(world, script, out, seed=seed, duration=duration, situation=situation, tutor=tutor, fmt=fmt)
    if json_output:
        print(json.dumps(result.to_dict(), indent=2))
    else:
        say(simulate_line(out, result))


@app.command(short_help="Draw an ontology or network (.dot, .svg, .png).")
@topic_options
def show(
    path: Annotated[Path, typer.Argument(metavar="PATH", help="Ontology or network YAML.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write: .dot, .svg or .png.")],
    topic_map: TopicMap,
    activation: Annotated[
        Path | None,
        typer.Option(
            "--activation", help="Session or perform log (or a raw log or bag) whose activation fills the nodes."
        ),
    ] = None,
    at: Annotated[
        float | None, typer.Option("--at", help="Seconds from the log's start (default: the peak of the context).")
    ] = None,
) -> None:
    """Draw an ontology or network: nodes, typed links, context weights, activation levels
    (from a session or perform log, or derived from a raw log or bag)."""
    from semnet_cli.pipelines.show import render

    result = render(path, out, activation, at, topic_map)
    when = f", activation at {result.at_s:.1f} s (sample {result.sample})" if result.at_s is not None else ""
    say(f"wrote {out}: {result.nodes} nodes, {result.links} links, {result.contexts} context(s){when}")


# ----------------------------------------------------------------------------- entry point


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (:mod:`semnet_cli.terminal.exits`)."""
    args = list(sys.argv[1:] if argv is None else argv)
    return run_command(app, args or ["--help"], debug="--debug" in args)


if __name__ == "__main__":
    sys.exit(main())
