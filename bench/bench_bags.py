"""Reading ROS 2 bags (docs/model.md §8): ``record-history`` on a bag beside rosbags' own reading.

A rosbag2 folder (MCAP storage, CDR) of a robot publishing at 10 Hz each: /rfid
(``std_msgs/msg/String``, the tags of a read cycle), /cmd_vel (Twist), /scan (LaserScan,
181 beams, some with no return) and /odom (Odometry). Measured:

- rosbags' own read and deserialisation of every message (``AnyReader``), messages/s: the
  floor of any Python tool that reads such a bag;
- ``semnet record-history`` on the same bag through the real CLI (process start included):
  reading, decoding, normalising to semnet's JSON, perception, activation and writing the
  session log, messages/s, and its ratio to rosbags' (target: at least 0.5), in wall and
  in CPU time, the median of three alternating rounds (the machine is shared);
- the same read and deserialisation by rosbags as a process of its own (interpreter start
  and imports included, as the CLI's are), and record-history's ratio to that too;
- peak memory of record-history on a 10^5- and a 10^6-message bag (target: flat).

Run alone with ``python bench/bench_bags.py [--quick]`` (``--quick`` skips 10^6).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from statistics import median

import numpy as np
from measure import CliRun, cli_run, process_run, run_cli
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

ROOT = Path(__file__).resolve().parent.parent
ONTOLOGY = str(ROOT / "ontologies" / "apartment.yaml")
TAG_CYCLES = ["E200-1001,E200-2001", "E200-1001", "E200-1002,E200-0001", "E200-1003,E200-2002,E200-2003", ""]


def write_bag(path: Path, n_messages: int, seed: int = 0) -> None:
    """A rosbag2 folder of ``n_messages`` (module docstring); each step's four messages at 10 Hz.

    Messages are serialised from a few dozen variants (the bag's size and decoding work are
    those of a real recording; generating it stays quick).
    """
    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    rng = np.random.default_rng(seed)
    vector = t["geometry_msgs/msg/Vector3"]

    def header(k: int, frame: str) -> object:
        return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=k, nanosec=0), frame_id=frame)

    rfid = [bytes(store.serialize_cdr(t["std_msgs/msg/String"](data=c), "std_msgs/msg/String")) for c in TAG_CYCLES]
    twists = [
        bytes(
            store.serialize_cdr(
                t["geometry_msgs/msg/Twist"](
                    linear=vector(x=float(v), y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=float(w))
                ),
                "geometry_msgs/msg/Twist",
            )
        )
        for v, w in zip(rng.uniform(-0.3, 0.3, 16), rng.uniform(-1, 1, 16))
    ]
    scans = []
    for _ in range(16):
        ranges = rng.uniform(0.2, 8.0, 181).astype(np.float32)
        ranges[rng.random(181) < 0.1] = math.inf
        scan = t["sensor_msgs/msg/LaserScan"](
            header=header(0, "laser"),
            angle_min=-1.5708,
            angle_max=1.5708,
            angle_increment=0.017453,
            time_increment=0.0,
            scan_time=0.1,
            range_min=0.05,
            range_max=8.0,
            ranges=ranges,
            intensities=np.zeros(0, dtype=np.float32),
        )
        scans.append(bytes(store.serialize_cdr(scan, "sensor_msgs/msg/LaserScan")))
    odoms = []
    for x, y in zip(rng.uniform(0, 8, 16), rng.uniform(0, 8, 16)):
        pose = t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.38268343, w=0.92387953),
        )
        zero = t["geometry_msgs/msg/Twist"](linear=vector(x=0.0, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=0.0))
        odom = t["nav_msgs/msg/Odometry"](
            header=header(0, "odom"),
            child_frame_id="base_link",
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
            twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=zero, covariance=np.zeros(36)),
        )
        odoms.append(bytes(store.serialize_cdr(odom, "nav_msgs/msg/Odometry")))
    t0 = 1_718_000_000 * 10**9
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        topics = [
            ("/rfid", "std_msgs/msg/String", rfid),
            ("/cmd_vel", "geometry_msgs/msg/Twist", twists),
            ("/scan", "sensor_msgs/msg/LaserScan", scans),
            ("/odom", "nav_msgs/msg/Odometry", odoms),
        ]
        conns = [(writer.add_connection(topic, msgtype, typestore=store), data) for topic, msgtype, data in topics]
        for k in range(n_messages // len(conns)):
            for i, (conn, data) in enumerate(conns):
                writer.write(conn, t0 + k * 100_000_000 + i * 1000, data[(k * 7 + i) % len(data)])


def rosbags_read(path: Path) -> tuple[int, float, float]:
    """rosbags' own read and deserialisation of every message: (count, wall s, CPU s)."""
    t, c = time.perf_counter(), time.process_time()
    count = 0
    with AnyReader([path]) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            count += 1
    return count, time.perf_counter() - t, time.process_time() - c


