#!/usr/bin/python3
"""Tracking figures from PeepLoc results.h5 files (docs/tracking.md, issue 17).

    /usr/bin/python3 analysis/python/peeploc_tracking_plot.py results.h5 [more.h5 ...] -o DIR

Writes to DIR:

  tracking_cdf_<map>.png       per map (the estimator whose AP map was tracked
                               on): the CDF of the epoch errors error_m of every
                               tracker, pooled over the files; the static 2 s
                               window locator (`static`) dashed.
  tracking_path_<scenario>_seed<seed>.png  per file: one walk (the first with
                               estimates) on the floorplan: the true path, the
                               best tracker's (lowest mean error_m, not `static`)
                               and the static windows' estimates.

Reads /tracks/<map>/<tracker> (columns walk, t_s, x_m, y_m, status, error_m;
status 0 = converged), the true path of the tracking walks (/truth/tracking/
reading_positions with /tracking/readings, else /truth/tracking/pdr with
/tracking/pdr, when the file carries the dataset) and /world/walls. A file
without /tracks is skipped with a note (results.h5 written before tracks were
stored, or a run without tracking walks). As a module, `write_tracking_figures(
paths, out_dir, palette)` returns ([(file names, caption)], [notes]), so that
peeploc_report.py adds them to its summary.
"""

import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peeploc_h5  # noqa: E402  (the one /tracks reader)

STATIC = "static"  # the reserved tracker name of the 2 s-window baseline


_COLUMNS = ("walk", "t_s", "x_m", "y_m", "status", "error_m")


def read_tracks(path):
    """{map: {tracker: {column: array}}} of /tracks (peeploc_h5.read_tracks), or None without it."""
    tracks = peeploc_h5.read_tracks(path)
    if not tracks:
        return None
    for m, by_tracker in tracks.items():
        for t, cols in by_tracker.items():
            if any(c not in cols for c in _COLUMNS):
                raise ValueError("%s: /tracks/%s/%s lacks a column of %s" % (path, m, t, ", ".join(_COLUMNS)))
    return tracks


def read_true_paths(path):
    """{walk: (t_s, x_m, y_m)} of the tracking walks' truth, time-sorted; {} when absent."""
    with h5py.File(path, "r") as f:
        for truth, rows in (("/truth/tracking/reading_positions", "/tracking/readings"),
                            ("/truth/tracking/pdr", "/tracking/pdr")):
            if truth in f and rows in f:
                walk = np.asarray(f[rows + "/walk"][()])
                t = np.asarray(f[rows + "/time_ns"][()], dtype=float) * 1e-9
                x = np.asarray(f[truth + "/x_m"][()], dtype=float)
                y = np.asarray(f[truth + "/y_m"][()], dtype=float)
                keep = np.isfinite(x) & np.isfinite(y)
                out = {}
                for w in np.unique(walk[keep]):
                    m = keep & (walk == w)
                    order = np.argsort(t[m], kind="stable")
                    out[int(w)] = (t[m][order], x[m][order], y[m][order])
                return out
    return {}


def _walls(path):
    with h5py.File(path, "r") as f:
        cols = ["/world/walls/" + c for c in ("x0_m", "y0_m", "x1_m", "y1_m")]
        if not all(c in f for c in cols):
            return None
        return np.stack([np.asarray(f[c][()], dtype=float) for c in cols], axis=1)


def _meta(path):
    with h5py.File(path, "r") as f:
        a = f["/meta"].attrs if "/meta" in f else {}
        name = a.get("scenario_name", os.path.splitext(os.path.basename(path))[0])
        name = name.decode() if isinstance(name, bytes) else str(name)
        return name, int(a.get("seed", 0))


def _errors(cols):
    ok = (cols["status"] == 0) & np.isfinite(cols["error_m"])
    return np.asarray(cols["error_m"][ok], dtype=float)


def _save(fig, out_dir, stem, formats, dpi):
    names = ["%s.%s" % (stem, ext) for ext in formats]
    for name in names:
        fig.savefig(os.path.join(out_dir, name), dpi=dpi)
    plt.close(fig)
    return names


def _safe(text):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)


