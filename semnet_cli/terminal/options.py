"""Every option of the ``semnet`` commands, declared once.

An option that several commands take is an ``Annotated`` type here; a group of options
that together make one object (the activation parameters, the topic map) is a decorator
that adds the group to a command's signature and hands the command the object they make,
so that a command never sees the loose values (:func:`activation_options`,
:func:`topic_options`). ``--help`` lists the values of an option that takes one of a few.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer

from semnet_cli.core.parameters import COMBINE_MODES, ActivationOverrides
from semnet_cli.errors import ParameterError

if TYPE_CHECKING:
    from semnet_cli.core.statistics import LearnSettings
    from semnet_cli.io.topic_map import TopicMap
    from semnet_cli.lowlevel.fuzzy import MatchingChoice

#: ``--test effective``'s floors (as LearnSettings' defaults; a test checks they agree: the
#: CLI does not import numpy to show its help)
MIN_EFFECT = 0.5
MIN_DIFFERENCE = 0.05
TESTS = ("effective", "paper", "student", "welch")
CORRECTIONS = ("none", "holm", "bonferroni")
INHIBITOR_MODES = ("auto", "on", "off")
TUTORS = ("plan", "sensing")
#: ``simulate --script`` (as sim/tutors.SCRIPTS; a test checks they agree: the CLI does not
#: import the simulator to show its help)
SCRIPTS = ("explore", "moving-object", "fetch-ball")
LOG_FORMATS = ("mcap", "ros2")
#: ``--time`` (as io/topic_map.TIME_CHOICES; a test checks they agree: the CLI does not
#: import the topic map's reader to show its help)
TIMES = ("record", "header")

_INPUT_HELP = "Raw log: MCAP, rosbag2 folder, .db3 or ROS 1 .bag (or - for JSON lines on stdin)"

OntologyOpt = Annotated[Path, typer.Option("--ontology", help="Ontology YAML (nodes, links, tags).")]
TagsOpt = Annotated[
    Path | None, typer.Option("--tags", help="Separate tag database (a YAML file with a tags: mapping).")
]
InputOpt = Annotated[
    list[str], typer.Option("--input", "-i", metavar="LOG|-", help=f"{_INPUT_HELP}; repeat to pool runs.")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document on stdout and nothing else.")]
WideOpt = Annotated[bool, typer.Option("--wide", help="Every column of the tables (wider than 80 columns).")]
LiveOpt = Annotated[
    str | None,
    typer.Option(
        "--live",
        metavar="ws://HOST:PORT",
        help="A running ROS 2 robot, through foxglove_bridge (docs/live.md); --time record is the data "
        "frame's receive time.",
    ),
]
_WORLD = typer.Option(
    "--world", "-w", help="World YAML (rooms, doors, furniture, objects, situations; --drive: the robot's speeds)."
)
WorldOpt = Annotated[Path, _WORLD]
ServeOpt = Annotated[
    str | None,
    typer.Option(
        "--serve",
        metavar="ws://127.0.0.1:PORT",
        help="Serve the robot live as a ROS 2 robot (Foxglove WebSocket); without --script clients drive it.",
    ),
]
SpeedOpt = Annotated[
    float, typer.Option("--speed", help="--serve: at most this many times real time (0: as fast as it goes).")
]


def one_of(name: str, values: tuple[str, ...], help: str, *aliases: str) -> Any:
    """An option that takes one of ``values``, which ``--help`` lists (``a|b|c``); the value
    is checked where it is used, with the message the Python API gives too."""
    return typer.Option(name, *aliases, metavar="|".join(values), help=help)


# ----------------------------------------------------------------------------- option groups

F = TypeVar("F", bound=Callable[..., Any])

#: The activation options (docs/model.md §4): parameter name -> its option's type.
_ACTIVATION: dict[str, Any] = {
    "rate": Annotated[
        float | None, typer.Option("--rate", help="Samples per second (default: the ontology's, else 10).")
    ],
    "energy": Annotated[
        int | None, typer.Option("--energy", help="Link levels activation spreads (overrides the ontology default).")
    ],
    "decay_delay": Annotated[float | None, typer.Option("--decay-delay", help="Seconds a read node stays a source.")],
    "half_life": Annotated[
        float | None, typer.Option("--half-life", help="Seconds for unstimulated activation to halve.")
    ],
    "combine": Annotated[str | None, one_of("--combine", COMBINE_MODES, "How sources combine.")],
}

#: The topic-map options (docs/model.md §8).
_TOPICS: dict[str, Any] = {
    "topic": Annotated[
        list[str],
        typer.Option(
            "--topic",
            metavar="ROLE=TOPIC",
            help="Read a role (rfid, cmd, scan, pose, gripper) from this topic; repeatable.",
        ),
    ],
    "topics": Annotated[
        Path | None, typer.Option("--topics", help="Topic map YAML: roles to topics, custom types field by field.")
    ],
    "time": Annotated[
        str,
        one_of(
            "--time",
            TIMES,
            "A raw message's time: record (when it was recorded) or header (its header stamp).",
        ),
    ],
}
_TOPIC_DEFAULTS: dict[str, Any] = {"topic": [], "topics": None, "time": "record"}


def _overrides(values: Mapping[str, Any]) -> ActivationOverrides:
    return ActivationOverrides(**values)


def _topic_map(values: Mapping[str, Any]) -> TopicMap:
    from semnet_cli.io.topic_map import build_topic_map  # the topic map's reader, on use only

    return build_topic_map(values["topic"], values["topics"], values["time"])


#: The options of the record commands (their inputs and outputs), as one :class:`Recording`.
_RECORDING: dict[str, Any] = {
    "input": Annotated[
        list[str],
        typer.Option(
            "--input",
            "-i",
            metavar="LOG|-",
            help=f"{_INPUT_HELP}, a glob ('logs/*.mcap') or @LIST (a file of paths, one a line); repeat to pool "
            "runs (or see --out-dir).",
        ),
    ],
    "out": Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Session log to write (MCAP; default history.mcap, or demo.mcap)."),
    ],
    "out_dir": Annotated[
        Path | None,
        typer.Option(
            "--out-dir", help="Record one session per input into this folder (named after the input) instead of --out."
        ),
    ],
    "jobs": Annotated[int, typer.Option("--jobs", "-j", help="With --out-dir: inputs recorded in parallel.")],
    "quiet": Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar and no summary line (warnings stay).")
    ],
    "tags": TagsOpt,
    "live": LiveOpt,
}


@dataclass(frozen=True)
class Recording:
    """What ``record-history`` and ``record-demo`` read and write (their shared options)."""

    input: list[str]
    out: Path | None
    out_dir: Path | None
    jobs: int
    quiet: bool
    tags: Path | None
    live: str | None = None

    @property
    def inputs(self) -> list[str]:
        """The ``--input``\\ s, then the ``--live`` robot (an input like the others)."""
        return [*self.input, *([self.live] if self.live is not None else [])]


#: The closed loop's options of ``perform`` (``--sim`` and what goes with it), as one :class:`ClosedLoopOptions`.
_CLOSED_LOOP: dict[str, Any] = {
    "sim": Annotated[
        Path | None,
        typer.Option("--sim", help="Closed loop: run the simulated robot in this world under the network's control."),
    ],
    "situation": Annotated[
        str | None,
        typer.Option(
            "--situation", metavar="NAME", help="Closed loop: the situation to run (objects placed), e.g. red-ball."
        ),
    ],
    "task": Annotated[
        str | None,
        typer.Option(
            "--task",
            metavar="NAME",
            help="Closed loop: the task judged (moving-object | fetch-ball; default: the situation's).",
        ),
    ],
    "seed": Annotated[
        int | None,
        typer.Option("--seed", help="Closed loop: start-pose jitter, wheel slip and sensor noise (default 0)."),
    ],
    "max_duration": Annotated[
        float | None,
        typer.Option(
            "--max-duration", help="Closed loop (--sim, or --live --drive): give up after this many seconds (120)."
        ),
    ],
}

#: What ``--seed`` and ``--max-duration`` are when not given: not given is told apart from
#: the default, so that one given without the closed loop is an error, not ignored.
CLOSED_LOOP_DEFAULTS: dict[str, Any] = {"seed": 0, "max_duration": 120.0}


@dataclass(frozen=True)
class ClosedLoopOptions:
    """``perform --sim WORLD`` and the options that go with it."""

    sim: Path | None
    situation: str | None
    task: str | None
    seed: int
    max_duration: float
    given: tuple[str, ...] = ()  #: the options given besides --sim, as typed (``--seed``, ...)

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> ClosedLoopOptions:
        """The options from the parsed values, the defaults filled in where none was given."""
        given_names = [name for name in _CLOSED_LOOP if name != "sim" and values[name] is not None]
        given = tuple(f"--{name.replace('_', '-')}" for name in given_names)
        filled = {
            name: default if values[name] is None else values[name] for name, default in CLOSED_LOOP_DEFAULTS.items()
        }
        return cls(values["sim"], values["situation"], values["task"], given=given, **filled)


#: ``perform``'s live robot (docs/live.md), as one :class:`LiveRobot`.
_LIVE: dict[str, Any] = {
    "live": LiveOpt,
    "drive": Annotated[
        bool, typer.Option("--drive", help="--live: publish the commands on the robot's cmd and gripper topics.")
    ],
    "world": Annotated[Path | None, _WORLD],
}


@dataclass(frozen=True)
class LiveRobot:
    """``perform --live URL`` (read the robot as an input), with ``--drive --world WORLD``
    (drive it: the world file gives its robot's speeds)."""

    live: str | None
    drive: bool
    world: Path | None


def perform_mode(
    closed_loop: ClosedLoopOptions,
    robot: LiveRobot,
    inputs: list[str],
    topic_map: TopicMap,
    out: Path | None = None,
    old_script: str | None = None,
) -> str:
    """Which ``perform`` runs (``sim``: the closed loop, ``drive``: the live robot driven,
    ``log``: the inputs and the live robot read), the options checked to go together."""
    if old_script is not None:
        raise ParameterError(
            f"perform --script is now --situation (--situation {old_script}: the objects placed for the closed "
            "loop); --script names a tutor script, in semnet simulate"
        )
    if robot.drive and out is not None:
        raise ParameterError("--drive writes no --out: record the run with semnet record-demo --live")
    sim = closed_loop.sim
    if robot.drive and (robot.live is None or robot.world is None):
        raise ParameterError("--drive goes with --live ws://HOST:PORT and --world WORLD.yaml (the robot's speeds)")
    if robot.world is not None and not robot.drive:
        raise ParameterError("--world goes with --live ws://HOST:PORT --drive (the robot's speeds)")
    unused = [] if sim is not None else [n for n in closed_loop.given if not (n == "--max-duration" and robot.drive)]
    if unused:
        verb = "goes" if len(unused) == 1 else "go"
        raise ParameterError(f"{' and '.join(unused)} {verb} with --sim WORLD.yaml (the closed loop)")
    if sim is not None and (inputs or robot.live is not None):
        raise ParameterError("give either --input (a log) or --live (a robot) or --sim (the closed loop), not two")
    if robot.drive and inputs:
        raise ParameterError("--drive drives the --live robot alone: give no --input")
    if sim is None and not inputs and robot.live is None:
        raise ParameterError(
            "give at least one --input (an MCAP log, or - for JSON lines on stdin), --live ws://HOST:PORT, "
            "or --sim WORLD.yaml"
        )
    if sim is None:
        return "drive" if robot.drive else "log"
    if closed_loop.situation is None:
        raise ParameterError("--sim needs --situation NAME (e.g. red-ball)")
    if not topic_map.is_default:
        raise ParameterError("--topic and --topics go with --input (a log); the closed loop has no topics to map")
    if topic_map.time != "record":
        raise ParameterError("--time header goes with --input (a log); the closed loop's times are its own")
    return "sim"


#: ``learn``'s test settings (docs/learning.md), as one :class:`~semnet_cli.core.statistics.LearnSettings`.
_LEARN: dict[str, Any] = {
    "alpha": Annotated[float, typer.Option("--alpha", help="Significance level of the t-test.")],
    "test": Annotated[
        str,
        one_of(
            "--test",
            TESTS,
            "effective: Welch on effective sample sizes, an effect-size floor, weights by the rise "
            "(docs/learning.md); paper: eq. 1 with DF = n_H+n_L-2; student; welch.",
        ),
    ],
    "correction": Annotated[str, one_of("--correction", CORRECTIONS, "Correction for testing every node.")],
    "threshold": Annotated[float, typer.Option("--threshold", help="Fraction of A_max that triggers the context.")],
    "min_effect": Annotated[
        float,
        typer.Option("--min-effect", help="--test effective: smallest standardised rise (mu_L - mu_H) / sd kept."),
    ],
    "min_difference": Annotated[
        float, typer.Option("--min-difference", help="--test effective: smallest rise of the mean activation kept.")
    ],
}
_LEARN_DEFAULTS: dict[str, Any] = {
    "alpha": 0.05,
    "test": "effective",
    "correction": "holm",
    "threshold": 0.6,
    "min_effect": MIN_EFFECT,
    "min_difference": MIN_DIFFERENCE,
}


def _learn_settings(values: Mapping[str, Any]) -> LearnSettings:
    from semnet_cli.core.statistics import LearnSettings  # numpy and scipy, on use only

    return LearnSettings(**values)


#: ``learn``'s low-level (PSL) options, as one :class:`PslOptions`.
_PSL: dict[str, Any] = {
    "psl_rate": Annotated[
        float | None,
        typer.Option("--psl-rate", help="Samples per second of the low-level (PSL) events (default 10)."),
    ],
    "psl_matching": Annotated[
        str | None,
        one_of(
            "--psl-matching",
            ("crisp", "fuzzy"),
            "How PSL matches events: crisp (equal) or fuzzy (near bins match, docs/psl.md); "
            "default: the network's own, crisp for a new one.",
        ),
    ],
    "psl_tolerance": Annotated[
        list[str],
        typer.Option(
            "--psl-tolerance",
            metavar="NAME=BINS",
            help="--psl-matching fuzzy: a percept's tolerance in bins (front, nearest, gap, ...); "
            "repeat; default front=2 nearest=2 gap=2.",
        ),
    ],
}


@dataclass(frozen=True)
class PslOptions:
    """``learn``'s low-level options: the PSL sampling rate and how events are matched."""

    rate: float | None
    matching: MatchingChoice


def _psl_options(values: Mapping[str, Any]) -> PslOptions:
    from semnet_cli.lowlevel.fuzzy import MatchingChoice  # numpy, on use only

    return PslOptions(values["psl_rate"], MatchingChoice(values["psl_matching"], tuple(values["psl_tolerance"])))


def learn_options(command: F) -> F:
    """Gives ``command`` ``--alpha``, ``--test``, ``--correction``, ``--threshold``,
    ``--min-effect`` and ``--min-difference`` as its ``settings`` parameter (checked by
    ``learn`` as the Python API checks them), and ``--psl-rate``, ``--psl-matching`` and
    ``--psl-tolerance`` as its ``psl`` parameter (:class:`PslOptions`)."""
    with_psl = _grouped(
        command, "psl", _PSL, {"psl_rate": None, "psl_matching": None, "psl_tolerance": []}, _psl_options
    )
    return _grouped(with_psl, "settings", _LEARN, _LEARN_DEFAULTS, _learn_settings)


def recording_options(command: F) -> F:
    """Gives ``command`` the record commands' inputs and outputs (``--input``, ``--out``,
    ``--out-dir``, ``--jobs``, ``--quiet``, ``--tags``, ``--live``) as its ``recording`` parameter."""
    defaults: dict[str, Any] = {
        "input": [],
        "out": None,
        "out_dir": None,
        "jobs": 1,
        "quiet": False,
        "tags": None,
        "live": None,
    }
    return _grouped(command, "recording", _RECORDING, defaults, lambda values: Recording(**values))


def closed_loop_options(command: F) -> F:
    """Gives ``command`` ``--sim``, ``--situation``, ``--task``, ``--seed`` and
    ``--max-duration`` as its ``closed_loop`` parameter."""
    defaults: dict[str, Any] = dict.fromkeys(_CLOSED_LOOP)
    return _grouped(command, "closed_loop", _CLOSED_LOOP, defaults, ClosedLoopOptions.from_values)


def live_options(command: F) -> F:
    """Gives ``command`` ``--live``, ``--drive`` and ``--world`` as its ``robot`` parameter."""
    defaults: dict[str, Any] = {"live": None, "drive": False, "world": None}
    return _grouped(command, "robot", _LIVE, defaults, lambda values: LiveRobot(**values))


def activation_options(command: F) -> F:
    """Gives ``command`` the options ``--rate``, ``--energy``, ``--decay-delay``,
    ``--half-life`` and ``--combine``; it receives them as its ``overrides``
    parameter, one checked :class:`ActivationOverrides`."""
    return _grouped(command, "overrides", _ACTIVATION, dict.fromkeys(_ACTIVATION), _overrides)


def topic_options(command: F) -> F:
    """Gives ``command`` the options ``--topic``, ``--topics`` and ``--time``; it receives
    the map they make as its ``topic_map`` parameter
    (:func:`semnet_cli.io.topic_map.build_topic_map`), whose ``time`` is the ``--time``
    choice (``record`` or ``header``) every reader of the command takes times by."""
    return _grouped(command, "topic_map", _TOPICS, _TOPIC_DEFAULTS, _topic_map)


def _grouped(
    command: F,
    target: str,
    options: Mapping[str, Any],
    defaults: Mapping[str, Any],
    build: Callable[[Mapping[str, Any]], Any],
) -> F:
    """``command`` with its parameter ``target`` replaced, where it stood, by ``options``
    (name -> annotated type, with ``defaults``); the wrapper builds ``target`` from their
    values with ``build`` before it calls ``command``. typer reads the wrapper's signature."""
    if target not in GROUP_TARGETS:
        raise TypeError(f"{target!r} is not one of the option groups' parameters")
    signature = _signature_without(command)
    if target not in signature.parameters:
        raise TypeError(f"{command.__name__} has no parameter {target!r} for its option group")
    parameters: list[inspect.Parameter] = []
    for parameter in signature.parameters.values():
        if parameter.name != target:
            parameters.append(parameter)
            continue
        parameters += [
            inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=defaults[name], annotation=annotation)
            for name, annotation in options.items()
        ]
    parameters.sort(key=lambda p: p.kind)  # keyword-only parameters after the others, as Python requires

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        values = {name: kwargs.pop(name) for name in options}
        return command(*args, **kwargs, **{target: build(values)})

    wrapper.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
    wrapper.__annotations__ = {p.name: p.annotation for p in parameters}
    return wrapper  # type: ignore[return-value]


#: The parameters that option groups fill (a command's annotations of them may name types
#: imported for type checking only: the CLI starts without the modules behind them).
GROUP_TARGETS = frozenset({"overrides", "topic_map", "recording", "closed_loop", "settings", "robot", "psl"})


def _signature_without(command: Callable[..., Any]) -> inspect.Signature:
    """``command``'s signature with its annotations evaluated, as
    ``inspect.signature(eval_str=True)`` evaluates them (in the command's module), but for
    those of the option groups' parameters (:data:`GROUP_TARGETS`)."""
    signature = inspect.signature(command)
    namespace = getattr(command, "__globals__", {})
    parameters = [
        p.replace(annotation=eval(p.annotation, namespace))
        if isinstance(p.annotation, str) and p.name not in GROUP_TARGETS
        else p
        for p in signature.parameters.values()
    ]
    return signature.replace(parameters=parameters)
