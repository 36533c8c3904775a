# A third world for the closed loop, laid out after the workshop's behaviours were built
# and never used to choose them: the workshop's rooms, tags and objects (so its ontology),
# arranged otherwise. The corridor runs above the office, the hall and the loading bay
# open off its east end, and the way on from the crate's spot (the hall door) lies ahead
# of the robot, not behind it as in the workshop. Coordinates in metres, angles in
# radians; rect = [x0, y0, x1, y1].
semnet: 1
kind: world
name: depot
ontology: ../../ontologies/workshop.yaml

rooms:
  office:      {rect: [0, 0, 4, 4], tag: W300-1001}
  corridor:    {rect: [0, 4, 8, 6], tag: W300-1002}
  hall:        {rect: [4, 6, 8, 10], tag: W300-1003}
  loading_bay: {rect: [8, 4, 12, 10], tag: W300-1004}

doors:
  - {rooms: [office, corridor], at: [2.0, 4.0], width: 1.0}
  - {rooms: [corridor, hall], at: [6.5, 6.0], width: 1.0}
  - {rooms: [hall, loading_bay], at: [8.0, 8.0], width: 1.0}

furniture:
  desk1:      {rect: [0.2, 0.2, 1.4, 0.7], tag: W300-2001}
  workbench1: {rect: [4.3, 8.9, 5.3, 9.7], tag: W300-2004}
  shelf2:     {rect: [11.2, 8.6, 11.7, 9.6], tag: W300-2003}

objects:
  crate1:     {shape: box,  size: 0.30, tag: W300-0001, label: metal crate}
  can1:       {shape: ball, size: 0.24, tag: W300-0002, label: wooden can}
  metal_can:  {shape: ball, size: 0.24, tag: W300-0004, label: metal can}

situations:
  no-object:   []
  metal-crate: [{object: crate1, at: [5.0, 5.0]}]
  wood-can:    [{object: can1, at: [5.0, 5.0]}]
  metal-can:   [{object: metal_can, at: [5.0, 5.0]}]

task: {deliver_to: loading_bay, spot: [5.0, 5.0]}
scripts:
  moving-object: {situation: metal-crate}
  fetch-ball: {situation: metal-can, deliver_to: office}

robot:
  start: [2.0, 2.0, 1.5708]
  start_jitter: [0.15, 0.15, 0.1]
  radius: 0.2
  forward_speed: 0.4
  loaded_speed: 0.25
  turn_speed: 1.0
  motion_noise: 0.02
  reach: 0.12

laser: {beams: 181, fov: 3.14159, range_max: 8.0, noise: 0.01, rate: 10}
# an angle-of-arrival reader, as the workshop's
rfid: {range: 1.5, full_strength_range: 0.5, min_strength: 0.2, miss_probability: 0.2, rate: 10, bearing_noise: 0.05}
physics: {rate: 20, control_rate: 10}
