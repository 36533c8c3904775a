"""The RFID reader's tag bearing (an antenna array's angle of arrival, sim/sensors.py), the
object-bearing percept it gives the event coding (lowlevel/percepts.py, coding.py,
sampler.py), and the sensing tutor that uses it and looks round in rooms with more than
one doorway where the way on lies behind the object (sim/tutors.py, pipelines/simulate.py;
docs/closed_loop.md)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import LogMessage, rfid_problem
from semnet_cli.lowlevel.coding import PERCEPT_CODING, TURN_EDGES, EventCoding
from semnet_cli.lowlevel.events import Event, sensory_distance
from semnet_cli.lowlevel.percepts import read_aim
from semnet_cli.lowlevel.psl import PSL
from semnet_cli.lowlevel.sampler import EventSampler
from semnet_cli.pipelines.simulate import sensing_tutor, simulate, turn_round, world_coding
from semnet_cli.pipelines.train_lowlevel import reads_bearings
from semnet_cli.sim.sensors import read_rfid
from semnet_cli.sim.simulation import Simulation
from semnet_cli.sim.world_file import load_world, world_from_text

ROOT = Path(__file__).resolve().parent.parent
APARTMENT = ROOT / "demos" / "moving_object" / "world.yaml"
WORKSHOP = ROOT / "demos" / "workshop" / "world.yaml"
DEPOT = ROOT / "demos" / "depot" / "world.yaml"
S = 1_000_000_000

CODING = EventCoding(
    n_sectors=0,
    range_edges=(),
    bearing_edges=(-0.9, -0.12, 0.12, 0.9),
    room_tags=("R1", "R2"),
    fixed_tags=("F1",),
    object_edges=(0.6,),
    object_bearing=True,
    tag_memory=3,
)


def test_the_reader_gives_each_point_tags_bearing_from_the_heading() -> None:
    world = load_world(WORKSHOP)
    world = replace(world, rfid=replace(world.rfid, bearing_noise=0.0, miss_probability=0.0))
    rng = np.random.default_rng(0)
    # in the corridor at (6, 1), heading north: the crate at (7, 1) is to the right, 90 degrees
    read = read_rfid(world, 0, 6.0, 1.0, [("W300-0001", 7.0, 1.0)], rng, theta=math.pi / 2)
    msg = read.to_msg()
    assert msg["tags"] == ["W300-0001", "W300-1002"]  # the crate, the corridor's area tag
    assert msg["bearing"] == [round(-math.pi / 2, 3), None]  # an area tag has no bearing
    assert rfid_problem(msg) is None
    plain = replace(world, rfid=replace(world.rfid, bearing_noise=None))
    assert "bearing" not in read_rfid(plain, 0, 6.0, 1.0, [("W300-0001", 7.0, 1.0)], rng).to_msg()


def test_a_plain_readers_draws_are_those_of_before() -> None:
    """No bearing error is drawn without an antenna array (nor with a noiseless one): the
    apartment's logs keep their bytes; a noisy array draws once more per point tag read."""
    world = load_world(APARTMENT)
    assert world.rfid.bearing_noise is None
    objects = [("E200-0001", 2.5, 2.0)]
    streams = {}
    for noise in (None, 0.0, 0.05):
        rng = np.random.default_rng(3)
        spec = replace(world, rfid=replace(world.rfid, bearing_noise=noise, miss_probability=0.0))
        read = read_rfid(spec, 0, 2.0, 2.0, objects, rng)
        streams[noise] = (read.tags, read.strength, float(rng.random()))
    assert streams[None] == streams[0.0]
    assert streams[0.05][:2] == streams[None][:2] and streams[0.05][2] != streams[None][2]


def test_bad_bearings_are_one_line_errors() -> None:
    assert rfid_problem({"tags": ["A"], "bearing": [0.1, 0.2]}) == '"bearing" must be a list as long as "tags"'
    assert "radians in [-pi, pi]" in (rfid_problem({"tags": ["A"], "bearing": [4.0]}) or "")
    assert "radians in [-pi, pi]" in (rfid_problem({"tags": ["A"], "bearing": [True]}) or "")
    assert rfid_problem({"tags": ["A", "B"], "strength": [0.5, 1.0], "bearing": [None, -0.3]}) is None


