"""The simulator: ray casting, continuous motion, sensors, gripper, tutors and the raw log."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from semnet_cli.errors import SemnetError
from semnet_cli.io.mcap_log import read_messages, summarize
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.sim.foxglove import FOXGLOVE_SCAN_TOPIC
from semnet_cli.sim.geometry import point_segment_distance
from semnet_cli.sim.raycast import cast_rays
from semnet_cli.sim.simulation import ACTIONS, Simulation
from semnet_cli.sim.world_file import load_world, world_from_text

DEMO_WORLD = Path("demos/moving_object/world.yaml")

CORRIDOR = """\
semnet: 1
kind: world
rooms:
  a: {rect: [0, 0, 4, 2], tag: T-A}
  b: {rect: [4, 0, 8, 2], tag: T-B}
doors:
  - {rooms: [a, b], at: [4.0, 1.0], width: 1.0}
furniture:
  crate: {rect: [6.5, 0.2, 7.5, 1.0], tag: T-F}
objects:
  cube: {shape: box, size: 0.3, tag: T-C}
  ball: {shape: ball, size: 0.24, tag: T-BALL}
situations:
  empty: []
  cube: [{object: cube, at: [2.6, 1.0]}]
  both: [{object: cube, at: [2.6, 1.0]}, {object: ball, at: [1.0, 1.5]}]
task: {deliver_to: b, spot: [2.6, 1.0]}
robot: {start: [1.0, 1.0, 0.0], start_jitter: [0, 0, 0], motion_noise: 0.0}
laser: {beams: 91, noise: 0.0}
rfid: {range: 1.5, miss_probability: 0.0}
"""


@pytest.fixture(scope="module")
def corridor():
    return world_from_text(CORRIDOR, "corridor.yaml")


# ----------------------------------------------------------------------------- ray casting
def _brute_force(origin, angle, segments, circles, range_max):
    """Per ray and per shape, solved independently of cast_rays' vectorised formulas."""
    ox, oy = origin
    d = np.array([math.cos(angle), math.sin(angle)])
    best = math.inf
    for xa, ya, xb, yb in segments:
        m = np.array([[d[0], xa - xb], [d[1], ya - yb]])
        if abs(np.linalg.det(m)) < 1e-12:
            continue
        t, u = np.linalg.solve(m, np.array([xa - ox, ya - oy]))
        if t >= 0 and 0 <= u <= 1:
            best = min(best, t)
    for cx, cy, r in circles:
        # closest approach of the ray's line to the centre, then back off along the chord
        along = (cx - ox) * d[0] + (cy - oy) * d[1]
        miss2 = (cx - ox) ** 2 + (cy - oy) ** 2 - along**2
        if miss2 > r * r:
            continue
        half = math.sqrt(r * r - miss2)
        for t in sorted((along - half, along + half)):
            if t >= 0:
                best = min(best, t)
                break
    return range_max if best > range_max else best


def _tangent(origin, angle, circles, tolerance=1e-9):
    """Whether the ray's line passes a disc's rim within ``tolerance`` (a tangent ray)."""
    ox, oy = origin
    dx, dy = math.cos(angle), math.sin(angle)
    return any(abs(abs((cx - ox) * dy - (cy - oy) * dx) - r) < tolerance for cx, cy, r in circles)


