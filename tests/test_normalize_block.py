"""A block of a bag's messages, normalised together (io/normalize_block), gives what each
message normalised on its own gives: the same message bodies and the same JSON bytes, for
any values (inf, NaN, -0.0, subnormals, non-ASCII frames) in either byte order; a block the
readers cannot take whole (a big-endian message, one cut short, one with bytes left over,
bad UTF-8) is refused, and message by message it is read (or refused) as before."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_cdr_fast import STORE, messages

from semnet_cli.errors import LogFormatError
from semnet_cli.io.bags import open_log
from semnet_cli.io.normalize import Normalizer
from semnet_cli.io.normalize_block import BlockNormalizer
from semnet_cli.io.topics import CMD_TOPIC, POSE_TOPIC, RFID_TOPIC, SCAN_TOPIC

#: The bag's topic of each standard type, and semnet's topic it becomes.
TOPICS = {
    "std_msgs/msg/String": ("/rfid", RFID_TOPIC),
    "geometry_msgs/msg/Twist": ("/cmd_vel", CMD_TOPIC),
    "sensor_msgs/msg/LaserScan": ("/scan", SCAN_TOPIC),
    "nav_msgs/msg/Odometry": ("/odom", POSE_TOPIC),
}


@pytest.fixture(scope="module")
def normalizers(tmp_path_factory: pytest.TempPathFactory) -> tuple[Normalizer, BlockNormalizer]:
    """A rosbag2 bag with one topic of each standard type, bound by the default map."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    path = tmp_path_factory.mktemp("block") / "bag"
    t = STORE.types
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for msgtype, (topic, _) in TOPICS.items():
            conn = writer.add_connection(topic, msgtype, typestore=STORE)
            sample = t["std_msgs/msg/String"](data="E200-1001") if topic == "/rfid" else None
            if sample is not None:
                writer.write(conn, 1, bytes(STORE.serialize_cdr(sample, msgtype)))
    log = open_log(path)
    assert set(log.bindings.roles) == {"rfid", "cmd", "scan", "pose"}
    assert all(b.standard for b in log.bindings.roles.values())
    normalizer = Normalizer(log.bindings, str(path))
    return normalizer, BlockNormalizer(normalizer, "/scan")


def _one_at_a_time(normalizers: tuple[Normalizer, BlockNormalizer], topic: str, block: list[bytes]) -> list[Any]:
    """What the message-by-message path makes of each payload: its messages, or its error."""
    normalizer, blocks = normalizers
    out: list[Any] = []
    for k, data in enumerate(block):
        try:
            message = normalizer.message(topic, 1000 + k, data)
        except LogFormatError as exc:
            out.append(("error", str(exc)))
            continue
        assert message is not None
        made = blocks._with_foxglove(message, normalizer.scan_frame) if topic == "/scan" else [message]
        out.append([(m.topic, m.t_ns, m.data, m.msg) for m in made])
    return out


def _check_block(normalizers: tuple[Normalizer, BlockNormalizer], topic: str, block: list[bytes]) -> bool:
    """The block reader's messages are the one-at-a-time path's (True), or it refused the block."""
    _, blocks = normalizers
    made = blocks.readers[topic](block, [1000 + k for k in range(len(block))])
    if made is None:
        return False
    expected = _one_at_a_time(normalizers, topic, block)
    got = [[(m.topic, m.t_ns, m.data, m.msg) for m in messages] for messages in made]
    assert got == expected
    for messages_made in got:  # -0.0 and 0.0 compare equal: the bytes tell them apart
        for _, _, data, msg in messages_made:
            assert repr(msg) == repr(_decoded(data, msg))
    return True


