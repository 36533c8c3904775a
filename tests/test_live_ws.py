"""The live source over the Foxglove WebSocket protocol (semnet_cli/io/foxglove_ws.py,
io/live.py), the served simulator (pipelines/serve.py) and the drive loop
(pipelines/drive.py). Only 127.0.0.1 and ports the system chooses (port 0)."""

from __future__ import annotations

import socket
import struct
import threading
import time
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
import pytest
from foxglove import Capability, Channel, Context, Schema
from rosbags.typesys import Stores, get_typestore

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.io.foxglove_ws import FoxgloveClient, LiveError, client_message, parse_binary, parse_channel
from semnet_cli.io.live import header_stamp_ns, open_live
from semnet_cli.io.mcap_log import read_messages
from semnet_cli.io.topic_map import HEADER, build_topic_map
from semnet_cli.pipelines.inputs import LiveOptions
from semnet_cli.pipelines.record import record_session
from semnet_cli.pipelines.serve import SimServer, parse_serve_url
from semnet_cli.pipelines.simulate import simulate

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"
ONT = ROOT / "ontologies" / "apartment.yaml"
STORE = get_typestore(Stores.ROS2_HUMBLE)
BOUND = 200  # polls of the bounded waits below (each 0.05 s): far beyond what a loaded machine needs


def _schema(msgtype: str) -> Schema:
    text, _ = STORE.generate_msgdef(msgtype, ros_version=2)
    return Schema(name=msgtype, encoding="ros2msg", data=text.encode())


def _string(text: str) -> bytes:
    return bytes(STORE.serialize_cdr(STORE.types["std_msgs/msg/String"](data=text), "std_msgs/msg/String"))


class _Recorder:
    """A server listener that keeps what clients publish."""

    def __init__(self) -> None:
        self.channels: dict[int, Any] = {}
        self.messages: list[tuple[str, bytes]] = []

    def on_client_advertise(self, client: Any, channel: Any) -> None:
        self.channels[channel.id] = channel

    def on_message_data(self, client: Any, channel_id: int, data: bytes) -> None:
        self.messages.append((self.channels[channel_id].topic, bytes(data)))

    def on_subscribe(self, client: Any, channel: Any) -> None:
        return None

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        return None

    def on_client_unadvertise(self, client: Any, channel_id: int) -> None:
        return None


def _server(port: int = 0, listener: Any = None) -> tuple[Any, Context, Channel]:
    ctx = Context()
    rfid = Channel("/rfid", schema=_schema("std_msgs/msg/String"), message_encoding="cdr", context=ctx)
    server = foxglove.start_server(
        host="127.0.0.1",
        port=port,
        context=ctx,
        capabilities=[Capability.ClientPublish, Capability.Time],
        server_listener=listener,
    )
    return server, ctx, rfid


def _restart(port: int) -> tuple[Any, Context, Channel]:
    """A server on ``port`` again, once the stopped one has let it go (bounded retries)."""
    for _ in range(BOUND):
        try:
            return _server(port)
        except RuntimeError:  # the port is still held by the stopped server's socket
            time.sleep(0.05)
    raise AssertionError(f"port {port} was not freed")


def _wait(condition: Any) -> None:
    for _ in range(BOUND):
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError("condition not reached")


# ----------------------------------------------------------------------------- the frames


def test_frames_pinned_bytes():
    frame = bytes([1]) + struct.pack("<IQ", 7, 12345) + b"abc"
    assert parse_binary(frame) == (1, 7, 12345, b"abc")
    assert parse_binary(bytes([2]) + struct.pack("<Q", 999)) == (2, 0, 999, b"")
    assert parse_binary(b"\x01\x00") is None and parse_binary(b"\x09" + bytes(12)) is None and parse_binary(b"") is None
    assert client_message(3, b"hi") == b"\x01\x03\x00\x00\x00hi"
    assert parse_channel({"id": 1, "topic": "/a", "encoding": "cdr", "schemaName": "x/msg/Y", "schema": "int32 a"})
    assert parse_channel({"id": True, "topic": "/a"}) is None and parse_channel({"id": 1, "topic": ""}) is None
    assert parse_channel(["not", "a", "channel"]) is None


