"""Perception (docs/model.md §4): from RFID reads to the sources of each sample.

Time advances in samples at ``rate`` Hz, on the grid of :mod:`semnet_cli.io.sampling`.
A tag read maps, through the tag
database, to nodes; a node stays a source while it was read in this sample's window or its
last read lies at most ``decay_delay`` seconds before the sample, so one missed read does
not switch it off. A source's stimulus is the largest strength among its reads in the
latest window in which it was read (1 when the reader gives no strength).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.errors import LogFormatError
from semnet_cli.io.messages import NS_PER_S, LogMessage, bearing_problem, rfid_problem
from semnet_cli.io.sampling import Sample
from semnet_cli.io.topics import RFID_TOPIC


@dataclass
class UnknownTags:
    """Tags read that the tag database does not know, with how often (reported once, at the end)."""

    counts: Counter[str] = field(default_factory=Counter)

    def warning(self, source: str) -> str | None:
        if not self.counts:
            return None
        total = sum(self.counts.values())
        listed = ", ".join(f"{tag} ({n})" for tag, n in sorted(self.counts.items(), key=lambda kv: (-kv[1], kv[0]))[:8])
        more = f" and {len(self.counts) - 8} more" if len(self.counts) > 8 else ""
        return f"{source}: {total} read(s) of {len(self.counts)} unknown tag(s) ignored: {listed}{more}"


class Perception:
    """Turns each sample's RFID scans into source nodes and their stimuli."""

    def __init__(self, ontology: Ontology, params: ActivationParams, source_name: str = "<input>") -> None:
        self.tag_nodes = ontology.tag_nodes
        self.delay_ns = round(params.decay_delay * NS_PER_S)
        self.source_name = source_name
        self.unknown = UnknownTags()
        self._last_read: dict[int, int] = {}
        self._strength: dict[int, float] = {}
        self.scans_seen = 0
        #: the last sources given out and the oldest read among them (:meth:`sources`)
        self._given: tuple[np.ndarray, np.ndarray] | None = None
        self._oldest_ns = 0

    def reset(self) -> None:
        self._last_read.clear()
        self._strength.clear()
        self._given = None

    def _scan_strengths(self, scan: LogMessage) -> list[tuple[str, float]]:
        msg = scan.msg
        tags = msg.get("tags")
        strength = msg.get("strength")
        bad_bearing = (
            isinstance(tags, list)
            and msg.get("bearing") is not None
            and bearing_problem(tags, msg["bearing"]) is not None
        )
        if isinstance(tags, list) and all(isinstance(t, str) for t in tags) and not bad_bearing:
            if strength is None:
                return [(tag, 1.0) for tag in tags]
            if isinstance(strength, list) and len(strength) == len(tags):
                if all(type(v) is float and 0.0 <= v <= 1.0 for v in strength):  # the usual read
                    return list(zip(tags, strength))
                if rfid_problem(msg) is None:  # whole numbers 0 and 1 among them
                    return [(tag, float(value)) for tag, value in zip(tags, strength)]
        raise LogFormatError(f"{_where(scan)}: {rfid_problem(msg)}", self.source_name)

    def sources(self, sample: Sample) -> tuple[np.ndarray, np.ndarray]:
        """Source node positions (ascending) and their stimuli for this sample.

        A sample without a read whose sources all stay (none read longer than
        ``decay_delay`` ago) has the last sample's sources: the same arrays are given again
        (read-only), with no work per source; about every other sample at a 10 Hz rate and a
        5 Hz reader."""
        given = self._given
        if not sample.scans and given is not None and sample.t_ns - self._oldest_ns <= self.delay_ns:
            return given
        read_now: dict[int, float] = {}
        for scan in sample.scans:
            self.scans_seen += 1
            for tag, strength in self._scan_strengths(scan):
                nodes = self.tag_nodes.get(tag)
                if nodes is None:
                    self.unknown.counts[tag] += 1
                    continue
                for node in nodes.tolist():
                    self._last_read[node] = scan.t_ns
                    read_now[node] = max(read_now.get(node, 0.0), strength)
        self._strength.update(read_now)
        expired = [n for n, t in self._last_read.items() if n not in read_now and sample.t_ns - t > self.delay_ns]
        for node in expired:
            del self._last_read[node]
            del self._strength[node]
        index = np.array(sorted(self._last_read), dtype=np.int64)
        stimulus = np.array([self._strength[n] for n in index.tolist()], dtype=np.float64)
        index.flags.writeable = stimulus.flags.writeable = False  # (given again while nothing changes)
        self._given = index, stimulus
        self._oldest_ns = min(self._last_read.values(), default=sample.t_ns)
        return index, stimulus


def _where(scan: LogMessage) -> str:
    """Where a bad /rfid read is, for its error (formed only then: every read is checked)."""
    return f"{RFID_TOPIC} at {scan.t_ns / NS_PER_S:.3f} s"
