"""Session logs' own records: what a session says about itself (its ``semnet.session`` metadata)."""

from __future__ import annotations

import json
from dataclasses import dataclass

from semnet_cli.core.parameters import ActivationParams, params_from_dict
from semnet_cli.errors import SemnetError
from semnet_cli.io.bags import KIND_NAMES, MCAP, detect_kind
from semnet_cli.io.mcap_log import SESSION_METADATA, summarize

SESSION_KINDS = ("history", "demonstration")


@dataclass
class SessionInfo:
    """What a session log says about itself (its ``semnet.session`` record, parsed)."""

    path: str
    kind: str
    behavior: str
    ontology_digest: str
    params: ActivationParams
    samples: int


def read_session(path: str) -> SessionInfo:
    """Read and check a session log's record; a raw log, a bag or a broken record is an error."""
    kind = detect_kind(path)
    if kind != MCAP:
        raise SemnetError(
            f"is a {KIND_NAMES[kind]}, not a session log: record it first with "
            "semnet record-history/record-demo --input (docs/model.md §8)",
            path,
        )
    summary = summarize(path)
    record = summary.metadata.get(SESSION_METADATA)
    if record is None:
        raise SemnetError(
            "not a session log (no semnet.session record): record it first with semnet record-history/record-demo", path
        )
    try:
        params = params_from_dict(json.loads(record["parameters"]))
        info = SessionInfo(
            path=path,
            kind=record["kind"],
            behavior=record.get("behavior", ""),
            ontology_digest=record["ontology_digest"],
            params=params,
            samples=int(record["samples"]),
        )
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise SemnetError(f"broken semnet.session record ({exc})", path) from None
    if info.kind not in SESSION_KINDS:
        raise SemnetError(f"unknown session kind {info.kind!r}", path)
    return info