coord = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    origin=st.tuples(coord, coord),
    segments=st.lists(st.tuples(coord, coord, coord, coord), max_size=6),
    circles=st.lists(st.tuples(coord, coord, st.floats(0.05, 2.0)), max_size=4),
    angles=st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=8),
)
def test_ray_cast_matches_brute_force(origin, segments, circles, angles):
    seg = np.array(segments, dtype=float).reshape(-1, 4)
    cir = np.array(circles, dtype=float).reshape(-1, 3)
    # a sensor never sits on a surface (the robot cannot overlap walls); there the hit at
    # t = 0 is decided by the sign of rounding errors
    if len(seg):
        assume(point_segment_distance(np.array([origin]), seg).min() > 1e-3)
        # nor is a wall shorter than a micrometre: along a segment of almost no length the
        # cross product both sides divide by sits at their parallel-ray threshold (1e-12),
        # and which side of it a rounding error falls decides hit or miss
        assume(np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]).min() > 1e-6)
    assume(all(abs(math.hypot(cx - origin[0], cy - origin[1]) - r) > 1e-3 for cx, cy, r in circles))
    # also graze every segment's ends and every disc's rim, where off-by-a-bit bugs live
    for xa, ya, xb, yb in segments:
        for px, py in ((xa, ya), (xb, yb)):
            base = math.atan2(py - origin[1], px - origin[0])
            angles = [*angles, base - 0.02, base + 0.02]
    for cx, cy, r in circles:
        dist = math.hypot(cx - origin[0], cy - origin[1])
        if dist > r:
            base, half = math.atan2(cy - origin[1], cx - origin[0]), math.asin(r / dist)
            angles = [*angles, base + half * 0.98, base + half * 1.02]
    ranges, which = cast_rays(origin, np.array(angles), seg, cir, 20.0)
    for angle, got, hit in zip(angles, ranges, which):
        if _tangent(origin, angle, circles):
            continue  # a ray that just touches a disc hits or misses by the sign of a rounding error
        want = _brute_force(origin, angle, seg, cir, 20.0)
        assert got == pytest.approx(want, abs=1e-6)
        assert (hit == -1) == (want == 20.0) or got == pytest.approx(20.0)


def test_scan_in_a_corridor_sees_the_walls(corridor):
    sim = Simulation(corridor, "empty", seed=0)
    scan = sim.reset().scans[0]
    assert len(scan.ranges) == 91
    # beams at -90, 0, +90 degrees from (1, 1) facing +x: walls at y=0, the crate's front face at x=6.5, y=2
    assert scan.ranges[0] == pytest.approx(1.0)
    assert scan.ranges[45] == pytest.approx(5.5)
    assert scan.ranges[90] == pytest.approx(1.0)
    assert scan.intensities[45] == 2.0 and scan.intensities[0] == 1.0


# ----------------------------------------------------------------------------- motion
def test_forward_turn_and_canonical_commands(corridor):
    sim = Simulation(corridor, "empty", seed=0)
    sim.reset()
    obs = sim.step("forward")
    assert obs.pose.x == pytest.approx(1.0 + 0.4 * 0.1) and obs.pose.y == pytest.approx(1.0)
    obs = sim.step({"action": "left"})
    assert obs.pose.theta == pytest.approx(0.1)
    obs = sim.step({"linear": 0.0, "angular": -5.0})  # clipped to the turn speed
    assert obs.pose.theta == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(SemnetError, match="unknown action"):
        sim.step("fly")
    with pytest.raises(SemnetError, match="unknown action"):
        sim.step({"action": "fly", "linear": 0.1})
    with pytest.raises(SemnetError, match="gripper"):
        sim.step({"action": "stop", "gripper": "ajar"})


def test_collisions_stop_motion_and_nothing_penetrates_walls(corridor):
    sim = Simulation(corridor, "empty", seed=0)
    sim.reset()
    sim.step({"action": "left", "angular": 1.0})
    for _ in range(16):  # face +y (pi/2)
        sim.step("left")
    assert abs(sim.theta - math.pi / 2) < 0.2
    for _ in range(40):
        sim.step("forward")
    assert sim.blocked_steps > 0
    assert 2.0 - sim.y >= sim.world.robot.radius - 1e-9
    assert 2.0 - sim.y < sim.world.robot.radius + 0.03  # it got right up to the wall


