"""Plane geometry of the simulated apartment: rectangles, point-to-segment distances, angles.

Every shape of the world (docs/simulator.md) is an axis-aligned rectangle or a disc, and
every outline a list of segments ``[x_a, y_a, x_b, y_b]``; the world model, the world-file
checks, the collisions and the sensors all measure with the functions here, so that they
agree on what "touching" and "inside" mean (within :data:`EPS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Coordinates closer than this (metres) are the same: shared walls, touching rectangles.
EPS = 1e-9


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle [x0, x1] x [y0, y1] in metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def center(self) -> tuple[float, float]:
        return ((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) lies inside the rectangle shrunk by ``margin`` on every side."""
        return self.x0 + margin <= x <= self.x1 - margin and self.y0 + margin <= y <= self.y1 - margin

    def overlaps(self, other: Rect) -> bool:
        """Whether the interiors intersect (touching edges do not count)."""
        return (
            self.x0 < other.x1 - EPS
            and other.x0 < self.x1 - EPS
            and self.y0 < other.y1 - EPS
            and other.y0 < self.y1 - EPS
        )

    def distance(self, x: float, y: float) -> float:
        """Euclidean distance from (x, y) to the rectangle (0 inside)."""
        dx = max(self.x0 - x, 0.0, x - self.x1)
        dy = max(self.y0 - y, 0.0, y - self.y1)
        return math.hypot(dx, dy)

    def edge_distance(self, x: float, y: float) -> float:
        """Distance from a point inside the rectangle to its nearest edge (0 outside)."""
        if not self.contains(x, y):
            return 0.0
        return min(x - self.x0, self.x1 - x, y - self.y0, self.y1 - y)

    def edges(self) -> np.ndarray:
        """The four edges as a (4, 4) array of segments [x_a, y_a, x_b, y_b]."""
        return np.array(
            [
                [self.x0, self.y0, self.x1, self.y0],
                [self.x1, self.y0, self.x1, self.y1],
                [self.x1, self.y1, self.x0, self.y1],
                [self.x0, self.y1, self.x0, self.y0],
            ],
            dtype=float,
        )


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances (P, S) from each point (P, 2) to each segment (S, 4), vectorised."""
    a = segments[None, :, 0:2]
    b = segments[None, :, 2:4]
    p = points[:, None, :]
    ab = b - a
    denom = np.einsum("psk,psk->ps", ab, ab)
    denom = np.where(denom > 0, denom, 1.0)
    t = np.clip(np.einsum("psk,psk->ps", p - a, ab) / denom, 0.0, 1.0)
    closest = a + t[..., None] * ab
    distances: np.ndarray = np.linalg.norm(p - closest, axis=-1)
    return distances


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def nearest_on_segments(x: float, y: float, segments: np.ndarray) -> tuple[float, float, float]:
    """The point of the segments (S, 4) nearest (x, y) and its distance (inf with no segment)."""
    if not len(segments):
        return (x, y, math.inf)
    a, b = segments[:, 0:2], segments[:, 2:4]
    ab = b - a
    denom = np.einsum("sk,sk->s", ab, ab)
    t = np.clip(np.einsum("sk,sk->s", np.array([x, y]) - a, ab) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    closest = a + t[:, None] * ab
    distances = np.hypot(closest[:, 0] - x, closest[:, 1] - y)
    k = int(np.argmin(distances))
    return (float(closest[k, 0]), float(closest[k, 1]), float(distances[k]))
