#!/usr/bin/python3
"""ctest PerfGate.PaperBreakdown: paper_breakdown.py's parsing of
callgrind_annotate output and its per-estimator arithmetic, on synthetic text
(the real runs take minutes under callgrind: docs/benchmarks.md).
Usage: paper_breakdown_test.py PAPER_BREAKDOWN_PY
"""
import importlib.util
import sys
import unittest

SCRIPT = sys.argv[1]
del sys.argv[1]
_spec = importlib.util.spec_from_file_location("paper_breakdown", SCRIPT)
pb = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pb)


def annotate_text(counts, total):
    """callgrind_annotate --inclusive=yes text with `counts` {name: Ir}."""
    lines = ["-" * 80, "Ir", "-" * 80, f"{total:,} (100.0%)  PROGRAM TOTALS", "", "-" * 80,
             "Ir                       file:function", "-" * 80]
    for name, ir in counts.items():
        lines.append(f"{ir:>15,} ({100.0 * ir / total:5.2f}%)  ???:{name}(peeploc::Observations const&, "
                     f"peeploc::est::ApTruthView const*) const [/b/app/peeploc]")
    return "\n".join(lines) + "\n"


ALL = {
    "peeploc::eval::RunScenario": 15_000,
    "peeploc::baselines::(anonymous namespace)::FingerprintEstimator::Run": 12_100,
    "peeploc::baselines::XgbFitPredict": 12_000,
    "peeploc::est::(anonymous namespace)::StagedEstimator::Run": 1_500,
    "peeploc::baselines::(anonymous namespace)::RssBuilder::Build": 600,
    "peeploc::eval::ComputeCrlb": 700,
    "peeploc::eval::(anonymous namespace)::FisherTable": 400,
    "peeploc::sim::Simulate": 200,
    # Same prefix, other functions: must not be taken for the ones above.
    "peeploc::sim::SimulateCrowd": 150,
    "peeploc::baselines::XgbFitPredictHelper": 99,
}
RF = {"peeploc::eval::RunScenario": 6_000, "peeploc::baselines::XgbFitPredict": 5_000}


class Parse(unittest.TestCase):
    def test_functions_and_total(self):
        ir = pb.inclusive_ir(annotate_text(ALL, 15_600))
        self.assertEqual(ir["total"], 15_600)
        self.assertEqual(ir["xgboost"], 12_000)
        self.assertEqual(ir["simulate"], 200)  # not SimulateCrowd's 150
        self.assertEqual(ir["fingerprint"], 12_100)  # the anonymous namespace is part of the name
        self.assertEqual(ir["fisher_table"], 400)

    def test_absent_function_costs_zero(self):
        ir = pb.inclusive_ir(annotate_text(RF, 6_500))
        self.assertEqual(ir["rss_builder"], 0)
        self.assertEqual(ir["xgboost"], 5_000)

    def test_not_annotate_output(self):
        with self.assertRaises(pb.FormatError) as e:
            pb.inclusive_ir("events: Ir\n1 2\n", "x/A_all.out")
        self.assertEqual(str(e.exception),
                         "x/A_all.out: no PROGRAM TOTALS line (not callgrind_annotate output?)")


class Arithmetic(unittest.TestCase):
    def setUp(self):
        self.all = pb.inclusive_ir(annotate_text(ALL, 15_600))
        self.rf = pb.inclusive_ir(annotate_text(RF, 6_500))

    def test_rows(self):
        rows = pb.breakdown(self.all, self.rf)
        self.assertEqual(rows["fingerprint_xgb"], 7_000)
        self.assertEqual(rows["fingerprint_rf"], 5_000)
        self.assertEqual(rows["fingerprint_knn"], 100)
        self.assertEqual(rows["rss_ranging"], 600)
        self.assertEqual(rows["ranging"], 900)
        self.assertEqual(rows["simulation"], 200)
        self.assertEqual(rows["crlb"], 300)  # the Fisher table is a one-off
        # One run without the table: 14,600; the named rows: 14,100.
        self.assertEqual(rows["per_run"], 14_600)
        self.assertEqual(rows["rest"], 500)
        self.assertEqual(rows["one_off"], 1_000)  # 15,600 - 14,600: start-up + the table

    def test_mismatched_runs(self):
        rf = dict(self.rf, xgboost=13_000)  # a forest costlier than both learners together
        with self.assertRaises(pb.FormatError) as e:
            pb.breakdown(self.all, rf)
        self.assertEqual(str(e.exception),
                         "row fingerprint_xgb is negative (-1000): the two runs do not match")

    def test_extrapolation(self):
        # Rows in millions of instructions, as real runs are (the table prints millions).
        a = {k: v * 1_000_000 for k, v in pb.breakdown(self.all, self.rf).items()}
        b = dict(a, one_off=3_000 * 1_000_000)
        lines = pb.report({"A": a, "B": b}, 10).splitlines()
        row = {l.split()[0]: l.split() for l in lines[2:] if l and not l.startswith(" ")}
        # 10 seeds x (14,600 + 14,600) per run + the largest one-off (3,000), not two.
        self.assertEqual(row["total"][1:], ["295000", "100.0%"])
        self.assertEqual(row["one_off"][1:], ["1000", "3000", "3000", "1.0%"])
        self.assertEqual(row["fingerprint_xgb"][1:], ["7000", "7000", "140000", "47.5%"])

if __name__ == "__main__":
    unittest.main()
