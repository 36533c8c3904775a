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
