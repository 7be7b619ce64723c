// The accuracy gate (peeploc/eval/gate.h, docs/accuracy-gate.md).
#include "peeploc/eval/gate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "peeploc/analysis/json.h"
#include "peeploc/core/provenance.h"
#include "peeploc/core/version.h"
#include "peeploc/estimators/registry.h"

namespace peeploc::eval::gate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

StatKey Key(std::string statistic, std::string block = "client") {
  return {"A", "peeploc", std::move(block), std::move(statistic)};
}

bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// ---- tolerance logic ------------------------------------------------------------

TEST(GateTolerance, AllowedIsAbsolutePlusRelativeOfOld) {
  const Tolerance t = ToleranceFor("median_m");
  EXPECT_DOUBLE_EQ(t.abs, 0.01);
  EXPECT_DOUBLE_EQ(t.rel, 0.01);
  EXPECT_DOUBLE_EQ(t.Allowed(2.0), 0.03);
  EXPECT_DOUBLE_EQ(t.Allowed(-2.0), 0.03);
  EXPECT_DOUBLE_EQ(t.Allowed(kNaN), 0.01);
  EXPECT_DOUBLE_EQ(ToleranceFor("count").Allowed(1000.0), 1.0);
  EXPECT_DOUBLE_EQ(ToleranceFor("unresolved").Allowed(5.0), 1.0);
  EXPECT_DOUBLE_EQ(ToleranceFor("max_m").Allowed(3.0), 0.4);
  EXPECT_DOUBLE_EQ(ToleranceFor("no_such_statistic").Allowed(3.0), 0.0);
}

TEST(GateTolerance, LengthsWorseWhenLarger) {
  // median 2.00 m: allowed 0.03 m.
  EXPECT_EQ(Judge(Key("median_m"), 2.0, 2.0).verdict, Verdict::kUnchanged);
  EXPECT_EQ(Judge(Key("median_m"), 2.0, 2.029).verdict, Verdict::kWithin);
  EXPECT_EQ(Judge(Key("median_m"), 2.0, 1.971).verdict, Verdict::kWithin);
  EXPECT_EQ(Judge(Key("median_m"), 2.0, 2.031).verdict, Verdict::kRegressed);
  EXPECT_EQ(Judge(Key("median_m"), 2.0, 1.969).verdict, Verdict::kImproved);
  const Row row = Judge(Key("median_m"), 2.0, 2.5);
  EXPECT_DOUBLE_EQ(row.delta, 0.5);
  EXPECT_DOUBLE_EQ(row.tolerance, 0.03);
}

TEST(GateTolerance, CountsBetterWhenLargerDiscardedWorse) {
  EXPECT_EQ(Judge(Key("count"), 33, 32).verdict, Verdict::kWithin);  // one point may flip
  EXPECT_EQ(Judge(Key("count"), 33, 31).verdict, Verdict::kRegressed);
  EXPECT_EQ(Judge(Key("count"), 31, 33).verdict, Verdict::kImproved);
  EXPECT_EQ(Judge(Key("discarded"), 0, 2).verdict, Verdict::kRegressed);
  EXPECT_EQ(Judge(Key("unresolved", "ap"), 3, 1).verdict, Verdict::kImproved);
}

TEST(GateTolerance, UndefinedValues) {
  EXPECT_EQ(Judge(Key("std_m"), kNaN, kNaN).verdict, Verdict::kUnchanged);
  EXPECT_EQ(Judge(Key("mean_m"), 1.0, kNaN).verdict, Verdict::kRegressed);  // lost every error
  EXPECT_EQ(Judge(Key("mean_m"), kNaN, 1.0).verdict, Verdict::kImproved);
  EXPECT_TRUE(std::isnan(Judge(Key("mean_m"), 1.0, kNaN).delta));
}

TEST(GateCompare, MissingFailsNewIsReportedNotGated) {
  Baseline old_b, new_b;
  old_b.values = {{Key("mean_m"), 1.0}, {Key("max_m"), 3.0}};
  new_b.values = {{Key("mean_m"), 1.0}, {Key("p95_m"), 2.0}};
  const GateResult r = Compare(old_b, new_b);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].verdict, Verdict::kUnchanged);
  EXPECT_EQ(r.rows[1].verdict, Verdict::kMissing);
  EXPECT_EQ(r.rows[1].key.statistic, "max_m");
  EXPECT_EQ(r.rows[2].verdict, Verdict::kNew);
  EXPECT_EQ(r.rows[2].key.statistic, "p95_m");
  EXPECT_EQ(r.missing, 1);
  EXPECT_EQ(r.added, 1);
  EXPECT_FALSE(r.passed());  // for the missing one alone
  // Within-tolerance moves alone pass.
  new_b.values = {{Key("mean_m"), 1.005}, {Key("max_m"), 3.0}};
  const GateResult ok = Compare(old_b, new_b);
  EXPECT_TRUE(ok.passed());
  EXPECT_EQ(ok.within, 1);
  EXPECT_EQ(ok.unchanged, 1);
}

