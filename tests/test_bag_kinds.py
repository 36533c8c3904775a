"""Bags written by the tools robots use (docs/model.md §8), each learned as the same run logged
as JSON: ROS 1 MCAP (mcap-ros1-support), ROS 2 MCAP (mcap-ros2-support), MCAP whose summary
names no channel, channels with an empty schema; roles bound by type; one order for equal
times; ``--time header`` against transport latency.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from bagfiles import scenario, write_bag, write_json_log, write_mcap_raw, write_mcap_ros1, write_mcap_ros2
from rawlogs import BLUE_BOX, ROOM_AND_SOFA
from test_bags import DEMO, HISTORY, ONT, learn, one_line_error, run

from semnet_cli.io.bags import ordered, tie_ranks
from semnet_cli.io.mcap_log import read_messages

LASER = "sensor_msgs/msg/LaserScan"


@pytest.fixture(scope="module")
def json_contexts(tmp_path_factory: pytest.TempPathFactory) -> dict:
    d = tmp_path_factory.mktemp("json")
    return learn(d, write_json_log(d / "h.mcap", HISTORY), write_json_log(d / "d.mcap", DEMO), "json")


WRITERS = {
    "ros1-mcap": lambda path, msgs: write_mcap_ros1(path, msgs),
    "ros2-mcap": lambda path, msgs: write_mcap_ros2(path, msgs),
    "no-summary-channels": lambda path, msgs: write_mcap_raw(path, msgs, summary_channels=False, chunked=False),
    "no-summary-channels-chunked": lambda path, msgs: write_mcap_raw(path, msgs, summary_channels=False),
    "empty-laser-schema": lambda path, msgs: write_mcap_raw(path, msgs, empty_schemas=(LASER,)),
    "empty-schemas-jazzy": lambda path, msgs: write_mcap_raw(
        path,
        msgs,
        empty_schemas=(LASER, "std_msgs/msg/String", "geometry_msgs/msg/Twist", "geometry_msgs/msg/PoseStamped"),
        metadata={"rosbag2": {"ros_distro": "jazzy"}},
    ),
}


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_each_bag_kind_learns_the_same_contexts_as_json(tmp_path, json_contexts, kind):
    write = WRITERS[kind]
    h, d = write(tmp_path / "h.mcap", HISTORY), write(tmp_path / "d.mcap", DEMO)
    assert learn(tmp_path, h, d, "bag") == json_contexts


def test_an_empty_schema_in_a_rosbag2_folder_falls_back_to_the_distro_types(tmp_path, json_contexts):
    """rosbags' reader keeps no standard types once one connection has a definition: the
    LaserScan connection without one is read with Humble's."""
    h, d = write_bag(tmp_path / "h", HISTORY), write_bag(tmp_path / "d", DEMO)
    for bag in (h, d):
        (storage,) = bag.glob("*.mcap")
        storage.write_bytes(_blank_schema(storage, LASER))
    assert learn(tmp_path, h, d, "bag") == json_contexts


