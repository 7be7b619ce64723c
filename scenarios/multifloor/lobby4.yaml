# A 4-floor building with its own layout per floor (issue 19,
# building.floors.layouts): an open ground-floor lobby with two shop blocks
# (explicit walls, the entrances at both ends), and above it the corridor-and-
# rooms offices of tower5 on floors 1 to 3, floor 3 with larger rooms. Stairs
# and an elevator at the corridor's ends. Keys and defaults: docs/scenarios.md
# ("Floors", "Barometer"); sources of the defaults: docs/parameters.md.
name: lobby4
seed: 19004
description: >-
  Four-floor building, 48 x 22 m: an open lobby on the ground floor, offices
  (corridor and rooms) above, stairs and an elevator, concrete slabs.
building:
  length_m: 48
  width_m: 22
  layout: explicit
  walls:
    # Two shop blocks (drywall, the default interior material).
    - {from: [14, 0], to: [14, 7]}
    - {from: [14, 7], to: [24, 7]}
    - {from: [24, 7], to: [24, 0]}
    - {from: [26, 22], to: [26, 15]}
    - {from: [26, 15], to: [36, 15]}
    - {from: [36, 15], to: [36, 22]}
  entrance_points: [[0, 11], [48, 11]]
  floors:
    count: 4
    height_m: 3.2
    links:
      # The stairwell has a 3 m square opening through the slabs.
      - {position: [6, 11], kind: stairs, length_m: 7.5, opening_m: 3}
      - {position: [42, 11], kind: elevator, length_m: 15}
    layouts:
      - {floor: 1, layout: corridor_rooms}
      - {floor: 2, layout: corridor_rooms}
      - {floor: 3, layout: corridor_rooms, room_width_m: 8}
aps:
  placement: generated
  counts:
    netgear_r6300v2: 2
    asus_rt_ac86u: 1
crowd:
  walks: 12
test_points:
  count: 15
