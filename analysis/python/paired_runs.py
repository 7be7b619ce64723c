#!/usr/bin/python3
"""Paired per-run comparison of two estimators from `peeploc paper --json`.

Points of one run share a map, so they are not independent; the unit of the
comparison is the run (floorplan x seed). For each run the difference of the
client mean errors (BASE - OTHER, metres; > 0: OTHER is better) is taken from
the document's per-seed means (floorplans.<F>.estimators.<E>.client.seed_means_m),
and a 95% confidence interval of the mean difference is computed by Student t
over the runs and by a percentile bootstrap over runs (10000 resamples, seed 1).

usage: peeploc paper -e peeploc,peeploc_nlos --json > paper.json
       analysis/python/paired_runs.py paper.json [BASE [OTHER]] [--block client|ap]
"""
import json
import sys

import numpy as np
from scipy import stats


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    block = "client"
    if "--block" in argv:
        block = argv[argv.index("--block") + 1]
        args = [a for a in args if a != block]
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    path = args[0]
    base = args[1] if len(args) > 1 else "peeploc"
    other = args[2] if len(args) > 2 else "peeploc_nlos"
    with open(path) as f:
        doc = json.load(f)
    diffs = []
    for name, fp in doc["floorplans"].items():
        try:
            a = fp["estimators"][base][block]["seed_means_m"]
            b = fp["estimators"][other][block]["seed_means_m"]
        except KeyError as e:
            print(f"{path}: floorplan {name}: no {block}.seed_means_m for {e}", file=sys.stderr)
            return 1
        if len(a) != len(b):
            print(f"{path}: floorplan {name}: {len(a)} vs {len(b)} seeds", file=sys.stderr)
            return 1
        diffs += [x - y for x, y in zip(a, b) if x is not None and y is not None]
    d = np.asarray(diffs, dtype=float)
    n = d.size
    if n < 2:
        print(f"{path}: {n} paired runs, need >= 2", file=sys.stderr)
        return 1
    mean = d.mean()
    se = d.std(ddof=1) / np.sqrt(n)
    t = stats.t.ppf(0.975, n - 1)
    rng = np.random.default_rng(1)
    boot = rng.choice(d, size=(10000, n), replace=True).mean(axis=1)
    lo_b, hi_b = np.percentile(boot, [2.5, 97.5])
    print(f"{block} mean error, {base} - {other}, over {n} runs (floorplan x seed):")
    print(f"  mean difference {mean:.3f} m, runs where {other} is better: {(d > 0).sum()}/{n}")
    print(f"  95% CI Student t: [{mean - t * se:.3f}, {mean + t * se:.3f}] m")
    print(f"  95% CI bootstrap: [{lo_b:.3f}, {hi_b:.3f}] m")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
