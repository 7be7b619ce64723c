// The multi-floor path of peeploc (estimators/floor_fit.h, issue 19) on
// synthetic data from its own model: noise-free 3-D recovery of the APs and
// their floors, the crowd's floors from the barometer, the floor-deciding
// client fix, the barometer-only floor hit rate against its closed form, and a
// single-floor dataset never entering the floor path.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "common/three_floor_data.h"
#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/floor_fit.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"

namespace peeploc::est {
namespace {

using namespace test_floors;  // kFloorH, kBase, kAps, ThreeFloorCrowd, AddTestPoints

TEST(FloorFit, CrowdFloorsFromTheBarometer) {
  std::vector<int32_t> truth;
  const Observations obs = ThreeFloorCrowd(&truth);
  EXPECT_EQ(CrowdFloors(obs), truth);
  EXPECT_EQ(NearestFloor(kBase, 1.74), 0);
  EXPECT_EQ(NearestFloor(kBase, 1.76), 1);
  EXPECT_EQ(NearestFloor(kBase, 100.0), 2);
  // Without barometer heights every row is on the ground floor.
  Observations no_baro = obs;
  no_baro.floors.trajectory_baro_height_m.clear();
  EXPECT_EQ(CrowdFloors(no_baro), std::vector<int32_t>(truth.size(), 0));
}

// Noise-free data from the model: the 3-D fit recovers every AP's position,
// offset and floor to solver precision, and the slope is 2/c; the floor-
// deciding fix puts each test point on its floor and position, even with a
// barometer a whole floor off (the ranging likelihood overrules a broad prior).
TEST(FloorFit, NoiseFreeRecoveryInThreeDimensions) {
  std::vector<int32_t> truth;
  Observations obs = ThreeFloorCrowd(&truth);
  const std::vector<std::array<double, 3>> points = {
      {10.0, 10.0, 0}, {20.0, 12.0, 1}, {14.0, 4.0, 2}, {26.0, 17.0, 1}, {3.0, 18.0, 2}};
  AddTestPoints(&obs, points, 0.0);
  Registry registry;
  RegisterBuiltinEstimators(registry);
  auto builder = registry.CreateBuilder("peeploc", {});
  ASSERT_TRUE(builder.ok()) << builder.error().ToString();
  auto map = builder.value()->Build(obs, nullptr);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  ASSERT_EQ(map->aps.size(), kAps.size());
  for (size_t j = 0; j < kAps.size(); ++j) {
    const MappedAp& a = map->aps[j];
    SCOPED_TRACE("AP " + std::to_string(j));
    ASSERT_EQ(a.status, FitStatus::kConverged);
    EXPECT_EQ(a.floor, kAps[j].floor);
    EXPECT_NEAR(a.z_m, kBase[kAps[j].floor] + kApHeightM, 1e-12);
    EXPECT_NEAR(a.x_m, kAps[j].x, 1e-4);
    EXPECT_NEAR(a.y_m, kAps[j].y, 1e-4);
    EXPECT_NEAR(a.offset_ns, kAps[j].offset_ns, 1e-3);
    EXPECT_NEAR(a.model.slope_ns_per_m, kTwoOverC_ns_per_m, 1e-6);
  }
  EXPECT_NE(map->provenance.data.find("3 floors"), std::string::npos) << map->provenance.data;
  {  // Without RSSI the least slant-range cost decides the floor: the same map.
    Observations no_rssi = obs;
    no_rssi.crowd.rssi_dbm.clear();
    auto cost_map = builder.value()->Build(no_rssi, nullptr);
    ASSERT_TRUE(cost_map.ok()) << cost_map.error().ToString();
    for (size_t j = 0; j < kAps.size(); ++j) {
      EXPECT_EQ(cost_map->aps[j].floor, kAps[j].floor) << j;
      EXPECT_NEAR(cost_map->aps[j].x_m, kAps[j].x, 1e-4) << j;
      EXPECT_NEAR(cost_map->aps[j].y_m, kAps[j].y, 1e-4) << j;
    }
  }

  auto locator = registry.CreateLocator("peeploc", {});
  ASSERT_TRUE(locator.ok());
  for (const double baro_error_m : {0.0, kFloorH}) {
    SCOPED_TRACE("barometer error " + std::to_string(baro_error_m));
    Observations o = obs;
    o.floors.test_baro_height_m.clear();
    o.test_points.device.clear();
    o.test = {};
    AddTestPoints(&o, points, baro_error_m);
    std::vector<ClientFix> fixes;
    if (baro_error_m == 0.0) {
      auto r = locator.value()->Locate(map.value(), o);
      ASSERT_TRUE(r.ok()) << r.error().ToString();
      fixes = r.value();
    } else {  // a broad prior (10 floors): ranging decides
      FloorLocateOptions options;
      options.bounds = o.world.bounds;
      options.baro_sigma_m = 10.0 * kFloorH;
      auto r = LocateFloors(map.value(), o, options);
      ASSERT_TRUE(r.ok()) << r.error().ToString();
      fixes = r.value();
    }
    ASSERT_EQ(fixes.size(), points.size());
    for (size_t p = 0; p < points.size(); ++p) {
      SCOPED_TRACE("point " + std::to_string(p));
      ASSERT_EQ(fixes[p].status, FitStatus::kConverged);
      EXPECT_EQ(fixes[p].floor, static_cast<int32_t>(points[p][2]));
      EXPECT_NEAR(fixes[p].x_m, points[p][0], 1e-4);
      EXPECT_NEAR(fixes[p].y_m, points[p][1], 1e-4);
      EXPECT_NEAR(fixes[p].z_m, kBase[fixes[p].floor] + kPhoneHeightM, 1e-12);
    }
  }
}

// The mounting heights are the data's (/floors ap_height_m, phone_height_m;
// the simulator writes aps.height_m and client.height_m): a noise-free crowd
// with APs 3.2 m and phones 1.75 m above their floor (the paper scenarios'
// helmet height) is recovered exactly at those heights; the same readings
// taken with the default 2.5 m / 1.3 m are fitted to a wrong geometry.
TEST(FloorFit, MountingHeightsAreTheData) {
  std::vector<int32_t> truth;
  Observations obs = ThreeFloorCrowd(&truth, 3.2, 1.75);
  const std::vector<std::array<double, 3>> points = {{10.0, 10.0, 0}, {20.0, 12.0, 1}, {14.0, 4.0, 2}};
  AddTestPoints(&obs, points, 0.0);
  Registry registry;
  RegisterBuiltinEstimators(registry);
  // The `peeploc` pair end to end; its output keeps the map it located with.
  const auto run = [&](const Observations& o) {
    auto e = registry.Create("peeploc", {});
    PEEPLOC_CHECK(e.ok(), "create peeploc");
    auto out = e.value()->Run(o, nullptr);
    PEEPLOC_CHECK(out.ok() && out->map.has_value(), out.ok() ? "no map" : out.error().ToString());
    return std::move(out).value();
  };
  const EstimatorOutput out = run(obs);
  for (size_t j = 0; j < kAps.size(); ++j) {
    const MappedAp& a = out.map->aps[j];
    SCOPED_TRACE("AP " + std::to_string(j));
    EXPECT_EQ(a.floor, kAps[j].floor);
    EXPECT_NEAR(a.z_m, kBase[kAps[j].floor] + 3.2, 1e-12);
    EXPECT_NEAR(a.x_m, kAps[j].x, 1e-4);
    EXPECT_NEAR(a.y_m, kAps[j].y, 1e-4);
  }
  for (size_t p = 0; p < points.size(); ++p) {
    const ClientFix& f = out.fixes[p];
    SCOPED_TRACE("point " + std::to_string(p));
    ASSERT_EQ(f.status, FitStatus::kConverged);
    EXPECT_EQ(f.floor, static_cast<int32_t>(points[p][2]));
    EXPECT_NEAR(f.x_m, points[p][0], 1e-4);
    EXPECT_NEAR(f.y_m, points[p][1], 1e-4);
    EXPECT_NEAR(f.z_m, kBase[f.floor] + 1.75, 1e-12);
  }
  Observations defaults = obs;
  defaults.floors.ap_height_m = kApHeightM;
  defaults.floors.phone_height_m = kPhoneHeightM;
  const EstimatorOutput wrong = run(defaults);
  double worst_m = 0.0;
  for (size_t j = 0; j < kAps.size(); ++j) {
    const MappedAp& a = wrong.map->aps[j];
    EXPECT_NEAR(a.z_m, kBase[a.floor] + kApHeightM, 1e-12);
    worst_m = std::max(worst_m, std::hypot(a.x_m - kAps[j].x, a.y_m - kAps[j].y));
  }
  EXPECT_GT(worst_m, 1e-2);  // the heights enter the fit (a wrong convention costs accuracy)
}

// The barometer prior alone (use_ranging = false) picks the nearest floor
// level to h_baro = b_f + N(0, s^2). A middle floor is right when |n| < h/2,
// the bottom and top floors when n > -h/2 and n < h/2 respectively:
//   P_hit = [(F - 2)(2 Phi(h / 2s) - 1) + 2 Phi(h / 2s)] / F
// over points spread evenly across F floors. s = 1.5 m, h = 3.5 m, F = 3:
// 0.8378. 3000 points: binomial sd 0.0067; tolerance 4 sd.
TEST(FloorFit, BarometerOnlyHitRateMatchesTheClosedForm) {
  std::vector<int32_t> truth;
  Observations obs = ThreeFloorCrowd(&truth);
  ApMap map;
  map.model = RangingModelKind::kRttPerApSlope;
  map.bounds = obs.world.bounds;
  for (size_t j = 0; j < kAps.size(); ++j) {
    MappedAp a = EmptyMappedAp(map.model, obs.aps.bssid[j], static_cast<int32_t>(j));
    a.x_m = kAps[j].x;
    a.y_m = kAps[j].y;
    a.offset_ns = kAps[j].offset_ns;
    a.model.slope_ns_per_m = kTwoOverC_ns_per_m;
    a.floor = kAps[j].floor;
    a.z_m = kBase[a.floor] + kApHeightM;
    a.status = FitStatus::kConverged;
    map.aps.push_back(a);
  }
  map.devices = {DeviceOffsetEstimate{"phone", 0.0, true}};
  constexpr int kPoints = 3000;
  constexpr double kSigmaM = 1.5;
  std::vector<std::array<double, 3>> points;
  for (int p = 0; p < kPoints; ++p) points.push_back({15.0, 10.0, static_cast<double>(p % 3)});
  AddTestPoints(&obs, points, 0.0);
  RandomStream rng(19u);
  for (double& h : obs.floors.test_baro_height_m) h += rng.Normal(0.0, kSigmaM);
  FloorLocateOptions options;
  options.bounds = obs.world.bounds;
  options.use_ranging = false;
  auto fixes = LocateFloors(map, obs, options);
  ASSERT_TRUE(fixes.ok()) << fixes.error().ToString();
  int hits = 0;
  for (int p = 0; p < kPoints; ++p) hits += fixes.value()[p].floor == p % 3 ? 1 : 0;
  const double phi = 0.5 * std::erfc(-(kFloorH / (2.0 * kSigmaM)) / std::sqrt(2.0));
  const double predicted = ((3 - 2) * (2.0 * phi - 1.0) + 2.0 * phi) / 3.0;
  const double sd = std::sqrt(predicted * (1.0 - predicted) / kPoints);
  EXPECT_NEAR(static_cast<double>(hits) / kPoints, predicted, 4.0 * sd);
}

// One floor: the floor path is never entered (no AP or fix has a floor), and a
// 2-D map on multi-floor data is an error, not a silent 2-D answer.
TEST(FloorFit, SingleFloorStaysTwoDimensional) {
  std::vector<int32_t> truth;
  Observations obs = ThreeFloorCrowd(&truth);
  obs.floors = {};
  AddTestPoints(&obs, {{10.0, 10.0, 0}}, 0.0);
  obs.floors = {};
  Registry registry;
  RegisterBuiltinEstimators(registry);
  auto estimator = registry.Create("peeploc", {});
  ASSERT_TRUE(estimator.ok());
  auto out = estimator.value()->Run(obs, nullptr);
  ASSERT_TRUE(out.ok()) << out.error().ToString();
  for (const ApEstimate& a : out->aps) EXPECT_EQ(a.floor, -1);
  ASSERT_EQ(out->fixes.size(), 1u);
  EXPECT_EQ(out->fixes[0].floor, -1);

  ApMap flat;
  flat.bounds = obs.world.bounds;
  MappedAp a = EmptyMappedAp(RangingModelKind::kRttPerApSlope, obs.aps.bssid[0], 0);
  a.status = FitStatus::kConverged;
  flat.aps.push_back(a);
  obs.floors.floor_base_z_m = kBase;
  auto fixes = LocateFloors(flat, obs, FloorLocateOptions{});
  ASSERT_FALSE(fixes.ok());
  EXPECT_EQ(fixes.error().message,
            "the map of AP 02:00:00:00:00:00 has no floor (a 2-D map) but the data has 3 floors");
}

// floor_prior=none (issue 19's barometer-free ablation): the ranging
// likelihood alone decides the floor. With every test barometer 20 floors
// (70 m) too high, the shipped prior (sigma 0.5 m) puts every point on the top
// floor, the nearest to the barometer; without it each noise-free point is on
// its own floor and position. An unknown value is rejected with the choices.
TEST(FloorFit, FloorPriorNoneDecidesFromRangingAlone) {
  std::vector<int32_t> truth;
  Observations obs = ThreeFloorCrowd(&truth);
  const std::vector<std::array<double, 3>> points = {
      {10.0, 10.0, 0}, {20.0, 12.0, 1}, {14.0, 4.0, 2}, {26.0, 17.0, 1}, {3.0, 18.0, 0}};
  AddTestPoints(&obs, points, 20.0 * kFloorH);
  Registry registry;
  RegisterBuiltinEstimators(registry);
  // The `peeploc` pair end to end (the parameter reaches its locator).
  const auto fixes_with = [&](const std::map<std::string, std::string>& params) {
    auto e = registry.Create("peeploc", params);
    PEEPLOC_CHECK(e.ok(), "create peeploc");
    auto out = e.value()->Run(obs, nullptr);
    PEEPLOC_CHECK(out.ok(), "run peeploc");
    return out->fixes;
  };
  const std::vector<ClientFix> with_baro = fixes_with({});
  const std::vector<ClientFix> without = fixes_with({{"floor_prior", "none"}});
  ASSERT_EQ(with_baro.size(), points.size());
  ASSERT_EQ(without.size(), points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    SCOPED_TRACE("point " + std::to_string(p));
    EXPECT_EQ(with_baro[p].floor, 2);
    ASSERT_EQ(without[p].status, FitStatus::kConverged);
    EXPECT_EQ(without[p].floor, static_cast<int32_t>(points[p][2]));
    EXPECT_NEAR(without[p].x_m, points[p][0], 1e-4);
    EXPECT_NEAR(without[p].y_m, points[p][1], 1e-4);
  }
  auto bad = registry.CreateLocator("peeploc", {{"floor_prior", "off"}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "parameter \"floor_prior\" of estimator \"peeploc\": \"off\" is not one of "
            "barometer, none");
}

}  // namespace
}  // namespace peeploc::est
