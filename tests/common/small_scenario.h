// The small simulated scenario the simulator, interchange and baseline tests
// share, a checked Simulate(), a fixture that simulates it once per suite,
// and the comparisons of two simulated datasets.
#pragma once

#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "common/dataset_compare.h"
#include "peeploc/sim/scenario.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::testing {

// A small corridor-and-rooms building (40 x 20 m) with two APs of each of two
// models (6 m apart at least), three short walks (PDR reset after 30 m) and
// four test points of 3 s: a few seconds of simulated time per walk. Tests
// change the counts they need from here.
inline sim::Scenario SmallScenario(const std::string& name, uint64_t seed) {
  sim::Scenario scenario = sim::DefaultScenario();
  scenario.name = name;
  scenario.text = "name: " + name;
  scenario.seed = seed;
  scenario.building.length_m = 40.0;
  scenario.building.width_m = 20.0;
  scenario.aps.counts = {{"netgear_r6300v2", 2}, {"asus_rt_ac86u", 2}};
  scenario.aps.min_spacing_m = 6.0;
  scenario.crowd.walks = 3;
  scenario.crowd.pdr_limit_m = 30.0;
  scenario.test_points.count = 4;
  scenario.test_points.duration_s = 3.0;
  return scenario;
}

// Simulate() that fails the test (and returns an empty dataset) on an error.
inline Dataset MustSimulate(const sim::Scenario& scenario, const sim::SimulateOptions& options = {},
                            sim::SimulateStats* stats = nullptr) {
  Result<Dataset> result = sim::Simulate(scenario, options, stats);
  EXPECT_TRUE(result.ok()) << (result.ok() ? "" : result.error().ToString());
  if (!result.ok()) return Dataset{};
  return std::move(result).value();
}

// The scenario kMakeScenario() returns, simulated once (default options) for
// all the tests of a suite: simulating is what takes the time.
template <sim::Scenario (*kMakeScenario)()>
class SimulatedOnceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new sim::Scenario(kMakeScenario());
    stats_ = new sim::SimulateStats;
    dataset_ = new Dataset(MustSimulate(*scenario_, {}, stats_));
  }
  static void TearDownTestSuite() {
    delete dataset_;
    delete stats_;
    delete scenario_;
  }
  static inline sim::Scenario* scenario_ = nullptr;
  static inline sim::SimulateStats* stats_ = nullptr;
  static inline Dataset* dataset_ = nullptr;
};

// The crowd rows and their truth, compared exactly.
inline void ExpectSameCrowd(const Dataset& a, const Dataset& b) {
  ExpectSameCrowdRows(a.obs, b.obs);
  ASSERT_TRUE(a.truth.has_value());
  ASSERT_TRUE(b.truth.has_value());
  ExpectSameCrowdTruth(*a.truth, *b.truth);
}

// Everything a crowd row budget must leave alone (APs, walks, trajectories,
// test readings and their truth), compared exactly.
inline void ExpectSameNonCrowd(const Dataset& a, const Dataset& b) {
  ExpectSameNonCrowdRows(a.obs, b.obs);
  ASSERT_TRUE(a.truth.has_value());
  ASSERT_TRUE(b.truth.has_value());
  ExpectSameNonCrowdTruth(*a.truth, *b.truth);
}

// Every field of two simulated datasets (both with truth), compared exactly.
inline void ExpectIdentical(const Dataset& a, const Dataset& b) {
  ASSERT_TRUE(a.truth.has_value());
  ASSERT_TRUE(b.truth.has_value());
  ExpectSameDataset(a, b);
}

}  // namespace peeploc::testing