def test_header_stamp_from_cdr_bytes():
    t = STORE.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=17, nanosec=250), frame_id="f")
    msg = t["geometry_msgs/msg/PoseStamped"](
        header=header,
        pose=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )
    data = bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
    assert header_stamp_ns(data) == 17_000_000_250
    assert header_stamp_ns(data[:8]) is None


def test_serve_url_checked():
    assert parse_serve_url("ws://127.0.0.1:0") == ("127.0.0.1", 0)
    for bad in ("http://127.0.0.1:1", "ws://127.0.0.1", "ws://127.0.0.1:1/x", "127.0.0.1:1"):
        with pytest.raises(Exception, match="ws://HOST:PORT"):
            parse_serve_url(bad)


# ----------------------------------------------------------------------------- the client


def test_a_server_that_never_answers_is_a_one_line_error():
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)  # accepts the TCP connection, never the handshake
    try:
        url = f"ws://127.0.0.1:{listener.getsockname()[1]}"
        with pytest.raises(LiveError, match="cannot connect to the robot's server") as info:
            FoxgloveClient(url, connect_timeout=0.5).connect()
        assert "\n" not in str(info.value) and url in str(info.value)
    finally:
        listener.close()


def test_nothing_listening_is_a_one_line_error():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(LiveError, match="cannot connect"):
        FoxgloveClient(f"ws://127.0.0.1:{port}", connect_timeout=2.0).connect()


def test_messages_time_and_a_bounded_queue_counting_drops():
    server, _ctx, rfid = _server()
    try:
        client = FoxgloveClient(f"ws://127.0.0.1:{server.port}", queue_size=5)
        client.connect()
        assert client.subprotocol == "foxglove.sdk.v1" and "clientPublish" in client.capabilities
        client.subscribe(["/rfid"])
        _wait(lambda: rfid.base.has_sinks())
        for i in range(20):
            rfid.log(_string(f"T{i}"), log_time=1000 + i)
        _wait(lambda: client.stats.dropped == 15)  # nothing consumed: 5 held, the rest dropped and counted
        frames = [client.get(1.0) for _ in range(5)]
        assert [f.t_ns for f in frames if f is not None] == [1000, 1001, 1002, 1003, 1004]
        server.broadcast_time(77)
        frame = client.get(5.0)
        assert frame is not None and (frame.kind, frame.t_ns) == ("time", 77)
        client.close()
    finally:
        server.stop()


def test_a_dropped_connection_is_regained_and_reported():
    server, _ctx, rfid = _server()
    port = server.port
    client = FoxgloveClient(f"ws://127.0.0.1:{port}", reconnect_s=30.0)
    try:
        client.connect()
        client.subscribe(["/rfid"])
        _wait(lambda: rfid.base.has_sinks())
        got = []

        def take(t_ns: int) -> None:  # (bounded: a frame sent is in hand before the server stops)
            for _ in range(BOUND):
                frame = client.get(0.05)
                if frame is not None and frame.kind == "message":
                    got.append(frame.t_ns)
                if got and got[-1] == t_ns:
                    return

        rfid.log(_string("A"), log_time=1)
        take(1)
        server.stop()
        server, _ctx, rfid = _restart(port)  # the robot's server restarted on the same port
        _wait(lambda: rfid.base.has_sinks())  # subscribed again, by topic
        rfid.log(_string("B"), log_time=2)
        take(2)
        assert got == [1, 2] and client.stats.reconnects == 1 and len(client.stats.gaps_s) == 1
    finally:
        client.close()
        server.stop()