def _blank_schema(path: Path, name: str) -> bytes:
    """The MCAP file rewritten with ``name``'s schema emptied (as Humble's rosbag2 writes it)."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    out = path.with_suffix(".tmp")
    with path.open("rb") as f, out.open("wb") as g:
        reader = make_reader(f)
        writer = Writer(g)
        header = reader.get_header()
        writer.start(header.profile, header.library)
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        for schema, channel, message in reader.iter_messages():
            if channel.id not in channels:
                if schema.id not in schemas:
                    empty = schema.name == name
                    data = b"" if empty else schema.data
                    schemas[schema.id] = writer.register_schema(schema.name, "" if empty else schema.encoding, data)
                channels[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata
                )
            writer.add_message(channels[channel.id], message.log_time, message.data, message.publish_time)
        writer.finish()
    data = out.read_bytes()
    out.unlink()
    return data


# ----------------------------------------------------------------------------- roles by type


def test_the_one_laser_scan_topic_is_the_scan_role_and_it_is_said(tmp_path, json_contexts, capsys):
    h = write_bag(tmp_path / "h", HISTORY, topics={"scan": "/front/scan"})
    d = write_bag(tmp_path / "d", DEMO, topics={"scan": "/front/scan"})
    assert learn(tmp_path, h, d, "front") == json_contexts
    err = capsys.readouterr().err
    assert "scan read from /front/scan, the one sensor_msgs/msg/LaserScan topic" in err
    assert {"/scan"} <= {m.topic for m in read_messages(tmp_path / "front-d.mcap")}


def test_several_laser_scan_topics_and_no_scan_is_a_one_line_error(tmp_path, capsys):
    from bagfiles import ros_messages
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Ros2Writer

    store, ros = ros_messages(HISTORY, topics={"scan": "/front/scan"})
    bag = tmp_path / "two"
    with Ros2Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns: dict[str, object] = {}
        for topic, msgtype, t_ns, msg in ros:
            for name in [topic, "/rear/scan"] if topic == "/front/scan" else [topic]:
                if name not in conns:
                    conns[name] = writer.add_connection(name, msgtype, typestore=store)
                writer.write(conns[name], t_ns, store.serialize_cdr(msg, msgtype))
    out = tmp_path / "s.mcap"
    code = run("record-history", "--ontology", ONT, "-i", bag, "--out", out)
    one_line_error(capsys, code, str(bag), "scan: no /scan", "/front/scan (sensor_msgs/msg/LaserScan)", "/rear/scan")
    assert not out.exists()
    assert run("record-history", "--ontology", ONT, "-i", bag, "--topic", "scan=/rear/scan", "--out", out) == 0
    assert run("inspect", bag, "--json") == 0
    roles = {t: v["role"] for t, v in json.loads(capsys.readouterr().out)["topics"].items()}
    assert roles["/front/scan"].startswith("scan?") and "--topic scan=/front/scan" in roles["/rear/scan"]


# ----------------------------------------------------------------------------- order and time


def _network(d: Path, history: Path, demo: Path, name: str, *extra: object) -> dict:
    """The whole learned network (the low-level library too), less the session paths."""
    learn(d, history, demo, name, *extra)
    doc = yaml.safe_load((d / f"{name}.yaml").read_text())
    for context in doc["contexts"].values():
        context.pop("sessions", None)
    return doc["contexts"]


def test_equal_times_in_another_file_order_learn_the_same_network(tmp_path):
    a = _network(
        tmp_path, write_mcap_raw(tmp_path / "h1.mcap", HISTORY), write_mcap_raw(tmp_path / "d1.mcap", DEMO), "a"
    )
    b = _network(
        tmp_path,
        write_mcap_raw(tmp_path / "h2.mcap", HISTORY, reverse_ties=True),
        write_mcap_raw(tmp_path / "d2.mcap", DEMO, reverse_ties=True),
        "b",
    )
    assert a == b
    assert (tmp_path / "a-d.mcap").read_bytes() != b"" and _bodies(tmp_path / "a-d.mcap") == _bodies(
        tmp_path / "b-d.mcap"
    )


def _bodies(session: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.t_ns, m.data) for m in read_messages(session)]


def test_the_order_of_equal_times_is_time_role_topic_payload():
    messages = [  # in record-time order, as every reader gives them; equal times in any order
        ("/rfid", 3, b"", None),
        ("/scan", 5, b"b", None),
        ("/cmd", 5, b"z", None),
        ("/scan", 5, memoryview(b"a"), None),
        ("/cmd", 7, b"", None),
    ]
    assert list(ordered(messages, None, "x")) == [
        ("/rfid", 3, b""),
        ("/cmd", 5, b"z"),
        ("/scan", 5, b"a"),
        ("/scan", 5, b"b"),
        ("/cmd", 7, b""),
    ]
    # roles before topic names: the sensors, then the command (as semnet's own logs are written)
    ranks = tie_ranks({"/rfid": "rfid", "/cmd": "cmd", "/scan": "scan"})
    with_other = [*messages[:2], ("/other", 5, b"", None), *messages[2:]]
    expected = [("/rfid", 3), ("/scan", 5), ("/scan", 5), ("/cmd", 5), ("/other", 5), ("/cmd", 7)]
    assert [m[:2] for m in ordered(with_other, None, "x", ranks=ranks)] == expected
    assert [m[:2] for m in ordered(with_other, lambda m: m[1], "x", 100, ranks)] == expected  # (the heap's path)
    assert [m[2] for m in ordered(with_other, None, "x", ranks=ranks)][1:3] == [b"a", b"b"]
    # header times up to the window before the record time are put in their place; further is an error
    stamped = [("/a", 100, b"", None), ("/b", 150, b"", None), ("/c", 400, b"", None)]
    stamps = {"/a": 90, "/b": 60, "/c": 395}
    assert [m[0] for m in ordered(stamped, lambda m: stamps[m[0]], "x", 100)] == ["/b", "/a", "/c"]
    with pytest.raises(Exception, match="more than 1e-07 s before its record time"):
        list(ordered([*stamped, ("/d", 500, b"", None)], lambda m: {**stamps, "/d": 10}[m[0]], "x", 100))


LAGS = [5_000_000 + (i * 37_000_000) % 90_000_001 for i in range(10_000)]  # 5-95 ms


def test_time_header_undoes_transport_latency(tmp_path, capsys):
    def lag(i: int) -> int:
        return LAGS[i % len(LAGS)]

    plain = _network(
        tmp_path, write_mcap_ros2(tmp_path / "h.mcap", HISTORY), write_mcap_ros2(tmp_path / "d.mcap", DEMO), "plain"
    )
    late_h = write_mcap_ros2(tmp_path / "hl.mcap", HISTORY, lag_ns=lag)
    late_d = write_mcap_ros2(tmp_path / "dl.mcap", DEMO, lag_ns=lag)
    assert _network(tmp_path, late_h, late_d, "header", "--time", "header") == plain
    assert _bodies(tmp_path / "header-d.mcap") == _bodies(tmp_path / "plain-d.mcap")
    record = _bodies_after(tmp_path, late_d)
    assert record != _bodies(tmp_path / "plain-d.mcap")  # record times: the lag is in the session
    net = tmp_path / "plain.yaml"
    summaries = []
    for demo, extra in ((tmp_path / "d.mcap", ()), (late_d, ("--time", "header"))):
        capsys.readouterr()
        assert run("perform", "-n", net, "-i", demo, "--json", *extra) == 0
        summaries.append(json.loads(capsys.readouterr().out))
    assert summaries[0] == summaries[1]
    assert run("show", ONT, "--activation", late_d, "--time", "header", "-o", tmp_path / "f.dot") == 0


def _bodies_after(d: Path, demo: Path) -> list[tuple[str, int, bytes]]:
    out = d / "rec-d.mcap"
    assert run("record-demo", "--ontology", ONT, "--rate", 2, "-b", "moving_object", "-i", demo, "--out", out) == 0
    return _bodies(out)


def test_time_option_is_checked(tmp_path, capsys):
    bag = write_bag(tmp_path / "h", HISTORY)
    code = run("record-history", "--ontology", ONT, "-i", bag, "--time", "publish", "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, "--time publish", "record or header")


def test_header_stamps_on_another_clock_are_one_line(tmp_path, capsys):
    sim_time = scenario([*ROOM_AND_SOFA, BLUE_BOX], 4.0, start_ns=0)  # stamps from 0 (sim time) ...
    bag = tmp_path / "sim.mcap"
    write_mcap_ros2(bag, sim_time, lag_ns=lambda i: 1_718_000_000 * 10**9)  # ... recorded on the wall clock
    out = tmp_path / "s.mcap"
    assert run("record-history", "--ontology", ONT, "-i", bag, "--out", out) == 0
    capsys.readouterr()
    code = run("record-history", "--ontology", ONT, "-i", bag, "--time", "header", "--out", tmp_path / "x.mcap")
    one_line_error(capsys, code, str(bag), "before its record time", "--time record")
    assert not (tmp_path / "x.mcap").exists()
    assert math.isfinite(1.0)


# ----------------------------------------------------------------------------- RFID strength


def test_rfid_strings_carry_strength_as_tag_rssi_items():
    from semnet_cli.io.normalize import rfid_items, rssi_strength

    assert rfid_items("E200-1:-30, E200-2:-55 E200-3:-80,E200-4:-95") == {
        "tags": ["E200-1", "E200-2", "E200-3", "E200-4"],
        "strength": [1.0, 0.5, 0.0, 0.0],
    }
    assert rfid_items("E200-1,E200-2") == {"tags": ["E200-1", "E200-2"]}
    assert rssi_strength(-40.0) == 0.8 and rssi_strength(-20.0) == 1.0
    for text in ("E200-1:-40,E200-2", "E200-1:strong", ":-40", "E200-1:nan"):
        with pytest.raises(ValueError, match="TAG:RSSI"):
            rfid_items(text)


def test_a_simulated_run_as_a_bag_perceives_exactly_what_its_json_log_does(tmp_path, semnet):
    """The strengths travel in the bag's /rfid String: the activation of every sample (and
    so recognition timing and node statistics) is the JSON log's."""
    world = "demos/moving_object/world.yaml"
    json_log, bag = tmp_path / "run.mcap", tmp_path / "run"
    for fmt, out in (("mcap", json_log), ("ros2", bag)):
        semnet("simulate", "-w", world, "-s", "explore", "--duration", 8, "--format", fmt, "--out", out, check=True)
    sessions = []
    for name, source in (("j", json_log), ("b", bag)):
        out = tmp_path / f"{name}-h.mcap"
        assert run("record-history", "--ontology", ONT, "-i", source, "--out", out) == 0
        sessions.append(out)
    reads = [[_no_empty_strength(m.msg) for m in read_messages(s, ["/rfid"])] for s in sessions]
    assert reads[0] == reads[1] and any("strength" in r for r in reads[0])
    acts = [[m.msg for m in read_messages(s, ["/semnet/activation"])] for s in sessions]
    assert acts[0] == acts[1]


