"""The activation parameters of docs/model.md §4, shared by recording, learning and performing.

They live in the ontology's ``defaults`` (``energy`` may also be set per node), may be
overridden on the command line, and are stored in every session log and network file so
that performing uses exactly what learning used.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from semnet_cli.errors import ParameterError
from semnet_cli.io.sampling import period_ns, rate_problem

COMBINE_MODES = ("sum", "max")
#: The longest ``decay_delay``, in seconds (docs/model.md §4): a source outliving an hour of silence means nothing.
MAX_DECAY_DELAY_S = 3600.0


@dataclass(frozen=True)
class ActivationParams:
    """Parameters of perception, spreading and decay (docs/model.md §4)."""

    rate: float = 10.0  #: samples per second
    decay_delay: float = 1.0  #: seconds a perceived node stays a source after its last read
    energy: int = 4  #: link levels activation spreads from a source (default for nodes without their own)
    combine: str = "sum"  #: how contributions of several sources to one node combine: sum | max
    min_activation: float = 0.001  #: spreading stops below this; activations below it are 0
    half_life: float = 0.5  #: seconds for an unstimulated activation to halve

    def problems(self) -> list[tuple[str, str]]:
        """(parameter, what is wrong) for every invalid value."""
        out: list[tuple[str, str]] = []
        rate = rate_problem(self.rate)  # the sampling grid's bounds (docs/model.md §4)
        if rate is not None:
            out.append(("rate", rate))
        if not (math.isfinite(self.decay_delay) and 0 <= self.decay_delay <= MAX_DECAY_DELAY_S):
            out.append(("decay_delay", f"must be from 0 to {MAX_DECAY_DELAY_S:g} seconds, got {self.decay_delay}"))
        if self.energy < 0:
            out.append(("energy", f"must be a whole number >= 0, got {self.energy}"))
        if self.combine not in COMBINE_MODES:
            out.append(("combine", f"must be one of {', '.join(COMBINE_MODES)}, got {self.combine!r}"))
        if not (0 < self.min_activation < 1):
            out.append(("min_activation", f"must be between 0 and 1, got {self.min_activation}"))
        if not (math.isfinite(self.half_life) and self.half_life > 0):
            out.append(("half_life", f"must be a positive number of seconds, got {self.half_life}"))
        return out

    @property
    def period_ns(self) -> int:
        """The sampling period in integer nanoseconds (all sample times are integers)."""
        return period_ns(self.rate)

    @property
    def decay_factor(self) -> float:
        """What one sample period of no stimulation multiplies an activation by."""
        return math.exp(-math.log(2.0) * (self.period_ns / 1e9) / self.half_life)

    def with_overrides(self, **overrides: Any) -> ActivationParams:
        """A copy with the given (non-None) fields replaced."""
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ActivationOverrides:
    """Activation parameters given on the command line (or by a caller), None where not given.

    The one way every pipeline takes them (``record``, ``learn``): checked when made, so a
    bad value is refused before any file is read, with the option it came from
    (``--rate must be ...``); :meth:`apply` lays them over a session's or an ontology's
    parameters."""

    rate: float | None = None
    energy: int | None = None
    decay_delay: float | None = None
    half_life: float | None = None
    combine: str | None = None
    min_activation: float | None = None

    def __post_init__(self) -> None:
        given = self.given()
        for name, value in given.items():
            try:
                object.__setattr__(self, name, coerce_parameter(name, value))  # 5 -> 5.0 for a float parameter
            except ValueError as exc:  # "energy must be a whole number, ..." -> "--energy must be ..."
                reason = str(exc).removeprefix(f"{name} ")
                raise ParameterError(f"--{name.replace('_', '-')} {reason}") from None
        bad = ActivationParams().with_overrides(**given).problems()
        if bad:  # every check of ActivationParams.problems is of one field alone
            raise ParameterError(f"--{bad[0][0].replace('_', '-')} {bad[0][1]}")

    def given(self) -> dict[str, Any]:
        """The parameters given, by name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}

    def __bool__(self) -> bool:
        """True when any parameter is given."""
        return bool(self.given())

    def apply(self, params: ActivationParams) -> ActivationParams:
        """``params`` with the given parameters laid over them."""
        return params.with_overrides(**self.given())


PARAMETER_TYPES: dict[str, type] = {
    f.name: (int if f.name == "energy" else str if f.name == "combine" else float) for f in fields(ActivationParams)
}


def coerce_parameter(name: str, value: Any) -> Any:
    """Check one parameter's type as read from YAML; raises ValueError with a short reason."""
    expected = PARAMETER_TYPES[name]
    if expected is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{name} must be a whole number, got {value!r}")
        return value
    if expected is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{name} must be a number, got {value!r}")
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{name} must be a string, got {value!r}")
    return value


def params_from_dict(data: dict[str, Any]) -> ActivationParams:
    """Build parameters from a mapping (e.g. a network file's ``parameters``); ValueError if bad."""
    unknown = sorted(set(data) - set(PARAMETER_TYPES))
    if unknown:
        raise ValueError(f"unknown activation parameter(s): {', '.join(unknown)}")
    params = ActivationParams(**{k: coerce_parameter(k, v) for k, v in data.items()})
    bad = params.problems()
    if bad:
        raise ValueError(f"{bad[0][0]} {bad[0][1]}")
    return params
