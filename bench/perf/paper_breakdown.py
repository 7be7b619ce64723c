#!/usr/bin/python3
"""Where `peeploc paper`'s instructions go, per estimator (issue 20,
docs/benchmarks.md "The paper's estimators: the instruction breakdown").

The machine is shared and loaded, so CPU seconds move with the load; callgrind's
instruction counts do not. This counts ONE run per floorplan (`paper -n 1 -f F`)
and extrapolates to the target command's seeds:

  paper_breakdown.py run PEEPLOC OUTDIR [--floorplans A,B,C,D1,D2]
      Runs callgrind on `PEEPLOC paper -q -j 1 -n 1 -f F -e ALL` (the nine
      estimators of the issue's target command) and on the same with
      `-e fingerprint_rf` alone (XGBoost's boosted regressors and its forest share
      one function, XgbFitPredict; the second run tells them apart). Writes
      OUTDIR/F_all.out and OUTDIR/F_rf.out. About 2-4 minutes per floorplan.
  paper_breakdown.py report OUTDIR [--floorplans ...] [--seeds 10]
      Prints per floorplan and extrapolated the inclusive instructions (Ir) of:
      fingerprint_xgb, fingerprint_rf, fingerprint_knn (with the fingerprint
      matrices every fingerprint estimator builds), rss_ranging's map, the other
      ranging estimators (peeploc, naive, the oracles, ftm_openlocate), the
      simulation, the CRLB (per run; its Fisher table is computed once per
      process and noise, counted with the one-offs), and the rest of the run
      (scoring). One-offs (start-up, the Fisher table, printing) are counted once.

Counts are inclusive (callees, libm and libxgboost included): this is where the
process's time goes, not the project's own-code count of the perf CI tier.
"""
import argparse
import os
import re
import subprocess
import sys

ESTIMATORS = ("peeploc,naive,oracle_naive,oracle_slope,fingerprint_knn,fingerprint_xgb,"
              "fingerprint_rf,ftm_openlocate,rss_ranging")

# Demangled names as callgrind_annotate prints them (the part before "(").
FUNCTIONS = {
    "run": "peeploc::eval::RunScenario",
    "simulate": "peeploc::sim::Simulate",
    "crlb": "peeploc::eval::ComputeCrlb",
    "fisher_table": "peeploc::eval::(anonymous namespace)::FisherTable",
    "xgboost": "peeploc::baselines::XgbFitPredict",
    "fingerprint": "peeploc::baselines::(anonymous namespace)::FingerprintEstimator::Run",
    "staged": "peeploc::est::(anonymous namespace)::StagedEstimator::Run",
    "rss_builder": "peeploc::baselines::(anonymous namespace)::RssBuilder::Build",
}

ROWS = [
    ("fingerprint_xgb", "XGBoost regressors x, y (exact, DumbLoc's settings)"),
    ("fingerprint_rf", "XGBoost random forest x, y"),
    ("fingerprint_knn", "kNN and the fingerprint matrices of all three"),
    ("rss_ranging", "rss_ranging's map (path-loss grid search)"),
    ("ranging", "peeploc, naive, oracles, ftm_openlocate"),
    ("simulation", "sim::Simulate (crowd, test points, survey)"),
    ("crlb", "the CRLB per run (without the Fisher table)"),
    ("rest", "the rest of the run (scoring)"),
]

