"""Reading the fields of a raw message (``/scan``, ``/cmd``, ``/rfid``) as the event coding needs them.

Messages are JSON objects from a log, so any field may be missing or of the wrong type;
these readers give a default instead of failing (docs/psl.md, "Events").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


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
