#!/usr/bin/python3
"""Test of analysis/python/peeploc_crlb_plot.py (run by ctest: analysis_python_crlb_plot).

    /usr/bin/python3 tests/analysis/crlb_plot_py_test.py <analysis/python dir> <work dir>

Builds a small synthetic results.h5 (schema 3: crlb_m beside error_m, /crlb/grid)
and one without bounds, runs the script as a module and as a command, and checks
what it writes and skips, and that a grid whose size disagrees with nx x ny is an
error naming the file and group.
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


def write_file(path, with_bounds=True, grid_values=None):
    with h5py.File(path, "w") as f:
        est = f.create_group("/estimators")
        est.attrs["order"] = "peeploc,naive"
        est.attrs["scenario"] = "T"
        est.attrs["seed"] = np.uint64(7)
        est.attrs["schema_version"] = np.int64(3 if with_bounds else 2)
        for name, err in (("peeploc", [1.0, 2.0, np.nan]), ("naive", [0.1, 4.0, 3.0])):
            g = f.create_group("/estimators/%s/fixes" % name)
            g.create_dataset("error_m", data=np.array(err))
            if with_bounds:
                g.create_dataset("crlb_m", data=np.array([0.5, 1.0, 0.7]))
        walls = f.create_group("/world/walls")
        for c, v in (("x0_m", [0.0]), ("y0_m", [0.0]), ("x1_m", [4.0]), ("y1_m", [0.0])):
            walls.create_dataset(c, data=np.array(v))
        f.create_dataset("/truth/aps/x_m", data=np.array([0.5, 3.5]))
        f.create_dataset("/truth/aps/y_m", data=np.array([0.5, 2.5]))
        if with_bounds:
            g = f.create_group("/crlb/grid")
            g.attrs["x0_m"], g.attrs["y0_m"], g.attrs["step_m"] = 0.5, 0.5, 1.0
            g.attrs["nx"], g.attrs["ny"], g.attrs["readings_per_ap"] = np.int64(4), np.int64(3), np.int64(150)
            values = grid_values if grid_values is not None else np.r_[np.linspace(0.2, 1.0, 11), np.nan]
            g.create_dataset("crlb_m", data=values)


def main():
    pydir, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    sys.path.insert(0, pydir)
    import peeploc_crlb_plot as cp

    with_bounds = os.path.join(work, "with.h5")
    without = os.path.join(work, "without.h5")
    write_file(with_bounds)
    write_file(without, with_bounds=False)

    pairs = cp.read_error_bound_pairs(with_bounds)
    check(sorted(pairs) == ["naive", "peeploc"], "both estimators have pairs: %s" % sorted(pairs))
    check(np.allclose(pairs["peeploc"][0], [1.0, 2.0]) and np.allclose(pairs["peeploc"][1], [0.5, 1.0]),
          "the NaN error is left out with its bound")
    check(cp.read_error_bound_pairs(without) == {}, "no crlb_m: no pairs")
    grid = cp.read_grid(with_bounds)
    check(grid is not None and grid[2].shape == (3, 4), "grid reshaped to (ny, nx)")

    out = os.path.join(work, "out")
    written = cp.write_crlb_figures([with_bounds, without], out)
    names = [n for n, _ in written]
    check(names == ["crlb_map_T_seed7.png", "crlb_error_vs_bound.png"], "written: %s" % names)
    for n in names:
        check(os.path.getsize(os.path.join(out, n)) > 1000, n + " is a PNG with content")

    bad = os.path.join(work, "bad.h5")
    write_file(bad, grid_values=np.ones(5))
    proc = subprocess.run([sys.executable, os.path.join(pydir, "peeploc_crlb_plot.py"), bad, "-o",
                           os.path.join(work, "bad_out")], capture_output=True, text=True)
    check(proc.returncode == 1, "a bad grid exits 1 (got %d)" % proc.returncode)
    check("bad.h5: /crlb/grid: 5 values for nx=4 x ny=3" in proc.stderr, "error names file and group: "
          + proc.stderr)
    proc = subprocess.run([sys.executable, os.path.join(pydir, "peeploc_crlb_plot.py"), without, "-o",
                           os.path.join(work, "none_out")], capture_output=True, text=True)
    check(proc.returncode == 0 and "no crlb_m" in proc.stderr, "a file without bounds is skipped with a notice")

    if FAILURES:
        print("%d failure(s)" % len(FAILURES))
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
