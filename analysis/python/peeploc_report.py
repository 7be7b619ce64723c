#!/usr/bin/python3
"""Plots and a Markdown summary from one or more PeepLoc results.h5 files.

    /usr/bin/python3 analysis/python/peeploc_report.py results.h5 [more.h5 ...] -o DIR

Reads the results files only (layout: docs/results-schema.md, section
"results.h5", and docs/hdf5-schema.md for the dataset groups) and writes to DIR:

  fig9a_ap_error_cdf.png        CDF of AP localization error per AP-mapping
                                estimator (paper Fig. 9a; paper median 1.43 m)
  fig9b_client_error_cdf.png    CDF of client error per estimator (Fig. 9b)
  fig9c_slope_ablation_cdf.png  client error CDF: per-AP slope (peeploc) vs the
                                naive 2/c model, and their oracles (Fig. 9c)
  floorplan_<scenario>_seed<seed>.png  per file: walls with (a) the crowd's
                                estimated vs true walks, (b) true vs estimated
                                APs, (c) true vs estimated clients (Figs. 8, 10, 11)
  summary.md                    statistics per estimator, pooled over the files
                                (concatenated per-point errors), beside the
                                paper's Table 3

Statistics follow analysis/include/peeploc/analysis/stats.h: percentiles by
numpy's default 'linear' method, std with ddof=1, rmse = sqrt(mean(e^2)); the
count and discarded columns are the sums of the files' counts. Recorded data
without /truth has no errors: truth overlays and error plots are skipped and the
summary says so. Uses only numpy, h5py and matplotlib (Agg backend).
"""

import argparse
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.lines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STAT_NAMES = ["count", "discarded", "mean_m", "median_m", "std_m", "p75_m", "p90_m",
              "p95_m", "rmse_m", "max_m"]
PAPER_AP_MEDIAN_M = 1.43
# Table 3 of the paper: system, closest registry name (None: no counterpart),
# mean, median, std (metres).
PAPER_TABLE3 = [
    ("Core Location (iOS)", None, 13.33, 13.77, 5.03),
    ("DumbLoc", "fingerprint_xgb", 11.01, 10.50, 6.70),
    ("Fused Location Provider + OpenLocate", "ftm_openlocate", 7.71, 6.74, 3.98),
    ("PeepLoc", "peeploc", 3.41, 3.06, 1.63),
]
ABLATION = ["peeploc", "naive", "oracle_slope", "oracle_naive"]
ABLATION_LABELS = {
    "peeploc": "peeploc (per-AP slope, Eq. 7)",
    "naive": "naive (slope 2/c)",
    "oracle_slope": "oracle: true APs + per-AP slope",
    "oracle_naive": "oracle: true APs + 2/c",
}


def column(f, path):
    """A 1-D column as a numpy array, or None when the dataset is missing."""
    obj = f.get(path)
    if not isinstance(obj, h5py.Dataset):
        return None
    if h5py.check_string_dtype(obj.dtype) is not None:
        return np.array(obj.asstr()[()], dtype=object)
    return np.asarray(obj[()])


def attr(f, path, name, default=None):
    obj = f.get(path)
    if obj is None or name not in obj.attrs:
        return default
    value = obj.attrs[name]
    if isinstance(value, bytes):
        value = value.decode("utf-8")
    return value


def error_stats(errors, count, discarded):
    """The ten statistics of stats.h for errors (metres)."""
    e = np.sort(np.asarray(errors, dtype=float))
    s = {"count": int(count), "discarded": int(discarded)}
    if e.size == 0:
        for n in STAT_NAMES[2:]:
            s[n] = math.nan
        return s
    s["mean_m"] = float(np.mean(e))
    s["median_m"] = float(np.percentile(e, 50))
    s["std_m"] = float(np.std(e, ddof=1)) if e.size > 1 else math.nan
    s["p75_m"] = float(np.percentile(e, 75))
    s["p90_m"] = float(np.percentile(e, 90))
    s["p95_m"] = float(np.percentile(e, 95))
    s["rmse_m"] = float(np.sqrt(np.mean(e * e)))
    s["max_m"] = float(e[-1])
    return s


