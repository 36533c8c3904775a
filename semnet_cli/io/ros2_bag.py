"""Writing semnet's raw topics as a ROS 2 bag (docs/model.md §8): ``semnet simulate --format ros2``.

The simulator's run, as a robot running ROS 2 would have recorded it with ``ros2 bag
record``: a rosbag2 folder (``metadata.yaml`` and one MCAP file), CDR messages of the
standard types the default topic map reads, and header stamps on a wall clock (the
simulated time plus :data:`WALL_CLOCK_BASE_NS`, a fixed epoch so that the same run gives
the same bag). Reading it back with the default map gives semnet's messages again:

==============  =================================  ==================================================
semnet topic    bag topic, type                    what is kept
==============  =================================  ==================================================
/rfid           /rfid ``std_msgs/msg/String``      the tags of a read cycle, comma-separated, each
                                                   ``TAG:RSSI`` (the strength as an RSSI in dBm)
/cmd            /cmd_vel ``geometry_msgs/Twist``   linear.x, angular.z (the tutor's action name is
                /gripper ``std_msgs/msg/String``   dropped); the gripper state, when it changes
                                                   (read back as the action grasp or release)
/scan           /scan ``sensor_msgs/LaserScan``    ranges, angles, range_max (float32)
/pose           /odom ``nav_msgs/msg/Odometry``    x, y and theta as a quaternion (the room is not
                                                   a robot's odometry: dropped)
==============  =================================  ==================================================
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.interfaces import Connection
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import make_folders, os_error, remove_empty_folders
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.normalize import strength_rssi
from semnet_cli.io.topics import CMD_TOPIC, POSE_TOPIC, RFID_TOPIC, SCAN_TOPIC

#: The wall clock of the simulated robot: 2024-06-10 06:13:20 UTC, plus the simulated time.
WALL_CLOCK_BASE_NS = 1_718_000_000 * NS_PER_S

STRING = "std_msgs/msg/String"
TWIST = "geometry_msgs/msg/Twist"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"

#: semnet topic -> the bag topics (and types) it is written to
BAG_TOPICS: dict[str, tuple[tuple[str, str], ...]] = {
    RFID_TOPIC: (("/rfid", STRING),),
    CMD_TOPIC: (("/cmd_vel", TWIST), ("/gripper", STRING)),
    SCAN_TOPIC: (("/scan", LASER_SCAN),),
    POSE_TOPIC: (("/odom", ODOMETRY),),
}


def rfid_text(msg: dict[str, Any]) -> str:
    """A semnet /rfid message as a ``std_msgs/String``: ``TAG:RSSI`` items, comma-separated,
    RSSI in dBm by the curve the reader inverts (:func:`semnet_cli.io.normalize.rssi_strength`);
    only the tags when the message has no strengths."""
    tags = [str(tag) for tag in msg.get("tags", [])]
    strengths = msg.get("strength")
    if not isinstance(strengths, list) or len(strengths) != len(tags):
        return ",".join(tags)
    return ",".join(f"{tag}:{strength_rssi(float(s)):g}" for tag, s in zip(tags, strengths))


class Ros2BagWriter:
    """Writes semnet's raw messages into a rosbag2 folder, atomically (module docstring).

    The bag is written to a temporary folder beside ``path`` and renamed into place on
    :meth:`close`; an existing bag folder there is replaced, anything else is refused.
    Topics other than semnet's raw ones (e.g. ``/scan/foxglove``) are not written.
    """

    def __init__(self, path: str | Path, stamp_offset_ns: int = WALL_CLOCK_BASE_NS) -> None:
        self.path = Path(path)
        if self.path.exists() and not (self.path.is_dir() and (self.path / "metadata.yaml").is_file()):
            raise SemnetError("exists and is not a rosbag2 folder; choose another --out", self.path)
        # written as <folder>/.NAME.tmp-PID/NAME: rosbag2 names its files after the bag
        # (and keeps the names inside them), so the bag has its final name from the start
        self._tmp_dir = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        if self._tmp_dir.exists():
            shutil.rmtree(self._tmp_dir)
        try:
            self._made_folders = make_folders(self._tmp_dir.parent)  # removed again if the bag fails
            self._tmp_dir.mkdir()
        except OSError as exc:
            raise os_error(exc, self.path) from exc
        self._tmp = self._tmp_dir / self.path.name
        self.offset_ns = stamp_offset_ns
        self.store = get_typestore(Stores.ROS2_HUMBLE)
        self._types = self.store.types
        try:
            self._writer = Writer(self._tmp, version=9, storage_plugin=StoragePlugin.MCAP)
            self._writer.open()
        except OSError as exc:
            self._drop()
            raise os_error(exc, self.path) from exc
        except BaseException:
            self._drop()
            raise
        self._connections: dict[str, Connection] = {}
        self._gripper: str | None = None
        self._closed = False
        self.message_count = 0

    def register(self, topic: str, schema: Any = None, schema_name: str | None = None) -> None:
        """Add the bag topics of a semnet topic now (so that the bag lists them even when empty)."""
        for bag_topic, msgtype in BAG_TOPICS.get(topic, ()):
            self._connection(bag_topic, msgtype)

    def _connection(self, topic: str, msgtype: str) -> Connection:
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._writer.add_connection(topic, msgtype, typestore=self.store)
            self._connections[topic] = connection
        return connection

    def _put(self, topic: str, msgtype: str, t_ns: int, message: object) -> None:
        data = self.store.serialize_cdr(message, msgtype)
        self._writer.write(self._connection(topic, msgtype), t_ns, data)
        self.message_count += 1

    def _header(self, t_ns: int, frame_id: str) -> Any:
        t = self._types
        return t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=t_ns // NS_PER_S, nanosec=t_ns % NS_PER_S), frame_id=frame_id
        )

    def write(self, topic: str, t_ns: int, msg: dict[str, Any]) -> None:
        """Write one semnet raw message as the standard ROS 2 message(s) of the module docstring."""
        t = self._types
        stamp_ns = t_ns + self.offset_ns
        if topic == RFID_TOPIC:
            self._put("/rfid", STRING, stamp_ns, t[STRING](data=rfid_text(msg)))
        elif topic == CMD_TOPIC:
            vector = t["geometry_msgs/msg/Vector3"]
            twist = t[TWIST](
                linear=vector(x=float(msg.get("linear", 0.0)), y=0.0, z=0.0),
                angular=vector(x=0.0, y=0.0, z=float(msg.get("angular", 0.0))),
            )
            self._put("/cmd_vel", TWIST, stamp_ns, twist)
            gripper = msg.get("gripper")  # after the Twist: the gripper change is the step's action
            if gripper in ("open", "closed") and gripper != self._gripper:
                self._gripper = gripper
                self._put("/gripper", STRING, stamp_ns, t[STRING](data=gripper))
        elif topic == "/scan":
            ranges = np.array([math.inf if r is None else float(r) for r in msg.get("ranges", [])], dtype=np.float32)
            angle_min = float(msg.get("angle_min", 0.0))
            increment = float(msg.get("angle_increment", 0.0))
            scan = t[LASER_SCAN](
                header=self._header(stamp_ns, "laser"),
                angle_min=angle_min,
                angle_max=angle_min + increment * max(0, len(ranges) - 1),
                angle_increment=increment,
                time_increment=0.0,
                scan_time=0.0,
                range_min=0.0,
                range_max=float(msg.get("range_max", math.inf)),
                ranges=ranges,
                intensities=np.zeros(0, dtype=np.float32),
            )
            self._put("/scan", LASER_SCAN, stamp_ns, scan)
        elif topic == "/pose":
            theta = float(msg.get("theta", 0.0))
            pose = t["geometry_msgs/msg/Pose"](
                position=t["geometry_msgs/msg/Point"](x=float(msg.get("x", 0.0)), y=float(msg.get("y", 0.0)), z=0.0),
                orientation=t["geometry_msgs/msg/Quaternion"](
                    x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2)
                ),
            )
            vector = t["geometry_msgs/msg/Vector3"]
            odom = t[ODOMETRY](
                header=self._header(stamp_ns, "odom"),
                child_frame_id="base_link",
                pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                twist=t["geometry_msgs/msg/TwistWithCovariance"](
                    twist=t[TWIST](linear=vector(x=0.0, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=0.0)),
                    covariance=np.zeros(36),
                ),
            )
            self._put("/odom", ODOMETRY, stamp_ns, odom)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record, kept in metadata.yaml's custom_data as one JSON string."""
        self._writer.set_custom_data(name, json.dumps({str(k): str(v) for k, v in data.items()}, sort_keys=True))

    def close(self) -> Path:
        """Finish the bag and move it into place; returns its path."""
        if not self._closed:
            self._closed = True
            try:
                self._writer.close()
            except WriterError as exc:
                self._drop()
                raise SemnetError(f"cannot write the bag ({exc})", self.path) from None
            except OSError as exc:  # a full disk, say: one line naming the bag, nothing left
                self._drop()
                raise os_error(exc, self.path) from exc
            except BaseException:
                self._drop()
                raise
            if self.path.exists():
                shutil.rmtree(self.path)
            self._tmp.rename(self.path)
            self._tmp_dir.rmdir()
        return self.path

    def abort(self) -> None:
        """Drop everything written: no bag is left behind."""
        if not self._closed:
            self._closed = True
            with contextlib.suppress(Exception):
                self._writer.abort()
            self._drop()

    def _drop(self) -> None:
        """Remove the temporary folder and the folders made for the bag (none is left)."""
        shutil.rmtree(self._tmp_dir, ignore_errors=True)
        remove_empty_folders(self._made_folders)

    def __enter__(self) -> Ros2BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: Any) -> None:
        if exc_type is None or issubclass(exc_type, KeyboardInterrupt):
            self.close()
        else:
            self.abort()
