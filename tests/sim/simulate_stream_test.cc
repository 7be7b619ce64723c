// The crowd row budget (crowd.max_samples_per_ap, simulate.h): chunked walks,
// per-AP reservoirs, and the guarantee that the budget only ever removes rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "common/small_scenario.h"
#include "peeploc/sim/scenario.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::sim {
namespace {

using ::peeploc::testing::ExpectSameCrowd;
using ::peeploc::testing::ExpectSameNonCrowd;
using ::peeploc::testing::MustSimulate;

// The shared small building (tests/common/small_scenario.h) with a dozen short
// walks: each AP delivers a few hundred crowd rows, several times the budgets
// used below, in well under a second of simulation.
Scenario StreamScenario() {
  Scenario scenario = ::peeploc::testing::SmallScenario("stream", 11);
  scenario.crowd.walks = 12;
  scenario.test_points.count = 3;
  scenario.test_points.duration_s = 2.0;
  scenario.fingerprints.training = FingerprintTraining::kNone;
  return scenario;
}

SimulateOptions Options(int threads, int chunk_walks) {
  SimulateOptions options;
  options.threads = threads;
  options.chunk_walks = chunk_walks;
  return options;
}

// The counters a crowd row budget must leave alone.
void ExpectSameCounters(const SimulateStats& a, const SimulateStats& b) {
  using ::peeploc::testing::Column;
  using S = SimulateStats;
  ::peeploc::testing::ExpectSameColumns(
      "stats", a, b, Column{"crowd_measurements", &S::crowd_measurements},
      Column{"test_measurements", &S::test_measurements}, Column{"frames_sent", &S::frames_sent},
      Column{"frames_lost", &S::frames_lost}, Column{"beacons", &S::beacons},
      Column{"beacons_below_cutoff", &S::beacons_below_cutoff}, Column{"events", &S::events},
      Column{"crowd_rows_per_ap", &S::crowd_rows_per_ap});
}

// The unbudgeted run (K = 0, today's path; the default options are 1 thread,
// chunks of 64 walks), shared by the tests.
class SimulateStream : public ::peeploc::testing::SimulatedOnceTest<StreamScenario> {
 protected:
  static Scenario Budgeted(int budget) {
    Scenario s = *scenario_;
    s.crowd.max_samples_per_ap = budget;
    return s;
  }
};

constexpr int kBudget = 40;

TEST_F(SimulateStream, UnbudgetedRunCountsRowsPerAp) {
  const std::vector<int64_t>& per_ap = stats_->crowd_rows_per_ap;
  ASSERT_EQ(per_ap.size(), dataset_->obs.aps.size());
  std::vector<int64_t> counted(per_ap.size(), 0);
  for (int32_t ap : dataset_->obs.crowd.ap) ++counted[static_cast<size_t>(ap)];
  EXPECT_EQ(per_ap, counted);
  EXPECT_EQ(stats_->crowd_rows_kept, static_cast<int64_t>(dataset_->obs.crowd.size()));
  EXPECT_EQ(stats_->crowd_measurements, static_cast<int64_t>(dataset_->obs.crowd.size()));
  // The scenario is meant to overflow the budget for most APs.
  int overflowing = 0;
  for (int64_t n : per_ap) overflowing += n > 4 * kBudget ? 1 : 0;
  EXPECT_GE(overflowing, 2);
}

// Every delivered frame is one row: bench/scale_run.sh derives the crowd count
// of a budgeted run from `peeploc simulate`'s frame counters this way.
TEST_F(SimulateStream, DeliveredFramesAreCrowdPlusTestRows) {
  EXPECT_EQ(stats_->frames_sent - stats_->frames_lost,
            stats_->crowd_measurements + stats_->test_measurements);
}

// A budget above every AP's row count keeps everything: the chunked path offers
// exactly the unbudgeted rows, in the unbudgeted order, with the same tables.
TEST_F(SimulateStream, BudgetAboveEveryApCountReproducesTheUnbudgetedDataset) {
  const int64_t most = *std::max_element(stats_->crowd_rows_per_ap.begin(),
                                         stats_->crowd_rows_per_ap.end());
  for (const SimulateOptions& options : {Options(1, 64), Options(2, 5)}) {
    SimulateStats stats;
    const Dataset d = MustSimulate(Budgeted(static_cast<int>(most)), options, &stats);
    ExpectSameNonCrowd(d, *dataset_);
    ExpectSameCrowd(d, *dataset_);
    ExpectSameCounters(stats, *stats_);
    EXPECT_EQ(stats.crowd_rows_kept, stats_->crowd_rows_kept);
  }
}

TEST_F(SimulateStream, SampleDoesNotDependOnThreadsOrChunkSize) {
  SimulateStats base_stats;
  const Dataset base = MustSimulate(Budgeted(kBudget), Options(1, 64), &base_stats);
  for (const SimulateOptions& options : {Options(2, 64), Options(1, 1), Options(2, 5)}) {
    SimulateStats stats;
    const Dataset d = MustSimulate(Budgeted(kBudget), options, &stats);
    ExpectSameNonCrowd(d, base);
    ExpectSameCrowd(d, base);
    ExpectSameCounters(stats, base_stats);
  }
}

TEST_F(SimulateStream, EachApKeepsMinOfBudgetAndItsRowsOutOfTheUnbudgetedOnes) {
  SimulateStats stats;
  const Dataset d = MustSimulate(Budgeted(kBudget), Options(2, 5), &stats);
  // Counters are those of the unbudgeted run: the budget only drops rows.
  ExpectSameCounters(stats, *stats_);
  ExpectSameNonCrowd(d, *dataset_);
  const std::vector<int64_t>& n_ap = stats_->crowd_rows_per_ap;
  std::vector<int64_t> kept(n_ap.size(), 0);
  for (int32_t ap : d.obs.crowd.ap) ++kept[static_cast<size_t>(ap)];
  int64_t total = 0;
  for (size_t j = 0; j < n_ap.size(); ++j) {
    EXPECT_EQ(kept[j], std::min<int64_t>(kBudget, n_ap[j])) << "AP " << j;
    total += kept[j];
  }
  EXPECT_EQ(stats.crowd_rows_kept, total);
  EXPECT_EQ(static_cast<int64_t>(d.obs.crowd.size()), total);

  // The kept rows are unbudgeted rows, whole and in their original order: walk
  // the full table once, matching each kept row to the next identical one.
  const CrowdTable& c = d.obs.crowd;
  const CrowdTable& f = dataset_->obs.crowd;
  const Truth& tc = *d.truth;
  const Truth& tf = *dataset_->truth;
  size_t next = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    while (next < f.size() && !(f.time_ns[next] == c.time_ns[i] && f.ap[next] == c.ap[i])) ++next;
    ASSERT_LT(next, f.size()) << "kept row " << i << " is not a later unbudgeted row";
    EXPECT_EQ(c.walk[i], f.walk[next]);
    EXPECT_EQ(c.est_x_m[i], f.est_x_m[next]);
    EXPECT_EQ(c.est_y_m[i], f.est_y_m[next]);
    EXPECT_EQ(c.rtt_cycles[i], f.rtt_cycles[next]);
    EXPECT_EQ(c.rtt_ns[i], f.rtt_ns[next]);
    EXPECT_EQ(c.rssi_dbm[i], f.rssi_dbm[next]);
    EXPECT_EQ(tc.crowd_x_m[i], tf.crowd_x_m[next]);
    EXPECT_EQ(tc.crowd_y_m[i], tf.crowd_y_m[next]);
    EXPECT_EQ(tc.crowd_walls[i], tf.crowd_walls[next]);
    EXPECT_EQ(tc.crowd_los[i], tf.crowd_los[next]);
    ++next;
  }
}

