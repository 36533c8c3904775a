"""The robot's sensors: what the laser and the RFID reader measure, and the messages they give.

- the laser scanner is ray-cast (:func:`semnet_cli.sim.raycast.cast_rays`) against walls,
  furniture outlines, boxes (squares) and balls (discs), with Gaussian range noise; a return
  carries the intensity of what it hit (:data:`INTENSITY`), 0 when nothing is in range;
- the RFID reader reads point tags within ``range``, each missed independently with
  ``miss_probability``; strength is 1 near the antenna and falls linearly to
  ``min_strength`` at the edge of the range; room tags are area tags
  (:mod:`semnet_cli.sim.world`); a reader with ``bearing_noise`` (an antenna array) also
  gives each point tag's bearing from the antenna, relative to the heading (``null`` for
  an area tag, which has none);
- the pose is ground truth, for plots and checks.

Each reading becomes a raw-log message exactly as docs/model.md §8 gives it (``/scan``,
``/rfid``, ``/pose``; docs/simulator.md, "The log"). The sensor models take their random
stream from the caller, so that a seeded simulation is reproducible.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.topics import POSE_TOPIC, RFID_TOPIC, SCAN_TOPIC
from semnet_cli.sim.foxglove import FOXGLOVE_SCAN_TOPIC, laser_scan_message
from semnet_cli.sim.geometry import wrap_angle
from semnet_cli.sim.raycast import cast_rays
from semnet_cli.sim.world import LaserSpec, World

#: The largest bearing a read gives, rounded to 3 places (pi rounds to 3.142, beyond pi).
BEARING_LIMIT = 3.141
#: Codes of the surfaces a laser beam can hit.
WALL, FURNITURE, OBJECT = 0, 1, 2
#: Laser return intensity by surface code (a beam with no return within range_max has 0).
INTENSITY = np.array([1.0, 2.0, 3.0])


@dataclass(frozen=True)
class Pose:
    """The robot's ground-truth pose and the room it is in."""

    x: float
    y: float
    theta: float
    room: str | None

    def to_msg(self) -> dict[str, Any]:
        msg: dict[str, Any] = {"x": round(self.x, 4), "y": round(self.y, 4), "theta": round(self.theta, 4)}
        if self.room is not None:
            msg["room"] = self.room
        return msg


@dataclass(frozen=True)
class ScanReading:
    """One laser scan, taken at ``t_ns`` from ``pose``."""

    t_ns: int
    pose: Pose
    ranges: np.ndarray
    intensities: np.ndarray
    angle_min: float
    angle_increment: float
    range_max: float

    def to_msg(self) -> dict[str, Any]:
        """docs/model.md §8's ``/scan`` message."""
        return {
            "ranges": [round(float(v), 3) for v in self.ranges],
            "angle_min": round(self.angle_min, 6),
            "angle_increment": round(self.angle_increment, 6),
            "range_max": self.range_max,
        }

    def to_foxglove(self) -> dict[str, Any]:
        """The same scan as a ``foxglove.LaserScan`` placed at the robot's pose in the world frame."""
        return laser_scan_message(
            self.t_ns,
            (self.pose.x, self.pose.y, self.pose.theta),
            self.ranges,
            self.intensities,
            self.angle_min,
            self.angle_increment,
        )


@dataclass(frozen=True)
class RfidReading:
    """One reader scan: the tags read (sorted), their strengths and, from a reader with an
    antenna array, their bearings (None for an area tag; ``bearing`` None: a plain reader)."""

    t_ns: int
    tags: tuple[str, ...]
    strength: tuple[float, ...]
    bearing: tuple[float | None, ...] | None = None

    def to_msg(self) -> dict[str, Any]:
        msg: dict[str, Any] = {"tags": list(self.tags), "strength": list(self.strength)}
        if self.bearing is not None:
            msg["bearing"] = list(self.bearing)
        return msg


