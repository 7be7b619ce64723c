#!/usr/bin/python3
"""Test of analysis/python/peeploc_tracking_plot.py (ctest: analysis_python_tracking_plot).

    /usr/bin/python3 tests/analysis/tracking_plot_py_test.py <analysis/python dir> <work dir> [peeploc]

Writes a results.h5 with the /tracks/<map>/<tracker> layout (walk, t_s, x_m,
y_m, status, error_m) and the tracking truth, and one without /tracks: the CDF
per map pools only converged epochs with their medians in the legend, the path
figure draws the true path, the best tracker (lowest mean error, not static)
and static for the first walk, and the file without /tracks is skipped with a note.
"""

import os
import shutil
import sys

import h5py
import numpy as np

FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL: " + message)


def write_file(path, with_tracks):
    with h5py.File(path, "w") as f:
        f.create_group("/meta")
        f["/meta"].attrs["scenario_name"] = "walk test"
        f["/meta"].attrs["seed"] = 3
        for c, v in (("x0_m", [0.0]), ("y0_m", [0.0]), ("x1_m", [10.0]), ("y1_m", [0.0])):
            f["/world/walls/" + c] = np.array(v)
        # Walk 1 first in the file: the figure takes the lowest walk index, 0.
        f["/tracking/readings/walk"] = np.array([1, 1, 0, 0, 0], dtype=np.int32)
        f["/tracking/readings/time_ns"] = np.array([0, 1, 0, 1, 2], dtype=np.int64) * 10**9
        f["/truth/tracking/reading_positions/x_m"] = np.array([5, 6, 0, 1, 2], dtype=float)
        f["/truth/tracking/reading_positions/y_m"] = np.zeros(5)
        if not with_tracks:
            return
        for tracker, err, status in (("ekf", [0.5, 1.0, 1.5, 9.0], [0, 0, 0, 2]),
                                     ("smoother", [0.8, 1.2, 1.6, 1.0], [0, 0, 0, 0]),
                                     ("static", [2.0, 3.0, 4.0, 5.0], [0, 0, 0, 0])):
            g = "/tracks/peeploc/" + tracker
            f[g + "/walk"] = np.array([0, 0, 1, 1], dtype=np.int32)
            f[g + "/t_s"] = np.array([1.0, 2.0, 1.0, 2.0])
            f[g + "/x_m"] = np.array([1.0, 2.0, 6.0, 7.0])
            f[g + "/y_m"] = np.array(err)
            f[g + "/status"] = np.array(status, dtype=np.uint8)
            f[g + "/error_m"] = np.array(err)
        # The writer's attributes (docs/results-schema.md, "Tracks"): the maps and each map's trackers in order.
        f["/tracks"].attrs["maps"] = "peeploc"
        f["/tracks/peeploc"].attrs["order"] = "ekf,smoother,static"


def main():
    sys.path.insert(0, sys.argv[1])
    work = sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    import peeploc_tracking_plot as tp

    drawn = {}  # figure stem -> {gid: line}
    real_save = tp._save

    def spy(fig, out_dir, stem, formats, dpi):
        drawn[stem] = {l.get_gid(): l for ax in fig.axes for l in ax.get_lines() if l.get_gid()}
        drawn[stem + ":legend"] = [t.get_text() for ax in fig.axes
                                   for t in (ax.get_legend().get_texts() if ax.get_legend() else [])]
        return real_save(fig, out_dir, stem, formats, dpi)

    tp._save = spy
    a, b = os.path.join(work, "a.h5"), os.path.join(work, "b.h5")
    write_file(a, True)
    write_file(b, False)
    out = os.path.join(work, "out")
    os.makedirs(out)
    figures, notes = tp.write_tracking_figures([a, b], out, {"ekf": "#123456"})
    names = [n for f in figures for n in f[0]]
    check(names == ["tracking_cdf_peeploc.png", "tracking_path_walk_test_seed3.png"],
          "figures written: %s" % names)
    for n in names:
        check(os.path.getsize(os.path.join(out, n)) > 0, n + " is empty")
    check(notes == ["%s: no /tracks: the tracking figures are skipped" % b], "notes: %s" % notes)
    legend = drawn.get("tracking_cdf_peeploc:legend", [])
    # ekf's fourth epoch is not converged: n=3, median 1.00 m.
    check("ekf (n=3, median 1.00 m, p75 1.25 m)" in legend, "ekf legend: %s" % legend)
    check("static (n=4, median 3.50 m, p75 4.25 m)" in legend, "static legend: %s" % legend)
    cdf = drawn.get("tracking_cdf_peeploc", {})
    check(cdf.get("ekf") is not None and cdf["ekf"].get_color() == "#123456",
          "ekf keeps the palette's colour")
    check(cdf.get("static") is not None and cdf["static"].get_linestyle() == "--", "static dashed")
    path = drawn.get("tracking_path_walk_test_seed3", {})
    # Best tracker by mean error: ekf (1.0 over its converged epochs) beats smoother (1.15).
    check(sorted(path) == ["ekf", "static"], "path figure lines: %s" % sorted(path))
    if "ekf" in path:
        check(list(path["ekf"].get_xdata()) == [1.0, 2.0], "walk 0's ekf epochs drawn")
    check(any(t == "true" for t in drawn.get("tracking_path_walk_test_seed3:legend", [])),
          "the true path is drawn")
    # Only files without /tracks: no figure, one note each.
    figures, notes = tp.write_tracking_figures([b], out)
    check(figures == [] and len(notes) == 1, "no /tracks: nothing drawn")
    if FAILURES:
        print("%d failed" % len(FAILURES))
        return 1
    print("tracking_plot_py_test: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
