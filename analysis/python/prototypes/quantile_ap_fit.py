#!/usr/bin/python3
"""Prototype (issue 15): one-sided quantile (pinball) loss for AP discovery, against Eq. 6.

Per AP j, over its crowd rows (positions the crowd believed, p_i; RTT t_i):

  eq6     argmin sum (t_i - c - (2/c_light) d_i)^2          over (x, y, c)         (paper Eq. 6)
  ls4     argmin sum (t_i - c - alpha d_i)^2                over (x, y, c, alpha)  (peeploc_nlos excess=none)
  q<tau>  argmin sum rho_tau(t_i - c - alpha d_i)           over (x, y, c, alpha)

with d_i = ||p_i - (x, y)||, (x, y) in the building's bounding box, c in [8000, 12000] ns (peeploc's offset
bounds), alpha in [3.33564, 33.3564] ns/m (oracle_slope's clamps). rho_tau(r) = tau r + max(0, -r): a small tau
puts the fit on the lower envelope of the readings (the LOS ones, whose NLOS excess is ~0).

Starts: a grid of 2 m cells (enlarged to at most 1024) ranked on a strided subset of 256 rows; the 3 best local
minima plus the RSSI-weighted centroid are refined on a strided subset of at most 2048 rows (as peeploc does).
eq6/ls4: scipy.optimize.least_squares (trf, bounds). q<tau>: L-BFGS-B on a smoothed pinball
(tau r + s softplus(-r/s), s = SMOOTH_NS), started from the ls4 solutions as well as the grid.

Prototype shortcuts: every paper scenario has one device model (checked: /devices has one row, truth offset 0),
so no device offsets are handled; the AP error is the planar distance to /truth/aps; statuses are not computed.

  /usr/bin/python3 analysis/python/prototypes/quantile_ap_fit.py /tmp/quantile --seeds 1-10 --taus 0.1,0.2,0.3
"""

import argparse
import os
import sys

import h5py
import numpy as np
from scipy.optimize import least_squares, minimize
from scipy.special import expit

TWO_OVER_C_NS_PER_M = 2.0 / 0.299792458
OFFSET_MIN_NS, OFFSET_MAX_NS = 8000.0, 12000.0
SLOPE_MIN, SLOPE_MAX = 0.5 * TWO_OVER_C_NS_PER_M, 5.0 * TWO_OVER_C_NS_PER_M
GRID_CELL_M, MAX_GRID_CELLS, GRID_SAMPLES, REFINE_SAMPLES, STARTS = 2.0, 1024, 256, 2048, 3
SMOOTH_NS = 1.0


def strided(n, k):
    return np.arange(n) if n <= k else np.linspace(0, n - 1, k).astype(int)


def grid_centres(box):
    (x0, x1), (y0, y1) = box
    cell = GRID_CELL_M
    while np.ceil((x1 - x0) / cell) * np.ceil((y1 - y0) / cell) > MAX_GRID_CELLS:
        cell *= 1.1
    nx, ny = int(np.ceil((x1 - x0) / cell)), int(np.ceil((y1 - y0) / cell))
    gx = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    gy = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
    return gx, gy


def local_minima(cost_grid, gx, gy, k):
    """The k best cells that are <= their 8 neighbours."""
    nx, ny = cost_grid.shape
    padded = np.pad(cost_grid, 1, constant_values=np.inf)
    is_min = np.ones_like(cost_grid, dtype=bool)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            if dx or dy:
                is_min &= cost_grid <= padded[1 + dx:1 + dx + nx, 1 + dy:1 + dy + ny]
    idx = np.argwhere(is_min)
    order = np.argsort(cost_grid[is_min])[:k]
    return [(gx[i], gy[j]) for i, j in idx[order]]


def cell_params(px, py, t, cx, cy, fit_slope):
    """Closed-form (c, alpha) per cell (LS, clamped), vectorized over cells: returns d (cells x n), c, alpha."""
    d = np.hypot(px[None, :] - cx[:, None], py[None, :] - cy[:, None])
    if fit_slope:
        dm, tm = d.mean(1), t.mean()
        var = ((d - dm[:, None]) ** 2).mean(1)
        cov = ((d - dm[:, None]) * (t - tm)[None, :]).mean(1)
        alpha = np.clip(np.where(var > 0, cov / np.maximum(var, 1e-12), TWO_OVER_C_NS_PER_M), SLOPE_MIN, SLOPE_MAX)
    else:
        alpha = np.full(len(cx), TWO_OVER_C_NS_PER_M)
    c = np.clip((t[None, :] - alpha[:, None] * d).mean(1), OFFSET_MIN_NS, OFFSET_MAX_NS)
    return d, c, alpha


def pinball(r, tau):
    return np.where(r >= 0, tau * r, (tau - 1.0) * r)


