# A second world for checking that learning is not tuned to the apartment: a workshop with
# an office, a corridor, a workshop hall and a loading bay, other furniture, and objects
# that are told apart by material rather than colour (docs/learning.md). The object
# hierarchy is one level deeper than the apartment's (crate1 -> crate -> container ->
# movable_object) and there are more pieces of furniture.
semnet: 1
name: workshop
defaults: {energy: 4}
nodes:
  place:          {label: Place}
  office:         {label: Office}
  corridor:       {label: Corridor}
  hall:           {label: Workshop Hall}
  loading_bay:    {label: Loading Bay}
  equipment:      {label: Equipment}
  desk:           {label: Desk}
  shelf:          {label: Shelf}
  workbench:      {label: Workbench}
  desk1:          {label: Desk1}
  shelf1:         {label: Shelf1}
  shelf2:         {label: Shelf2}
  workbench1:     {label: Workbench1}
  workbench2:     {label: Workbench2}
  movable_object: {label: Movable Obj.}
  container:      {label: Container}
  crate:          {label: Crate}
  can:            {label: Can}
  crate1:         {label: Crate1}
  can1:           {label: Can1}
  material:       {label: Material}
  metal:          {label: Metal}
  wood:           {label: Wood}
  plastic:        {label: Plastic}
links:
  - [office, place, is-a]
  - [corridor, place, is-a]
  - [hall, place, is-a]
  - [loading_bay, place, is-a]
  - [desk, equipment, is-a]
  - [shelf, equipment, is-a]
  - [workbench, equipment, is-a]
  - [desk1, desk, is-a]
  - [shelf1, shelf, is-a]
  - [shelf2, shelf, is-a]
  - [workbench1, workbench, is-a]
  - [workbench2, workbench, is-a]
  - [container, movable_object, is-a]
  - [crate, container, is-a]
  - [can, container, is-a]
  - [crate1, crate, is-a]
  - [can1, can, is-a]
  - [metal, material, is-a]
  - [wood, material, is-a]
  - [plastic, material, is-a]
tags:
  "W300-0001": [crate1, metal]   # the metal crate of the demonstration
  "W300-0002": [can1, wood]      # a wooden can: another kind and another material (the generalisation test)
  "W300-0003": [crate, wood]     # a wooden crate
  "W300-0004": [can, metal]      # a metal can
  "W300-0005": [wood]            # something wooden, of no known kind
  "W300-0006": [can1]            # the can with its material label torn off
  "W300-1001": [office]
  "W300-1002": [corridor]
  "W300-1003": [hall]
  "W300-1004": [loading_bay]
  "W300-2001": [desk1]
  "W300-2002": [shelf1]
  "W300-2003": [shelf2]
  "W300-2004": [workbench1]
  "W300-2005": [workbench2]