def cdf_figures(tracks_by_file, out_dir, palette, formats, dpi):
    pooled = {}  # map -> tracker -> [errors]
    for tracks in tracks_by_file:
        for m, trackers in tracks.items():
            for t, cols in trackers.items():
                pooled.setdefault(m, {}).setdefault(t, []).append(_errors(cols))
    figures = []
    for m, trackers in sorted(pooled.items()):
        curves = [(t, np.sort(np.concatenate(e))) for t, e in sorted(trackers.items())]
        curves = [(t, e) for t, e in curves if e.size]
        if not curves:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for t, e in curves:
            prob = np.arange(1, e.size + 1) / e.size
            ax.step(np.concatenate([[0.0], e]), np.concatenate([[0.0], prob]), where="post",
                    color=palette.get(t, None), linestyle="--" if t == STATIC else "-",
                    linewidth=2.0, label="%s (n=%d, median %.2f m, p75 %.2f m)"
                    % (t, e.size, np.median(e), np.percentile(e, 75)))[0].set_gid(t)
        ax.set_xlabel("epoch error (m)")
        ax.set_ylabel("CDF")
        ax.set_ylim(0, 1.02)
        ax.set_xlim(left=0)
        ax.grid(True, alpha=0.3)
        ax.set_title("Tracked vs static 2 s windows, map %s" % m, fontsize=10)
        ax.legend(loc="lower right", fontsize=7)
        fig.tight_layout()
        figures.append((_save(fig, out_dir, "tracking_cdf_" + _safe(m), formats, dpi),
                        "CDF of tracked against static (2 s windows) epoch errors on the %s map" % m))
    return figures


def path_figure(path, tracks, out_dir, palette, formats, dpi):
    """One walk of one map: true, best tracker's and static paths. None when nothing to draw."""
    m = "peeploc" if "peeploc" in tracks else sorted(tracks)[0]
    trackers = tracks[m]
    means = {t: _errors(c).mean() for t, c in trackers.items() if t != STATIC and _errors(c).size}
    best = min(means, key=means.get) if means else None
    shown = [t for t in (best, STATIC) if t in trackers]
    if not shown:
        return None
    ref = trackers[shown[0]]
    walks = np.unique(ref["walk"][ref["status"] == 0])
    if walks.size == 0:
        return None
    w = int(walks[0])
    truth = read_true_paths(path).get(w)
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    walls = _walls(path)
    if walls is not None:
        for x0, y0, x1, y1 in walls:
            ax.plot([x0, x1], [y0, y1], color="black", linewidth=1.0)
    if truth is not None:
        ax.plot(truth[1], truth[2], color="black", linestyle=":", linewidth=1.8, label="true")
    for t in shown:
        c = trackers[t]
        keep = (c["walk"] == w) & (c["status"] == 0)
        line = ax.plot(c["x_m"][keep], c["y_m"][keep], color=palette.get(t, None),
                       linestyle="--" if t == STATIC else "-", marker=".", markersize=3,
                       linewidth=1.2, label=t + (" (2 s windows)" if t == STATIC else ""))
        line[0].set_gid(t)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8, loc="upper right")
    scenario, seed = _meta(path)
    ax.set_title("%s seed %d, walk %d on the %s map: true, tracked (%s) and static paths%s"
                 % (scenario, seed, w, m, best or "-", "" if truth is not None else
                    " (no truth in the file)"), fontsize=9)
    fig.tight_layout()
    stem = "tracking_path_%s_seed%d" % (_safe(scenario), seed)
    names = _save(fig, out_dir, stem, formats, dpi)
    return names, "%s seed %d: walk %d with its true path, the %s track and the static 2 s windows (map %s)" % (
        scenario, seed, w, best or "-", m)


def write_tracking_figures(paths, out_dir, palette=None, formats=("png",), dpi=120):
    palette = dict(palette or {})
    notes, with_tracks, figures = [], [], []
    for p in paths:
        tracks = read_tracks(p)
        if tracks is None:
            notes.append("%s: no /tracks: the tracking figures are skipped" % p)
            continue
        with_tracks.append((p, tracks))
    names = sorted({t for _, tr in with_tracks for m in tr.values() for t in m})
    cmap = plt.get_cmap("tab10")
    for i, t in enumerate(names):
        palette.setdefault(t, cmap(i % 10))
    if with_tracks:
        figures += cdf_figures([tr for _, tr in with_tracks], out_dir, palette, formats, dpi)
        for p, tracks in with_tracks:
            fig = path_figure(p, tracks, out_dir, palette, formats, dpi)
            if fig is not None:
                figures.append(fig)
    return figures, notes


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args(argv)
    os.makedirs(args.output, exist_ok=True)
    try:
        figures, notes = write_tracking_figures(args.results, args.output)
    except (OSError, KeyError, ValueError) as exc:
        print("peeploc_tracking_plot: %s" % exc, file=sys.stderr)
        return 2
    for n in notes:
        print("peeploc_tracking_plot: " + n, file=sys.stderr)
    print("peeploc_tracking_plot: wrote %d figure(s) to %s" % (len(figures), args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
