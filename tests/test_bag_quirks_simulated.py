"""The bag kinds of issue 21's table made from semnet's own simulated runs: the storage file
of a ``simulate --format ros2`` bag rewritten as other recorders write it (no channels in
the summary, no chunks, an empty LaserScan schema, another order of equal times, the laser
on /front/scan, record times 5-95 ms after the stamps), or its messages written as a ROS 1
MCAP file by mcap-ros1-support, gives the network and the perform ratios of the bag as
simulated (``--time header`` for the lagged one)."""

from __future__ import annotations

import contextlib
import io
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from bagfiles import quirky_mcap_writer
from mcap.reader import make_reader

from semnet_cli.cli import main

ONT = "ontologies/apartment.yaml"
WORLD = "demos/moving_object/world.yaml"
LASER = "sensor_msgs/msg/LaserScan"

pytestmark = pytest.mark.slow


def run(*args: object) -> int:
    return main([str(a) for a in args])


def _rewrite(
    source: Path,
    out: Path,
    *,
    summary_channels: bool = True,
    chunked: bool = True,
    empty_schema: str | None = None,
    reverse_ties: bool = False,
    rename: dict[str, str] | None = None,
    lag_ns: Callable[[int], int] | None = None,
) -> Path:
    """``source``'s messages, the same bytes, written again with a recorder's quirks."""
    with source.open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        items = [(schema, channel, message) for schema, channel, message in reader.iter_messages(log_time_order=False)]
    if reverse_ties:  # each time's messages in the opposite file order (a stable sort)
        items = sorted(reversed(items), key=lambda item: item[2].log_time)
    with out.open("wb") as g:
        writer = quirky_mcap_writer(g, chunked, summary_channels)
        writer.start(header.profile, "a recorder with quirks")
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        for i, (schema, channel, message) in enumerate(items):
            if channel.id not in channels:
                assert schema is not None
                if schema.id not in schemas:
                    empty = schema.name == empty_schema
                    schemas[schema.id] = writer.register_schema(
                        schema.name, "" if empty else schema.encoding, b"" if empty else schema.data
                    )
                topic = (rename or {}).get(channel.topic, channel.topic)
                channels[channel.id] = writer.register_channel(
                    topic, channel.message_encoding, schemas[schema.id], channel.metadata
                )
            log_time = message.log_time + (lag_ns(i) if lag_ns is not None else 0)
            writer.add_message(channels[channel.id], log_time, message.data, message.publish_time, message.sequence)
        writer.finish()
    return out


KINDS: dict[str, tuple[dict[str, Any], tuple[str, ...]]] = {
    "no-summary-channels": ({"summary_channels": False, "chunked": False}, ()),
    "no-summary-channels-chunked": ({"summary_channels": False}, ()),
    "empty-laser-schema": ({"empty_schema": LASER}, ()),
    "other-order-of-equal-times": ({"reverse_ties": True}, ()),
    "laser-on-front-scan": ({"rename": {"/scan": "/front/scan"}}, ()),
    "record-times-lag-5-95-ms": (
        {"lag_ns": lambda i: 5_000_000 + (i * 37_000_000) % 90_000_001},
        ("--time", "header"),
    ),
}


def _learn_and_perform(d: Path, history: Path, demo: Path, extra: tuple[str, ...] = ()) -> tuple[Any, Any]:
    """The network (less its session paths) and perform --json on the demonstration."""
    hs, ds, net = d / "h.mcap", d / "d.mcap", d / "n.yaml"
    assert run("record-history", "--ontology", ONT, "--rate", 2, "-i", history, "--out", hs, "-q", *extra) == 0
    demo_args = ("-b", "moving_object", "-i", demo, "--out", ds, "-q")
    assert run("record-demo", "--ontology", ONT, "--rate", 2, *demo_args, *extra) == 0
    assert run("learn", "--ontology", ONT, "--history", hs, "--demo", ds, "--out", net) == 0
    network = yaml.safe_load(net.read_text())
    for context in network["contexts"].values():
        context.pop("sessions", None)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert run("perform", "-n", net, "-i", demo, "--json", *extra) == 0
    return network, json.loads(out.getvalue())


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("simulated")
    history, demo = d / "history", d / "demo"
    assert run("simulate", "-w", WORLD, "-s", "explore", "--duration", 12, "--format", "ros2", "--out", history) == 0
    demo_args = ("-s", "moving-object", "--situation", "blue-box", "--duration", 30)
    assert run("simulate", "-w", WORLD, *demo_args, "--format", "ros2", "--out", demo) == 0
    return history, demo


@pytest.fixture(scope="module")
def plain(tmp_path_factory: pytest.TempPathFactory, simulated: tuple[Path, Path]) -> tuple[Any, Any]:
    """The network and perform summary of the bags as simulated: what every other kind must give."""
    return _learn_and_perform(tmp_path_factory.mktemp("plain"), *simulated)


def _as_ros1_mcap(bag: Path, out: Path) -> Path:
    """A rosbag2 folder's messages as a ROS 1 MCAP file (mcap-ros1-support): each message
    copied field by field into Noetic's type of the same name (a Header gains its seq)."""
    from bagfiles import write_ros1_mcap_messages

    noetic, ros = _noetic_messages(bag)
    write_ros1_mcap_messages(out, noetic, ros)
    with out.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and {c.message_encoding for c in summary.channels.values()} == {"ros1"}
    return out


