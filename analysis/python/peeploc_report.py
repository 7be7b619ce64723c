#!/usr/bin/python3
"""Figures, tables and a Markdown summary from one or more PeepLoc results.h5 files.

    /usr/bin/python3 analysis/python/peeploc_report.py results.h5 [more.h5 ...] -o DIR
        [--format png|pdf|svg ...] [--dpi N] [--paper-overlay | --no-paper-overlay]

Reads results files only (docs/results-schema.md, section "results.h5"; the loaders
of analysis/python/peeploc_data.py) and writes to DIR, each figure in every --format
(default png; repeatable or comma-separated):

  ap_error_cdf.<fmt>        CDF of AP localization error per AP-mapping estimator
  client_error_cdf.<fmt>    CDF of client localization error per estimator
  slope_ablation_cdf.<fmt>  client error CDF of peeploc (per-AP slope), naive (2/c)
                            and their oracles, when any of them ran
  client_error_intervals.<fmt>  per estimator, the mean over files of each file's
                            client median and mean with its 95% interval (Student t)
  floorplan_<scenario>_seed<seed>.<fmt>  per file: walls with (a) the crowd's estimated
                            vs true walks, (b) true vs estimated APs, (c) true vs
                            estimated clients
  summary.md, summary.csv, summary.tex  statistics per estimator and block, pooled over
                            the files (concatenated per-point errors), with 95%
                            intervals of the mean of the per-file mean, median and p90
                            (LaTeX: a booktabs tabular)

Every figure uses one colour per estimator label (analysis/python/peeploc_style.py) and
draws oracles (given the true AP map) dashed. Curves that coincide (identical errors,
e.g. naive's AP map is peeploc's) are drawn so both stay visible (the later one dotted
with offset markers over the first) and the legend says which coincide.

The paper's numbers (the AP median, Table 3: analysis/paper_numbers.csv, their one
source) and figure numbers ("Fig. 9a") are overlaid only when every file is one of the
paper's scenarios (the resolved scenario kept in the file, /meta scenario_text, equals
scenarios/paper/<name>.yaml as YAML), or with --paper-overlay; --no-paper-overlay turns
them off.

Statistics follow analysis/include/peeploc/analysis/stats.h: percentiles by numpy's
'linear' method, std with ddof=1, rmse = sqrt(mean(e^2)); count and discarded are sums
of the files' counts. Recorded data without /truth has no errors: truth overlays and
error figures are skipped and the summary says so. Files with /tracks (docs/tracking.md)
also get the tracking figures (peeploc_tracking_plot.py): the CDF of tracked against
static errors per map and one walk's true, tracked and static paths; files without are
noted. Multi-floor files (/floors with two or more rows) also get the per-floor
figure (peeploc_floors_plot.py): floors_<scenario>_seed<seed>.<fmt>, one panel per
floor with the true and mapped APs and the true points and fixes on it, wrong
floors ringed.
"""

import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.lines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import peeploc_crlb_plot  # noqa: E402
import peeploc_data  # noqa: E402
import peeploc_floors_plot  # noqa: E402
import peeploc_style  # noqa: E402
import peeploc_tracking_plot  # noqa: E402

STAT_NAMES = peeploc_data.STAT_NAMES
FORMATS = ("png", "pdf", "svg")
PAPER_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios", "paper")
# The paper's numbers from their one source (the C++ `paper` output is generated
# from the same file).
PAPER_NUMBERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper_numbers.csv")


