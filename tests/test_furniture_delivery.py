"""Objects on furniture and delivery to a piece of furniture (docs/simulator.md)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from semnet_cli.errors import SemnetError
from semnet_cli.pipelines.simulate import simulate
from semnet_cli.sim.simulation import Simulation
from semnet_cli.sim.tutors import script_situation
from semnet_cli.sim.world_file import world_from_text

#: Two rooms; the cube stands on the desk, 0.1 m from its upper edge, and is delivered to
#: the shelf in the other room.
SHELVES = """\
semnet: 1
kind: world
name: shelves
rooms:
  a: {rect: [0, 0, 4, 4], tag: T-A}
  b: {rect: [4, 0, 8, 4], tag: T-B}
doors:
  - {rooms: [a, b], at: [4.0, 2.0], width: 1.0}
furniture:
  desk: {rect: [0.5, 0.5, 1.5, 1.0], tag: T-D}
  shelf: {rect: [6.5, 3.3, 7.5, 3.8], tag: T-S}
objects:
  cube: {shape: box, size: 0.3, tag: T-C}
situations:
  empty: []
  on-desk: [{object: cube, at: [1.0, 0.9], furniture: desk}]
  floor: [{object: cube, at: [6.0, 2.0]}]
task: {deliver_to: shelf, spot: [6.0, 2.0], radius: 0.5}
robot: {start: [2.0, 2.0, 0.0], start_jitter: [0.0, 0.0, 0.0], motion_noise: 0.0}
laser: {noise: 0.0}
"""


def _world(text: str = SHELVES):
    return world_from_text(text, "shelves.yaml")


def test_a_world_reads_objects_on_furniture_and_a_furniture_delivery():
    world = _world()
    placed = world.situations["on-desk"][0]
    assert placed.on == "desk" and (placed.x, placed.y) == (1.0, 0.9)
    assert world.task.deliver_to == "shelf" and world.task.radius == 0.5
    assert world.goal_room("shelf") == "b" and world.goal_room("a") == "a"
    # within 0.5 m of the shelf's outline (its corner at (6.5, 3.3)): 0.3 m and 0.6 m away
    assert world.delivered("shelf", 6.5 - 0.3, 3.3, 0.15, 0.5)
    assert not world.delivered("shelf", 6.5 - 0.6, 3.3, 0.15, 0.5)


@pytest.mark.parametrize(
    "placement, fragment",
    [
        ("{object: cube, at: [1.0, 0.9], furniture: bed}", "stands on unknown furniture 'bed'"),
        ("{object: cube, at: [2.0, 0.9], furniture: desk}", "is not on furniture 'desk''s top"),
        # 0.25 m from every edge: beyond 0.15 + 0.12 / 2 = 0.21
        ("{object: cube, at: [1.0, 0.75], furniture: desk}", "no gripper on the floor reaches it"),
        # on the floor where the desk stands
        ("{object: cube, at: [1.0, 0.9]}", "overlaps furniture 'desk'"),
    ],
)
def test_a_bad_placement_on_furniture_is_named_at_its_line(placement, fragment):
    text = SHELVES.replace("{object: cube, at: [1.0, 0.9], furniture: desk}", placement)
    with pytest.raises(SemnetError) as info:
        _world(text)
    assert fragment in info.value.render() and info.value.render().startswith("shelves.yaml:16: ")


def test_a_delivery_to_neither_room_nor_furniture_is_named():
    with pytest.raises(SemnetError) as info:
        _world(SHELVES.replace("deliver_to: shelf", "deliver_to: attic"))
    assert "delivers to 'attic', neither a room nor a piece of furniture" in info.value.render()


def test_an_object_on_furniture_is_above_the_laser_and_out_of_the_way():
    world = _world()
    on_desk = Simulation(world, "on-desk", seed=0)
    empty = Simulation(world, "empty", seed=0)
    # the laser sees the desk only
    assert np.array_equal(on_desk.reset(0).scans[0].ranges, empty.reset(0).scans[0].ranges)
    body = on_desk.bodies[0]
    assert body.on == "desk" and not body.lifted


def test_the_plan_tutor_takes_the_object_off_the_desk_and_puts_it_by_the_shelf(tmp_path: Path):
    path = tmp_path / "shelves.yaml"
    path.write_text(SHELVES)
    result = simulate(path, "moving-object", tmp_path / "run.mcap", seed=0, situation="on-desk", foxglove=False)
    assert result.task_succeeded
    sim = Simulation(_world(), "on-desk", seed=0)
    sim.x, sim.y, sim.theta = 1.0, 1.3, -math.pi / 2  # bumper at the desk's edge, facing it
    sim.step("grasp")
    body = sim.bodies[0]
    assert sim.holding == "cube" and body.lifted and body.on is None
    sim.step("release")  # released over the desk: it stands on it again
    assert body.on == "desk" and not body.lifted


def test_a_floor_object_is_delivered_to_the_shelf_too(tmp_path: Path):
    path = tmp_path / "shelves.yaml"
    path.write_text(SHELVES)
    result = simulate(path, "moving-object", tmp_path / "run.mcap", seed=0, situation="floor", foxglove=False)
    assert result.task_succeeded


def test_the_sensing_tutor_refuses_a_furniture_delivery(tmp_path: Path):
    path = tmp_path / "shelves.yaml"
    path.write_text(SHELVES)
    with pytest.raises(SemnetError, match="the sensing tutor delivers to rooms"):
        simulate(path, "moving-object", tmp_path / "run.mcap", situation="on-desk", tutor="sensing")
    assert not (tmp_path / "run.mcap").exists()


def test_moving_object_runs_by_default_in_the_situation_at_the_tasks_spot():
    assert script_situation(_world(), "moving-object") == "floor"  # its object stands at the spot