def grid_starts(px, py, t, box, kind, tau=None):
    gx, gy = grid_centres(box)
    cx, cy = np.meshgrid(gx, gy, indexing="ij")
    cx, cy = cx.ravel(), cy.ravel()
    sub = strided(len(t), GRID_SAMPLES)
    d, c, alpha = cell_params(px[sub], py[sub], t[sub], cx, cy, kind != "eq6")
    r = t[sub][None, :] - c[:, None] - alpha[:, None] * d
    if kind == "q":
        # Ranking only: the LS line shifted down to the tau-quantile of its residuals.
        shift = np.quantile(r, tau, axis=1)
        c = np.clip(c + shift, OFFSET_MIN_NS, OFFSET_MAX_NS)
        r = t[sub][None, :] - c[:, None] - alpha[:, None] * d
        cost = pinball(r, tau).sum(1)
    else:
        cost = (r ** 2).sum(1)
    return local_minima(cost.reshape(len(gx), len(gy)), gx, gy, STARTS)


def closed_form_start(px, py, t, x, y, fit_slope, tau=None):
    d, c, alpha = cell_params(px, py, t, np.array([x]), np.array([y]), fit_slope)
    c, alpha = c[0], alpha[0]
    if tau is not None:
        c = float(np.clip(c + np.quantile(t - c - alpha * d[0], tau), OFFSET_MIN_NS, OFFSET_MAX_NS))
    return np.array([x, y, c, alpha])


def fit_ls(px, py, t, box, starts, fit_slope):
    (x0, x1), (y0, y1) = box
    best = None
    for sx, sy in starts:
        p0 = closed_form_start(px, py, t, sx, sy, fit_slope)
        if not fit_slope:
            p0 = p0[:3]
        lo = [x0, y0, OFFSET_MIN_NS] + ([SLOPE_MIN] if fit_slope else [])
        hi = [x1, y1, OFFSET_MAX_NS] + ([SLOPE_MAX] if fit_slope else [])
        p0 = np.clip(p0, np.array(lo) + 1e-9, np.array(hi) - 1e-9)

        def res(p):
            a = p[3] if fit_slope else TWO_OVER_C_NS_PER_M
            return t - p[2] - a * np.hypot(px - p[0], py - p[1])

        sol = least_squares(res, p0, bounds=(lo, hi), method="trf", x_scale=[1, 1, 10, 0.1][:len(p0)])
        if best is None or sol.cost < best.cost:
            best = sol
    return best.x


def fit_quantile(px, py, t, box, starts, tau, slope_bounds=(SLOPE_MIN, SLOPE_MAX)):
    (x0, x1), (y0, y1) = box
    s = SMOOTH_NS
    c_ref = 10000.0

    def f(p):
        x, y, c, a = p[0], p[1], p[2] + c_ref, p[3]
        dx, dy = px - x, py - y
        d = np.maximum(np.hypot(dx, dy), 1e-9)
        r = t - c - a * d
        z = -r / s
        soft = np.logaddexp(0.0, z)
        val = (tau * r + s * soft).sum()
        dr = tau - expit(z)  # d rho / d r
        g = np.array([(dr * a * dx / d).sum(), (dr * a * dy / d).sum(), -dr.sum(), -(dr * d).sum()])
        return val, g

    bounds = [(x0, x1), (y0, y1), (OFFSET_MIN_NS - c_ref, OFFSET_MAX_NS - c_ref), slope_bounds]
    best = None
    for p0 in starts:
        p0 = np.array(p0, dtype=float).copy()
        p0[2] -= c_ref
        p0 = np.clip(p0, [b[0] for b in bounds], [b[1] for b in bounds])
        sol = minimize(f, p0, jac=True, method="L-BFGS-B", bounds=bounds, options={"maxiter": 500})
        if best is None or sol.fun < best.fun:
            best = sol
    out = best.x.copy()
    out[2] += c_ref
    return out


