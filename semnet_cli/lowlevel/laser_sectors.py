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
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Mapping, Sequence
from typing import Any

from semnet_cli.lowlevel.events import NO_SCAN
from semnet_cli.lowlevel.fields import number, ranges_and_max


def laser_sectors(scan: Mapping[str, Any] | None, n_sectors: int, range_edges: Sequence[float]) -> tuple[int, ...]:
    """The binned nearest return of each sector (``NO_SCAN`` everywhere without a scan)."""
    if scan is None:
        return (NO_SCAN,) * n_sectors
    ranges, far = ranges_and_max(scan)
    n = len(ranges)
    out = []
    for s in range(n_sectors):
        lo, hi = (s * n) // n_sectors, ((s + 1) * n) // n_sectors
        nearest = far
        for r in ranges[lo:hi]:
            r = number(r, far)
            if 0 < r < nearest:
                nearest = r
        out.append(bisect_right(range_edges, nearest))
    return tuple(out)
