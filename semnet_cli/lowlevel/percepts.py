"""The percept features of an event: what the robot perceives, whatever its pose.

docs/psl.md ("Percept features") and docs/closed_loop.md argue for them: laser sectors
change with the robot's pose, so a library learned from a few demonstrations meets
sector states it never saw; these features stay the same wherever the robot meets the
same situation. Each is a small integer, from one scan (and the RFID reads):

* the *front clearance*: the nearest return within ``+-front_width`` of the heading, binned
  by ``front_edges``;
* the *nearest return*: its bearing (within ``+-nearest_width``) binned by
  ``bearing_edges`` as ``1 + bin``, 0 when there is none, and optionally its range binned
  by ``nearest_edges``;
* the *largest far gap*: the window of ``gap_window`` beams whose nearest return is
  farthest, widened to the whole opening around it; its middle bearing as ``1 + bin``, 0
  when no window reaches ``gap_min``;
* the *room*: 1 + the index in ``room_tags`` of the last room tag read, 0 before any;
* the *object bearing* (a reader with an antenna array only): the bearing bin of the
  strongest object tag from the antenna, as ``1 + bin``, 0 when no read gave one;
* the *object*: the strength bin of the strongest object tag (a tag neither a room nor a
  fixed landmark) among the remembered RFID reads, 0 when none.

Bearings are relative to the heading (positive to the left). While the gripper holds an
object, the beams it answers (the :func:`held_mask` taken from the first scan after the
gripper closed) tell nothing and are left out.

Every function here is pure: the settings come in as arguments
(:class:`semnet_cli.lowlevel.coding.EventCoding` holds them).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Container, Iterable, Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from semnet_cli.lowlevel.fields import number
from semnet_cli.lowlevel.laser_sectors import clamped_ranges

#: metres: a masked beam whose range moved less than this still sees the held object
HELD_TOLERANCE = 0.05


def held_mask(scan: Mapping[str, Any] | None, held_ignore: float, held_width: float) -> dict[int, float]:
    """The beams the held object answers, from the first scan after the gripper closed:
    every return nearer than ``held_ignore`` within +-``held_width`` of the heading (an
    object held rigidly answers the same beams at the same ranges from then on)."""
    if scan is None or not held_ignore:
        return {}
    ranges = scan.get("ranges")
    if not isinstance(ranges, list):
        return {}
    a0 = number(scan.get("angle_min"), 0.0)
    inc = number(scan.get("angle_increment"), 0.0)
    out = {}
    for i, r in enumerate(ranges):
        r = number(r, math.inf)
        if 0 < r < held_ignore and abs(a0 + i * inc) <= held_width:
            out[i] = r
    return out


def beams(
    scan: Mapping[str, Any], holding: bool, mask: Mapping[int, float] | None
) -> tuple[np.ndarray, np.ndarray, float]:
    """The scan's ranges (a missing or out-of-range return as ``range_max``, a beam of the
    held object as NaN), each beam's bearing, and ``range_max``, as float64 arrays."""
    rs, far = clamped_ranges(scan)
    angles = bearings(number(scan.get("angle_min"), 0.0), number(scan.get("angle_increment"), 0.0), len(rs))
    if holding and mask:
        index = np.fromiter(mask.keys(), dtype=np.int64, count=len(mask))
        held = np.fromiter(mask.values(), dtype=np.float64, count=len(mask))
        inside = index < len(rs)
        index, held = index[inside], held[inside]
        still = np.abs(rs[index] - held) <= HELD_TOLERANCE
        rs[index[still]] = np.nan  # the held object: no information
    return rs, angles, far


@lru_cache(maxsize=32)
def bearings(a0: float, inc: float, n: int) -> np.ndarray:
    """Each beam's bearing, ``a0 + i * inc`` (read-only; kept: a laser's geometry never changes)."""
    with np.errstate(over="ignore", invalid="ignore"):  # a huge or infinite increment: inf and NaN, as Python gives
        angles = a0 + np.arange(n, dtype=np.float64) * inc
    angles.flags.writeable = False
    return angles


_WITHIN: dict[tuple[int, float], tuple[np.ndarray, np.ndarray]] = {}


def within(angles: np.ndarray, width: float) -> np.ndarray:
    """``abs(angles) <= width``, kept for the bearings of :func:`bearings` (the same every scan)."""
    key = (id(angles), width)
    found = _WITHIN.get(key)
    if found is not None and found[0] is angles:
        cached: np.ndarray = found[1]
        return cached
    mask: np.ndarray = np.abs(angles) <= width
    if not angles.flags.writeable:
        if len(_WITHIN) > 64:
            _WITHIN.clear()
        _WITHIN[key] = (angles, mask)
    return mask