@settings(max_examples=25, deadline=None)
@given(actions=st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=60), seed=st.integers(0, 2**16))
def test_no_teleport_and_no_overlap(actions, seed):
    world = load_world(DEMO_WORLD)
    sim = Simulation(world, "blue-box", seed=seed)
    sim.reset()
    walls = np.concatenate([world.walls(), world.furniture_segments()])
    vmax = max(world.robot.forward_speed, world.robot.loaded_speed)
    period = sim.control_period_ns / 1e9
    prev = (sim.x, sim.y, sim.theta)
    prev_box = sim.object_pose("box1")
    for action in actions:
        obs = sim.step(action)
        step = math.hypot(obs.pose.x - prev[0], obs.pose.y - prev[1])
        assert step <= vmax * period * 1.5  # 1.5: wheel-slip noise headroom
        assert abs(math.remainder(obs.pose.theta - prev[2], 2 * math.pi)) <= world.robot.turn_speed * period * 1.5
        box = sim.object_pose("box1")
        assert (
            math.hypot(box[0] - prev_box[0], box[1] - prev_box[1])
            <= vmax * period * 1.5 + 1e-3 + world.robot.turn_speed * period * 1.5 * 0.6
        )
        assert point_segment_distance(np.array([[obs.pose.x, obs.pose.y]]), walls).min() >= world.robot.radius - 1e-9
        assert math.hypot(box[0] - obs.pose.x, box[1] - obs.pose.y) >= world.robot.radius + 0.15 - 1e-3
        prev, prev_box = (obs.pose.x, obs.pose.y, obs.pose.theta), box


def test_grasp_needs_reach_and_then_the_object_moves_with_the_robot(corridor):
    sim = Simulation(corridor, "cube", seed=0)
    sim.reset()
    sim.step("grasp")
    assert sim.holding is None  # the cube is 1.6 m away
    sim.step("release")
    while sim.x < 2.6 - 0.2 - 0.15 - 0.05:
        sim.step("forward")
    sim.step("grasp")
    assert sim.holding == "cube"
    before = np.array(sim.object_pose("cube")[:2])
    robot_before = np.array([sim.x, sim.y])
    for _ in range(10):
        sim.step("forward")  # loaded speed
    moved = np.array(sim.object_pose("cube")[:2]) - before
    assert moved == pytest.approx(np.array([sim.x, sim.y]) - robot_before)
    assert moved[0] == pytest.approx(10 * 0.25 * 0.1)
    sim.step("release")
    assert sim.holding is None
    for _ in range(3):
        sim.step("right")
    assert np.array(sim.object_pose("cube")[:2]) == pytest.approx(before + moved)


def test_pushing_a_free_object_moves_it_along(corridor):
    sim = Simulation(corridor, "cube", seed=0)
    sim.reset()
    for _ in range(60):
        sim.step("forward")
    cube = sim.object_pose("cube")
    assert cube[0] > 2.6 + 0.5  # pushed
    assert cube[0] - sim.x == pytest.approx(0.2 + 0.15, abs=2e-3)  # touching the bumper, not inside


def test_rfid_reads_in_range_with_strength(corridor):
    sim = Simulation(corridor, "both", seed=0)
    obs = sim.reset()
    reading = obs.rfid[0]
    assert "T-A" in reading.tags and "T-B" not in reading.tags  # area tag of the room the robot is in
    strength = dict(zip(reading.tags, reading.strength))
    assert strength["T-A"] == 1.0 and strength["T-BALL"] == 1.0  # the ball is 0.5 m away
    assert "T-C" not in strength  # the cube is 1.6 m away, beyond the 1.5 m range
    assert "T-F" not in strength  # the crate is 6 m away
    for _ in range(5):
        obs = sim.step("forward")  # 0.2 m: the cube is now 1.4 m away
    strength = dict(zip(obs.rfid[-1].tags, obs.rfid[-1].strength))
    assert strength["T-C"] == pytest.approx(1.0 - 0.8 * (1.4 - 0.5) / 1.0, abs=2e-3)


