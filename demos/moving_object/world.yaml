# The apartment of the paper's Moving Object experiment, as a 2-D world for `semnet simulate`.
# Four 4 m x 4 m rooms in a ring with one wall closed: bed room -> living room -> kitchen ->
# storage room, so that the history tour and the demonstration follow the same route and see
# rooms and furniture about equally often (only the box differs between the two phases).
# Coordinates in metres, angles in radians; rect = [x0, y0, x1, y1].
semnet: 1
kind: world
name: apartment
ontology: ../../ontologies/apartment.yaml   # every tag below must be in its tag database

rooms:                                       # room tags are area tags (read anywhere inside)
  bed_room:     {rect: [0, 4, 4, 8], tag: E200-1002}
  living_room:  {rect: [0, 0, 4, 4], tag: E200-1001}
  kitchen:      {rect: [4, 0, 8, 4], tag: E200-1003}
  storage_room: {rect: [4, 4, 8, 8], tag: E200-1004}

doors:
  - {rooms: [bed_room, living_room], at: [2.0, 4.0], width: 1.0}
  - {rooms: [living_room, kitchen], at: [4.0, 2.0], width: 1.0}
  - {rooms: [kitchen, storage_room], at: [6.0, 4.0], width: 1.0}

furniture:                                   # point tags at the centre unless tag_at is given
  sofa1:  {rect: [0.3, 1.4, 1.1, 2.6], tag: E200-2001}
  table1: {rect: [5.4, 0.4, 6.6, 1.2], tag: E200-2002}
  chair1: {rect: [4.7, 0.6, 5.1, 1.0], tag: E200-2003}
  chair2: {rect: [6.9, 0.6, 7.3, 1.0], tag: E200-2004}
  chair3: {rect: [5.8, 0.02, 6.2, 0.38], tag: E200-2005}

objects:                                     # size: side of a box, diameter of a ball
  box1:       {shape: box,  size: 0.30, tag: E200-0001, label: blue box}
  ball1:      {shape: ball, size: 0.24, tag: E200-0002, label: red ball}
  red_box:    {shape: box,  size: 0.30, tag: E200-0003, label: red box}
  blue_ball:  {shape: ball, size: 0.24, tag: E200-0004, label: blue ball}
  red_thing:  {shape: ball, size: 0.24, tag: E200-0005, label: something red}
  plain_ball: {shape: ball, size: 0.24, tag: E200-0006, label: ball without colour label}

situations:                                  # what stands where; the test objects take the box's place
  no-object: []
  blue-box:  [{object: box1, at: [2.0, 2.0]}]
  red-ball:  [{object: ball1, at: [2.0, 2.0]}]
  red-box:   [{object: red_box, at: [2.0, 2.0]}]
  blue-ball: [{object: blue_ball, at: [2.0, 2.0]}]
  red-only:  [{object: red_thing, at: [2.0, 2.0]}]
  ball-only: [{object: plain_ball, at: [2.0, 2.0]}]
  ball-in-bed-room: [{object: ball1, at: [3.0, 5.4]}]   # the second behaviour: fetch the red ball to the kitchen

task: {deliver_to: storage_room, spot: [2.0, 2.0]}

robot:
  start: [2.0, 6.6, -1.5708]                 # in the bed room, facing the living room door
  start_jitter: [0.15, 0.15, 0.1]
  radius: 0.2
  forward_speed: 0.4
  loaded_speed: 0.25
  turn_speed: 1.0
  motion_noise: 0.02
  reach: 0.12

laser: {beams: 181, fov: 3.14159, range_max: 8.0, noise: 0.01, rate: 10}
rfid: {range: 1.5, full_strength_range: 0.5, min_strength: 0.2, miss_probability: 0.2, rate: 10}
physics: {rate: 20, control_rate: 10}
