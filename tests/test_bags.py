"""ROS 2 and ROS 1 bags read directly, with a topic map (docs/model.md §8).

Bags are written with rosbags' own writers; every workflow run on them must give the same
contexts as the same runs logged as semnet's JSON; each bad input is one line, exit 2.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from bagfiles import TAG_READS, scenario, write_bag, write_json_log
from hypothesis import given
from hypothesis import strategies as st
from mcap.writer import Writer as McapWriter
from rawlogs import BLUE_BOX, ROOM_AND_SOFA
from rosbags.typesys import Stores, get_typestore

from semnet_cli.cli import main
from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import LogWriter, read_messages
from semnet_cli.io.normalize import f32, f32_list, split_tags
from semnet_cli.io.topic_map import build_topic_map, parse_topic_option

ONT = "ontologies/apartment.yaml"
STORE = get_typestore(Stores.ROS2_HUMBLE)
HISTORY = scenario(ROOM_AND_SOFA, 4.0)
DEMO = scenario([*ROOM_AND_SOFA, BLUE_BOX], 6.0)


def run(*args: object) -> int:
    return main([str(a) for a in args])


def one_line_error(capsys: pytest.CaptureFixture[str], code: int, *fragments: str) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("semnet: error: "), err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


def learn(d: Path, history: Path, demo: Path, name: str, *extra: object) -> dict:
    hs, ds, net = d / f"{name}-h.mcap", d / f"{name}-d.mcap", d / f"{name}.yaml"
    assert run("record-history", "--ontology", ONT, "--rate", 2, "-i", history, "--out", hs, *extra) == 0
    assert (
        run("record-demo", "--ontology", ONT, "--rate", 2, "-b", "moving_object", "-i", demo, "--out", ds, *extra) == 0
    )
    assert run("learn", "--ontology", ONT, "--history", hs, "--demo", ds, "--out", net, "--replace") == 0
    contexts = yaml.safe_load(net.read_text())["contexts"]
    for context in contexts.values():
        context.pop("sessions", None)
        context.pop("psl", None)  # the low-level library: actions named in JSON /cmd are not in a Twist
    return contexts


@pytest.fixture(scope="module")
def json_contexts(tmp_path_factory: pytest.TempPathFactory) -> dict:
    d = tmp_path_factory.mktemp("json")
    return learn(d, write_json_log(d / "h.mcap", HISTORY), write_json_log(d / "d.mcap", DEMO), "json")


def _bag_path(d: Path, name: str, storage: str) -> Path:
    return d / (f"{name}.bag" if storage == "ros1" else name)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3", "ros1"])
@pytest.mark.parametrize("rfid_style", ["cycle", "per_tag", "spaces"])
def test_bags_learn_the_same_context_as_json_logs(tmp_path, json_contexts, storage, rfid_style):
    h = write_bag(_bag_path(tmp_path, "h", storage), HISTORY, storage, rfid_style=rfid_style)
    d = write_bag(_bag_path(tmp_path, "d", storage), DEMO, storage, rfid_style=rfid_style)
    contexts = learn(tmp_path, h, d, "bag")
    assert contexts == json_contexts
    assert {"box1", "blue"} <= {n for n, row in contexts["moving_object"]["nodes"].items() if row["kept"]}


def test_renamed_topics_with_topic_options_and_perform(tmp_path, json_contexts, capsys):
    renamed = {"rfid": "/reader/tags", "cmd": "/base/cmd", "scan": "/front_laser"}
    h = write_bag(tmp_path / "h", HISTORY, topics=renamed)
    d = write_bag(tmp_path / "d", DEMO, topics=renamed)
    options = [f"--topic={role}={topic}" for role, topic in renamed.items()]
    assert learn(tmp_path, h, d, "renamed", *options) == json_contexts
    session = tmp_path / "renamed-d.mcap"
    topics = {m.topic for m in read_messages(session)}
    assert {"/rfid", "/cmd", "/scan", "/pose"} <= topics and "/reader/tags" not in topics
    capsys.readouterr()
    assert (
        run("perform", "-n", tmp_path / "renamed.yaml", "-i", d, *options, "--json", "--expect", "moving_object") == 0
    )
    summary = json.loads(capsys.readouterr().out)
    assert summary["contexts"]["moving_object"]["triggered"]


def test_session_logs_from_bags_are_semnet_json_and_store_the_map(tmp_path):
    bag = write_bag(tmp_path / "d", DEMO, bool_gripper=True)
    out = tmp_path / "s.mcap"
    assert run("record-demo", "--ontology", ONT, "-b", "moving_object", "-i", bag, "--out", out) == 0
    from mcap.reader import make_reader

    with out.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        assert {c.message_encoding for c in summary.channels.values()} == {"json"}
        for _, _, message in reader.iter_messages():
            assert isinstance(json.loads(message.data), dict)
        record = next(m for m in reader.iter_metadata() if m.name == "semnet.session").metadata
    assert json.loads(record["topic_map"])["sources"] == ["default"]
    bound = json.loads(record["topics"])[0]
    assert bound["rfid"] == {"topic": "/rfid", "type": "std_msgs/msg/String", "encoding": "cdr", "read_as": "built-in"}
    assert bound["gripper"]["type"] == "std_msgs/msg/Bool"
    scans = [m.msg for m in read_messages(out, ["/scan"])]
    assert scans[0]["ranges"] == [1.0, 2.5, 0.999, None, 7.25]  # inf -> null; float32 0.999 -> 0.999
    cmds = [m.msg for m in read_messages(out, ["/cmd"])]
    assert any(c.get("action") == "grasp" and c["gripper"] == "closed" for c in cmds)
    assert cmds[-1]["gripper"] == "closed"


def test_custom_message_with_a_map_file(tmp_path, capsys):
    bag = write_bag(tmp_path / "d", DEMO, custom_rfid=True, topics={"rfid": "/reader/reads"})
    good = tmp_path / "map.yaml"
    good.write_text(
        "semnet: 1\nkind: topic-map\nrfid:\n  topic: /reader/reads\n  type: acme_msgs/msg/TagReads\n"
        "  fields:\n    tags: ids\n    strength: {field: rssi, range: [-80, -30]}\n"
    )
    out = tmp_path / "s.mcap"
    assert run("record-demo", "--ontology", ONT, "-b", "moving_object", "-i", bag, "--topics", good, "--out", out) == 0
    reads = [m.msg for m in read_messages(out, ["/rfid"])]
    assert reads[0]["tags"] == [*ROOM_AND_SOFA, BLUE_BOX] and reads[0]["strength"] == [0.8, 0.8, 0.8]
    record = json.loads(next(iter(read_messages(out, ["/rfid"]))).data)  # semnet's own JSON
    assert set(record) == {"tags", "strength"}

    capsys.readouterr()
    bad = tmp_path / "bad.yaml"
    bad.write_text("rfid:\n  topic: /reader/reads\n  fields:\n    tags: names\n")
    code = run("record-demo", "--ontology", ONT, "-b", "x", "-i", bag, "--topics", bad, "--out", tmp_path / "x.mcap")
    one_line_error(capsys, code, f"{bad}:4", "/reader/reads", TAG_READS, "cdr", "no field 'names'", "ids, rssi")
    assert not (tmp_path / "x.mcap").exists()

    broken = tmp_path / "broken.yaml"
    broken.write_text("rfid:\n  topic: /reader/reads\n  fields:\n    strength: rssi\nlaser: /scan\n")
    code = run("record-demo", "--ontology", ONT, "-b", "x", "-i", bag, "--topics", broken, "--out", tmp_path / "x.mcap")
    one_line_error(capsys, code, f"{broken}:", "unknown role 'laser'", "fields must name tags")


def test_a_role_mapped_to_a_missing_topic_or_an_unsupported_type(tmp_path, capsys):
    bag = write_bag(tmp_path / "h", HISTORY)
    out = tmp_path / "s.mcap"
    code = run("record-history", "--ontology", ONT, "-i", bag, "--topic", "rfid=/reader/tags", "--out", out)
    one_line_error(capsys, code, str(bag), "rfid is mapped to /reader/tags", "does not have", "/cmd_vel, /gripper")
    code = run("record-history", "--ontology", ONT, "-i", bag, "--topic", "scan=/cmd_vel", "--out", out)
    one_line_error(capsys, code, "scan and cmd are both mapped to /cmd_vel")
    code = run(
        "record-history", "--ontology", ONT, "-i", bag, "--topic", "scan=/cmd_vel", "--topic", "cmd=", "--out", out
    )
    one_line_error(
        capsys, code, "/cmd_vel (geometry_msgs/msg/Twist, encoding cdr)", "not supported for scan", "LaserScan"
    )
    code = run("record-history", "--ontology", ONT, "-i", bag, "--topic", "laser=/scan", "--out", out)
    one_line_error(capsys, code, "unknown role 'laser'")
    assert not out.exists()
    # a role switched off is not read (and its topic is ignored and counted)
    assert run("record-history", "--ontology", ONT, "-i", bag, "--topic", "scan=", "--out", out) == 0
    assert "/scan (41)" in capsys.readouterr().err
    assert not list(read_messages(out, ["/scan"]))


def _mcap_with(path: Path, channels: list[tuple[str, str, str, str, bytes, list[bytes]]]) -> Path:
    """An MCAP file of raw channels: (topic, message encoding, schema name, schema encoding, schema, payloads)."""
    with path.open("wb") as f:
        writer = McapWriter(f)
        writer.start()
        ids = []
        for topic, encoding, name, schema_encoding, schema, _ in channels:
            schema_id = writer.register_schema(name=name, encoding=schema_encoding, data=schema)
            ids.append(writer.register_channel(topic=topic, message_encoding=encoding, schema_id=schema_id))
        for k in range(20):
            for channel_id, (_, _, _, _, _, payloads) in zip(ids, channels):
                t = 1_000_000_000 + k * 100_000_000
                writer.add_message(channel_id, log_time=t, publish_time=t, data=payloads[k % len(payloads)])
        writer.finish()
    return path


def _cdr(msgtype: str, message: object) -> tuple[bytes, bytes]:
    """A message's ros2msg definition and its CDR bytes."""
    msgdef, _ = STORE.generate_msgdef(msgtype, ros_version=2)
    return msgdef.encode(), bytes(STORE.serialize_cdr(message, msgtype))