def test_rfid_misses_reads_at_the_configured_rate():
    world = world_from_text(CORRIDOR.replace("miss_probability: 0.0", "miss_probability: 0.3"))
    sim = Simulation(world, "empty", seed=3)
    sim.reset()
    reads = [("T-A" in r.tags) for _ in range(500) for r in sim.step("stop").rfid]
    assert abs(1 - np.mean(reads) - 0.3) < 0.05


def test_unknown_situation_is_a_one_line_error(corridor):
    with pytest.raises(SemnetError, match="unknown situation 'party'"):
        Simulation(corridor, "party")


# ----------------------------------------------------------------------------- runs and logs
def test_moving_object_run_delivers_the_box_and_logs_spec_topics(tmp_path: Path):
    out = tmp_path / "demo.mcap"
    result = simulate(DEMO_WORLD, "moving-object", out, seed=0, duration=59)
    assert result.situation == "blue-box" and result.script_completed and result.task_succeeded
    assert result.blocked_steps == 0
    assert "E200-0001" in result.tags_read
    summary = summarize(out)
    counts = {t.topic: t.count for t in summary.topics}
    assert counts == {"/rfid": 590, "/cmd": 589, "/scan": 590, "/pose": 590, FOXGLOVE_SCAN_TOPIC: 590}
    schemas = {t.topic: t.schema for t in summary.topics}
    assert schemas[FOXGLOVE_SCAN_TOPIC] == "foxglove.LaserScan"
    assert summary.end_ns == 58_900_000_000 and summary.metadata["semnet.simulation"]["script"] == "moving-object"
    actions, rooms, grasped = set(), set(), False
    scan = fox = None
    for m in read_messages(out):
        if m.topic == "/cmd":
            assert set(m.msg) == {"linear", "angular", "gripper", "action"}
            actions.add(m.msg["action"])
            grasped |= m.msg["gripper"] == "closed"
        elif m.topic == "/pose":
            rooms.add(m.msg.get("room"))
        elif m.topic == "/scan" and m.t_ns == 10_000_000_000:
            scan = m.msg
        elif m.topic == FOXGLOVE_SCAN_TOPIC and m.t_ns == 10_000_000_000:
            fox = m.msg
        elif m.topic == "/rfid":
            assert len(m.msg["tags"]) == len(m.msg["strength"])
    assert actions <= set(ACTIONS) and {"forward", "left", "grasp", "release"} <= actions
    assert grasped and rooms == {"bed_room", "living_room", "kitchen", "storage_room"}
    assert set(scan) == {"ranges", "angle_min", "angle_increment", "range_max"} and len(scan["ranges"]) == 181
    assert fox["ranges"] == scan["ranges"] and fox["timestamp"] == {"sec": 10, "nsec": 0}
    assert fox["start_angle"] == scan["angle_min"] and fox["end_angle"] == pytest.approx(-scan["angle_min"], abs=1e-5)
    assert set(fox["pose"]) == {"position", "orientation"} and fox["frame_id"] == "world"


def test_explore_tours_every_room_without_the_box(tmp_path: Path):
    out = tmp_path / "history.mcap"
    result = simulate(DEMO_WORLD, "explore", out, seed=1, duration=39)
    assert result.situation == "no-object" and result.script_completed and not result.task_succeeded
    rooms = {m.msg.get("room") for m in read_messages(out, ["/pose"])}
    assert rooms == {"bed_room", "living_room", "kitchen", "storage_room"}
    object_tags = {"E200-0001", "E200-0002", "E200-0003", "E200-0004", "E200-0005", "E200-0006"}
    assert not object_tags & set(result.tags_read)
    assert {"E200-1001", "E200-1002", "E200-1003", "E200-1004", "E200-2001", "E200-2002"} <= set(result.tags_read)


@pytest.mark.parametrize("situation", ["red-ball", "red-box", "blue-ball", "red-only", "ball-only"])
def test_every_test_object_is_delivered(tmp_path: Path, situation: str):
    result = simulate(DEMO_WORLD, "moving-object", tmp_path / "run.mcap", seed=7, situation=situation)
    assert result.task_succeeded and result.blocked_steps == 0


