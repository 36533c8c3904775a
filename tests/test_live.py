"""Live input survives its faults (docs/model.md §8, "Live input"): a malformed line is named
and skipped, a cut last line dropped, and what was recorded is kept; SIGINT, SIGTERM and SIGHUP
end a live recording, or a live perform --out, with a valid MCAP file and no .part file; any
other command a signal aborts leaves nothing behind."""

from __future__ import annotations

import fcntl
import io
import json
import os
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest
from conftest import HANG_GUARD_S, ROOT, assert_one_line_error
from hypothesis import given, settings
from hypothesis import strategies as st
from rawlogs import BLUE_BOX

from semnet_cli.io import jsonl as jsonl_module
from semnet_cli.io.jsonl import LineFaults, read_jsonl
from semnet_cli.io.mcap_log import read_messages, summarize

ONT = "ontologies/apartment.yaml"
SCAN = {"topic": "/rfid", "msg": {"tags": [BLUE_BOX]}}


def line(t: object, **extra: object) -> str:
    return json.dumps({"t": t, **SCAN, **extra}) + "\n"


def good(k: int) -> str:
    return line(k / 10)


BAD_LINES = {
    "not-json": "{oops\n",
    "nan-t": '{"t": NaN, "topic": "/rfid", "msg": {"tags": []}}\n',
    "infinite-t": '{"t": Infinity, "topic": "/rfid", "msg": {"tags": []}}\n',
    "negative-t": line(-1.0),
    "huge-t": line(1e300),
    "backwards-t": line(0.05),
    "boolean-t": line(True),
    "lone-surrogate-topic": '{"t": 0.35, "topic": "/rfid\\ud800", "msg": {"tags": []}}\n',
    "nan-in-message": '{"t": 0.35, "topic": "/rfid", "msg": {"strength": [NaN], "tags": ["x"]}}\n',
    "not-an-object": "[1, 2]\n",
    "huge-integer": '{"t": ' + "9" * 5000 + ', "topic": "/rfid", "msg": {}}\n',
}


@pytest.mark.parametrize("kind", sorted(BAD_LINES))
def test_a_malformed_line_is_named_skipped_and_the_rest_kept(tmp_path, semnet, kind):
    text = good(0) + good(1) + good(2) + BAD_LINES[kind] + good(4) + good(5)
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=text)
    assert proc.returncode == 0, proc.stderr
    warnings = [ln for ln in proc.stderr.splitlines() if "warning" in ln]
    assert len(warnings) == 1 and "<stdin>:4: " in warnings[0] and warnings[0].endswith("; line skipped")
    assert summarize(out).metadata["semnet.session"]["samples"] == "6"  # 0 .. 0.5 s at 10 Hz


def test_a_line_that_is_not_utf8_spoils_only_itself(tmp_path, semnet):
    text = (good(0) + good(1)).encode() + b'{"t": 0.2, "topic": "/rfid\xff", "msg": {}}\n' + good(3).encode()
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=text)
    assert proc.returncode == 0 and "<stdin>:3: not UTF-8 text; line skipped" in proc.stderr, proc.stderr
    assert summarize(out).metadata["semnet.session"]["samples"] == "4"


def test_an_over_long_line_is_skipped_without_holding_it(tmp_path, semnet, monkeypatch):
    monkeypatch.setattr(jsonl_module, "MAX_LINE_BYTES", 200)
    text = good(0) + line(0.1, pad="x" * 1000) + good(2)
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=text)
    assert proc.returncode == 0 and "<stdin>:2: line longer than 200 bytes; line skipped" in proc.stderr


def test_a_cut_last_line_is_dropped_with_a_warning(tmp_path, semnet):
    text = good(0) + good(1) + good(2)[:-9]  # the stream ended mid-line
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=text)
    assert proc.returncode == 0, proc.stderr
    assert "<stdin>:3: the last line is cut off (the input ended mid-line); line skipped" in proc.stderr
    assert summarize(out).metadata["semnet.session"]["samples"] == "2"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=good(0) + good(1)[:-1])
    assert proc.returncode == 0 and "warning" not in proc.stderr  # a whole last line without its newline is kept


@pytest.mark.parametrize("kind", ["nan-t", "infinite-t", "negative-t", "not-json"])
def test_a_stream_of_nothing_but_a_bad_line_is_one_line_exit_2_and_no_file(tmp_path, semnet, kind):
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=BAD_LINES[kind])
    assert_one_line_error(proc, "<stdin>:1:", "no valid /rfid message to perceive")
    assert not out.exists() and list(tmp_path.iterdir()) == []
    proc = semnet("perform", "--network", ONT, "--input", "-", input=BAD_LINES[kind])
    assert proc.returncode == 2


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(st.just(None), st.binary(max_size=40)), max_size=20))
def test_whatever_lines_come_the_good_ones_come_through(lines):
    """Good lines (None) among arbitrary bytes: never an exception, every good line in order,
    every other non-blank line counted as a fault."""
    text, expected, bad = b"", [], 0
    for k, item in enumerate(lines):
        if item is None:
            text += good(k).encode()
            expected.append(round(k / 10 * 1e9))
            continue
        item = item.replace(b"\n", b" ")
        text += item + b"\n"
        try:
            bad += bool(item.decode("utf-8").strip())
        except UnicodeDecodeError:
            bad += 1
    faults = LineFaults("<stdin>")
    assert [m.t_ns for m in read_jsonl(io.BytesIO(text), "<stdin>", faults)] == expected
    assert faults.count == bad