def read_paper_numbers(path=PAPER_NUMBERS):
    """(AP median in metres, Table 3 rows) of analysis/paper_numbers.csv; a row is
    (system, closest registry name or None, mean, median, std) in metres."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    ap_median = [float(r["median_m"]) for r in rows if r["figure"] == "ap_median"]
    table3 = [(r["system"], r["estimator"] or None, float(r["mean_m"]), float(r["median_m"]),
               float(r["std_m"])) for r in rows if r["figure"] == "table3"]
    if len(ap_median) != 1 or not table3:
        raise ValueError(f"{path}: needs one ap_median row and the table3 rows")
    return ap_median[0], table3


PAPER_AP_MEDIAN_M, PAPER_TABLE3 = read_paper_numbers()
ABLATION = ["peeploc", "naive", "oracle_slope", "oracle_naive"]
ABLATION_LABELS = {
    "peeploc": "peeploc (per-AP slope, Eq. 7)",
    "naive": "naive (slope 2/c)",
    "oracle_slope": "oracle_slope (true APs + per-AP slope)",
    "oracle_naive": "oracle_naive (true APs + 2/c)",
}
# Statistics with a 95% interval over files in the tables.
INTERVAL_STATS = ["mean_m", "median_m", "p90_m"]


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


def fmt(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return "%.2f" % v


def fmt_ci(lo, hi):
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "-"
    return "[%.2f, %.2f]" % (lo, hi)


# ---- inputs --------------------------------------------------------------------

def _normalise_scenario(text):
    """The scenario as a comparable value: parsed YAML when python3-yaml is there, else the
    text without comments and blank lines."""
    try:
        import yaml
        return yaml.safe_load(text)
    except ImportError:
        lines = [l.split(" #")[0].rstrip() for l in text.splitlines()]
        return "\n".join(l for l in lines if l.strip() and not l.lstrip().startswith("#"))
    except Exception:  # noqa: BLE001 - unparsable text is simply not the paper's scenario
        return None


def paper_scenario(meta):
    """True when the file's resolved scenario is scenarios/paper/<scenario>.yaml."""
    name = str(meta["scenario"])
    path = os.path.join(PAPER_DIR, name + ".yaml")
    if not meta["scenario_text"] or os.path.sep in name or not os.path.isfile(path):
        return False
    with open(path, encoding="utf-8") as f:
        ref = _normalise_scenario(f.read())
    return ref is not None and _normalise_scenario(meta["scenario_text"]) == ref


class Run:
    """One results.h5: its meta, statistics rows (peeploc_data) and the geometry the
    floorplan needs."""

    def __init__(self, path):
        self.path = path
        self.notes = []
        self.meta = peeploc_data.results_meta(path)
        self.scenario = str(self.meta["scenario"])
        self.seed = self.meta["seed"]
        self.has_truth = self.meta["has_truth"]
        self.discarded_lt3 = self.meta["discarded_lt3_aps"]
        self.is_paper = paper_scenario(self.meta)
        self.table = peeploc_data.results_estimators(path)
        self.errors = peeploc_data.results_errors(path)
        if not self.has_truth:
            self.notes.append("%s: no /truth group (recorded data): truth overlays and "
                              "errors are skipped" % path)
        if self.table.empty:
            self.notes.append("%s: no estimators in /estimators" % path)
        with h5py.File(path, "r") as f:
            self.walls = self._read_walls(f)
            self.bounds = self._read_bounds(f)
            self.true_aps = self._xy(f, "/truth/aps")
            self.true_points = self._xy(f, "/truth/test_points")
            self.walk = column(f, "/trajectory/walk")
            self.est_traj = (column(f, "/trajectory/est_x_m"), column(f, "/trajectory/est_y_m"))
            self.true_traj = self._xy(f, "/truth/trajectory")
            self.estimates = {}
            for label in self.table["estimator"] if not self.table.empty else []:
                base = "/estimators/" + label
                self.estimates[label] = {
                    "maps_aps": bool(attr(f, base, "has_ap_map", 0)),
                    "fix_xy": (column(f, base + "/fixes/x_m"), column(f, base + "/fixes/y_m"),
                               column(f, base + "/fixes/point"), column(f, base + "/fixes/status")),
                    "ap_xy": (column(f, base + "/aps/x_m"), column(f, base + "/aps/y_m"),
                              column(f, base + "/aps/ap"), column(f, base + "/aps/status"))}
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


