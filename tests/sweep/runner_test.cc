// The sweep runner and files: identical bytes for 1 and 2 threads and for a
// sharded run merged, exact part files, refused stale parts, merge checks.
#include "peeploc/sweep/runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/temp_dir.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/eval/blocks.h"
#include "peeploc/eval/run.h"
#include "peeploc/core/provenance.h"
#include "peeploc/core/version.h"
#include "peeploc/io/h5.h"
#include "peeploc/sweep/table.h"

namespace peeploc::sweep {
namespace {

namespace fs = std::filesystem;

const std::string kBase = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";

// 2 points x 2 replicates of the small example, two estimators: 4 runs.
SweepPlan TinyPlan() {
  auto plan = LoadSweepText("name: tiny\nbase: " + kBase +
                                "\nreplicates: 2\nestimators: [peeploc, naive]\n"
                                "grid:\n  crowd.walks: [2, 4]\n",
                            "tiny.yaml", "");
  EXPECT_TRUE(plan.ok()) << plan.error().ToString();
  return std::move(plan).value();
}

using peeploc::testing::ReadBytes;

class SweepRunnerTest : public peeploc::testing::TempDirTest {
 protected:

  // Runs (a shard of) the plan into `name` and returns the file's bytes.
  std::string Sweep(const SweepPlan& plan, const std::string& name, int threads, int64_t shard = 0,
                    int64_t shards = 1) {
    RunnerOptions options;
    options.threads = threads;
    auto runs = RunSweep(plan, app::BuiltinRegistry(), Path(name), false, shard, shards, options);
    EXPECT_TRUE(runs.ok()) << runs.error().ToString();
    if (!runs.ok()) return {};
    EXPECT_TRUE(WriteSweepH5(Path(name), plan, runs.value(), shard, shards).ok());
    return ReadBytes(Path(name));
  }
};

TEST_F(SweepRunnerTest, OneAndTwoThreadsGiveIdenticalBytes) {
  const SweepPlan plan = TinyPlan();
  const std::string one = Sweep(plan, "one.h5", 1);
  const std::string two = Sweep(plan, "two.h5", 2);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, two);
}

// sweep.h5 carries a schema_version and the writer's provenance
// (docs/sweeps.md); a version this build does not read is refused by name.
TEST_F(SweepRunnerTest, FileCarriesSchemaVersionAndProvenance) {
  SetProvenanceCommandLine("peeploc sweep tiny.yaml -o one.h5");
  Sweep(TinyPlan(), "one.h5", 1);
  SetProvenanceCommandLine("");
  auto reader = io::H5Reader::Open(Path("one.h5"));
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->ReadInt64Attribute("/", "schema_version").value(), 1);
  EXPECT_EQ(reader->ReadStringAttribute("/", "software_version").value(), SoftwareVersion());
  EXPECT_EQ(reader->ReadStringAttribute("/", "git_commit").value(), GitCommit());
  EXPECT_EQ(reader->ReadStringAttribute("/", "command_line").value(), "peeploc sweep tiny.yaml -o one.h5");
  ASSERT_TRUE(ReadSweepH5(Path("one.h5")).ok());

  // A version-2 file: refused, naming both versions.
  auto writer = io::H5Writer::Create(Path("v2.h5"));
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->CreateGroup("/params").ok());
  ASSERT_TRUE(writer->SetStringAttribute("/", "schema", kSweepSchema).ok());
  ASSERT_TRUE(writer->SetInt64Attribute("/", "schema_version", 2).ok());
  ASSERT_TRUE(writer->Commit().ok());
  auto v2 = ReadSweepH5(Path("v2.h5"));
  ASSERT_FALSE(v2.ok());
  EXPECT_EQ(v2.error().ToString(), Path("v2.h5") + ": /: schema_version 2 is not supported (this build reads 1)");
}

TEST_F(SweepRunnerTest, ShardsMergedEqualTheWholeSweep) {
  const SweepPlan plan = TinyPlan();
  const std::string whole = Sweep(plan, "whole.h5", 2);
  Sweep(plan, "s0.h5", 1, 0, 3);
  Sweep(plan, "s1.h5", 1, 1, 3);
  Sweep(plan, "s2.h5", 1, 2, 3);
  auto merged = MergeSweepFiles({Path("s2.h5"), Path("s0.h5"), Path("s1.h5")});
  ASSERT_TRUE(merged.ok()) << merged.error().ToString();
  ASSERT_TRUE(WriteSweepH5(Path("merged.h5"), merged->plan, merged->runs).ok());
  EXPECT_EQ(ReadBytes(Path("merged.h5")), whole);
  // CSV from the merge equals the CSV of the whole run too.
  auto full = ReadSweepH5(Path("whole.h5"));
  ASSERT_TRUE(full.ok());
  ASSERT_TRUE(WriteSweepCsv(Path("a.csv"), full->plan, full->runs).ok());
  ASSERT_TRUE(WriteSweepCsv(Path("b.csv"), merged->plan, merged->runs).ok());
  EXPECT_EQ(ReadBytes(Path("a.csv")), ReadBytes(Path("b.csv")));
}

