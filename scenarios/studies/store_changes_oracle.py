#!/usr/bin/python3
"""How visible the moves are in the crowd batches (docs/store.md "Change detection", issue 21).

An oracle test that knows each moved AP's true place before and after the move:
per batch, the gain g = (L1(old) - L1(new)) / n, where L1(p) is the sum of
absolute residuals |t_i - (2/c) |x_i - p| - c_b| of the batch's n samples of
the AP (the positions the phones believed, est_x_m/est_y_m, as the store sees
them; c_b the batch's median offset, so a replacement does not count, Eq. 7;
with --fixed-offset c_b is held at the median over all the AP's pre-change
samples, the offset a move keeps: the stronger oracle, which includes the
batch itself in the pre-change median, so it errs on the generous side).
Under "no move" g has the spread of the same AP's pre-change batches (the same
displacement vector applied to its old place), so

  z = (g - mean_pre) / sd_pre

is compared with the one-sided normal quantile at P (default 0.005, the
detector's nominal rate per AP-batch). A move counts as seen when z passes in
its first or second changed batch (the issue's "within 2 batches"), or, for
the two batches' evidence together, when (z_1 + z_2) / sqrt(2) passes. The
residual L1 is the likelihood of Laplace errors: it is robust to the NLOS
excess, as the store's own statistic is, but it is not the exact likelihood
ratio of the simulator's radio model, so this is a measure of how much the
batches carry, not a proof that no test can do better.

    /usr/bin/python3 scenarios/studies/store_changes_oracle.py \\
        --cli build/app/peeploc --seeds 10 [--scenario scenarios/store/ap_changes.yaml]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from multiprocessing import Pool

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
WALKS_PER_BATCH = 4
SLOPE_NS_PER_M = 2.0 / 0.299792458  # Eq. 7's 2/c
MIN_SAMPLES = 20  # fewer samples of the AP in a batch: not a batch of it
MOVED = 0  # /truth/ap_changes kind


def l1(x, y, t, px, py, c_ns=None):
    r = t - SLOPE_NS_PER_M * np.hypot(x - px, y - py)
    return np.abs(r - (np.median(r) if c_ns is None else c_ns)).sum()


def gains(path, fixed_offset):
    """Per moved AP: (pre-change gains, [gain of the first, second changed batch])."""
    with h5py.File(path, "r") as f:
        c = f["/crowd"]
        ap, walk = c["ap"][:], c["walk"][:]
        x, y, t = c["est_x_m"][:], c["est_y_m"][:], c["rtt_ns"][:]
        tx, ty = f["/truth/aps/x_m"][:], f["/truth/aps/y_m"][:]  # the final state
        ch = f["/truth/ap_changes"]
        out = {}
        for a, w, dx, dy, kind in zip(ch["ap"][:], ch["after_walk"][:], ch["dx_m"][:], ch["dy_m"][:],
                                      ch["kind"][:]):
            if int(kind) != MOVED:
                continue
            a = int(a)
            first = int(w) // WALKS_PER_BATCH
            old_x, old_y = tx[a] - dx, ty[a] - dy
            pre, post = [], []
            c_ns = None
            if fixed_offset:
                before = (ap == a) & (walk < first * WALKS_PER_BATCH)
                c_ns = float(np.median(t[before] - SLOPE_NS_PER_M * np.hypot(x[before] - old_x, y[before] - old_y)))
            for b in range(first + 2):
                sel = (ap == a) & (walk >= b * WALKS_PER_BATCH) & (walk < (b + 1) * WALKS_PER_BATCH)
                n = int(sel.sum())
                if n < MIN_SAMPLES:
                    continue
                g = (l1(x[sel], y[sel], t[sel], old_x, old_y, c_ns) -
                     l1(x[sel], y[sel], t[sel], old_x + dx, old_y + dy, c_ns)) / n
                (pre if b < first else post).append(g)
            out[a] = (pre, post)
        return out


def one_seed(args):
    cli, scenario, seed, tmp, fixed_offset = args
    path = os.path.join(tmp, "s%d.h5" % seed)
    r = subprocess.run([cli, "simulate", scenario, "-o", path, "--seed", str(seed)], capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise RuntimeError("simulate failed (%d): %s" % (r.returncode, r.stderr))  # (sys.exit would hang the pool)
    return seed, gains(path, fixed_offset)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cli", default=os.path.join(ROOT, "build/app/peeploc"))
    p.add_argument("--scenario", default=os.path.join(ROOT, "scenarios/store/ap_changes.yaml"))
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--first-seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--false-alarm", type=float, default=0.005, help="one-sided rate per AP-batch")
    p.add_argument("--fixed-offset", action="store_true",
                   help="hold c_b at the median of all the AP's pre-change samples (the offset a move keeps) "
                        "instead of freeing it per batch")
    a = p.parse_args()
    threshold = statistics.NormalDist().inv_cdf(1.0 - a.false_alarm)
    with tempfile.TemporaryDirectory(dir="/dev/shm" if os.path.isdir("/dev/shm") else None) as tmp:
        with Pool(a.jobs) as pool:
            results = pool.map(one_seed, [(a.cli, a.scenario, s, tmp, a.fixed_offset)
                                          for s in range(a.first_seed, a.first_seed + a.seeds)])
    pre, post = {}, {}
    for seed, per_ap in results:
        for ap, (g_pre, g_post) in per_ap.items():
            pre.setdefault(ap, []).extend(g_pre)
            post.setdefault(ap, []).append((seed, g_post))
    print("%s, seeds %d-%d, oracle L1 gain (offset %s), z > %.2f (P = %g per AP-batch)" % (
        os.path.relpath(a.scenario, ROOT), a.first_seed, a.first_seed + a.seeds - 1,
        "held at the pre-change median" if a.fixed_offset else "free per batch", threshold, a.false_alarm))
    seen_total = moves_total = pooled_total = 0
    for ap in sorted(pre):
        mean, sd = statistics.mean(pre[ap]), statistics.stdev(pre[ap])
        seen = pooled = 0
        zs = []
        for seed, g in post[ap]:
            z = [(v - mean) / sd for v in g]
            zs.append("/".join("%.1f" % v for v in z) or "-")
            seen += bool(z) and max(z) > threshold
            pooled += len(z) == 2 and (z[0] + z[1]) / 2.0 ** 0.5 > threshold
        seen_total += seen
        pooled_total += pooled
        moves_total += len(post[ap])
        print("  AP %d: pre-change gain %.2f +- %.2f ns/sample (%d batches); seen within 2 batches %d/%d, "
              "by the two batches' sum %d/%d" % (ap, mean, sd, len(pre[ap]), seen, len(post[ap]), pooled,
                                                len(post[ap])))
        print("    z of the first/second changed batch per seed: " + " ".join(zs))
    print("moves seen within 2 batches: %d/%d (by the two batches' sum: %d/%d)" % (
        seen_total, moves_total, pooled_total, moves_total))


if __name__ == "__main__":
    main()
