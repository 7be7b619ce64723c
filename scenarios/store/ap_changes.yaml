# AP changes in the map store (docs/store.md "Change detection", issue 21):
# floorplan A's outline (paper Table 2) with nine explicitly placed APs, so the
# moves stay inside the building whatever the seed, and a crowd of 40 walks fed
# to the store as 10 daily batches of 4 walks (--walks). AP 2 moves 8 m after
# walk 16 (day 4), AP 4 is replaced by the other model after walk 20 (day 5),
# AP 6 moves 6 m after walk 24 (day 6). The test points are simulated in the
# final state; scenarios/store/ap_changes_none.yaml is the same world unchanged.
name: ap_changes
seed: 20261
building:
  length_m: 94.17
  width_m: 37.40
  layout: corridor_rooms
aps:
  placement: explicit
  height_m: 2.5
  list:
    - {x_m: 10.0, y_m: 8.0, model: netgear_r6300v2}
    - {x_m: 10.0, y_m: 29.0, model: asus_rt_ac86u}
    - {x_m: 31.0, y_m: 8.0, model: netgear_r6300v2}
    - {x_m: 31.0, y_m: 29.0, model: asus_rt_ac86u}
    - {x_m: 47.0, y_m: 18.7, model: netgear_r6300v2}
    - {x_m: 63.0, y_m: 8.0, model: asus_rt_ac86u}
    - {x_m: 63.0, y_m: 29.0, model: netgear_r6300v2}
    - {x_m: 84.0, y_m: 8.0, model: asus_rt_ac86u}
    - {x_m: 84.0, y_m: 29.0, model: netgear_r6300v2}
  changes:
    - {ap: 2, after_walk: 16, move_m: [8, 0]}
    - {ap: 4, after_walk: 20, replace_with: asus_rt_ac86u}
    - {ap: 6, after_walk: 24, move_m: [0, -6]}
client:
  height_m: 1.75
crowd:
  walks: 40
test_points:
  count: 30