def test_a_bad_message_is_skipped_counted_and_named():
    server, ctx, rfid = _server()
    scan = Channel("/scan", schema=_schema("sensor_msgs/msg/LaserScan"), message_encoding="cdr", context=ctx)
    guard = threading.Timer(30.0, server.stop)  # a hung stream ends: the test fails, never hangs
    try:
        source = open_live(f"ws://127.0.0.1:{server.port}", reconnect_s=0.2)
        _wait(lambda: rfid.base.has_sinks() and scan.base.has_sinks())
        guard.start()
        rfid.log(_string("E200-1001"), log_time=10)
        scan.log(b"\x00\x01\x00\x00garbage", log_time=11)
        rfid.log(_string("E200-1002"), log_time=12)
        rfid.log(_string("late"), log_time=5)  # time goes back: skipped
        rfid.log(_string("E200-1003"), log_time=20)  # lets the one at 12 out (equal times wait for a later one)
        messages = []
        for message in source.messages():
            messages.append((message.topic, message.t_ns, message.msg))
            if len(messages) == 2:
                server.stop()
        assert messages == [
            ("/rfid", 10, {"tags": ["E200-1001"]}),
            ("/rfid", 12, {"tags": ["E200-1002"]}),
            ("/rfid", 20, {"tags": ["E200-1003"]}),  # held for a later one, let out at the end
        ]
        assert source.faults.count == 2
        warnings = source.faults.warnings()
        assert "message 2: /scan at 1.1e-08 s" in warnings[0] and "message skipped" in warnings[0]
        assert "time goes back" in warnings[1]
        assert any("not regained" in w for w in source.warnings())
    finally:
        guard.cancel()
        server.stop()


# ----------------------------------------------------------------------------- served simulator


def _serve_in_thread(server: SimServer, **kwargs: Any) -> tuple[threading.Thread, dict[str, Any]]:
    out: dict[str, Any] = {}
    thread = threading.Thread(target=lambda: out.setdefault("result", server.run(**kwargs)), daemon=True)
    thread.start()
    return thread, out


@pytest.mark.slow
def test_a_live_recording_of_a_served_run_equals_the_bag_recording(tmp_path):
    ontology = load_ontology(ONT)
    params = ontology.params(rate=1.0)
    simulate(WORLD, "moving-object", tmp_path / "bag", seed=0, duration=8.0, situation="blue-box", fmt="ros2")
    record_session(ontology, params, [str(tmp_path / "bag")], str(tmp_path / "from_bag.mcap"), "demonstration", "mo")
    server = SimServer(WORLD, "ws://127.0.0.1:0", situation="blue-box", seed=0, script="moving-object")
    thread, out = _serve_in_thread(server, duration=8.0, speed=0.0)
    live, stamps = LiveOptions(reconnect_s=0.3), build_topic_map(time=HEADER)  # the header stamps: the sim's clock
    record_session(
        ontology, params, [server.url], str(tmp_path / "live.mcap"), "demonstration", "mo", None, stamps, live=live
    )
    thread.join(60)
    assert out["result"].steps == 79
    topics = ["/rfid", "/cmd", "/scan", "/pose", "/semnet/activation"]
    from_bag = [(m.topic, m.t_ns, m.msg) for m in read_messages(tmp_path / "from_bag.mcap", topics)]
    from_live = [(m.topic, m.t_ns, m.msg) for m in read_messages(tmp_path / "live.mcap", topics)]
    assert len(from_bag) > 300 and from_live == from_bag


# ----------------------------------------------------------------------------- driving


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    from semnet_cli.core.network_file import load_network
    from semnet_cli.core.statistics import LearnSettings
    from semnet_cli.pipelines.learn import learn_network

    d = tmp_path_factory.mktemp("livenet")
    ontology = load_ontology(ONT)
    params = ontology.params(rate=1.0)
    simulate(WORLD, "explore", d / "raw_history.mcap", seed=0, duration=39.0)
    record_session(ontology, params, [str(d / "raw_history.mcap")], str(d / "history.mcap"), "history")
    simulate(WORLD, "moving-object", d / "raw_demo.mcap", seed=0, situation="blue-box")
    record_session(ontology, params, [str(d / "raw_demo.mcap")], str(d / "demo.mcap"), "demonstration", "mo")
    learn_network(ONT, [str(d / "history.mcap")], [str(d / "demo.mcap")], d / "net.yaml", LearnSettings())
    return load_network(d / "net.yaml")


def _zero(data: bytes) -> bool:
    twist = STORE.deserialize_cdr(data, "geometry_msgs/msg/Twist")
    return twist.linear.x == 0.0 and twist.angular.z == 0.0


