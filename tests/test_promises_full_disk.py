"""A full disk (ENOSPC) is one line naming the output, whichever write meets it, and
leaves nothing behind: no temporary file, no folder made for the output (io/atomic.py,
io/mcap_log.py, io/ros2_bag.py). The disk is made full by a file object whose writes
fail after a few bytes, as a real full disk's do, so the test needs no small file system."""

from __future__ import annotations

import errno
from pathlib import Path
from typing import Any

import pytest
from conftest import assert_one_line_error, run_semnet
from rawlogs import ROOM_AND_SOFA, write_raw_log

from semnet_cli.io import atomic

ONTOLOGY = "ontologies/apartment.yaml"
WORLD = "demos/moving_object/world.yaml"


class _FullDisk:
    """A buffered file on a disk with room for ``room`` bytes: a write beyond the room
    fails, and so does closing it while the bytes that did not fit are still held (as
    Python's buffered files do on a full disk: the error comes again at close)."""

    def __init__(self, path: Path, room: int) -> None:
        self._file = path.open("wb")
        self._room = room
        self._held = 0

    def write(self, data: Any) -> int:
        taken = bytes(data[: self._room])
        self._room -= len(taken)
        self._file.write(taken)
        if len(taken) < len(data):
            self._held += len(data) - len(taken)
            raise OSError(errno.ENOSPC, "No space left on device")
        return len(data)

    def tell(self) -> int:
        return self._file.tell() + self._held

    def flush(self) -> None:
        if self._held:
            raise OSError(errno.ENOSPC, "No space left on device")

    def close(self) -> None:
        self._file.close()
        if self._held:
            raise OSError(errno.ENOSPC, "No space left on device")


def _fill_the_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    """From now on every file semnet writes takes 2,000 bytes, then the disk is full."""
    monkeypatch.setattr(atomic.AtomicFile, "open_binary", lambda self: _FullDisk(self.temp_path, 2000))


def _left(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("where", ["out.mcap", "new/deeper/out.mcap"])
def test_a_full_disk_while_recording_is_one_line_naming_the_session(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=20.0)
    _fill_the_disk(monkeypatch)
    out = tmp_path / "o" / where
    (tmp_path / "o").mkdir()
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--out", out)
    assert_one_line_error(proc, str(out), "no space left on the device")
    assert _left(tmp_path / "o") == []


def test_a_full_disk_in_a_batch_is_one_line_naming_the_session(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=20.0)
    _fill_the_disk(monkeypatch)
    proc = run_semnet("record-history", "--ontology", ONTOLOGY, "-i", raw, "--out-dir", tmp_path / "s" / "t")
    assert_one_line_error(proc, str(tmp_path / "s" / "t" / "raw.mcap"), "no space left on the device")
    assert not (tmp_path / "s").exists()


def test_a_full_disk_as_a_bag_closes_is_one_line_and_leaves_no_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rosbags.rosbag2 import Writer

    def full(self: Any) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Writer, "close", full)
    out = tmp_path / "new" / "run"
    proc = run_semnet(
        "simulate", "--world", WORLD, "-s", "explore", "--duration", "2", "--format", "ros2", "--out", out
    )
    assert_one_line_error(proc, str(out), "no space left on the device")
    assert _left(tmp_path) == []
