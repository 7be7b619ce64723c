# A 5-floor building (issue 19) with a stairwell at one end of the corridor and
# an elevator at the other: the corridor-and-rooms layout on five floors 3.2 m
# apart, 3 APs per floor. Keys and defaults: docs/scenarios.md ("Floors",
# "Barometer"); sources of the defaults: docs/parameters.md.
name: tower5
seed: 19005
description: >-
  Five-floor building: 48 x 22 m, stairs and an elevator, concrete slabs.
building:
  length_m: 48
  width_m: 22
  layout: corridor_rooms
  floors:
    count: 5
    height_m: 3.2
    links:
      - {position: [6, 11], kind: stairs, length_m: 7.5}
      # An elevator: a ride of one floor (~3 s at 1 m/s) plus the wait, as
      # walking-equivalent metres at the walker's speed.
      - {position: [42, 11], kind: elevator, length_m: 15}
aps:
  placement: generated
  counts:
    netgear_r6300v2: 2
    asus_rt_ac86u: 1
crowd:
  walks: 12
test_points:
  count: 15
