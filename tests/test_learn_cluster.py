"""learn --cluster (pipelines/cluster.py) on a real dask.distributed LocalCluster of two
worker processes: the same bytes as --jobs 1, a bad log or a dead worker failing the whole
learn with nothing written, and a one-line error without Dask."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import dask
import pytest
from conftest import run_semnet
from distributed import Client, LocalCluster
from rawlogs import BLUE_BOX, RED_BALL, ROOM_AND_SOFA, write_raw_log

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.errors import SemnetError
from semnet_cli.pipelines.cluster import DaskRunner, parse_cluster
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.summaries import SessionTask, summarise_session

ONTOLOGY = "ontologies/apartment.yaml"


@pytest.fixture(scope="module")
def sessions(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[str], list[str]]:
    """A dozen small sessions: 6 history, 3 demonstrations each of two behaviours."""
    tmp = tmp_path_factory.mktemp("cluster")
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params(rate=2.0)
    history, demos = [], []
    for k in range(6):
        raw = write_raw_log(tmp / f"h{k}.mcap", ROOM_AND_SOFA, seconds=4.0 + k, cmd="forward")
        record_session(ontology, params, [str(raw)], str(tmp / f"hs{k}.mcap"), "history")
        history.append(str(tmp / f"hs{k}.mcap"))
    for k in range(6):
        behavior, obj = ("fetch_box", BLUE_BOX) if k % 2 else ("push_ball", RED_BALL)
        raw = write_raw_log(tmp / f"d{k}.mcap", ROOM_AND_SOFA + [obj], seconds=3.0 + k, cmd="left")
        record_session(ontology, params, [str(raw)], str(tmp / f"ds{k}.mcap"), "demonstration", behavior)
        demos.append(str(tmp / f"ds{k}.mcap"))
    return history, demos


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A LocalCluster of two worker processes (one thread each, as on a 2-core machine);
    a task whose worker dies is not retried, so a dead worker fails at once."""
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as local,
    ):
        yield str(local.scheduler_address).replace("tcp://", "dask://")


def _learn(history: list[str], demos: list[str], out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    args = ["learn", "--ontology", ONTOLOGY, "--out", str(out)]
    args += [a for h in history for a in ("--history", h)] + [a for d in demos for a in ("--demo", d)]
    return run_semnet(*args, *extra)


def test_a_cluster_learns_the_same_bytes_as_one_process(
    sessions: tuple[list[str], list[str]], cluster: str, tmp_path: Path
) -> None:
    history, demos = sessions
    one = _learn(history, demos, tmp_path / "one.yaml", "--jobs", "1")
    assert one.returncode == 0, one.stderr
    remote = _learn(history, demos, tmp_path / "remote.yaml", "--cluster", cluster)
    assert remote.returncode == 0, remote.stderr
    local = _learn(history, demos, tmp_path / "local.yaml", "--cluster", "local:2")
    assert local.returncode == 0, local.stderr
    want = (tmp_path / "one.yaml").read_bytes()
    assert b"push_ball" in want and b"fetch_box" in want
    assert (tmp_path / "remote.yaml").read_bytes() == want
    assert (tmp_path / "local.yaml").read_bytes() == want


def test_an_unreadable_log_fails_the_whole_learn_with_the_log_named(
    sessions: tuple[list[str], list[str]], cluster: str, tmp_path: Path
) -> None:
    history, demos = sessions
    broken = tmp_path / "broken.mcap"
    data = bytearray(Path(history[0]).read_bytes())
    middle = len(data) // 3
    data[middle : middle + 64] = bytes(64)  # a chunk spoiled; its session record at the end still reads
    broken.write_bytes(bytes(data))
    out = tmp_path / "net.yaml"
    result = _learn([*history, str(broken)], demos, out, "--cluster", cluster)
    assert result.returncode == 2
    assert "broken.mcap" in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists() and not list(tmp_path.glob("*.tmp*"))


def test_a_worker_that_dies_fails_the_map_with_a_one_line_error(cluster: str) -> None:
    with Client(cluster.replace("dask://", "tcp://")) as client:
        runner = DaskRunner(client)
        assert runner.map(abs, [-3, 4, -5], None, None) == [3, 4, 5]  # in order
        with pytest.raises(SemnetError, match="the cluster failed"):
            runner.map(os._exit, [1], None, None)  # the worker process exits: KilledWorker


def test_a_task_failing_for_another_reason_names_its_log(sessions: tuple[list[str], list[str]], cluster: str) -> None:
    history, _ = sessions
    params = load_ontology(ONTOLOGY).params(rate=2.0)
    task = SessionTask(history[0], params, False)
    with Client(cluster.replace("dask://", "tcp://")) as client:
        with pytest.raises(SemnetError) as failed:
            DaskRunner(client).map(summarise_session, [task], None, None)  # no ontology sent: the worker's assert
        assert failed.value.path == history[0] and "AssertionError" in failed.value.message


@pytest.mark.parametrize("spec", ["local:0", "local:x", "dask://host", "dask://:80", "dask://h:99999", "tcp://h:1"])
def test_a_bad_cluster_is_a_one_line_error(spec: str) -> None:
    with pytest.raises(SemnetError, match="--cluster"):
        parse_cluster(spec)


def test_without_dask_cluster_says_what_to_install(
    sessions: tuple[list[str], list[str]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    history, demos = sessions
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # as if not installed: importing it fails
    out = tmp_path / "net.yaml"
    result = _learn(history, demos, out, "--cluster", "local:2")
    assert result.returncode == 2
    assert "pip install -e '.[cluster]' in semnet's checkout" in result.stderr
    assert result.stderr.count("\n") == 1
    assert not out.exists()


def test_semnet_starts_without_importing_dask() -> None:
    code = "import sys, semnet_cli.cli, semnet_cli.pipelines.learn; print(any('dask' in m for m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"


def test_a_scheduler_that_does_not_answer_is_a_one_line_error(monkeypatch: pytest.MonkeyPatch) -> None:
    from semnet_cli.pipelines import cluster as cluster_module

    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT", 1)  # (10 s by default)
    with (
        pytest.raises(SemnetError, match="cannot reach the scheduler"),
        cluster_module.open_cluster("dask://127.0.0.1:1"),
    ):
        pass
