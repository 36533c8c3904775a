"""Small ROS bags for the tests, written with rosbags' own writers (not semnet's).

A scenario is a list of semnet raw messages (topic, t_ns, body); :func:`write_json_log`
writes it as semnet's JSON MCAP log and :func:`write_bag` as a ROS bag of standard types
(ROS 2 with MCAP or sqlite3 storage, or ROS 1), so the two can be compared.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from mcap.writer import IndexType
from mcap.writer import Writer as McapWriter
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Ros2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S

T0_NS = 1_718_000_000 * NS_PER_S
Message = tuple[str, int, dict[str, Any]]

TAG_READS = "acme_msgs/msg/TagReads"
TAG_READS_DEF = "string[] ids\nfloat32[] rssi\n"


def scenario(tags: list[str], seconds: float, hz: float = 10.0, start_ns: int = T0_NS) -> list[Message]:
    """Steady reads of ``tags`` with commands, scans and poses (no strengths: a String has none)."""
    period = round(NS_PER_S / hz)
    out: list[Message] = []
    for k in range(round(seconds * hz) + 1):
        t = start_ns + k * period
        out.append(("/rfid", t, {"tags": list(tags)}))
        gripper = "closed" if k >= 5 else "open"
        out.append(("/cmd", t, {"linear": 0.2, "angular": 0.1 * (k % 3), "gripper": gripper}))
        ranges = [1.0, 2.5, 0.999, None, 7.25]
        out.append(("/scan", t, {"ranges": ranges, "angle_min": -1.0, "angle_increment": 0.5, "range_max": 8.0}))
        out.append(("/pose", t, {"x": 0.1 * k, "y": 0.5, "theta": 0.25}))
    return out


def write_json_log(path: Path, messages: list[Message]) -> Path:
    with LogWriter(path) as log:
        for topic, t, body in messages:
            log.write(topic, t, body)
    return path


def _store(ros1: bool) -> Any:
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(TAG_READS_DEF, TAG_READS))
    return store


def ros_messages(
    messages: list[Message],
    ros1: bool = False,
    rfid_style: str = "cycle",
    topics: dict[str, str] | None = None,
    custom_rfid: bool = False,
    bool_gripper: bool = False,
) -> tuple[Any, list[tuple[str, str, int, Any]]]:
    """The ROS messages (topic, type, t_ns, message object) of a scenario, and their typestore.

    ``rfid_style``: ``cycle`` (one String per read cycle, comma-joined), ``per_tag`` (one
    String per tag, at the same time) or ``spaces`` (one per cycle, whitespace-separated).
    """
    store = _store(ros1)
    t = store.types
    names = {"rfid": "/rfid", "cmd": "/cmd_vel", "scan": "/scan", "pose": "/odom", "gripper": "/gripper"}
    names.update(topics or {})
    out: list[tuple[str, str, int, Any]] = []
    gripper_state: str | None = None

    def header(t_ns: int, frame: str) -> Any:
        stamp = t["builtin_interfaces/msg/Time"](sec=t_ns // NS_PER_S, nanosec=t_ns % NS_PER_S)
        if ros1:
            return t["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame)
        return t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    for topic, t_ns, body in messages:
        if topic == "/rfid":
            tags = body["tags"]
            if custom_rfid:
                rssi = np.array([-40.0] * len(tags), dtype=np.float32)
                out.append((names["rfid"], TAG_READS, t_ns, t[TAG_READS](ids=list(tags), rssi=rssi)))
            elif rfid_style == "per_tag":
                for tag in tags:
                    out.append((names["rfid"], "std_msgs/msg/String", t_ns, t["std_msgs/msg/String"](data=tag)))
            else:
                sep = ", " if rfid_style == "cycle" else " \t "
                out.append((names["rfid"], "std_msgs/msg/String", t_ns, t["std_msgs/msg/String"](data=sep.join(tags))))
        elif topic == "/cmd":
            v = t["geometry_msgs/msg/Vector3"]
            twist = t["geometry_msgs/msg/Twist"](
                linear=v(x=body["linear"], y=0.0, z=0.0), angular=v(x=0.0, y=0.0, z=body["angular"])
            )
            out.append((names["cmd"], "geometry_msgs/msg/Twist", t_ns, twist))
            if body.get("gripper") != gripper_state:
                gripper_state = body["gripper"]
                if bool_gripper:
                    msg = t["std_msgs/msg/Bool"](data=gripper_state == "closed")
                    out.append((names["gripper"], "std_msgs/msg/Bool", t_ns, msg))
                else:
                    msg = t["std_msgs/msg/String"](data=gripper_state)
                    out.append((names["gripper"], "std_msgs/msg/String", t_ns, msg))
        elif topic == "/scan":
            ranges = np.array([math.inf if r is None else r for r in body["ranges"]], dtype=np.float32)
            scan = t["sensor_msgs/msg/LaserScan"](
                header=header(t_ns, "laser"),
                angle_min=body["angle_min"],
                angle_max=body["angle_min"] + body["angle_increment"] * (len(ranges) - 1),
                angle_increment=body["angle_increment"],
                time_increment=0.0,
                scan_time=0.1,
                range_min=0.05,
                range_max=body["range_max"],
                ranges=ranges,
                intensities=np.zeros(0, dtype=np.float32),
            )
            out.append((names["scan"], "sensor_msgs/msg/LaserScan", t_ns, scan))
        elif topic == "/pose":
            th = body["theta"]
            pose = t["geometry_msgs/msg/Pose"](
                position=t["geometry_msgs/msg/Point"](x=body["x"], y=body["y"], z=0.0),
                orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(th / 2), w=math.cos(th / 2)),
            )
            ps = t["geometry_msgs/msg/PoseStamped"](header=header(t_ns, "map"), pose=pose)
            out.append((names["pose"], "geometry_msgs/msg/PoseStamped", t_ns, ps))
    return store, out


def write_ros1_bag(path: Path, store: Any, ros: list[tuple[str, str, int, Any]], compression: str = "") -> Path:
    """ROS messages (topic, type, t_ns, message) as a ROS 1 bag written by rosbags, its
    chunks compressed with ``compression`` (``bz2``, ``lz4``; none by default)."""
    writer = Ros1Writer(path)
    if compression:
        writer.set_compression(Ros1Writer.CompressionFormat[compression.upper()])
    with writer:
        conns: dict[str, Any] = {}
        for topic, msgtype, t_ns, msg in ros:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(conns[topic], t_ns, store.serialize_ros1(msg, msgtype))
    return path


def write_bag(path: Path, messages: list[Message], storage: str = "mcap", **kwargs: Any) -> Path:
    """The scenario as a ROS bag: ``storage`` mcap or sqlite3 (a rosbag2 folder), or ros1 (a .bag file)."""
    ros1 = storage == "ros1"
    store, ros = ros_messages(messages, ros1=ros1, **kwargs)
    if ros1:
        return write_ros1_bag(path, store, ros)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Ros2Writer(path, version=9, storage_plugin=plugin) as writer2:
        conns = {}
        for topic, msgtype, t_ns, msg in ros:
            if topic not in conns:
                conns[topic] = writer2.add_connection(topic, msgtype, typestore=store)
            writer2.write(conns[topic], t_ns, store.serialize_cdr(msg, msgtype))
    return path


def plain(message: Any) -> Any:
    """A rosbags message object as the dicts and lists the mcap writer libraries take."""
    if isinstance(message, np.ndarray):
        return message.tolist()
    if hasattr(message, "__dataclass_fields__"):
        return {name: plain(getattr(message, name)) for name in message.__dataclass_fields__ if name != "__msgtype__"}
    return message


def write_mcap_ros2(path: Path, messages: list[Message], lag_ns: Any = None, **kwargs: Any) -> Path:
    """The scenario as a ROS 2 MCAP file written by mcap-ros2-support (its own CDR encoder,
    ``ros2msg`` schemas). ``lag_ns(i)``: the record time lags the header stamp and the
    publish time by that much (transport latency)."""
    from mcap_ros2.writer import Writer as Ros2McapWriter

    store, ros = ros_messages(messages, **kwargs)
    schemas: dict[str, Any] = {}
    with path.open("wb") as f:
        writer = Ros2McapWriter(f)
        for i, (topic, msgtype, t_ns, msg) in enumerate(ros):
            if msgtype not in schemas:
                schemas[msgtype] = writer.register_msgdef(msgtype, store.generate_msgdef(msgtype, ros_version=2)[0])
            log_ns = t_ns + (lag_ns(i) if lag_ns is not None else 0)
            writer.write_message(topic, schemas[msgtype], plain(msg), log_time=log_ns, publish_time=t_ns)
        writer.finish()
    return path


def write_mcap_ros1(path: Path, messages: list[Message], **kwargs: Any) -> Path:
    """The scenario as a ROS 1 MCAP file written by mcap-ros1-support (genpy message classes
    made from Noetic's definitions, ``ros1msg`` schemas named ``pkg/Name``)."""
    store, ros = ros_messages(messages, ros1=True, **kwargs)
    return write_ros1_mcap_messages(path, store, ros)


def write_ros1_mcap_messages(path: Path, store: Any, ros: list[tuple[str, str, int, Any]]) -> Path:
    """ROS 1 messages (rosbags objects of ``store``, Noetic's) as a ROS 1 MCAP file written by
    mcap-ros1-support."""
    from mcap_ros1._vendor.genpy.dynamic import generate_dynamic
    from mcap_ros1.writer import Writer as Ros1McapWriter

    classes: dict[str, Any] = {}

    def genpy(msgtype: str, value: Any) -> Any:
        if not hasattr(value, "__dataclass_fields__"):
            return value.tolist() if isinstance(value, np.ndarray) else value
        name = value.__msgtype__.replace("/msg/", "/")
        if name not in classes:
            classes[name] = generate_dynamic(name, store.generate_msgdef(value.__msgtype__, ros_version=1)[0])[name]
        fields = {n: genpy(msgtype, getattr(value, n)) for n in value.__dataclass_fields__ if n != "__msgtype__"}
        if name == "std_msgs/Header":
            fields["stamp"] = _ros1_time(fields["stamp"])
        return classes[name](**fields)

    with path.open("wb") as f:
        writer = Ros1McapWriter(f)
        for topic, msgtype, t_ns, msg in ros:
            writer.write_message(topic, genpy(msgtype, msg), log_time=t_ns, publish_time=t_ns)
        writer.finish()
    return path


def _ros1_time(stamp: Any) -> Any:
    from mcap_ros1._vendor.genpy import Time

    return Time(stamp.sec, stamp.nanosec)


def quirky_mcap_writer(f: Any, chunked: bool = True, summary_channels: bool = True) -> McapWriter:
    """The mcap library's writer as other recorders use it: ``chunked=False`` writes no
    chunks (and so no index), ``summary_channels=False`` leaves the channels and schemas
    out of the summary (only in the data section)."""
    return McapWriter(
        f,
        use_chunking=chunked,
        repeat_channels=summary_channels,
        repeat_schemas=summary_channels,
        index_types=IndexType.ALL if chunked else IndexType.NONE,
    )


def write_mcap_raw(
    path: Path,
    messages: list[Message],
    *,
    empty_schemas: tuple[str, ...] = (),
    summary_channels: bool = True,
    chunked: bool = True,
    reverse_ties: bool = False,
    metadata: dict[str, dict[str, str]] | None = None,
    **kwargs: Any,
) -> Path:
    """The scenario as a ROS 2 MCAP file written with the mcap library's own writer (rosbags'
    CDR), with the quirks other recorders have: ``empty_schemas`` types get a schema with no
    definition (Humble's rosbag2 without one), ``summary_channels=False`` leaves the channels
    out of the summary (only in the data section), ``chunked=False`` writes no chunks, and
    ``reverse_ties`` writes the messages of each time in the opposite order."""
    store, ros = ros_messages(messages, **kwargs)
    if reverse_ties:
        ros = sorted(reversed(ros), key=lambda m: m[2])  # (a stable sort: each time's messages reversed)
    with path.open("wb") as f:
        writer = quirky_mcap_writer(f, chunked, summary_channels)
        writer.start(profile="ros2", library="semnet-tests")
        channels: dict[str, int] = {}
        for topic, msgtype, t_ns, msg in ros:
            if topic not in channels:
                empty = msgtype in empty_schemas
                text = "" if empty else store.generate_msgdef(msgtype, ros_version=2)[0]
                schema = writer.register_schema(msgtype, "" if empty else "ros2msg", text.encode())
                channels[topic] = writer.register_channel(topic, "cdr", schema)
            data = bytes(store.serialize_cdr(msg, msgtype))
            writer.add_message(channels[topic], log_time=t_ns, data=data, publish_time=t_ns)
        for name, data in (metadata or {}).items():
            writer.add_metadata(name, data)
        writer.finish()
    return path
