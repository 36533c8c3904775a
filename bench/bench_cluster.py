"""``learn`` over 64 sessions: ``--jobs 1``, ``--jobs 2``, ``--cluster local:2`` (a Dask
LocalCluster of two worker processes, started and stopped by the command) and
``--cluster dask://`` to such a cluster already running; as ratios to ``--jobs 1``, with
whether every network file is the same bytes, and the size of one session's summary (what
a worker sends back: pickled, and as JSON).

The 64 sessions (32 history, 32 demonstrations) are recorded with ``record-history
--out-dir --jobs 2`` from bench/generate.py's robot logs. Run ``python bench/bench_cluster.py
[--messages N] [--repeat R]``; ``make bench`` runs it through bench/bench.py.
"""

from __future__ import annotations

import argparse
import filecmp
import pickle
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parent))
from generate import robot_raw_log
from measure import run_cli

from semnet_cli.core.network import Network
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.pipelines.cluster import INSTALL
from semnet_cli.pipelines.sessions import read_session
from semnet_cli.pipelines.summaries import SessionTask, run_tasks, summarise_session
from semnet_cli.pipelines.train_lowlevel import network_settings

APARTMENT = str(Path(__file__).resolve().parent.parent / "ontologies" / "apartment.yaml")
SESSIONS = 64


def record(tmp: Path, messages: int) -> tuple[list[str], list[str]]:
    """32 history and 32 demonstration sessions of ``messages`` raw messages each."""
    out: dict[str, list[str]] = {}
    for kind in ("history", "demo"):
        raw = tmp / f"raw_{kind}"
        raw.mkdir()
        for k in range(SESSIONS // 2):
            robot_raw_log(raw / f"{kind}{k:02d}.mcap", messages, seed=100 + k, objects=0.6 if kind == "demo" else 0.0)
        command = ["record-history"] if kind == "history" else ["record-demo", "--behavior", "b"]
        sessions = tmp / f"sessions_{kind}"
        run_cli([*command, "--ontology", APARTMENT, "--rate", "10", "--input", f"{raw}/*.mcap"]
                + ["--out-dir", str(sessions), "--jobs", "2", "--quiet"])  # fmt: skip
        out[kind] = sorted(str(p) for p in sessions.iterdir())
    return out["history"], out["demo"]


def summary_sizes(path: str) -> tuple[int, int]:
    """Bytes of one session's summary, pickled (as Dask sends it) and as JSON."""
    ontology = load_ontology(APARTMENT)
    params = read_session(path).params
    settings, _ = network_settings(Network(ontology, params), None)
    (summary,) = run_tasks(summarise_session, [SessionTask(path, params, False, settings)], 1, ontology=ontology)
    return len(pickle.dumps(summary)), len(orjson.dumps(summary.to_dict()))


def rows(tmp: Path, messages: int, repeat: int) -> list[list[str]]:
    from distributed import LocalCluster

    history, demos = record(tmp, messages)
    args = ["learn", "--ontology", APARTMENT, "--replace"]
    args += [a for h in history for a in ("--history", h)] + [a for d in demos for a in ("--demo", d)]

    def timed(name: str, extra: list[str]) -> float:
        runs = [run_cli([*args, "--out", str(tmp / f"{name}.yaml"), *extra])[0] for _ in range(repeat)]
        return float(np.median(runs))

    times = {
        "--jobs 1": timed("jobs1", ["--jobs", "1"]),
        "--jobs 2": timed("jobs2", ["--jobs", "2"]),
        "--cluster local:2": timed("local2", ["--cluster", "local:2"]),
    }
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        address = str(cluster.scheduler_address).replace("tcp://", "dask://")
        times["--cluster dask:// (2 workers running)"] = timed("remote", ["--cluster", address])
    same = all(
        filecmp.cmp(tmp / "jobs1.yaml", tmp / f"{name}.yaml", shallow=False) for name in ("jobs2", "local2", "remote")
    )
    one = times["--jobs 1"]
    title = f"learn, {SESSIONS} sessions of {messages:,} raw messages"
    out = [[f"{title}, {how}", f"{secs:.1f} s", f"{one / secs:.2f}x --jobs 1"] for how, secs in times.items()]
    pickled, as_json = summary_sizes(history[0])
    out.append(["network files identical to --jobs 1", str(same), ""])
    out.append([f"one session's summary ({messages:,} raw messages)", f"{pickled / 1024:.0f} KiB pickled",
                f"{as_json / 1024:.0f} KiB as JSON"])  # fmt: skip
    return out


def run(out: Callable[[str], None], messages: int = 5_000, repeat: int = 1) -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        out(f"Dask is not installed: {INSTALL}")
        return
    with tempfile.TemporaryDirectory(prefix="semnet-bench-cluster-") as tmp:
        table = rows(Path(tmp), messages, repeat)
    widths = [max(len(r[i]) for r in table) for i in range(3)]
    for row in table:
        out("  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--messages", type=int, default=5_000, help="raw messages per session")
    parser.add_argument("--repeat", type=int, default=1, help="runs per figure (the median is printed)")
    cli = parser.parse_args()
    run(print, cli.messages, cli.repeat)
