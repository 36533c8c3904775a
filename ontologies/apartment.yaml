# The apartment of Fonooni, Hellstrom & Janlert (ICAART 2012), reconstructed from Table 1.
# Object instances link only to their class; their colour comes through their RFID tag,
# so box1 has one link, box two, movable_object two and color three (SPEC section 3).
semnet: 1
name: apartment
defaults: {energy: 4}
nodes:
  place:          {label: Place}
  living_room:    {label: Living Room}
  bed_room:       {label: Bed Room}
  kitchen:        {label: Kitchen}
  storage_room:   {label: Storage Room}
  furniture:      {label: Furniture}
  sofa:           {label: Sofa}
  table:          {label: Table}
  chair:          {label: Chair}
  sofa1:          {label: Sofa1}
  table1:         {label: Table1}
  chair1:         {label: Chair1}
  chair2:         {label: Chair2}
  chair3:         {label: Chair3}
  movable_object: {label: Movable Obj.}
  box:            {label: Box}
  ball:           {label: Ball}
  box1:           {label: Box1}
  ball1:          {label: Ball1}
  color:          {label: Color}
  blue:           {label: Blue}
  red:            {label: Red}
  green:          {label: Green}
links:
  - [living_room, place, is-a]
  - [bed_room, place, is-a]
  - [kitchen, place, is-a]
  - [storage_room, place, is-a]
  - [sofa, furniture, is-a]
  - [table, furniture, is-a]
  - [chair, furniture, is-a]
  - [sofa1, sofa, is-a]
  - [table1, table, is-a]
  - [chair1, chair, is-a]
  - [chair2, chair, is-a]
  - [chair3, chair, is-a]
  - [box, movable_object, is-a]
  - [ball, movable_object, is-a]
  - [box1, box, is-a]
  - [ball1, ball, is-a]
  - [blue, color, is-a]
  - [red, color, is-a]
  - [green, color, is-a]
tags:
  # movable objects: the instance and its colour
  "E200-0001": [box1, blue]      # the blue box of the demonstration
  "E200-0002": [ball1, red]      # the red ball of the paper's test
  # test objects that reuse the classes without new instances (no change to link counts)
  "E200-0003": [box, red]        # a red box
  "E200-0004": [ball, blue]      # a blue ball
  "E200-0005": [red]             # something red, of no known kind
  "E200-0006": [ball1]           # the ball with its colour label torn off
  # rooms
  "E200-1001": [living_room]
  "E200-1002": [bed_room]
  "E200-1003": [kitchen]
  "E200-1004": [storage_room]
  # furniture
  "E200-2001": [sofa1]
  "E200-2002": [table1]
  "E200-2003": [chair1]
  "E200-2004": [chair2]
  "E200-2005": [chair3]