// A uniform sample of K of an AP's N rows (without replacement) has a mean time
// with standard error sd / sqrt(K) * sqrt((N - K) / (N - 1)) around the mean of
// all N; a sample biased to the first (or last) rows misses by many of those.
TEST_F(SimulateStream, KeptRowsAreAUniformSampleOfEachAp) {
  const Dataset d = MustSimulate(Budgeted(kBudget), Options(1, 3));
  const size_t n_aps = dataset_->obs.aps.size();
  std::vector<std::vector<double>> all(n_aps), sample(n_aps);
  for (size_t i = 0; i < dataset_->obs.crowd.size(); ++i) {
    all[static_cast<size_t>(dataset_->obs.crowd.ap[i])].push_back(
        static_cast<double>(dataset_->obs.crowd.time_ns[i]));
  }
  for (size_t i = 0; i < d.obs.crowd.size(); ++i) {
    sample[static_cast<size_t>(d.obs.crowd.ap[i])].push_back(
        static_cast<double>(d.obs.crowd.time_ns[i]));
  }
  int checked = 0;
  for (size_t j = 0; j < n_aps; ++j) {
    const double n = static_cast<double>(all[j].size());
    if (n <= 2.0 * kBudget) continue;
    double mean = 0.0;
    for (double t : all[j]) mean += t;
    mean /= n;
    double var = 0.0;
    for (double t : all[j]) var += (t - mean) * (t - mean);
    var /= n;
    ASSERT_EQ(sample[j].size(), static_cast<size_t>(kBudget));
    double sample_mean = 0.0;
    for (double t : sample[j]) sample_mean += t;
    sample_mean /= kBudget;
    const double se = std::sqrt(var / kBudget) * std::sqrt((n - kBudget) / (n - 1.0));
    EXPECT_LT(std::abs(sample_mean - mean), 4.0 * se) << "AP " << j;
    // The first K rows (what a plain cap would keep) are far from the mean:
    // the check above can tell a reservoir from a cap.
    double head_mean = 0.0;
    for (int k = 0; k < kBudget; ++k) head_mean += all[j][static_cast<size_t>(k)];
    head_mean /= kBudget;
    EXPECT_GT(std::abs(head_mean - mean), 4.0 * se) << "AP " << j;
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST_F(SimulateStream, WithoutKeptRowsTheBudgetedRunStillCounts) {
  SimulateOptions options = Options(2, 5);
  options.keep_crowd_rows = false;
  SimulateStats stats;
  const Dataset d = MustSimulate(Budgeted(kBudget), options, &stats);
  EXPECT_EQ(d.obs.crowd.size(), 0u);
  EXPECT_EQ(stats.crowd_rows_kept, 0);
  EXPECT_TRUE(stats.crowd_rows_per_ap.empty());
  EXPECT_EQ(stats.crowd_measurements, stats_->crowd_measurements);
  EXPECT_EQ(stats.frames_sent, stats_->frames_sent);
  ExpectSameNonCrowd(d, *dataset_);
}

TEST(ScenarioLoader, MaxSamplesPerApIsLoadedAndRangeChecked) {
  // The key is on line 6; the APs follow it.
  const std::string base = "name: s\nbuilding:\n  length_m: 40\n  width_m: 20\ncrowd:\n";
  const std::string aps = "aps:\n  counts:\n    netgear_r6300v2: 4\n";
  auto ok = LoadScenarioText(base + "  max_samples_per_ap: 2000\n" + aps, "s.yaml");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ(ok.value().crowd.max_samples_per_ap, 2000);
  auto unset = LoadScenarioText(base + "  walks: 3\n" + aps, "s.yaml");
  ASSERT_TRUE(unset.ok()) << unset.error().ToString();
  EXPECT_EQ(unset.value().crowd.max_samples_per_ap, 0);
  auto negative = LoadScenarioText(base + "  max_samples_per_ap: -1\n" + aps, "s.yaml");
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().ToString(), "s.yaml:6:23: crowd.max_samples_per_ap: must be >= 0, got -1");
  auto fraction = LoadScenarioText(base + "  max_samples_per_ap: 2.5\n" + aps, "s.yaml");
  ASSERT_FALSE(fraction.ok());
  EXPECT_EQ(fraction.error().ToString(),
            "s.yaml:6:23: crowd.max_samples_per_ap: expected an integer, got \"2.5\"");
}

}  // namespace
}  // namespace peeploc::sim
