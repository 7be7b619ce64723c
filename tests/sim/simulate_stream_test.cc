// The crowd row budget (crowd.max_samples_per_ap, simulate.h): chunked walks,
// per-AP reservoirs, and the guarantee that the budget only ever removes rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "peeploc/sim/scenario.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::sim {
namespace {

// A small corridor-and-rooms building (40 x 20 m) with four APs and a dozen
// short walks: each AP delivers a few hundred crowd rows, several times the
// budgets used below, in well under a second of simulation.
Scenario StreamScenario() {
  Scenario scenario = DefaultScenario();
  scenario.name = "stream";
  scenario.text = "name: stream";
  scenario.seed = 11;
  scenario.building.length_m = 40.0;
  scenario.building.width_m = 20.0;
  scenario.aps.counts = {{"netgear_r6300v2", 2}, {"asus_rt_ac86u", 2}};
  scenario.aps.min_spacing_m = 6.0;
  scenario.crowd.walks = 12;
  scenario.crowd.pdr_limit_m = 30.0;
  scenario.test_points.count = 3;
  scenario.test_points.duration_s = 2.0;
  scenario.fingerprints.training = FingerprintTraining::kNone;
  return scenario;
}

Dataset MustSimulate(const Scenario& scenario, const SimulateOptions& options,
                     SimulateStats* stats = nullptr) {
  Result<Dataset> result = Simulate(scenario, options, stats);
  EXPECT_TRUE(result.ok()) << (result.ok() ? "" : result.error().ToString());
  if (!result.ok()) return Dataset{};
  return std::move(result).value();
}

SimulateOptions Options(int threads, int chunk_walks) {
  SimulateOptions options;
  options.threads = threads;
  options.chunk_walks = chunk_walks;
  return options;
}

// Everything but the crowd rows, compared exactly.
void ExpectSameNonCrowd(const Dataset& a, const Dataset& b) {
  EXPECT_EQ(a.obs.aps.bssid, b.obs.aps.bssid);
  EXPECT_EQ(a.obs.walks.device, b.obs.walks.device);
  EXPECT_EQ(a.obs.walks.start_ns, b.obs.walks.start_ns);
  EXPECT_EQ(a.obs.walks.switch_ns, b.obs.walks.switch_ns);
  EXPECT_EQ(a.obs.walks.end_ns, b.obs.walks.end_ns);
  EXPECT_EQ(a.obs.trajectory.walk, b.obs.trajectory.walk);
  EXPECT_EQ(a.obs.trajectory.time_ns, b.obs.trajectory.time_ns);
  EXPECT_EQ(a.obs.trajectory.est_x_m, b.obs.trajectory.est_x_m);
  EXPECT_EQ(a.obs.trajectory.est_y_m, b.obs.trajectory.est_y_m);
  EXPECT_EQ(a.obs.trajectory.source, b.obs.trajectory.source);
  EXPECT_EQ(a.obs.test_points.device, b.obs.test_points.device);
  EXPECT_EQ(a.obs.test.time_ns, b.obs.test.time_ns);
  EXPECT_EQ(a.obs.test.ap, b.obs.test.ap);
  EXPECT_EQ(a.obs.test.rtt_cycles, b.obs.test.rtt_cycles);
  EXPECT_EQ(a.obs.test.rssi_dbm, b.obs.test.rssi_dbm);
  ASSERT_TRUE(a.truth.has_value());
  ASSERT_TRUE(b.truth.has_value());
  EXPECT_EQ(a.truth->trajectory_x_m, b.truth->trajectory_x_m);
  EXPECT_EQ(a.truth->trajectory_y_m, b.truth->trajectory_y_m);
  EXPECT_EQ(a.truth->test_x_m, b.truth->test_x_m);
  EXPECT_EQ(a.truth->test_y_m, b.truth->test_y_m);
}

void ExpectSameCrowd(const Dataset& a, const Dataset& b) {
  EXPECT_EQ(a.obs.crowd.time_ns, b.obs.crowd.time_ns);
  EXPECT_EQ(a.obs.crowd.walk, b.obs.crowd.walk);
  EXPECT_EQ(a.obs.crowd.est_x_m, b.obs.crowd.est_x_m);
  EXPECT_EQ(a.obs.crowd.est_y_m, b.obs.crowd.est_y_m);
  EXPECT_EQ(a.obs.crowd.ap, b.obs.crowd.ap);
  EXPECT_EQ(a.obs.crowd.rtt_cycles, b.obs.crowd.rtt_cycles);
  EXPECT_EQ(a.obs.crowd.rtt_ns, b.obs.crowd.rtt_ns);
  EXPECT_EQ(a.obs.crowd.rssi_dbm, b.obs.crowd.rssi_dbm);
  ASSERT_TRUE(a.truth.has_value());
  ASSERT_TRUE(b.truth.has_value());
  EXPECT_EQ(a.truth->crowd_x_m, b.truth->crowd_x_m);
  EXPECT_EQ(a.truth->crowd_y_m, b.truth->crowd_y_m);
  EXPECT_EQ(a.truth->crowd_walls, b.truth->crowd_walls);
  EXPECT_EQ(a.truth->crowd_los, b.truth->crowd_los);
}

void ExpectSameCounters(const SimulateStats& a, const SimulateStats& b) {
  EXPECT_EQ(a.crowd_measurements, b.crowd_measurements);
  EXPECT_EQ(a.test_measurements, b.test_measurements);
  EXPECT_EQ(a.frames_sent, b.frames_sent);
  EXPECT_EQ(a.frames_lost, b.frames_lost);
  EXPECT_EQ(a.beacons, b.beacons);
  EXPECT_EQ(a.beacons_below_cutoff, b.beacons_below_cutoff);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.crowd_rows_per_ap, b.crowd_rows_per_ap);
}

