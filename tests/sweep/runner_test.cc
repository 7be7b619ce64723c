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

}  // namespace
}  // namespace peeploc::sweep
