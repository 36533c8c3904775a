"""The low-level model as a network file stores it: the settings, one PSL library per
context, and the normal-state library (docs/model.md §7, docs/psl.md, docs/closed_loop.md).

A network file holds it in two places. The ``low_level`` block holds what every library
shares: all contexts' libraries must read the same events to be compared by behaviour
recognition, so the event coding is stored once, with the controller's settings:

``version``
    of the block (:data:`LOW_LEVEL_VERSION`); newer ones are refused.
``rate``
    samples per second of the low-level events (default 10 Hz), apart from the activation
    rate: the high-level contexts change over seconds (the paper's demo samples them at
    1 Hz), sensory-motor control needs a tenth of a second.
``events``
    ``changes`` keeps one event per change of the binned state
    (:func:`semnet_cli.lowlevel.events.drop_repeats`); ``samples`` keeps one per sample.
``coding``
    the :class:`~semnet_cli.lowlevel.coding.EventCoding`.
``max_length``, ``half_life``, ``arbitration``, ``unknown``, ``attend``
    PSL's longest context, and the :class:`~semnet_cli.lowlevel.control.ContextController`'s
    settings.
``matching``, ``tolerances``
    how the libraries are read: only a block of ``fuzzy`` matching has them (its
    tolerances, in bins, by percept name: :mod:`semnet_cli.lowlevel.fuzzy`); a block
    without them is ``crisp``, PSL's equality of events.
``normal``
    the normal-state library, learned from the history sessions (where the tutor drove
    the robot with no task's object about): it drives the robot when no context is a
    candidate.

Each context's ``psl`` block holds its own library (:class:`TrainedLibrary`: ``library``,
``baselines`` fitted on the same events, and the counts ``events`` and ``hypotheses``).

:class:`LowLevelModel` is both, typed: :meth:`LowLevelModel.to_dict` gives
``{"low_level": block, "psl": {context: block}}`` and :meth:`LowLevelModel.from_dict`
reads it back. New blocks get the defaults of :class:`LowLevelSettings`; a block from an
older file that lacks a key reads as it was learned: without ``rate``, the activation
rate; without ``events``, ``samples``; without ``attend``, false. Without ``unknown``
(any file) it is :data:`~semnet_cli.lowlevel.control.DEFAULT_UNKNOWN`, the one default.

Fitting (:meth:`TrainedLibrary.fit`, :meth:`LowLevelModel.fit`) works on event sequences
and returns new objects; reading sessions is :mod:`semnet_cli.pipelines.train_lowlevel`'s.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from semnet_cli.errors import SemnetError
from semnet_cli.io.sampling import period_ns, rate_problem
from semnet_cli.lowlevel import psl_format
from semnet_cli.lowlevel.baselines import BaselineCounts, Baselines
from semnet_cli.lowlevel.coding import EventCoding
from semnet_cli.lowlevel.control import ARBITRATIONS, DEFAULT_UNKNOWN, UNKNOWN_POLICIES, ContextController
from semnet_cli.lowlevel.fuzzy import MATCHINGS, FuzzyPSL, tolerances_for
from semnet_cli.lowlevel.psl import PSL

LOW_LEVEL_VERSION = 1
DEFAULT_RATE = 10.0
DEFAULT_MAX_LENGTH = 10
DEFAULT_HALF_LIFE = 10.0
EVENT_MODES = ("changes", "samples")
#: Where the object percept sits in a percept coding's event (its last sensory value: an
#: object's tag read lately, 0 for none): what a substitute must keep (lowlevel.control).
OBJECT_PERCEPT = (-1,)
#: Where the object bearing sits (just before the object percept, when the coding has one):
#: a substitute must keep its very bin ("ahead" or "to a side" decides a grasp).
OBJECT_BEARING = (-2,)
#: The key of the normal-state library in the ``low_level`` block.
NORMAL_KEY = "normal"


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float))


def check_rate(rate: Any, what: str) -> None:
    """A low-level rate must lie within the sampling grid's bounds (docs/model.md §4;
    ``what`` names it in the SemnetError)."""
    problem = None if rate is None else rate_problem(rate)
    if problem is not None:
        raise SemnetError(f"{what} {problem}")


@dataclass(frozen=True)
class LowLevelSettings:
    """What every library of a network shares: the ``low_level`` block without ``normal``
    (module docstring). The defaults are those of a new network."""

    coding: EventCoding
    rate: float = DEFAULT_RATE  #: samples per second of the low-level events
    events: str = "changes"  #: ``changes`` or ``samples`` (module docstring)
    max_length: int = DEFAULT_MAX_LENGTH  #: PSL's longest context
    half_life: float = DEFAULT_HALF_LIFE  #: of behaviour recognition, in controller steps
    arbitration: str = ARBITRATIONS[0]  #: see :class:`~semnet_cli.lowlevel.control.ContextController`
    unknown: str = DEFAULT_UNKNOWN  #: what an unseen event does (:mod:`semnet_cli.lowlevel.control`)
    attend: bool = True  #: the normal state stops at an object percept it never saw
    matching: str = MATCHINGS[0]  #: ``crisp`` or ``fuzzy`` (:mod:`semnet_cli.lowlevel.fuzzy`)
    tolerances: tuple[tuple[str, float], ...] = ()  #: fuzzy: (percept name, bins), in coding order
    version: int = field(default=LOW_LEVEL_VERSION, repr=False)

    def __post_init__(self) -> None:
        problems = self.problems()
        if problems:
            raise ValueError("; ".join(problems))

    def problems(self) -> list[str]:
        """Every invalid setting, as short sentences."""
        out = []
        rate = rate_problem(self.rate)
        if rate is not None:
            out.append(f"rate {rate}")
        if self.events not in EVENT_MODES:
            out.append(f"events must be one of {', '.join(EVENT_MODES)}, got {self.events!r}")
        if isinstance(self.max_length, bool) or not isinstance(self.max_length, int) or self.max_length < 1:
            out.append(f"max_length must be a whole number >= 1, got {self.max_length!r}")
        if not (_is_number(self.half_life) and math.isfinite(self.half_life) and self.half_life > 0):
            out.append(f"half_life must be a positive number of samples, got {self.half_life!r}")
        if self.arbitration not in ARBITRATIONS:
            out.append(f"arbitration must be one of {', '.join(ARBITRATIONS)}, got {self.arbitration!r}")
        if self.unknown not in UNKNOWN_POLICIES:
            out.append(f"unknown must be one of {', '.join(UNKNOWN_POLICIES)}, got {self.unknown!r}")
        if self.matching not in MATCHINGS:
            out.append(f"matching must be one of {', '.join(MATCHINGS)}, got {self.matching!r}")
        elif self.matching == "crisp" and self.tolerances:
            out.append("tolerances are for fuzzy matching only")
        try:
            tolerances_for(self.coding.dimension_names(), dict(self.tolerances))
        except ValueError as exc:
            out.append(str(exc))
        if isinstance(self.version, bool) or not isinstance(self.version, int) or self.version < 1:
            out.append(f"version must be a whole number >= 1, got {self.version!r}")
        return out

    def reader(self, psl: PSL) -> PSL:
        """``psl`` as this network reads it: itself for crisp matching, a
        :class:`~semnet_cli.lowlevel.fuzzy.FuzzyPSL` over its library for fuzzy."""
        return psl if self.matching == "crisp" else FuzzyPSL.reading(psl, self.tolerance_vector())

    def new_psl(self) -> PSL:
        """An unfitted PSL of these settings (crisp or fuzzy matching)."""
        if self.matching == "crisp":
            return PSL(max_length=self.max_length)
        return FuzzyPSL(max_length=self.max_length, tolerances=self.tolerance_vector())

    @property
    def period_ns(self) -> int:
        """The low-level sampling period in whole nanoseconds."""
        return period_ns(self.rate)

    @property
    def changes_only(self) -> bool:
        """True: one event per change, so the controller steps only when the event changes."""
        return self.events == "changes"

    def to_dict(self) -> dict[str, Any]:
        """The ``low_level`` block's settings, in the order of the network file."""
        return {
            "version": self.version,
            "rate": float(self.rate),
            "events": self.events,
            "coding": self.coding.to_dict(),
            "max_length": self.max_length,
            "half_life": float(self.half_life),
            "arbitration": self.arbitration,
            "unknown": self.unknown,
            "attend": self.attend,
        } | self._matching_dict()

    def _matching_dict(self) -> dict[str, Any]:
        """``matching`` and ``tolerances`` for fuzzy matching; nothing for crisp (the
        network files of crisp PSL stay as they were)."""
        if self.matching == "crisp":
            return {}
        return {"matching": self.matching, "tolerances": {name: float(w) for name, w in self.tolerances}}

    def tolerance_vector(self) -> tuple[float, ...]:
        """The tolerance of every sensory value of an event, in order (0: crisp)."""
        return tolerances_for(self.coding.dimension_names(), dict(self.tolerances))

    @classmethod
    def from_dict(cls, data: Any, activation_rate: float, source: str | None = None) -> LowLevelSettings:
        """Read :meth:`to_dict`'s data back (a key missing from an older file reads as the
        module docstring says; ``activation_rate`` is the rate of a block without one); bad
        data is a one-line SemnetError. A ``normal`` key is left to :class:`LowLevelModel`."""
        if not isinstance(data, Mapping):
            raise SemnetError("low_level must be a mapping", source)
        known = {f.name for f in fields(cls)} | {NORMAL_KEY}
        unknown = sorted(str(k) for k in data if k not in known)
        if unknown:
            raise SemnetError(f"low_level: unknown key(s) {', '.join(unknown)}", source)
        version = data.get("version", LOW_LEVEL_VERSION)
        if isinstance(version, int) and not isinstance(version, bool) and version > LOW_LEVEL_VERSION:
            raise SemnetError(
                f"low_level: version {version} is newer than this semnet reads ({LOW_LEVEL_VERSION}); upgrade semnet",
                source,
            )
        if "coding" not in data:
            raise SemnetError("low_level: the event coding (coding) is missing", source)
        coding = EventCoding.from_dict(data["coding"], source)
        rate = data.get("rate", activation_rate)
        check_rate(rate, "low_level rate")
        if "half_life" in data and not _is_number(data["half_life"]):
            raise SemnetError(f"low_level: half_life must be a number, got {data['half_life']!r}", source)
        tolerances = data.get("tolerances", {})
        if not isinstance(tolerances, Mapping):
            raise SemnetError(f"low_level: tolerances must be a mapping, got {tolerances!r}", source)
        if not isinstance(data.get("attend", False), bool):
            raise SemnetError(f"low_level: attend must be true or false, got {data['attend']!r}", source)
        try:
            return cls(
                coding=coding,
                rate=float(rate),
                events=data.get("events", "samples"),
                max_length=data.get("max_length", DEFAULT_MAX_LENGTH),
                half_life=float(data.get("half_life", DEFAULT_HALF_LIFE)),
                arbitration=data.get("arbitration", ARBITRATIONS[0]),
                unknown=data.get("unknown", DEFAULT_UNKNOWN),
                attend=data.get("attend", False),
                matching=data.get("matching", MATCHINGS[0]),
                tolerances=tuple((str(k), v) for k, v in tolerances.items()),
                version=version,
            )
        except ValueError as exc:
            raise SemnetError(f"low_level: {exc}", source) from None


