"""A body that grazes a wall or a jamb slides along it (Simulation._slide)."""

from __future__ import annotations

import math

from test_furniture_delivery import _world

from semnet_cli.sim.simulation import Simulation


def test_a_robot_driving_into_a_wall_at_an_angle_slides_along_it():
    sim = Simulation(_world(), "empty", seed=0)
    sim.x, sim.y, sim.theta = 2.0, 3.7, math.pi / 4  # 0.1 m short of contact with the wall at y = 4
    for _ in range(20):
        sim.step("forward")  # 0.4 m/s for 2 s: 0.8 m, about 0.57 m of it along x
    assert sim.blocked_steps > 0 and sim.y <= 4.0 - 0.2 + 1e-9
    assert sim.x > 2.0 + 0.5  # slid along the wall, not stopped at the first contact (x = 2.1)


def test_a_robot_grazing_a_doorways_jamb_slides_past_it():
    sim = Simulation(_world(), "empty", seed=0)
    sim.x, sim.y, sim.theta = 3.5, 2.31, 0.0  # its rim passes 0.01 m inside the jamb at (4, 2.5)
    for _ in range(30):
        sim.step("forward")
    assert sim.blocked_steps > 0 and sim.x > 4.3 and sim.y < 2.31  # through the door, pushed off the jamb
