"""learn --jobs (pipelines/summaries.py): per-session summaries merge exactly, travel as
JSON unchanged, and the network learned with two processes is byte-identical to one."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.parameters import ActivationOverrides
from semnet_cli.core.statistics import BatchSums, LearnSettings, PhaseAccumulator
from semnet_cli.pipelines.learn import learn_network
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.sessions import read_session
from semnet_cli.pipelines.summaries import (
    SessionSummary,
    SessionTask,
    merge_phase,
    run_tasks,
    session_activations,
    summarise_session,
)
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


@pytest.mark.parametrize("test", ["effective", "paper"])
def test_learn_with_two_jobs_writes_the_same_bytes_as_one(tmp_path: Path, test: str) -> None:
    history, demos = _sessions(tmp_path)
    outputs = []
    for jobs in (1, 2):
        out = tmp_path / f"net{jobs}.yaml"
        learn_network(ONTOLOGY, history, demos, out, LearnSettings(test=test), jobs=jobs)
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]
    assert b"move" in outputs[0] and (b"n_eff_h" in outputs[0]) == (test == "effective")


def test_a_phase_read_in_one_process_has_the_moments_of_its_summaries(tmp_path: Path) -> None:
    """The fallback (a phase read here, not merged) forms each session's moments as a worker does."""
    from semnet_cli.pipelines.learn import _read_phase, check_sessions

    history, demos = _sessions(tmp_path)
    ontology = load_ontology(ONTOLOGY)
    sessions = check_sessions(ontology, history, demos, ActivationOverrides())
    tasks = [SessionTask(p, sessions.params, False) for p in history]
    summaries = run_tasks(summarise_session, tasks, 1, ontology=ontology)
    phase = _read_phase(ontology, history, sessions)
    assert list(phase.sessions) == [s.moments for s in summaries]
    assert [m.n for m in phase.sessions] == [read_session(p).samples for p in history]


def test_session_summaries_round_trip_through_json_and_merge_to_the_bits_of_one_accumulator(tmp_path: Path) -> None:
    history, _ = _sessions(tmp_path)
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=2.0)
    from semnet_cli.core.network import Network

    settings, _ = network_settings(Network(ontology, params), None)
    for batch in (5, 2048):  # batches straddling sessions, and a phase in one batch
        offsets, offset = [], 0
        for path in history:
            offsets.append(offset)
            offset += read_session(path).samples
        tasks = [SessionTask(p, params, False, settings, offset=o, batch=batch) for p, o in zip(history, offsets)]
        summaries = run_tasks(summarise_session, tasks, 1, ontology=ontology)
        for summary in summaries:
            back = SessionSummary.from_dict(json.loads(json.dumps(summary.to_dict())))
            assert back == summary and back.events is not None and len(back.events) > 0
        merged = merge_phase((s.activation for s in summaries), ontology.size, batch)
        one = PhaseAccumulator(ontology.size, batch)
        for path in history:
            for sample in session_activations(ontology, path, params, False):
                one.add(sample)
        want = one.summary()
        assert merged is not None and merged.n == want.n
        for name in ("mean", "std", "active", "maximum"):
            assert np.array_equal(getattr(merged, name), getattr(want, name))
        wrong = [s.activation for s in summaries][::-1]  # out of order: not where the grid puts them
        assert merge_phase(wrong, ontology.size, batch) is None


def test_summed_batches_fold_in_as_their_samples_do() -> None:
    rng = np.random.default_rng(3)
    samples = []
    for _ in range(300):
        index = np.sort(rng.choice(20, size=int(rng.integers(0, 6)), replace=False))
        samples.append(SparseActivation(index.astype(np.int64), rng.random(len(index)) + 0.01))
    whole, parts = PhaseAccumulator(20, batch=7), PhaseAccumulator(20, batch=7)
    for sample in samples:
        whole.add(sample)
    for k in range(0, 294, 7):
        parts.add_sums(BatchSums.of(samples[k : k + 7], 20))
    for sample in samples[294:]:
        parts.add(sample)
    a, b = whole.summary(), parts.summary()
    for name in ("mean", "std", "active", "maximum"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def _square(x: int) -> int:
    return x * x


def test_run_tasks_runs_while_waiting_once_the_workers_are_busy() -> None:
    """learn --jobs imports scipy.stats meanwhile: the hook runs in this process, once, in
    parallel runs only, and the results still come back in task order."""
    calls: list[str] = []
    assert run_tasks(_square, [3, 1, 2, 5], 2, while_waiting=lambda: calls.append("parallel")) == [9, 1, 4, 25]
    assert calls == ["parallel"]
    assert run_tasks(_square, [3, 1], 1, while_waiting=lambda: calls.append("serial")) == [9, 1]
    assert calls == ["parallel"]
