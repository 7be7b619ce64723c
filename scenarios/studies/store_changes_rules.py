#!/usr/bin/python3
"""Decision rules over several batches on the store's change statistic (docs/store.md, issue 21).

Reads store_changes_tests.csv of scenarios/studies/store_changes_study.py (per
seed, batch and AP: whether the change test ran, m_jb, its z_jb and the
building's threshold t_{1-P, dof}; the update JSON's "tests") and replays, per
seed and AP, decision rules that combine the z of more than one batch:

  * single: z_b > t (what `map update` does),
  * pair: z_b > max(t, q1) or (z_b + z_{b-1}) / sqrt(2) > q2 (the last two
    batches' evidence summed; q the one-sided normal quantiles of p1, p2),
  * CUSUM: S_b = max(0, S_{b-1} + z_b - k) > h.

After an alarm the rule's state restarts (the store restarts the AP's history).
A change counts as reported when the rule fires on the changed AP in its first
or second changed batch; every other alarm is a false alarm, over the tested
AP-batches outside the changed APs' awaiting windows. The z of later batches
are the ones `map update` computed (its history folds in every batch without
an alarm), so a rule that fires later than `map update` would have is replayed
exactly until its first alarm.

    /usr/bin/python3 scenarios/studies/store_changes_rules.py out/store_changes/store_changes_tests.csv
"""
import collections
import csv
import math
import statistics
import sys


def q(p):
    return statistics.NormalDist().inv_cdf(1.0 - p) if p > 0 else math.inf


def evaluate(seq, rule):
    """(changes reported within 2 batches, changes, false alarms, AP-batches tested)."""
    reported = changes = alarms = tested = 0
    for rows in seq.values():
        state = []
        is_changed = any(r["batches_since_change"] != "" for r in rows)
        changes += is_changed
        done = False
        for r in rows:
            if r["tested"] != "1":
                state.append(None)
                continue
            state.append((float(r["z"]), float(r["threshold"])))
            alarm = rule(state)
            since = r["batches_since_change"]
            if since != "" and int(since) >= 0 and not done:
                if alarm:
                    done = True
                    reported += int(since) < 2
            else:
                tested += 1
                alarms += alarm
            if alarm:
                state = []
    return reported, changes, alarms, tested


def single(state):
    s = state[-1]
    return s[0] > s[1]


def pair(p1, p2):
    q1, q2 = q(p1), q(p2)

    def rule(state):
        z, t = state[-1]
        if z > max(t, q1):
            return True
        return len(state) >= 2 and state[-2] is not None and (z + state[-2][0]) / math.sqrt(2.0) > q2
    return rule


def cusum(k, h):
    def rule(state):
        s = 0.0
        for v in state:
            if v is not None:
                s = max(0.0, s + v[0] - k)
        return s > h
    return rule


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: store_changes_rules.py store_changes_tests.csv")
    seq = collections.defaultdict(list)
    for r in csv.DictReader(open(sys.argv[1])):
        seq[(r["seed"], r["ap"])].append(r)
    for rows in seq.values():
        rows.sort(key=lambda r: int(r["batch"]))
    rules = [("single z > t (map update)", single)]
    rules += [("pair p1=%g p2=%g" % (p1, p2), pair(p1, p2))
              for p1, p2 in ((0.005, 0.005), (0.0025, 0.0025), (0.0, 0.005))]
    rules += [("cusum k=%g h=%g" % (k, h), cusum(k, h)) for k, h in ((0.5, 3.0), (0.5, 4.0), (1.0, 2.5))]
    for name, rule in rules:
        rep, n, fa, tested = evaluate(seq, rule)
        print("%-28s within 2 batches %2d/%d = %5.1f%%   false alarms %2d/%d = %.2f%%" % (
            name, rep, n, 100.0 * rep / n, fa, tested, 100.0 * fa / max(1, tested)))


if __name__ == "__main__":
    main()