def test_a_bad_bearing_noise_in_a_world_file_names_its_place() -> None:
    text = WORKSHOP.read_text().replace("bearing_noise: 0.05", "bearing_noise: -1")
    with pytest.raises(SemnetError, match=r"world.yaml:\d+: rfid bearing_noise must be >= 0"):
        world_from_text(text, str(WORKSHOP))


def test_read_aim_takes_the_strongest_object_tag_with_a_bearing() -> None:
    known = {"R1", "F1"}
    msg = {"tags": ["F1", "R1", "X", "Y"], "strength": [1.0, 1.0, 0.4, 0.9], "bearing": [0.5, None, -1.0, 0.3]}
    assert read_aim(msg, known) == 0.3  # Y is stronger than X; F1 is a landmark
    assert read_aim({"tags": ["X"], "strength": [1.0]}, known) is None  # a plain reader's read
    assert read_aim({"tags": ["X"], "bearing": [None]}, known) is None


def test_the_object_bearing_percept_sits_before_the_object_and_is_remembered() -> None:
    sampler = EventSampler(CODING)
    assert CODING.dimension_names() == ("room", "object_bearing", "object")
    sampler.take(LogMessage("/rfid", 0, {"tags": ["R2"], "strength": [1.0], "bearing": [None]}))
    assert sampler.event(1).sectors == (2, 0, 0)  # no object: no bearing
    sampler.take(LogMessage("/rfid", 2, {"tags": ["R2", "X"], "strength": [1.0, 0.7], "bearing": [None, -0.5]}))
    assert sampler.event(3).sectors == (2, 2, 2)  # -0.5 rad: bin 2 (right), strength 0.7: bin 2
    sampler.take(LogMessage("/rfid", 4, {"tags": ["R2"], "strength": [1.0], "bearing": [None]}))
    assert sampler.event(5).sectors == (2, 2, 2)  # a missed read: the latest bearing stands
    for t in (6, 8):
        sampler.take(LogMessage("/rfid", t, {"tags": ["R2"], "strength": [1.0], "bearing": [None]}))
    assert sampler.event(9).sectors == (2, 0, 0)  # forgotten after tag_memory reads
    # the same reads coded without the sampler's running lists give the same
    reads = [{"tags": ["R2", "X"], "strength": [1.0, 0.7], "bearing": [None, 1.0]}]
    assert CODING.tag_features("R2", reads) == (2, 5, 2)


def test_codings_without_the_bearing_keep_their_dict_and_with_it_round_trip() -> None:
    assert "object_bearing" not in PERCEPT_CODING.to_dict()
    assert EventCoding.from_dict(CODING.to_dict()) == CODING
    with pytest.raises(SemnetError, match="object_bearing must be true or false"):
        EventCoding.from_dict({**CODING.to_dict(), "object_bearing": 1})
    with pytest.raises(SemnetError, match="need bearing_edges"):
        EventCoding.from_dict({**CODING.to_dict(), "bearing_edges": []})
    assert world_coding(load_world(WORKSHOP)).object_bearing
    assert not world_coding(load_world(APARTMENT)).object_bearing


def test_the_tutor_turns_round_where_the_way_on_lies_behind_the_object() -> None:
    workshop, apartment = load_world(WORKSHOP), load_world(APARTMENT)
    # the crate at (7, 1), entered by the office door (4, 1): the hall door (6, 2) was
    # passed on the way, up and back to the left: 135 degrees
    side, angle = turn_round(Simulation(workshop, "metal-crate", 0))
    assert side == "left" and angle == pytest.approx(3 * math.pi / 4)
    # the can at the same spot, to the office: straight back, away from the hall door (left)
    side, angle = turn_round(Simulation(workshop, "metal-can", 0, "office"))
    assert side == "right" and angle == pytest.approx(math.pi)
    # the apartment: the way on is ahead of every object (its demonstrations keep their bytes)
    assert turn_round(Simulation(apartment, "blue-box", 0)) == ("", 0.0)
    assert turn_round(Simulation(apartment, "ball-in-bed-room", 0, "kitchen")) == ("", 0.0)
    assert turn_round(Simulation(workshop, "no-object", 0)) == ("", 0.0)