def within_index(angles: np.ndarray, width: float) -> np.ndarray:
    """The positions of :func:`within`, kept alike."""
    key = (id(angles), -width - 10.0)  # (a key no width of within() takes)
    found = _WITHIN.get(key)
    if found is not None and found[0] is angles:
        cached: np.ndarray = found[1]
        return cached
    index: np.ndarray = np.flatnonzero(within(angles, width))
    if not angles.flags.writeable:
        _WITHIN[key] = (angles, index)
    return index


def front_clearance(
    rs: np.ndarray, angles: np.ndarray, far: float, edges: Sequence[float], width: float, clean: bool = False
) -> int:
    """The bin of the nearest return within +-``width`` of the heading (``clean``: no beam
    is NaN, none being masked, which saves the check)."""
    front = rs[within(angles, width)] if clean else rs[within(angles, width) & ~np.isnan(rs)]
    return bisect_right(edges, float(front.min()) if len(front) else far)


def nearest_return(
    rs: np.ndarray,
    angles: np.ndarray,
    far: float,
    bearing_edges: Sequence[float],
    width: float,
    range_edges: Sequence[float],
    clean: bool = False,
) -> list[int]:
    """The bearing bin of the nearest return within +-``width`` (0: none), then, when
    ``range_edges`` are given, the bin of its range (the first such beam when several tie).
    ``clean``: no beam is NaN and ``far`` is finite (so no return is infinite)."""
    if clean and far < math.inf:
        eligible = within_index(angles, width)
    else:
        eligible = np.flatnonzero(within(angles, width) & (rs < math.inf))
    if len(eligible):
        k = int(eligible[np.argmin(rs[eligible])])
        best, where = float(rs[k]), float(angles[k])
        out = [0 if best >= far else 1 + bisect_right(bearing_edges, where)]
    else:
        best = math.inf
        out = [0]
    if range_edges:
        out.append(bisect_right(range_edges, best))
    return out


def sliding_min(values: np.ndarray, w: int) -> np.ndarray:
    """``out[i] = min(values[i : i + w])`` for every full window, by doubling: the minima of
    windows of 1, 2, 4, ... beams, then two overlapping windows of the largest power of two
    (a handful of numpy calls, whatever ``w``)."""
    m, p = values, 1
    while 2 * p <= w:
        m = np.minimum(m[:-p], m[p:])
        p *= 2
    count = len(values) - w + 1
    out: np.ndarray = np.minimum(m[:count], m[w - p : w - p + count])
    return out


def largest_gap(
    rs: np.ndarray,
    angles: np.ndarray,
    bearing_edges: Sequence[float],
    gap_min: float,
    window_beams: int,
    fraction: float,
    clean: bool = False,
) -> int:
    """The bearing bin of the largest far gap (0: none reaches ``gap_min``): the window of
    ``window_beams`` beams whose nearest return is farthest, widened to the whole opening
    around it (the beams reaching ``fraction`` of its depth, and ``gap_min``). A window
    counts when at least a third of its beams tell something (the held object's, NaN, do not);
    the first of equally deep windows wins."""
    n = len(rs)
    if n == 0:
        return 0
    w = max(1, min(window_beams, n))
    known = None if clean else rs == rs
    if known is None or known.all():  # no held object's beam: every window counts, and spans all its beams
        depths = sliding_min(rs, w)
        where_i = int(np.argmax(depths))
        best = float(depths[where_i])
        if best < gap_min:
            return 0
        return _widened(rs, angles, bearing_edges, max(gap_min, fraction * best), where_i, where_i + w - 1)
    seen = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(known, out=seen[1:])
    usable = 3 * (seen[w:] - seen[:-w]) >= w
    depths = np.where(usable, sliding_min(np.where(known, rs, math.inf), w), -math.inf)
    where_i = int(np.argmax(depths))
    best = float(depths[where_i])
    if best < gap_min:  # (no usable window at all: -inf)
        return 0
    inside = known[where_i : where_i + w]
    lo, hi = where_i + int(np.argmax(inside)), where_i + w - 1 - int(np.argmax(inside[::-1]))
    return _widened(rs, angles, bearing_edges, max(gap_min, fraction * best), lo, hi)


def _widened(rs: np.ndarray, angles: np.ndarray, bearing_edges: Sequence[float], edge: float, lo: int, hi: int) -> int:
    """The bearing bin of the opening around beams ``lo..hi``: widened while the beams
    beside it reach ``edge``."""
    n = len(rs)
    short = ~(rs >= edge)  # (a held object's beam, NaN, ends it too)
    before = short[:lo]
    lo = lo - int(np.argmax(before[::-1])) if before.any() else 0
    after = short[hi + 1 :]
    hi = hi + int(np.argmax(after)) if after.any() else n - 1
    return 1 + bisect_right(bearing_edges, (float(angles[lo]) + float(angles[hi])) / 2)


