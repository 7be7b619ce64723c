# Sweep of the NLOS strength: every material's multipath_excess scaled by 3
# (defaults drywall 0.08, concrete 0.15, glass 0.04, brick 0.10; docs/parameters.md).
# With nlos_multipath_x{0,0p5,2}.yaml and baseline.yaml (x1) the sweep of
# scenarios/studies/nlos_strength.py (peeploc against peeploc_nlos).
name: nlos_multipath_x3
description: materials.*.multipath_excess x 3, everything else as in the paper scenarios.
set:
  materials.drywall.multipath_excess: 0.24
  materials.concrete.multipath_excess: 0.45
  materials.glass.multipath_excess: 0.12
  materials.brick.multipath_excess: 0.3