def pooled(runs):
    """Per label (order of first appearance): pooled errors per block, summed counts,
    per-file statistics (for the intervals), whether it maps APs and is an oracle."""
    out = {}
    for run in runs:
        for _, row in run.table.iterrows():
            label = row["estimator"]
            p = out.setdefault(label, {"maps_aps": False, "oracle": bool(row["oracle"]),
                                       "files": 0, "client": [], "ap": [],
                                       "per_file": {"client": [], "ap": []},
                                       "client_count": 0, "client_discarded": 0,
                                       "ap_count": 0, "ap_discarded": 0})
            p["files"] += 1
            p["maps_aps"] = p["maps_aps"] or bool(row["has_ap_map"])
            e = run.errors[run.errors["estimator"] == label]
            for block, disc in (("client", "client_discarded"), ("ap", "ap_unresolved")):
                if block == "ap" and not row["has_ap_map"]:
                    continue
                be = e[e["block"] == block]
                count, discarded = row[block + "_count"], row[disc]
                if not (isinstance(count, (int, np.integer)) or
                        (isinstance(count, float) and math.isfinite(count))):
                    # No stats/<block> group: count from the statuses.
                    count = int((be["status"] == 0).sum())
                    discarded = int(be.shape[0] - count)
                p[block + "_count"] += int(count)
                p[block + "_discarded"] += int(discarded)
                errors = be["error_m"].to_numpy(dtype=float)
                errors = errors[np.isfinite(errors)]
                p[block].append(errors)
                if errors.size:
                    p["per_file"][block].append(peeploc_data.error_stats(errors))
    for p in out.values():
        for block in ("client", "ap"):
            p[block] = np.concatenate(p[block]) if p[block] else np.zeros(0)
    return out


def block_rows(pools):
    """Table rows: one per label and block with pooled statistics and, per interval
    statistic, the mean of the per-file statistic and its Student-t 95% interval."""
    rows = []
    for block in ("client", "ap"):
        for label, p in pools.items():
            if block == "ap" and not p["maps_aps"]:
                continue
            s = peeploc_data.error_stats(p[block])
            row = {"estimator": label, "block": block, "oracle": p["oracle"], "files": p["files"],
                   "count": p[block + "_count"],
                   ("unresolved" if block == "ap" else "discarded"): p[block + "_discarded"]}
            row.update(s)
            for stat in INTERVAL_STATS:
                mean, lo, hi, _ = peeploc_data.ci95([f[stat] for f in p["per_file"][block]])
                row[stat + "_files_mean"] = mean
                row[stat + "_ci95_lo"], row[stat + "_ci95_hi"] = lo, hi
            rows.append(row)
    return rows


# ---- figures -------------------------------------------------------------------

def save(fig, out_dir, stem, formats, dpi):
    names = []
    for ext in formats:
        name = "%s.%s" % (stem, ext)
        fig.savefig(os.path.join(out_dir, name), dpi=dpi)
        names.append(name)
    plt.close(fig)
    return names


def coincide(a, b):
    return a.size == b.size and a.size > 0 and np.allclose(np.sort(a), np.sort(b), rtol=0, atol=1e-9)


