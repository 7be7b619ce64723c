// Floor metrics (analysis/floor_errors.h, issue 19): hit rate, the 2-D error
// given the right floor, the 3-D error and the EvAAL score (+15 m per floor
// wrong) on hand-made fixes; absent on single-floor data; in run --json.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/floor_errors.h"
#include "peeploc/analysis/report.h"

namespace peeploc::analysis {
namespace {

// Three test points at the origin on floors 0, 1, 2 (phone 1.3 m above each
// floor, 3.5 m apart); two APs, on floors 0 and 2.
Dataset ThreePoints() {
  Dataset d;
  d.obs.world.bounds = Rect{{0.0, 0.0}, {10.0, 10.0}};
  d.obs.aps.bssid = {"a", "b"};
  d.obs.test_points.device = {0, 0, 0};
  d.obs.floors.floor_base_z_m = {0.0, 3.5, 7.0};
  Truth t;
  t.aps.x_m = {1.0, 2.0};
  t.aps.y_m = {1.0, 2.0};
  t.aps.z_m = {2.5, 9.5};
  t.test_x_m = {0.0, 0.0, 0.0};
  t.test_y_m = {0.0, 0.0, 0.0};
  t.floors.ap_floor = {0, 2};
  t.floors.test_floor = {0, 1, 2};
  t.floors.test_z_m = {1.3, 4.8, 8.3};
  d.truth = t;
  return d;
}

est::ClientFix Fix(int32_t point, double x, int32_t floor, double z) {
  est::ClientFix f;
  f.point = point;
  f.x_m = x;
  f.status = est::FitStatus::kConverged;
  f.floor = floor;
  f.z_m = z;
  return f;
}

TEST(FloorErrors, HitRateGivenFloorThreeDAndEvaal) {
  const Dataset d = ThreePoints();
  est::EstimatorOutput out;
  out.has_ap_map = true;
  // Point 0 right (3 m off), point 1 one floor low (4 m off), point 2 two floors low (0 m off).
  out.fixes = {Fix(0, 3.0, 0, 1.3), Fix(1, 4.0, 0, 1.3), Fix(2, 0.0, 0, 1.3)};
  est::ApEstimate a, b;
  a.ap = 0;
  a.x_m = a.y_m = 1.0;
  a.status = est::FitStatus::kConverged;
  a.floor = 0;
  b = a;
  b.ap = 1;
  b.floor = 1;  // wrong
  out.aps = {a, b};
  auto e = ComputeEstimatorErrors("peeploc", out, d);
  ASSERT_TRUE(e.ok()) << e.error().ToString();
  ASSERT_TRUE(e->floors.has_value());
  const FloorErrors& f = *e->floors;
  EXPECT_EQ(f.decided, 3);
  EXPECT_EQ(f.hits, 1);
  EXPECT_DOUBLE_EQ(f.hit_rate(), 1.0 / 3.0);
  EXPECT_EQ(f.given_floor_m, std::vector<double>({3.0}));
  ASSERT_EQ(f.error_3d_m.size(), 3u);
  EXPECT_DOUBLE_EQ(f.error_3d_m[0], 3.0);
  EXPECT_DOUBLE_EQ(f.error_3d_m[1], std::hypot(4.0, 3.5));
  EXPECT_DOUBLE_EQ(f.error_3d_m[2], 7.0);
  EXPECT_EQ(f.evaal_m, std::vector<double>({3.0, 4.0 + 15.0, 0.0 + 30.0}));
  EXPECT_EQ(f.ap_decided, 2);
  EXPECT_EQ(f.ap_hits, 1);

  RunErrors run;
  run.scenario = "three";
  run.estimators.push_back(e.value());
  const std::string json = RunJson(run);
  EXPECT_NE(json.find("\"floor_hit_rate\": 0.3333333333333333"), std::string::npos) << json;
  EXPECT_NE(json.find("\"evaal_mean_m\": 17.333333333333332"), std::string::npos) << json;
  EXPECT_NE(json.find("\"evaal_p75_m\": 24.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ap_floor_hit_rate\": 0.5"), std::string::npos) << json;
}

// A 2-D estimator (no floor on its fixes) or single-floor truth: no floor
// metrics, and run --json has none of their members.
TEST(FloorErrors, AbsentWithoutFloors) {
  Dataset d = ThreePoints();
  est::EstimatorOutput out;
  out.fixes = {Fix(0, 3.0, -1, 0.0)};
  auto e = ComputeEstimatorErrors("naive", out, d);
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e->floors.has_value());
  d.truth->floors = {};
  out.fixes = {Fix(0, 3.0, 0, 1.3)};
  e = ComputeEstimatorErrors("peeploc", out, d);
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e->floors.has_value());
  RunErrors run;
  run.estimators.push_back(e.value());
  EXPECT_EQ(RunJson(run).find("floor_hit_rate"), std::string::npos);
}

}  // namespace
}  // namespace peeploc::analysis
