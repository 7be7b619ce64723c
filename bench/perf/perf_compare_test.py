#!/usr/bin/python3
"""ctest PerfGate.*: the perf tier's comparison (perf_compare.py) on synthetic
callgrind files and counts, and perf_workloads' argument handling. The tier
itself (.ci/tiers/perf.sh) adds the one real slowed run under callgrind (too
slow for the test suite: ~1 s per run under valgrind, and the ASan tier reruns
this suite). Usage: perf_compare_test.py PERF_COMPARE_PY PERF_WORKLOADS_BIN TMPDIR
"""
import contextlib
import importlib.util
import io
import os
import subprocess
import sys
import unittest

SCRIPT, WORKLOADS, TMP = sys.argv[1:4]
del sys.argv[1:4]
# Loaded in-process (one interpreter start for the whole test, which keeps it
# well under a second).
_spec = importlib.util.spec_from_file_location("perf_compare", SCRIPT)
perf_compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(perf_compare)

# Two objects, name compression, an inlined file (fi/fe), a call whose
# inclusive cost (900) must not be counted in the caller's object, and the
# "*" / "+n" subpositions. Own (perf_workloads): 100 + 50 + 25 + 30 = 205;
# libm: 700 (its exclusive cost, under its own ob=); total 905.
CALLGRIND = """# callgrind format
version: 1
creator: callgrind-3.19.0
positions: line
events: Ir
summary: 905

ob=(1) /b/bench/perf/perf_workloads
fl=(1) a.cc
fn=(1) peeploc_perf_measured
10 100
cob=(2) /usr/lib/x86_64-linux-gnu/libm.so.6
cfi=(2) ???
cfn=(2) exp
calls=5 0
+2 900
fi=(3) eigen.h
20 50
fe=(1)
+1 25

ob=(2)
fl=(2)
fn=(2)
0 700

ob=(1)
fl=(1)
fn=(4) helper
* 30
"""

# positions: instr line, events: Ir Dr: Ir is the third column.
CALLGRIND_INSTR = """version: 1
positions: instr line
events: Dr Ir
ob=(1) /x/perf_workloads
fn=(1) f
0x10 3 1000 7
+4 4 1000 5
"""


def run(*args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = perf_compare.main(["perf_compare.py", *args])
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


BASE = "# comment\nworkload,own_ir,total_ir\nfix,1000,5000\nsim,200000,300000\n"


class Count(unittest.TestCase):
    def test_exclusive_own_object_only(self):
        r = run("count", "perf_workloads", "w=" + write("a.out", CALLGRIND))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout, "workload,own_ir,total_ir\nw,205,905\n")

    def test_ir_column_after_two_positions(self):
        r = run("count", "perf_workloads", "w=" + write("b.out", CALLGRIND_INSTR))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.splitlines()[1], "w,12,12")

    def test_no_own_object_is_an_error(self):
        r = run("count", "other_binary", "w=" + write("c.out", CALLGRIND))
        self.assertEqual(r.returncode, 2)
        self.assertIn("no instructions in an object named 'other_binary'", r.stderr)

    def test_not_a_callgrind_file(self):
        r = run("count", "perf_workloads", "w=" + write("d.out", "hello\n"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("no events: line", r.stderr)


class Compare(unittest.TestCase):
    def compare(self, measured, *extra):
        return run("compare", write("base.csv", BASE), write("m.csv", measured), *extra)

    def fix_count(self, own_ir):
        """The comparison with fix measured at own_ir (baseline 1,000), sim unchanged."""
        return self.compare(f"workload,own_ir,total_ir\nfix,{own_ir},1\nsim,200000,1\n")

    def test_passing_verdicts(self):
        for own_ir, verdict in ((1019, "+1.90 %  ok"), (900, "faster: update the baseline")):
            r = self.fix_count(own_ir)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn(verdict, r.stdout)

    def test_growth_over_tolerance_fails_naming_the_workload(self):
        r = self.fix_count(1021)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(r.stderr, "perf gate: fix: own-code instructions 1,021 vs baseline "
                                   "1,000 (+2.10 % > 2.00 % tolerance)\n")

    def test_stated_tolerance(self):
        r = self.compare("workload,own_ir,total_ir\nfix,1021,1\nsim,200000,1\n", "--tolerance", "0.05")
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_missing_and_extra_workloads_fail(self):
        r = self.compare("workload,own_ir,total_ir\nfix,1000,1\nnew,5,1\n")
        self.assertEqual(r.returncode, 1)
        self.assertIn("perf gate: sim: in the baseline but not measured", r.stderr)
        self.assertIn("perf gate: new: measured but not in the baseline", r.stderr)

    def test_malformed_count_names_line_and_column(self):
        r = self.compare("workload,own_ir,total_ir\nfix,12x,1\n")
        self.assertEqual(r.returncode, 2)
        self.assertIn("m.csv: line 2: column own_ir: not an integer: '12x'", r.stderr)


class Update(unittest.TestCase):
    def test_update_writes_a_baseline_that_then_passes(self):
        measured = write("m2.csv", "workload,own_ir,total_ir\nfix,1234,9\n")
        base = os.path.join(TMP, "new_base.csv")
        self.assertEqual(run("update", base, measured).returncode, 0)
        self.assertEqual(run("compare", base, measured).returncode, 0)

    def test_update_refuses_a_malformed_file_and_keeps_the_old(self):
        base = write("kept.csv", BASE)
        r = run("update", base, write("bad.csv", "nothing here\n"))
        self.assertEqual(r.returncode, 2)
        with open(base, encoding="utf-8") as f:
            self.assertEqual(f.read(), BASE)


class Workloads(unittest.TestCase):
    def test_slowdown_adds_units_inside_the_measured_call(self):
        r = subprocess.run([WORKLOADS, "client_fix", "--slowdown", "0.05"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(r.stdout.startswith("client_fix units=210 "), r.stdout)

    def test_bad_arguments(self):
        r = subprocess.run([WORKLOADS, "client_fix", "--slowdown", "-1"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr, "perf_workloads: --slowdown wants a number >= 0, got '-1'\n")
        r = subprocess.run([WORKLOADS, "nope"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr, "perf_workloads: unknown workload 'nope'\n")


if __name__ == "__main__":
    os.makedirs(TMP, exist_ok=True)
    unittest.main(verbosity=1)
