# A 3-floor office (issue 19): the corridor-and-rooms layout repeated on three
# floors 3.5 m apart, one stairwell in the middle of the corridor, 4 APs per
# floor. Keys and defaults: docs/scenarios.md ("Floors", "Barometer");
# sources of the defaults: docs/parameters.md.
name: office3
seed: 19003
description: >-
  Three-floor office: 60 x 20 m, corridor and rooms on every floor, concrete
  slabs (ITU-R P.1238 office floor loss), one stair in the middle.
building:
  length_m: 60
  width_m: 20
  layout: corridor_rooms
  floors:
    count: 3
    height_m: 3.5
    links:
      - {position: [30, 10], kind: stairs, length_m: 8}
aps:
  placement: generated
  counts:
    netgear_r6300v2: 2
    asus_rt_ac86u: 2
crowd:
  walks: 10
test_points:
  count: 12