def cdf_figure(out, stem, title, curves, xlabel, vline=None):
    """curves: list of (label, display name, errors, oracle). Returns the file names written
    (none when nothing could be drawn)."""
    curves = [c for c in curves if c[2].size]
    if not curves:
        return []
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = []  # (label, sorted errors)
    for k, (label, shown, errors, oracle) in enumerate(curves):
        e = np.sort(errors)
        prob = np.arange(1, e.size + 1) / e.size
        same = [d for d, de in drawn if coincide(de, e)]
        text = "%s (n=%d, median %.2f m)" % (shown, e.size, np.median(e))
        style = {"color": out["palette"][label], "linestyle": peeploc_style.linestyle(oracle),
                 "linewidth": 2.2}
        if same:
            # Drawn over an identical curve: thinner, dotted, with markers offset along the
            # curve, so the colour of both shows; the legend says they coincide.
            text += "; coincides with %s" % ", ".join(same)
            step = max(e.size // 8, 1)
            style.update({"linestyle": (0, (1.5, 2.5)), "linewidth": 1.6, "marker": "o",
                          "markersize": 4, "markevery": (1 + (len(same) * step) // 2, step),
                          "markerfacecolor": "none"})
        for line in ax.step(np.concatenate([[0.0], e]), np.concatenate([[0.0], prob]),
                            where="post", label=text, zorder=3 + k, **style):
            line.set_gid(label)  # the estimator label: tests check its colour per figure
        drawn.append((label, e))
    if vline is not None:
        ax.axvline(vline[0], color="grey", linestyle=(0, (6, 3)), linewidth=1, label=vline[1])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("CDF")
    ax.set_ylim(0, 1.02)
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    return save(fig, out["dir"], stem, out["formats"], out["dpi"])


def interval_figure(out, stem, title, rows):
    """Per label: the mean over files of each file's median and mean (markers) with its 95%
    interval (whiskers, Student t; none for one file)."""
    rows = [r for r in rows if r["block"] == "client" and math.isfinite(r["median_m_files_mean"])]
    if not rows:
        return []
    fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(rows) + 2.0), 4.2))
    for i, r in enumerate(rows):
        colour = out["palette"][r["estimator"]]
        for dx, stat, marker in ((-0.12, "median_m", "o"), (0.12, "mean_m", "s")):
            mean, lo, hi = r[stat + "_files_mean"], r[stat + "_ci95_lo"], r[stat + "_ci95_hi"]
            if not math.isfinite(mean):
                continue
            yerr = None
            if math.isfinite(lo) and math.isfinite(hi):
                yerr = [[mean - lo], [hi - mean]]
            bars = ax.errorbar([i + dx], [mean], yerr=yerr, fmt=marker, color=colour, capsize=4,
                               linestyle="none", markerfacecolor="none" if r["oracle"] else colour)
            bars.lines[0].set_gid(r["estimator"])
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels([r["estimator"] for r in rows], rotation=20, ha="right")
    ax.set_ylabel("client error (m)")
    handles = [matplotlib.lines.Line2D([], [], color="0.3", marker="o", linestyle="none",
                                       label="mean of per-file medians, 95% CI"),
               matplotlib.lines.Line2D([], [], color="0.3", marker="s", linestyle="none",
                                       label="mean of per-file means, 95% CI"),
               matplotlib.lines.Line2D([], [], color="0.3", marker="o", markerfacecolor="none",
                                       linestyle="none", label="hollow: oracle (true AP map)")]
    ax.legend(handles=handles, fontsize=7)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save(fig, out["dir"], stem, out["formats"], out["dpi"])


def draw_estimates(ax, xy, truth, marker, color, label, gid):
    """Scatters the estimates that converged (status 0) of `xy` = (x, y, index,
    status) and, where there is `truth` = (x, y), joins each to the true
    position of its AP or test point (the index)."""
    x, y, index, status = xy
    ok = status == 0
    ax.scatter(x[ok], y[ok], marker=marker, s=60, color=color, label=label, zorder=4).set_gid(gid)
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
    """The label whose map and fixes the floorplan shows: peeploc if present, else the
    first estimator that maps APs, else the first."""
    if "peeploc" in run.estimates:
        return "peeploc"
    for label, e in run.estimates.items():
        if e["maps_aps"]:
            return label
    return next(iter(run.estimates), None)