def _decoded(data: bytes, msg: dict[str, Any]) -> dict[str, Any]:
    from semnet_cli.io.messages import decode_json

    value: dict[str, Any] = decode_json(data)
    return {k: value[k] for k in msg} if set(msg) <= set(value) else value


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_a_block_gives_the_messages_of_one_at_a_time(
    normalizers: tuple[Normalizer, BlockNormalizer], data: st.DataObject
) -> None:
    kind, first = data.draw(messages())
    others = data.draw(st.lists(messages().filter(lambda m: m[0] == kind), max_size=4))
    little = data.draw(st.booleans())
    block = [bytes(STORE.serialize_cdr(m, kind, little_endian=little)) for _, m in [(kind, first), *others]]
    topic = TOPICS[kind][0]
    read = _check_block(normalizers, topic, block)
    assert read == little or not read  # a big-endian block goes message by message


@settings(max_examples=40, deadline=None)
@given(messages())
def test_a_block_with_a_bad_message_is_refused_whole(
    normalizers: tuple[Normalizer, BlockNormalizer], message: tuple[str, Any]
) -> None:
    kind, msg = message
    data = bytes(STORE.serialize_cdr(msg, kind))
    topic = TOPICS[kind][0]
    for bad in [*(data[:n] for n in range(0, len(data), 3)), data + b"\x00" * 4, data + b"\x00" * 3]:
        _check_block(normalizers, topic, [data, bad])
    valid = not any(isinstance(m, tuple) for m in _one_at_a_time(normalizers, topic, [data]))
    assert _check_block(normalizers, topic, [data, data]) == valid  # (an RFID text such as ":" is refused)


def test_special_values_are_written_as_json_writes_them(normalizers: tuple[Normalizer, BlockNormalizer]) -> None:
    t = STORE.types
    vector = t["geometry_msgs/msg/Vector3"]
    special = [0.0, -0.0, 1e-7, 1e-5, 5e-324, 1e300, float("inf"), float("nan"), 0.1 + 0.2, -2.5]
    twists = [
        bytes(
            STORE.serialize_cdr(
                t["geometry_msgs/msg/Twist"](linear=vector(x=v, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=-v)),
                "geometry_msgs/msg/Twist",
            )
        )
        for v in special
    ]
    assert _check_block(normalizers, "/cmd_vel", twists)
    made = normalizers[1].readers["/cmd_vel"](twists, list(range(len(twists))))
    assert made is not None
    assert [m[0].data for m in made][:4] == [
        b'{"angular":-0.0,"linear":0.0}',
        b'{"angular":0.0,"linear":-0.0}',
        b'{"angular":-1e-07,"linear":1e-07}',
        b'{"angular":-1e-05,"linear":1e-05}',
    ]
    assert made[6][0].data == b'{"angular":null,"linear":null}'