TEST_F(SweepRunnerTest, MergeRefusesMissingAndDuplicatedRuns) {
  const SweepPlan plan = TinyPlan();
  Sweep(plan, "s0.h5", 1, 0, 2);
  auto missing = MergeSweepFiles({Path("s0.h5")});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            "merge: run 1 of 4 is in none of the shard files (a shard missing?)");
  auto twice = MergeSweepFiles({Path("s0.h5"), Path("s0.h5")});
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().message, "run 0 is in more than one shard file");
}

TEST_F(SweepRunnerTest, TableHasOneRowPerRunAndEstimatorInOrder) {
  const SweepPlan plan = TinyPlan();
  Sweep(plan, "t.h5", 2);
  auto file = ReadSweepH5(Path("t.h5"));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  ASSERT_EQ(file->runs.size(), 4u);
  for (int64_t r = 0; r < 4; ++r) {
    const RunResult& run = file->runs[static_cast<size_t>(r)];
    EXPECT_EQ(run.run, r);
    EXPECT_EQ(run.point, r / 2);
    EXPECT_EQ(run.replicate, r % 2);
    EXPECT_EQ(run.seed, RunSeed(plan.base_seed, r / 2, r % 2));
    ASSERT_EQ(run.rows.size(), 2u);
    EXPECT_EQ(run.rows[0].estimator, "peeploc");
    EXPECT_EQ(run.rows[1].estimator, "naive");
    // minimal.yaml: 4 APs; count + unresolved = the directory size.
    EXPECT_EQ(run.rows[0].blocks[1].count + run.rows[0].blocks[1].discarded, 4);
  }
  // A run is reproducible on its own: RunOne gives the same statistics.
  auto again = RunOne(plan, app::BuiltinRegistry(), 3);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(SerializeRun(again.value(), plan.fingerprint), SerializeRun(file->runs[3], plan.fingerprint));
}

TEST_F(SweepRunnerTest, PartFilesRoundTripExactly) {
  RunResult run;
  run.run = 12;
  run.point = 3;
  run.replicate = 1;
  run.seed = 0x7fffffffffffffffULL;
  EstimatorRow row;
  row.estimator = "peeploc";
  row.blocks[0].count = 10;
  row.blocks[0].discarded = 1;
  row.blocks[0].mean_m = 1.0 / 3.0;
  row.blocks[0].std_m = std::nan("");
  row.blocks[0].max_m = 1e-300;
  row.blocks[0].has_errors = true;
  run.rows.push_back(row);
  const std::string text = SerializeRun(run, "abc");
  auto back = ParseRun(text, "p", "abc");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(SerializeRun(back.value(), "abc"), text);
  EXPECT_EQ(back->rows[0].blocks[0].mean_m, 1.0 / 3.0);
  EXPECT_TRUE(std::isnan(back->rows[0].blocks[0].std_m));
  EXPECT_EQ(back->seed, run.seed);
  // Another sweep's part and a truncated part are refused.
  EXPECT_NE(ParseRun(text, "p", "xyz").error().message.find("part file of another sweep"), std::string::npos);
  EXPECT_EQ(ParseRun(text.substr(0, text.size() - 4), "p", "abc").error().message,
            "malformed part file: truncated (no end marker)");
}

TEST_F(SweepRunnerTest, ResumeSkipsFinishedPartsAndRefusesStaleOnes) {
  const SweepPlan plan = TinyPlan();
  const std::string out = Path("r.h5");
  const std::string parts = PartsDir(out);
  fs::create_directories(parts);
  // A finished run 2 whose part says something no simulation would: resume must
  // take it as is (proof that the run was skipped, not recomputed).
  RunResult fake;
  fake.run = 2;
  fake.point = 1;
  fake.replicate = 0;
  fake.seed = 99;
  fake.rows.push_back({"peeploc", {}});
  ASSERT_TRUE(WritePart(parts, fake, plan.fingerprint).ok());
  int64_t calls = 0;
  RunnerOptions options;
  options.progress = [&](int64_t, int64_t total) {
    ++calls;
    EXPECT_EQ(total, 4);
  };
  auto runs = RunSweep(plan, app::BuiltinRegistry(), out, true, 0, 1, options);
  ASSERT_TRUE(runs.ok()) << runs.error().ToString();
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(runs->size(), 4u);
  EXPECT_EQ(runs.value()[2].seed, 99u);
  EXPECT_EQ(runs.value()[3].seed, RunSeed(plan.base_seed, 1, 1));
  // Parts of another sweep in the directory are an error on --resume.
  ASSERT_TRUE(WritePart(parts, fake, "0000000000000000").ok());
  auto stale = RunSweep(plan, app::BuiltinRegistry(), out, true, 0, 1, options);
  ASSERT_FALSE(stale.ok());
  EXPECT_NE(stale.error().message.find("part file of another sweep"), std::string::npos);
}