@pytest.mark.parametrize(
    ("world_path", "script", "situation", "seed"),
    [
        (WORKSHOP, "moving-object", "metal-crate", 0),
        (WORKSHOP, "moving-object", "metal-crate", 2),
        (WORKSHOP, "fetch-ball", "metal-can", 0),
        (DEPOT, "moving-object", "metal-crate", 0),
        (DEPOT, "fetch-ball", "metal-can", 0),
    ],
)
def test_the_sensing_tutor_delivers_past_the_wall_beside_the_object(
    world_path: Path, script: str, situation: str, seed: int
) -> None:
    """The trace of the last round: the crate's tag read 1.5 m away, the nearest return the
    wall by the hall door. With the tag's bearing the tutor turns to the crate; after the
    grasp, in the corridor (two doorways and a dead end), it turns round towards the way
    on and keeps the doorway it chose (seed 2 turned back to the dead end without that).
    The can goes the other way, to the office. The depot (the same rooms laid out
    otherwise, the way on ahead of the crate) was never used to choose any of it."""
    world = load_world(world_path)
    goal = "office" if script == "fetch-ball" else None
    sim = Simulation(world, situation, seed, goal)
    obs = sim.reset(seed)
    tutor = sensing_tutor(sim, script, world_coding(world))
    while obs.t < 60 and not tutor.done:
        obs = sim.step(tutor.command(obs))
    assert sim.task_succeeded() and sim.holding is None  # released in the target room


def test_a_substitute_keeps_the_object_bearing_bin_where_it_decides_a_grasp() -> None:
    """front, object bearing, object: the unseen event (front 0, the can to the left) stood
    for "in front and ahead, grasp" by the fewest bins; with the bearing's bin kept, for
    "to the left, turn left" (the workshop's early grasps, 9 of 20 runs before)."""
    ahead = Event((0, 3, 1), "open", "forward")
    left = Event((2, 4, 1), "open", "left")
    library = PSL().fit([[ahead, left, ahead, left]])
    unseen = Event((0, 4, 1), "open", "forward")
    assert library.nearest_known(unseen, sensory=True, kept=(-1,)) == ahead
    assert library.nearest_known(unseen, sensory=True, kept=(-1,), exact=(-2,)) == left
    assert sensory_distance(unseen, ahead, (-1,), (-2,)) == (0, 1, 1, 1, 0)
    assert sensory_distance(unseen, left, (-1,), (-2,)) == (0, 0, 1, 2, 1)


def test_a_network_learned_from_a_bearing_reader_codes_the_bearing(tmp_path: Path) -> None:
    workshop, apartment = tmp_path / "w.mcap", tmp_path / "a.mcap"
    simulate(WORKSHOP, "explore", workshop, seed=0, duration=1.0, tutor="sensing")
    simulate(APARTMENT, "explore", apartment, seed=0, duration=1.0, tutor="sensing")
    assert reads_bearings([str(workshop)]) and not reads_bearings([str(apartment)])
    assert not reads_bearings([str(workshop), str(apartment)]) and not reads_bearings([])


def test_the_turn_since_the_grasp_is_summed_from_the_robots_own_commands() -> None:
    coding = EventCoding(n_sectors=0, range_edges=(), turn_edges=TURN_EDGES)
    assert coding.dimension_names() == ("turned",) and TURN_EDGES[:3] == (0.4, 0.8, 1.2)
    sampler = EventSampler(coding)

    def cmd(t: float, angular: float, gripper: str) -> None:
        sampler.take(LogMessage("/cmd", round(t * S), {"linear": 0.0, "angular": angular, "gripper": gripper}))

    cmd(0.0, 1.0, "open")  # turning with the gripper open counts nothing
    assert sampler.event(round(0.9 * S)).sectors == (0,)
    cmd(1.0, 0.0, "closed")  # the grasp starts the count
    cmd(2.0, 1.0, "closed")  # left at 1 rad/s ...
    assert sampler.event(round(2.5 * S)).sectors == (1,)  # 0.5 rad: 0.4 <= 0.5 < 0.8
    cmd(3.0, -1.0, "closed")  # ... then right: the magnitude is summed
    assert sampler.event(round(3.3 * S)).sectors == (3,)  # 1.0 + 0.3 = 1.3 rad
    cmd(4.0, 0.0, "open")  # released: back to 0
    assert sampler.event(round(4.5 * S)).sectors == (0,)
    assert "turn_edges" not in PERCEPT_CODING.to_dict()
    assert EventCoding.from_dict(coding.to_dict()) == coding
    assert world_coding(load_world(WORKSHOP)).turn_edges == TURN_EDGES
