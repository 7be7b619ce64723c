#!/usr/bin/python3
"""The per-floor figure of multi-floor PeepLoc results.h5 files (issue 19; docs/results.md "Multi-floor").

    /usr/bin/python3 analysis/python/peeploc_floors_plot.py results.h5 [more.h5 ...] -o DIR
        [--estimator LABEL] [--format png|pdf|svg ...] [--dpi N]

Writes to DIR, per file whose /floors has two or more rows,
floors_<scenario>_seed<seed>.<fmt>: one panel per floor (0 = ground, left to
right) with the building's walls and

  - the true APs of that floor (/truth/aps with /truth/ap_floors) as open triangles;
  - the APs the estimator's map puts on that floor (/estimators/<label>/aps, columns
    floor and status, status 0 = converged) as crosses joined to their true position,
    ringed when the AP's true floor is another (a wrong floor);
  - the true test points of that floor (/truth/test_points with
    /truth/test_point_floors, or for recorded data the recording's own labels
    /test_point_floors) as open circles;
  - the fixes the estimator decided on that floor (/estimators/<label>/fixes, columns
    floor and status; results.h5 schema 6) as plus signs joined to their true point,
    ringed when the point's true floor is another.

Each panel's title counts them ("floor 1 (3.5 m): APs 4 true, 4 mapped (0 wrong);
points 5 true, 5 fixed (1 wrong)"), and the caption peeploc_report.py puts in
summary.md carries the run's floor statistics (stats/floors, stats/evaal,
docs/results-schema.md "Floors"): "floors right 11/12, AP floors right 12/12,
EvAAL mean 4.15 m", when the file has them (runs with floor truth). The estimator is --estimator, else peeploc when
its fixes carry floors, else the first such estimator of /estimators' order. One
floor: no figure and no note (the 2-D floorplan of peeploc_report.py covers it). A
multi-floor file without fix floors (written before schema 6, or no estimator that
decides floors) gets a note and no figure. As a module,
`write_floor_figures(paths, out_dir, palette, formats, dpi, estimator)` returns
([(file names, caption)], [notes]), so that peeploc_report.py adds them to its summary.
"""

import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The file naming and saving, and the readers of /meta and /world/walls, of the
# other per-file figures (one place).
from peeploc_tracking_plot import _meta, _safe, _save, _walls  # noqa: E402,F401


def _col(f, path):
    return np.asarray(f[path][()]) if path in f else None


def _choose(f, wanted):
    """The estimator label whose map and fixes are drawn, or None."""
    with_floors = [k for k in f["/estimators"].keys() if "/estimators/%s/fixes/floor" % k in f] \
        if "/estimators" in f else []
    order = str(f["/estimators"].attrs.get("order", "")).split(",") if "/estimators" in f else []
    ranked = [k for k in order if k in with_floors] + [k for k in with_floors if k not in order]
    if wanted is not None:
        return wanted if wanted in with_floors else None
    if "peeploc" in ranked:
        return "peeploc"
    return ranked[0] if ranked else None


def read_floors(path, wanted=None):
    """The per-floor content of one results.h5 (a dict), or (None, note)."""
    with h5py.File(path, "r") as f:
        base_z = _col(f, "/floors/base_z_m")
        if base_z is None or len(base_z) < 2:
            return None, None
        label = _choose(f, wanted)
        if label is None:
            what = "estimator %s has" % wanted if wanted else "no estimator has"
            return None, ("%s: %d floors but %s fix floors (/estimators/<label>/fixes/floor, "
                          "results.h5 schema 6): no per-floor figure" % (path, len(base_z), what))
        scenario, seed = _meta(path)
        g = "/estimators/" + label
        d = {
            "label": label,
            "scenario": scenario,
            "seed": seed,
            "base_z": np.asarray(base_z, float),
            "walls": _walls(path),
            "true_ap": None, "true_ap_floor": _col(f, "/truth/ap_floors/floor"),
            "true_pt": None,
            "true_pt_floor": _col(f, "/truth/test_point_floors/floor"),
            "ap": (_col(f, g + "/aps/ap"), _col(f, g + "/aps/x_m"), _col(f, g + "/aps/y_m"),
                   _col(f, g + "/aps/floor"), _col(f, g + "/aps/status")),
            "stats": None,
            "fix": (_col(f, g + "/fixes/point"), _col(f, g + "/fixes/x_m"), _col(f, g + "/fixes/y_m"),
                    _col(f, g + "/fixes/floor"), _col(f, g + "/fixes/status")),
        }
        st = g + "/stats/floors"
        if st in f:
            a = f[st].attrs
            d["stats"] = "floors right %d/%d, AP floors right %d/%d" % (
                int(a.get("hits", 0)), int(a.get("decided", 0)), int(a.get("ap_hits", 0)),
                int(a.get("ap_decided", 0)))
            ev = g + "/stats/evaal"
            if ev in f and "mean_m" in f[ev].attrs:
                d["stats"] += ", EvAAL mean %.2f m" % float(f[ev].attrs["mean_m"])
        if d["true_pt_floor"] is None:  # recorded data: the recording's own labels
            d["true_pt_floor"] = _col(f, "/test_point_floors/floor")
        if "/truth/aps/x_m" in f:
            d["true_ap"] = (_col(f, "/truth/aps/x_m"), _col(f, "/truth/aps/y_m"))
        if "/truth/test_points/x_m" in f:
            d["true_pt"] = (_col(f, "/truth/test_points/x_m"), _col(f, "/truth/test_points/y_m"))
        return d, None