def _no_empty_strength(msg: dict) -> dict:
    """An empty read cycle: no tags, and the JSON log's empty strength list (the String has none)."""
    return {"tags": []} if msg == {"tags": [], "strength": []} else msg


def test_a_custom_reader_message_is_read_by_its_field_names(tmp_path, json_contexts):
    """A TagReads message (ids, rssi in dBm) needs no map: tags from ids, strength from rssi."""
    h = write_bag(tmp_path / "h", HISTORY, custom_rfid=True)
    d = write_bag(tmp_path / "d", DEMO, custom_rfid=True)
    out = tmp_path / "s.mcap"
    assert run("record-demo", "--ontology", ONT, "-b", "moving_object", "-i", d, "--out", out) == 0
    first = next(m.msg for m in read_messages(out, ["/rfid"]))
    assert first == {"tags": [*ROOM_AND_SOFA, BLUE_BOX], "strength": [0.8, 0.8, 0.8]}  # -40 dBm
    assert (
        learn(tmp_path, h, d, "reader")["moving_object"]["nodes"].keys()
        == json_contexts["moving_object"]["nodes"].keys()
    )


# ----------------------------------------------------------------------------- Foxglove's laser scan


def _schemas(log: Path) -> dict[str, tuple[str, dict]]:
    from mcap.reader import make_reader

    with log.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return {
        c.topic: (summary.schemas[c.schema_id].name, json.loads(summary.schemas[c.schema_id].data))
        for c in summary.channels.values()
    }


