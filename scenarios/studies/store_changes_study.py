#!/usr/bin/python3
"""Change detection in the map store (docs/store.md "Change detection", issue 21).

For each seed, scenarios/store/ap_changes.yaml (40 walks, three AP changes) and
scenarios/store/ap_changes_none.yaml (the same world unchanged) are simulated,
their crowds fed to fresh SQLite stores as 10 daily batches of 4 walks
(`map update --walks`), with change detection and with --no-detect-changes, and
after every batch `locate --json` scores the test points (simulated in the
final state) against the stored map. Measured:

  * the share of the scenario's changes reported in the first or second batch
    after them (and whether the kind was right),
  * false alarms per tested AP-batch (a change reported on an AP that had not
    changed since its last report; tested = batches with a calibrated threshold),
  * the median client error per batch: changed world with / without detection,
    unchanged world.

    /usr/bin/python3 scenarios/studies/store_changes_study.py \\
        --cli build/app/peeploc --seeds 20 -o out/store_changes

Writes store_changes.csv (per seed and batch), store_changes_events.csv (per
seed and change: first changed batch, batch and kind reported, crowd samples of
the AP within 5 m of its new place in the first two changed batches),
store_changes_tests.csv (per seed, batch and AP: the change test's m_jb, z_jb
and threshold, for scenarios/studies/store_changes_rules.py),
store_changes_summary.txt and store_changes.png.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
from multiprocessing import Pool

import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BATCHES = 10
WALKS_PER_BATCH = 4
KINDS = {0: "moved", 1: "replaced", 2: "removed"}
NEAR_M = 5.0


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return r.stdout


def feed(cli, data, db, flags):
    """Updates after every batch: (update JSON, client median error)."""
    out = []
    for b in range(BATCHES):
        walks = "%d:%d" % (b * WALKS_PER_BATCH, (b + 1) * WALKS_PER_BATCH)
        upd = json.loads(run([cli, "map", "update", "--store", db, "--data", data, "--walks", walks,
                              "--json"] + flags))
        loc = json.loads(run([cli, "locate", "--store", db, "--data", data, "--json"]))
        # one estimator: the one serving the map (peeploc or --estimator's)
        (served,) = loc["estimators"].values()
        out.append((upd, served["client"]["median_m"]))
    return out


def one_seed(args):
    cli, seed, tmp, extra, skip_nodet, scenario, scenario_none = args
    d = os.path.join(tmp, "s%d" % seed)
    os.makedirs(d, exist_ok=True)
    changed = os.path.join(d, "changed.h5")
    none = os.path.join(d, "none.h5")
    run([cli, "simulate", scenario, "-o", changed, "--seed", str(seed)])
    run([cli, "simulate", scenario_none, "-o", none, "--seed", str(seed)])
    with h5py.File(changed, "r") as f:
        bssids = [b.decode() if isinstance(b, bytes) else b for b in f["/aps/bssid"][:]]
        ch = f["/truth/ap_changes"]
        truth = [(bssids[int(a)], int(w), KINDS[int(k)])
                 for a, w, k in zip(ch["ap"][:], ch["after_walk"][:], ch["kind"][:])]
        # How well the first two changed batches see each change: crowd
        # samples of the AP within NEAR_M of its new position (the /truth AP
        # table holds the final state).
        crowd = f["/crowd"]
        ap_col, walk = crowd["ap"][:], crowd["walk"][:]
        ex, ey = crowd["est_x_m"][:], crowd["est_y_m"][:]
        tx, ty = f["/truth/aps/x_m"][:], f["/truth/aps/y_m"][:]
        near = {}
        for a, w in zip(ch["ap"][:], ch["after_walk"][:]):
            first_walk = (int(w) // WALKS_PER_BATCH) * WALKS_PER_BATCH
            sel = (ap_col == a) & (walk >= first_walk) & (walk < first_walk + 2 * WALKS_PER_BATCH)
            dist_m = ((ex[sel] - tx[a]) ** 2 + (ey[sel] - ty[a]) ** 2) ** 0.5
            near[bssids[int(a)]] = int((dist_m < NEAR_M).sum())
    det = feed(cli, changed, os.path.join(d, "det.db"), extra)
    # (--no-detect-changes does not depend on the detector: --skip-no-detect
    # leaves it out, its column then repeats the detection run's first batches)
    nodet = (feed(cli, changed, os.path.join(d, "nodet.db"), extra + ["--no-detect-changes"])
             if not skip_nodet else det)
    ref = feed(cli, none, os.path.join(d, "none.db"), extra)
    return seed, truth, near, det, nodet, ref


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cli", default=os.path.join(ROOT, "build/app/peeploc"))
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--first-seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("-o", "--out", default="out/store_changes")
    p.add_argument("--estimator", default="peeploc",
                   help="map update --estimator: the map builder of the stores (peeploc, peeploc_nlos)")
    p.add_argument("--update-flag", action="append", default=[],
                   help="a further `map update` flag (repeatable), e.g. --update-flag=--change-false-alarm=0.005")
    p.add_argument("--skip-no-detect", action="store_true",
                   help="leave out the --no-detect-changes runs (a third of the time; its column "
                        "then copies the detection run)")
    p.add_argument("--scenario", default=os.path.join(ROOT, "scenarios/store/ap_changes.yaml"),
                   help="the changed world (its aps.changes are the changes counted)")
    p.add_argument("--scenario-none", default=os.path.join(ROOT, "scenarios/store/ap_changes_none.yaml"),
                   help="the same world unchanged (the reference client error)")
    a = p.parse_args()
    extra = ["--estimator", a.estimator] + a.update_flag
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory(dir="/dev/shm" if os.path.isdir("/dev/shm") else None) as tmp:
        with Pool(a.jobs) as pool:
            results = pool.map(one_seed, [(a.cli, s, tmp, extra, a.skip_no_detect, a.scenario, a.scenario_none) for s in
                                          range(a.first_seed, a.first_seed + a.seeds)])
    changes = reported = kind_right = 0
    tested = tested_run = false_alarms = 0
    rows = []
    events = []
    tests = []  # every AP-batch's change test (update JSON "tests"), for other decision rules
    for seed, truth, near, det, nodet, ref in results:
        # first batch (1-based) whose walks hear the change
        first = {bssid: w // WALKS_PER_BATCH + 1 for bssid, w, _ in truth}
        kind = {bssid: k for bssid, _, k in truth}
        seen = {}
        for upd, _ in det:
            b = upd["batch"]
            for t in upd.get("tests", []):
                tests.append({"seed": seed, "batch": b, "ap": t["ap"], "tested": int(t["tested"]),
                              "median_abs_ns": t["median_abs_ns"], "z": t["z"],
                              "threshold": upd["change_threshold"],
                              "batches_since_change": b - first[t["ap"]] if t["ap"] in first else "",
                              "reported_before": int(t["ap"] in seen)})
            for c in upd["changes"]:
                ap = c["ap"]
                if ap in first and ap not in seen and b >= first[ap]:
                    seen[ap] = (b, c["kind"])
                    if b - first[ap] < 2:
                        reported += 1
                        kind_right += c["kind"] == kind[ap]
                else:
                    false_alarms += 1
            if upd["change_threshold"] > 0:
                # AP-batches the test could run on: converged APs not in a
                # changed state awaiting their report
                awaiting = sum(1 for s in upd["aps"] if s["status"] == "converged"
                               and s["bssid"] in first and s["bssid"] not in seen
                               and b >= first[s["bssid"]])
                tested += sum(1 for s in upd["aps"] if s["status"] == "converged") - awaiting
                # AP-batches it did run on (the update's aps_tested: heard,
                # with kMinApHistory batches since the AP's last change), less
                # the awaiting ones (all counted as tested: a lower bound)
                tested_run += max(0, upd["aps_tested"] - awaiting)
        for bssid, w, k in truth:
            b, got = seen.get(bssid, (0, ""))
            events.append({"seed": seed, "ap": bssid, "after_walk": w, "kind": k,
                           "first_batch": first[bssid], "reported_batch": b, "reported_kind": got,
                           "within_2": int(b > 0 and b - first[bssid] < 2),
                           "samples_near_new_m": near[bssid]})
        changes += len(truth)
        for i in range(BATCHES):
            rows.append({"seed": seed, "batch": i + 1, "detect_m": det[i][1],
                         "no_detect_m": nodet[i][1], "unchanged_m": ref[i][1]})
    with open(os.path.join(a.out, "store_changes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "store_changes_events.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(events[0].keys()))
        w.writeheader()
        w.writerows(events)
    if tests:
        with open(os.path.join(a.out, "store_changes_tests.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(tests[0].keys()))
            w.writeheader()
            w.writerows(tests)
    mean = {}
    for key in ("detect_m", "no_detect_m", "unchanged_m"):
        mean[key] = [sum(r[key] for r in rows if r["batch"] == b) / a.seeds
                     for b in range(1, BATCHES + 1)]
    lines = ["%s, seeds %d-%d, changes %d, estimator %s %s" % (
                 os.path.relpath(a.scenario, ROOT), a.first_seed, a.first_seed + a.seeds - 1, changes,
                 a.estimator, " ".join(a.update_flag)),
             "reported within 2 batches: %d/%d = %.1f%% (kind right %d)" % (
                 reported, changes, 100.0 * reported / changes, kind_right),
             "false alarms: %d / %d converged AP-batches = %.2f%%" % (
                 false_alarms, tested, 100.0 * false_alarms / max(1, tested)),
             "false alarms: %d / %d AP-batches the test ran on (at least) = %.2f%% (at most)" % (
                 false_alarms, tested_run, 100.0 * false_alarms / max(1, tested_run)),
             ]
    # Per change (AP, kind): share reported within 2 batches, and the same
    # split by whether the first two changed batches had a sample within
    # NEAR_M of the AP's new place.
    for ap in sorted({e["ap"] for e in events}):
        es = [e for e in events if e["ap"] == ap]
        seen_near = [e for e in es if e["samples_near_new_m"] > 0]
        lines.append("  %s %-8s within 2 batches %2d/%2d; with samples < %.0f m of the new place: %d/%d" % (
            ap, es[0]["kind"], sum(e["within_2"] for e in es), len(es), NEAR_M,
            sum(e["within_2"] for e in seen_near), len(seen_near)))
    lines.append("batch  detect_m  no_detect_m  unchanged_m  (mean over seeds of the client median error)")
    for b in range(BATCHES):
        lines.append("%5d  %8.3f  %11.3f  %11.3f" % (b + 1, mean["detect_m"][b],
                                                      mean["no_detect_m"][b], mean["unchanged_m"][b]))
    text = "\n".join(lines) + "\n"
    open(os.path.join(a.out, "store_changes_summary.txt"), "w").write(text)
    sys.stdout.write(text)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.5))
        x = list(range(1, BATCHES + 1))
        ax.plot(x, mean["detect_m"], "o-", label="changes, detection on")
        ax.plot(x, mean["no_detect_m"], "s--", label="changes, --no-detect-changes")
        ax.plot(x, mean["unchanged_m"], "^:", label="no changes")
        for w, name in ((16, "AP 2 moves"), (20, "AP 4 replaced"), (24, "AP 6 moves")):
            ax.axvline(w / WALKS_PER_BATCH + 0.5, color="grey", lw=0.5)
        ax.set_xlabel("batch (day, 4 walks)")
        ax.set_ylabel("client median error (m)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "store_changes.png"), dpi=120)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
