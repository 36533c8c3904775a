"""read_messages (io/mcap_log.py) reads chunks one after the other when they follow one
another in time, and must then give exactly the mcap library's log-time order: messages
out of order inside a chunk, ties, topic filters, overlapping chunks (the library's path)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from semnet_cli.io.mcap_log import read_messages


def write(path: Path, times: list[tuple[str, int]], compression: CompressionType, chunk_size: int) -> Path:
    with path.open("wb") as f:
        writer = Writer(f, compression=compression, chunk_size=chunk_size)
        writer.start()
        schema = writer.register_schema(name="s", encoding="jsonschema", data=b"{}")
        ids = {t: writer.register_channel(topic=t, message_encoding="json", schema_id=schema) for t in ("/a", "/b")}
        for k, (topic, t_ns) in enumerate(times):
            writer.add_message(ids[topic], log_time=t_ns, publish_time=t_ns, data=b'{"k":%d}' % k, sequence=k)
        writer.finish()
    return path


def library_order(path: Path, topics: list[str] | None) -> list[tuple[str, int, bytes]]:
    with path.open("rb") as f:
        return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages(topics=topics)]


@pytest.mark.parametrize("compression", [CompressionType.ZSTD, CompressionType.NONE])
@pytest.mark.parametrize("shape", ["sorted", "jitter", "overlapping"])
def test_reader_gives_the_library_order(tmp_path: Path, compression: CompressionType, shape: str) -> None:
    rng = random.Random(7)
    times = [(rng.choice(["/a", "/b"]), 10 * k) for k in range(600)]
    if shape == "jitter":  # out of order within a chunk, with ties
        times = [(topic, t + rng.choice([-15, 0, 0, 5])) for topic, t in times]
    elif shape == "overlapping":  # later chunks reach back before earlier ones
        times = [(topic, (t * 7919) % 5000) for topic, t in times]
    path = write(tmp_path / "log.mcap", times, compression, chunk_size=512)
    for topics in (None, ["/a"], ["/b", "/a"], ["/c"]):
        got = [(m.topic, m.t_ns, m.data) for m in read_messages(path, topics)]
        assert got == library_order(path, topics)


@pytest.mark.parametrize("chunk_size", [512, 1 << 20])
def test_chunks_in_turn_give_the_library_order(tmp_path: Path, chunk_size: int) -> None:
    """The path that reads chunk after chunk (io/mcap_log._iter_chunks_in_turn) is taken
    when the chunks follow one another in time, and sorts a chunk whose messages are out
    of order (one chunk holding the whole jittered log, ties included)."""
    from semnet_cli.io import mcap_log

    rng = random.Random(11)
    times = [(rng.choice(["/a", "/b"]), 100 + 10 * k) for k in range(600)]
    if chunk_size > 512:
        times = [(topic, t + rng.choice([-25, 0, 0, 5])) for topic, t in times]
    path = write(tmp_path / "log.mcap", times, CompressionType.ZSTD, chunk_size=chunk_size)
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and mcap_log._chunks_follow_in_time(summary.chunk_indexes)
    assert (len(summary.chunk_indexes) > 1) == (chunk_size == 512)
    for topics in (None, ["/a"], ["/c"]):
        got = [(m.topic, m.t_ns, m.data) for m in read_messages(path, topics)]
        assert got == library_order(path, topics)


def test_fast_message_writing_writes_the_librarys_bytes(tmp_path: Path) -> None:
    from semnet_cli.io.mcap_log import LogWriter
    from semnet_cli.io.messages import encode_json

    rng = random.Random(3)
    messages = [
        (
            rng.choice(["/a", "/b", "/c"] if k < 1500 else ["/a", "/b", "/c", "/d"]),
            1000 * k + rng.choice([0, 0, 1700]),
            {"k": k, "x": "y" * rng.randrange(0, 3000)},
        )
        for k in range(3000)
    ]
    paths = []
    for fast, many in ((True, False), (False, False), (True, True), (False, True)):
        path = tmp_path / f"{fast}{many}.mcap"
        with LogWriter(path) as log:
            if not fast:
                log._fast = None
            assert fast == (log._fast is not None)
            if many:  # in windows of 0-7 messages, new topics among them
                k = 0
                while k < len(messages):
                    size = rng.randrange(0, 8)
                    window = [(topic, t_ns, encode_json(msg)) for topic, t_ns, msg in messages[k : k + size]]
                    log.write_many(iter(window))
                    k += size
            else:
                for topic, t_ns, msg in messages:
                    log.write(topic, t_ns, msg)
            log.add_metadata("m", {"a": "b"})
            assert log.message_count == len(messages)
        paths.append(path.read_bytes())
    assert paths[0] == paths[1] == paths[2] == paths[3]
    with (tmp_path / "TrueTrue.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and len(summary.chunk_indexes) > 2  # the chunk boundaries are the library's too
