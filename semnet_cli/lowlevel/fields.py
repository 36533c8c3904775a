"""Reading the fields of a raw message (``/scan``, ``/cmd``, ``/rfid``) as the event coding needs them.

Messages are JSON objects from a log, so any field may be missing or of the wrong type;
these readers give a default instead of failing (docs/psl.md, "Events").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

#: The element types a JSON array of plain numbers holds (``bool`` is an ``int`` but no number here).
NUMBER_TYPES = frozenset((float, int))


def number(value: Any, default: float) -> float:
    """A JSON number as float, or ``default`` for anything else (missing fields are allowed)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return default
    return float(value)


def ranges_and_max(scan: Mapping[str, Any]) -> tuple[list[Any], float]:
    """A scan's ranges (empty when malformed) and its range_max (infinite when absent or bad)."""
    ranges = scan.get("ranges")
    far = number(scan.get("range_max"), math.inf)
    return (ranges if isinstance(ranges, list) else []), (far if far > 0 else math.inf)


def plain_numbers(values: list[Any]) -> bool:
    """Whether every element is a plain number (an ``int`` or a ``float``, no ``bool``), by
    the set of element types: the one check made per beam in Python."""
    return set(map(type, values)) <= NUMBER_TYPES


def number_array(values: list[Any], default: float) -> np.ndarray:
    """A JSON array as float64, each element as :func:`number` reads it (``default`` for a
    non-number), in one numpy conversion when every element is a plain number: the event
    coding reads every beam of every scan, so the per-element Python work is what it costs
    (docs/performance.md)."""
    if plain_numbers(values):
        try:
            return np.array(values, dtype=np.float64)
        except OverflowError:  # an integer too large for numpy's conversion: read it as float() does
            pass
    return np.array([number(v, default) for v in values], dtype=np.float64)
