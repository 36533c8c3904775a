"""Generators for the benchmarks: a large random ontology and long raw logs."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S


def large_ontology_yaml(
    path: Path, nodes: int = 100_000, links: int = 500_000, tags: int = 1_000, seed: int = 0
) -> Path:
    """A random connected ontology: a random tree plus random extra links, written as YAML.

    Written by hand (one short line per node and link) because a generic dumper takes
    minutes on half a million links; the file is ordinary semnet YAML.
    """
    rng = np.random.default_rng(seed)
    parent = (rng.random(nodes - 1) * np.arange(1, nodes)).astype(np.int64)  # node i+1 links to a lower node
    extra = links - (nodes - 1)
    a = rng.integers(0, nodes, size=extra * 2)
    b = rng.integers(0, nodes, size=extra * 2)
    pairs = set(zip(np.arange(1, nodes).tolist(), parent.tolist()))
    pairs = {(max(x, y), min(x, y)) for x, y in pairs}
    for x, y in zip(a.tolist(), b.tolist()):
        if len(pairs) >= links:
            break
        if x != y:
            pairs.add((max(x, y), min(x, y)))
    lines = ["semnet: 1", "name: generated", "defaults: {energy: 4}", "nodes:"]
    lines += [f"  n{i}: {{}}" for i in range(nodes)]
    lines.append("links:")
    lines += [f"  - [n{x}, n{y}, related-to]" for x, y in sorted(pairs)]
    lines.append("tags:")
    lines += [f'  "T{t}": [n{int(n)}]' for t, n in enumerate(rng.choice(nodes, size=tags, replace=False))]
    path.write_text("\n".join(lines) + "\n")
    return path


APARTMENT_TAGS = [
    "E200-1001",
    "E200-1002",
    "E200-1003",
    "E200-1004",
    "E200-2001",
    "E200-2002",
    "E200-2003",
    "E200-2004",
    "E200-2005",
    "E200-0001",
    "E200-0002",
]


def long_raw_log(path: Path, samples: int, rate_hz: float = 10.0, seed: int = 0) -> Path:
    """A raw log with one RFID scan per sample period: a room tag that changes every 30 s,
    furniture and objects coming and going, as a robot touring an apartment would see."""
    rng = np.random.default_rng(seed)
    period = round(NS_PER_S / rate_hz)
    with LogWriter(path) as log:
        for k in range(samples):
            room = APARTMENT_TAGS[(k // 300) % 4]
            seen = [room] + [t for t in APARTMENT_TAGS[4:] if rng.random() < 0.3]
            log.write("/rfid", k * period, {"tags": seen})
    return path


ACTIONS = ["forward", "forward_left", "forward_right", "left", "right", "stop", "backward"]
ROOM_TAGS, FURNITURE_TAGS, OBJECT_TAGS = APARTMENT_TAGS[:4], APARTMENT_TAGS[4:9], APARTMENT_TAGS[9:]
TOUR_TICKS = 1200  #: one tour of the apartment: 120 s at 10 Hz, in 40 legs of 3 s


def robot_raw_log(path: Path, messages: int, seed: int = 0, objects: float = 0.0, beams: int = 360) -> Path:
    """A raw log at a real robot's rates: ``/scan`` (``beams`` beams), ``/cmd`` and ``/pose``
    at 10 Hz, ``/rfid`` at 5 Hz with varying strengths; ``messages`` messages in all.

    The robot tours the apartment again and again (one tour is :data:`TOUR_TICKS` ticks,
    its legs' commands drawn once per ``seed``), as a robot's history does; the scan is the
    walls seen from its pose, with noise and some returns missing (0, or beyond
    ``range_max``); the gripper is closed on part of the tour (so the held-object mask is
    exercised). ``objects`` is how often an object's tag is among the RFID reads (0 for a
    history, larger for a demonstration).
    """
    rng = np.random.default_rng(seed)
    legs = [ACTIONS[int(i)] for i in rng.integers(len(ACTIONS), size=TOUR_TICKS // 30)]
    period = NS_PER_S // 10
    angles = -np.pi + (2 * np.pi / beams) * np.arange(beams)
    written = 0
    with LogWriter(path) as log:
        k = 0
        while written < messages:
            t, phase = k * period, k % TOUR_TICKS
            action = legs[phase // 30]
            gripper = "closed" if TOUR_TICKS // 3 <= phase < TOUR_TICKS // 2 else "open"
            theta = 2 * np.pi * phase / TOUR_TICKS
            x, y = 3 * np.cos(theta), 2 * np.sin(theta)
            walls = 1.0 + 3.0 * np.abs(np.sin(angles * 2 + theta)) + 0.5 * np.cos(angles * 5 + x)
            ranges = np.round(walls + 0.01 * rng.standard_normal(beams), 3)
            if gripper == "closed":
                ranges[np.abs(angles) < 0.3] = 0.25
            ranges[rng.random(beams) < 0.02] = 0.0
            ranges[rng.random(beams) < 0.02] = 9.5
            scan = {
                "angle_min": -np.pi,
                "angle_increment": 2 * np.pi / beams,
                "range_max": 8.0,
                "ranges": ranges.tolist(),
            }
            batch = [
                ("/scan", t, scan),
                ("/cmd", t + 1_000_000, {"action": action, "gripper": gripper, "linear": 0.3, "angular": 0.0}),
                ("/pose", t + 2_000_000, {"x": round(x, 4), "y": round(y, 4), "theta": round(theta, 4)}),
            ]
            if k % 2 == 0:
                tags = [ROOM_TAGS[(phase * 4) // TOUR_TICKS]] + [f for f in FURNITURE_TAGS if rng.random() < 0.3]
                if rng.random() < objects:
                    tags.append(OBJECT_TAGS[int(rng.integers(len(OBJECT_TAGS)))])
                strength = [round(float(v), 1) for v in 0.4 + 0.6 * rng.random(len(tags))]
                batch.append(("/rfid", t + 3_000_000, {"tags": tags, "strength": strength}))
            for topic, t_ns, msg in batch[: messages - written]:
                log.write(topic, t_ns, msg)
            written += min(len(batch), messages - written)
            k += 1
    return path