// The unbudgeted run (K = 0, today's path), shared by the tests.
class SimulateStream : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(StreamScenario());
    full_stats_ = new SimulateStats;
    full_ = new Dataset(MustSimulate(*scenario_, Options(1, 64), full_stats_));
  }
  static void TearDownTestSuite() {
    delete full_;
    delete full_stats_;
    delete scenario_;
  }
  static Scenario Budgeted(int budget) {
    Scenario s = *scenario_;
    s.crowd.max_samples_per_ap = budget;
    return s;
  }
  static Scenario* scenario_;
  static SimulateStats* full_stats_;
  static Dataset* full_;
};
Scenario* SimulateStream::scenario_ = nullptr;
SimulateStats* SimulateStream::full_stats_ = nullptr;
Dataset* SimulateStream::full_ = nullptr;

constexpr int kBudget = 40;

TEST_F(SimulateStream, UnbudgetedRunCountsRowsPerAp) {
  const std::vector<int64_t>& per_ap = full_stats_->crowd_rows_per_ap;
  ASSERT_EQ(per_ap.size(), full_->obs.aps.size());
  std::vector<int64_t> counted(per_ap.size(), 0);
  for (int32_t ap : full_->obs.crowd.ap) ++counted[static_cast<size_t>(ap)];
  EXPECT_EQ(per_ap, counted);
  EXPECT_EQ(full_stats_->crowd_rows_kept, static_cast<int64_t>(full_->obs.crowd.size()));
  EXPECT_EQ(full_stats_->crowd_measurements, static_cast<int64_t>(full_->obs.crowd.size()));
  // The scenario is meant to overflow the budget for most APs.
  int overflowing = 0;
  for (int64_t n : per_ap) overflowing += n > 4 * kBudget ? 1 : 0;
  EXPECT_GE(overflowing, 2);
}

// Every delivered frame is one row: bench/scale_run.sh derives the crowd count
// of a budgeted run from `peeploc simulate`'s frame counters this way.
TEST_F(SimulateStream, DeliveredFramesAreCrowdPlusTestRows) {
  EXPECT_EQ(full_stats_->frames_sent - full_stats_->frames_lost,
            full_stats_->crowd_measurements + full_stats_->test_measurements);
}

// A budget above every AP's row count keeps everything: the chunked path offers
// exactly the unbudgeted rows, in the unbudgeted order, with the same tables.
TEST_F(SimulateStream, BudgetAboveEveryApCountReproducesTheUnbudgetedDataset) {
  const int64_t most = *std::max_element(full_stats_->crowd_rows_per_ap.begin(),
                                         full_stats_->crowd_rows_per_ap.end());
  for (const SimulateOptions& options : {Options(1, 64), Options(2, 5)}) {
    SimulateStats stats;
    const Dataset d = MustSimulate(Budgeted(static_cast<int>(most)), options, &stats);
    ExpectSameNonCrowd(d, *full_);
    ExpectSameCrowd(d, *full_);
    ExpectSameCounters(stats, *full_stats_);
    EXPECT_EQ(stats.crowd_rows_kept, full_stats_->crowd_rows_kept);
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
  ExpectSameCounters(stats, *full_stats_);
  ExpectSameNonCrowd(d, *full_);
  const std::vector<int64_t>& n_ap = full_stats_->crowd_rows_per_ap;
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
  const CrowdTable& f = full_->obs.crowd;
  const Truth& tc = *d.truth;
  const Truth& tf = *full_->truth;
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
  const size_t n_aps = full_->obs.aps.size();
  std::vector<std::vector<double>> all(n_aps), sample(n_aps);
  for (size_t i = 0; i < full_->obs.crowd.size(); ++i) {
    all[static_cast<size_t>(full_->obs.crowd.ap[i])].push_back(
        static_cast<double>(full_->obs.crowd.time_ns[i]));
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
  EXPECT_EQ(stats.crowd_measurements, full_stats_->crowd_measurements);
  EXPECT_EQ(stats.frames_sent, full_stats_->frames_sent);
  ExpectSameNonCrowd(d, *full_);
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
