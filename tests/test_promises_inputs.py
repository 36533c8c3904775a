"""Promises on the inputs of a command (io/input_files.py, pipelines/inputs.py): every file an
option names is an input no output overwrites; each input is given once; a name stored in a
file is text; an option ignored for an input kind is an error; an input changed while read
fails the command; outputs with long names, folders made for a failed output, worlds that
are pipes or hold absurd numbers."""

from __future__ import annotations

import fcntl
import os
import shutil
import threading
import time
from pathlib import Path

import pytest
from bagfiles import scenario, write_bag
from conftest import SteadyWorkflow, assert_one_line_error, run_semnet
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import locked
from semnet_cli.io.input_files import InputStamps, refuse_repeated, require_regular
from semnet_cli.pipelines.record import session_names

ONTOLOGY = "ontologies/apartment.yaml"
WORLD = Path("demos/moving_object/world.yaml")
MAP = "semnet: 1\nkind: topic-map\nrfid: /rfid\n"


def _map(path: Path) -> Path:
    path.write_text(MAP, encoding="utf-8")
    return path


# --------------------------------------------------------------------- outputs never inputs


@pytest.mark.parametrize("spelling", ["same", "dot", "symlink"])
def test_record_never_overwrites_its_topic_map(tmp_path: Path, spelling: str) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    topics = _map(tmp_path / "m.yaml")
    out = {"same": topics, "dot": tmp_path / "." / "m.yaml", "symlink": tmp_path / "link.yaml"}[spelling]
    if spelling == "symlink":
        out.symlink_to(topics)
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--topics", topics, "--out", out)
    assert_one_line_error(proc, "this output is an input of the command")
    assert topics.read_text(encoding="utf-8") == MAP


def test_a_batch_never_overwrites_a_topic_map_in_its_folder(tmp_path: Path) -> None:
    (tmp_path / "raw").mkdir()
    raw = write_raw_log(tmp_path / "raw" / "m.mcap", ROOM_AND_SOFA, seconds=1.0)
    out_dir = tmp_path / "s"
    out_dir.mkdir()
    topics = _map(out_dir / "m.mcap")  # the session of raw/m.mcap would be s/m.mcap
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--topics", topics, "--out-dir", out_dir)
    assert_one_line_error(proc, "this output is an input of the command")
    assert topics.read_text(encoding="utf-8") == MAP


@pytest.mark.parametrize("command", ["record", "batch", "learn"])
def test_no_output_overwrites_an_input_list(tmp_path: Path, command: str) -> None:
    """An ``@LIST`` file names inputs: it is one, as every file an option names is."""
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    listed = tmp_path / "list.txt"
    text = f"{raw}\n"
    if command == "learn":
        run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--out", tmp_path / "h.mcap", check=True)
        run_semnet("record-demo", "--ontology", ONTOLOGY, "--behavior", "b", "-i", raw, "--out",
                   tmp_path / "d.mcap", check=True)  # fmt: skip
        text = f"{tmp_path / 'h.mcap'}\n"
        listed.write_text(text, encoding="utf-8")
        args = ["learn", "--ontology", ONTOLOGY, "--history", f"@{listed}", "--demo", tmp_path / "d.mcap"]
        proc = run_semnet(*args, "--out", listed)
    elif command == "record":
        listed.write_text(text, encoding="utf-8")
        proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", f"@{listed}", "--out", listed)
    else:  # the list lies where the batch's session of raw.mcap would go: s/raw.mcap
        listed = tmp_path / "s" / "raw.mcap"
        listed.parent.mkdir()
        listed.write_text(text, encoding="utf-8")
        proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", f"@{listed}", "--out-dir", listed.parent)
    assert_one_line_error(proc, "this output is an input of the command")
    assert listed.read_text(encoding="utf-8") == text


@pytest.mark.parametrize("inside", ["metadata.yaml", "bag.mcap", "new.mcap", "sub/new.mcap"])
def test_no_output_goes_inside_an_input_bag_folder(tmp_path: Path, inside: str) -> None:
    """A rosbag2 folder is an input with all its files: its metadata.yaml, its storage."""
    bag = write_bag(tmp_path / "bag", scenario(["t1"], 1.0))
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", bag, "--out", bag / inside)
    assert_one_line_error(proc, "this output is inside an input folder of the command")
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before


def test_perform_never_overwrites_its_topic_map(steady_workflow: SteadyWorkflow, tmp_path: Path) -> None:
    topics = _map(tmp_path / "m.yaml")
    proc = run_semnet(
        "perform", "-n", steady_workflow.network, "-i", steady_workflow.raw_red_ball,
        "--topics", topics, "--out", topics,
    )  # fmt: skip
    assert_one_line_error(proc, "this output is an input of the command")
    assert topics.read_text(encoding="utf-8") == MAP


