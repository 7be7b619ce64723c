// `peeploc sweep --keep-errors` (sweep/errors.h): the kept per-point errors are the
// ones each run's statistics came from, survive part files, sweep.h5 and merging
// exactly, do not depend on the thread count, and leave files without the option
// unchanged byte for byte.
#include "peeploc/sweep/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/temp_dir.h"
#include "peeploc/analysis/stats.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/sweep/runner.h"
#include "peeploc/sweep/table.h"

namespace peeploc::sweep {
namespace {

const std::string kBase = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";

using peeploc::testing::ReadBytes;

// 2 points x 2 replicates of the small example; peeploc maps APs, oracle_naive does not.
class SweepErrorsTest : public peeploc::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const std::string spec = "name: tiny\nbase: " + kBase +
                             "\nreplicates: 2\nestimators: [peeploc, oracle_naive]\n"
                             "grid:\n  crowd.walks: [2, 4]\n";
    auto loaded = LoadSweepText(spec, "tiny.yaml", "");
    ASSERT_TRUE(loaded.ok()) << loaded.error().ToString();
    plan_ = std::move(loaded).value();
  }
  SweepPlan plan_;

  std::vector<RunResult> Run(const SweepPlan& plan, const std::string& name, int threads, bool keep) {
    RunnerOptions options;
    options.threads = threads;
    options.keep_errors = keep;
    auto runs = RunSweep(plan, app::BuiltinRegistry(), Path(name), false, 0, 1, options);
    EXPECT_TRUE(runs.ok()) << runs.error().ToString();
    return runs.ok() ? std::move(runs).value() : std::vector<RunResult>{};
  }
  std::string Write(const SweepPlan& plan, const std::string& name, const std::vector<RunResult>& runs) {
    const auto s = WriteSweepH5(Path(name), plan, runs);
    EXPECT_TRUE(s.ok()) << s.error().ToString();
    return ReadBytes(Path(name));
  }
};

TEST_F(SweepErrorsTest, KeptErrorsAreTheOnesTheStatisticsCameFrom) {
  const SweepPlan& plan = plan_;
  const auto runs = Run(plan, "k.h5", 1, true);
  ASSERT_EQ(runs.size(), 4u);
  size_t ap_blocks = 0;
  for (const auto& r : runs) {
    ASSERT_TRUE(r.has_errors);
    ASSERT_EQ(r.errors_m.size(), r.rows.size());
    for (size_t i = 0; i < r.rows.size(); ++i) {
      for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
        const analysis::ErrorStats& stored = r.rows[i].blocks[b];
        const auto& kept = r.errors_m[i][b];
        ASSERT_EQ(static_cast<int64_t>(kept.size()), stored.count) << r.run << " " << i << " " << b;
        if (kept.empty()) continue;
        ap_blocks += b == 1;
        // Recomputed from the kept errors, every statistic is the stored one, bit for bit.
        const analysis::ErrorStats again = analysis::ComputeErrorStats(kept, stored.discarded);
        EXPECT_EQ(again.median_m, stored.median_m);
        EXPECT_EQ(again.mean_m, stored.mean_m);
        EXPECT_EQ(again.p90_m, stored.p90_m);
        EXPECT_EQ(again.max_m, stored.max_m);
      }
    }
  }
  EXPECT_EQ(ap_blocks, 4u);  // peeploc's AP errors in every run; oracle_naive places none
}

TEST_F(SweepErrorsTest, OneAndTwoThreadsGiveIdenticalBytesAndTheFileReadsBack) {
  const SweepPlan& plan = plan_;
  const std::string one = Write(plan, "one.h5", Run(plan, "one.h5", 1, true));
  const std::string two = Write(plan, "two.h5", Run(plan, "two.h5", 2, true));
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, two);
  // Read back (as `peeploc merge` does) and written again: the same bytes.
  auto file = ReadSweepH5(Path("one.h5"));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  ASSERT_TRUE(file->runs[0].has_errors);
  EXPECT_EQ(Write(plan, "again.h5", file->runs), one);
}

TEST_F(SweepErrorsTest, WithoutTheOptionTheFileIsUnchanged) {
  const SweepPlan& plan = plan_;
  const std::string plain = Write(plan, "plain.h5", Run(plan, "plain.h5", 1, false));
  auto kept = Run(plan, "kept.h5", 1, true);
  const std::string with = Write(plan, "kept.h5", kept);
  EXPECT_GT(with.size(), plain.size());  // the /errors table
  ASSERT_TRUE(MatchKeptErrors(kept, false).ok());
  EXPECT_EQ(Write(plan, "stripped.h5", kept), plain);
  auto file = ReadSweepH5(Path("plain.h5"));
  ASSERT_TRUE(file.ok());
  EXPECT_FALSE(file->runs[0].has_errors);
}

TEST_F(SweepErrorsTest, PartTextKeepsErrorsExactly) {
  RunResult run;
  run.run = 3;
  EstimatorRow row;
  row.estimator = "peeploc";
  row.blocks[0].count = 2;
  run.rows.push_back(row);
  run.has_errors = true;
  run.errors_m.resize(1);
  run.errors_m[0][0] = {1.0 / 3.0, 1e-300};
  const std::string text = SerializeRun(run, "abc");
  EXPECT_NE(text.find("\nerrors\nclient 2 0x1.5555555555555p-2 "), std::string::npos) << text;
  EXPECT_NE(text.find("\nap 0\nend\n"), std::string::npos) << text;
  auto back = ParseRun(text, "p", "abc");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_TRUE(back->has_errors);
  EXPECT_EQ(back->errors_m[0][0], run.errors_m[0][0]);
  EXPECT_EQ(SerializeRun(back.value(), "abc"), text);
  // A part without errors has no section (the format of every earlier part).
  run.has_errors = false;
  EXPECT_EQ(SerializeRun(run, "abc").find("errors"), std::string::npos);
  // A damaged section is refused, naming what is wrong.
  std::string bad = text;
  bad.replace(bad.find("client 2"), 8, "client 3");
  EXPECT_EQ(ParseRun(bad, "p", "abc").error().message, "malformed part file: errors line count differs");
  const std::string cut = text.substr(0, text.find("ap 0"));
  EXPECT_EQ(ParseRun(cut, "p", "abc").error().message, "malformed part file: truncated errors section");
}

TEST_F(SweepErrorsTest, MixedRunsAreRefused) {
  const SweepPlan& plan = plan_;
  auto runs = Run(plan, "m.h5", 1, true);
  ASSERT_EQ(runs.size(), 4u);
  runs[2].has_errors = false;
  runs[2].errors_m.clear();
  const auto s = WriteSweepH5(Path("m.h5"), plan, runs);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "run 0 keeps per-point errors and run 2 does not: sweep every shard with --keep-errors or none");
  const auto resumed = MatchKeptErrors(runs, true);
  ASSERT_FALSE(resumed.ok());
  EXPECT_EQ(resumed.error().message,
            "run 2 was resumed from a part written without --keep-errors; rerun without --resume");
}

}  // namespace
}  // namespace peeploc::sweep