def floorplan_figure(out, stem, run):
    aspect = 0.5
    if run.bounds is not None and run.bounds[2] > run.bounds[0]:
        aspect = (run.bounds[3] - run.bounds[1]) / (run.bounds[2] - run.bounds[0])
    fig, axes = plt.subplots(1, 3, figsize=(16, min(5.0 * aspect + 1.6, 14.0)))
    who = main_mapper(run)
    est = run.estimates.get(who) if who else None
    colour = out["palette"].get(who, "tab:red")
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
    ax.set_title("(a) crowd walks: estimated (solid) vs true (dashed)", fontsize=10)
    # (b) APs
    ax = axes[1]
    draw_world(ax, run)
    if run.true_aps is not None:
        ax.scatter(run.true_aps[0], run.true_aps[1], marker="^", s=70, facecolors="none",
                   edgecolors="black", linewidths=1.5, label="true AP", zorder=3)
    if est is not None and est["maps_aps"] and est["ap_xy"][0] is not None:
        draw_estimates(ax, est["ap_xy"], run.true_aps, "x", colour, "%s estimate" % who, who)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("(b) APs: true vs estimated (%s)" % who, fontsize=10)
    # (c) clients
    ax = axes[2]
    draw_world(ax, run)
    if run.true_points is not None:
        ax.scatter(run.true_points[0], run.true_points[1], marker="o", s=40, facecolors="none",
                   edgecolors="black", linewidths=1.5, label="true test point", zorder=3)
    if est is not None and est["fix_xy"][0] is not None:
        draw_estimates(ax, est["fix_xy"], run.true_points, "+", colour, "%s fix" % who, who)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("(c) clients: true vs estimated (%s)" % who, fontsize=10)
    title = "%s seed %d: walks, AP map and fixes of %s" % (run.scenario, run.seed, who)
    if not run.has_truth:
        title += " (no ground truth: estimates only)"
    if out["paper"]:
        title += " (cf. paper Figs. 8, 10, 11)"
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, out["dir"], stem, out["formats"], out["dpi"])


# ---- tables --------------------------------------------------------------------

def describe_inputs(runs):
    """'5 files: A (seeds 1, 2); B (seed 3)'."""
    by = {}
    for r in runs:
        by.setdefault(r.scenario, []).append(r.seed)
    parts = ["%s (seed%s %s)" % (s, "s" if len(v) > 1 else "", ", ".join(str(x) for x in v))
             for s, v in by.items()]
    return "%d file%s: %s" % (len(runs), "s" if len(runs) > 1 else "", "; ".join(parts))


CSV_COLUMNS = (["estimator", "block", "oracle", "files", "count", "discarded"] + STAT_NAMES[2:] +
               [s + suffix for s in INTERVAL_STATS
                for suffix in ("_files_mean", "_ci95_lo", "_ci95_hi")])


def write_csv(path, rows):
    """Every statistic and interval, shortest round-trip floats, `nan` where undefined
    (`discarded` holds the AP block's unresolved count)."""
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            r = dict(r)
            r["discarded"] = r.get("discarded", r.get("unresolved"))
            r["oracle"] = int(r["oracle"])
            w.writerow(["nan" if isinstance(r[c], float) and not math.isfinite(r[c])
                        else (repr(float(r[c])) if isinstance(r[c], float) else r[c])
                        for c in CSV_COLUMNS])


def latex_escape(text):
    out = []
    for c in str(text):
        if c in "&%$#_{}":
            out.append("\\" + c)
        elif c == "~":
            out.append("\\textasciitilde{}")
        elif c == "^":
            out.append("\\textasciicircum{}")
        elif c == "\\":
            out.append("\\textbackslash{}")
        else:
            out.append(c)
    return "".join(out)