def test_session_logs_and_perform_logs_keep_the_foxglove_laser_scan(tmp_path, semnet):
    from semnet_cli.io.foxglove import FOXGLOVE_LASER_SCAN_SCHEMA

    world = "demos/moving_object/world.yaml"
    sim = tmp_path / "run.mcap"
    semnet("simulate", "-w", world, "-s", "explore", "--duration", 3, "--out", sim, check=True)
    bag = write_bag(tmp_path / "bag", DEMO)
    logs = []
    for name, source in (("sim", sim), ("bag", bag)):
        out = tmp_path / f"{name}-d.mcap"
        assert run("record-demo", "--ontology", ONT, "-b", "moving_object", "-i", source, "--out", out) == 0
        logs.append(out)
    learn(tmp_path, write_bag(tmp_path / "hb", HISTORY), write_bag(tmp_path / "db", DEMO), "net")
    for name, source in (("sim", sim), ("bag", bag)):
        out = tmp_path / f"{name}-p.mcap"
        assert run("perform", "-n", tmp_path / "net.yaml", "-i", source, "--out", out) == 0
        logs.append(out)
    for log in logs:
        assert _schemas(log)["/scan/foxglove"] == ("foxglove.LaserScan", FOXGLOVE_LASER_SCAN_SCHEMA), log
    scans = [m.msg for m in read_messages(logs[1], ["/scan/foxglove"])]
    assert len(scans) == 61 and scans[0]["frame_id"] == "laser"
    assert scans[0]["ranges"] == [1.0, 2.5, 0.999, None, 7.25]
    assert (scans[0]["start_angle"], scans[0]["end_angle"]) == (-1.0, 1.0)
