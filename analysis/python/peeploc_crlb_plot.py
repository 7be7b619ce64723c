#!/usr/bin/python3
"""Figures of the Cramér-Rao bound from PeepLoc results.h5 files (docs/crlb.md).

    /usr/bin/python3 analysis/python/peeploc_crlb_plot.py results.h5 [more.h5 ...] -o DIR

Writes to DIR:

  crlb_error_vs_bound.png     one point per fix (every estimator, every file):
                              the fix's planar error against its test point's
                              bound crlb_m, log-log, with the line y = x. An
                              unbiased estimator's RMS over many points cannot
                              lie below the line; points far below it point at
                              a bias or a prior.
  crlb_map_<scenario>_seed<seed>.png  per file with /crlb/grid: the client bound
                              over the floorplan for its AP layout (the GDOP
                              picture), walls and the true APs on top; cells
                              hearing fewer than 3 APs are blank.

Reads only /estimators/<name>/fixes (error_m, crlb_m), /crlb/grid, /world/walls
and /truth/aps (docs/results-schema.md). Files without bounds (schema version
< 3, recorded data) are skipped with a notice. As a module, `write_crlb_figures(
paths, out_dir)` returns the list of (file name, caption) it wrote, so that
peeploc_report.py can add them to its summary.
"""

import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _estimators(f):
    if "/estimators" not in f:
        return []
    order = _text(f["/estimators"].attrs.get("order", ""))
    return [name for name in order.split(",") if name and "/estimators/" + name in f]


def read_error_bound_pairs(path):
    """{estimator: (errors_m, crlb_m)} of the fixes with both finite."""
    pairs = {}
    with h5py.File(path, "r") as f:
        for name in _estimators(f):
            fixes = f["/estimators/" + name + "/fixes"]
            if "crlb_m" not in fixes or "error_m" not in fixes:
                continue
            err = np.asarray(fixes["error_m"][()], dtype=float)
            bound = np.asarray(fixes["crlb_m"][()], dtype=float)
            keep = np.isfinite(err) & np.isfinite(bound) & (bound > 0)
            if keep.any():
                pairs[name] = (err[keep], bound[keep])
    return pairs


def read_grid(path):
    """(x_centres, y_centres, values[ny, nx], walls, aps_xy, label) or None."""
    with h5py.File(path, "r") as f:
        if "/crlb/grid/crlb_m" not in f:
            return None
        g = f["/crlb/grid"]
        nx, ny = int(g.attrs["nx"]), int(g.attrs["ny"])
        step, x0, y0 = float(g.attrs["step_m"]), float(g.attrs["x0_m"]), float(g.attrs["y0_m"])
        values = np.asarray(g["crlb_m"][()], dtype=float)
        if nx * ny != values.size or nx <= 0 or ny <= 0:
            raise ValueError("%s: /crlb/grid: %d values for nx=%d x ny=%d" % (path, values.size, nx, ny))
        walls = []
        if "/world/walls/x0_m" in f:
            walls = np.column_stack([f["/world/walls/" + c][()] for c in ("x0_m", "y0_m", "x1_m", "y1_m")])
        aps = None
        if "/truth/aps/x_m" in f:
            aps = np.column_stack([f["/truth/aps/x_m"][()], f["/truth/aps/y_m"][()]])
        label = "run"
        if "/estimators" in f:
            label = "%s_seed%d" % (_text(f["/estimators"].attrs.get("scenario", "run")),
                                   int(f["/estimators"].attrs.get("seed", 0)))
        readings = int(g.attrs.get("readings_per_ap", 0))
        return (x0 + step * np.arange(nx), y0 + step * np.arange(ny), values.reshape(ny, nx),
                walls, aps, label, step, readings)


