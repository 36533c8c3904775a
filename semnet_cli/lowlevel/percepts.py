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
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from semnet_cli.lowlevel.fields import number, ranges_and_max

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
) -> tuple[list[float], list[float], float]:
    """The scan's ranges (a missing or out-of-range return as ``range_max``, a beam of the
    held object as NaN), each beam's bearing, and ``range_max``."""
    ranges, far = ranges_and_max(scan)
    a0 = number(scan.get("angle_min"), 0.0)
    inc = number(scan.get("angle_increment"), 0.0)
    rs: list[float] = []
    angles: list[float] = []
    for i, r in enumerate(ranges):
        r = number(r, far)
        if not (0 < r < far):
            r = far
        angle = a0 + i * inc
        if holding and mask is not None and i in mask and abs(r - mask[i]) <= HELD_TOLERANCE:
            r = math.nan  # the held object: no information
        rs.append(r)
        angles.append(angle)
    return rs, angles, far


def front_clearance(
    rs: Sequence[float], angles: Sequence[float], far: float, edges: Sequence[float], width: float
) -> int:
    """The bin of the nearest return within +-``width`` of the heading."""
    front = min((r for r, a in zip(rs, angles) if abs(a) <= width and r == r), default=far)
    return bisect_right(edges, front)


def nearest_return(
    rs: Sequence[float],
    angles: Sequence[float],
    far: float,
    bearing_edges: Sequence[float],
    width: float,
    range_edges: Sequence[float],
) -> list[int]:
    """The bearing bin of the nearest return within +-``width`` (0: none), then, when
    ``range_edges`` are given, the bin of its range."""
    best, where = math.inf, None
    for r, a in zip(rs, angles):
        if r == r and abs(a) <= width and r < best:
            best, where = r, a
    out = [0 if where is None or best >= far else 1 + bisect_right(bearing_edges, where)]
    if range_edges:
        out.append(bisect_right(range_edges, best))
    return out


def largest_gap(
    rs: Sequence[float],
    angles: Sequence[float],
    bearing_edges: Sequence[float],
    gap_min: float,
    window_beams: int,
    fraction: float,
) -> int:
    """The bearing bin of the largest far gap (0: none reaches ``gap_min``): the window of
    ``window_beams`` beams whose nearest return is farthest, widened to the whole opening
    around it (the beams reaching ``fraction`` of its depth, and ``gap_min``)."""
    w = max(1, min(window_beams, len(rs)))
    best, where, where_i = -1.0, None, 0
    for i in range(len(rs) - w + 1):
        window = [r for r in rs[i : i + w] if r == r]  # the held object's beams tell nothing
        if 3 * len(window) < w:
            continue
        depth = min(window)
        if depth > best:
            best, where_i = depth, i
            where = 0.0
    if where is not None and best >= gap_min:  # widen it to the whole opening around that window
        edge = max(gap_min, fraction * best)
        inside = [k for k in range(where_i, where_i + w) if rs[k] == rs[k]]
        lo, hi = inside[0], inside[-1]
        while lo > 0 and rs[lo - 1] >= edge:  # (a held object's beam, NaN, ends it too)
            lo -= 1
        while hi < len(rs) - 1 and rs[hi + 1] >= edge:
            hi += 1
        where = (angles[lo] + angles[hi]) / 2
    return 0 if where is None or best < gap_min else 1 + bisect_right(bearing_edges, where)


def tag_features(
    room: str | None,
    reads: Iterable[Mapping[str, Any]],
    room_tags: Sequence[str],
    fixed_tags: Sequence[str],
    object_edges: Sequence[float],
) -> tuple[int, ...]:
    """The RFID features: the room (1 + index in ``room_tags`` of the last room tag read,
    0 before any; only with ``room_tags``) and the strength bin of the strongest object tag
    (any tag neither a room nor a fixed tag) in the remembered reads (0: none; only with
    ``object_edges``)."""
    out: list[int] = []
    if room_tags:
        out.append(0 if room is None or room not in room_tags else 1 + room_tags.index(room))
    if object_edges:
        strongest = 0.0
        known = set(room_tags) | set(fixed_tags)
        for msg in reads:
            tags, strength = msg.get("tags"), msg.get("strength")
            if not isinstance(tags, list):
                continue
            for k, tag in enumerate(tags):
                if tag in known:
                    continue
                value = number(strength[k], 1.0) if isinstance(strength, list) and k < len(strength) else 1.0
                strongest = max(strongest, value)
        out.append(0 if strongest <= 0 else 1 + bisect_right(object_edges, strongest))
    return tuple(out)
