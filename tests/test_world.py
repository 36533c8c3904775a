"""World files: the demo apartment's geometry, the room graph, and one-line errors with lines."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.errors import SemnetError
from semnet_cli.pipelines.simulate import load_checked_world
from semnet_cli.sim.geometry import Rect, point_segment_distance
from semnet_cli.sim.world import RfidSpec
from semnet_cli.sim.world_file import load_world, world_from_text

DEMO_WORLD = Path("demos/moving_object/world.yaml")

MINIMAL = """\
semnet: 1
kind: world
name: two rooms
rooms:
  a: {rect: [0, 0, 4, 4], tag: T-A}
  b: {rect: [4, 0, 8, 4], tag: T-B}
doors:
  - {rooms: [a, b], at: [4.0, 2.0], width: 1.0}
furniture:
  desk: {rect: [0.5, 0.5, 1.5, 1.0], tag: T-D}
objects:
  cube: {shape: box, size: 0.3, tag: T-C}
situations:
  empty: []
  cube: [{object: cube, at: [6.0, 2.0]}]
task: {deliver_to: a, spot: [6.0, 2.0]}
robot: {start: [2.0, 2.0, 0.0]}
"""


def _error(text: str) -> SemnetError:
    with pytest.raises(SemnetError) as info:
        world_from_text(text, "w.yaml")
    return info.value


def test_demo_world_has_the_papers_apartment():
    world = load_world(DEMO_WORLD)
    assert list(world.rooms) == ["bed_room", "living_room", "kitchen", "storage_room"]
    assert set(world.furniture) == {"sofa1", "table1", "chair1", "chair2", "chair3"}
    assert {"no-object", "blue-box", "red-ball", "red-box", "blue-ball", "red-only", "ball-only"} <= set(
        world.situations
    )
    assert world.situations["no-object"] == ()
    assert world.task.deliver_to == "storage_room"
    # the tags are the ontology's: each object tag activates what the apartment database says
    tags = load_ontology("ontologies/apartment.yaml").tags
    assert tags[world.objects["box1"].tag] == ("box1", "blue")
    assert tags[world.objects["ball1"].tag] == ("ball1", "red")
    for room in world.rooms.values():
        assert tags[room.tag] == (room.id,)
    for f in world.furniture.values():
        assert tags[f.tag] == (f.id,)


def test_walls_have_gaps_exactly_at_the_doors():
    world = load_world(DEMO_WORLD)
    walls = world.walls()
    for door in world.doors:
        d = point_segment_distance(np.array([door.center]), walls).min()
        assert d == pytest.approx(door.width / 2)
    # a point on the closed wall between bed room and storage room touches a wall
    assert point_segment_distance(np.array([[4.0, 6.0]]), walls).min() == pytest.approx(0.0)
    # the outer boundary is closed: 4 rooms x 4 edges, shared walls once, 3 gaps split 3 edges in two
    assert len(walls) == 12 + 3


def test_room_graph_tour_and_shortest_path():
    world = load_world(DEMO_WORLD)
    assert world.tour("bed_room") == ["bed_room", "living_room", "kitchen", "storage_room"]
    path = world.room_path("living_room", "storage_room")
    assert [room for room, _ in path] == ["living_room", "kitchen", "storage_room"]
    assert path[0][1] is None and path[1][1].rooms == ("living_room", "kitchen")
    assert world.room_at(2.0, 6.0) == "bed_room" and world.room_at(9.0, 9.0) is None


def test_rect_geometry():
    r = Rect(0, 0, 2, 1)
    assert r.center == (1.0, 0.5) and r.contains(1, 0.5) and not r.contains(1, 0.5, margin=0.6)
    assert r.distance(3, 1) == pytest.approx(1.0) and r.distance(1, 0.5) == 0.0
    assert r.overlaps(Rect(1, 0, 3, 1)) and not r.overlaps(Rect(2, 0, 3, 1))


def test_rfid_strength_falls_with_distance_and_stops_at_range():
    spec = RfidSpec(range=1.5, full_strength_range=0.5, min_strength=0.2)
    values = [spec.strength(d) for d in np.linspace(0, 1.5, 31)]
    assert values[0] == 1.0 and spec.strength(0.5) == 1.0
    assert all(a >= b for a, b in zip(values, values[1:]))
    assert spec.strength(1.5) == pytest.approx(0.2) and spec.strength(1.5001) == 0.0


def test_minimal_world_loads():
    world = world_from_text(MINIMAL)
    assert world.name == "two rooms" and world.situations["cube"][0].x == 6.0
    assert world.robot.forward_speed == 0.4 and world.laser.beams == 181


@pytest.mark.parametrize(
    ("edit", "line", "fragment"),
    [
        (
            ("  a: {rect: [0, 0, 4, 4], tag: T-A}", "  a: {rect: [0, 0, 4, 4], tag: T-A, colour: red}"),
            5,
            "unknown key 'colour'",
        ),
        (("  b: {rect: [4, 0, 8, 4], tag: T-B}", "  b: {rect: [3, 0, 8, 4], tag: T-B}"), 6, "overlaps room 'a'"),
        (("at: [4.0, 2.0]", "at: [3.0, 2.0]"), 8, "not on a wall shared"),
        (("at: [4.0, 2.0], width: 1.0", "at: [4.0, 2.0], width: 5.0"), 8, "does not fit"),
        (("tag: T-D", "tag: T-A"), 10, "already carried by"),
        (("[{object: cube, at: [6.0, 2.0]}]", "[{object: sphere, at: [6.0, 2.0]}]"), 15, "unknown object 'sphere'"),
        (("[{object: cube, at: [6.0, 2.0]}]", "[{object: cube, at: [9.0, 2.0]}]"), 15, "outside every room"),
        (("robot: {start: [2.0, 2.0, 0.0]}", "robot: {start: [1.0, 0.7, 0.0]}"), 17, "overlaps furniture 'desk'"),
        (("[{object: cube, at: [6.0, 2.0]}]", "[{object: cube, at: [2.2, 2.0]}]"), 15, "overlaps the robot's start"),
        (
            ("task: {deliver_to: a,", "task: {deliver_to: c,"),
            16,
            "delivers to 'c', neither a room nor a piece of furniture",
        ),
        (("semnet: 1", "semnet: 2"), 1, "format version"),
        (("shape: box", "shape: cone"), 12, "object shape must be one of"),
        (("robot: {start: [2.0, 2.0, 0.0]}", "robot: {start: [2.0, 2.0]}"), 17, "robot start"),
    ],
)
def test_bad_worlds_name_the_line(edit, line, fragment):
    old, new = edit
    assert old in MINIMAL
    err = _error(MINIMAL.replace(old, new, 1))
    assert err.path == "w.yaml" and err.line == line, err.render()
    assert fragment in err.message


def test_objects_of_a_situation_must_not_overlap():
    text = MINIMAL.replace("objects:\n", "objects:\n  ball: {shape: ball, size: 0.2, tag: T-E}\n").replace(
        "[{object: cube, at: [6.0, 2.0]}]", "[{object: cube, at: [6.0, 2.0]}, {object: ball, at: [6.2, 2.0]}]"
    )
    err = _error(text)
    assert err.line == 16 and "object 'ball' in situation 'cube' overlaps object 'cube'" in err.message


def test_every_problem_is_reported_at_once():
    text = MINIMAL.replace("tag: T-D", "tag: T-A").replace("width: 1.0", "width: -1")
    err = _error(text)
    assert "and 1 more" in err.message and "already carried" in err.message and "must be positive" in err.message


def test_only_the_safe_loader_is_used():
    err = _error("!!python/object/apply:os.system ['echo pwned']\n")
    assert "malformed YAML" in err.message


def test_malformed_yaml_and_missing_file(tmp_path: Path):
    err = _error("semnet: 1\nrooms: [\n")
    assert err.line is not None and "malformed YAML" in err.message
    with pytest.raises(SemnetError, match="no such file"):
        load_world(tmp_path / "nope.yaml")


def test_world_tags_are_checked_against_the_ontology(tmp_path: Path):
    text = DEMO_WORLD.read_text().replace("tag: E200-2005", "tag: E200-9999")
    text = text.replace(
        "ontology: ../../ontologies/apartment.yaml", f"ontology: {Path('ontologies/apartment.yaml').resolve()}"
    )
    path = tmp_path / "world.yaml"
    path.write_text(text)
    with pytest.raises(SemnetError) as info:
        load_checked_world(path)
    assert "E200-9999" in info.value.message and "tag database" in info.value.message
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "E200-9999" in row)
    assert info.value.line == line
    assert load_world(path).furniture["chair3"].tag == "E200-9999"


def test_door_normal_points_out_of_the_room():
    world = load_world(DEMO_WORLD)
    door = world.doors[1]  # living room -> kitchen, a wall at x = 4
    assert door.vertical
    assert door.normal_from(world.rooms["living_room"]) == (1.0, 0.0)
    assert door.normal_from(world.rooms["kitchen"]) == (-1.0, 0.0)
    assert math.isclose(door.center[0], 4.0)


def test_a_world_says_what_its_scripts_run_in_and_deliver_to():
    from semnet_cli.pipelines.closedloop import task_of
    from semnet_cli.sim.tutors import script_goal, script_situation
    from semnet_cli.sim.world import ScriptSpec

    world = world_from_text(
        MINIMAL + "scripts:\n  moving-object: {situation: cube}\n  fetch-ball: {situation: cube, deliver_to: b}\n"
    )
    assert world.scripts == {"moving-object": ScriptSpec("cube", None), "fetch-ball": ScriptSpec("cube", "b")}
    assert script_situation(world, "fetch-ball") == "cube" and script_goal(world, "fetch-ball") == "b"
    assert script_goal(world, "moving-object") is None  # the task's room
    assert task_of("cube", world) == "fetch-ball" and task_of("empty", world) == "moving-object"
    plain = world_from_text(MINIMAL)  # Moving Object: the situation at the task's spot; fetch-ball: named errors
    assert script_situation(plain, "moving-object") == "cube"
    with pytest.raises(SemnetError, match=r"scripts\.fetch-ball\.situation"):
        script_situation(plain, "fetch-ball")
    with pytest.raises(SemnetError, match=r"scripts\.fetch-ball\.deliver_to"):
        script_goal(plain, "fetch-ball")
    apartment = load_world(DEMO_WORLD)
    assert (
        script_situation(apartment, "fetch-ball") == "ball-in-bed-room"
        and script_goal(apartment, "fetch-ball") == "kitchen"
    )
    workshop = load_world(Path("demos/workshop/world.yaml"))
    assert (
        script_situation(workshop, "moving-object") == "metal-crate" and script_goal(workshop, "fetch-ball") == "office"
    )


@pytest.mark.parametrize(
    "block, fragment",
    [
        ("scripts:\n  dance: {situation: cube}\n", "unknown script 'dance'"),
        ("scripts:\n  fetch-ball: {situation: nowhere}\n", "unknown situation 'nowhere'"),
        ("scripts:\n  fetch-ball: {deliver_to: attic}\n", "delivers to 'attic', neither a room"),
        ("scripts:\n  fetch-ball: {room: a}\n", "room"),
    ],
)
def test_a_bad_scripts_block_is_named_at_its_line(block, fragment):
    error = _error(MINIMAL + block)
    assert fragment in error.render() and error.render().startswith("w.yaml:19: ")  # the script's line
