#!/usr/bin/python3
"""Test of analysis/python/peeploc_floors_plot.py (ctest: analysis_python_floors_plot).

    /usr/bin/python3 tests/analysis/floors_plot_py_test.py <analysis/python dir> <work dir> [peeploc]

Writes a three-floor results.h5 in the layout of docs/results-schema.md (/floors,
/truth/ap_floors, /truth/test_point_floors, the estimators' aps/floor and
fixes/floor of schema 6), a single-floor one, and a multi-floor one without fix
floors: the per-floor figure has one panel per floor, each drawing exactly that
floor's true APs and points and the APs and fixes the map decided there, with
the wrong floors (one AP, one fix) ringed on the floor they were put on and
counted in the titles, in the palette's colour for the label; peeploc is chosen
over an estimator listed first; the single-floor file gets nothing and the file
without fix floors a note. `peeploc report` (with the binary) writes the figure
beside the others and lists it in summary.md: the one check that the report calls
the module on what `peeploc run` writes (results.h5 schema 6). Runtime: about 3 s
of CPU (8 s wall on the loaded 2-core machine), most of it python3 and matplotlib
starting twice (here and in `peeploc report`); the run itself is 0.1 s.
"""

import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL: " + message)


# Three floors 3.5 m apart; APs 0-2 on floors 0, 1, 2 and AP 3 on floor 1, the map
# putting AP 3 on floor 2 (wrong); test points 0-3 on floors 0, 1, 2, 2, fix 3
# decided on floor 1 (wrong), fix 1 failed (status 4).
TRUE_AP = np.array([[5.0, 5.0], [25.0, 6.0], [15.0, 15.0], [8.0, 16.0]])
TRUE_AP_FLOOR = np.array([0, 1, 2, 1], np.int32)
MAP_FLOOR = np.array([0, 1, 2, 2], np.int32)
TRUE_PT = np.array([[10.0, 10.0], [20.0, 12.0], [14.0, 4.0], [26.0, 17.0]])
TRUE_PT_FLOOR = np.array([0, 1, 2, 2], np.int32)
FIX_FLOOR = np.array([0, 1, 2, 1], np.int32)
FIX_STATUS = np.array([0, 4, 0, 0], np.uint8)


def write_file(path, floors, fix_floors=True, scenario="office test"):
    with h5py.File(path, "w") as f:
        f.create_group("/meta")
        f["/meta"].attrs["scenario_name"] = scenario
        f["/meta"].attrs["seed"] = np.uint64(7)
        for c, v in (("x0_m", [0.0, 30.0]), ("y0_m", [0.0, 0.0]), ("x1_m", [30.0, 30.0]),
                     ("y1_m", [0.0, 20.0])):
            f["/world/walls/" + c] = np.array(v)
        if floors > 1:
            f["/floors/base_z_m"] = np.arange(floors) * 3.5
            f["/truth/ap_floors/floor"] = TRUE_AP_FLOOR
            f["/truth/test_point_floors/floor"] = TRUE_PT_FLOOR
        f["/truth/aps/x_m"], f["/truth/aps/y_m"] = TRUE_AP[:, 0], TRUE_AP[:, 1]
        f["/truth/test_points/x_m"], f["/truth/test_points/y_m"] = TRUE_PT[:, 0], TRUE_PT[:, 1]
        f.create_group("/estimators")
        f["/estimators"].attrs["order"] = "fingerprint_knn,peeploc"
        for label, shift in (("fingerprint_knn", 2.0), ("peeploc", 0.5)):
            g = "/estimators/" + label
            f[g + "/aps/ap"] = np.arange(4, dtype=np.int32)
            f[g + "/aps/x_m"] = TRUE_AP[:, 0] + shift
            f[g + "/aps/y_m"] = TRUE_AP[:, 1]
            f[g + "/aps/status"] = np.zeros(4, np.uint8)
            f[g + "/aps/floor"] = MAP_FLOOR if floors > 1 else np.full(4, -1, np.int32)
            f[g + "/fixes/point"] = np.arange(4, dtype=np.int32)
            f[g + "/fixes/x_m"] = TRUE_PT[:, 0] + shift
            f[g + "/fixes/y_m"] = TRUE_PT[:, 1]
            f[g + "/fixes/status"] = FIX_STATUS
            if floors > 1 and fix_floors:
                f[g + "/fixes/floor"] = FIX_FLOOR
            if floors > 1:  # the run's floor statistics (results_h5.cc WriteFloorStats)
                s = f.create_group(g + "/stats/floors")
                for k, v in (("decided", 3), ("hits", 2), ("ap_decided", 4), ("ap_hits", 3)):
                    s.attrs[k] = np.int64(v)
                f.create_group(g + "/stats/evaal").attrs["mean_m"] = 6.125