# --------------------------------------------------------------------- options ignored for an input kind


@pytest.mark.parametrize("option", [["--topic", "rfid=/reader/tags"], ["--topics", "MAP"]])
@pytest.mark.parametrize("command", ["record-history", "perform"])
def test_a_topic_map_with_stdin_alone_is_an_error(
    steady_workflow: SteadyWorkflow, tmp_path: Path, option: list[str], command: str
) -> None:
    option = [str(_map(tmp_path / "m.yaml")) if o == "MAP" else o for o in option]
    line = '{"t": 0.0, "topic": "/rfid", "msg": {"tags": ["tag_sofa"]}}\n'
    head = (
        ["record-history", "--ontology", ONTOLOGY]
        if command == "record-history"
        else ["perform", "-n", steady_workflow.network]
    )
    proc = run_semnet(*head, "-i", "-", *option, "--out", tmp_path / "o.mcap", input=line)
    assert_one_line_error(proc, "a topic map applies to logs and bags", option[0])
    assert not (tmp_path / "o.mcap").exists()


# --------------------------------------------------------------------- each input once


def _sessions(tmp_path: Path) -> tuple[Path, Path]:
    s = tmp_path / "s"
    s.mkdir()
    write_raw_log(tmp_path / "h.raw.mcap", ROOM_AND_SOFA, seconds=3.0)
    write_raw_log(tmp_path / "d.raw.mcap", [*ROOM_AND_SOFA, BLUE_BOX], seconds=3.0)
    run_semnet(
        "record-history", "--ontology", ONTOLOGY, "-i", tmp_path / "h.raw.mcap", "--out", s / "h.mcap", check=True
    )
    run_semnet(
        "record-demo", "--ontology", ONTOLOGY, "--behavior", "fetch", "-i", tmp_path / "d.raw.mcap",
        "--out", s / "d.mcap", check=True,
    )  # fmt: skip
    return s / "h.mcap", s / "d.mcap"


@pytest.mark.parametrize("command", ["record-history", "perform"])
def test_time_with_stdin_alone_is_an_error(steady_workflow: SteadyWorkflow, command: str) -> None:
    """JSON lines carry their time in "t": a --time choice for them would be ignored."""
    line = '{"t": 0, "topic": "/rfid", "msg": {"tags": []}}\n'
    args = ["-n", steady_workflow.network] if command == "perform" else ["--ontology", ONTOLOGY]
    proc = run_semnet(command, *args, "-i", "-", "--time", "header", input=line)
    assert_one_line_error(proc, "--time header applies to logs and bags", 'in "t": drop --time')


@pytest.mark.parametrize("spelling", ["dot", "symlink", "hardlink", "same"])
@pytest.mark.parametrize("option", ["--history", "--demo"])
def test_learn_refuses_a_session_given_twice(tmp_path: Path, spelling: str, option: str) -> None:
    history, demo = _sessions(tmp_path)
    first = history if option == "--history" else demo
    again = {
        "dot": first.parent / "." / first.name,
        "symlink": tmp_path / "again.mcap",
        "hardlink": tmp_path / "hard.mcap",
        "same": first,
    }[spelling]
    if spelling == "symlink":
        again.symlink_to(first)
    elif spelling == "hardlink":
        os.link(first, again)
    args = ["--history", history, "--demo", demo, option, again]
    proc = run_semnet("learn", "--ontology", ONTOLOGY, *args, "--out", tmp_path / "net.yaml")
    assert_one_line_error(proc, "is given twice", "give each file once")
    assert not (tmp_path / "net.yaml").exists()


@pytest.mark.parametrize("option", ["--history", "--demo"])
def test_learn_refuses_a_copy_of_a_session(tmp_path: Path, option: str) -> None:
    """A copy (the same bytes under another name) would be counted twice as the file would."""
    history, demo = _sessions(tmp_path)
    first = history if option == "--history" else demo
    copy = shutil.copy(first, tmp_path / "copy.mcap")
    proc = run_semnet(
        "learn", "--ontology", ONTOLOGY, "--history", history, "--demo", demo, option, copy,
        "--out", tmp_path / "net.yaml",
    )  # fmt: skip
    assert_one_line_error(proc, str(copy), f"holds the same bytes as {first} (a copy?)")
    assert not (tmp_path / "net.yaml").exists()