def test_undecodable_encoding_is_one_line(tmp_path, capsys):
    log = _mcap_with(tmp_path / "p.mcap", [("/rfid", "protobuf", "acme.Tags", "protobuf", b"\x00", [b"\x0a\x01x"])])
    code = run("record-history", "--ontology", ONT, "-i", log, "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, str(log), "/rfid (acme.Tags, encoding protobuf)", "cannot decode", "json, cdr")
    assert run("inspect", log, "--json") == 0
    info = json.loads(capsys.readouterr().out)
    assert info["topics"]["/rfid"]["encoding"] == "protobuf" and "cannot read" in info["topics"]["/rfid"]["role"]


def test_a_bag_mixing_json_rfid_with_cdr_topics_writes_no_cdr_into_json_channels(tmp_path, capsys):
    t = STORE.types
    scan_def, scan = _cdr("std_msgs/msg/String", t["std_msgs/msg/String"](data="not a scan"))
    zero = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    twist_def, twist = _cdr("geometry_msgs/msg/Twist", t["geometry_msgs/msg/Twist"](linear=zero, angular=zero))
    rfid = json.dumps({"tags": ROOM_AND_SOFA}).encode()
    log = _mcap_with(
        tmp_path / "mixed.mcap",
        [
            ("/rfid", "json", "semnet.RfidScan", "jsonschema", b"{}", [rfid]),
            ("/cmd_vel", "cdr", "geometry_msgs/msg/Twist", "ros2msg", twist_def, [twist]),
            ("/chatter", "cdr", "std_msgs/msg/String", "ros2msg", scan_def, [scan]),
        ],
    )
    out = tmp_path / "s.mcap"
    assert run("record-history", "--ontology", ONT, "-i", log, "--out", out) == 0
    assert "/chatter (20)" in capsys.readouterr().err  # ignored and counted
    for message in read_messages(out):  # every channel json, every payload a JSON object
        assert isinstance(json.loads(message.data), dict)
    assert next(m.msg for m in read_messages(out, ["/cmd"])) == {"linear": 0.0, "angular": 0.0}
    with pytest.raises(SemnetError, match="encoding 'cdr', not json"):
        list(read_messages(log))  # semnet's JSON reader never parses CDR
    with LogWriter(tmp_path / "w.mcap") as writer, pytest.raises(SemnetError, match="not a JSON object"):
        writer.write_data("/cmd", 1, twist)


def test_inspect_lists_types_encodings_counts_and_roles(tmp_path, capsys):
    bag = write_bag(tmp_path / "h.bag", HISTORY, "ros1", topics={"rfid": "/tags"})
    assert run("inspect", bag, "--json", "--topic", "rfid=/tags") == 0
    info = json.loads(capsys.readouterr().out)
    assert info["kind"] == "ROS 1 bag" and info["messages"] == 41 * 4 + 2
    assert info["topics"]["/tags"] == {
        "type": "std_msgs/msg/String",
        "schema": "std_msgs/msg/String",
        "encoding": "ros1",
        "count": 41,
        "role": "rfid",
    }
    assert info["topics"]["/odom"]["role"] == "pose" and info["topics"]["/gripper"]["role"] == "gripper"
    assert run("inspect", bag) == 0
    assert "/cmd_vel" in capsys.readouterr().out


def test_bad_inputs_are_named(tmp_path, capsys):
    folder = tmp_path / "not-a-bag"
    folder.mkdir()
    code = run("record-history", "--ontology", ONT, "-i", folder, "--out", tmp_path / "s.mcap")
    one_line_error(capsys, code, str(folder), "without metadata.yaml")
    bag = write_bag(tmp_path / "h.bag", HISTORY, "ros1")
    code = run("learn", "--ontology", ONT, "--history", bag, "--demo", bag, "--out", tmp_path / "n.yaml")
    one_line_error(capsys, code, "is a ROS 1 bag, not a session log", "record-history")


def test_simulate_format_ros2_writes_a_standard_bag_deterministically(tmp_path, semnet):
    world = "demos/moving_object/world.yaml"
    a, b = tmp_path / "1" / "run", tmp_path / "2" / "run"
    for out in (a, b):
        out.parent.mkdir()
        semnet("simulate", "-w", world, "-s", "explore", "--duration", 2, "--format", "ros2", "--out", out, check=True)
    assert sorted(p.name for p in a.iterdir()) == ["metadata.yaml", "run.mcap"]
    assert [p.name for p in a.parent.iterdir()] == ["run"]  # no temporary folder left
    for name in ("run.mcap", "metadata.yaml"):
        assert (a / name).read_bytes() == (b / name).read_bytes()
    from rosbags.highlevel import AnyReader

    with AnyReader([a]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types == {
            "/rfid": "std_msgs/msg/String",
            "/cmd_vel": "geometry_msgs/msg/Twist",
            "/gripper": "std_msgs/msg/String",
            "/scan": "sensor_msgs/msg/LaserScan",
            "/odom": "nav_msgs/msg/Odometry",
        }
        scan = next(c for c in reader.connections if c.topic == "/scan")
        _, t_ns, raw = next(reader.messages(connections=[scan]))
        msg = reader.deserialize(raw, scan.msgtype)
        assert t_ns >= 1_718_000_000 * 10**9 and msg.header.stamp.sec == t_ns // 10**9  # wall-clock stamps
    proc = semnet("show", ONT, "--activation", a, "--out", tmp_path / "f.dot", check=True)
    assert "activation at" in proc.stderr


# ----------------------------------------------------------------------------- parsers (hypothesis)

TAG = st.text(alphabet="ABCDEF0123456789-_", min_size=1, max_size=12)


@given(st.lists(TAG, max_size=6), st.lists(st.sampled_from([",", " ", "\t", ", ", " ,\n"]), min_size=1))
def test_rfid_strings_split_on_commas_and_whitespace(tags, separators):
    text = "".join(tag + separators[i % len(separators)] for i, tag in enumerate(tags))
    assert split_tags(text) == tags
    assert split_tags(" , ".join(tags)) == tags


@given(st.decimals(min_value=-1000, max_value=1000, places=3, allow_nan=False, allow_infinity=False))
def test_float32_values_read_back_as_the_decimal_written(value):
    import numpy as np

    x = float(value)
    widened = float(np.float32(x))
    assert f32(widened) == x
    assert f32_list(np.array([x, math.inf, math.nan], dtype=np.float32)) == [x, None, None]


@given(
    st.sampled_from(["rfid", "cmd", "scan", "pose", "gripper"]),
    st.from_regex(r"/[a-z_]{1,8}(/[a-z_]{1,8})?", fullmatch=True),
)
def test_topic_options_parse(role, topic):
    assert parse_topic_option(f"{role}={topic}") == (role, topic)
    topic_map = build_topic_map([f"{role}={topic}"])
    assert topic_map[role].topics == (topic,) and topic_map[role].explicit
    with pytest.raises(SemnetError):
        parse_topic_option(f"{role}={topic[1:]} x")


_JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.floats(min_value=1e-6, max_value=1e-3)
    | st.text(),
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=6), inner, max_size=6),
    max_leaves=30,
)


