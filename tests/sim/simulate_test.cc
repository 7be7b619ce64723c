#include "peeploc/sim/simulate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "peeploc/core/units.h"
#include "peeploc/core/version.h"
#include "common/small_scenario.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {
namespace {

using ::peeploc::testing::ExpectIdentical;
using ::peeploc::testing::MustSimulate;

// The shared small scenario (tests/common/small_scenario.h): 40 x 20 m, four
// APs, three walks and four test points.
Scenario SmallScenario() { return ::peeploc::testing::SmallScenario("small", 5); }

class SimulateSmall : public ::peeploc::testing::SimulatedOnceTest<SmallScenario> {};

TEST_F(SimulateSmall, TablesAreAlignedAndMetaIsFilled) {
  const Observations& obs = dataset_->obs;
  ASSERT_TRUE(dataset_->truth.has_value());
  const Truth& truth = *dataset_->truth;
  EXPECT_EQ(obs.meta.scenario_name, "small");
  EXPECT_EQ(obs.meta.scenario_text, "name: small");
  EXPECT_EQ(obs.meta.seed, 5u);
  EXPECT_EQ(obs.meta.software_version, SoftwareVersion());
  EXPECT_EQ(obs.meta.source, "simulated");
  EXPECT_EQ(obs.world.bounds.max.x, 40.0);
  EXPECT_FALSE(obs.world.walls.empty());
  EXPECT_FALSE(obs.world.entrances.empty());
  EXPECT_EQ(obs.aps.size(), 4u);
  EXPECT_EQ(truth.aps.size(), 4u);
  EXPECT_EQ(truth.ap_model_names.size(), 2u);
  EXPECT_EQ(obs.device_names, std::vector<std::string>{"esp32s3_pair"});
  EXPECT_EQ(truth.device_offset_ns.size(), 1u);

  const size_t n = obs.crowd.size();
  ASSERT_GT(n, 0u);
  for (size_t len : {obs.crowd.walk.size(), obs.crowd.est_x_m.size(), obs.crowd.est_y_m.size(),
                     obs.crowd.ap.size(), obs.crowd.rtt_cycles.size(), obs.crowd.rtt_ns.size(),
                     obs.crowd.rssi_dbm.size(), truth.crowd_x_m.size(), truth.crowd_y_m.size(),
                     truth.crowd_walls.size(), truth.crowd_los.size()}) {
    EXPECT_EQ(len, n);
  }
  EXPECT_EQ(obs.walks.size(), 3u);
  EXPECT_EQ(truth.trajectory_x_m.size(), obs.trajectory.size());
  EXPECT_EQ(obs.test_points.size(), 4u);
  EXPECT_EQ(truth.test_x_m.size(), 4u);
  EXPECT_EQ(truth.test_walls.size(), obs.test.size());
  EXPECT_EQ(stats_->crowd_measurements, static_cast<int64_t>(n));
  EXPECT_EQ(stats_->test_measurements, static_cast<int64_t>(obs.test.size()));
  // Delivered frames include those of discarded test candidates.
  EXPECT_GE(stats_->frames_sent - stats_->frames_lost,
            stats_->crowd_measurements + stats_->test_measurements);
  EXPECT_GT(stats_->beacons, 0);
  EXPECT_GT(stats_->events, stats_->frames_sent / (1 + scenario_->radio.ranging.max_retries));

  // Crowd rows lie inside their walk's window, in walk order, times increasing.
  for (size_t i = 0; i < n; ++i) {
    const auto w = static_cast<size_t>(obs.crowd.walk[i]);
    EXPECT_GE(obs.crowd.time_ns[i], obs.walks.start_ns[w]);
    EXPECT_LT(obs.crowd.time_ns[i], obs.walks.end_ns[w]);
    if (i > 0) {
      EXPECT_GE(obs.crowd.time_ns[i], obs.crowd.time_ns[i - 1]);
    }
    EXPECT_EQ(obs.crowd.rtt_ns[i], CyclesToNs(obs.crowd.rtt_cycles[i]));
    EXPECT_EQ(truth.crowd_los[i], truth.crowd_walls[i] == 0 ? 1 : 0);
  }
  for (size_t w = 1; w < obs.walks.size(); ++w) {
    EXPECT_GT(obs.walks.start_ns[w], obs.walks.end_ns[w - 1]);
  }
}

TEST_F(SimulateSmall, NoApExceedsItsMeasurementRatePerInterval) {
  const Observations& obs = dataset_->obs;
  const auto interval_ns = static_cast<int64_t>(scenario_->radio.ranging.interval_ms * 1e6);
  const int cap = static_cast<int>(std::floor(scenario_->radio.ranging.max_rate_hz *
                                              scenario_->radio.ranging.interval_ms * 1e-3));
  std::map<std::tuple<int32_t, int32_t, int64_t>, int> count;  // (walk, ap, interval)
  for (size_t i = 0; i < obs.crowd.size(); ++i) {
    ++count[{obs.crowd.walk[i], obs.crowd.ap[i], obs.crowd.time_ns[i] / interval_ns}];
  }
  for (size_t i = 0; i < obs.test.size(); ++i) {
    ++count[{-1 - obs.test.point[i], obs.test.ap[i], obs.test.time_ns[i] / interval_ns}];
  }
  ASSERT_FALSE(count.empty());
  for (const auto& [key, n] : count) EXPECT_LE(n, cap);
  // Overall per AP per phone: at most max_rate_hz over the walk's duration.
  std::map<std::pair<int32_t, int32_t>, int> per_walk_ap;
  for (size_t i = 0; i < obs.crowd.size(); ++i) ++per_walk_ap[{obs.crowd.walk[i], obs.crowd.ap[i]}];
  for (const auto& [key, n] : per_walk_ap) {
    const auto w = static_cast<size_t>(key.first);
    const double duration_s = NsToS(obs.walks.end_ns[w] - obs.walks.start_ns[w]);
    EXPECT_LE(n, scenario_->radio.ranging.max_rate_hz * (duration_s + 1.0));
  }
}

TEST_F(SimulateSmall, TestPointsHearAtLeastMinApsAndAreInsideTheBuilding) {
  const Observations& obs = dataset_->obs;
  const Truth& truth = *dataset_->truth;
  std::vector<std::set<int32_t>> heard(obs.test_points.size());
  for (size_t i = 0; i < obs.test.size(); ++i) {
    heard[static_cast<size_t>(obs.test.point[i])].insert(obs.test.ap[i]);
    EXPECT_GE(obs.test.time_ns[i], 0);
    EXPECT_LT(obs.test.time_ns[i], SToNs(scenario_->test_points.duration_s));
  }
  for (size_t k = 0; k < heard.size(); ++k) {
    EXPECT_GE(heard[k].size(), 3u) << "point " << k;
    EXPECT_TRUE(obs.world.bounds.Contains({truth.test_x_m[k], truth.test_y_m[k]}));
  }
  EXPECT_GE(obs.test_points.discarded, 0);
}

TEST_F(SimulateSmall, CrowdPositionsAreTheEstimatesNotTheTruth) {
  const Observations& obs = dataset_->obs;
  const Truth& truth = *dataset_->truth;
  // Before and after the PDR switch the estimate differs from the truth (GPS
  // error of ~2 m, then PDR drift); it is never the truth copied.
  size_t differing = 0;
  size_t after_switch = 0;
  for (size_t i = 0; i < obs.crowd.size(); ++i) {
    const auto w = static_cast<size_t>(obs.crowd.walk[i]);
    const double dx = obs.crowd.est_x_m[i] - truth.crowd_x_m[i];
    const double dy = obs.crowd.est_y_m[i] - truth.crowd_y_m[i];
    if (std::hypot(dx, dy) > 1e-6) ++differing;
    if (obs.walks.switch_ns[w] >= 0 && obs.crowd.time_ns[i] > obs.walks.switch_ns[w]) {
      ++after_switch;
      EXPECT_GT(std::hypot(dx, dy), 1e-6) << "row " << i;
    }
  }
  EXPECT_GT(after_switch, 0u);
  EXPECT_EQ(differing, obs.crowd.size());
}

TEST_F(SimulateSmall, SameSeedIsIdenticalAndThreadCountDoesNotMatter) {
  SimulateOptions two;
  two.threads = 2;
  const Dataset again = MustSimulate(*scenario_, two);
  ExpectIdentical(*dataset_, again);
}

TEST_F(SimulateSmall, DifferentSeedsDiffer) {
  SimulateOptions other;
  other.seed = 6;
  const Dataset d = MustSimulate(*scenario_, other);
  EXPECT_EQ(d.obs.meta.seed, 6u);
  EXPECT_NE(d.obs.crowd.rtt_cycles, dataset_->obs.crowd.rtt_cycles);
  EXPECT_NE(d.truth->aps.x_m, dataset_->truth->aps.x_m);
}

TEST_F(SimulateSmall, CountingOnlyKeepsNoCrowdRowsButTheSameCounts) {
  SimulateOptions counting;
  counting.keep_crowd_rows = false;
  SimulateStats stats;
  const Dataset d = MustSimulate(*scenario_, counting, &stats);
  EXPECT_EQ(d.obs.crowd.size(), 0u);
  EXPECT_EQ(d.truth->crowd_x_m.size(), 0u);
  EXPECT_EQ(stats.crowd_measurements, stats_->crowd_measurements);
  EXPECT_EQ(stats.frames_sent, stats_->frames_sent);
  EXPECT_EQ(d.obs.test.rtt_cycles, dataset_->obs.test.rtt_cycles);
  EXPECT_EQ(d.obs.walks.end_ns, dataset_->obs.walks.end_ns);
}

// radio.nlos.scale 0 removes the physical excess without touching a random
// stream: the data equal those of the "none" model bit for bit. Scale 1 (the
// default) is the calibrated model itself: the fixture's dataset.
TEST_F(SimulateSmall, NlosScaleZeroIsTheNoneModelAndScaleOneTheDefault) {
  Scenario none = SmallScenario();
  none.radio.nlos.model = NlosModelKind::kNone;
  Scenario zero = SmallScenario();
  zero.radio.nlos.scale = 0.0;
  ExpectIdentical(MustSimulate(zero), MustSimulate(none));
  Scenario one = SmallScenario();
  one.radio.nlos.scale = 1.0;
  ExpectIdentical(MustSimulate(one), *dataset_);
  // And scale 2 moves the ranging data (the test would pass on a no-op knob
  // otherwise).
  Scenario doubled = SmallScenario();
  doubled.radio.nlos.scale = 2.0;
  const Dataset d = MustSimulate(doubled);
  ASSERT_EQ(d.obs.crowd.rtt_cycles.size(), dataset_->obs.crowd.rtt_cycles.size());
  EXPECT_NE(d.obs.crowd.rtt_cycles, dataset_->obs.crowd.rtt_cycles);
}

TEST(Simulate, CutoffAtZeroDbmMeansNoMeasurementsAndTestPointsFail) {
  Scenario scenario = SmallScenario();
  scenario.radio.beacon.cutoff_dbm = 0.0;  // no beacon is ever that strong
  scenario.test_points.max_candidates = 20;
  SimulateStats stats;
  const Result<Dataset> result = Simulate(scenario, {}, &stats);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().key, "test_points.max_candidates");
  EXPECT_EQ(result.error().message,
            "only 0 of 4 test points hear >= 3 APs after 20 candidates");
  // The stats still describe the work done: beacons, none usable, no frames.
  EXPECT_EQ(stats.crowd_measurements, 0);
  EXPECT_EQ(stats.frames_sent, 0);
  EXPECT_GT(stats.beacons_below_cutoff, 0);
  EXPECT_LE(stats.beacons_below_cutoff, stats.beacons);
}

TEST(Simulate, DiscardedCandidatesAreCountedWhenFewApsAreHeard) {
  // A long building with two APs at one end: far candidates hear fewer than 3.
  Scenario scenario = SmallScenario();
  scenario.building.length_m = 120.0;
  scenario.crowd.walks = 1;
  scenario.aps.placement = ApPlacementKind::kExplicit;
  scenario.aps.counts.clear();
  scenario.aps.list = {{{3.0, 4.0}, 2.5, "netgear_r6300v2"},
                       {{10.0, 16.0}, 2.5, "netgear_r6300v2"},
                       {{16.0, 4.0}, 2.5, "asus_rt_ac86u"}};
  scenario.test_points.count = 3;
  scenario.test_points.min_aps = 3;
  const Dataset d = MustSimulate(scenario);
  EXPECT_EQ(d.obs.test_points.size(), 3u);
  EXPECT_GT(d.obs.test_points.discarded, 0);
  for (size_t k = 0; k < 3; ++k) EXPECT_LT(d.truth->test_x_m[k], 60.0);
}

}  // namespace
}  // namespace peeploc::sim
