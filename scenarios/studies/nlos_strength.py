#!/usr/bin/python3
"""NLOS-strength sweep: peeploc (Eq. 6 + 7 + 8) against peeploc_nlos (issue 15).

Runs `peeploc paper -e peeploc,peeploc_nlos` on the paper floorplans with each
study's overrides (the same resolution as run_study.py: every `set` key applied
to every scenarios/paper/*.yaml) for the studies of the multipath-excess sweep
(materials.*.multipath_excess x 0, 0.5, 1, 2, 3), prints a Markdown table of
the pooled AP median and client mean/median per estimator and, with --figure,
draws both errors against the scale (matplotlib, PNG).

  /usr/bin/python3 scenarios/studies/nlos_strength.py --peeploc build/app/peeploc \
      [--seeds 10] [--json-dir DIR] [--figure nlos_strength.png]

The Cramer-Rao bound of issue 15 is not drawn here (another change adds it).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from run_study import fmt, write_resolved  # noqa: E402

SWEEP = [(0.0, "nlos_multipath_x0.yaml"), (0.5, "nlos_multipath_x0p5.yaml"),
         (1.0, "baseline.yaml"), (2.0, "nlos_multipath_x2.yaml"), (3.0, "nlos_multipath_x3.yaml")]
NAMES = ["peeploc", "peeploc_nlos"]


def run(peeploc, study_path, seeds):
    with open(study_path) as f:
        study = yaml.safe_load(f)
    with tempfile.TemporaryDirectory(prefix="peeploc-nlos-") as tmp:
        write_resolved(study, tmp)
        out = subprocess.run([peeploc, "paper", "--scenarios", tmp, "--json", "-q", "--seeds",
                              str(seeds), "-e", ",".join(NAMES)], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{study_path}: peeploc paper failed ({out.returncode}):\n{out.stderr}")
    return study["name"], out.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--peeploc", default="build/app/peeploc")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--json-dir", default="")
    ap.add_argument("--figure", default="")
    args = ap.parse_args()
    print("| multipath_excess x | " +
          " | ".join(f"{n} AP median | {n} client mean / median" for n in NAMES) + " |")
    print("|---|" + "---|---|" * len(NAMES))
    rows = []
    for scale, file in SWEEP:
        name, text = run(args.peeploc, os.path.join(HERE, file), args.seeds)
        if args.json_dir:
            os.makedirs(args.json_dir, exist_ok=True)
            with open(os.path.join(args.json_dir, name + ".json"), "w") as f:
                f.write(text)
        est = json.loads(text)["pooled"]["estimators"]
        row = {"scale": scale}
        cells = []
        for n in NAMES:
            a, c = est[n]["ap"], est[n]["client"]
            row[n] = (a["median_m"], c["mean_m"])
            cells.append(f'{fmt(a["median_m"])} | {fmt(c["mean_m"])} / {fmt(c["median_m"])}')
        rows.append(row)
        print(f"| {scale:g} | " + " | ".join(cells) + " |", flush=True)
    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
        xs = [r["scale"] for r in rows]
        for k, (ax, what) in enumerate(zip(axes, ["AP median error (m)", "client mean error (m)"])):
            for n in NAMES:
                ax.plot(xs, [r[n][k] for r in rows], marker="o", label=n)
            ax.set_xlabel("materials.*.multipath_excess scale")
            ax.set_ylabel(what)
            ax.grid(alpha=0.3)
        axes[0].legend()
        fig.tight_layout()
        fig.savefig(args.figure, dpi=120)


if __name__ == "__main__":
    main()
