#!/usr/bin/python3
"""Convert the UJI long-term Wi-Fi fingerprinting dataset (Mendoza-Silva et al.,
Data 2018, CC BY 4.0; ../shared/data/uji-longterm) to the interchange CSV
format, version 1 (docs/interchange.md), with its floor column.

Training sets become labelled RSS-only crowd rows (one scan per fingerprint),
test sets RSS-only test rows (one test point per fingerprint, truth given).
RSS 100 means "not detected" and is left out.

usage: convert_uji.py DATA_DIR OUT_DIR [--train trn01,trn02] [--test tst02,tst04]
"""
import csv
import os
import sys

import numpy as np

from converter_args import parse_converter_args


def main():
    a = parse_converter_args(__doc__, {"--train": dict(default="trn01,trn02"),
                                       "--test": dict(default="tst02,tst04")})
    with open(os.path.join(a.out_dir, "measurements.csv"), "w", newline="") as f:
        f.write("# UJI long-term Wi-Fi fingerprinting dataset (CC BY 4.0), converted by scripts/convert_uji.py\n")
        w = csv.writer(f)
        w.writerow(["kind", "trace", "time_s", "ap", "rssi_dbm", "x_m", "y_m", "truth_x_m",
                    "truth_y_m", "device", "floor"])
        rows = 0
        for kind, sets in (("crowd", a.train), ("test", a.test)):
            for name in sets.split(","):
                rss = np.loadtxt(os.path.join(a.data_dir, name + "rss.csv"), delimiter=",", ndmin=2)
                crd = np.loadtxt(os.path.join(a.data_dir, name + "crd.csv"), delimiter=",", ndmin=2)
                for i in range(rss.shape[0]):
                    x, y, floor = crd[i, 0], crd[i, 1], int(crd[i, 2])
                    for j in np.nonzero(rss[i] < 100)[0]:
                        label = (repr(float(x)), repr(float(y))) if kind == "crowd" else ("", "")
                        w.writerow([kind, "%s-%04d" % (name, i), "0", "uji%03d" % j,
                                    repr(float(rss[i, j])), label[0], label[1], repr(float(x)),
                                    repr(float(y)), "galaxy_s3", floor])
                        rows += 1
    print("wrote %s: %d rows" % (a.out_dir, rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
