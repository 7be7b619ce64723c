#!/usr/bin/python3
"""Runs `peeploc paper` on the paper floorplans with a study's overrides.

A study file (scenarios/studies/<name>.yaml) holds `name`, `description` and
`set`, a mapping of scenario key paths (docs/scenarios.md) to values. Each key
is set in every scenarios/paper/*.yaml (nested mappings are created), the
resolved files go to a temporary directory, and `peeploc paper --scenarios DIR
--json` runs on them. Prints one Markdown table row per study (pooled
statistics) and, with --json-dir, keeps each study's peeploc-paper/1 JSON.

  /usr/bin/python3 scenarios/studies/run_study.py --peeploc build/app/peeploc \
      scenarios/studies/*.yaml
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = os.path.join(HERE, "..", "paper")


def apply(tree, path, value):
    node = tree
    parts = path.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            sys.exit(f"{path}: {p} is not a mapping in the base scenario")
    node[parts[-1]] = value


def write_resolved(study, tmp):
    """Every scenarios/paper/*.yaml with the study's `set` keys applied, into tmp."""
    for base in sorted(glob.glob(os.path.join(PAPER, "*.yaml"))):
        with open(base) as f:
            tree = yaml.safe_load(f)
        for key, value in (study.get("set") or {}).items():
            apply(tree, key, value)
        with open(os.path.join(tmp, os.path.basename(base)), "w") as f:
            yaml.safe_dump(tree, f, sort_keys=False)


def fmt(v):
    return "-" if v is None else f"{v:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("studies", nargs="+")
    ap.add_argument("--peeploc", default="build/app/peeploc")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--json-dir", default="")
    ap.add_argument("--estimators", default="",
                    help="comma-separated estimators passed to `peeploc paper -e` (default: paper's "
                         "own set); the table's columns follow them and the AP columns are the "
                         "first one's map")
    args = ap.parse_args()
    names = (args.estimators.split(",") if args.estimators
             else ["peeploc", "naive", "oracle_slope", "oracle_naive"])
    extra = ["-e", args.estimators] if args.estimators else []
    print("| study | AP median | AP mean | AP unresolved | " +
          " | ".join(f"{n} mean / median" for n in names) + " | discarded |")
    print("|---|---|---|---|" + "---|" * len(names) + "---|")
    for study_path in args.studies:
        with open(study_path) as f:
            study = yaml.safe_load(f)
        with tempfile.TemporaryDirectory(prefix="peeploc-study-") as tmp:
            write_resolved(study, tmp)
            out = subprocess.run([args.peeploc, "paper", "--scenarios", tmp, "--json", "-q",
                                  "--seeds", str(args.seeds)] + extra, capture_output=True, text=True)
            if out.returncode != 0:
                sys.exit(f"{study_path}: peeploc paper failed ({out.returncode}):\n{out.stderr}")
        doc = json.loads(out.stdout)
        if args.json_dir:
            os.makedirs(args.json_dir, exist_ok=True)
            with open(os.path.join(args.json_dir, study["name"] + ".json"), "w") as f:
                f.write(out.stdout)
        est = doc["pooled"]["estimators"]
        apb = est[names[0]].get("ap") or {}
        cells = [f'{fmt(est[n]["client"]["mean_m"])} / {fmt(est[n]["client"]["median_m"])}'
                 for n in names]
        print(f'| {study["name"]} | {fmt(apb.get("median_m"))} | {fmt(apb.get("mean_m"))} | '
              f'{apb.get("unresolved", "-")} | ' + " | ".join(cells) +
              f' | {est[names[0]]["client"]["discarded"]} |', flush=True)


if __name__ == "__main__":
    main()