// A swept estimator parameter reaches the estimator of its label: the run of a
// point equals a direct run with that parameter; entries whose parameters hold
// commas survive sweep.h5's round trip.
TEST_F(SweepRunnerTest, SweptEstimatorParameterReachesItsLabel) {
  auto plan = LoadSweepText("name: est\nbase: " + kBase +
                                "\nestimators: [peeploc, 'wide=naive(margin_m=5,aggregate=mean)']\n"
                                "grid:\n  estimators.peeploc.loss: [squared, huber]\n",
                            "est.yaml", "", &app::BuiltinRegistry());
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  ASSERT_TRUE(CheckEstimators(plan.value(), app::BuiltinRegistry()).ok());
  auto swept = RunOne(plan.value(), app::BuiltinRegistry(), 1);  // point 1: loss=huber
  ASSERT_TRUE(swept.ok()) << swept.error().ToString();
  ASSERT_EQ(swept->rows.size(), 2u);
  EXPECT_EQ(swept->rows[1].estimator, "wide");
  eval::EstimatorSelection direct;
  direct.entries =
      eval::ParseEstimatorList("", "peeploc(loss=huber),wide=naive(margin_m=5,aggregate=mean)")
          .value();
  auto run = eval::RunScenario(app::BuiltinRegistry(), plan->scenarios[1], swept->seed, direct);
  ASSERT_TRUE(run.ok()) << run.error().ToString();
  const auto& e = run->evaluation.errors.estimators;
  ASSERT_EQ(e.size(), 2u);
  const auto stats = eval::ComputeBlockStats(e[0], run->evaluation.errors.has_truth);
  EXPECT_EQ(stats[0].mean_m, swept->rows[0].blocks[0].mean_m);
  EXPECT_EQ(stats[1].mean_m, swept->rows[0].blocks[1].mean_m);
  // And the default loss gives another result on the same seed.
  direct.entries[0].params.clear();
  auto plain = eval::RunScenario(app::BuiltinRegistry(), plan->scenarios[1], swept->seed, direct);
  ASSERT_TRUE(plain.ok());
  EXPECT_NE(eval::ComputeBlockStats(plain->evaluation.errors.estimators[0], true)[0].mean_m,
            swept->rows[0].blocks[0].mean_m);

  // The same bytes whatever the thread count, and a round trip through sweep.h5.
  EXPECT_EQ(Sweep(plan.value(), "est1.h5", 1), Sweep(plan.value(), "est.h5", 2));
  auto file = ReadSweepH5(Path("est.h5"));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  EXPECT_EQ(file->plan.estimators, plan->estimators);
}


