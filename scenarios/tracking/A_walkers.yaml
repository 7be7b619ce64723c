# Floorplan A of the paper (scenarios/paper/A.yaml, Table 2) with 20 walking
# clients to be tracked (docs/tracking.md, issue 17). The crowd, the APs and
# the test points are floorplan A's; the tracking walks are crowd-like walks
# (GPS at an entrance, then 70 m of PDR with the crowd's error model) ranged by
# the test client's device, tracked from the PDR hand-off on.
# Keys and defaults: docs/scenarios.md; sources of the defaults: docs/parameters.md.
name: A_walkers
seed: 20241
description: >-
  Paper floorplan A with 20 tracked client walks: ekf against the static 2 s
  window locator on the peeploc and oracle_slope maps (docs/results.md).
building:
  length_m: 94.17
  width_m: 37.40
  layout: corridor_rooms
aps:
  placement: generated
  counts:
    netgear_r6300v2: 5
    asus_rt_ac86u: 4
client:
  height_m: 1.75
crowd:
  walks: 10
test_points:
  count: 11
tracking:
  walks: 20
  length_m: 70
  start: entrance
estimators:
  - name: peeploc
  - name: oracle_slope