def tag_features(
    room: str | None,
    reads: Iterable[Mapping[str, Any]],
    room_tags: Sequence[str],
    fixed_tags: Sequence[str],
    object_edges: Sequence[float],
    strengths: Iterable[float] | None = None,
    aim_edges: Sequence[float] = (),
    aims: Sequence[float | None] | None = None,
) -> tuple[int, ...]:
    """The RFID features: the room (1 + index in ``room_tags`` of the last room tag read,
    0 before any; only with ``room_tags``); with ``aim_edges``, the *object bearing*: the
    bearing bin (``1 + bin``) of the strongest object tag of the latest remembered read
    that gave one a bearing (:func:`read_aim`; 0: none); and the strength bin of the
    strongest object tag (any tag neither a room nor a fixed tag) in the remembered reads
    (0: none; only with ``object_edges``), last, where a controller looks for it.
    ``strengths`` and ``aims``, when given, are the reads' :func:`read_strength` and
    :func:`read_aim` already taken (a sampler takes each once, when the read comes)."""
    out: list[int] = []
    reads = reads if isinstance(reads, Sequence) else list(reads)
    known: set[str] | None = None  # (made only when a read's tags must be sorted here)
    if room_tags:
        out.append(0 if room is None or room not in room_tags else 1 + room_tags.index(room))
    if aim_edges:
        if aims is None:
            known = set(room_tags) | set(fixed_tags)
            aims = [read_aim(msg, known) for msg in reads]
        latest = next((a for a in reversed(aims) if a is not None), None)
        out.append(0 if latest is None else 1 + bisect_right(aim_edges, latest))
    if object_edges:
        if strengths is None:
            known = known if known is not None else set(room_tags) | set(fixed_tags)
            strengths = [read_strength(msg, known) for msg in reads]
        strongest = 0.0
        for value in strengths:  # (each is >= 0.0 and no NaN: the maximum of all the reads' tags)
            strongest = max(strongest, value)
        out.append(0 if strongest <= 0 else 1 + bisect_right(object_edges, strongest))
    return tuple(out)


def read_aim(msg: Mapping[str, Any], known: Container[str]) -> float | None:
    """The bearing (radians, positive to the left) of the strongest object tag (one not
    ``known``) of one /rfid read that has a bearing (an antenna array's, docs/model.md §8);
    None when the read gives none (a missing strength counts 1.0, as in :func:`read_strength`)."""
    tags, strength, bearing = msg.get("tags"), msg.get("strength"), msg.get("bearing")
    if not isinstance(tags, list) or not isinstance(bearing, list):
        return None
    best: tuple[float, float] | None = None
    for k, tag in enumerate(tags):
        if tag in known or k >= len(bearing):
            continue
        aim = number(bearing[k], math.nan)
        if not math.isfinite(aim):
            continue
        value = number(strength[k], 1.0) if isinstance(strength, list) and k < len(strength) else 1.0
        if best is None or value > best[0]:
            best = (value, aim)
    return None if best is None else best[1]


def read_strength(msg: Mapping[str, Any], known: Container[str]) -> float:
    """The strength of the strongest object tag (one not ``known``) of one /rfid read; 0.0
    when there is none (a missing or bad strength counts 1.0, a NaN one nothing)."""
    tags, strength = msg.get("tags"), msg.get("strength")
    strongest = 0.0
    if not isinstance(tags, list):
        return strongest
    for k, tag in enumerate(tags):
        if tag in known:
            continue
        value = number(strength[k], 1.0) if isinstance(strength, list) and k < len(strength) else 1.0
        strongest = max(strongest, value)
    return strongest


def mask_block(rs: np.ndarray, mask: Mapping[int, float]) -> None:
    """Set the held object's beams of every row of ``rs`` to NaN, as :func:`beams` does for
    one scan: the beams of ``mask`` whose range moved at most ``HELD_TOLERANCE``."""
    n = rs.shape[1]
    index = np.fromiter(mask.keys(), dtype=np.int64, count=len(mask))
    held = np.fromiter(mask.values(), dtype=np.float64, count=len(mask))
    inside = index < n
    index, held = index[inside], held[inside]
    beams_held = rs[:, index]
    rs[:, index] = np.where(np.abs(beams_held - held) <= HELD_TOLERANCE, np.nan, beams_held)


