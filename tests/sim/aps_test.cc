#include "peeploc/sim/aps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "peeploc/sim/building.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {
namespace {

Scenario ScenarioA() {
  Scenario s = DefaultScenario();
  s.building.length_m = 94.17;
  s.building.width_m = 37.4;
  s.aps.counts = {{"asus_rt_ac86u", 6}, {"netgear_r6300v2", 10}};
  return s;
}

TEST(Aps, GeneratedPlacementHonoursSpacingClearanceAndModels) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Result<std::vector<SimAp>> r = PlaceAps(s, b, seed);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    const std::vector<SimAp>& aps = r.value();
    ASSERT_EQ(aps.size(), 16u);
    std::set<std::string> bssids;
    for (size_t j = 0; j < aps.size(); ++j) {
      const SimAp& ap = aps[j];
      // std::map order: the 6 asus first (model index 0), then 10 netgear (1).
      EXPECT_EQ(ap.model_name, j < 6 ? "asus_rt_ac86u" : "netgear_r6300v2");
      EXPECT_EQ(ap.model, j < 6 ? 0 : 1);
      const ApModelConfig& m = s.ap_models.at(ap.model_name);
      EXPECT_GE(ap.processing_ns, m.proc_min_ns);
      EXPECT_LE(ap.processing_ns, m.proc_max_ns);
      EXPECT_EQ(ap.tx_power_dbm, m.tx_power_dbm);
      EXPECT_EQ(ap.z_m, s.aps.height_m);
      EXPECT_GE(ap.beacon_phase_ns, 0);
      EXPECT_LT(ap.beacon_phase_ns, static_cast<int64_t>(s.radio.beacon.interval_ms * 1e6));
      EXPECT_TRUE(b.outline.Contains(ap.position));
      EXPECT_GE(WallClearance(b, ap.position), s.aps.wall_clearance_m);
      for (size_t k = 0; k < j; ++k) {
        EXPECT_GE(Distance(ap.position, aps[k].position), s.aps.min_spacing_m);
      }
      bssids.insert(ap.bssid);
    }
    EXPECT_EQ(bssids.size(), aps.size());
  }
}

TEST(Aps, BssidsAreLocallyAdministeredAndIndexed) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  const std::vector<SimAp> aps = PlaceAps(s, b, 3).value();
  EXPECT_EQ(aps[0].bssid, "02:00:00:00:00:00");
  EXPECT_EQ(aps[15].bssid, "02:00:00:00:00:0f");
}

TEST(Aps, StratifiedOverRooms) {
  // 16 APs over 30 rooms: the first pass visits distinct rooms, so no room
  // holds two (a 4 m spacing always leaves room for the draw in its own room).
  Scenario s = ScenarioA();
  s.aps.min_spacing_m = 4.0;
  const Building b = BuildBuilding(s).value();
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<SimAp> aps = PlaceAps(s, b, seed).value();
    std::vector<int> per_region(b.regions.size(), 0);
    for (const SimAp& ap : aps) {
      for (size_t r = 0; r < b.regions.size(); ++r) {
        if (!b.regions[r].is_corridor && b.regions[r].rect.Contains(ap.position)) ++per_region[r];
      }
    }
    for (int c : per_region) EXPECT_LE(c, 1);
  }
}

TEST(Aps, ProcessingDelayFollowsTruncatedNormal) {
  // Without truncation in reach (bounds at +-8 sigma) the mean over many APs is
  // proc_mean_ns within 4 standard errors sigma / sqrt(n).
  Scenario s = ScenarioA();
  s.aps.min_spacing_m = 0.0;
  s.aps.counts = {{"netgear_r6300v2", 400}};
  const Building b = BuildBuilding(s).value();
  const std::vector<SimAp> aps = PlaceAps(s, b, 11).value();
  const ApModelConfig& m = s.ap_models.at("netgear_r6300v2");
  double sum = 0.0, sum2 = 0.0;
  for (const SimAp& ap : aps) {
    sum += ap.processing_ns;
    sum2 += ap.processing_ns * ap.processing_ns;
  }
  const double n = static_cast<double>(aps.size());
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, m.proc_mean_ns, 4.0 * m.proc_sigma_ns / std::sqrt(n));
  EXPECT_NEAR(sd, m.proc_sigma_ns, 4.0 * m.proc_sigma_ns / std::sqrt(2.0 * n));
  // A tight truncation is honoured.
  s.ap_models["netgear_r6300v2"].proc_min_ns = 10200.0;
  s.ap_models["netgear_r6300v2"].proc_max_ns = 10300.0;
  const std::vector<SimAp> tight = PlaceAps(s, b, 11).value();
  for (const SimAp& ap : tight) {
    EXPECT_GE(ap.processing_ns, 10200.0);
    EXPECT_LE(ap.processing_ns, 10300.0);
  }
}

TEST(Aps, DeterministicForASeedAndDifferentAcrossSeeds) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  const std::vector<SimAp> a = PlaceAps(s, b, 5).value();
  const std::vector<SimAp> c = PlaceAps(s, b, 5).value();
  const std::vector<SimAp> d = PlaceAps(s, b, 6).value();
  ASSERT_EQ(a.size(), c.size());
  for (size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].position, c[j].position);
    EXPECT_EQ(a[j].processing_ns, c[j].processing_ns);
    EXPECT_EQ(a[j].beacon_phase_ns, c[j].beacon_phase_ns);
    EXPECT_EQ(a[j].bssid, c[j].bssid);
  }
  EXPECT_NE(a[0].position, d[0].position);
  EXPECT_NE(a[0].processing_ns, d[0].processing_ns);
}

TEST(Aps, ImpossibleSpacingIsAnError) {
  Scenario s = ScenarioA();
  // 94 x 37 m cannot hold 200 APs 8 m apart (at most about area / (8^2 sqrt(3)/2) = 64).
  s.aps.counts = {{"netgear_r6300v2", 200}};
  const Building b = BuildBuilding(s).value();
  Result<std::vector<SimAp>> r = PlaceAps(s, b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().key, "aps.min_spacing_m");
}

TEST(Aps, ExplicitPlacement) {
  Scenario s = ScenarioA();
  s.aps.placement = ApPlacementKind::kExplicit;
  s.aps.list = {{{10.0, 5.0}, 2.0, "asus_rt_ac86u"}, {{50.0, 30.0}, 3.0, "netgear_r6300v2"}};
  const Building b = BuildBuilding(s).value();
  Result<std::vector<SimAp>> r = PlaceAps(s, b, 1);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r.value().size(), 2u);
  EXPECT_EQ(r.value()[0].position, (Vec2{10.0, 5.0}));
  EXPECT_EQ(r.value()[0].z_m, 2.0);
  EXPECT_EQ(r.value()[1].model, 1);
  s.aps.list[1].model = "linksys";
  r = PlaceAps(s, b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().key, "aps.list[1].model");
  s.aps.list[1].model = "asus_rt_ac86u";
  s.aps.list[1].position = {-3.0, 4.0};
  r = PlaceAps(s, b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().key, "aps.list[1].position");
  EXPECT_EQ(r.error().message, "(-3, 4) is outside the building outline");
}

}  // namespace
}  // namespace peeploc::sim
