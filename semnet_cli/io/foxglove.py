"""Foxglove's laser scan: the ``foxglove.LaserScan`` JSON schema, its topic, and the message
of a scan read from a bag.

Foxglove draws a ``foxglove.LaserScan`` channel as a laser scan in its 3D panel; semnet's
logs keep that channel under this schema wherever it comes from (docs/model.md §8): the
simulator's scans placed at the robot's pose in the world frame (``semnet_cli/sim/foxglove.py``)
and, for a scan read from a bag, the scan in its own frame (the bag's ``header.frame_id``,
placed by the robot's transforms).
"""

from __future__ import annotations

from typing import Any

from semnet_cli.io.messages import NS_PER_S

FOXGLOVE_SCAN_TOPIC = "/scan/foxglove"
FOXGLOVE_LASER_SCAN_SCHEMA: dict[str, Any] = {
    "title": "foxglove.LaserScan",
    "description": "A single scan from a planar laser range-finder",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "title": "time",
            "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
            },
        },
        "frame_id": {"type": "string"},
        "pose": {
            "type": "object",
            "title": "foxglove.Pose",
            "properties": {
                "position": {
                    "type": "object",
                    "title": "foxglove.Vector3",
                    "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
                },
                "orientation": {
                    "type": "object",
                    "title": "foxglove.Quaternion",
                    "properties": {
                        "x": {"type": "number"},
                        "y": {"type": "number"},
                        "z": {"type": "number"},
                        "w": {"type": "number"},
                    },
                },
            },
        },
        "start_angle": {"type": "number"},
        "end_angle": {"type": "number"},
        "ranges": {"type": "array", "items": {"type": "number"}},
        "intensities": {"type": "array", "items": {"type": "number"}},
    },
}


FOXGLOVE_LASER_SCAN = "foxglove.LaserScan"


def bag_scan_message(t_ns: int, frame_id: str, scan: dict[str, Any]) -> dict[str, Any]:
    """A normalised /scan (docs/model.md §8) as a ``foxglove.LaserScan`` in the laser's own
    frame: its pose the identity, its beams as read (``null`` for no return, which Foxglove
    does not draw)."""
    ranges = scan.get("ranges", [])
    start = scan.get("angle_min")
    step = scan.get("angle_increment")
    start = start if isinstance(start, float) else 0.0
    step = step if isinstance(step, float) else 0.0
    return {
        "timestamp": {"sec": t_ns // NS_PER_S, "nsec": t_ns % NS_PER_S},
        "frame_id": frame_id,
        "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "start_angle": start,
        "end_angle": round(start + step * max(0, len(ranges) - 1), 6),
        "ranges": ranges,
        "intensities": [],
    }