def test_copies_are_refused_when_pooled_and_kept_in_a_batch(tmp_path: Path) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    copy = shutil.copy(raw, tmp_path / "copy.mcap")
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "-i", copy, "--out", tmp_path / "h.mcap")
    assert_one_line_error(proc, "holds the same bytes as")
    batch = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "-i", copy, "--out-dir", tmp_path / "s")
    assert batch.returncode == 0, batch.stderr  # each its own session: nothing counted twice
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["copy.mcap", "raw.mcap"]


def test_refuse_copies_reads_only_files_of_equal_size(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from semnet_cli.io import input_files

    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    a.write_bytes(b"12345")
    b.write_bytes(b"123456")
    c.write_bytes(b"54321")  # a's size, other bytes
    read: list[str] = []
    real = input_files._digest
    monkeypatch.setattr(input_files, "_digest", lambda path: read.append(str(path)) or real(path))
    input_files.refuse_copies(["-", a, b, c])
    assert read == [str(a), str(c)]


@pytest.mark.parametrize("spelling", ["dot", "symlink"])
def test_record_refuses_an_input_given_twice(tmp_path: Path, spelling: str) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    again = tmp_path / "." / "raw.mcap" if spelling == "dot" else tmp_path / "link.mcap"
    if spelling == "symlink":
        again.symlink_to(raw)
    for out in (["--out", tmp_path / "h.mcap"], ["--out-dir", tmp_path / "s"]):
        proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "-i", again, *out)
        assert_one_line_error(proc, "given twice")
    assert not (tmp_path / "h.mcap").exists() and not (tmp_path / "s").exists()


def test_refuse_repeated_leaves_stdin_and_distinct_files_alone(tmp_path: Path) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    a.write_text("x")
    b.write_text("x")
    refuse_repeated(["-", str(a), str(b)])
    with pytest.raises(SemnetError, match="this input is given twice; give each file once"):
        refuse_repeated([str(a), str(tmp_path / "." / "a")])
    (tmp_path / "link").symlink_to(a)
    with pytest.raises(SemnetError, match=r"this --input is given twice \(as .*a\)"):
        refuse_repeated([str(a), str(tmp_path / "link")], "--input")


def test_colliding_names_are_made_unique_with_their_suffix() -> None:
    assert session_names(["x/tour.bag", "x/tour.db3"]) == ["tour.bag.mcap", "tour.db3.mcap"]
    assert session_names(["r/a/tour.bag", "r/b/tour.db3"]) == ["a-tour.mcap", "b-tour.mcap"]
    with pytest.raises(SemnetError, match="given twice"):
        session_names(["x/tour.bag", "x/tour.bag"])


# --------------------------------------------------------------------- names that go into files


def test_a_session_name_that_is_not_utf8_is_refused_before_learning(tmp_path: Path) -> None:
    history, demo = _sessions(tmp_path)
    odd = Path(os.fsdecode(bytes(tmp_path / "s") + b"/h\xff.mcap"))
    shutil.copy(history, odd)
    proc = run_semnet("learn", "--ontology", ONTOLOGY, "--history", odd, "--demo", demo, "--out", tmp_path / "net.yaml")
    assert_one_line_error(proc, "is not UTF-8 text")
    assert not (tmp_path / "net.yaml").exists()
    raw = Path(os.fsdecode(bytes(tmp_path) + b"/r\xfe.mcap"))
    shutil.copy(tmp_path / "h.raw.mcap", raw)
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--out-dir", tmp_path / "batch")
    assert_one_line_error(proc, "is not UTF-8 text")


# --------------------------------------------------------------------- inputs unchanged while read


@pytest.mark.parametrize("jobs", ["1", "2"])
@pytest.mark.parametrize("how", ["rewritten", "replaced"])
def test_a_session_changed_while_learn_reads_it_fails_learn(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, jobs: str, how: str
) -> None:
    history, demo = _sessions(tmp_path)
    other = tmp_path / "other.mcap"
    shutil.copy(history, other)
    import semnet_cli.pipelines.learn as learn_module

    real = learn_module.train_low_level

    def train_then_change(*args: object, **kwargs: object) -> object:
        result = real(*args, **kwargs)  # type: ignore[arg-type]
        if how == "rewritten":
            with history.open("ab") as f:
                f.write(b"\0")
        else:
            os.replace(other, history)
        return result

    monkeypatch.setattr(learn_module, "train_low_level", train_then_change)
    proc = run_semnet(
        "learn", "--ontology", ONTOLOGY, "--history", history, "--demo", demo,
        "--out", tmp_path / "n.yaml", "--jobs", jobs,
    )  # fmt: skip
    assert_one_line_error(proc, str(history), "changed while this command read it; nothing written")
    assert not (tmp_path / "n.yaml").exists()


