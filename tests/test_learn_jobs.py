"""learn --jobs (pipelines/summaries.py): per-session summaries merge exactly, travel as
JSON unchanged, and the network learned with two processes is byte-identical to one."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.ontology import load_ontology
from semnet_cli.core.statistics import ActivationStats, LearnSettings, PhaseAccumulator
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.summaries import SessionSummary, SessionTask, run_tasks, summarise_session
from semnet_cli.pipelines.train_lowlevel import network_settings

ONTOLOGY = "ontologies/apartment.yaml"


def _sessions(tmp_path: Path) -> tuple[list[str], list[str]]:
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=2.0)
    history, demos = [], []
    for k in range(2):
        raw = write_raw_log(tmp_path / f"h{k}.mcap", ROOM_AND_SOFA, seconds=6.0 + k, cmd="forward")
        record_session(ontology, params, [str(raw)], str(tmp_path / f"hs{k}.mcap"), "history")
        history.append(str(tmp_path / f"hs{k}.mcap"))
        raw = write_raw_log(tmp_path / f"d{k}.mcap", ROOM_AND_SOFA + [BLUE_BOX], seconds=5.0 + k, cmd="left")
        record_session(ontology, params, [str(raw)], str(tmp_path / f"ds{k}.mcap"), "demonstration", "move")
        demos.append(str(tmp_path / f"ds{k}.mcap"))
    return history, demos


def test_learn_with_two_jobs_writes_the_same_bytes_as_one(tmp_path: Path) -> None:
    history, demos = _sessions(tmp_path)
    outputs = []
    for jobs in (1, 2):
        out = tmp_path / f"net{jobs}.yaml"
        learn_network(ONTOLOGY, history, demos, out, LearnSettings(), jobs=jobs)
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]
    assert b"move" in outputs[0]


def test_session_summaries_round_trip_through_json_and_merge_like_one_accumulator(tmp_path: Path) -> None:
    history, _ = _sessions(tmp_path)
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=2.0)
    from semnet_cli.core.network import Network

    settings, _ = network_settings(Network(ontology, params), None)
    tasks = [SessionTask(p, params, False, settings) for p in history]
    summaries = run_tasks(summarise_session, tasks, 1, ontology=ontology)
    for summary in summaries:
        back = SessionSummary.from_dict(json.loads(json.dumps(summary.to_dict())))
        assert back == summary and back.events is not None and len(back.events) > 0
    # merging one session into nothing gives it back to the bit
    first = ActivationStats.empty(ontology.size).merge(summaries[0].activation)
    assert first == summaries[0].activation


def test_chan_merge_agrees_with_one_pass_over_all_samples() -> None:
    rng = np.random.default_rng(3)
    samples = []
    for _ in range(300):
        index = np.sort(rng.choice(20, size=int(rng.integers(0, 6)), replace=False))
        samples.append(SparseActivation(index.astype(np.int64), rng.random(len(index)) + 0.01))
    whole = PhaseAccumulator(20, batch=7)
    parts = [PhaseAccumulator(20, batch=7) for _ in range(3)]
    for k, sample in enumerate(samples):
        whole.add(sample)
        parts[k * 3 // len(samples)].add(sample)
    merged = ActivationStats.empty(20)
    for part in parts:
        merged = merged.merge(part.stats())
    a, b = whole.summary(), merged.summary()
    assert a.n == b.n and np.array_equal(a.active, b.active) and np.array_equal(a.maximum, b.maximum)
    assert np.allclose(a.mean, b.mean, rtol=1e-12, atol=0) and np.allclose(a.std, b.std, rtol=1e-9, atol=1e-15)