def ap_fits(path, taus, fixed_taus=(), true_positions=False):
    with h5py.File(path, "r") as f:
        ap = f["crowd/ap"][()]
        # true_positions: the diagnostic of docs/results.md ("exact crowd positions"), not an estimator.
        px, py = (f["truth/crowd/x_m"][()], f["truth/crowd/y_m"][()]) if true_positions else \
            (f["crowd/est_x_m"][()], f["crowd/est_y_m"][()])
        t, rssi = f["crowd/rtt_ns"][()], f["crowd/rssi_dbm"][()]
        tx, ty = f["truth/aps/x_m"][()], f["truth/aps/y_m"][()]
        walls = [f["world/walls/" + k][()] for k in ("x0_m", "x1_m", "y0_m", "y1_m")]
        assert len(f["devices/name"]) == 1, "prototype handles one device model only"
    box = ((min(walls[0].min(), walls[1].min()), max(walls[0].max(), walls[1].max())),
           (min(walls[2].min(), walls[3].min()), max(walls[2].max(), walls[3].max())))
    rows = []
    for j in range(len(tx)):
        m = (ap == j) & np.isfinite(px) & np.isfinite(py) & np.isfinite(t)
        if m.sum() < 10:
            rows.append({"n": int(m.sum())})
            continue
        sel = np.flatnonzero(m)[strided(int(m.sum()), REFINE_SAMPLES)]
        jx, jy, jt, jr = px[sel], py[sel], t[sel], rssi[sel]
        w = np.where(np.isfinite(jr), 10 ** (jr / 10), 0)
        centroid = (float((w * jx).sum() / w.sum()), float((w * jy).sum() / w.sum())) if w.sum() > 0 else \
            (float(jx.mean()), float(jy.mean()))
        row = {"n": int(m.sum())}
        est = {}
        eq6_grid = grid_starts(jx, jy, jt, box, "eq6")
        est["eq6"] = fit_ls(jx, jy, jt, box, eq6_grid + [centroid], False)
        ls_starts = grid_starts(jx, jy, jt, box, "ls4") + [centroid]
        est["ls4"] = fit_ls(jx, jy, jt, box, ls_starts, True)
        for tau in taus:
            starts = [closed_form_start(jx, jy, jt, sx, sy, True, tau)
                      for sx, sy in grid_starts(jx, jy, jt, box, "q", tau) + [centroid]]
            # The ls4 optimum, c shifted.
            starts.append(closed_form_start(jx, jy, jt, est["ls4"][0], est["ls4"][1], True, tau))
            est[f"q{tau:g}"] = fit_quantile(jx, jy, jt, box, starts, tau)
        for tau in fixed_taus:
            # The one-sided loss alone, slope fixed at 2/c as in Eq. 6 (starts: Eq. 6's grid minima, c shifted).
            starts = []
            for sx, sy in eq6_grid + [centroid] + [tuple(est["eq6"][:2])]:
                p0 = closed_form_start(jx, jy, jt, sx, sy, False, tau)
                starts.append(p0)
            est[f"q{tau:g}fixed"] = fit_quantile(jx, jy, jt, box, starts, tau,
                                                 (TWO_OVER_C_NS_PER_M, TWO_OVER_C_NS_PER_M))
        for k, p in est.items():
            row[k + "_err_m"] = float(np.hypot(p[0] - tx[j], p[1] - ty[j]))
            if len(p) > 3:
                row[k + "_alpha"] = float(p[3])
        rows.append(row)
    return rows


def parse_seeds(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="directory of X_S.h5 datasets (peeploc simulate scenarios/paper/X.yaml --seed S)")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--floorplans", default="A,B,C,D1,D2")
    ap.add_argument("--taus", default="0.1,0.2,0.3")
    ap.add_argument("--fixed-slope-taus", default="", help="also the pinball fit with alpha fixed at 2/c")
    ap.add_argument("--csv", help="write the per-AP errors here")
    ap.add_argument("--true-positions", action="store_true",
                    help="diagnostic: fit on the crowd's true positions (/truth/crowd) instead of est_x_m/est_y_m")
    args = ap.parse_args()
    taus = [float(x) for x in args.taus.split(",")]
    fixed_taus = [float(x) for x in args.fixed_slope_taus.split(",") if x]
    keys = ["eq6", "ls4"] + [f"q{tau:g}" for tau in taus] + [f"q{tau:g}fixed" for tau in fixed_taus]
    all_rows = []
    for fp in args.floorplans.split(","):
        for s in parse_seeds(args.seeds):
            path = os.path.join(args.dir, f"{fp}_{s}.h5")
            for j, row in enumerate(ap_fits(path, taus, fixed_taus, args.true_positions)):
                row.update(floorplan=fp, seed=s, ap=j)
                all_rows.append(row)
            print(f"{fp} seed {s} done", file=sys.stderr, flush=True)
    fitted = [r for r in all_rows if "eq6_err_m" in r]
    print(f"seeds {args.seeds}: {len(fitted)} APs fitted of {len(all_rows)}")
    print("| fit | AP median (m) | AP mean (m) | AP p90 (m) | median alpha (ns/m) |")
    print("|---|---|---|---|---|")
    for k in keys:
        e = np.array([r[k + "_err_m"] for r in fitted])
        a = [r[k + "_alpha"] for r in fitted if k + "_alpha" in r and not k.endswith("fixed")]
        alpha = f"{np.median(a):.2f}" if a else f"{TWO_OVER_C_NS_PER_M:.2f} (fixed)"
        print(f"| {k} | {np.median(e):.2f} | {e.mean():.2f} | {np.quantile(e, 0.9):.2f} | {alpha} |")
    if args.csv:
        cols = ["floorplan", "seed", "ap", "n"] + [k + "_err_m" for k in keys] + [k + "_alpha" for k in keys[1:] if not k.endswith("fixed")]
        with open(args.csv, "w") as f:
            f.write(",".join(cols) + "\n")
            for r in fitted:
                f.write(",".join(str(r.get(c, "")) for c in cols) + "\n")


if __name__ == "__main__":
    main()
