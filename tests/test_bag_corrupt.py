"""Corrupt bags (docs/model.md §8): each is one line naming the file, the topic and the
message's time, exit 2, with nothing written; inf and NaN are written as null and read back
by every command."""

from __future__ import annotations

import os
import sqlite3
import struct
import threading
from pathlib import Path

import numpy as np
import pytest
from bagfiles import write_bag
from test_bags import DEMO, HISTORY, ONT, STORE, _cdr, _mcap_with, learn, one_line_error, run

from semnet_cli.io.mcap_log import read_messages

T = STORE.types
RFID_DEF, RFID = _cdr("std_msgs/msg/String", T["std_msgs/msg/String"](data="E200-0001,E200-1001"))


def _scan(ranges: np.ndarray, angle_min: float = -1.0, range_max: float = 8.0) -> bytes:
    header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser")
    scan = T["sensor_msgs/msg/LaserScan"](
        header=header,
        angle_min=angle_min,
        angle_max=1.0,
        angle_increment=0.5,
        time_increment=0.0,
        scan_time=0.1,
        range_min=0.05,
        range_max=range_max,
        ranges=ranges.astype(np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )
    return _cdr("sensor_msgs/msg/LaserScan", scan)[1]


GOOD_SCAN = _scan(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
SCAN_MSGDEF = STORE.generate_msgdef("sensor_msgs/msg/LaserScan", ros_version=2)[0].encode()

#: (name, rfid payload, scan schema, scan payload, expected fragments)
CASES = {
    "cdr-truncated": (RFID[:6], SCAN_MSGDEF, GOOD_SCAN, ("/rfid", "not a valid CDR std_msgs/msg/String")),
    "empty-blob": (b"", SCAN_MSGDEF, GOOD_SCAN, ("/rfid", "encapsulation")),
    "string-length-2^32-16": (
        RFID[:4] + struct.pack("<I", 4_294_967_280) + b"abc",
        SCAN_MSGDEF,
        GOOD_SCAN,
        ("/rfid", "4294967280"),
    ),
    "bad-utf8": (RFID[:4] + struct.pack("<I", 3) + b"\xff\xfe\x00", SCAN_MSGDEF, GOOD_SCAN, ("/rfid", "utf-8")),
    "schema-lies": (RFID, SCAN_MSGDEF, RFID, ("/scan", "not a valid CDR sensor_msgs/msg/LaserScan")),
    "scan-cut-short": (RFID, SCAN_MSGDEF, GOOD_SCAN[:60], ("/scan", "LaserScan")),
}


def _log(tmp_path: Path, rfid: bytes, scan_def: bytes, scan: bytes) -> Path:
    return _mcap_with(
        tmp_path / "bad.mcap",
        [
            ("/rfid", "cdr", "std_msgs/msg/String", "ros2msg", RFID_DEF, [RFID, RFID, rfid]),
            ("/scan", "cdr", "sensor_msgs/msg/LaserScan", "ros2msg", scan_def, [scan]),
        ],
    )


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_corrupt_payload_is_one_line_naming_file_topic_and_time(tmp_path, capsys, case):
    rfid, scan_def, scan, fragments = CASES[case]
    log = _log(tmp_path, rfid, scan_def, scan)
    out = tmp_path / "s.mcap"
    code = run("record-history", "--ontology", ONT, "-i", log, "--out", out)
    line = one_line_error(capsys, code, str(log), *fragments)
    assert " s: " in line  # the message's time
    assert not out.exists() and not list(tmp_path.glob("*.part"))
    code = run("show", ONT, "--activation", log, "-o", tmp_path / "f.dot")
    one_line_error(capsys, code, str(log), *fragments)


def test_a_garbage_schema_is_one_line(tmp_path, capsys):
    log = _log(tmp_path, RFID, b"float32[ ranges\n}}} not a msg", GOOD_SCAN)
    code = run("record-history", "--ontology", ONT, "-i", log, "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, str(log), "/scan", "ros2msg definition does not parse")


@pytest.mark.parametrize(
    ("stored", "fragment"), [("'12:00:00'", "'12:00:00' is not a time"), ("-5", "-5 is not a time")]
)
def test_sqlite3_times_that_are_text_or_negative_are_one_line(tmp_path, capsys, stored, fragment):
    bag = write_bag(tmp_path / "h", HISTORY, "sqlite3")
    (db,) = bag.glob("*.db3")
    with sqlite3.connect(db) as con:
        con.execute(f"UPDATE messages SET timestamp = {stored} WHERE id = 7")
    code = run("record-history", "--ontology", ONT, "-i", bag, "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, str(bag), fragment)
    code = run("inspect", bag)
    assert code in (0, 2)


def test_a_metadata_syntax_error_is_one_line(tmp_path, capsys):
    bag = write_bag(tmp_path / "h", HISTORY)
    meta = bag / "metadata.yaml"
    meta.write_text(meta.read_text().replace("  version:", "  version: [", 1))
    code = run("record-history", "--ontology", ONT, "-i", bag, "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, "metadata.yaml:")


def test_a_fifo_as_storage_file_is_refused_before_opening(tmp_path, capsys):
    bag = write_bag(tmp_path / "h", HISTORY)
    (storage,) = bag.glob("*.mcap")
    storage.unlink()
    os.mkfifo(storage)
    out = tmp_path / "s.mcap"
    result: list[int] = []
    worker = threading.Thread(
        target=lambda: result.append(run("record-history", "--ontology", ONT, "-i", bag, "--out", out))
    )
    worker.start()
    worker.join(60)
    if worker.is_alive():  # release the reader so that the test ends, then fail
        with open(storage, "wb"):
            pass
        worker.join()
        pytest.fail("reading a bag whose storage file is a FIFO hung")
    one_line_error(capsys, result[0], str(storage), "not a regular file")
    assert not out.exists() and not list(tmp_path.glob(".*part*")) and not list(tmp_path.glob("*.part"))


def test_inf_and_nan_are_written_as_null_and_read_back_by_every_command(tmp_path, capsys):
    nan_scan = _scan(np.array([1.0, np.nan, np.inf, -np.inf, 5.0]), angle_min=float("nan"), range_max=float("inf"))
    log = _mcap_with(
        tmp_path / "nan.mcap",
        [
            ("/rfid", "cdr", "std_msgs/msg/String", "ros2msg", RFID_DEF, [RFID]),
            ("/scan", "cdr", "sensor_msgs/msg/LaserScan", "ros2msg", SCAN_MSGDEF, [nan_scan, GOOD_SCAN]),
        ],
    )
    d = tmp_path / "d.mcap"
    assert run("record-demo", "--ontology", ONT, "-b", "moving_object", "-i", log, "--out", d) == 0
    scans = [m.msg for m in read_messages(d, ["/scan"])]
    nulls = {"ranges": [1.0, None, None, None, 5.0], "angle_min": None, "angle_increment": 0.5, "range_max": None}
    assert scans[0] == nulls
    learn(tmp_path, write_bag(tmp_path / "hb", HISTORY), write_bag(tmp_path / "db", DEMO), "net")
    out = tmp_path / "p.mcap"
    assert run("perform", "-n", tmp_path / "net.yaml", "-i", log, "--out", out) == 0
    assert [m.msg for m in read_messages(out, ["/scan"])][:1] in ([], [nulls])
    capsys.readouterr()
    assert run("perform", "-n", tmp_path / "net.yaml", "-i", d, "--json") == 0  # the session log read back
    assert run("record-history", "--ontology", ONT, "-i", d, "--out", tmp_path / "again.mcap") == 0