def test_no_object_run_follows_the_route_without_grasping(tmp_path: Path):
    out = tmp_path / "empty.mcap"
    result = simulate(DEMO_WORLD, "moving-object", out, seed=2, situation="no-object")
    assert result.script_completed and not result.task_succeeded
    assert result.final_pose["room"] == "storage_room"
    assert {m.msg["action"] for m in read_messages(out, ["/cmd"])} <= {
        "forward",
        "forward_left",
        "forward_right",
        "left",
        "right",
        "stop",
    }


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path: Path):
    a, b, c = tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "c.mcap"
    simulate(DEMO_WORLD, "moving-object", a, seed=5, duration=20)
    simulate(DEMO_WORLD, "moving-object", b, seed=5, duration=20)
    simulate(DEMO_WORLD, "moving-object", c, seed=6, duration=20)
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()


def test_duration_fixes_the_log_span_and_bad_arguments_fail(tmp_path: Path):
    out = tmp_path / "short.mcap"
    result = simulate(DEMO_WORLD, "explore", out, duration=3.9)
    assert result.duration_s == pytest.approx(3.8) and not result.script_completed
    assert {t.topic: t.count for t in summarize(out).topics}["/pose"] == 39
    with pytest.raises(SemnetError, match="unknown script"):
        simulate(DEMO_WORLD, "dance", tmp_path / "x.mcap")
    with pytest.raises(SemnetError, match="--duration"):
        simulate(DEMO_WORLD, "explore", tmp_path / "x.mcap", duration=-1)
    assert not (tmp_path / "x.mcap").exists()


def test_cli_simulate_prints_json_and_bad_worlds_exit_2(tmp_path: Path, capsys):
    import json

    from semnet_cli.cli import main

    out = tmp_path / "run.mcap"
    assert (
        main(
            [
                "simulate",
                "--world",
                str(DEMO_WORLD),
                "--script",
                "moving-object",
                "--situation",
                "red-ball",
                "--seed",
                "4",
                "--duration",
                "5",
                "--out",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["situation"] == "red-ball" and doc["duration_s"] == pytest.approx(4.9) and out.exists()
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        DEMO_WORLD.read_text().replace("width: 1.0}", "width: 9.0}", 1)
    )  # its ontology path is now wrong too
    assert main(["simulate", "--world", str(bad), "--script", "explore", "--out", str(tmp_path / "no.mcap")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"semnet: error: {bad}:") and "\n" not in err
    assert "does not fit" in err and "and 1 more" in err and "cannot use ontology" in err
    assert not (tmp_path / "no.mcap").exists()


def test_cli_scripts_take_their_situation_and_room_from_the_world_file(tmp_path: Path, capsys):
    import json

    from semnet_cli.cli import main

    workshop = Path("demos/workshop/world.yaml")
    out = tmp_path / "fetch.mcap"
    args = ["simulate", "--world", str(workshop), "--script", "fetch-ball", "--duration", "1", "--json"]
    assert main([*args, "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["situation"] == "metal-can"
    # a world without a scripts block: Moving Object runs in the situation whose object
    # stands at the task's spot; fetch-ball has no default: one line naming what to set
    plain = tmp_path / "plain.yaml"
    text = workshop.read_text().replace("ontology: ../../ontologies/", f"ontology: {Path.cwd()}/ontologies/")
    plain.write_text(text.split("\nscripts:")[0] + "\n" + text.split("office}\n", 1)[1])
    base = ["simulate", "--world", str(plain), "--duration", "1", "--json"]
    assert main([*base, "--script", "moving-object", "--out", str(tmp_path / "m.mcap")]) == 0
    assert json.loads(capsys.readouterr().out)["situation"] == "metal-crate"
    assert main([*base, "--script", "fetch-ball", "--out", str(tmp_path / "n.mcap")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"semnet: error: {plain}") and "scripts.fetch-ball.situation" in err and "\n" not in err
    assert not (tmp_path / "n.mcap").exists()