def _noetic_messages(bag: Path) -> tuple[Any, list[tuple[str, str, int, Any]]]:
    """A rosbag2 folder's messages as Noetic's types of the same names (a Header gains its seq)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    noetic = get_typestore(Stores.ROS1_NOETIC)

    def convert(value: Any) -> Any:
        if not hasattr(value, "__dataclass_fields__"):
            return value
        cls = noetic.types[value.__msgtype__]
        names = [n for n in cls.__dataclass_fields__ if n != "__msgtype__"]
        return cls(**{n: convert(getattr(value, n)) if hasattr(value, n) else 0 for n in names})

    with AnyReader([bag]) as reader:
        return noetic, [
            (c.topic, c.msgtype, t_ns, convert(reader.deserialize(data, c.msgtype)))
            for c, t_ns, data in reader.messages()
        ]


def _as_ros1_bag(bag: Path, out: Path, compression: str) -> Path:
    """A rosbag2 folder's messages as a ROS 1 bag written by rosbags, its chunks compressed."""
    from bagfiles import write_ros1_bag

    return write_ros1_bag(out, *_noetic_messages(bag), compression=compression)


def _as_galactic_bag(bag: Path, out: Path) -> Path:
    """A rosbag2 folder's messages (the same CDR bytes) as Galactic's rosbag2 wrote them:
    bag version 5, sqlite3 storage, no message definitions (read with the standard types)."""
    import sqlite3

    from rosbags.highlevel import AnyReader

    out.mkdir()
    db = sqlite3.connect(out / "run_0.db3")
    db.executescript(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
        "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
        "data BLOB NOT NULL);"
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
    )
    topics: dict[str, tuple[int, str, int]] = {}
    times: list[int] = []
    with AnyReader([bag]) as reader:
        for c, t_ns, data in reader.messages():
            if c.topic not in topics:
                topics[c.topic] = (len(topics) + 1, c.msgtype, 0)
                db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (len(topics), c.topic, c.msgtype))
            number, msgtype, count = topics[c.topic]
            topics[c.topic] = (number, msgtype, count + 1)
            db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", (number, t_ns, data))
            times.append(t_ns)
    db.commit()
    db.close()
    span = {"nanoseconds": max(times) - min(times)}
    start = {"nanoseconds_since_epoch": min(times)}
    info = {
        "version": 5,
        "storage_identifier": "sqlite3",
        "duration": span,
        "starting_time": start,
        "message_count": len(times),
        "topics_with_message_count": [
            {
                "topic_metadata": {"name": t, "type": m, "serialization_format": "cdr", "offered_qos_profiles": ""},
                "message_count": n,
            }
            for t, (_, m, n) in topics.items()
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": ["run_0.db3"],
        "files": [{"path": "run_0.db3", "starting_time": start, "duration": span, "message_count": len(times)}],
    }
    (out / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}))
    return out


def _as_sqlite3_bag(bag: Path, out: Path, version: int) -> Path:
    """A rosbag2 folder's messages (the same CDR bytes) in sqlite3 storage of another bag version."""
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    with AnyReader([bag]) as reader, Writer(out, version=version, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conns: dict[str, Any] = {}
        for c, t_ns, data in reader.messages():
            if c.topic not in conns:
                conns[c.topic] = writer.add_connection(c.topic, c.msgtype, typestore=store)
            writer.write(conns[c.topic], t_ns, data)
    return out


#: The run written in other storages: by rosbags' writers as ROS 1 with compressed chunks and
#: as sqlite3 bag version 8, as Galactic wrote version 5, and by mcap-ros1-support as a ROS 1
#: MCAP file.
WRITERS: dict[str, Callable[[Path, Path], Path]] = {
    "ros1-bz2": lambda bag, out: _as_ros1_bag(bag, out.with_suffix(".bag"), "bz2"),
    "ros1-lz4": lambda bag, out: _as_ros1_bag(bag, out.with_suffix(".bag"), "lz4"),
    "sqlite3-v5-galactic": _as_galactic_bag,
    "sqlite3-v8": lambda bag, out: _as_sqlite3_bag(bag, out, 8),
    "ros1-mcap": lambda bag, out: _as_ros1_mcap(bag, out.with_suffix(".mcap")),
}


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_the_run_in_another_storage_gives_the_network_and_ratios_of_the_bag_as_simulated(
    tmp_path: Path, simulated: tuple[Path, Path], plain: tuple[Any, Any], kind: str
) -> None:
    history, demo = simulated
    other_h, other_d = WRITERS[kind](history, tmp_path / "h-other"), WRITERS[kind](demo, tmp_path / "d-other")
    assert _learn_and_perform(tmp_path, other_h, other_d) == plain


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_recorder_quirk_gives_the_network_and_ratios_of_the_bag_as_simulated(
    tmp_path: Path, simulated: tuple[Path, Path], plain: tuple[Any, Any], kind: str
) -> None:
    history, demo = simulated
    options, extra = KINDS[kind]
    (storage_h,), (storage_d,) = history.glob("*.mcap"), demo.glob("*.mcap")
    quirky_h = _rewrite(storage_h, tmp_path / "h-quirk.mcap", **options)
    quirky_d = _rewrite(storage_d, tmp_path / "d-quirk.mcap", **options)
    network, summary = _learn_and_perform(tmp_path, quirky_h, quirky_d, extra)
    assert network == plain[0]
    assert summary == plain[1]