// A statistic the baseline has no row for (a block, estimator or floorplan
// added since) is NEW: reported, not gated, and it neither fails nor hides
// the verdicts of the others.
TEST(GateCompare, NewStatisticIsReportedAndPassesAlone) {
  Baseline old_b, new_b;
  old_b.values = {{Key("mean_m"), 1.0}, {Key("count"), 33}};
  new_b.values = {
      {Key("mean_m"), 1.0}, {Key("count"), 33}, {Key("fixes_per_s", "efficiency"), 120.0}};
  const GateResult r = Compare(old_b, new_b);
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.added, 1);
  EXPECT_EQ(r.unchanged, 2);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[2].verdict, Verdict::kNew);
  EXPECT_EQ(
      GateTable(r, /*all_rows=*/false),
      "statistic                                        old         new      delta       tol  "
      "verdict\n"
      "A/peeploc/efficiency/fixes_per_s                   -    120.0000          -    0.0000  NEW\n"
      "3 statistics: 2 unchanged, 0 within tolerance, 0 regressed, 0 improved, 0 missing, 1 new: "
      "PASS\n"
      "1 new statistic(s) not in the baseline, not gated: record them on purpose with "
      "`peeploc check --update-baseline`\n");
}

TEST(GateCompare, NewStatisticNeverFailsOrMasksTheOthers) {
  Baseline old_b, new_b;
  old_b.values = {{Key("mean_m"), 1.0}, {Key("median_m"), 1.0}};
  new_b.values = {{Key("mean_m"), 1.5}, {Key("median_m"), 1.0}, {Key("p95_m", "efficiency"), 9.0}};
  const GateResult r = Compare(old_b, new_b);
  EXPECT_FALSE(r.passed());  // because mean_m regressed
  EXPECT_EQ(r.regressed, 1);
  EXPECT_EQ(r.unchanged, 1);
  EXPECT_EQ(r.added, 1);
  EXPECT_EQ(r.rows[0].verdict, Verdict::kRegressed);
  EXPECT_EQ(r.rows[1].verdict, Verdict::kUnchanged);
  // Without the regression the same NEW row passes.
  new_b.values[0].value = 1.0;
  EXPECT_TRUE(Compare(old_b, new_b).passed());
}

TEST(GateCompare, TableListsWhatMoved) {
  Baseline old_b, new_b;
  old_b.values = {{Key("mean_m"), 1.0}, {Key("count"), 33}};
  new_b.values = {{Key("mean_m"), 1.5}, {Key("count"), 33}};
  const std::string table = GateTable(Compare(old_b, new_b), /*all_rows=*/false);
  EXPECT_EQ(table,
            "statistic                                        old         new      delta       tol  verdict\n"
            "A/peeploc/client/mean_m                       1.0000      1.5000    +0.5000    0.0200  REGRESSED\n"
            "2 statistics: 1 unchanged, 0 within tolerance, 1 regressed, 0 improved, 0 missing, 0 new: FAIL\n");
}

TEST(GateCompare, JsonDocument) {
  Baseline old_b, new_b;
  old_b.values = {{Key("mean_m"), 1.0}};
  new_b.seeds = {1};
  new_b.floorplans = {"A"};
  new_b.values = {{Key("mean_m"), 1.5}};
  EXPECT_EQ(GateJson(Compare(old_b, new_b), new_b, "b.csv"),
            "{\n"
            "  \"schema\": \"peeploc-check/1\",\n"
            "  \"baseline\": \"b.csv\",\n"
            "  \"seeds\": [1],\n"
            "  \"floorplans\": [\"A\"],\n"
            "  \"passed\": false,\n"
            "  \"summary\": {\n"
            "    \"unchanged\": 0,\n"
            "    \"within\": 0,\n"
            "    \"regressed\": 1,\n"
            "    \"improved\": 0,\n"
            "    \"missing\": 0,\n"
            "    \"new\": 0\n"
            "  },\n"
            "  \"rows\": {\n"
            "    \"A/peeploc/client/mean_m\": {\n"
            "      \"old\": 1,\n"
            "      \"new\": 1.5,\n"
            "      \"delta\": 0.5,\n"
            "      \"tolerance\": 0.02,\n"
            "      \"verdict\": \"REGRESSED\"\n"
            "    }\n"
            "  },\n"
            "  \"provenance\": {\n"
            "    \"software_version\": \"" + std::string(peeploc::SoftwareVersion()) + "\",\n"
            "    \"git_commit\": \"" + std::string(peeploc::GitCommit()) + "\",\n"
            "    \"command_line\": \"\",\n"
            "    \"estimators\": {}\n"
            "  }\n"
            "}");
}

