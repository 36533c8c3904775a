# A second world for `semnet simulate` (bench/bench_learning.py learns in it beside the
# apartment): an office, a corridor, a workshop hall and a loading bay, laid out as an L
# rather than a ring, so that the history tour and the demonstration do not see the rooms
# equally often. The demonstration carries the metal crate from the corridor to the loading
# bay. Coordinates in metres, angles in radians; rect = [x0, y0, x1, y1].
semnet: 1
kind: world
name: workshop
ontology: ../../ontologies/workshop.yaml

rooms:
  office:      {rect: [0, 0, 4, 4], tag: W300-1001}
  corridor:    {rect: [4, 0, 10, 2], tag: W300-1002}
  hall:        {rect: [4, 2, 8, 7], tag: W300-1003}
  loading_bay: {rect: [8, 2, 12, 7], tag: W300-1004}

doors:
  - {rooms: [office, corridor], at: [4.0, 1.0], width: 1.0}
  - {rooms: [corridor, hall], at: [6.0, 2.0], width: 1.0}
  - {rooms: [hall, loading_bay], at: [8.0, 4.5], width: 1.0}

furniture:
  desk1:      {rect: [1.4, 0.2, 2.6, 0.7], tag: W300-2001}
  shelf1:     {rect: [7.8, 0.2, 8.4, 0.5], tag: W300-2002}
  shelf2:     {rect: [10.2, 5.4, 11.0, 5.9], tag: W300-2003}
  workbench1: {rect: [4.3, 3.9, 5.1, 4.9], tag: W300-2004}
  workbench2: {rect: [6.8, 5.6, 7.7, 6.4], tag: W300-2005}

objects:
  crate1:     {shape: box,  size: 0.30, tag: W300-0001, label: metal crate}
  can1:       {shape: ball, size: 0.24, tag: W300-0002, label: wooden can}
  wood_crate: {shape: box,  size: 0.30, tag: W300-0003, label: wooden crate}
  metal_can:  {shape: ball, size: 0.24, tag: W300-0004, label: metal can}
  wood_thing: {shape: ball, size: 0.24, tag: W300-0005, label: something wooden}
  plain_can:  {shape: ball, size: 0.24, tag: W300-0006, label: can without material label}

situations:
  no-object:   []
  metal-crate: [{object: crate1, at: [7.0, 1.0]}]
  wood-can:    [{object: can1, at: [7.0, 1.0]}]
  wood-crate:  [{object: wood_crate, at: [7.0, 1.0]}]
  metal-can:   [{object: metal_can, at: [7.0, 1.0]}]
  wood-only:   [{object: wood_thing, at: [7.0, 1.0]}]
  can-only:    [{object: plain_can, at: [7.0, 1.0]}]
  # the metal can in the hall, by the first workbench: off the sensing tutor's way (it
  # finds objects on its way, it does not search), so the second behaviour fetches the
  # metal can from the crate's spot (metal-can) to the office instead
  can-in-hall: [{object: metal_can, at: [6.0, 4.5]}]

task: {deliver_to: loading_bay, spot: [7.0, 1.0]}
# what the tutor scripts run in and deliver to in this world (the apartment's built-in
# defaults, blue-box and the kitchen, do not exist here)
scripts:
  moving-object: {situation: metal-crate}
  fetch-ball: {situation: metal-can, deliver_to: office}

robot:
  start: [2.0, 2.0, 0.0]
  start_jitter: [0.15, 0.15, 0.1]
  radius: 0.2
  forward_speed: 0.4
  loaded_speed: 0.25
  turn_speed: 1.0
  motion_noise: 0.02
  reach: 0.12

laser: {beams: 181, fov: 3.14159, range_max: 8.0, noise: 0.01, rate: 10}
# an angle-of-arrival reader (an antenna array): each point tag's bearing from the antenna,
# +-0.05 rad, which tells the tagged object from a wall beside it (docs/simulator.md)
rfid: {range: 1.5, full_strength_range: 0.5, min_strength: 0.2, miss_probability: 0.2, rate: 10, bearing_noise: 0.05}
physics: {rate: 20, control_rate: 10}
