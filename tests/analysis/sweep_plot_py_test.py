#!/usr/bin/python3
"""Test of analysis/python/peeploc_sweep_plot.py and peeploc_data.py (ctest:
analysis_python_sweep_plot).

    /usr/bin/python3 tests/analysis/sweep_plot_py_test.py <analysis/python dir> <work dir> [peeploc]

Builds synthetic sweep.h5 files with h5py in the layout of docs/sweeps.md (a grid over
crowd.walks x materials.drywall.multipath_excess x estimators.peeploc.loss, 3 replicates)
whose per-run medians are known, and checks: plotting walks alone, which silently pooled
the other keys as replicates before, now fails naming them; --hue/--facet plots write a
figure and print means with Student-t 95% intervals equal to scipy's (not clipped at 0);
--average-over pools explicitly; a key that varies only together with x is not pooled;
unknown --stat and --x list the valid values; peeploc_data reads /errors of a
--keep-errors sweep; the worked example of docs/notebooks.md runs. With the path of a
peeploc binary it also runs a small real sweep with --keep-errors and checks /errors
against /runs.
"""

import itertools
import math
import os
import re
import subprocess
import sys

import h5py
import numpy as np
from scipy import stats as sstats

FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL: " + message)


def strings(group, name, values):
    group.create_dataset(name, data=[str(v) for v in values], dtype=h5py.string_dtype())


def true_median(walks, excess, loss, replicate):
    """The synthetic per-run client median: falls with walks, grows with NLOS, huber a bit
    better, plus a replicate term with a known spread."""
    return 6.0 / math.sqrt(walks) + 20.0 * excess - (0.3 if loss == "huber" else 0.0) + \
        [-1.2, 0.3, 1.5][replicate]


def make_sweep(path, grid, replicates=3, estimators=("peeploc", "naive", "oracle_naive"),
               keep_errors=False):
    """grid: list of (key, values, numeric). Runs in the documented order (first key slowest)."""
    keys = [k for k, _, _ in grid]
    points = list(itertools.product(*[v for _, v, _ in grid]))
    with h5py.File(path, "w") as f:
        f.attrs["schema"] = "peeploc-sweep/1"
        f.attrs["name"] = "synthetic"
        f.attrs["replicates"] = np.int64(replicates)
        f.attrs["estimators"] = ",".join(estimators)
        strings(f.require_group("params"), "name", keys)
        f["params"].create_dataset("numeric", data=np.array([n for _, _, n in grid], np.uint8))
        pts = f.create_group("points")
        pts.create_dataset("point", data=np.arange(len(points), dtype=np.int64))
        strings(pts, "scenario", ["name: synthetic\n"] * len(points))
        for i, k in enumerate(keys):
            strings(pts, k, [p[i] for p in points])
        rows = {c: [] for c in ["run", "point", "replicate", "seed", "estimator"] + keys +
                ["client_count", "client_median_m", "client_mean_m", "ap_count", "ap_median_m"]}
        errors = {"run": [], "estimator": [], "block": [], "error_m": []}
        for p, values in enumerate(points):
            v = dict(zip(keys, values))
            for r in range(replicates):
                run = p * replicates + r
                for e in estimators:
                    m = true_median(float(v.get("crowd.walks", 10)),
                                    float(v.get("materials.drywall.multipath_excess", 0.08)),
                                    v.get("estimators.peeploc.loss", "squared"), r)
                    m += {"peeploc": 0.0, "naive": 0.5}.get(e, 2.0)
                    rows["run"].append(run)
                    rows["point"].append(p)
                    rows["replicate"].append(r)
                    rows["seed"].append(1000 + run)
                    rows["estimator"].append(e)
                    for k, (_, _, numeric) in zip(keys, grid):
                        rows[k].append(float(v[k]) if numeric else str(v[k]))
                    rows["client_count"].append(5)
                    rows["client_median_m"].append(m)
                    rows["client_mean_m"].append(m + 0.2)
                    mapping = not e.startswith("oracle")
                    rows["ap_count"].append(4 if mapping else 0)
                    rows["ap_median_m"].append(m + 1.0 if mapping else math.nan)
                    for i in range(5):
                        errors["run"].append(run)
                        errors["estimator"].append(e)
                        errors["block"].append("client")
                        errors["error_m"].append(m + (i - 2) * 0.1)
        g = f.create_group("runs")
        for c, values in rows.items():
            if values and isinstance(values[0], str):
                strings(g, c, values)
            else:
                g.create_dataset(c, data=np.asarray(values))
        if keep_errors:
            eg = f.create_group("errors")
            for c, values in errors.items():
                if isinstance(values[0], str):
                    strings(eg, c, values)
                else:
                    eg.create_dataset(c, data=np.asarray(values, dtype=np.float64 if c == "error_m"
                                                         else np.int64))
    return points