@pytest.mark.slow
def test_the_served_robot_is_stepped_by_the_drive_and_obeys_it(network):
    from semnet_cli.pipelines.drive import drive_live
    from semnet_cli.sim.world_file import load_world

    server = SimServer(WORLD, "ws://127.0.0.1:0", situation="blue-box", seed=2)
    thread, out = _serve_in_thread(server, duration=3.0)
    source = open_live(server.url, skip_roles=("cmd", "gripper"), reconnect_s=0.2)
    result = drive_live(network, source, load_world(WORLD).robot)
    thread.join(60)
    served = out["result"]
    # one command per step, none timed out: the run was stepped by the drive's answers
    assert served.steps == 30 and served.commands == 30 and served.timeouts == 0
    assert result.ticks == 31 and result.commands == 31 and result.samples == 4
    assert served.distance_m > 0.1 and len(result.latency_ms) == 31


def test_the_robot_is_stopped_when_the_drive_ends_or_fails(network, monkeypatch):
    from semnet_cli.lowlevel.driver import LowLevelDriver
    from semnet_cli.sim.world_file import load_world

    robot = load_world(WORLD).robot
    for fail in (False, True):
        if fail:
            monkeypatch.setattr(LowLevelDriver, "tick", lambda *a: (_ for _ in ()).throw(RuntimeError("boom")))
        done, recorder = _drive_briefly(network, robot)
        monkeypatch.undo()
        assert ("error" in done) == fail
        topic, data = recorder.messages[-1]
        assert topic == "/cmd_vel" and _zero(data)


def test_the_drive_publishes_twist_stamped_where_the_robot_has_that_type(network):
    from semnet_cli.sim.world_file import load_world

    done, recorder = _drive_briefly(network, load_world(WORLD).robot, "geometry_msgs/msg/TwistStamped")
    assert "result" in done and done["result"].stopped
    assert recorder.channels and {c.schema_name for c in recorder.channels.values() if c.topic == "/cmd_vel"} == {
        "geometry_msgs/msg/TwistStamped"
    }
    commands = [
        STORE.deserialize_cdr(d, "geometry_msgs/msg/TwistStamped") for t, d in recorder.messages if t == "/cmd_vel"
    ]
    assert len(commands) == done["result"].commands + 1  # every tick's command, then the zero one
    last = commands[-1]
    assert last.twist.linear.x == 0.0 and last.twist.angular.z == 0.0 and last.header.frame_id == "base_link"
    stamps = [c.header.stamp.sec * 1_000_000_000 + c.header.stamp.nanosec for c in commands[:-1]]
    assert stamps == sorted(stamps) and stamps[0] == 0  # each stamped at its tick, on the robot's clock


def _drive_briefly(network: Any, robot: Any, cmd_type: str | None = None) -> tuple[dict[str, Any], _Recorder]:
    """Drive a server that publishes 1.2 s of RFID reads (and, with ``cmd_type``, has
    ``/cmd_vel`` of that type); the stream ends past 0.5 s."""
    from semnet_cli.pipelines.drive import drive_live

    recorder = _Recorder()
    server, ctx, rfid = _server(listener=recorder)
    scan = Channel("/scan", schema=_schema("sensor_msgs/msg/LaserScan"), message_encoding="cdr", context=ctx)
    if cmd_type is not None:
        Channel("/cmd_vel", schema=_schema(cmd_type), message_encoding="cdr", context=ctx)
    try:
        source = open_live(
            f"ws://127.0.0.1:{server.port}", skip_roles=("cmd", "gripper"), reconnect_s=0.2, max_duration_s=0.5
        )
        _wait(lambda: rfid.base.has_sinks() and scan.base.has_sinks())
        done: dict[str, Any] = {}

        def run() -> None:
            try:
                done["result"] = drive_live(network, source, robot)
            except RuntimeError as exc:
                done["error"] = exc

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        _wait(lambda: len(recorder.channels) == 2)  # the drive advertised /gripper and /cmd_vel
        for i in range(12):
            rfid.log(_string("E200-1001"), log_time=i * 100_000_000)
        thread.join(30)  # the stream ends at 0.6 s (past max_duration_s), or the first tick fails
        return done, recorder
    finally:
        server.stop()