@dataclass(frozen=True)
class TrainedLibrary:
    """One PSL library with the baselines fitted on the same events: a context's ``psl``
    block, or the ``low_level`` block's ``normal``."""

    psl: PSL
    baselines: Baselines
    events: int  #: how many events it was trained on

    @classmethod
    def fit(cls, sequences: Iterable[Iterable[Hashable]], max_length: int | PSL) -> TrainedLibrary:
        """PSL and the baselines fitted on the same event sequences (one per demonstration),
        in one pass over each: a sequence may be an iterator, and is never held whole.
        ``max_length``: PSL's, or an unfitted PSL to fit (a fuzzy one, say)."""
        counts = BaselineCounts()
        model = PSL(max_length=max_length) if isinstance(max_length, int) else max_length
        library = model.fit(counts.observe(sequence) for sequence in sequences)
        return cls(library, Baselines.from_counts(counts), counts.events)

    @property
    def hypotheses(self) -> int:
        return self.psl.size

    def to_dict(self) -> dict[str, Any]:
        return {
            "library": psl_format.to_dict(self.psl),
            "baselines": self.baselines.to_dict(),
            "events": self.events,
            "hypotheses": self.hypotheses,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None, where: str = "psl") -> TrainedLibrary:
        """Read :meth:`to_dict`'s data back (``hypotheses`` is the library's size, so it is
        not read); bad data is a one-line SemnetError naming ``where``."""
        if not isinstance(data, Mapping):
            raise SemnetError(f"broken PSL block in network file ({where} must be a mapping)", source)
        for key in ("library", "baselines"):
            if key not in data:
                raise SemnetError(f"broken PSL block in network file ({where} has no {key!r})", source)
        events = data.get("events", 0)
        if isinstance(events, bool) or not isinstance(events, int) or events < 0:
            raise SemnetError(f"broken PSL block in network file ({where}: events must be a count)", source)
        return cls(
            psl_format.from_dict(data["library"], source), Baselines.from_dict(data["baselines"], source), events
        )