@given(_JSON_VALUES, st.booleans())
def test_encode_json_writes_exactly_what_json_dumps_writes(value, finite):
    """orjson writes the bytes only where they are json's (exponents, [1e-5, 1e-4), non-ASCII, DEL)."""
    from semnet_cli.io.messages import encode_json

    expected = json.dumps(value, separators=(",", ":"), sort_keys=True, allow_nan=False).encode()
    assert encode_json(value, finite=finite) == expected


@given(st.dictionaries(st.text(max_size=6), _JSON_VALUES, max_size=6), st.text(max_size=6), _JSON_VALUES)
def test_a_shared_value_is_written_as_json_dumps_writes_the_whole(rest, key, value):
    """A message whose field's JSON is made once for several messages (a scan's beams in
    /scan and in its foxglove.LaserScan) has json.dumps' bytes, the field set in anywhere
    among the others."""
    from semnet_cli.io.messages import LogMessage, SharedJson

    msg = {**rest, key: value}
    expected = json.dumps(msg, separators=(",", ":"), sort_keys=True, allow_nan=False).encode()
    shared = SharedJson(value)
    for _ in range(2):  # the second message takes the value's JSON made for the first
        message = LogMessage("/scan", 0, msg)
        message.share(key, shared)
        assert message.data == expected
    other = LogMessage("/scan", 0, {**rest, key: [value]})  # not the shared value: encoded whole
    other.share(key, shared)
    assert other.data == json.dumps({**rest, key: [value]}, separators=(",", ":"), sort_keys=True).encode()


@pytest.mark.parametrize("value", [1e-05, 1.5e-07, 1e16, 1e22, 2.5e-300, "é", "\x7f", "😀", 2**64, {"a": [0.00001]}])
def test_encode_json_where_orjson_differs(value):
    from semnet_cli.io.messages import encode_json

    assert encode_json({"v": value}) == json.dumps({"v": value}, separators=(",", ":"), sort_keys=True).encode()
    assert encode_json([value, 0.5]) == json.dumps([value, 0.5], separators=(",", ":"), sort_keys=True).encode()


def test_encode_json_refuses_nan_as_json_does_unless_the_numbers_are_known_finite():
    from semnet_cli.io.messages import encode_json

    with pytest.raises(ValueError):
        encode_json({"v": [1.0, math.nan]})
    assert encode_json({"v": [1.0, None]}) == b'{"v":[1.0,null]}'