// sweep.h5 records every point's resolved estimators (docs/sweeps.md):
// /point_estimators one row per point and estimator in run order,
// /point_params one row per declared parameter (defaults filled in, the point's
// swept value in place), by point, estimator, then parameter name; both read
// back, survive a sharded merge byte for byte, and a file without them (an
// older writer) reads with no recorded estimators.
TEST_F(SweepRunnerTest, FileRecordsEachPointsResolvedEstimatorParameters) {
  const est::Registry& registry = app::BuiltinRegistry();
  auto plan = LoadSweepText("name: est\nbase: " + kBase +
                                "\nestimators: [peeploc, 'wide=naive(margin_m=5,aggregate=mean)']\n"
                                "grid:\n  estimators.peeploc.loss: [squared, huber]\n",
                            "est.yaml", "", &registry);
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  RunnerOptions options;
  options.threads = 2;
  auto runs = RunSweep(plan.value(), registry, Path("est.h5"), false, 0, 1, options);
  ASSERT_TRUE(runs.ok()) << runs.error().ToString();
  ASSERT_EQ(runs->size(), 2u);
  ASSERT_TRUE(WriteSweepH5(Path("est.h5"), plan.value(), runs.value()).ok());
  auto r = io::H5Reader::Open(Path("est.h5"));
  ASSERT_TRUE(r.ok());
  using Strings = std::vector<std::string>;
  EXPECT_EQ(r->ReadColumn<int64_t>("/point_estimators/point").value(), (std::vector<int64_t>{0, 0, 1, 1}));
  EXPECT_EQ(r->ReadColumn<std::string>("/point_estimators/label").value(),
            (Strings{"peeploc", "wide", "peeploc", "wide"}));
  EXPECT_EQ(r->ReadColumn<std::string>("/point_estimators/estimator").value(),
            (Strings{"peeploc", "naive", "peeploc", "naive"}));

  // The expected rows: what the registry resolves each point's entries to.
  std::vector<int64_t> point;
  Strings label, param, value;
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>> entries[2] = {
      {{"peeploc", {{"loss", "squared"}}}, {"naive", {{"margin_m", "5"}, {"aggregate", "mean"}}}},
      {{"peeploc", {{"loss", "huber"}}}, {"naive", {{"margin_m", "5"}, {"aggregate", "mean"}}}}};
  for (int p = 0; p < 2; ++p) {
    for (const auto& [name, given] : entries[p]) {
      auto made = registry.Create(name, given);
      ASSERT_TRUE(made.ok());
      // Every declared parameter, not only the given ones.
      ASSERT_EQ(made.value()->params().size(), registry.specs(name).value().size()) << name;
      for (const auto& [k, v] : made.value()->params()) {
        point.push_back(p);
        label.push_back(name == "naive" ? "wide" : name);
        param.push_back(k);
        value.push_back(v);
      }
    }
  }
  EXPECT_EQ(r->ReadColumn<int64_t>("/point_params/point").value(), point);
  EXPECT_EQ(r->ReadColumn<std::string>("/point_params/label").value(), label);
  EXPECT_EQ(r->ReadColumn<std::string>("/point_params/param").value(), param);
  const Strings values = r->ReadColumn<std::string>("/point_params/value").value();
  EXPECT_EQ(values, value);
  // Spot checks of the layout itself: the swept value and a default.
  auto at = [&](int64_t p, const std::string& l, const std::string& k) -> std::string {
    for (size_t i = 0; i < point.size(); ++i)
      if (point[i] == p && label[i] == l && param[i] == k) return values.at(i);
    return "<absent>";
  };
  EXPECT_EQ(at(0, "peeploc", "loss"), "squared");
  EXPECT_EQ(at(1, "peeploc", "loss"), "huber");
  EXPECT_EQ(at(1, "wide", "margin_m"), "5");
  EXPECT_EQ(at(0, "wide", "aggregate"), "mean");
  EXPECT_EQ(at(0, "peeploc", "margin_m"), "0");  // peeploc's default

  // Read back, and a sharded sweep merged gives the same bytes.
  auto file = ReadSweepH5(Path("est.h5"));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  for (size_t p = 0; p < 2; ++p) {
    ASSERT_EQ(file->plan.points[p].estimators.size(), 2u);
    for (size_t e = 0; e < 2; ++e) {
      EXPECT_EQ(file->plan.points[p].estimators[e].label, plan->points[p].estimators[e].label);
      EXPECT_EQ(file->plan.points[p].estimators[e].estimator, plan->points[p].estimators[e].estimator);
      EXPECT_EQ(file->plan.points[p].estimators[e].params, plan->points[p].estimators[e].params);
    }
  }
  ASSERT_TRUE(WriteSweepH5(Path("s0.h5"), plan.value(), std::span(runs->data(), 1), 0, 2).ok());
  ASSERT_TRUE(WriteSweepH5(Path("s1.h5"), plan.value(), std::span(runs->data() + 1, 1), 1, 2).ok());
  auto merged = MergeSweepFiles({Path("s1.h5"), Path("s0.h5")});
  ASSERT_TRUE(merged.ok()) << merged.error().ToString();
  ASSERT_TRUE(WriteSweepH5(Path("merged.h5"), merged->plan, merged->runs).ok());
  EXPECT_EQ(ReadBytes(Path("merged.h5")), ReadBytes(Path("est.h5")));

  // A plan without resolved estimators (loaded without a registry): no
  // groups, and such a file (as an older writer's) reads with empty lists.
  SweepPlan unresolved = plan.value();
  for (SweepPoint& p : unresolved.points) p.estimators.clear();
  ASSERT_TRUE(WriteSweepH5(Path("old.h5"), unresolved, runs.value()).ok());
  auto old_reader = io::H5Reader::Open(Path("old.h5"));
  ASSERT_TRUE(old_reader.ok());
  EXPECT_FALSE(old_reader->HasGroup("/point_estimators"));
  EXPECT_FALSE(old_reader->HasGroup("/point_params"));
  auto old = ReadSweepH5(Path("old.h5"));
  ASSERT_TRUE(old.ok()) << old.error().ToString();
  for (const SweepPoint& p : old->plan.points) EXPECT_TRUE(p.estimators.empty());
}

}  // namespace
}  // namespace peeploc::sweep