def test_input_stamps_see_a_file_touched(tmp_path: Path) -> None:
    f = tmp_path / "f"
    f.write_text("a")
    stamps = InputStamps.of([f, "-"])
    stamps.check()
    os.utime(f, ns=(1, 1))
    with pytest.raises(SemnetError, match="changed while"):
        stamps.check()


# --------------------------------------------------------------------- outputs: names, folders, disks


def test_a_long_output_name_is_written(tmp_path: Path) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=1.0)
    out = tmp_path / ("h" * 245 + ".mcap")  # 250 bytes: the longest names still fit NAME_MAX
    run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--out", out, check=True)
    assert out.is_file() and [p.name for p in tmp_path.iterdir() if ".part" in p.name] == []


@pytest.mark.parametrize("command", ["record", "batch", "simulate"])
def test_a_failed_run_leaves_no_folder_it_made(tmp_path: Path, command: str) -> None:
    empty = tmp_path / "empty.mcap"
    write_raw_log(empty, [], seconds=0.0, cmd=None)
    deep = tmp_path / "new" / "deeper"
    if command == "record":
        proc = run_semnet(
            "record-history", "--ontology", ONTOLOGY, "-i", tmp_path / "missing.mcap", "--out", deep / "h.mcap"
        )
    elif command == "batch":
        bad = tmp_path / "bad.mcap"
        bad.write_bytes(b"not mcap")
        proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", bad, "--out-dir", deep)
    else:
        world = tmp_path / "w.yaml"
        world.write_text(WORLD.read_text(encoding="utf-8").replace("forward_speed:", "forward_speed: 1e300 #"))
        proc = run_semnet("simulate", "--world", world, "-s", "explore", "--out", deep / "r.mcap")
    assert proc.returncode == 2, proc.stderr
    assert not (tmp_path / "new").exists()


def test_an_absurd_world_number_is_a_one_line_error(tmp_path: Path) -> None:
    text = WORLD.read_text(encoding="utf-8")
    assert "forward_speed:" in text
    world = tmp_path / "w.yaml"
    world.write_text(text.replace("forward_speed:", "forward_speed: 1e300 #"), encoding="utf-8")
    proc = run_semnet("simulate", "--world", world, "-s", "explore", "--out", tmp_path / "r.mcap", "--duration", "2")
    assert_one_line_error(proc, "robot forward_speed must be at most 1e+06 in size")
    assert "overflow" not in proc.stderr and not (tmp_path / "r.mcap").exists()


@pytest.mark.parametrize("command", ["simulate", "perform"])
def test_a_world_that_is_a_pipe_is_refused_at_once(
    steady_workflow: SteadyWorkflow, tmp_path: Path, command: str
) -> None:
    fifo = tmp_path / "world.yaml"
    os.mkfifo(fifo)
    if command == "simulate":
        proc = run_semnet("simulate", "--world", fifo, "-s", "explore", "--out", tmp_path / "r.mcap")
    else:
        proc = run_semnet(
            "perform",
            "-n",
            steady_workflow.network,
            "--sim",
            fifo,
            "--situation",
            "red-ball",
            "--out",
            tmp_path / "r.mcap",
        )
    assert_one_line_error(proc, "is not a regular file (a pipe or a device); give a world file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world.yaml"]


def test_require_regular_names_a_folder(tmp_path: Path) -> None:
    with pytest.raises(SemnetError, match="is a folder; give a world file"):
        require_regular(tmp_path, "world")
    require_regular(tmp_path / "missing", "world")  # left to the reader, which names it


# --------------------------------------------------------------------- the lock


def test_a_command_waiting_for_the_lock_says_so(tmp_path: Path) -> None:
    target = tmp_path / "net.yaml"
    holder = os.open(tmp_path, os.O_RDONLY)
    fcntl.flock(holder, fcntl.LOCK_EX)
    waited: list[str] = []

    def release_later() -> None:
        while not waited:
            time.sleep(0.01)
        os.close(holder)

    thread = threading.Thread(target=release_later)
    thread.start()
    with locked(target, on_wait=lambda t: waited.append(str(t))) as ok:
        assert ok
    thread.join()
    assert waited == [str(target)]


def test_a_forked_child_does_not_hold_the_lock(tmp_path: Path) -> None:
    target = tmp_path / "net.yaml"
    ready, started = os.pipe()
    with locked(target):
        pid = os.fork()
        if pid == 0:  # the child outlives the lock's holder, as an orphaned worker would
            os.write(started, b"1")  # (the fork's hooks have run by now)
            time.sleep(30)
            os._exit(0)
        assert os.read(ready, 1) == b"1"
    try:
        probe = os.open(tmp_path, os.O_RDONLY)
        try:
            fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)  # BlockingIOError if the child held it
        finally:
            os.close(probe)
    finally:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