def test_without_drive_nothing_is_published(network):
    from semnet_cli.pipelines.perform import perform_log

    recorder = _Recorder()
    srv, _ctx, rfid = _server(listener=recorder)
    try:
        live = LiveOptions(reconnect_s=0.2)
        result: dict[str, Any] = {}
        thread = threading.Thread(
            target=lambda: result.setdefault("s", perform_log(network, [f"ws://127.0.0.1:{srv.port}"], live=live)),
            daemon=True,
        )
        thread.start()
        _wait(lambda: rfid.base.has_sinks())
        for i in range(30):
            rfid.log(_string("E200-1001"), log_time=i * 100_000_000)
        time.sleep(0.3)  # (how many arrive before the server stops does not matter here)
        srv.stop()
        thread.join(30)
        assert result["s"].samples >= 1 and recorder.channels == {} and recorder.messages == []
    finally:
        srv.stop()


def _odom(stamp_ns: int) -> bytes:
    t = STORE.types
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id="o")
    point, quat = (
        t["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=0.0),
        t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    vec = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    msg = t["nav_msgs/msg/Odometry"](
        header=header,
        child_frame_id="b",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](
            pose=t["geometry_msgs/msg/Pose"](position=point, orientation=quat), covariance=np.zeros(36)
        ),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](
            twist=t["geometry_msgs/msg/Twist"](linear=vec, angular=vec), covariance=np.zeros(36)
        ),
    )
    return bytes(STORE.serialize_cdr(msg, "nav_msgs/msg/Odometry"))


S = 1_000_000_000


@pytest.mark.parametrize(
    ("mode", "expected", "skipped"),
    [
        ("record", [100, 200, 300, 400, 3 * S, 3 * S + 100], 0),
        # header: within the reorder window (1 s) the stamps order the messages; the one
        # stamped 1000 ns arrives after 6000 ns was let out: too late, skipped
        ("header", [200, 300, 5_000, 6_000, 3 * S], 1),
    ],
)
def test_message_time_is_the_frames_or_the_header_stamp(mode, expected, skipped):
    server, ctx, rfid = _server()
    odom = Channel("/odom", schema=_schema("nav_msgs/msg/Odometry"), message_encoding="cdr", context=ctx)
    guard = threading.Timer(30.0, server.stop)  # a hung stream ends: the test fails, never hangs
    try:
        source = open_live(f"ws://127.0.0.1:{server.port}", build_topic_map(time=mode), reconnect_s=0.2)
        _wait(lambda: rfid.base.has_sinks() and odom.base.has_sinks())
        guard.start()
        odom.log(_odom(5_000), log_time=100)  # stamped later than received
        rfid.log(_string("E200-1001"), log_time=200)  # a String has no header: its record time
        odom.log(_odom(300), log_time=300)
        odom.log(_odom(6_000), log_time=400)
        rfid.log(_string("E200-1001"), log_time=3 * S)  # lets the first four out under both modes
        odom.log(_odom(1_000), log_time=3 * S + 100)
        rfid.log(_string("E200-1001"), log_time=5 * S)  # lets out what is due by then
        times = []
        for message in source.messages():
            times.append(message.t_ns)
            if len(times) == len(expected):
                break
        assert times == expected
        assert source.faults.count == skipped
        source.close()
    finally:
        guard.cancel()
        server.stop()


def test_equal_times_come_out_by_role_then_payload():
    """As a bag's messages (io/bags.py: ordered): the order never depends on the sender's."""
    server, ctx, rfid = _server()
    odom = Channel("/odom", schema=_schema("nav_msgs/msg/Odometry"), message_encoding="cdr", context=ctx)
    guard = threading.Timer(30.0, server.stop)
    try:
        source = open_live(f"ws://127.0.0.1:{server.port}", reconnect_s=0.2)
        _wait(lambda: rfid.base.has_sinks() and odom.base.has_sinks())
        guard.start()
        rfid.log(_string("E200-1002"), log_time=S)
        rfid.log(_string("E200-1001"), log_time=S)
        odom.log(_odom(S), log_time=S)
        rfid.log(_string("E200-1003"), log_time=2 * S)  # lets the three at 1 s out
        got = []
        for message in source.messages():
            got.append((message.topic, message.msg.get("tags")))
            if len(got) == 3:
                break
        # by role (rfid before pose, though /odom sorts before /rfid), then payload
        assert got == [("/rfid", ["E200-1001"]), ("/rfid", ["E200-1002"]), ("/pose", None)]
        source.close()
    finally:
        guard.cancel()
        server.stop()