def write_latex(path, rows, caption):
    """A booktabs table (needs \\usepackage{booktabs}): per estimator and block the pooled
    count, discarded, mean, median and p90, each with the 95% interval of the mean of the
    per-file statistic in brackets."""
    def cell(r, stat):
        v = r[stat]
        if not math.isfinite(v):
            return "--"
        lo, hi = r[stat + "_ci95_lo"], r[stat + "_ci95_hi"]
        if math.isfinite(lo) and math.isfinite(hi):
            return "%.2f [%.2f, %.2f]" % (v, lo, hi)
        return "%.2f" % v

    lines = ["% peeploc_report.py: " + latex_escape(caption).replace("\n", " "),
             "% needs \\usepackage{booktabs}",
             "\\begin{table}[t]", "\\centering",
             "\\caption{%s}" % latex_escape(caption),
             "\\begin{tabular}{llrrlll}", "\\toprule",
             "Estimator & Block & $n$ & Discarded & Mean (m) & Median (m) & P90 (m) \\\\",
             "\\midrule"]
    for i, block in enumerate(("client", "ap")):
        these = [r for r in rows if r["block"] == block]
        if not these:
            continue
        if i and any(r["block"] == "client" for r in rows):
            lines.append("\\midrule")
        for r in these:
            disc = r.get("discarded", r.get("unresolved"))
            lines.append("%s & %s & %d & %d & %s & %s & %s \\\\" % (
                latex_escape(r["estimator"]), block, r["count"], disc, cell(r, "mean_m"),
                cell(r, "median_m"), cell(r, "p90_m")))
    lines += ["\\bottomrule", "\\end{tabular}", "\\end{table}", ""]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))


