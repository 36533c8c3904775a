"""Foxglove's view of the simulated laser: the ``foxglove.LaserScan`` message of a scan.

Besides the raw ``/scan`` of docs/model.md §8, simulated logs carry every scan on
:data:`FOXGLOVE_SCAN_TOPIC` as a ``foxglove.LaserScan`` placed at the robot's pose in the
world frame, so that Foxglove's 3D panel draws the scans in the apartment without a
transform tree (docs/simulator.md, "The log"). The schema and topic are io's
(:mod:`semnet_cli.io.foxglove`): semnet's logs keep that channel whatever wrote it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from semnet_cli.io.foxglove import FOXGLOVE_LASER_SCAN_SCHEMA, FOXGLOVE_SCAN_TOPIC
from semnet_cli.io.messages import NS_PER_S

__all__ = ["FOXGLOVE_LASER_SCAN_SCHEMA", "FOXGLOVE_SCAN_TOPIC", "FRAME_ID", "laser_scan_message"]

#: The frame every scan is placed in: the world's (the scan's pose is the robot's).
FRAME_ID = "world"


def laser_scan_message(
    t_ns: int,
    pose: tuple[float, float, float],
    ranges: np.ndarray,
    intensities: np.ndarray,
    angle_min: float,
    angle_increment: float,
) -> dict[str, Any]:
    """A scan taken at ``t_ns`` from ``pose`` (x, y, theta) as a ``foxglove.LaserScan`` message."""
    x, y, theta = pose
    half = theta / 2.0
    n = len(ranges)
    return {
        "timestamp": {"sec": t_ns // NS_PER_S, "nsec": t_ns % NS_PER_S},
        "frame_id": FRAME_ID,
        "pose": {
            "position": {"x": round(x, 4), "y": round(y, 4), "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": round(math.sin(half), 6), "w": round(math.cos(half), 6)},
        },
        "start_angle": round(angle_min, 6),
        "end_angle": round(angle_min + angle_increment * (n - 1), 6),
        "ranges": [round(float(v), 3) for v in ranges],
        "intensities": [float(v) for v in intensities],
    }