def _plain_server(subprotocols: list[str]) -> tuple[Any, int]:
    """A bare server of the protocol on websockets' own server (as bridge 2.x would answer):
    it offers ``subprotocols``, says who it is and advertises one channel."""
    from websockets.sync.server import serve
    from websockets.typing import Subprotocol

    def handler(ws: Any) -> None:
        ws.send('{"op": "serverInfo", "name": "bridge-2", "capabilities": []}')
        ws.send(
            '{"op": "advertise", "channels": [{"id": 3, "topic": "/rfid", "encoding": "cdr", '
            '"schemaName": "std_msgs/msg/String", "schema": "string data", "schemaEncoding": "ros2msg"}]}'
        )
        for _ in ws:  # (until the client goes)
            pass

    server = serve(handler, "127.0.0.1", 0, subprotocols=[Subprotocol(p) for p in subprotocols])
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, server.socket.getsockname()[1]


def test_a_bridge_2_server_is_spoken_to_in_foxglove_websocket_v1():
    server, port = _plain_server(["foxglove.websocket.v1"])
    try:
        client = FoxgloveClient(f"ws://127.0.0.1:{port}", connect_timeout=10.0)
        client.connect()
        assert client.subprotocol == "foxglove.websocket.v1" and client.server_name == "bridge-2"
        assert [(c.id, c.topic, c.schema_name) for c in client.channels.values()] == [
            (3, "/rfid", "std_msgs/msg/String")
        ]
        client.close()
    finally:
        server.shutdown()


def test_a_server_of_another_subprotocol_is_a_one_line_error():
    server, port = _plain_server(["something.else.v1"])
    try:
        # (websockets' server refuses the handshake when no subprotocol is shared: HTTP 400)
        with pytest.raises(LiveError, match=r"cannot connect to the robot's server \(not a Foxglove WebSocket server"):
            FoxgloveClient(f"ws://127.0.0.1:{port}", connect_timeout=10.0).connect()
    finally:
        server.shutdown()


@pytest.mark.slow  # (the end waits out the 10 s reconnection window)
def test_a_recording_survives_the_server_killed_and_restarted(tmp_path):
    """The connection dropped mid-run: regained, the gap reported, the log valid with the
    messages from before and after."""
    ontology = load_ontology(ONT)
    server, _ctx, rfid = _server()
    port = server.port
    out = tmp_path / "live.mcap"
    done: dict[str, Any] = {}

    def record() -> None:
        live = LiveOptions(reconnect_s=10.0)
        done["stats"] = record_session(
            ontology, ontology.params(rate=1.0), [f"ws://127.0.0.1:{port}"], str(out), "history", live=live
        )

    thread = threading.Thread(target=record, daemon=True)
    try:
        thread.start()
        _wait(lambda: rfid.base.has_sinks())
        for i in range(5):
            rfid.log(_string("E200-1001"), log_time=i * S)
        time.sleep(0.3)
        server.stop()  # killed mid-run
        server, _ctx, rfid = _restart(port)
        _wait(lambda: rfid.base.has_sinks())  # subscribed again
        for i in range(5, 10):
            rfid.log(_string("E200-1002"), log_time=i * S)
        time.sleep(0.3)
        server.stop()  # the end: not regained, the stream ends as an input's end
        thread.join(60)
    finally:
        server.stop()
    stats = done["stats"]
    tags = [m.msg["tags"] for m in read_messages(out, ["/rfid"])]
    assert tags == [["E200-1001"]] * 5 + [["E200-1002"]] * 5  # (the last, held for a later one, let out at the end)
    gaps = [w for w in stats.warnings if "lost for" in w and "regained" in w]
    assert len(gaps) == 1 and float(gaps[0].split("lost for ")[1].split(" s")[0]) < 2.0