# ----------------------------------------------------------------------------- signals (real processes)


def _start(*args: object) -> subprocess.Popen[str]:
    exe = Path(sys.executable).parent / "semnet"
    return subprocess.Popen(
        [str(exe), *map(str, args)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        cwd=ROOT,
    )  # fmt: skip


def _wait_until_idle(proc: subprocess.Popen[str], folder: Path, deadline_s: float = HANG_GUARD_S) -> None:
    """Until the process is writing (its .part exists), has taken everything from its stdin,
    and sleeps waiting for more."""
    deadline = time.monotonic() + deadline_s
    buffered = bytearray(4)
    while time.monotonic() < deadline:
        assert proc.stdin is not None
        fcntl.ioctl(proc.stdin.fileno(), termios.FIONREAD, buffered)
        state = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        if list(folder.glob(".*.part")) and struct.unpack("i", buffered)[0] == 0 and state == "S":
            time.sleep(0.3)  # and still so a moment later
            fcntl.ioctl(proc.stdin.fileno(), termios.FIONREAD, buffered)
            if struct.unpack("i", buffered)[0] == 0:
                return
        time.sleep(0.05)
    raise AssertionError("the recorder never became idle")


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: s.name)
def test_a_signal_ends_a_live_recording_with_a_valid_log(tmp_path, signum):
    out = tmp_path / "h.mcap"
    proc = _start("record-history", "--ontology", ONT, "--input", "-", "--out", out)
    assert proc.stdin is not None
    proc.stdin.write("".join(good(k) for k in range(30)))
    proc.stdin.flush()
    _wait_until_idle(proc, tmp_path)
    os.kill(proc.pid, signum)
    _, err = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 0, err
    assert f"interrupted ({signum.name}): kept the 30 sample(s)" in err
    assert "30 samples at 10 Hz from 1 run(s), 30 RFID scans" in err  # the last sample kept, the scans counted
    assert summarize(out).metadata["semnet.session"]["samples"] == "30"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h.mcap"]


def test_ctrl_c_during_a_live_perform_keeps_what_was_performed(tmp_path, steady_workflow):
    out = tmp_path / "p.mcap"
    proc = _start("perform", "--network", steady_workflow.network, "--input", "-", "--out", out, "--json")
    assert proc.stdin is not None
    proc.stdin.write("".join(good(k) for k in range(20)))
    proc.stdin.flush()
    _wait_until_idle(proc, tmp_path)
    os.kill(proc.pid, signal.SIGINT)
    stdout, err = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 0, err
    assert "interrupted (SIGINT): performed the 20 sample(s) read" in err
    assert json.loads(stdout)["samples"] == 20
    contexts = [m for m in read_messages(out, ["/semnet/contexts"])]
    assert len(contexts) == 20 and sorted(p.name for p in tmp_path.iterdir()) == ["p.mcap"]


def test_a_signal_aborts_any_other_command_leaving_nothing(tmp_path):
    out = tmp_path / "raw.mcap"
    world = ROOT / "demos" / "moving_object" / "world.yaml"
    proc = _start("simulate", "--world", world, "--script", "explore", "--duration", "3600", "--out", out)
    deadline = time.monotonic() + HANG_GUARD_S
    while not list(tmp_path.glob(".*.part")) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert err.strip() == "semnet: interrupted (SIGTERM); nothing half-written was left"
    assert list(tmp_path.iterdir()) == []


def test_stdin_given_twice_is_refused_before_anything_is_read(tmp_path, semnet):
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "-i", "-", "-i", "-", "-o", out, input=good(0) + good(1))
    assert_one_line_error(proc, "--input - (stdin) can be given once")
    assert not out.exists()


@pytest.mark.parametrize("command", ["simulate", "record-history"])
def test_a_signal_while_a_writer_sets_up_leaves_no_part_file(tmp_path, monkeypatch, command):
    """The window the test above can hit by chance, hit on purpose: the signal arrives after
    the log's temporary file exists and before the ``with`` block that owns it (while the
    MCAP writer starts). The entry point removes what the abort left unfinished."""
    from conftest import run_semnet
    from mcap.writer import Writer

    from semnet_cli.io.stop import Interrupted

    def interrupted_start(self: Writer, *args: object, **kwargs: object) -> None:
        raise Interrupted(signal.SIGTERM)

    monkeypatch.setattr(Writer, "start", interrupted_start)
    out = tmp_path / "out.mcap"
    if command == "simulate":
        world = ROOT / "demos" / "moving_object" / "world.yaml"
        args: list[object] = ["simulate", "--world", world, "--script", "explore", "--duration", "5", "--out", out]
        proc = run_semnet(*args)
    else:
        proc = run_semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=good(0))
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr
    assert "nothing half-written was left" in proc.stderr
    assert list(tmp_path.iterdir()) == []
