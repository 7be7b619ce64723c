# scenarios/store/ap_changes.yaml without its aps.changes: the reference the
# change-detection study scores against (docs/store.md).
name: ap_changes_none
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
client:
  height_m: 1.75
crowd:
  walks: 40
test_points:
  count: 30
