#!/usr/bin/python3
"""The long version of tests/eval/calibration_test.cc (docs/calibration.md):
simulate scenarios/studies/calibration_known.yaml at seeds 1..N, calibrate each
dataset (`peeploc calibrate --json`), and print per parameter the mean and the
spread of the z-score (estimate - truth) / se over the seeds. Calibrated
uncertainties give z-scores of mean ~0 and spread ~1.

usage: calibration_recovery_study.py [N=20] [--peeploc build/app/peeploc]
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "analysis", "python"))
import peeploc_h5  # noqa: E402

SCENARIO = os.path.join(ROOT, "scenarios", "studies", "calibration_known.yaml")
# The scenario's values (calibration_known.yaml and the defaults it keeps).
TRUTH = {"noise_sigma_ns": 20.0, "outlier_fraction": 0.05, "outlier_scale_ns": 150.0,
         "nlos_low_rssi_ns_per_db": 1.5, "path_loss_exponent": 2.0, "shadowing_sigma_db": 3.0,
         "fading_sigma_db": 2.0}
REFERENCE_LOSS_DB = 40.05


def main():
    args = sys.argv[1:]
    peeploc = os.path.join(ROOT, "build", "app", "peeploc")
    if "--peeploc" in args:
        i = args.index("--peeploc")
        peeploc = args[i + 1]
        del args[i:i + 2]
    n = int(args[0]) if args else 20
    z = {}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, n + 1):
            data = os.path.join(tmp, "d%d.h5" % seed)
            subprocess.run([peeploc, "simulate", SCENARIO, "--seed", str(seed), "-q", "-o", data], check=True)
            out = subprocess.run([peeploc, "calibrate", "--data", data, "-o", os.path.join(tmp, "r.yaml"), "--json"],
                                 check=True, capture_output=True, text=True).stdout
            c = json.loads(out)
            aps = peeploc_h5.read_table(data, "truth/aps")
            for key, truth in TRUTH.items():
                e = c["radio"][key]
                z.setdefault(key, []).append((e["value"] - truth) / e["se"])
            for a, ap in enumerate(c["aps"]):
                z.setdefault("ap slope", []).append((ap["slope"]["value"] - 1.0) / ap["slope"]["se"])
                z.setdefault("ap t_proc_ns", []).append(
                    (ap["offset_ns"]["value"] - aps["processing_ns"][a]) / ap["offset_ns"]["se"])
                z.setdefault("ap rssi_at_1m_dbm", []).append(
                    (ap["rssi_at_1m_dbm"]["value"] - (aps["tx_power_dbm"][a] - REFERENCE_LOSS_DB))
                    / ap["rssi_at_1m_dbm"]["se"])
            z.setdefault("check.ks_residual", []).append(c["check"]["ks_residual"])
    print("%-26s %6s %8s %8s" % ("parameter", "n", "mean z", "sd z"))
    for key, v in z.items():
        v = np.array(v)
        if key.startswith("check."):
            print("%-26s %6d %8.3f %8s   (KS mean; max %.3f)" % (key, len(v), v.mean(), "", v.max()))
        else:
            print("%-26s %6d %8.3f %8.3f" % (key, len(v), v.mean(), v.std(ddof=1)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
