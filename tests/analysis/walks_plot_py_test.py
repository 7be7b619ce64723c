#!/usr/bin/python3
"""Test of analysis/python/peeploc_walks_plot.py (run by ctest: analysis_python_walks_plot).

    /usr/bin/python3 tests/analysis/walks_plot_py_test.py <analysis/python dir> <work dir> [peeploc]

A synthetic results.h5 with one walk (two GPS rows, three indoor rows) and its
/refined_walks table: the reader keeps exactly the indoor rows, the figure is
written; a file without /refined_walks is exit 2 with a message naming it and
no figure.
"""

import os
import subprocess
import sys

import h5py
import numpy as np

FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL: " + message)


def write_file(path, refined=True):
    with h5py.File(path, "w") as f:
        f["/trajectory/walk"] = np.zeros(5, dtype=np.int32)
        f["/trajectory/time_ns"] = np.arange(5, dtype=np.int64) * 1_000_000_000
        f["/trajectory/est_x_m"] = np.array([0.0, 1.0, 2.5, 3.5, 4.5])
        f["/trajectory/est_y_m"] = np.array([0.0, 0.0, 1.0, 1.0, 1.0])
        f["/truth/trajectory/x_m"] = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
        f["/truth/trajectory/y_m"] = np.zeros(5)
        f["/walks/switch_ns"] = np.array([2_000_000_000], dtype=np.int64)
        for c, v in (("x0_m", 0.0), ("y0_m", -1.0), ("x1_m", 5.0), ("y1_m", -1.0)):
            f["/world/walls/" + c] = np.array([v])
        if refined:
            g = f.create_group("/refined_walks/peeploc_joint")
            g["x_m"] = np.array([0.0, 1.0, 2.1, 3.1, 4.1])
            g["y_m"] = np.array([0.0, 0.0, 0.1, 0.1, 0.1])
            g.attrs["ate_raw_pdr_m"] = 1.118
            g.attrs["ate_refined_m"] = 0.141


def main():
    py_dir, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    sys.path.insert(0, py_dir)
    import peeploc_walks_plot as wp

    good, bad = os.path.join(work, "walks.h5"), os.path.join(work, "plain.h5")
    write_file(good)
    write_file(bad, refined=False)
    data = wp.read_walks(good, "peeploc_joint")
    check(data["indoor"].tolist() == [False, False, True, True, True], "indoor rows: %s" % data["indoor"])
    check(np.allclose(data["refined"][0], [0.0, 1.0, 2.1, 3.1, 4.1]), "refined x read back")
    png = os.path.join(work, "walks.png")
    if os.path.exists(png):
        os.remove(png)
    script = os.path.join(py_dir, "peeploc_walks_plot.py")
    ok = subprocess.run([sys.executable, script, good, "-o", png], capture_output=True, text=True)
    check(ok.returncode == 0 and os.path.getsize(png) > 1000, "figure written: %s" % ok.stderr)
    png2 = os.path.join(work, "none.png")
    failed = subprocess.run([sys.executable, script, bad, "-o", png2], capture_output=True, text=True)
    check(failed.returncode == 2, "exit 2 without /refined_walks, got %d" % failed.returncode)
    check(failed.stderr.strip() == "peeploc_walks_plot: %s: no /refined_walks/peeploc_joint "
          "(no estimator refined the walks)" % bad, "message: %r" % failed.stderr)
    check(not os.path.exists(png2), "no figure after an error")
    print("%d failure(s)" % len(FAILURES))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
