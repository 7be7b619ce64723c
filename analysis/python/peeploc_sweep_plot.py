#!/usr/bin/python3
"""Plot a sweep: a per-run statistic against one swept key, every other swept key either
shown (hue, facet) or explicitly averaged over (docs/sweeps.md).

    /usr/bin/python3 analysis/python/peeploc_sweep_plot.py sweep.h5 -o sweep.png
        [--x KEY] [--hue KEY] [--facet KEY] [--average-over KEY ...]
        [--stat median_m] [--block both|client|ap] [--estimators a,b] [--csv FILE] [--dpi N]

KEY is a swept key path (as in the spec) or `estimator`. For every point the statistic
of each replicate run is taken (`<block>_<stat>` of /runs); a line is the mean over the
runs that share its x, hue, facet and estimator, and its band (error bars when x is not
numeric) the 95% confidence interval of that mean, Student t with n - 1 degrees of
freedom (no band for n = 1). A swept key that takes several values within one such group
would be pooled as if it were replicates; that is an error naming the keys unless they
are given with --average-over (then the interval is over runs of all their values, and
the titles say so). --x defaults to the first swept key that varies. Colours: one per
estimator label (analysis/python/peeploc_style.py; oracles dashed), or one per hue value
with --hue (estimators then by line style). The plotted numbers are printed on stdout as
a tab-separated table (and written with --csv). The output format follows the file name
(.png, .pdf, .svg).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import peeploc_data  # noqa: E402
import peeploc_style  # noqa: E402

ESTIMATOR = "estimator"
EST_STYLES = ["-", "--", ":", "-."]
EST_MARKERS = ["o", "s", "^", "D", "v", "P"]


class PlotError(Exception):
    pass


def _sort_values(values, numeric):
    vals = list(dict.fromkeys(values))
    if numeric:
        return sorted(vals, key=float)
    return vals


def _fmt_value(v):
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return str(v)


def check_dimensions(df, args):
    """Validates the keys and returns (x, hue, facet, average_over, group_keys)."""
    params = df.attrs["params"]
    valid = params + [ESTIMATOR]
    given = [("--x", args.x), ("--hue", args.hue), ("--facet", args.facet)] + \
        [("--average-over", k) for k in args.average_over]
    for opt, key in given:
        if key is not None and key not in valid:
            raise PlotError(f"{opt} {key}: not a swept key; swept: {', '.join(params) or '(none)'}"
                            f" (or `{ESTIMATOR}`)")
    used = [k for _, k in given if k is not None]
    dup = sorted({k for k in used if used.count(k) > 1})
    if dup:
        raise PlotError(f"{', '.join(dup)}: given to more than one of --x, --hue, --facet, "
                        f"--average-over")
    varying = [p for p in params if df[p].nunique(dropna=False) > 1]
    x = args.x
    if x is None:
        x = next((p for p in varying if p not in used), None)
    group = [k for k in (x, args.hue, args.facet) if k is not None]
    if ESTIMATOR not in group:
        group.append(ESTIMATOR)
    # A key is pooled when some plotted group holds runs of more than one of its values.
    pooled = []
    for p in params:
        if p in group or p in args.average_over:
            continue
        if df.groupby(group, dropna=False)[p].nunique(dropna=False).max() > 1:
            pooled.append(p)
    if pooled:
        desc = "; ".join(f"{p} ({', '.join(_fmt_value(v) for v in _sort_values(df[p], df.attrs['numeric'].get(p, False)))})"
                         for p in pooled)
        shown = f"--x {x}" if x else "no --x"
        raise PlotError(f"{args.sweep}: the swept key(s) {', '.join(pooled)} would be pooled as "
                        f"replicates ({shown}); show them with --hue or --facet, or pool them "
                        f"explicitly with --average-over KEY. Values: {desc}")
    return x, args.hue, args.facet, list(args.average_over), group


def valid_stats(df):
    """The statistics of /runs, in the order of analysis/stats.h."""
    have = [c[len("client_"):] for c in df.columns if c.startswith("client_")]
    order = {n: i for i, n in enumerate(peeploc_data.STAT_NAMES)}
    return sorted(have, key=lambda n: (order.get(n, len(order)), n))


def summarise(df, x, hue, facet, group, blocks, stat):
    """Rows: block, facet, hue, estimator, x, mean, lo, hi, n (one per plotted point)."""
    rows = []
    for block in blocks:
        column = f"{block}_{stat}"
        sub = df
        if block == "ap":
            # Oracles and fingerprint baselines place no AP: count 0 in every run.
            mapping = df.groupby(ESTIMATOR)["ap_count"].max()
            sub = df[df[ESTIMATOR].isin(mapping[mapping > 0].index)]
        for key, g in sub.groupby(group, dropna=False, sort=False):
            key = key if isinstance(key, tuple) else (key,)
            k = dict(zip(group, key))
            mean, lo, hi, n = peeploc_data.ci95(g[column].to_numpy(dtype=float))
            rows.append({"block": block, "facet": k.get(facet) if facet else None,
                         "hue": k.get(hue) if hue else None, "estimator": k[ESTIMATOR],
                         "x": k.get(x) if x else None, "mean": mean, "lo": lo, "hi": hi, "n": n})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep", help="sweep.h5 written by `peeploc sweep` or `peeploc merge`")
    ap.add_argument("-o", "--output", required=True, help="figure to write (.png, .pdf or .svg)")
    ap.add_argument("--x", help="key on the x axis (default: the first swept key that varies)")
    ap.add_argument("--param", dest="x", help=argparse.SUPPRESS)  # the old name of --x
    ap.add_argument("--hue", help="key drawn as one colour per value")
    ap.add_argument("--facet", help="key drawn as one column of panels per value")
    ap.add_argument("--average-over", action="append", default=[], metavar="KEY",
                    help="key whose values are pooled with the replicates (repeatable)")
    ap.add_argument("--stat", default="median_m", help="per-run statistic (default median_m)")
    ap.add_argument("--block", default="both", choices=["both", "client", "ap"])
    ap.add_argument("--estimators", help="comma-separated labels to plot (default: all)")
    ap.add_argument("--csv", help="also write the plotted numbers to this CSV file")
    ap.add_argument("--dpi", type=int, default=120, help="raster resolution (default 120)")
    args = ap.parse_args(argv)

    try:
        df = peeploc_data.sweep_runs(args.sweep)
    except (OSError, ValueError, KeyError) as exc:
        print(f"peeploc_sweep_plot: {args.sweep}: {exc}", file=sys.stderr)
        return 2
    try:
        stats = valid_stats(df)
        if args.stat not in stats:
            raise PlotError(f"--stat {args.stat}: unknown statistic; valid: {', '.join(stats)}")
        if args.estimators:
            wanted = [e for e in args.estimators.split(",") if e]
            have = list(dict.fromkeys(df[ESTIMATOR]))
            missing = [e for e in wanted if e not in have]
            if missing:
                raise PlotError(f"--estimators: {', '.join(missing)} not in the sweep; it has "
                                f"{', '.join(have)}")
            attrs = df.attrs
            df = df[df[ESTIMATOR].isin(wanted)].copy()
            df.attrs = attrs
        x, hue, facet, average, group = check_dimensions(df, args)
    except PlotError as exc:
        print(f"peeploc_sweep_plot: {exc}", file=sys.stderr)
        return 2

    numeric = dict(df.attrs["numeric"])
    numeric[ESTIMATOR] = False
    blocks = ["client", "ap"] if args.block == "both" else [args.block]
    if args.block == "both" and not (df["ap_count"] > 0).any():
        blocks = ["client"]
    rows = summarise(df, x, hue, facet, group, blocks, args.stat)
    labels = list(dict.fromkeys(df[ESTIMATOR]))
    oracle = {e: e.startswith("oracle") for e in labels}
    colours = peeploc_style.palette(labels)
    facets = _sort_values(df[facet], numeric[facet]) if facet else [None]
    hues = _sort_values(df[hue], numeric[hue]) if hue else [None]
    x_numeric = bool(x) and numeric[x]
    x_values = _sort_values(df[x], numeric[x]) if x else [None]
    if hue and hue != ESTIMATOR:
        cmap = plt.get_cmap("viridis" if numeric[hue] else "tab10")
        hue_colour = {h: cmap(i / max(len(hues) - 1, 1) * 0.9 if numeric[hue] else i % 10)
                      for i, h in enumerate(hues)}
    n_range = sorted({r["n"] for r in rows})
    n_text = f"n = {n_range[0]}" if len(n_range) == 1 else f"n = {n_range[0]}..{n_range[-1]}"
    pooled_text = (f"replicates x {', '.join(average)}" if average else "replicates")
    unit = "(m)" if args.stat.endswith("_m") else "(1)"

    fig, axes = plt.subplots(len(blocks), len(facets), figsize=(5.6 * len(facets), 4.2 * len(blocks)),
                             squeeze=False, sharey="row")
    print(f"# {df.attrs['name']}: {args.stat} per run; mean over {pooled_text} and Student-t 95% CI")
    header = ["block", facet or "facet", hue or "hue", ESTIMATOR, x or "x", "mean", "ci95_lo",
              "ci95_hi", "n"]
    table = ["\t".join(header)]
    for bi, block in enumerate(blocks):
        for fi, fv in enumerate(facets):
            ax = axes[bi][fi]
            lines = [(h, e) for h in hues for e in labels
                     if any(r["block"] == block and r["facet"] == fv and r["hue"] == h and
                            r["estimator"] == e for r in rows)]
            for li, (h, e) in enumerate(lines):
                pts = {r["x"]: r for r in rows if r["block"] == block and r["facet"] == fv and
                       r["hue"] == h and r["estimator"] == e}
                xs = [v for v in x_values if v in pts]
                mean = np.array([pts[v]["mean"] for v in xs])
                lo = np.array([pts[v]["lo"] for v in xs])
                hi = np.array([pts[v]["hi"] for v in xs])
                for v in xs:
                    r = pts[v]
                    table.append("\t".join([block, _fmt_value(fv) if facet else "-",
                                            _fmt_value(h) if hue else "-", e,
                                            _fmt_value(v) if x else "-",
                                            "%.3f" % r["mean"], "%.3f" % r["lo"], "%.3f" % r["hi"],
                                            str(r["n"])]))
                ei = labels.index(e)
                if hue and hue != ESTIMATOR:
                    colour = hue_colour[h]
                    style = EST_STYLES[ei % len(EST_STYLES)]
                    marker = EST_MARKERS[ei % len(EST_MARKERS)]
                    label = f"{hue}={_fmt_value(h)}" + (f", {e}" if len(labels) > 1 else "")
                else:
                    colour = colours[e]
                    style = peeploc_style.linestyle(oracle[e])
                    marker = "o"
                    label = e
                if x_numeric:
                    xv = np.array([float(v) for v in xs])
                    ax.plot(xv, mean, marker=marker, linestyle=style, color=colour, label=label)
                    ok = np.isfinite(lo) & np.isfinite(hi)
                    if ok.any():
                        ax.fill_between(xv[ok], lo[ok], hi[ok], color=colour, alpha=0.15, linewidth=0)
                else:
                    pos = np.array([x_values.index(v) for v in xs], dtype=float)
                    pos += (li - (len(lines) - 1) / 2) * min(0.6 / max(len(lines), 1), 0.12)
                    yerr = np.vstack([mean - lo, hi - mean])
                    yerr = np.where(np.isfinite(yerr), yerr, 0.0)
                    bars = ax.errorbar(pos, mean, yerr=yerr, fmt=marker, capsize=4, color=colour,
                                       label=label,
                                       markerfacecolor="none" if oracle.get(e) else colour)
                    if oracle.get(e):  # oracles dashed here too (hollow marker, dashed bar)
                        for bar in bars[2]:
                            bar.set_linestyle("--")
            if not x_numeric:
                ax.set_xticks(range(len(x_values)))
                ax.set_xticklabels([_fmt_value(v) if x else "base" for v in x_values])
            ax.set_xlabel(x or "")
            if fi == 0:
                ax.set_ylabel(f"{block} {args.stat} {unit}")
            title = f"{block} error {args.stat}"
            if facet:
                title += f"\n{facet} = {_fmt_value(fv)}"
            ax.set_title(title, fontsize=10)
            ax.grid(alpha=0.3)
            if lines:
                ax.legend(fontsize=8)
    fig.suptitle(f"{df.attrs['name']}: mean over {pooled_text} ({n_text}), "
                 f"band: 95% CI (Student t)", fontsize=11)
    fig.tight_layout()
    fig.savefig(args.output, dpi=args.dpi)
    plt.close(fig)
    try:
        print("\n".join(table))
    except BrokenPipeError:  # `| head`: the figure and --csv are still written
        sys.stdout = None
    if args.csv:
        with open(args.csv, "w", encoding="utf-8") as f:
            f.write("\n".join(line.replace("\t", ",") for line in table) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