def _panel(ax, d, fl, colour):
    """Draws floor fl; returns the title's counts."""
    if d["walls"] is not None:
        for x0, y0, x1, y1 in d["walls"]:
            ax.plot([x0, x1], [y0, y1], color="black", linewidth=1.0)
    counts = {}
    for kind, true_xy, true_floor, est in (("ap", d["true_ap"], d["true_ap_floor"], d["ap"]),
                                           ("pt", d["true_pt"], d["true_pt_floor"], d["fix"])):
        index, x, y, floor, status = est
        n_true = 0
        if true_xy is not None and true_floor is not None:
            on = np.asarray(true_floor) == fl
            n_true = int(on.sum())
            marker = "^" if kind == "ap" else "o"
            ax.scatter(true_xy[0][on], true_xy[1][on], marker=marker, s=60 if kind == "ap" else 36,
                       facecolors="none", edgecolors="black", linewidths=1.3, zorder=3,
                       label="true AP" if kind == "ap" else "true test point").set_gid(
                           "true_%s:%d" % (kind, fl))
        here = np.zeros(0, bool)
        wrong = np.zeros(0, bool)
        if x is not None and floor is not None:
            here = (np.asarray(status) == 0) & (np.asarray(floor) == fl)
            if true_floor is not None:
                tf = np.asarray(true_floor)
                wrong = here & (tf[np.asarray(index)] != fl)
            ax.scatter(x[here], y[here], marker="x" if kind == "ap" else "+", s=60, color=colour,
                       zorder=4, label="%s %s" % (d["label"], "AP" if kind == "ap" else "fix")).set_gid(
                           "%s:%d" % ("mapped_ap" if kind == "ap" else "fix", fl))
            if wrong.any():
                ax.scatter(x[wrong], y[wrong], marker="o", s=220, facecolors="none", edgecolors="red",
                           linewidths=1.2, zorder=5, label="wrong floor").set_gid(
                               "wrong_%s:%d" % (kind, fl))
            if true_xy is not None:
                for xi, yi, i in zip(x[here], y[here], np.asarray(index)[here]):
                    ax.plot([xi, true_xy[0][i]], [yi, true_xy[1][i]], color=colour, linewidth=0.8,
                            alpha=0.6)
        counts[kind] = (n_true, int(here.sum()), int(wrong.sum()))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return counts


def floors_figure(d, out_dir, palette, formats, dpi):
    n = len(d["base_z"])
    colour = palette.get(d["label"], "tab:red")
    aspect = 0.5
    if d["walls"] is not None and len(d["walls"]):
        w = d["walls"]
        span_x = max(w[:, [0, 2]].max() - w[:, [0, 2]].min(), 1.0)
        aspect = (w[:, [1, 3]].max() - w[:, [1, 3]].min()) / span_x
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, rows * (5.5 * aspect + 1.4)), squeeze=False)
    for fl in range(n):
        ax = axes[fl // cols][fl % cols]
        c = _panel(ax, d, fl, colour)
        ax.set_title("floor %d (%s m): APs %d true, %d mapped (%d wrong); points %d true, %d fixed (%d wrong)"
                     % ((fl, "%g" % d["base_z"][fl]) + c["ap"] + c["pt"]), fontsize=8)
    # One legend for the figure: every kind of mark drawn on any floor, once.
    handles = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles), fontsize=8)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    fig.suptitle("%s seed %d: APs and fixes per floor (%s)" % (d["scenario"], d["seed"], d["label"]))
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    stem = "floors_%s_seed%d" % (_safe(d["scenario"]), d["seed"])
    return _save(fig, out_dir, stem, formats, dpi)


def write_floor_figures(paths, out_dir, palette=None, formats=("png",), dpi=120, estimator=None):
    palette = dict(palette or {})
    figures, notes = [], []
    for p in paths:
        d, note = read_floors(p, estimator)
        if note:
            notes.append(note)
        if d is None:
            continue
        names = floors_figure(d, out_dir, palette, formats, dpi)
        caption = ("%s seed %d: per floor, true and mapped APs and true points and fixes of %s "
                   "(wrong floors ringed)" % (d["scenario"], d["seed"], d["label"]))
        if d["stats"]:
            caption += "; " + d["stats"]
        figures.append((names, caption))
    return figures, notes


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--estimator", default=None, help="the label to draw (default peeploc)")
    parser.add_argument("--format", action="append", default=None, help="png (default), pdf or svg")
    parser.add_argument("--dpi", type=int, default=120)
    args = parser.parse_args(argv)
    formats = [x for v in (args.format or ["png"]) for x in v.split(",") if x]
    os.makedirs(args.output, exist_ok=True)
    figures = None
    try:
        figures, notes = write_floor_figures(args.results, args.output, None, formats, args.dpi,
                                             args.estimator)
    except (OSError, KeyError, ValueError) as exc:
        notes = [str(exc)]  # a file that is not a results file, an unreadable one
    for n in notes:
        print("peeploc_floors_plot: " + n, file=sys.stderr)
    if figures is not None:
        print("peeploc_floors_plot: wrote %d figure(s) to %s" % (len(figures), args.output))
    return 2 if figures is None else 0


if __name__ == "__main__":
    sys.exit(main())