_LINE = re.compile(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(?:\*\s+)?\S*?:(.*)$")


class FormatError(Exception):
    pass


def inclusive_ir(annotate_text, source="callgrind_annotate output"):
    """{function: inclusive Ir} for FUNCTIONS, plus 'total' (PROGRAM TOTALS), from
    `callgrind_annotate --inclusive=yes --threshold=100` text. A function that is
    absent costs 0 (e.g. no rss_ranging in a fingerprint_rf-only run)."""
    found = {}
    total = None
    for number, line in enumerate(annotate_text.splitlines(), 1):
        if "PROGRAM TOTALS" in line:
            try:
                total = int(line.split()[0].replace(",", ""))
            except ValueError as e:
                raise FormatError(f"{source}:{number}: PROGRAM TOTALS without a count") from e
            continue
        m = _LINE.match(line)
        if not m:
            continue
        name = _strip_args(m.group(2))
        for key, wanted in FUNCTIONS.items():
            if name == wanted and key not in found:
                found[key] = int(m.group(1).replace(",", ""))
    if total is None:
        raise FormatError(f"{source}: no PROGRAM TOTALS line (not callgrind_annotate output?)")
    result = {key: found.get(key, 0) for key in FUNCTIONS}
    result["total"] = total
    return result


def _strip_args(name):
    """The function's name before its argument list ("(anonymous namespace)"
    is part of the name, not an argument list)."""
    masked = name.replace("(anonymous namespace)", "\0")
    return masked.split("(")[0].replace("\0", "(anonymous namespace)")


def breakdown(all_ir, rf_ir):
    """Per-run rows (ROWS keys) and 'one_off' (once per process) from the
    all-estimator run's and the forest-only run's inclusive counts."""
    rf = rf_ir["xgboost"]
    rows = {
        "fingerprint_xgb": all_ir["xgboost"] - rf,
        "fingerprint_rf": rf,
        "fingerprint_knn": all_ir["fingerprint"] - all_ir["xgboost"],
        "rss_ranging": all_ir["rss_builder"],
        "ranging": all_ir["staged"] - all_ir["rss_builder"],
        "simulation": all_ir["simulate"],
        "crlb": all_ir["crlb"] - all_ir["fisher_table"],
    }
    per_run = all_ir["run"] - all_ir["fisher_table"]
    rows["rest"] = per_run - sum(rows.values())
    for key, value in rows.items():
        if value < 0:
            raise FormatError(f"row {key} is negative ({value}): the two runs do not match")
    rows["per_run"] = per_run
    rows["one_off"] = all_ir["total"] - per_run
    return rows


def report(per_floorplan, seeds):
    """The table (text) of per-floorplan rows and the extrapolation to `seeds`
    seeds per floorplan (one-offs counted once: the largest floorplan's)."""
    names = list(per_floorplan)
    out = []
    header = f"{'row':<18}" + "".join(f"{n:>10}" for n in names) + f"{'x' + str(seeds) + ' seeds':>14}{'share':>8}"
    out.append("inclusive instructions per run, in millions (callgrind Ir)")
    out.append(header)
    extrapolated = {}
    for key, _ in ROWS + [("per_run", ""), ("one_off", "")]:
        if key == "one_off":
            extrapolated[key] = max(per_floorplan[n][key] for n in names)
        else:
            extrapolated[key] = seeds * sum(per_floorplan[n][key] for n in names)
    grand = extrapolated["per_run"] + extrapolated["one_off"]
    for key, label in ROWS + [("per_run", "one run, all rows"), ("one_off", "once per process")]:
        cells = "".join(f"{per_floorplan[n][key] / 1e6:>10.0f}" for n in names)
        out.append(f"{key:<18}{cells}{extrapolated[key] / 1e6:>14.0f}{100.0 * extrapolated[key] / grand:>7.1f}%")
    out.append(f"{'total':<18}{'':>{10 * len(names)}}{grand / 1e6:>14.0f}{100.0:>7.1f}%")
    for key, label in ROWS:
        out.append(f"  {key}: {label}")
    return "\n".join(out) + "\n"


def annotate(path):
    try:
        return subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", path],
                              check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise FormatError(f"{path}: callgrind_annotate failed: {e}") from e


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run")
    run.add_argument("peeploc")
    run.add_argument("outdir")
    run.add_argument("--floorplans", default="A,B,C,D1,D2")
    rep = sub.add_parser("report")
    rep.add_argument("outdir")
    rep.add_argument("--floorplans", default="A,B,C,D1,D2")
    rep.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args(argv)
    floorplans = args.floorplans.split(",")
    if args.command == "run":
        os.makedirs(args.outdir, exist_ok=True)
        for f in floorplans:
            for tag, estimators in (("all", ESTIMATORS), ("rf", "fingerprint_rf")):
                out = os.path.join(args.outdir, f"{f}_{tag}.out")
                cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", args.peeploc,
                       "paper", "-q", "-j", "1", "-n", "1", "-f", f, "-e", estimators]
                print(" ".join(cmd), file=sys.stderr)
                with open(out + ".log", "w") as log:
                    if subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=log,
                                      env=dict(os.environ, OMP_NUM_THREADS="1")).returncode != 0:
                        print(f"paper_breakdown: {' '.join(cmd)} failed (log: {out}.log)", file=sys.stderr)
                        return 1
        return 0
    try:
        per = {}
        for f in floorplans:
            files = [os.path.join(args.outdir, f"{f}_{tag}.out") for tag in ("all", "rf")]
            per[f] = breakdown(*(inclusive_ir(annotate(p), p) for p in files))
    except FormatError as e:
        print(f"paper_breakdown: {e}", file=sys.stderr)
        return 1
    sys.stdout.write(report(per, args.seeds))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