// ---- baseline file ----------------------------------------------------------------

TEST(GateBaseline, RoundTripIsBitExact) {
  Baseline b;
  b.seeds = {1, 2, 18446744073709551615ull};
  b.floorplans = {"A", "D1"};
  const double awkward[] = {0.1 + 0.2, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, 33.0, 0.0, kNaN};
  for (double v : awkward) b.values.push_back({Key("mean_m"), v});
  b.values.push_back({{"pooled", "*", "run", "test_points_discarded_lt3_aps"}, 4.0});
  // Keys must be unique in a file: vary the floorplan.
  for (size_t i = 0; i < b.values.size(); ++i) b.values[i].key.floorplan += std::to_string(i);

  const std::string text = FormatBaseline(b);
  auto parsed = ParseBaseline(text, "baseline.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.error().ToString();
  EXPECT_EQ(parsed->seeds, b.seeds);
  EXPECT_EQ(parsed->floorplans, b.floorplans);
  ASSERT_EQ(parsed->values.size(), b.values.size());
  for (size_t i = 0; i < b.values.size(); ++i) {
    EXPECT_EQ(parsed->values[i].key, b.values[i].key);
    EXPECT_TRUE(SameBits(parsed->values[i].value, b.values[i].value)) << i;
  }
  EXPECT_EQ(FormatBaseline(parsed.value()), text);
  EXPECT_TRUE(Compare(b, parsed.value()).passed());

  // Through a file as well.
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gate_test_" + std::to_string(::getpid()) + ".csv"))
          .string();
  ASSERT_TRUE(WriteBaselineFile(path, b).ok());
  auto read = ReadBaselineFile(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  EXPECT_EQ(FormatBaseline(read.value()), text);
}

TEST(GateBaseline, LayoutIsOneRowPerStatistic) {
  Baseline b;
  b.seeds = {1, 2, 3};
  b.floorplans = {"A"};
  b.values = {{Key("count"), 33}, {Key("median_m"), 1.25}, {Key("std_m"), kNaN}};
  EXPECT_EQ(FormatBaseline(b),
            "# peeploc-accuracy-baseline/1\n"
            "# Accuracy gate baseline (docs/accuracy-gate.md). Regenerate only on purpose:\n"
            "#   peeploc check --update-baseline\n"
            "# seeds: 1,2,3\n"
            "# floorplans: A\n"
            "floorplan,estimator,block,statistic,value\n"
            "A,peeploc,client,count,33\n"
            "A,peeploc,client,median_m,1.25\n"
            "A,peeploc,client,std_m,null\n");
}

TEST(GateBaseline, ParseErrorsNameFileAndLine) {
  const std::string head =
      "# peeploc-accuracy-baseline/1\n# seeds: 1,2\n# floorplans: A\n"
      "floorplan,estimator,block,statistic,value\n";
  auto bad_value = ParseBaseline(head + "A,peeploc,client,mean_m,abc\n", "b.csv");
  ASSERT_FALSE(bad_value.ok());
  EXPECT_EQ(bad_value.error().ToString(), "b.csv:5: value 'abc' is not a finite number or null");
  auto cells = ParseBaseline(head + "A,peeploc,client,1.0\n", "b.csv");
  ASSERT_FALSE(cells.ok());
  EXPECT_EQ(cells.error().ToString(), "b.csv:5: expected 5 comma-separated cells, got 4");
  auto dup = ParseBaseline(head + "A,p,client,mean_m,1\nA,p,client,mean_m,2\n", "b.csv");
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().ToString(), "b.csv:6: duplicate statistic A/p/client/mean_m");
  auto schema = ParseBaseline("# something/2\n", "b.csv");
  ASSERT_FALSE(schema.ok());
  EXPECT_EQ(schema.error().ToString(),
            "b.csv:1: expected the schema line '# peeploc-accuracy-baseline/1', got '# something/2'");
  auto seeds = ParseBaseline("# peeploc-accuracy-baseline/1\n# seeds: 1,x\n", "b.csv");
  ASSERT_FALSE(seeds.ok());
  EXPECT_EQ(seeds.error().ToString(), "b.csv:2: seeds: 'x' is not an unsigned integer");
  auto inf = ParseBaseline(head + "A,p,client,mean_m,inf\n", "b.csv");
  EXPECT_FALSE(inf.ok());
}

// ---- the gate on real runs ----------------------------------------------------------

GateOptions SmallGate() {
  GateOptions o;
  o.scenario_dir = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper";
  o.floorplans = {"D1"};  // NLOS-heavy: the per-AP slope matters (paper Fig. 9c)
  o.seeds = {1, 2};
  o.threads = 2;
  return o;
}

// The built-in registry, except that `peeploc` builds the naive estimator (the
// fixed slope 2/c of the ablation, paper Fig. 9c) under PeepLoc's name.
est::Registry WorsenedRegistry() {
  auto builtin = std::make_shared<est::Registry>();
  est::RegisterBuiltinEstimators(*builtin);
  est::Registry r;
  for (const auto& name : builtin->names()) {
    const std::string source = name == "peeploc" ? "naive" : name;
    auto status = r.Register(
        name, builtin->help(source).value(), builtin->specs(source).value(),
        [builtin, source](const est::ParamValues& v) {
          std::map<std::string, std::string> params;
          for (const auto& [k, x] : v.numbers) params[k] = analysis::JsonNumber(x);
          for (const auto& [k, c] : v.choices) params[k] = c;
          return builtin->Create(source, params);
        });
    EXPECT_TRUE(status.ok());
  }
  return r;
}

TEST(GateRun, WorsenedEstimatorFailsTheGate) {
  est::Registry builtin;
  est::RegisterBuiltinEstimators(builtin);
  auto baseline = Measure(builtin, SmallGate());
  ASSERT_TRUE(baseline.ok()) << baseline.error().ToString();
  auto worse = Measure(WorsenedRegistry(), SmallGate());
  ASSERT_TRUE(worse.ok()) << worse.error().ToString();

  const GateResult r = Compare(baseline.value(), worse.value());
  EXPECT_FALSE(r.passed());
  EXPECT_GT(r.regressed, 0);
  for (const Row& row : r.rows) {
    // Only the `peeploc` client block can move: every other estimator is the
    // same code on the same data, and naive shares PeepLoc's AP map (Eq. 6).
    if (row.key.estimator != "peeploc" || row.key.block != "client") {
      EXPECT_EQ(row.verdict, Verdict::kUnchanged) << row.key.ToString();
    }
  }
  auto verdict_of = [&](const std::string& floorplan, const std::string& stat) {
    for (const Row& row : r.rows)
      if (row.key == StatKey{floorplan, "peeploc", "client", stat}) return row.verdict;
    ADD_FAILURE() << "no row " << floorplan << " " << stat;
    return Verdict::kUnchanged;
  };
  EXPECT_EQ(verdict_of("D1", "mean_m"), Verdict::kRegressed);
  EXPECT_EQ(verdict_of("pooled", "mean_m"), Verdict::kRegressed);
  const std::string table = GateTable(r, false);
  EXPECT_NE(table.find("D1/peeploc/client/mean_m"), std::string::npos);
  EXPECT_NE(table.find("FAIL"), std::string::npos);
}

TEST(GateRun, SameTreeGivesIdenticalStatisticsWhateverTheThreadCount) {
  est::Registry builtin;
  est::RegisterBuiltinEstimators(builtin);
  GateOptions one = SmallGate();
  one.threads = 1;
  auto a = Measure(builtin, one);
  auto b = Measure(builtin, SmallGate());
  ASSERT_TRUE(a.ok() && b.ok());
  const GateResult r = Compare(a.value(), b.value());
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.unchanged, static_cast<int>(r.rows.size()));
  // Shape: a run row, then per estimator 10 client stats (+10 ap stats when it
  // maps APs), per floorplan and pooled.
  int run_rows = 0;
  for (const auto& v : a->values) run_rows += v.key.block == "run";
  EXPECT_EQ(run_rows, 2);
  EXPECT_EQ(FormatBaseline(a.value()), FormatBaseline(b.value()));
}

TEST(GateRun, UnknownFloorplanIsAnError) {
  est::Registry builtin;
  est::RegisterBuiltinEstimators(builtin);
  GateOptions o = SmallGate();
  o.floorplans = {"Z9"};
  auto r = Measure(builtin, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().ToString().find("Z9.yaml"), std::string::npos);
}

}  // namespace
}  // namespace peeploc::eval::gate