@dataclass
class Observation:
    """What the robot's sensors produced during one control period (or at reset)."""

    t_ns: int
    pose: Pose
    scans: list[ScanReading]
    rfid: list[RfidReading]
    gripper: str
    holding: str | None

    @property
    def t(self) -> float:
        return self.t_ns / NS_PER_S

    def messages(self, foxglove: bool = True) -> list[tuple[str, int, dict[str, Any]]]:
        """The raw-log messages (topic, t_ns, body) of this period, in time order."""
        out: list[tuple[str, int, dict[str, Any]]] = []
        for r in self.rfid:
            out.append((RFID_TOPIC, r.t_ns, r.to_msg()))
        for s in self.scans:
            out.append((SCAN_TOPIC, s.t_ns, s.to_msg()))
            if foxglove:
                out.append((FOXGLOVE_SCAN_TOPIC, s.t_ns, s.to_foxglove()))
        out.append((POSE_TOPIC, self.t_ns, self.pose.to_msg()))
        out.sort(key=lambda m: m[1])
        return out


def scan_laser(
    laser: LaserSpec,
    t_ns: int,
    pose: Pose,
    segments: np.ndarray,
    surfaces: np.ndarray,
    circles: np.ndarray,
    rng: np.random.Generator,
) -> ScanReading:
    """One scan from ``pose``: the beams cast against ``segments`` (M, 4), whose surface codes
    (:data:`WALL`, :data:`FURNITURE`, :data:`OBJECT`) are ``surfaces`` (M,), and against the
    discs ``circles`` (K, 3) [x, y, r] (objects); noisy ranges drawn from ``rng``."""
    angles = laser.angle_min + laser.angle_increment * np.arange(laser.beams)
    ranges, which = cast_rays((pose.x, pose.y), pose.theta + angles, segments, circles, laser.range_max)
    hit = which >= 0
    if laser.noise > 0:
        ranges = np.where(hit, ranges + laser.noise * rng.standard_normal(ranges.shape), ranges)
    ranges = np.clip(ranges, 0.0, laser.range_max)
    surface = np.where(
        which < len(segments),
        surfaces[np.clip(which, 0, max(len(segments) - 1, 0))] if len(segments) else OBJECT,
        OBJECT,
    )
    intensities = np.where(hit, INTENSITY[surface], 0.0)
    return ScanReading(t_ns, pose, ranges, intensities, laser.angle_min, laser.angle_increment, laser.range_max)


def read_rfid(
    world: World,
    t_ns: int,
    x: float,
    y: float,
    objects: Iterable[tuple[str, float, float]],
    rng: np.random.Generator,
    theta: float = 0.0,
    bearing_rng: np.random.Generator | None = None,
) -> RfidReading:
    """One read of the reader at (x, y), heading ``theta``: the area tag of the room it is in,
    and the point tags of the furniture and of the ``objects`` (tag, x, y) within range, each
    missed with the reader's ``miss_probability`` (one draw from ``rng`` per tag in range, in
    that order). A reader with ``bearing_noise`` > 0 draws each read point tag's bearing
    error from ``bearing_rng`` (default: ``rng``), so that giving bearings changes no read."""
    noise_rng = rng if bearing_rng is None else bearing_rng
    rfid = world.rfid
    candidates: list[tuple[str, float, float | None]] = []
    room = world.room_at(x, y)
    for r in world.rooms.values():
        if r.id == room:
            candidates.append((r.tag, 0.0, None))
    for f in world.furniture.values():
        fx, fy = f.tag_at
        candidates.append((f.tag, math.hypot(fx - x, fy - y), math.atan2(fy - y, fx - x) - theta))
    for tag, ox, oy in objects:
        candidates.append((tag, math.hypot(ox - x, oy - y), math.atan2(oy - y, ox - x) - theta))
    read: list[tuple[str, float, float | None]] = []
    for tag, d, bearing in candidates:
        if d > rfid.range:
            continue
        if float(rng.random()) < rfid.miss_probability:
            continue
        if bearing is not None and rfid.bearing_noise:
            bearing += rfid.bearing_noise * float(noise_rng.standard_normal())
        aim = None if bearing is None else max(-BEARING_LIMIT, min(BEARING_LIMIT, round(wrap_angle(bearing), 3)))
        read.append((tag, round(rfid.strength(d), 3), aim))
    read.sort()
    bearings = tuple(b for _, _, b in read) if rfid.bearing_noise is not None else None
    return RfidReading(t_ns, tuple(t for t, _, _ in read), tuple(s for _, s, _ in read), bearings)
