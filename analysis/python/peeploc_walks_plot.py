#!/usr/bin/python3
"""The crowd's walks, raw PDR against refined against truth (issue 16).

    /usr/bin/python3 analysis/python/peeploc_walks_plot.py results.h5 -o walks.png
        [--estimator peeploc_joint] [--walks 0,1,2]

Reads /trajectory (the phones' believed positions), /truth/trajectory and
/refined_walks/<estimator> (docs/results-schema.md, "Walks") and draws the
building's walls and, per walk, the indoor part (rows at or after the walk's
hand-off, /walks switch_ns) of the three; the title carries the file's ATE
(raw PDR -> refined). A file without /refined_walks/<estimator> or without
/truth is an error naming it (exit 2), and nothing is written.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_walks(path, estimator):
    with h5py.File(path, "r") as f:
        group = "/refined_walks/" + estimator
        if group not in f:
            raise ValueError(f"{path}: no {group} (no estimator refined the walks)")
        if "/truth/trajectory" not in f:
            raise ValueError(f"{path}: no /truth/trajectory (recorded data without truth)")
        walk = f["/trajectory/walk"][()]
        time_ns = f["/trajectory/time_ns"][()]
        switch_ns = f["/walks/switch_ns"][()]
        walls = [f["/world/walls/" + c][()] for c in ("x0_m", "y0_m", "x1_m", "y1_m")]
        g = f[group]
        out = {
            "walk": walk,
            "indoor": time_ns >= switch_ns[walk],
            "raw": (f["/trajectory/est_x_m"][()], f["/trajectory/est_y_m"][()]),
            "refined": (g["x_m"][()], g["y_m"][()]),
            "truth": (f["/truth/trajectory/x_m"][()], f["/truth/trajectory/y_m"][()]),
            "walls": walls,
            "ate": (g.attrs.get("ate_raw_pdr_m", np.nan), g.attrs.get("ate_refined_m", np.nan)),
        }
    return out


def plot_walks(data, out_path, walks=None, title=""):
    fig, ax = plt.subplots(figsize=(10, 5))
    x0, y0, x1, y1 = data["walls"]
    for i in range(len(x0)):
        ax.plot([x0[i], x1[i]], [y0[i], y1[i]], color="0.75", lw=0.8, zorder=1)
    chosen = sorted(set(data["walk"].tolist())) if walks is None else walks
    styles = (("truth", "black", "-", "truth"), ("raw", "tab:red", ":", "raw PDR"),
              ("refined", "tab:blue", "--", "refined"))
    for n, w in enumerate(chosen):
        rows = (data["walk"] == w) & data["indoor"]
        for key, colour, ls, label in styles:
            x, y = data[key]
            ax.plot(x[rows], y[rows], color=colour, ls=ls, lw=1.2, zorder=2,
                    label=label if n == 0 else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    raw, ref = data["ate"]
    ax.set_title(f"{title}indoor walks: ATE raw PDR {raw:.2f} m, refined {ref:.2f} m")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("results")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--estimator", default="peeploc_joint")
    p.add_argument("--walks", default=None, help="comma-separated walk indices (default: all)")
    p.add_argument("--title", default="")
    a = p.parse_args(argv)
    try:
        walks = None if a.walks is None else [int(v) for v in a.walks.split(",")]
        data = read_walks(a.results, a.estimator)
    except (ValueError, OSError) as e:
        print(f"peeploc_walks_plot: {e}", file=sys.stderr)
        return 2
    plot_walks(data, a.output, walks, a.title)
    return 0


if __name__ == "__main__":
    sys.exit(main())
