# Known parameters for the calibration recovery check (docs/calibration.md):
# tests/eval/calibration_test.cc (3 seeds) and scripts/calibration_recovery_study.py
# (many seeds) simulate it, calibrate on the result and compare with these values.
# A 30 x 16 m open hall: the outline's material neither attenuates nor delays,
# so the NLOS model's wall terms are zero, as for a recording without a floor
# plan; four APs at 0 dBm so RSSI spans the low-RSSI NLOS term (reference
# -55 dBm); the beacon cutoff below every RSSI so no row is selected on RSSI;
# 4 ranging rows per second per AP keep the crowd small (~2000 rows).
name: calibration_known
seed: 1
building: {length_m: 30, width_m: 16, apron_m: 20, layout: explicit, exterior_material: open,
           entrance_points: [[0, 8], [30, 8]]}
materials: {open: {attenuation_db: 0, excess_delay_ns: 0, multipath_excess: 0}}
ap_models: {quiet: {tx_power_dbm: 0, proc_mean_ns: 10000, proc_sigma_ns: 300}}
aps:
  placement: explicit
  list:
    - {x_m: 3, y_m: 3, model: quiet}
    - {x_m: 27, y_m: 3, model: quiet}
    - {x_m: 15, y_m: 13, model: quiet}
    - {x_m: 8, y_m: 12, model: quiet}
radio:
  beacon: {cutoff_dbm: -100}
  ranging: {max_rate_hz: 4}
  noise: {sigma_ns: 20, outlier_fraction: 0.05, outlier_scale_ns: 150}
  nlos: {low_rssi_ns_per_db: 1.5}
crowd: {walks: 3}
test_points: {count: 3}
fingerprints: {training: none}
ftm: {enabled: false}