def main():
    sys.path.insert(0, sys.argv[1])
    work = sys.argv[2]
    peeploc = sys.argv[3] if len(sys.argv) > 3 else None
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    import peeploc_floors_plot as fp

    drawn = {}  # stem -> {"gid": offsets}, titles, figure
    real_save = fp._save

    def spy(fig, out_dir, stem, formats, dpi):
        drawn[stem] = {
            "points": {c.get_gid(): np.asarray(c.get_offsets()) for ax in fig.axes
                       for c in ax.collections if c.get_gid()},
            "colours": {c.get_gid(): tuple(np.round(c.get_facecolor()[0], 3)) for ax in fig.axes
                        for c in ax.collections if c.get_gid() and len(c.get_facecolor())},
            "titles": [ax.get_title() for ax in fig.axes if ax.get_visible()],
        }
        return real_save(fig, out_dir, stem, formats, dpi)

    fp._save = spy
    three, one, nofix = (os.path.join(work, n) for n in ("three.h5", "one.h5", "nofix.h5"))
    write_file(three, 3)
    write_file(one, 1, scenario="flat")
    write_file(nofix, 3, fix_floors=False, scenario="old")
    out = os.path.join(work, "out")
    os.makedirs(out)
    figures, notes = fp.write_floor_figures([three, one, nofix], out, {"peeploc": "#123456"})
    names = [n for f in figures for n in f[0]]
    check(names == ["floors_office_test_seed7.png"], "figures written: %s" % names)
    check(figures and figures[0][1].endswith(
        "of peeploc (wrong floors ringed); floors right 2/3, AP floors right 3/4, EvAAL mean 6.12 m"),
        "caption with the floor statistics: %s" % (figures[0][1] if figures else None,))
    for n in names:
        check(os.path.getsize(os.path.join(out, n)) > 0, n + " is empty")
    check(len(notes) == 1 and notes[0].startswith(nofix + ": 3 floors but no estimator has fix floors"),
          "notes: %s" % notes)
    fig = drawn.get("floors_office_test_seed7", {"points": {}, "colours": {}, "titles": []})
    pts = fig["points"]
    # peeploc (x + 0.5) is drawn, not fingerprint_knn (x + 2), although knn is first in the order.
    for fl in range(3):
        want_ap = TRUE_AP[TRUE_AP_FLOOR == fl]
        check(np.array_equal(pts.get("true_ap:%d" % fl), want_ap), "floor %d true APs" % fl)
        want_pt = TRUE_PT[TRUE_PT_FLOOR == fl]
        check(np.array_equal(pts.get("true_pt:%d" % fl), want_pt), "floor %d true points" % fl)
        mapped = TRUE_AP[MAP_FLOOR == fl] + [0.5, 0.0]
        check(np.array_equal(pts.get("mapped_ap:%d" % fl), mapped), "floor %d mapped APs: %s"
              % (fl, pts.get("mapped_ap:%d" % fl)))
        ok = (FIX_STATUS == 0) & (FIX_FLOOR == fl)
        check(np.array_equal(pts.get("fix:%d" % fl), TRUE_PT[ok] + [0.5, 0.0]), "floor %d fixes: %s"
              % (fl, pts.get("fix:%d" % fl)))
    # The wrong floors are ringed where the estimator put them: AP 3 on floor 2, fix 3 on floor 1.
    wrong = {k: v for k, v in pts.items() if k.startswith("wrong_")}
    check(sorted(wrong) == ["wrong_ap:2", "wrong_pt:1"], "wrong-floor rings: %s" % sorted(wrong))
    check(np.array_equal(wrong.get("wrong_ap:2"), [[8.5, 16.0]]), "AP 3 ringed on floor 2")
    check(np.array_equal(wrong.get("wrong_pt:1"), [[26.5, 17.0]]), "fix 3 ringed on floor 1")
    check(fig["colours"].get("mapped_ap:1") == (0.071, 0.204, 0.337, 1.0),
          "the palette's colour for peeploc: %s" % (fig["colours"].get("mapped_ap:1"),))
    titles = fig["titles"]
    check(titles == ["floor 0 (0 m): APs 1 true, 1 mapped (0 wrong); points 1 true, 1 fixed (0 wrong)",
                     "floor 1 (3.5 m): APs 2 true, 1 mapped (0 wrong); points 1 true, 1 fixed (1 wrong)",
                     "floor 2 (7 m): APs 1 true, 2 mapped (1 wrong); points 2 true, 1 fixed (0 wrong)"],
          "titles: %s" % titles)
    # --estimator picks another label; one without fix floors is a note.
    figures, notes = fp.write_floor_figures([three], out, estimator="fingerprint_knn")
    check(len(figures) == 1 and np.array_equal(
        drawn["floors_office_test_seed7"]["points"].get("mapped_ap:0"), [[7.0, 5.0]]),
        "--estimator fingerprint_knn drawn")
    figures, notes = fp.write_floor_figures([three], out, estimator="naive")
    check(figures == [] and notes == [three + ": 3 floors but estimator naive has fix floors "
                                      "(/estimators/<label>/fixes/floor, results.h5 schema 6): "
                                      "no per-floor figure"], "unknown label: %s" % notes)
    if peeploc:
        # `peeploc report` on a real multi-floor run writes the figure beside the others
        # (a small three-floor building, short walks at 4 Hz ranging: the run takes
        # about 0.3 s of the test's CPU time; the report's imports the most).
        scen = os.path.join(work, "office3.yaml")
        with open(scen, "w") as f:
            f.write("name: office3\nseed: 19003\nbuilding:\n  length_m: 40\n  width_m: 20\n"
                    "  floors:\n    count: 3\n    height_m: 3.5\n    links:\n"
                    "      - {position: [20, 10], kind: stairs, length_m: 8}\n"
                    "aps:\n  counts:\n    netgear_r6300v2: 2\n    asus_rt_ac86u: 1\n"
                    "crowd:\n  walks: 4\ntest_points:\n  count: 6\n"
                    "radio:\n  ranging:\n    max_rate_hz: 4\n")
        res = os.path.join(work, "office3.h5")
        r = subprocess.run([peeploc, "run", scen, "--seed", "2", "-e", "peeploc", "-o", res],
                           capture_output=True, text=True)
        check(r.returncode == 0, "peeploc run office3: %s" % r.stderr[-400:])
        rep = os.path.join(work, "report")
        r = subprocess.run([peeploc, "report", res, "-o", rep], capture_output=True, text=True)
        check(r.returncode == 0, "peeploc report: %s" % r.stderr[-400:])
        check(os.path.isfile(os.path.join(rep, "floors_office3_seed2.png")), "report: no floors figure")
        summary = open(os.path.join(rep, "summary.md")).read() if os.path.isfile(
            os.path.join(rep, "summary.md")) else ""
        check("floors_office3_seed2.png" in summary, "summary.md does not list the floors figure")
    print("%d failed" % len(FAILURES) if FAILURES else "floors_plot_py_test: all checks passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
