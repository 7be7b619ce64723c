#!/usr/bin/python3
"""The figures and summary of `peeploc calibrate --report DIR` (docs/calibration.md).

    /usr/bin/python3 analysis/python/peeploc_calibration_report.py DIR

Reads DIR/samples.csv (sample = real | calibrated | defaults; residual_m, rssi_dbm,
distance_m of the held-out rows and of their two replays) and DIR/calibration.json
(peeploc-calibration/1) and writes to DIR:

  qq_residual.png    quantiles of the replayed ranging residual against the real one
  qq_rssi.png        the same for RSSI
  hist_residual.png  overlaid histograms of the residual (real, calibrated, defaults)
  hist_rssi.png      the same for RSSI
  residual_vs_distance.png  median residual per distance bin, real and replays
  summary.md         the fitted parameters with uncertainties and the KS distances

Debian's /usr/bin/python3 with numpy and matplotlib (Agg backend).
"""
import csv
import json
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"real": "black", "calibrated": "tab:blue", "defaults": "tab:orange"}


def load(dir_):
    cols = {}
    with open(os.path.join(dir_, "samples.csv"), newline="") as f:
        for r in csv.DictReader(f):
            d = cols.setdefault(r["sample"], {"residual_m": [], "rssi_dbm": [], "distance_m": []})
            for k in d:
                d[k].append(float(r[k]))
    with open(os.path.join(dir_, "calibration.json")) as f:
        meta = json.load(f)
    return {s: {k: np.array(v) for k, v in d.items()} for s, d in cols.items()}, meta


def qq(samples, key, label, path):
    q = np.linspace(0.005, 0.995, 199)
    real = np.quantile(samples["real"][key], q)
    fig, ax = plt.subplots(figsize=(5, 5))
    for s in ("calibrated", "defaults"):
        if s in samples:
            ax.plot(real, np.quantile(samples[s][key], q), ".", ms=3, color=COLOURS[s], label=s)
    lo, hi = real.min(), real.max()
    ax.plot([lo, hi], [lo, hi], "-", color="grey", lw=0.8)
    ax.set_xlabel("real " + label)
    ax.set_ylabel("replayed " + label)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def hist(samples, key, label, path):
    allv = np.concatenate([samples[s][key] for s in samples])
    lo, hi = np.quantile(allv, [0.005, 0.995])
    bins = np.linspace(lo, hi, 60)
    fig, ax = plt.subplots(figsize=(6, 4))
    for s in ("real", "calibrated", "defaults"):
        if s in samples:
            ax.hist(samples[s][key], bins=bins, density=True, histtype="step", color=COLOURS[s], label=s)
    ax.set_xlabel(label)
    ax.set_ylabel("density")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def vs_distance(samples, path):
    d = samples["real"]["distance_m"]
    edges = np.quantile(d, np.linspace(0, 1, 9))
    fig, ax = plt.subplots(figsize=(6, 4))
    for s in ("real", "calibrated", "defaults"):
        if s not in samples:
            continue
        x, y = samples[s]["distance_m"], samples[s]["residual_m"]
        mids, meds = [], []
        for a, b in zip(edges[:-1], edges[1:]):
            m = (x >= a) & (x <= b)
            if m.any():
                mids.append(0.5 * (a + b))
                meds.append(np.median(y[m]))
        ax.plot(mids, meds, "o-", color=COLOURS[s], label=s)
    ax.set_xlabel("true distance (m)")
    ax.set_ylabel("median ranging residual (m)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def est(e, unit=""):
    """value ± se; a parameter the data do not identify has se null (NaN in C++)."""
    if e["se"] is None:
        return "%.4g (not identified)%s" % (e["value"], unit)
    return "%.4g ± %.2g%s" % (e["value"], e["se"], unit)


def summary(meta, path):
    r = meta["radio"]
    lines = [
        "# Calibration of %s" % meta["data"],
        "",
        "Exchange `%s`%s; %d walks, %d training rows, %d held out (last %.0f%% of every walk by time)."
        % (meta["exchange"], " (from the dataset)" if meta["exchange_from_dataset"] else "", meta["walks"],
           meta["train_rows"], meta["holdout_rows"], 100 * meta["holdout_fraction"]),
        "",
        "## Predictive check (two-sample KS distance to the held-out rows)",
        "",
        "| | ks_residual | ks_rssi |",
        "|---|---|---|",
        "| calibrated (`check`) | %.4f | %.4f |" % (meta["check"]["ks_residual"], meta["check"]["ks_rssi"]),
        "| simulator defaults (`defaults`) | %.4f | %.4f |"
        % (meta["defaults"]["ks_residual"], meta["defaults"]["ks_rssi"]),
        "",
        "Residual by distance tercile: calibrated %s, defaults %s." % (
            ", ".join("%.3f" % v for v in meta["check"]["ks_residual_by_distance"]),
            ", ".join("%.3f" % v for v in meta["defaults"]["ks_residual_by_distance"])),
        "",
        "## Fitted model (maximum likelihood, ± one standard error)",
        "",
        "| parameter | value |",
        "|---|---|",
        "| radio.noise.sigma_ns | %s |" % est(r["noise_sigma_ns"]),
        "| radio.noise.outlier_fraction | %s |" % est(r["outlier_fraction"]),
        "| radio.noise.outlier_scale_ns | %s |" % est(r["outlier_scale_ns"]),
        "| radio.nlos.low_rssi_ns_per_db | %s%s |" % (est(r["nlos_low_rssi_ns_per_db"]),
                                                    " (at bound 0)" if r["nlos_low_rssi_at_bound"] else ""),
        "| radio.path_loss.exponent | %s |" % est(r["path_loss_exponent"]),
        "| radio.path_loss.shadowing_sigma_db | %s |" % est(r["shadowing_sigma_db"]),
        "| radio.path_loss.fading_sigma_db | %s |" % est(r["fading_sigma_db"]),
        "",
        "| AP | rows | slope | offset (m) | RSSI at 1 m (dBm) |",
        "|---|---|---|---|---|",
    ]
    for ap in meta["aps"]:
        lines.append("| %s | %d | %s | %s | %s |" % (ap["bssid"], ap["train_rows"], est(ap["slope"]),
                                                    est(ap["offset_m"]), est(ap["rssi_at_1m_dbm"])))
    lines += ["", "| device | offset (ns) |", "|---|---|"]
    for d in meta["devices"]:
        lines.append("| %s | %s |" % (d["name"], est(d["offset_ns"])))
    lines += ["", "Figures: qq_residual.png, qq_rssi.png, hist_residual.png, hist_rssi.png, "
              "residual_vs_distance.png.", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    dir_ = sys.argv[1]
    samples, meta = load(dir_)
    qq(samples, "residual_m", "ranging residual (m)", os.path.join(dir_, "qq_residual.png"))
    qq(samples, "rssi_dbm", "RSSI (dBm)", os.path.join(dir_, "qq_rssi.png"))
    hist(samples, "residual_m", "ranging residual (m)", os.path.join(dir_, "hist_residual.png"))
    hist(samples, "rssi_dbm", "RSSI (dBm)", os.path.join(dir_, "hist_rssi.png"))
    vs_distance(samples, os.path.join(dir_, "residual_vs_distance.png"))
    summary(meta, os.path.join(dir_, "summary.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
