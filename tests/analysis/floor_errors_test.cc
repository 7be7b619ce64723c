// Floor metrics (analysis/floor_errors.h, issue 19): hit rate, the 2-D error
// given the right floor, the 3-D error and the EvAAL score (+15 m per floor
// wrong) on hand-made fixes; absent on single-floor data; in run --json.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/floor_errors.h"
#include "peeploc/analysis/report.h"
#include "peeploc/analysis/results_h5.h"
#include "peeploc/io/h5.h"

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

// HitRateGivenFloorThreeDAndEvaal's fixes and APs (1 of 3 floors right, 1 of
// 2 AP floors), scored on ThreePoints.
EstimatorErrors OneOfThreeRight() {
  est::EstimatorOutput out;
  out.has_ap_map = true;
  out.fixes = {Fix(0, 3.0, 0, 1.3), Fix(1, 4.0, 0, 1.3), Fix(2, 0.0, 0, 1.3)};
  est::ApEstimate a;
  a.x_m = a.y_m = 1.0;
  a.status = est::FitStatus::kConverged;
  a.floor = 0;
  est::ApEstimate b = a;
  b.ap = 1;
  b.floor = 1;
  out.aps = {a, b};
  auto e = ComputeEstimatorErrors("peeploc", out, ThreePoints());
  EXPECT_TRUE(e.ok());
  return e.ok() ? e.value() : EstimatorErrors{};
}

// Recorded data (UJI through the interchange import) carry the test points'
// floor labels as /test_point_floors and no simulated floors: those labels
// score the floors; without heights error_3d has no values (all missing).
TEST(FloorErrors, RecordingLabelsScoreWhenTheTruthHasNoFloors) {
  Dataset d = ThreePoints();
  d.truth->floors = {};
  d.obs.test_point_floor = {0, 1, 2};
  est::EstimatorOutput out;
  out.fixes = {Fix(0, 3.0, 0, 0.0), Fix(1, 4.0, 0, 0.0), Fix(2, 0.0, 2, 0.0)};
  auto e = ComputeEstimatorErrors("fingerprint_knn", out, d);
  ASSERT_TRUE(e.ok()) << e.error().ToString();
  ASSERT_TRUE(e->floors.has_value());
  EXPECT_EQ(e->floors->decided, 3);
  EXPECT_EQ(e->floors->hits, 2);
  EXPECT_EQ(e->floors->given_floor_m, std::vector<double>({3.0, 0.0}));
  EXPECT_TRUE(e->floors->error_3d_m.empty());
  EXPECT_EQ(e->floors->evaal_m, std::vector<double>({3.0, 19.0, 0.0}));
  RunErrors run;
  run.estimators.push_back(e.value());
  const std::string json = RunJson(run);
  EXPECT_NE(json.find("\"floor_hit_rate\": 0.6666666666666666"), std::string::npos) << json;
  // error_3d: no values, the three decided points missing.
  EXPECT_NE(json.find("\"error_3d\": {\n            \"count\": 0,\n            \"discarded\": 3"),
            std::string::npos)
      << json;
}

// paper --json: each floorplan's and the pooled estimator object carry
// `floors`, pooled over runs (hits over decided of all of them).
TEST(FloorErrors, PaperJsonPoolsTheFloorsOfEveryRun) {
  std::vector<RunErrors> runs(2);
  for (size_t s = 0; s < runs.size(); ++s) {
    runs[s].scenario = "three";
    runs[s].seed = s + 1;
    runs[s].estimators.push_back(OneOfThreeRight());
  }
  runs[1].scenario = "other";
  const std::string json = PaperJson(runs);
  // Per floorplan: 3 decided, 1 hit; pooled: 6, 2.
  size_t per_floorplan = 0;
  for (size_t at = 0; (at = json.find("\"decided\": 3,\n", at)) != std::string::npos; ++at) ++per_floorplan;
  EXPECT_EQ(per_floorplan, 2u) << json;
  const size_t pooled = json.find("\"pooled\"");
  ASSERT_NE(pooled, std::string::npos);
  EXPECT_NE(json.find("\"floor_hit_rate\": 0.3333333333333333,\n", pooled), std::string::npos) << json;
  EXPECT_NE(json.find("\"decided\": 6,\n", pooled), std::string::npos) << json;
  EXPECT_NE(json.find("\"hits\": 2,\n", pooled), std::string::npos) << json;
  EXPECT_NE(json.find("\"ap_decided\": 4,\n", pooled), std::string::npos) << json;
}

// results.h5 (docs/results-schema.md "Floors"): stats/floors with the counts
// and hit rates, given_floor / error_3d / evaal as statistics blocks with CDFs.
TEST(FloorErrors, ResultsH5CarriesTheFloorsBlocks) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("peeploc_floor_results_" + std::to_string(::getpid()) + ".h5"))
                               .string();
  est::EstimatorOutput out;
  out.has_ap_map = true;
  out.fixes = {Fix(0, 3.0, 0, 1.3), Fix(1, 4.0, 0, 1.3), Fix(2, 0.0, 0, 1.3)};
  Dataset d = ThreePoints();  // completed to a valid dataset file
  d.obs.device_names = {"phone"};
  d.truth->ap_model_names = {"ap"};
  d.truth->aps.processing_ns = {10000.0, 10000.0};
  d.truth->aps.model = {0, 0};
  d.truth->aps.tx_power_dbm = {20.0, 20.0};
  d.truth->device_offset_ns = {0.0};
  const Status st = WriteResults(path, d, {{"peeploc", out}});
  ASSERT_TRUE(st.ok()) << st.error().ToString();
  auto r = io::H5Reader::Open(path);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const std::string g = "/estimators/peeploc/stats/floors";
  EXPECT_EQ(r->ReadInt64Attribute(g, "decided").value(), 3);
  EXPECT_EQ(r->ReadInt64Attribute(g, "hits").value(), 1);
  EXPECT_DOUBLE_EQ(r->ReadDoubleAttribute(g, "floor_hit_rate").value(), 1.0 / 3.0);
  EXPECT_EQ(r->ReadInt64Attribute("/estimators/peeploc/stats/given_floor", "count").value(), 1);
  EXPECT_EQ(r->ReadInt64Attribute("/estimators/peeploc/stats/given_floor", "discarded").value(), 2);
  EXPECT_DOUBLE_EQ(r->ReadDoubleAttribute("/estimators/peeploc/stats/evaal", "mean_m").value(),
                   (3.0 + 19.0 + 30.0) / 3.0);
  EXPECT_EQ(r->ReadInt64Attribute("/estimators/peeploc/stats/error_3d", "count").value(), 3);
  for (const char* block : {"given_floor", "error_3d", "evaal"}) {
    EXPECT_TRUE(r->HasDataset(std::string("/estimators/peeploc/cdf/") + block + "/error_m")) << block;
  }
  // Schema 6: each fix's floor and height, for the per-floor report figure.
  auto floor = r->ReadColumn<int32_t>("/estimators/peeploc/fixes/floor");
  ASSERT_TRUE(floor.ok()) << floor.error().ToString();
  EXPECT_EQ(floor.value(), (std::vector<int32_t>{0, 0, 0}));
  auto z = r->ReadColumn<double>("/estimators/peeploc/fixes/z_m");
  ASSERT_TRUE(z.ok()) << z.error().ToString();
  EXPECT_EQ(z.value(), (std::vector<double>{1.3, 1.3, 1.3}));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace peeploc::analysis