def plot_error_vs_bound(pairs_by_estimator, out_path, colours=None):
    """colours: {label: colour}, the report's palette (peeploc_style), so a label keeps its colour."""
    fig, ax = plt.subplots(figsize=(6, 5.5))
    lo, hi = np.inf, 0.0
    for name, (err, bound) in sorted(pairs_by_estimator.items()):
        shown = np.maximum(err, 1e-3)  # an exact fix (0 m) on a log axis
        ratio = np.sqrt(np.mean(err ** 2)) / np.sqrt(np.mean(bound ** 2))
        ax.scatter(bound, shown, s=8, alpha=0.6, label="%s (RMSE / CRLB %.2f)" % (name, ratio),
                   color=(colours or {}).get(name))
        lo = min(lo, bound.min(), shown.min())
        hi = max(hi, bound.max(), shown.max())
    line = np.array([lo / 2, hi * 2])
    ax.plot(line, line, "k--", lw=1, label="y = x (error = bound)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Cramér-Rao bound of the test point, crlb_m (m)")
    ax.set_ylabel("client error (m)")
    ax.set_title("Client error against its bound (one point per fix)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def plot_bound_map(grid, out_path):
    xs, ys, values, walls, aps, label, step, readings = grid
    fig, ax = plt.subplots(figsize=(8, 8 * max(0.3, (ys[-1] - ys[0] + step) / (xs[-1] - xs[0] + step))))
    masked = np.ma.masked_invalid(values)
    extent = (xs[0] - step / 2, xs[-1] + step / 2, ys[0] - step / 2, ys[-1] + step / 2)
    finite = values[np.isfinite(values)]
    vmax = np.percentile(finite, 98) if finite.size else 1.0
    image = ax.imshow(masked, origin="lower", extent=extent, cmap="viridis", vmin=0.0, vmax=vmax,
                      interpolation="nearest")
    for x0, y0, x1, y1 in walls:
        ax.plot([x0, x1], [y0, y1], color="0.85", lw=0.8)
    if aps is not None:
        ax.scatter(aps[:, 0], aps[:, 1], marker="^", c="red", s=40, label="true APs")
        ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(image, ax=ax, label="client CRLB (m)", shrink=0.8)
    ax.set_title("%s: client Cramér-Rao bound over the floorplan\n(%d readings per AP heard, "
                 "blank: < 3 APs heard)" % (label, readings))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)


def write_crlb_figures(paths, out_dir, colours=None):
    """Writes the figures for the given results files; returns [(file name, caption)]."""
    os.makedirs(out_dir, exist_ok=True)
    written = []
    pooled = {}
    for path in paths:
        pairs = read_error_bound_pairs(path)
        if not pairs:
            print("peeploc_crlb_plot: %s: no crlb_m with errors (no bound in this file), skipped"
                  % path, file=sys.stderr)
        for name, (err, bound) in pairs.items():
            e, b = pooled.get(name, (np.empty(0), np.empty(0)))
            pooled[name] = (np.concatenate([e, err]), np.concatenate([b, bound]))
        grid = read_grid(path)
        if grid is not None:
            fname = "crlb_map_%s.png" % grid[5]
            plot_bound_map(grid, os.path.join(out_dir, fname))
            written.append((fname, "%s: client Cramér-Rao bound over the floorplan (GDOP picture)"
                            % grid[5]))
    if pooled:
        fname = "crlb_error_vs_bound.png"
        plot_error_vs_bound(pooled, os.path.join(out_dir, fname), colours)
        written.append((fname, "client error against its Cramér-Rao bound, one point per fix, "
                               "line y = x"))
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="results.h5 files")
    parser.add_argument("-o", "--output", required=True, help="output directory")
    args = parser.parse_args(argv)
    try:
        written = write_crlb_figures(args.results, args.output)
    except (OSError, KeyError, ValueError) as e:
        print("peeploc_crlb_plot: %s" % e, file=sys.stderr)
        return 1
    for fname, caption in written:
        print("%s: %s" % (os.path.join(args.output, fname), caption))
    return 0


if __name__ == "__main__":
    sys.exit(main())
