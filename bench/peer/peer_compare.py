#!/usr/bin/python3
"""Peer comparison: PeepLoc's fits against scipy.optimize.least_squares.

The same two problems (paper Sections 4.2-4.3), on identical data:

  AP discovery, Eq. 6:  min over (x, y, c) of sum_i (t_i - (2/c_light ||p_i - a|| + c))^2
                        with (x, y) in the building box and c in [8, 12] us
  Client fix,   Eq. 8:  min over p of sum_j (t_j - (alpha_j ||p - a_j|| + c_j))^2, p in the box

The scipy side is written as a careful researcher would: method='trf' (bounds),
the analytic Jacobian, default tolerances, and the straightforward multi-start
of a 3 x 3 grid over the bounds (cell centres; c starts at the middle of its
bounds), keeping the lowest cost.

One invocation runs both sides: it runs bench/peer/peer_fits (C++: simulates
the scenario, exports CSV, times our fits), then times scipy on the CSV, checks
that both reach the same solution to the centimetre, and prints two ratios:

  per start  the same local solves from the same two starts on both sides
             (box centre and weighted centroid; our time includes the fit's
             fixed overhead)              target >= 25x (issue 20; was 10x)
  per AP     each side with its own start strategy (ours: grid ranking + 3
             local minima + centroid; scipy: 3 x 3 grid)  target >= 100x (issue 20; was 30x)

Usage: /usr/bin/python3 bench/peer/peer_compare.py --peer-fits BUILD/bench/peer/peer_fits
       [--scenario scenarios/paper/A.yaml] [--seed 1] [--repeats 5]
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
from scipy.optimize import least_squares

CENTIMETRE = 0.01


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def ap_residuals(theta, x, y, t, slope):
    d = np.hypot(x - theta[0], y - theta[1])
    return t - (slope * d + theta[2])


def ap_jacobian(theta, x, y, t, slope):
    # Jacobian of the residual r = t - (k d + c): dr/dax = -k (ax - x) / d, ...
    dx = theta[0] - x
    dy = theta[1] - y
    d = np.hypot(dx, dy)
    g = np.where(d > 0, slope / np.where(d > 0, d, 1.0), 0.0)
    jac = np.empty((x.size, 3))
    jac[:, 0] = -g * dx
    jac[:, 1] = -g * dy
    jac[:, 2] = -1.0
    return jac


def client_residuals(p, ax, ay, c, k, t):
    d = np.hypot(p[0] - ax, p[1] - ay)
    return t - (k * d + c)


def client_jacobian(p, ax, ay, c, k, t):
    dx = p[0] - ax
    dy = p[1] - ay
    d = np.hypot(dx, dy)
    g = np.where(d > 0, k / np.where(d > 0, d, 1.0), 0.0)
    return np.column_stack((-g * dx, -g * dy))


def grid_starts(lo, hi):
    """Centres of a 3 x 3 partition of the (x, y) box."""
    xs = [lo[0] + (i + 0.5) * (hi[0] - lo[0]) / 3 for i in range(3)]
    ys = [lo[1] + (j + 0.5) * (hi[1] - lo[1]) / 3 for j in range(3)]
    return [(x, y) for x in xs for y in ys]


def best_of(fun, jac, starts, lo, hi, args):
    best = None
    for s in starts:
        r = least_squares(fun, np.asarray(s, dtype=float), jac=jac, bounds=(lo, hi),
                          method="trf", args=args)
        if best is None or r.cost < best.cost:
            best = r
    return best


def timed(repeats, fn):
    """Median wall time of fn() over `repeats` runs, and its last result."""
    times = []
    out = None
    for _ in range(repeats):
        a = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - a)
    return float(np.median(times)), out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--peer-fits", required=True, help="path of the built peer_fits executable")
    ap.add_argument("--scenario", default=os.path.join(root, "scenarios/paper/A.yaml"))
    ap.add_argument("--seed", default="1")
    ap.add_argument("--repeats", type=int, default=5, help="timed repetitions (median)")
    ap.add_argument("--keep", help="keep the exported CSV in this directory")
    args = ap.parse_args()

    work = args.keep or tempfile.mkdtemp(prefix="peeploc_peer_")
    subprocess.run([args.peer_fits, args.scenario, args.seed, work, str(args.repeats)], check=True)

    prob = read_csv(os.path.join(work, "problem.csv"))[0]
    xmin, ymin, xmax, ymax = (float(prob[k]) for k in ("xmin", "ymin", "xmax", "ymax"))
    cmin, cmax, slope = float(prob["cmin"]), float(prob["cmax"]), float(prob["slope"])
    samples = np.loadtxt(os.path.join(work, "ap_samples.csv"), delimiter=",", skiprows=1, ndmin=2)
    starts = np.loadtxt(os.path.join(work, "ap_starts.csv"), delimiter=",", skiprows=1, ndmin=2)
    ours = read_csv(os.path.join(work, "ours_ap.csv"))

    lo3 = np.array([xmin, ymin, cmin])
    hi3 = np.array([xmax, ymax, cmax])
    grid3 = [(x, y, 0.5 * (cmin + cmax)) for x, y in grid_starts(lo3, hi3)]

    print(f"scipy {scipy.__version__}, numpy {np.__version__}; scenario {args.scenario} seed {args.seed}")
    print("\nAP discovery (Eq. 6), per AP: samples, our time, scipy time (us), |our - scipy| (m)")
    tot = {"own": 0.0, "two": 0.0, "sp_grid": 0.0, "sp_two": 0.0}
    solves_two = 0
    worst_own = worst_two = 0.0
    disagree = []
    for row in ours:
        j = int(row["ap"])
        sel = samples[:, 0] == j
        x, y, t = samples[sel, 1], samples[sel, 2], samples[sel, 3]
        fargs = (x, y, t, slope)
        st = [tuple(s[1:4]) for s in starts if int(s[0]) == j]
        sp_grid_s, sp_grid = timed(args.repeats, lambda: best_of(ap_residuals, ap_jacobian, grid3, lo3, hi3, fargs))
        sp_two_s, sp_two = timed(args.repeats, lambda: best_of(ap_residuals, ap_jacobian, st, lo3, hi3, fargs))
        own_s, two_s = float(row["own_s"]), float(row["two_s"])
        tot["own"] += own_s
        tot["two"] += two_s
        tot["sp_grid"] += sp_grid_s
        tot["sp_two"] += sp_two_s
        solves_two += len(st)
        e_own = float(np.hypot(sp_grid.x[0] - float(row["x_m"]), sp_grid.x[1] - float(row["y_m"])))
        e_two = float(np.hypot(sp_two.x[0] - float(row["x2_m"]), sp_two.x[1] - float(row["y2_m"])))
        worst_own = max(worst_own, e_own)
        worst_two = max(worst_two, e_two)
        if e_own > CENTIMETRE:
            disagree.append((j, e_own, sp_grid.cost, row))
        print(f"  AP {j:2d}: n={x.size:6d}  ours {own_s * 1e6:9.1f} (2 starts {two_s * 1e6:8.1f})  "
              f"scipy 3x3 {sp_grid_s * 1e6:10.1f} (2 starts {sp_two_s * 1e6:9.1f})  "
              f"diff {e_own:.2e} / {e_two:.2e}  [{row['status']}]")
    n_aps = len(ours)
    per_start_ap = (tot["sp_two"] / solves_two) / (tot["two"] / solves_two)
    per_ap = tot["sp_grid"] / tot["own"]

    # Client fixes (Eq. 8) on our AP map.
    clients = np.loadtxt(os.path.join(work, "clients.csv"), delimiter=",", skiprows=1, ndmin=2)
    cstarts = np.loadtxt(os.path.join(work, "client_starts.csv"), delimiter=",", skiprows=1, ndmin=2)
    cours = read_csv(os.path.join(work, "ours_client.csv"))
    lo2 = np.array([xmin, ymin])
    hi2 = np.array([xmax, ymax])
    grid2 = grid_starts(lo2, hi2)
    ctot = {"own": 0.0, "two": 0.0, "sp_grid": 0.0, "sp_two": 0.0}
    cworst_own = cworst_two = 0.0
    cdisagree = 0
    for row in cours:
        p = int(row["point"])
        sel = clients[:, 0] == p
        fargs = (clients[sel, 1], clients[sel, 2], clients[sel, 3], clients[sel, 4], clients[sel, 5])
        st = [tuple(s[1:3]) for s in cstarts if int(s[0]) == p]
        sp_grid_s, sp_grid = timed(args.repeats, lambda: best_of(client_residuals, client_jacobian, grid2, lo2, hi2, fargs))
        sp_two_s, sp_two = timed(args.repeats, lambda: best_of(client_residuals, client_jacobian, st, lo2, hi2, fargs))
        ctot["own"] += float(row["own_s"])
        ctot["two"] += float(row["two_s"])
        ctot["sp_grid"] += sp_grid_s
        ctot["sp_two"] += sp_two_s
        e_own = float(np.hypot(sp_grid.x[0] - float(row["x_m"]), sp_grid.x[1] - float(row["y_m"])))
        e_two = float(np.hypot(sp_two.x[0] - float(row["x2_m"]), sp_two.x[1] - float(row["y2_m"])))
        cworst_own = max(cworst_own, e_own)
        cworst_two = max(cworst_two, e_two)
        cdisagree += e_own > CENTIMETRE
    n_pts = len(cours)

    print(f"\nAP discovery over {n_aps} APs ({int(samples.shape[0])} samples):")
    print(f"  ours, own strategy     {tot['own'] / n_aps * 1e6:10.1f} us per AP")
    print(f"  scipy, 3x3 grid        {tot['sp_grid'] / n_aps * 1e6:10.1f} us per AP")
    print(f"  ours, per start        {tot['two'] / solves_two * 1e6:10.1f} us (2-start fit / 2, overhead included)")
    print(f"  scipy, per start       {tot['sp_two'] / solves_two * 1e6:10.1f} us (same starts)")
    print(f"  same solution: own strategies max |diff| {worst_own:.2e} m, same starts {worst_two:.2e} m")
    for j, e, cost, row in disagree:
        print(f"    AP {j}: differ by {e:.3f} m (scipy cost {cost:.6g}); one side found another local minimum")
    if n_pts:
        print(f"Client fix over {n_pts} test points:")
        print(f"  ours, own strategy     {ctot['own'] / n_pts * 1e6:10.2f} us per fix")
        print(f"  scipy, 3x3 grid        {ctot['sp_grid'] / n_pts * 1e6:10.2f} us per fix")
        print(f"  ours, per start        {ctot['two'] / (2 * n_pts) * 1e6:10.2f} us")
        print(f"  scipy, per start       {ctot['sp_two'] / (2 * n_pts) * 1e6:10.2f} us")
        print(f"  same solution: own strategies max |diff| {cworst_own:.2e} m "
              f"({cdisagree} of {n_pts} differ > 1 cm), same starts {cworst_two:.2e} m")
    print("\nRatios (scipy time / our time):")
    print(f"  AP discovery per start: {per_start_ap:7.1f}x   (target >= 25x)")
    print(f"  AP discovery per AP:    {per_ap:7.1f}x   (target >= 100x)")
    if n_pts:
        print(f"  client fix per start:   {ctot['sp_two'] / ctot['two']:7.1f}x")
        print(f"  client fix per fix:     {ctot['sp_grid'] / ctot['own']:7.1f}x")
    ok = worst_two <= CENTIMETRE and cworst_two <= CENTIMETRE
    print("same-start solutions agree to the centimetre" if ok else
          "SAME-START SOLUTIONS DIFFER BY MORE THAN 1 cm")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
