# The single-floor dataset pinned by tests/sim/floors_test.cc
# (SingleFloor.DatasetIsUnchangedByTheFloorsCode): small and fast.
name: golden
seed: 7
building:
  length_m: 30
  width_m: 12
aps:
  counts:
    netgear_r6300v2: 2
    asus_rt_ac86u: 1
  min_spacing_m: 5
crowd:
  walks: 2
  pdr_limit_m: 20
test_points:
  count: 3
  duration_s: 2
  min_aps: 2