def block_features(
    rs: np.ndarray,
    angles: np.ndarray,
    far: float,
    front: tuple[Sequence[float], float] | None,
    nearest: tuple[Sequence[float], float, Sequence[float]] | None,
    gap: tuple[Sequence[float], float, int, float] | None,
    clean: bool = True,
) -> list[tuple[int, ...]]:
    """The laser features of a block of scans of one geometry: row ``i`` of ``rs`` (clamped
    ranges, ``far`` finite; the held object's beams NaN unless ``clean``) gives exactly
    what :func:`front_clearance`, :func:`nearest_return` and :func:`largest_gap` give for
    it. ``front`` is (edges, width), ``nearest`` (bearing edges, width, range edges),
    ``gap`` (bearing edges, gap_min, window, fraction); None leaves a feature out.

    One array operation per step for the whole block, instead of a dozen numpy calls per
    scan (numpy's per-call overhead on a 360-beam scan was most of the coding's time,
    docs/performance.md)."""
    k = len(rs)
    columns: list[list[int]] = []
    if front is not None:
        edges, width = front
        ahead = within(angles, width)
        if ahead.any():
            nearest_ahead: np.ndarray = np.fmin.reduce(rs[:, ahead], axis=1)  # (fmin skips NaN; all NaN: NaN)
            if not clean:
                nearest_ahead[np.isnan(nearest_ahead)] = far
        else:
            nearest_ahead = np.full(k, far)
        columns.append(np.searchsorted(np.asarray(edges, dtype=np.float64), nearest_ahead, side="right").tolist())
    if nearest is not None:
        columns += _block_nearest(rs, angles, far, *nearest, clean)
    if gap is not None:
        columns.append(_block_gaps(rs, angles, *gap, clean))
    return list(zip(*columns))


def _block_nearest(
    rs: np.ndarray,
    angles: np.ndarray,
    far: float,
    bearing_edges: Sequence[float],
    width: float,
    range_edges: Sequence[float],
    clean: bool,
) -> list[list[int]]:
    """:func:`nearest_return` of every row: the first nearest beam within the width (NaN,
    the held object's, never is one)."""
    k = len(rs)
    eligible = within_index(angles, width)
    if len(eligible):
        ranges = rs[:, eligible]
        if not clean:
            ranges = np.where(np.isnan(ranges), math.inf, ranges)
        first = np.argmin(ranges, axis=1)
        at, best = eligible[first], ranges[np.arange(k), first]
        bins = 1 + np.searchsorted(np.asarray(bearing_edges, dtype=np.float64), angles[at], side="right")
        columns = [np.where(best >= far, 0, bins).tolist()]  # (no beam seen: inf >= far, 0)
    else:
        best = np.full(k, math.inf)
        columns = [[0] * k]
    if range_edges:
        columns.append(np.searchsorted(np.asarray(range_edges, dtype=np.float64), best, side="right").tolist())
    return columns


def _block_gaps(
    rs: np.ndarray,
    angles: np.ndarray,
    bearing_edges: Sequence[float],
    gap_min: float,
    window: int,
    fraction: float,
    clean: bool = True,
) -> list[int]:
    """:func:`largest_gap` of every row of ``rs``: the sliding minima by doubling along the
    rows, the first deepest usable window of each (with its known beams' span), and its
    opening widened to the nearest short beam on either side."""
    k, n = rs.shape
    w = max(1, min(window, n))
    col = np.arange(n)
    if clean:
        depths = _block_sliding_min(rs, w)
    else:
        known = rs == rs
        seen = np.zeros((k, n + 1), dtype=np.int64)
        np.cumsum(known, axis=1, out=seen[:, 1:])
        usable = 3 * (seen[:, w:] - seen[:, :-w]) >= w
        depths = np.where(usable, _block_sliding_min(np.where(known, rs, math.inf), w), -math.inf)
    start = np.argmax(depths, axis=1)
    best = depths[np.arange(k), start]
    if clean:
        lo, hi = start, start + (w - 1)
    else:
        inside = known & (col >= start[:, None]) & (col < (start + w)[:, None])
        lo = np.minimum(np.where(inside, col, n).min(axis=1), n - 1)  # (no known beam: no gap, clipped)
        hi = np.where(inside, col, -1).max(axis=1)
    with np.errstate(invalid="ignore"):  # (-inf depth, no usable window: no gap either way)
        short = ~(rs >= np.maximum(gap_min, fraction * best)[:, None])
    left = np.where(short & (col < lo[:, None]), col, -1).max(axis=1) + 1
    right = np.where(short & (col > hi[:, None]), col, n).min(axis=1) - 1
    with np.errstate(over="ignore"):  # (huge bearings: inf, as Python's float sum gives)
        middle = (angles[left] + angles[right]) / 2
    bins = 1 + np.searchsorted(np.asarray(bearing_edges, dtype=np.float64), middle, side="right")
    out: list[int] = np.where(best < gap_min, 0, bins).tolist()
    return out


def _block_sliding_min(values: np.ndarray, w: int) -> np.ndarray:
    """:func:`sliding_min` along each row."""
    m, p = values, 1
    while 2 * p <= w:
        m = np.minimum(m[:, :-p], m[:, p:])
        p *= 2
    count = values.shape[1] - w + 1
    out: np.ndarray = np.minimum(m[:, :count], m[:, w - p : w - p + count])
    return out
