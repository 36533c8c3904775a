"""The laser-sector features of an event: the nearest return of each sector of a scan, binned.

The scan is split into ``n_sectors`` contiguous sectors of equal beam count, in the scan's
beam order (increasing angle from ``angle_min``; for a ROS scan that is right to left).
Each sector is summarised by its *nearest* return, because the nearest obstacle is what a
controller must react to, and that distance is binned by ``range_edges``: bin ``i`` holds
distances ``d`` with ``edges[i-1] <= d < edges[i]`` (bin 0 is closer than the first edge,
bin ``len(edges)`` is at or beyond the last). A return that is missing, not finite,
non-positive or beyond ``range_max`` means "nothing seen" and counts as ``range_max`` (or
as infinitely far when the scan gives no ``range_max``). With no scan at all yet, every
sector is ``NO_SCAN`` (-1). See docs/psl.md, "Events".

The whole scan is one numpy pass (a masked minimum per sector by ``np.minimum.reduceat``):
coding every scan of a long log is what learning and performing spend most on
(docs/performance.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from semnet_cli.lowlevel.events import NO_SCAN
from semnet_cli.lowlevel.fields import number_array, ranges_and_max


def clamped_ranges(scan: Mapping[str, Any]) -> tuple[np.ndarray, float]:
    """A scan's returns as float64 with every one that sees nothing (missing, not a number,
    NaN, non-positive, at or beyond ``range_max``) set to ``range_max``; and ``range_max``."""
    ranges, far = ranges_and_max(scan)
    rs = number_array(ranges, far)
    rs[~((rs > 0) & (rs < far))] = far  # (NaN is neither: it sees nothing too)
    return rs, far


def sector_minima(rs: np.ndarray, n_sectors: int, far: float) -> np.ndarray:
    """The smallest value of each of ``n_sectors`` equal beam shares of ``rs`` (``far`` for
    an empty share: fewer beams than sectors)."""
    n = len(rs)
    lo = (np.arange(n_sectors, dtype=np.int64) * n) // n_sectors
    hi = (np.arange(1, n_sectors + 1, dtype=np.int64) * n) // n_sectors
    out = np.full(n_sectors, far, dtype=np.float64)
    filled = hi > lo
    if filled.any():
        out[filled] = np.minimum.reduceat(rs, lo[filled]) if n else far
        # reduceat runs each share up to the next start; a share is [lo, hi), and the next
        # non-empty share starts at its hi, so the two agree
    return out


def laser_sectors(scan: Mapping[str, Any] | None, n_sectors: int, range_edges: Sequence[float]) -> tuple[int, ...]:
    """The binned nearest return of each sector (``NO_SCAN`` everywhere without a scan)."""
    if scan is None:
        return (NO_SCAN,) * n_sectors
    if n_sectors == 0:
        return ()
    rs, far = clamped_ranges(scan)
    nearest = sector_minima(rs, n_sectors, far)
    return tuple(np.searchsorted(np.asarray(range_edges, dtype=np.float64), nearest, side="right").tolist())