#: rosbags' read and deserialisation of every message of a bag (argv[1]) as a process of its
#: own: the same floor with an interpreter's start and its imports, as the CLI pays them.
ROSBAGS_PROCESS = """
import sys
from pathlib import Path
from rosbags.highlevel import AnyReader
with AnyReader([Path(sys.argv[1])]) as reader:
    for connection, _, raw in reader.messages():
        reader.deserialize(raw, connection.msgtype)
"""


def rosbags_process(path: Path) -> CliRun:
    return process_run([sys.executable, "-c", ROSBAGS_PROCESS, str(path)])


def record(bag: Path, out: Path) -> tuple[float, float]:
    return run_cli(["record-history", "--ontology", ONTOLOGY, "--input", str(bag), "--out", str(out)])


def record_run(bag: Path, out: Path) -> CliRun:
    out.unlink(missing_ok=True)
    return cli_run(["record-history", "--ontology", ONTOLOGY, "--input", str(bag), "--out", str(out)])


def run(emit: Callable[[str], None], million: bool = True) -> None:
    rows: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory(prefix="semnet-bench-bags-") as tmpdir:
        tmp = Path(tmpdir)
        n = 100_000
        bag = tmp / "robot"
        write_bag(bag, n)
        theirs: list[tuple[float, float]] = []
        theirs_as_process: list[CliRun] = []
        ours_runs: list[CliRun] = []
        count = 0
        for _ in range(3):  # alternating, so that a burst of load hits all alike
            count, wall, cpu = rosbags_read(bag)
            theirs.append((wall, cpu))
            theirs_as_process.append(rosbags_process(bag))
            ours_runs.append(record_run(bag, tmp / "h.mcap"))
        wall_r, cpu_r = median(w for w, _ in theirs), median(c for _, c in theirs)
        wall_p, cpu_p = median(r.wall for r in theirs_as_process), median(r.cpu for r in theirs_as_process)
        wall_s, cpu_s = median(r.wall for r in ours_runs), median(r.cpu for r in ours_runs)
        mem = max(r.peak_mib for r in ours_runs)
        rows.append(
            (
                f"rosbags read + deserialise, {count:,} messages",
                f"{count / wall_r:,.0f} messages/s ({wall_r:.1f} s wall, {cpu_r:.1f} s CPU)",
            )
        )
        rows.append(
            (
                "the same as a process of its own (interpreter start and imports included)",
                f"{count / wall_p:,.0f} messages/s ({wall_p:.1f} s wall, {cpu_p:.1f} s CPU)",
            )
        )
        rows.append(
            (
                "semnet record-history on the same bag (CLI, process start included)",
                f"{count / wall_s:,.0f} messages/s ({wall_s:.1f} s wall, {cpu_s:.1f} s CPU, peak {mem:.0f} MiB)",
            )
        )
        rows.append(("ratio record-history / rosbags, wall (target >= 0.5)", f"{wall_r / wall_s:.2f}"))
        rows.append(("ratio record-history / rosbags, CPU (target >= 0.5)", f"{cpu_r / cpu_s:.2f}"))
        rows.append(
            ("ratio record-history / rosbags as a process, wall / CPU", f"{wall_p / wall_s:.2f} / {cpu_p / cpu_s:.2f}")
        )
        if million:
            big = tmp / "robot_1m"
            write_bag(big, 1_000_000, seed=1)
            secs1, mem1 = record(big, tmp / "h1m.mcap")
            rows.append(
                (
                    "semnet record-history, 1,000,000-message bag",
                    f"{1e6 / secs1:,.0f} messages/s ({secs1:.1f} s, peak {mem1:.0f} MiB)",
                )
            )
            rows.append(("peak memory 10^6 / 10^5 messages (target: flat)", f"{mem1 / mem:.2f}x"))
    width = max(len(r[0]) for r in rows)
    for label, value in rows:
        emit(f"  {label:<{width}}  {value}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="skip the 10^6-message bag")
    run(print, million=not parser.parse_args().quick)