@dataclass(frozen=True)
class LowLevelModel:
    """The low-level controller as learned (module docstring): the shared settings, the
    library of each context that has one, and the normal-state library."""

    settings: LowLevelSettings
    libraries: Mapping[str, TrainedLibrary] = field(default_factory=dict)  #: context name -> its library
    normal: TrainedLibrary | None = None

    @classmethod
    def fit(
        cls,
        settings: LowLevelSettings,
        demonstrations: Mapping[str, Iterable[Iterable[Hashable]]],
        normal: Sequence[Iterable[Hashable]] = (),
    ) -> LowLevelModel:
        """One library per context from that context's demonstrations (event sequences,
        lists or iterators), and the normal-state library from ``normal`` (none when it is
        empty)."""
        libraries = {name: TrainedLibrary.fit(seqs, settings.new_psl()) for name, seqs in demonstrations.items()}
        return cls(settings, libraries, TrainedLibrary.fit(normal, settings.new_psl()) if normal else None)

    @property
    def period_ns(self) -> int:
        return self.settings.period_ns

    @property
    def rate(self) -> float:
        return self.settings.rate

    @property
    def changes_only(self) -> bool:
        return self.settings.changes_only

    @property
    def coding(self) -> EventCoding:
        return self.settings.coding

    def baselines(self, context: str) -> Baselines | None:
        """The baselines fitted beside ``context``'s library (None without one)."""
        library = self.libraries.get(context)
        return None if library is None else library.baselines

    def controller(self) -> ContextController:
        """A fresh controller over the libraries (``attend`` needs the coding's object
        percept: it is the last sensory value the normal state must know)."""
        settings = self.settings
        return ContextController(
            {name: settings.reader(library.psl) for name, library in self.libraries.items()},
            settings.half_life,
            settings.arbitration,
            unknown=settings.unknown,
            normal=None if self.normal is None else settings.reader(self.normal.psl),
            attend=1 if settings.attend and settings.coding.object_edges else 0,
            kept=OBJECT_PERCEPT if settings.coding.object_edges else (),
            exact=OBJECT_BEARING if settings.coding.object_edges and settings.coding.object_bearing else (),
        )

    def to_dict(self) -> dict[str, Any]:
        """``{"low_level": the network's low_level block, "psl": {context: its psl block}}``."""
        low_level = self.settings.to_dict()
        if self.normal is not None:
            low_level[NORMAL_KEY] = self.normal.to_dict()
        return {"low_level": low_level, "psl": {name: library.to_dict() for name, library in self.libraries.items()}}

    @classmethod
    def from_dict(cls, data: Any, activation_rate: float, source: str | None = None) -> LowLevelModel:
        """Read :meth:`to_dict`'s data back; ``psl`` may hold only some contexts (or none).
        ``activation_rate`` is the rate of an older block without one. Bad data is a
        one-line SemnetError."""
        if not isinstance(data, Mapping) or not isinstance(data.get("psl", {}), Mapping):
            raise SemnetError("low-level model: expected {low_level: ..., psl: {context: ...}}", source)
        low_level = data.get("low_level")
        settings = LowLevelSettings.from_dict(low_level, activation_rate, source)
        assert isinstance(low_level, Mapping)
        normal = low_level.get(NORMAL_KEY)
        return cls(
            settings,
            {
                str(name): TrainedLibrary.from_dict(block, source, f"contexts.{name}.psl")
                for name, block in data.get("psl", {}).items()
            },
            None if normal is None else TrainedLibrary.from_dict(normal, source, "low_level.normal"),
        )