def fmt(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return "%.2f" % v


class Run:
    """One results.h5, reduced to what the report needs."""

    def __init__(self, path):
        self.path = path
        self.notes = []
        with h5py.File(path, "r") as f:
            self.scenario = attr(f, "/estimators", "scenario") or attr(f, "/meta", "scenario_name") or "?"
            seed = attr(f, "/estimators", "seed", attr(f, "/meta", "seed", 0))
            self.seed = int(seed)
            self.has_truth = "truth" in f
            if not self.has_truth:
                self.notes.append("%s: no /truth group (recorded data): truth overlays and "
                                  "errors are skipped" % path)
            self.discarded_lt3 = int(attr(f, "/estimators", "test_points_discarded_lt3_aps",
                                          attr(f, "/test_points", "discarded", 0)))
            order = attr(f, "/estimators", "order", "")
            present = sorted(f["estimators"].keys()) if "estimators" in f else []
            if not present:
                self.notes.append("%s: no /estimators group" % path)
            names = [n for n in order.split(",") if n in present] if order else []
            names += [n for n in present if n not in names]
            self.estimators = {}
            for name in names:
                self.estimators[name] = self._read_estimator(f, name)
            self.walls = self._read_walls(f)
            self.bounds = self._read_bounds(f)
            self.true_aps = self._xy(f, "/truth/aps")
            self.true_points = self._xy(f, "/truth/test_points")
            self.walk = column(f, "/trajectory/walk")
            self.est_traj = (column(f, "/trajectory/est_x_m"), column(f, "/trajectory/est_y_m"))
            self.true_traj = self._xy(f, "/truth/trajectory")
            if self.walk is None:
                self.notes.append("%s: no /trajectory: the walks are not drawn" % path)

    @staticmethod
    def _xy(f, group):
        x, y = column(f, group + "/x_m"), column(f, group + "/y_m")
        if x is None or y is None:
            return None
        return np.asarray(x, dtype=float), np.asarray(y, dtype=float)

    @staticmethod
    def _read_walls(f):
        cols = [column(f, "/world/walls/" + c) for c in ("x0_m", "y0_m", "x1_m", "y1_m")]
        if any(c is None for c in cols):
            return None
        return np.stack([np.asarray(c, dtype=float) for c in cols], axis=1)

    @staticmethod
    def _read_bounds(f):
        keys = ["bounds_min_x_m", "bounds_min_y_m", "bounds_max_x_m", "bounds_max_y_m"]
        vals = [attr(f, "/world", k) for k in keys]
        if any(v is None for v in vals):
            return None
        return [float(v) for v in vals]

    def _read_estimator(self, f, name):
        base = "/estimators/" + name
        e = {"name": name, "maps_aps": bool(attr(f, base, "has_ap_map", 0))}
        for block, group in (("client", "fixes"), ("ap", "aps")):
            err = column(f, "%s/%s/error_m" % (base, group))
            status = column(f, "%s/%s/status" % (base, group))
            stats_path = "%s/stats/%s" % (base, block)
            disc_name = "unresolved" if block == "ap" else "discarded"
            count = attr(f, stats_path, "count")
            disc = attr(f, stats_path, disc_name)
            if count is None and status is not None:
                count = int(np.sum(status == 0))
                disc = int(status.size - count)
            e[block + "_count"] = int(count or 0)
            e[block + "_discarded"] = int(disc or 0)
            if err is None:
                e[block + "_errors"] = np.zeros(0)
            else:
                err = np.asarray(err, dtype=float)
                e[block + "_errors"] = err[np.isfinite(err)]
        e["fix_xy"] = (column(f, base + "/fixes/x_m"), column(f, base + "/fixes/y_m"),
                       column(f, base + "/fixes/point"), column(f, base + "/fixes/status"))
        e["ap_xy"] = (column(f, base + "/aps/x_m"), column(f, base + "/aps/y_m"),
                      column(f, base + "/aps/ap"), column(f, base + "/aps/status"))
        return e


def pooled(runs):
    """Per estimator (order of first appearance): concatenated errors and summed counts."""
    out = {}
    for run in runs:
        for name, e in run.estimators.items():
            p = out.setdefault(name, {"maps_aps": False, "client_errors": [], "ap_errors": [],
                                      "client_count": 0, "client_discarded": 0,
                                      "ap_count": 0, "ap_discarded": 0, "seed_means": {}})
            p["maps_aps"] = p["maps_aps"] or e["maps_aps"]
            for k in ("client_count", "client_discarded", "ap_count", "ap_discarded"):
                p[k] += e[k]
            p["client_errors"].append(e["client_errors"])
            p["ap_errors"].append(e["ap_errors"])
            p["seed_means"].setdefault(run.seed, []).append(e["client_errors"])
    for p in out.values():
        p["client_errors"] = np.concatenate(p["client_errors"]) if p["client_errors"] else np.zeros(0)
        p["ap_errors"] = np.concatenate(p["ap_errors"]) if p["ap_errors"] else np.zeros(0)
    return out


def plot_cdf(ax, errors, label, **kw):
    e = np.sort(errors)
    if e.size == 0:
        return False
    prob = np.arange(1, e.size + 1) / e.size
    ax.step(np.concatenate([[0.0], e]), np.concatenate([[0.0], prob]), where="post",
            label="%s (n=%d, median %.2f m)" % (label, e.size, np.median(e)), **kw)
    return True


def cdf_figure(path, title, curves, xlabel, vline=None):
    """curves: list of (label, errors). Returns False when nothing could be drawn."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    for label, errors in curves:
        drawn = plot_cdf(ax, errors, label) or drawn
    if not drawn:
        plt.close(fig)
        return False
    if vline is not None:
        ax.axvline(vline[0], color="grey", linestyle="--", linewidth=1, label=vline[1])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("CDF")
    ax.set_ylim(0, 1.02)
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def draw_estimates(ax, xy, truth, marker, color, label):
    """Scatters the estimates that converged (status 0) of `xy` = (x, y, index,
    status) and, where there is `truth` = (x, y), joins each to the true
    position of its AP or test point (the index)."""
    x, y, index, status = xy
    ok = status == 0
    ax.scatter(x[ok], y[ok], marker=marker, s=60, color=color, label=label, zorder=4)
    if truth is not None:
        for xi, yi, i in zip(x[ok], y[ok], index[ok]):
            ax.plot([xi, truth[0][i]], [yi, truth[1][i]], color=color, linewidth=0.8, alpha=0.6)


def draw_world(ax, run):
    if run.bounds is not None:
        x0, y0, x1, y1 = run.bounds
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", linewidth=0.8)
    if run.walls is not None:
        for x0, y0, x1, y1 in run.walls:
            ax.plot([x0, x1], [y0, y1], color="black", linewidth=1.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def main_mapper(run):
    """The estimator whose map and fixes the floorplan shows: peeploc if present."""
    if "peeploc" in run.estimators:
        return run.estimators["peeploc"]
    for e in run.estimators.values():
        if e["maps_aps"]:
            return e
    return next(iter(run.estimators.values()), None)


def floorplan_figure(path, run):
    aspect = 0.5
    if run.bounds is not None and run.bounds[2] > run.bounds[0]:
        aspect = (run.bounds[3] - run.bounds[1]) / (run.bounds[2] - run.bounds[0])
    fig, axes = plt.subplots(1, 3, figsize=(16, min(5.0 * aspect + 1.6, 14.0)))
    est = main_mapper(run)
    who = est["name"] if est else "none"
    # (a) walks: estimated (solid) vs true (dashed), one colour per walk.
    ax = axes[0]
    draw_world(ax, run)
    if run.walk is not None and run.est_traj[0] is not None:
        walks = np.unique(run.walk)
        cmap = plt.get_cmap("tab10")
        for i, w in enumerate(walks):
            m = run.walk == w
            c = cmap(i % 10)
            ax.plot(run.est_traj[0][m], run.est_traj[1][m], color=c, linewidth=1.0)
            if run.true_traj is not None:
                ax.plot(run.true_traj[0][m], run.true_traj[1][m], color=c, linewidth=1.0,
                        linestyle="--", alpha=0.7)
        # Colour is the walk; the legend explains the line styles.
        handles = [matplotlib.lines.Line2D([], [], color="0.3", label="estimated (phone)")]
        if run.true_traj is not None:
            handles.append(matplotlib.lines.Line2D([], [], color="0.3", linestyle="--",
                                                   label="true"))
        ax.legend(handles=handles, fontsize=8, loc="upper right")
    ax.set_title("(a) crowd walks: estimated (solid) vs true (dashed)")
    # (b) APs
    ax = axes[1]
    draw_world(ax, run)
    if run.true_aps is not None:
        ax.scatter(run.true_aps[0], run.true_aps[1], marker="^", s=70, facecolors="none",
                   edgecolors="tab:green", linewidths=1.5, label="true AP", zorder=3)
    if est is not None and est["maps_aps"] and est["ap_xy"][0] is not None:
        draw_estimates(ax, est["ap_xy"], run.true_aps, "x", "tab:red", "%s estimate" % who)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("(b) APs: true vs estimated (%s)" % who)
    # (c) clients
    ax = axes[2]
    draw_world(ax, run)
    if run.true_points is not None:
        ax.scatter(run.true_points[0], run.true_points[1], marker="o", s=40, facecolors="none",
                   edgecolors="tab:blue", linewidths=1.5, label="true test point", zorder=3)
    if est is not None and est["fix_xy"][0] is not None:
        draw_estimates(ax, est["fix_xy"], run.true_points, "+", "tab:orange", "%s fix" % who)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("(c) clients: true vs estimated (%s)" % who)
    if not run.has_truth:
        fig.suptitle("%s seed %d (no ground truth: estimates only)" % (run.scenario, run.seed))
    else:
        fig.suptitle("%s seed %d" % (run.scenario, run.seed))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mean_ci95(values):
    """Mean and Student-t 95% interval of per-seed means (None when < 2 seeds)."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return (float(v.mean()) if v.size else math.nan), None
    try:
        from scipy import stats as sstats  # optional; Debian ships python3-scipy
        t = float(sstats.t.ppf(0.975, v.size - 1))
    except ImportError:
        return float(v.mean()), None
    half = t * float(np.std(v, ddof=1)) / math.sqrt(v.size)
    return float(v.mean()), (float(v.mean()) - half, float(v.mean()) + half)


def write_summary(path, runs, pools, figures, notes):
    lines = ["# PeepLoc report", ""]
    lines.append("Inputs: " + ", ".join("`%s` (%s, seed %d)" % (os.path.basename(r.path),
                                                                   r.scenario, r.seed)
                                         for r in runs))
    lines.append("")
    lines.append("Test points discarded by the simulator for hearing fewer than 3 APs "
                 "(not in any estimator's counts, as in the paper): %d"
                 % sum(r.discarded_lt3 for r in runs))
    lines.append("")
    any_truth = any(r.has_truth for r in runs)
    lines.append("## Client error (m), pooled over %d run(s)" % len(runs))
    lines.append("")
    lines.append("Statistics over the concatenated per-point errors; percentiles by numpy's "
                 "'linear' method, std with ddof=1. Paper: Table 3 of the PeepLoc paper.")
    lines.append("")
    header = "| estimator | " + " | ".join(STAT_NAMES) + " | mean 95% CI (seeds) | paper mean | paper median | paper std |"
    lines.append(header)
    lines.append("|" + "---|" * (len(STAT_NAMES) + 5))
    paper_by_est = {row[1]: row for row in PAPER_TABLE3 if row[1]}
    for name, p in pools.items():
        s = error_stats(p["client_errors"], p["client_count"], p["client_discarded"])
        seed_means = [float(np.mean(np.concatenate(v))) for _, v in sorted(p["seed_means"].items())
                      if np.concatenate(v).size]
        _, ci = mean_ci95(seed_means)
        ci_text = "[%.2f, %.2f]" % ci if ci else "-"
        row = paper_by_est.get(name)
        paper = [fmt(row[2]), fmt(row[3]), fmt(row[4])] if row else ["-", "-", "-"]
        lines.append("| %s | %s | %s | %s |" % (name, " | ".join(fmt(s[n]) for n in STAT_NAMES),
                                                 ci_text, " | ".join(paper)))
    for system, est, mean, median, std in PAPER_TABLE3:
        if est in pools:
            continue
        lines.append("| %s (paper only) | %s | - | %s | %s | %s |"
                     % (system, " | ".join("-" for _ in STAT_NAMES), fmt(mean), fmt(median), fmt(std)))
    lines.append("")
    mappers = [(n, p) for n, p in pools.items() if p["maps_aps"]]
    if mappers:
        lines.append("## AP error (m), pooled (paper: median %.2f m)" % PAPER_AP_MEDIAN_M)
        lines.append("")
        names = ["count", "unresolved"] + STAT_NAMES[2:]
        lines.append("| estimator | " + " | ".join(names) + " |")
        lines.append("|" + "---|" * (len(names) + 1))
        for name, p in mappers:
            s = error_stats(p["ap_errors"], p["ap_count"], p["ap_discarded"])
            lines.append("| %s | %s |" % (name, " | ".join(fmt(s[n]) for n in STAT_NAMES)))
        lines.append("")
    if not any_truth:
        lines.append("No input has ground truth (/truth): error statistics are undefined (-); "
                     "only counts are shown.")
        lines.append("")
    lines.append("## Figures")
    lines.append("")
    for fname, caption in figures:
        lines.append("- [%s](%s): %s" % (fname, fname, caption))
    lines.append("")
    if notes:
        lines.append("## Notes")
        lines.append("")
        for n in notes:
            lines.append("- " + n)
        lines.append("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+", help="results.h5 file(s); several are pooled")
    parser.add_argument("-o", "--output", required=True, help="output directory")
    args = parser.parse_args(argv)
    os.makedirs(args.output, exist_ok=True)
    runs = []
    for path in args.results:
        try:
            runs.append(Run(path))
        except (OSError, KeyError) as exc:
            print("peeploc_report: %s: %s" % (path, exc), file=sys.stderr)
            return 2
    notes = [n for r in runs for n in r.notes]
    pools = pooled(runs)
    figures = []

    ap_curves = [(n, p["ap_errors"]) for n, p in pools.items() if p["maps_aps"]]
    if cdf_figure(os.path.join(args.output, "fig9a_ap_error_cdf.png"),
                  "AP localization error (Fig. 9a)", ap_curves, "AP error (m)",
                  vline=(PAPER_AP_MEDIAN_M, "paper median %.2f m" % PAPER_AP_MEDIAN_M)):
        figures.append(("fig9a_ap_error_cdf.png", "CDF of AP localization error per AP-mapping "
                        "estimator, paper median dashed (Fig. 9a)"))
    else:
        notes.append("fig9a skipped: no AP errors (no AP-mapping estimator or no truth)")

    client_curves = [(n, p["client_errors"]) for n, p in pools.items()]
    if cdf_figure(os.path.join(args.output, "fig9b_client_error_cdf.png"),
                  "Client localization error (Fig. 9b)", client_curves, "client error (m)"):
        figures.append(("fig9b_client_error_cdf.png",
                        "CDF of client localization error per estimator (Fig. 9b)"))
    else:
        notes.append("fig9b skipped: no client errors (no truth)")

    ablation = [(ABLATION_LABELS[n], pools[n]["client_errors"]) for n in ABLATION if n in pools]
    if ablation and cdf_figure(os.path.join(args.output, "fig9c_slope_ablation_cdf.png"),
                               "Per-AP slope ablation (Fig. 9c)", ablation, "client error (m)"):
        figures.append(("fig9c_slope_ablation_cdf.png", "client error CDF, per-AP slope vs "
                        "naive 2/c and their oracles (Fig. 9c)"))
    else:
        notes.append("fig9c skipped: none of %s has client errors" % ", ".join(ABLATION))

    for run in runs:
        fname = "floorplan_%s_seed%d.png" % ("".join(c if c.isalnum() or c in "-_" else "_"
                                                     for c in run.scenario), run.seed)
        floorplan_figure(os.path.join(args.output, fname), run)
        figures.append((fname, "%s seed %d: walls with (a) the crowd's estimated vs true walks, "
                        "(b) true vs estimated APs, (c) true vs estimated clients (Figs. 8, 10, 11)"
                        % (run.scenario, run.seed)))

    write_summary(os.path.join(args.output, "summary.md"), runs, pools, figures, notes)
    for n in notes:
        print("peeploc_report: " + n, file=sys.stderr)
    print("peeploc_report: wrote %d figure(s) and summary.md to %s" % (len(figures), args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