def plot(script, sweep, *args):
    return subprocess.run([sys.executable, script, sweep] + list(args), capture_output=True, text=True)


def table_rows(stdout):
    lines = [l for l in stdout.splitlines() if l and not l.startswith("#")]
    header = lines[0].split("\t")
    return [dict(zip(header, l.split("\t"))) for l in lines[1:]]


def ci(values):
    v = np.asarray(values, dtype=float)
    half = sstats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size)
    return v.mean(), v.mean() - half, v.mean() + half


WALKS = ("crowd.walks", ["4", "20"], True)
NLOS = ("materials.drywall.multipath_excess", ["0.04", "0.16"], True)
LOSS = ("estimators.peeploc.loss", ["squared", "huber"], False)


def main():
    python_dir, work = sys.argv[1], sys.argv[2]
    peeploc = sys.argv[3] if len(sys.argv) > 3 else None
    os.makedirs(work, exist_ok=True)
    script = os.path.join(python_dir, "peeploc_sweep_plot.py")

    # walks x NLOS: the case the issue found silently pooled (n = 2 x replicates per point).
    two = os.path.join(work, "walks_nlos.h5")
    make_sweep(two, [WALKS, NLOS])
    proc = plot(script, two, "-o", os.path.join(work, "pooled.png"))
    expected = ("peeploc_sweep_plot: %s: the swept key(s) materials.drywall.multipath_excess "
                "would be pooled as replicates (--x crowd.walks); show them with --hue or "
                "--facet, or pool them explicitly with --average-over KEY. Values: "
                "materials.drywall.multipath_excess (0.04, 0.16)" % two)
    check(proc.returncode == 2 and proc.stderr.strip() == expected,
          "silently pooled plot: exit %d, stderr %r" % (proc.returncode, proc.stderr))
    check(not os.path.exists(os.path.join(work, "pooled.png")), "a figure was written anyway")

    # --hue: each combination separately, mean and Student-t CI over the 3 replicates.
    out = os.path.join(work, "hue.png")
    proc = plot(script, two, "-o", out, "--x", "crowd.walks", "--hue",
                "materials.drywall.multipath_excess")
    check(proc.returncode == 0, "hue plot exit %d: %s" % (proc.returncode, proc.stderr))
    check(os.path.isfile(out) and open(out, "rb").read(4) == b"\x89PNG", "hue plot: no PNG")
    rows = table_rows(proc.stdout) if proc.returncode == 0 else []
    check(len(rows) == 2 * 2 * 3 + 2 * 2 * 2, "hue plot: %d table rows" % len(rows))
    for r in rows:
        if r["block"] != "client":
            continue
        w, x = float(r["crowd.walks"]), float(r["materials.drywall.multipath_excess"])
        offset = {"peeploc": 0.0, "naive": 0.5}.get(r["estimator"], 2.0)
        mean, lo, hi = ci([true_median(w, x, "squared", k) + offset for k in range(3)])
        check(r["n"] == "3" and r["mean"] == "%.3f" % mean and r["ci95_lo"] == "%.3f" % lo and
              r["ci95_hi"] == "%.3f" % hi, "hue row %s, expected %.3f [%.3f, %.3f] n=3"
              % (r, mean, lo, hi))
    # The interval is not clipped at 0: at 20 walks, NLOS 0.04, lo < 0 for peeploc.
    low = [r for r in rows if r["block"] == "client" and r["estimator"] == "peeploc" and
           r["crowd.walks"] == "20" and r["materials.drywall.multipath_excess"] == "0.04"]
    check(low and float(low[0]["ci95_lo"]) < 0, "CI clipped or missing: %s" % low)
    check("95% CI" in proc.stdout.splitlines()[0], "table title: %r" % proc.stdout[:100])

    # --average-over: explicit pooling, n = 2 values x 3 replicates.
    proc = plot(script, two, "-o", os.path.join(work, "avg.svg"), "--x", "crowd.walks",
                "--average-over", "materials.drywall.multipath_excess", "--block", "client")
    check(proc.returncode == 0, "average-over exit %d: %s" % (proc.returncode, proc.stderr))
    rows = table_rows(proc.stdout) if proc.returncode == 0 else []
    pe = [r for r in rows if r["estimator"] == "peeploc" and r["crowd.walks"] == "4"]
    mean, lo, hi = ci([true_median(4, x, "squared", k) for x in (0.04, 0.16) for k in range(3)])
    check(pe and pe[0]["n"] == "6" and pe[0]["mean"] == "%.3f" % mean and
          pe[0]["ci95_lo"] == "%.3f" % lo, "average-over row %s" % pe)
    check("replicates x materials.drywall.multipath_excess" in proc.stdout,
          "average-over not named in the title")
    check(os.path.isfile(os.path.join(work, "avg.svg")), "no SVG")

    # The done-when sweep: walks x NLOS x estimators.peeploc.loss, 3 replicates.
    three = os.path.join(work, "three.h5")
    make_sweep(three, [WALKS, NLOS, LOSS], estimators=("peeploc",))
    proc = plot(script, three, "-o", os.path.join(work, "three_pooled.png"), "--x", "crowd.walks")
    check(proc.returncode == 2 and "materials.drywall.multipath_excess, estimators.peeploc.loss "
          "would be pooled" in proc.stderr, "three keys without hue/facet: %r" % proc.stderr)
    proc = plot(script, three, "-o", os.path.join(work, "three_hue.png"), "--x", "crowd.walks",
                "--hue", "materials.drywall.multipath_excess")
    check(proc.returncode == 2 and "estimators.peeploc.loss would be pooled" in proc.stderr and
          "(squared, huber)" in proc.stderr, "facet key missing: %r" % proc.stderr)
    out = os.path.join(work, "three.pdf")
    proc = plot(script, three, "-o", out, "--x", "crowd.walks", "--hue",
                "materials.drywall.multipath_excess", "--facet", "estimators.peeploc.loss",
                "--csv", os.path.join(work, "three.csv"))
    check(proc.returncode == 0, "hue+facet exit %d: %s" % (proc.returncode, proc.stderr))
    check(os.path.isfile(out) and open(out, "rb").read(5) == b"%PDF-", "hue+facet: no PDF")
    rows = table_rows(proc.stdout) if proc.returncode == 0 else []
    combos = {(r["block"], r["estimators.peeploc.loss"], r["materials.drywall.multipath_excess"],
               r["crowd.walks"]) for r in rows}
    check(len(rows) == 2 * 8 and len(combos) == 16, "hue+facet rows: %d, combinations %d"
          % (len(rows), len(combos)))
    hub = [r for r in rows if r["block"] == "client" and r["estimators.peeploc.loss"] == "huber"
           and r["crowd.walks"] == "4" and r["materials.drywall.multipath_excess"] == "0.16"]
    mean = np.mean([true_median(4, 0.16, "huber", k) for k in range(3)])
    check(hub and hub[0]["mean"] == "%.3f" % mean, "huber facet row %s, expected %.3f" % (hub, mean))
    check(os.path.isfile(os.path.join(work, "three.csv")) and
          open(os.path.join(work, "three.csv")).read().count("\n") == 1 + 16, "--csv rows")

    # A key that changes only together with x (a cap raised with the NLOS value) is not
    # pooled: within each x value it has one value.
    cap = os.path.join(work, "cap.h5")
    make_sweep(cap, [("materials.drywall.multipath_excess", ["0", "0.08", "0.32"], True)])
    with h5py.File(cap, "a") as f:
        names = [str(v) for v in f["params/name"].asstr()[()]] + ["radio.nlos.multipath_cap"]
        del f["params/name"], f["params/numeric"]
        strings(f["params"], "name", names)
        f["params"].create_dataset("numeric", data=np.array([1, 1], np.uint8))
        excess = f["runs/materials.drywall.multipath_excess"][()]
        f["runs"].create_dataset("radio.nlos.multipath_cap", data=np.where(excess > 0.1, 2.0, 1.0))
        strings(f["points"], "radio.nlos.multipath_cap", ["1", "1", "2"])
    proc = plot(script, cap, "-o", os.path.join(work, "cap.png"))
    check(proc.returncode == 0, "a key tied to x was treated as pooled: %s" % proc.stderr)

    # Bad options: exact messages.
    proc = plot(script, two, "-o", os.path.join(work, "x.png"), "--stat", "medain_m",
                "--hue", "materials.drywall.multipath_excess")
    check(proc.returncode == 2 and proc.stderr.strip() ==
          "peeploc_sweep_plot: --stat medain_m: unknown statistic; valid: count, mean_m, median_m",
          "unknown stat: %r" % proc.stderr)
    proc = plot(script, two, "-o", os.path.join(work, "x.png"), "--x", "crowd.walkz")
    check(proc.returncode == 2 and proc.stderr.strip() ==
          "peeploc_sweep_plot: --x crowd.walkz: not a swept key; swept: crowd.walks, "
          "materials.drywall.multipath_excess (or `estimator`)", "unknown x: %r" % proc.stderr)
    proc = plot(script, two, "-o", os.path.join(work, "x.png"), "--x", "crowd.walks", "--hue",
                "crowd.walks")
    check(proc.returncode == 2 and "crowd.walks: given to more than one of" in proc.stderr,
          "same key twice: %r" % proc.stderr)
    check(not os.path.exists(os.path.join(work, "x.png")), "a figure was written on bad options")

    # peeploc_data: runs, and per-point errors kept by --keep-errors.
    sys.path.insert(0, python_dir)
    import peeploc_data
    kept = os.path.join(work, "kept.h5")
    make_sweep(kept, [WALKS], keep_errors=True)
    runs = peeploc_data.sweep_runs(kept)
    check(runs.shape[0] == 2 * 3 * 3 and list(runs.columns[:6]) ==
          ["run", "point", "replicate", "seed", "estimator", "crowd.walks"],
          "sweep_runs columns %s" % list(runs.columns[:6]))
    check(runs.attrs["params"] == ["crowd.walks"] and runs.attrs["replicates"] == 3, "attrs")
    errs = peeploc_data.sweep_errors(kept)
    check(errs.shape[0] == 2 * 3 * 3 * 5, "sweep_errors rows %d" % errs.shape[0])
    med = errs.groupby(["run", "estimator"]).error_m.median()
    byrun = runs.set_index(["run", "estimator"]).client_median_m
    check(np.allclose(med.sort_index().to_numpy(), byrun.sort_index().to_numpy()),
          "per-point errors do not give the runs' medians")
    check(set(errs["crowd.walks"]) == {4.0, 20.0}, "key paths not joined")
    try:
        peeploc_data.sweep_errors(two)
        check(False, "sweep_errors on a sweep without /errors did not raise")
    except ValueError as exc:
        check("without --keep-errors" in str(exc), "message: %s" % exc)

    # The worked example of docs/notebooks.md, on a synthetic results file.
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__))))
    import report_py_test
    nb_dir = os.path.join(work, "notebook")
    os.makedirs(nb_dir, exist_ok=True)
    report_py_test.make_results(os.path.join(nb_dir, "results.h5"), 4, True)
    with h5py.File(os.path.join(nb_dir, "results.h5"), "a") as f:
        for name in ("peeploc", "naive"):
            f["estimators/%s/aps" % name].create_dataset("samples", data=np.array(
                [400, 900, 1500, 2500, 3000], np.int32))
    doc = os.path.join(python_dir, "..", "..", "docs", "notebooks.md")
    blocks = re.findall(r"```python\n(.*?)```", open(doc, encoding="utf-8").read(), re.S)
    check(len(blocks) >= 1, "no python block in docs/notebooks.md")
    if blocks:
        env = dict(os.environ, PYTHONPATH=os.path.abspath(python_dir))
        proc = subprocess.run([sys.executable, "-c", blocks[0]], cwd=nb_dir, capture_output=True,
                              text=True, env=env)
        check(proc.returncode == 0 and "Spearman rank correlation" in proc.stdout,
              "docs/notebooks.md example failed: %s" % proc.stderr[-2000:])

    if peeploc:
        real_sweep(peeploc, python_dir, work, script)

    print("sweep_plot_py_test: %s" % ("FAILED (%d checks)" % len(FAILURES) if FAILURES else "OK"))
    return 1 if FAILURES else 0