def test_a_non_ascii_frame_and_tags_read_as_alone(normalizers: tuple[Normalizer, BlockNormalizer]) -> None:
    t = STORE.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=2), frame_id='läser"/1')
    scan = t["sensor_msgs/msg/LaserScan"](
        header=header,
        angle_min=-1.5,
        angle_max=1.5,
        angle_increment=0.5,
        time_increment=0.0,
        scan_time=0.1,
        range_min=0.1,
        range_max=float("inf"),
        ranges=np.array([1.0, np.inf, np.nan, -0.0, 1e-45], dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )
    assert _check_block(normalizers, "/scan", [bytes(STORE.serialize_cdr(scan, "sensor_msgs/msg/LaserScan"))] * 2)
    tags = [t["std_msgs/msg/String"](data=text) for text in ("É200-1,x", "a:-45 b:-60", "", "  ")]
    assert _check_block(normalizers, "/rfid", [bytes(STORE.serialize_cdr(m, "std_msgs/msg/String")) for m in tags])
    mixed = t["std_msgs/msg/String"](data="a:-45 b")  # an error message by message: the block is refused
    assert not _check_block(normalizers, "/rfid", [bytes(STORE.serialize_cdr(mixed, "std_msgs/msg/String"))])


def test_the_readers_are_those_of_the_standard_types_only(normalizers: tuple[Normalizer, BlockNormalizer]) -> None:
    assert sorted(normalizers[1].readers) == ["/cmd_vel", "/odom", "/rfid", "/scan"]


def test_a_simulated_bag_read_in_blocks_of_any_size_gives_the_same_messages(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from semnet_cli.cli import main  # (the simulator's own ROS 2 bag: every role, the gripper too)
    from semnet_cli.io import normalize_block

    bag = tmp_path / "demo"
    args = ["simulate", "-w", "demos/moving_object/world.yaml", "-s", "moving-object", "--situation", "blue-box"]
    assert main([*args, "--duration", "20", "--format", "ros2", "--out", str(bag)]) == 0
    seen = []
    for size in (1, 5, 256):
        monkeypatch.setattr(normalize_block, "BLOCK", size)
        seen.append([(m.topic, m.t_ns, m.data) for m in open_log(bag).messages()])
    monkeypatch.setattr(BlockNormalizer, "_reader", lambda self, binding: None)
    seen.append([(m.topic, m.t_ns, m.data) for m in open_log(bag).messages()])
    assert seen[0] == seen[1] == seen[2] == seen[3] and len(seen[0]) > 100


_f32 = st.floats(width=32, allow_nan=True, allow_infinity=True)
_f64 = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_a_block_of_one_layout_read_as_one_array_gives_the_messages_of_one_at_a_time(
    normalizers: tuple[Normalizer, BlockNormalizer], data: st.DataObject
) -> None:
    """Payloads sharing a layout (a frame, a beam count: a laser's and an odometry's usual
    stream) take the array path; their values, stamps and fixed fields may differ."""
    t = STORE.types
    n = data.draw(st.integers(2, 6))
    frame = data.draw(st.text(max_size=6))
    count = data.draw(st.integers(0, 7))
    same_fields = data.draw(st.booleans())
    fixed = data.draw(st.lists(_f32, min_size=7, max_size=7))

    def header(k: int) -> Any:
        return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=k, nanosec=k), frame_id=frame)

    scans, poses, twists = [], [], []
    names = ["angle_min", "angle_max", "angle_increment", "time_increment", "scan_time", "range_min", "range_max"]
    vector = t["geometry_msgs/msg/Vector3"]
    for k in range(n):
        values = fixed if same_fields else data.draw(st.lists(_f32, min_size=7, max_size=7))
        beams = np.array(data.draw(st.lists(_f32, min_size=count, max_size=count)), dtype=np.float32)
        scan = t["sensor_msgs/msg/LaserScan"](
            header=header(k), ranges=beams, intensities=np.zeros(2, dtype=np.float32), **dict(zip(names, values))
        )
        scans.append(bytes(STORE.serialize_cdr(scan, "sensor_msgs/msg/LaserScan")))
        v = data.draw(st.lists(_f64, min_size=13, max_size=13))
        pose = t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=v[0], y=v[1], z=v[2]),
            orientation=t["geometry_msgs/msg/Quaternion"](x=v[3], y=v[4], z=v[5], w=v[6]),
        )
        twist = t["geometry_msgs/msg/Twist"](
            linear=vector(x=v[7], y=v[8], z=v[9]), angular=vector(x=v[10], y=0.0, z=v[12])
        )
        odometry = t["nav_msgs/msg/Odometry"](
            header=header(k),
            child_frame_id="base",
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.full(36, float(k))),
            twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
        )
        poses.append(bytes(STORE.serialize_cdr(odometry, "nav_msgs/msg/Odometry")))
        twists.append(bytes(STORE.serialize_cdr(twist, "geometry_msgs/msg/Twist")))
    assert _check_block(normalizers, "/scan", scans)
    assert _check_block(normalizers, "/odom", poses)
    assert _check_block(normalizers, "/cmd_vel", twists)
    other = scans[-1].replace(frame.encode() + b"\x00", b"?" * len(frame.encode()) + b"\x00", 1) if frame else None
    if other is not None:  # one frame other than the rest: the message-by-message readers
        assert _check_block(normalizers, "/scan", [*scans[:-1], other])
