# A kitchen table, the people who sit at it and the cups on it: the ontology of demos/negation
# (issue 12: negation and quantity). Each cup, the table and the person carry one RFID tag.
semnet: 1
name: kitchen_table
description: >-
  Two examples beyond the paper: clear the table only when nobody sits at it (an inhibitor
  learned from the person's absence), and serve exactly three cups (a count in the Cup node).
defaults: {energy: 2}
nodes:
  table:   {label: Table}
  table1:  {label: Table1}
  person:  {label: Person}
  person1: {label: Person1}
  cup:     {label: Cup}
  cup1:    {label: Cup1}
  cup2:    {label: Cup2}
  cup3:    {label: Cup3}
  cup4:    {label: Cup4}
  cup5:    {label: Cup5}
  cup6:    {label: Cup6}
  cup7:    {label: Cup7}
links:
  - [table1, table, is-a]
  - [person1, person, is-a]
  - [cup1, cup, is-a]
  - [cup2, cup, is-a]
  - [cup3, cup, is-a]
  - [cup4, cup, is-a]
  - [cup5, cup, is-a]
  - [cup6, cup, is-a]
  - [cup7, cup, is-a]
tags:
  "T-TABLE1": [table1]
  "T-PERSON1": [person1]
  "T-CUP1": [cup1]
  "T-CUP2": [cup2]
  "T-CUP3": [cup3]
  "T-CUP4": [cup4]
  "T-CUP5": [cup5]
  "T-CUP6": [cup6]
  "T-CUP7": [cup7]