def write_summary(path, runs, rows, figures, notes, paper):
    lines = ["# PeepLoc report", ""]
    lines.append("Inputs: " + ", ".join("`%s` (%s, seed %d%s)" % (
        os.path.basename(r.path), r.scenario, r.seed, ", the paper's scenario" if r.is_paper else "")
        for r in runs))
    lines.append("")
    lines.append("Test points discarded by the simulator for hearing fewer than 3 APs "
                 "(not in any estimator's counts, as in the paper): %d"
                 % sum(r.discarded_lt3 for r in runs))
    lines.append("")
    any_truth = any(r.has_truth for r in runs)
    lines.append("## Client error (m), pooled over %s" % describe_inputs(runs))
    lines.append("")
    lines.append("Statistics over the concatenated per-point errors; percentiles by numpy's "
                 "'linear' method, std with ddof=1. Intervals: 95%, Student t, of the mean of "
                 "the files' own mean / median (at least 2 files)." +
                 (" Paper: Table 3 of the PeepLoc paper." if paper else ""))
    lines.append("")
    extra = ["mean 95% CI (files)", "median 95% CI (files)"]
    if paper:
        extra += ["paper mean", "paper median", "paper std"]
    lines.append("| estimator | " + " | ".join(STAT_NAMES + extra) + " |")
    lines.append("|" + "---|" * (len(STAT_NAMES) + len(extra) + 1))
    paper_by_est = {row[1]: row for row in PAPER_TABLE3 if row[1]}
    for r in rows:
        if r["block"] != "client":
            continue
        cells = [fmt(r[n]) for n in STAT_NAMES]
        cells += [fmt_ci(r["mean_m_ci95_lo"], r["mean_m_ci95_hi"]),
                  fmt_ci(r["median_m_ci95_lo"], r["median_m_ci95_hi"])]
        if paper:
            p = paper_by_est.get(r["estimator"])
            cells += [fmt(p[2]), fmt(p[3]), fmt(p[4])] if p else ["-", "-", "-"]
        lines.append("| %s | %s |" % (r["estimator"], " | ".join(cells)))
    if paper:
        labels = {r["estimator"] for r in rows}
        for system, est, mean, median, std in PAPER_TABLE3:
            if est in labels:
                continue
            lines.append("| %s (paper only) | %s | - | - | %s | %s | %s |"
                         % (system, " | ".join("-" for _ in STAT_NAMES), fmt(mean), fmt(median),
                            fmt(std)))
    lines.append("")
    ap_rows = [r for r in rows if r["block"] == "ap"]
    if ap_rows:
        lines.append("## AP error (m), pooled" +
                     (" (paper: median %.2f m)" % PAPER_AP_MEDIAN_M if paper else ""))
        lines.append("")
        names = ["count", "unresolved"] + STAT_NAMES[2:]
        lines.append("| estimator | " + " | ".join(names) + " | median 95% CI (files) |")
        lines.append("|" + "---|" * (len(names) + 2))
        for r in ap_rows:
            lines.append("| %s | %s | %s |" % (r["estimator"], " | ".join(fmt(r[n]) for n in names),
                                              fmt_ci(r["median_m_ci95_lo"], r["median_m_ci95_hi"])))
        lines.append("")
    if not any_truth:
        lines.append("No input has ground truth (/truth): error statistics are undefined (-); "
                     "only counts are shown.")
        lines.append("")
    lines.append("Tables: [summary.csv](summary.csv) (every statistic and interval), "
                 "[summary.tex](summary.tex) (LaTeX, booktabs).")
    lines.append("")
    lines.append("## Figures")
    lines.append("")
    for names, caption in figures:
        lines.append("- %s: %s" % (", ".join("[%s](%s)" % (n, n) for n in names), caption))
    lines.append("")
    if notes:
        lines.append("## Notes")
        lines.append("")
        for n in notes:
            lines.append("- " + n)
        lines.append("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))


# ---- main ----------------------------------------------------------------------

def parse_formats(values):
    formats = []
    for v in values or ["png"]:
        for item in v.split(","):
            item = item.strip().lower()
            if item not in FORMATS:
                raise ValueError("--format %s: unknown; valid: %s" % (item, ", ".join(FORMATS)))
            if item not in formats:
                formats.append(item)
    return formats


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+", help="results.h5 file(s); several are pooled")
    parser.add_argument("-o", "--output", required=True, help="output directory")
    parser.add_argument("--format", action="append", metavar="png|pdf|svg",
                        help="figure format (repeatable or comma-separated; default png)")
    parser.add_argument("--dpi", type=int, default=120, help="raster resolution (default 120)")
    overlay = parser.add_mutually_exclusive_group()
    overlay.add_argument("--paper-overlay", dest="paper", action="store_const", const=True,
                         help="overlay the paper's figures and numbers whatever the scenarios")
    overlay.add_argument("--no-paper-overlay", dest="paper", action="store_const", const=False,
                         help="never overlay the paper's figures and numbers")
    args = parser.parse_args(argv)
    try:
        formats = parse_formats(args.format)
    except ValueError as exc:
        print("peeploc_report: %s" % exc, file=sys.stderr)
        return 2
    if args.dpi <= 0:
        print("peeploc_report: --dpi %d: must be positive" % args.dpi, file=sys.stderr)
        return 2
    runs = []
    for path in args.results:
        try:
            runs.append(Run(path))
        except ValueError as exc:  # the message names the file
            print("peeploc_report: %s" % exc, file=sys.stderr)
            return 2
        except (OSError, KeyError) as exc:
            print("peeploc_report: %s: %s" % (path, exc), file=sys.stderr)
            return 2
    os.makedirs(args.output, exist_ok=True)
    paper = all(r.is_paper for r in runs) if args.paper is None else args.paper
    notes = [n for r in runs for n in r.notes]
    if paper and args.paper is None:
        notes.append("every input is one of the paper's scenarios: the paper's numbers are "
                     "overlaid (--no-paper-overlay turns them off)")
    pools = pooled(runs)
    rows = block_rows(pools)
    out = {"dir": args.output, "formats": formats, "dpi": args.dpi, "paper": paper,
           "palette": peeploc_style.palette(list(pools))}
    inputs = describe_inputs(runs)
    figures = []

    ap_curves = [(n, n, p["ap"], p["oracle"]) for n, p in pools.items() if p["maps_aps"]]
    names = cdf_figure(out, "ap_error_cdf",
                       "AP localization error CDF per AP-mapping estimator\npooled over " + inputs +
                       (" (paper Fig. 9a)" if paper else ""), ap_curves, "AP error (m)",
                       vline=(PAPER_AP_MEDIAN_M, "paper median %.2f m" % PAPER_AP_MEDIAN_M)
                       if paper else None)
    if names:
        figures.append((names, "CDF of AP localization error per AP-mapping estimator" +
                        (", the paper's median dashed (Fig. 9a)" if paper else "")))
    else:
        notes.append("AP error CDF skipped: no AP errors (no AP-mapping estimator or no truth)")

    client_curves = [(n, n, p["client"], p["oracle"]) for n, p in pools.items()]
    names = cdf_figure(out, "client_error_cdf",
                       "Client localization error CDF per estimator\npooled over " + inputs +
                       (" (paper Fig. 9b)" if paper else ""), client_curves, "client error (m)")
    if names:
        figures.append((names, "CDF of client localization error per estimator" +
                        (" (Fig. 9b)" if paper else "")))
    else:
        notes.append("client error CDF skipped: no client errors (no truth)")

    ablation = [(n, ABLATION_LABELS[n], pools[n]["client"], pools[n]["oracle"])
                for n in ABLATION if n in pools]
    names = cdf_figure(out, "slope_ablation_cdf",
                       "Client error CDF: per-AP slope vs 2/c, estimated vs true AP map\npooled over "
                       + inputs + (" (paper Fig. 9c)" if paper else ""), ablation,
                       "client error (m)") if ablation else []
    if names:
        figures.append((names, "client error CDF, per-AP slope vs naive 2/c and their oracles" +
                        (" (Fig. 9c)" if paper else "")))
    else:
        notes.append("slope ablation skipped: none of %s has client errors" % ", ".join(ABLATION))

    names = interval_figure(out, "client_error_intervals",
                            "Client error per estimator: per-file median and mean,\n"
                            "mean over %s with 95%% CI (Student t)" % inputs, rows)
    if names:
        figures.append((names, "per estimator, the mean over files of each file's client median "
                        "and mean, with its 95% interval (Student t; none for one file)"))

    for run in runs:
        stem = "floorplan_%s_seed%d" % ("".join(c if c.isalnum() or c in "-_" else "_"
                                                for c in run.scenario), run.seed)
        names = floorplan_figure(out, stem, run)
        figures.append((names, "%s seed %d: walls with (a) the crowd's estimated vs true walks, "
                        "(b) true vs estimated APs, (c) true vs estimated clients%s"
                        % (run.scenario, run.seed, " (Figs. 8, 10, 11)" if paper else "")))

    # The Cramér-Rao figures (docs/crlb.md) of the files that carry bounds, in the same palette.
    for name, caption in peeploc_crlb_plot.write_crlb_figures(args.results, args.output,
                                                               out["palette"]):
        figures.append(([name], caption))
    # The tracking figures (docs/tracking.md) of the files with /tracks; the others are noted.
    tracking_figures, tracking_notes = peeploc_tracking_plot.write_tracking_figures(
        args.results, args.output, out["palette"], formats, args.dpi)
    figures += tracking_figures
    notes += tracking_notes
    # The per-floor figure (issue 19) of the multi-floor files, in the same palette.
    floor_figures, floor_notes = peeploc_floors_plot.write_floor_figures(
        args.results, args.output, out["palette"], formats, args.dpi)
    figures += floor_figures
    notes += floor_notes

    write_csv(os.path.join(args.output, "summary.csv"), rows)
    write_latex(os.path.join(args.output, "summary.tex"), rows,
                "Localization error per estimator, pooled over %s (statistics of the "
                "concatenated per-point errors); brackets: 95%% confidence interval of the mean "
                "of the per-file statistic (Student t)" % inputs)
    write_summary(os.path.join(args.output, "summary.md"), runs, rows, figures, notes, paper)
    for n in notes:
        print("peeploc_report: " + n, file=sys.stderr)
    print("peeploc_report: wrote %d figure(s) (%s), summary.md, summary.csv and summary.tex to %s"
          % (len(figures), ", ".join(formats), args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
