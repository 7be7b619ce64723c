#!/usr/bin/python3
"""Instruction counts of the perf CI tier (.ci/tiers/perf.sh, docs/benchmarks.md).

  perf_compare.py count OWN_OBJECT WORKLOAD=CALLGRIND_OUT... > measured.csv
      Exclusive Ir per object from callgrind output files; own_ir is what ran in
      the object whose path ends in /OWN_OBJECT (the workload executable, with
      the project's static libraries and the Eigen code inlined into it),
      total_ir everything (glibc, libm, libstdc++, libgomp, hdf5 ..., reported,
      never gated: their per-CPU code choices move it from machine to machine).
  perf_compare.py compare BASELINE MEASURED [--tolerance F]
      Fails (exit 1) when a workload's own_ir grew by more than F (default
      0.02, 2 %) over the baseline, or a workload is missing on either side;
      a count that fell by more than F passes with a note to update the baseline.
  perf_compare.py update BASELINE MEASURED
      Writes MEASURED as the new baseline (the deliberate update).
"""
import csv
import os
import sys

DEFAULT_TOLERANCE = 0.02
HEADER = ["workload", "own_ir", "total_ir"]


class FormatError(Exception):
    pass


def exclusive_ir_by_object(path):
    """{object path: exclusive Ir} of one callgrind output file.

    The callgrind format (valgrind's docs/cl-format): ob= sets the object of the
    functions that follow, with name compression "(id) name" / "(id)"; a cost
    line is "<positions> <events>"; the cost line right after calls= is the
    call's inclusive cost and belongs to the callee, so it is skipped here
    (counting it would count every callee twice, in its caller's object).
    """
    names = {}
    totals = {}
    current = "???"
    positions = 1
    ir_column = None
    skip_next_cost = False
    with open(path, encoding="utf-8", errors="replace") as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            head = line[0]
            if head.isdigit() or head in "+-*":
                if ir_column is None:
                    raise FormatError(f"{path}:{lineno}: cost line before the events: line")
                if skip_next_cost:
                    skip_next_cost = False
                    continue
                fields = line.split()
                column = positions + ir_column
                if len(fields) > column:
                    try:
                        totals[current] = totals.get(current, 0) + int(fields[column])
                    except ValueError:
                        raise FormatError(f"{path}:{lineno}: bad cost '{fields[column]}'")
                continue
            key, _, value = line.partition("=")
            if key == "ob":
                current = resolve(names, value)
            elif key == "calls":
                skip_next_cost = True
            elif key in ("cob",):
                resolve(names, value)  # defines a compressed name used later by ob=
            elif line.startswith("positions:"):
                positions = len(line.split(":", 1)[1].split())
            elif line.startswith("events:"):
                events = line.split(":", 1)[1].split()
                if "Ir" not in events:
                    raise FormatError(f"{path}:{lineno}: no Ir event in '{line}'")
                ir_column = events.index("Ir")
    if ir_column is None:
        raise FormatError(f"{path}: no events: line (not a callgrind output file?)")
    return totals


def resolve(names, value):
    value = value.strip()
    if value.startswith("("):
        ident, _, name = value[1:].partition(")")
        name = name.strip()
        if name:
            names[ident] = name
        elif ident not in names:
            raise FormatError(f"compressed object name ({ident}) used before it was defined")
        return names[ident]
    return value


def count(own_object, specs):
    rows = []
    for spec in specs:
        workload, sep, path = spec.partition("=")
        if not sep:
            raise FormatError(f"expected WORKLOAD=CALLGRIND_OUT, got '{spec}'")
        by_object = exclusive_ir_by_object(path)
        own = sum(ir for obj, ir in by_object.items() if os.path.basename(obj) == own_object)
        if own == 0:
            raise FormatError(f"{path}: no instructions in an object named '{own_object}' "
                              f"(objects: {', '.join(sorted(by_object)) or 'none'})")
        rows.append({"workload": workload, "own_ir": own, "total_ir": sum(by_object.values())})
    return rows


def read_csv(path):
    with open(path, encoding="utf-8") as f:
        lines = [l for l in f if not l.startswith("#")]
    reader = csv.DictReader(lines)
    if reader.fieldnames is None or any(h not in reader.fieldnames for h in HEADER[:2]):
        raise FormatError(f"{path}: expected a header with {', '.join(HEADER)}")
    out = {}
    for i, row in enumerate(reader, 2):
        try:
            out[row["workload"]] = int(row["own_ir"])
        except (TypeError, ValueError):
            raise FormatError(f"{path}: line {i}: column own_ir: not an integer: '{row['own_ir']}'")
    return out


def compare(baseline_path, measured_path, tolerance):
    base = read_csv(baseline_path)
    measured = read_csv(measured_path)
    failures = []
    for name in sorted(set(base) | set(measured)):
        if name not in measured:
            failures.append(f"{name}: in the baseline but not measured")
            continue
        if name not in base:
            failures.append(f"{name}: measured but not in the baseline (run the tier with --update-baseline)")
            continue
        b, m = base[name], measured[name]
        change = m / b - 1.0
        verdict = "ok"
        if change > tolerance:
            verdict = "FAIL"
            failures.append(f"{name}: own-code instructions {m:,} vs baseline {b:,} "
                            f"(+{100 * change:.2f} % > {100 * tolerance:.2f} % tolerance)")
        elif change < -tolerance:
            verdict = "faster: update the baseline (--update-baseline) to keep the gate tight"
        print(f"{name:18s} {m:>14,} baseline {b:>14,} {100 * change:+7.2f} %  {verdict}")
    for f in failures:
        print(f"perf gate: {f}", file=sys.stderr)
    return 1 if failures else 0


def write_csv(rows, out):
    w = csv.DictWriter(out, fieldnames=HEADER, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)


def main(argv):
    if len(argv) < 2 or argv[1] not in ("count", "compare", "update"):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        if argv[1] == "count" and len(argv) >= 4:
            write_csv(count(argv[2], argv[3:]), sys.stdout)
            return 0
        if argv[1] == "compare" and len(argv) in (4, 6):
            tolerance = DEFAULT_TOLERANCE
            if len(argv) == 6:
                if argv[4] != "--tolerance":
                    raise FormatError(f"unknown option '{argv[4]}'")
                tolerance = float(argv[5])
            return compare(argv[2], argv[3], tolerance)
        if argv[1] == "update" and len(argv) == 4:
            read_csv(argv[3])  # refuse to install a malformed file
            with open(argv[3], encoding="utf-8") as f:
                body = f.read()
            tmp = argv[2] + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write("# Own-code instruction counts (callgrind Ir) of bench/perf/perf_workloads;\n"
                        "# written by .ci/tiers/perf.sh --update-baseline (docs/benchmarks.md).\n")
                f.write(body)
            os.replace(tmp, argv[2])
            print(f"perf gate: baseline {argv[2]} updated")
            return 0
    except (OSError, FormatError, ValueError) as e:
        print(f"perf_compare: {e}", file=sys.stderr)
        return 2
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