def real_sweep(peeploc, python_dir, work, script):
    """A 2 x 2 x 2-replicate sweep of the minimal example with --keep-errors: /errors holds
    every point of every run, and its per-run medians are the runs' client_median_m."""
    import peeploc_data
    base = os.path.join(python_dir, "..", "..", "scenarios", "examples", "minimal.yaml")
    spec = os.path.join(work, "real.yaml")
    with open(spec, "w", encoding="utf-8") as f:
        f.write("name: real\nbase: %s\nreplicates: 2\nestimators: [peeploc, oracle_naive]\n"
                "grid:\n  crowd.walks: [3, 6]\n  materials.drywall.multipath_excess: [0.04, 0.16]\n"
                % os.path.abspath(base))
    out = os.path.join(work, "real.h5")
    proc = subprocess.run([peeploc, "sweep", spec, "-o", out, "--quiet", "--keep-errors"],
                          capture_output=True, text=True)
    check(proc.returncode == 0, "peeploc sweep --keep-errors: %s" % proc.stderr)
    if proc.returncode != 0:
        return
    runs = peeploc_data.sweep_runs(out)
    errs = peeploc_data.sweep_errors(out)
    for block in ("client", "ap"):
        e = errs[errs.block == block]
        for (run, est), g in e.groupby(["run", "estimator"]):
            r = runs[(runs.run == run) & (runs.estimator == est)].iloc[0]
            ok = g.error_m.dropna()
            check(ok.size == r["%s_count" % block], "%s run %d %s: %d errors, count %d"
                  % (block, run, est, ok.size, r["%s_count" % block]))
            if ok.size:
                check(abs(float(np.median(ok)) - r["%s_median_m" % block]) < 1e-12,
                      "%s run %d %s: median of kept errors %r != %r"
                      % (block, run, est, float(np.median(ok)), r["%s_median_m" % block]))
    check(set(errs.block) == {"client", "ap"}, "blocks kept: %s" % set(errs.block))
    # Every point's resolved estimator parameters (/point_estimators, /point_params).
    params = peeploc_data.sweep_estimator_params(out)
    for point in range(4):
        of = params[params.point == point]
        check(set(of.label) == {"peeploc", "oracle_naive"}, "point %d labels: %s" % (point, set(of.label)))
        loss = of[(of.label == "peeploc") & (of.param == "loss")].value.tolist()
        check(loss == ["squared"], "point %d peeploc loss (the default, filled in): %s" % (point, loss))
    proc = plot(script, out, "-o", os.path.join(work, "real.png"))
    check(proc.returncode == 2 and "would be pooled" in proc.stderr, "real sweep pooled silently")
    # Without --keep-errors the file has no /errors (and is otherwise unchanged).
    out2 = os.path.join(work, "real_plain.h5")
    subprocess.run([peeploc, "sweep", spec, "-o", out2, "--quiet"], check=True)
    with h5py.File(out2, "r") as f:
        check("errors" not in f, "/errors written without --keep-errors")


if __name__ == "__main__":
    sys.exit(main())
