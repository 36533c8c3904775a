"""Live input keeps its recording (io/jsonl.py, io/sampling.py): a line wrong in meaning is
skipped as one wrong in syntax, with its place and the run's count at the end; a stream's
memory is bounded whatever its times do."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from conftest import SteadyWorkflow, run_semnet
from hypothesis import given
from hypothesis import strategies as st

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.perception import Perception
from semnet_cli.errors import SemnetError
from semnet_cli.io import sampling
from semnet_cli.io.jsonl import LineFaults, read_jsonl
from semnet_cli.io.messages import LogMessage, rfid_problem
from semnet_cli.io.sampling import Sample, iter_samples
from semnet_cli.pipelines.sessions import read_session

ONTOLOGY = "ontologies/apartment.yaml"


def _lines(n: int, t0: float = 0.0) -> list[str]:
    return [json.dumps({"t": t0 + 0.1 * k, "topic": "/rfid", "msg": {"tags": ["tag_sofa"]}}) for k in range(n)]


BAD_IN_MEANING = [
    ({"tags": "tag_sofa"}, '"tags" must be a list of tag ids'),
    ({"tags": ["tag_sofa"], "strength": [2.0]}, "strength of tag_sofa must be in [0, 1], got 2.0"),
    ({"tags": ["tag_sofa"], "strength": [0.5, 0.5]}, '"strength" must be a list as long as "tags"'),
    ({"tags": [1]}, '"tags" must be a list of tag ids'),
    ({"tags": ["tag_sofa"], "strength": [True]}, "strength of tag_sofa must be in [0, 1], got True"),
]


@pytest.mark.parametrize(("msg", "reason"), BAD_IN_MEANING)
@pytest.mark.parametrize("command", ["record", "perform"])
def test_a_line_wrong_in_meaning_costs_only_itself(
    steady_workflow: SteadyWorkflow, tmp_path: Path, msg: dict[str, object], reason: str, command: str
) -> None:
    lines = [*_lines(300), json.dumps({"t": 30.0, "topic": "/rfid", "msg": msg}), *_lines(20, 30.1)]
    out = tmp_path / "o.mcap"
    if command == "record":
        head = ["record-history", "--ontology", ONTOLOGY]
    else:
        head = ["perform", "-n", steady_workflow.network]
    proc = run_semnet(*head, "-i", "-", "--out", out, input="\n".join(lines) + "\n")
    assert proc.returncode == 0, proc.stderr
    assert f"<stdin>:301: /rfid: {reason}; line skipped" in proc.stderr
    assert out.is_file()
    if command == "record":
        assert read_session(out).samples == 321


def test_the_count_of_skipped_lines_comes_at_the_end(tmp_path: Path) -> None:
    bad = [json.dumps({"t": 50.0 + k, "topic": "/rfid", "msg": {"tags": "x"}}) for k in range(12)]
    proc = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "-i", "-", "--out", tmp_path / "h.mcap",
        input="\n".join([*_lines(10), "not json", *bad]) + "\n",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "<stdin>:11: not a JSON line" in proc.stderr
    assert "<stdin>: 3 more malformed line(s) skipped" in proc.stderr
    assert "<stdin>: 13 malformed line(s) skipped in all" in proc.stderr


def test_without_faults_a_line_wrong_in_meaning_is_an_error() -> None:
    stream = io.BytesIO(b'{"t": 0, "topic": "/rfid", "msg": {"tags": "a"}}\n')
    with pytest.raises(SemnetError, match=r"<stdin>:1: /rfid: \"tags\" must be a list"):
        list(read_jsonl(stream))
    faults = LineFaults("<stdin>")
    assert list(read_jsonl(io.BytesIO(stream.getvalue()), faults=faults)) == [] and faults.count == 1


SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True), st.text(max_size=3))


@given(
    tags=st.one_of(
        st.lists(st.sampled_from(["tag_sofa", "tag_x"]), max_size=3), SCALARS, st.lists(SCALARS, max_size=2)
    ),
    strength=st.one_of(st.none(), SCALARS, st.lists(SCALARS, max_size=3), st.lists(st.floats(0, 1), max_size=3)),
)
def test_perception_accepts_a_read_exactly_when_the_live_reader_does(tags: object, strength: object) -> None:
    """One rule for both: a read the live reader keeps never fails perception, and one it
    skips would have failed it with the same reason."""
    ontology = load_ontology(ONTOLOGY)
    msg: dict[str, object] = {"tags": tags} if strength is None else {"tags": tags, "strength": strength}
    perception = Perception(ontology, ontology.params())
    scan = LogMessage("/rfid", 0, msg)
    problem = rfid_problem(msg)
    if problem is None:
        perception.sources(Sample(0, 0, [scan], {}))
    else:
        with pytest.raises(SemnetError) as info:
            perception.sources(Sample(0, 0, [scan], {}))
        assert problem in info.value.message


# --------------------------------------------------------------------- memory bounded whatever t does


def _stuck(n: int, topic: str = "/rfid") -> list[LogMessage]:
    return [LogMessage(topic, 5, {"tags": ["tag_sofa"]}) for _ in range(n)]


def test_a_window_holds_at_most_its_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sampling, "MAX_WINDOW_MESSAGES", 100)
    samples = list(iter_samples(iter(_stuck(1000)), 100_000_000))
    assert [len(s.window) for s in samples] == [100] and samples[0].dropped == 900


def test_a_run_holds_at_most_its_topics(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sampling, "MAX_TOPICS", 3)
    messages = [LogMessage(f"/t{k}", k, {}) for k in range(10)]
    samples = list(iter_samples(iter(messages), 100))
    assert sum(s.dropped for s in samples) == 7
    assert {m.topic for s in samples for m in s.window} == {"/t0", "/t1", "/t2"}


def test_a_live_stream_whose_time_stops_is_recorded_with_a_warning(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sampling, "MAX_WINDOW_MESSAGES", 50)
    stuck = [json.dumps({"t": 1.0, "topic": "/rfid", "msg": {"tags": ["tag_sofa"]}})] * 400
    proc = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "-i", "-", "--out", tmp_path / "h.mcap",
        input="\n".join([*_lines(10), *stuck]) + "\n",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "<stdin>: 350 message(s) dropped, the first in the sample at 1 s: more than" in proc.stderr
    assert read_session(tmp_path / "h.mcap").samples == 11


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


@pytest.mark.slow
def test_a_real_stream_whose_time_stops_stays_bounded_and_ends_on_ctrl_c(tmp_path: Path) -> None:
    """The issue's case end to end: 300,000 lines at one time (unbounded, the window held
    them all, 1.5 GB), then Ctrl-C to the group: the recording ends with its sample kept."""
    import os
    import signal
    import subprocess
    import sys
    import threading

    out = tmp_path / "h.mcap"
    semnet = str(Path(sys.executable).parent / "semnet")
    args = [semnet, "record-history", "--ontology", ONTOLOGY, "-i", "-", "--out", str(out)]
    proc = subprocess.Popen(args, stdin=subprocess.PIPE, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    assert proc.stdin is not None
    block = (json.dumps({"t": 1.0, "topic": "/rfid", "msg": {"tags": ["tag_sofa"]}}) + "\n").encode() * 1000
    fed = threading.Event()

    def feed() -> None:
        assert proc.stdin is not None
        try:
            for _ in range(300):
                proc.stdin.write(block)
            proc.stdin.flush()
            fed.set()
            while True:  # a stream that goes on: only the signal ends the recording
                proc.stdin.write(block)
        except (BrokenPipeError, ValueError, OSError):
            fed.set()

    feeder = threading.Thread(target=feed, daemon=True)
    feeder.start()
    peak = 0.0
    while not fed.wait(0.1):
        assert proc.poll() is None, proc.communicate()
        peak = max(peak, _rss_mb(proc.pid))
    peak = max(peak, _rss_mb(proc.pid))
    os.killpg(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError("a SIGINT did not end the recording") from None
    assert proc.returncode == 0, err
    assert peak < 800, f"{peak:.0f} MB for a window bounded to {sampling.MAX_WINDOW_MESSAGES} messages"
    assert b"message(s) dropped" in err and b"interrupted (SIGINT)" in err
    assert read_session(out).samples >= 1
