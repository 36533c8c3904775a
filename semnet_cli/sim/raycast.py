"""Ray casting for the simulated laser: the nearest hit along many rays, vectorised.

A scan casts one ray per beam (181 in the demo world) against every wall, furniture and box
segment and every ball's disc, ten times a simulated second; doing it as two array
operations instead of a Python loop over beams is what keeps the simulator fast
(docs/simulator.md, "laser").
"""

from __future__ import annotations

import numpy as np


def cast_rays(
    origin: tuple[float, float],
    angles: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray,
    range_max: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Distances along rays from ``origin`` at world ``angles`` to the nearest hit.

    ``segments`` is (M, 4) [xa, ya, xb, yb], ``circles`` (K, 3) [x, y, r]. Returns the
    ranges (range_max where nothing is hit within range) and, per ray, the index of what was
    hit: 0..M-1 a segment, M..M+K-1 a circle, -1 nothing. Fully vectorised: one (N, M) and
    one (N, K) array operation, no Python loop over beams.
    """
    ox, oy = origin
    dx = np.cos(angles)[:, None]
    dy = np.sin(angles)[:, None]
    n = angles.shape[0]
    best = np.full(n, np.inf)
    which = np.full(n, -1, dtype=np.int64)
    if segments.shape[0]:
        ax, ay = segments[None, :, 0], segments[None, :, 1]
        ex, ey = segments[None, :, 2] - ax, segments[None, :, 3] - ay
        wx, wy = ax - ox, ay - oy
        denom = dx * ey - dy * ex  # cross(d, e)
        ok = np.abs(denom) > 1e-12
        safe = np.where(ok, denom, 1.0)
        t = (wx * ey - wy * ex) / safe  # cross(w, e) / cross(d, e)
        u = (wx * dy - wy * dx) / safe  # cross(w, d) / cross(d, e)
        hit = ok & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
        t = np.where(hit, t, np.inf)
        idx = np.argmin(t, axis=1)
        tmin = t[np.arange(n), idx]
        better = tmin < best
        best = np.where(better, tmin, best)
        which = np.where(better, idx, which)
    if circles.shape[0]:
        cx, cy, r = circles[None, :, 0], circles[None, :, 1], circles[None, :, 2]
        fx, fy = ox - cx, oy - cy
        b = dx * fx + dy * fy
        c = fx * fx + fy * fy - r * r
        disc = b * b - c
        root = np.sqrt(np.where(disc >= 0, disc, 0.0))
        t_near = -b - root
        t_far = -b + root
        t = np.where(t_near >= 0, t_near, t_far)  # origin inside a disc: its exit point
        t = np.where((disc >= 0) & (t >= 0), t, np.inf)
        idx = np.argmin(t, axis=1)
        tmin = t[np.arange(n), idx]
        better = tmin < best
        best = np.where(better, tmin, best)
        which = np.where(better, segments.shape[0] + idx, which)
    miss = best > range_max
    return np.where(miss, range_max, best), np.where(miss, -1, which)
