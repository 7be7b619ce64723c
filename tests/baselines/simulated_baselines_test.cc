// The simulator's baseline data (sim/baseline_data.h) and the baselines run on
// it through the registry; the optional tables round-trip through HDF5.
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "common/small_scenario.h"
#include "peeploc/baselines/baselines.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::baselines {
namespace {

// The shared small scenario (tests/common/small_scenario.h) with three APs of
// each model and six test points of 2 s.
sim::Scenario Small() {
  sim::Scenario s = testing::SmallScenario("small", 5);
  s.aps.counts = {{"netgear_r6300v2", 3}, {"asus_rt_ac86u", 3}};
  s.test_points.count = 6;
  s.test_points.duration_s = 2.0;
  return s;
}

Dataset Sim(const sim::Scenario& s) { return testing::MustSimulate(s); }

TEST(BaselineData, SurveyGridHasEveryPointAtItsTruePosition) {
  sim::Scenario s = Small();
  s.fingerprints.training = sim::FingerprintTraining::kSurvey;
  s.fingerprints.survey_spacing_m = 4.0;
  s.fingerprints.scans_per_point = 2;
  s.fingerprints.sensitivity_dbm = -150.0;  // every AP listed (the valid minimum)
  const Dataset d = Sim(s);
  const FingerprintTable& f = d.obs.fingerprints;
  const size_t aps = d.obs.aps.size();
  // 40 / 4 = 10 by 20 / 4 = 5 cells, 2 scans each, every AP in every scan.
  ASSERT_EQ(f.size(), 10u * 5u * 2u * aps);
  EXPECT_DOUBLE_EQ(f.x_m[0], 2.0);
  EXPECT_DOUBLE_EQ(f.y_m[0], 2.0);
  EXPECT_EQ(f.scan.back(), 99);
  EXPECT_DOUBLE_EQ(f.x_m.back(), 38.0);
  EXPECT_DOUBLE_EQ(f.y_m.back(), 18.0);
  // One scan per test point, unlabelled.
  ASSERT_EQ(d.obs.test_scans.size(), d.obs.test_points.size() * aps);
  EXPECT_TRUE(std::isnan(d.obs.test_scans.x_m[0]));
}

TEST(BaselineData, CrowdScansAreLabelledWithTheEstimatedTrajectory) {
  sim::Scenario s = Small();
  s.fingerprints.training = sim::FingerprintTraining::kCrowd;
  s.fingerprints.crowd_scan_interval_s = 2.0;
  const Dataset d = Sim(s);
  const FingerprintTable& f = d.obs.fingerprints;
  ASSERT_GT(f.size(), 0u);
  // Every label is one of the trajectory's estimated positions.
  const TrajectoryTable& t = d.obs.trajectory;
  for (size_t i = 0; i < f.size(); i += 7) {
    bool found = false;
    for (size_t k = 0; k < t.size() && !found; ++k) {
      found = t.est_x_m[k] == f.x_m[i] && t.est_y_m[k] == f.y_m[i];
    }
    EXPECT_TRUE(found) << i;
  }
}

TEST(BaselineData, FtmRangesAndReportedApsFollowTheirModels) {
  sim::Scenario s = Small();
  s.radio.nlos.model = sim::NlosModelKind::kNone;
  s.ftm.range_sigma_m = 0.0;
  s.ftm.pair_offset_sigma_m = 0.0;
  s.ftm.pair_offset_mean_m = 0.75;
  s.ftm.readings_per_ap = 3;
  s.openlocate.gps_bias_sigma_m = 0.0;
  const Dataset d = Sim(s);
  const Truth& t = *d.truth;
  ASSERT_GT(d.obs.ftm.size(), 0u);
  for (size_t i = 0; i < d.obs.ftm.size(); ++i) {
    const size_t p = d.obs.ftm.point[i], j = d.obs.ftm.ap[i];
    const double dz = t.aps.z_m[j] - s.client.height_m;
    const double slant = std::sqrt(std::pow(t.test_x_m[p] - t.aps.x_m[j], 2) +
                                   std::pow(t.test_y_m[p] - t.aps.y_m[j], 2) + dz * dz);
    EXPECT_NEAR(d.obs.ftm.range_m[i], slant + 0.75, 1e-9) << i;
  }
  for (size_t j = 0; j < d.obs.aps.size(); ++j) {
    EXPECT_DOUBLE_EQ(d.obs.ap_reported.x_m[j], t.aps.x_m[j]);
    EXPECT_DOUBLE_EQ(d.obs.ap_reported.y_m[j], t.aps.y_m[j]);
  }
}

TEST(BaselineData, GpsBiasHasTheConfiguredSpread) {
  sim::Scenario s = Small();
  s.aps.counts = {{"netgear_r6300v2", 10}, {"asus_rt_ac86u", 10}};
  s.aps.min_spacing_m = 2.0;
  s.openlocate.gps_bias_sigma_m = 5.0;
  const Dataset d = Sim(s);
  // sum of squared biases / (2 m) estimates sigma^2; its relative standard
  // error is sqrt(2 / (2 m)); allow 4 of them.
  double ss = 0.0;
  const size_t m = d.obs.aps.size();
  for (size_t j = 0; j < m; ++j) {
    ss += std::pow(d.obs.ap_reported.x_m[j] - d.truth->aps.x_m[j], 2) +
          std::pow(d.obs.ap_reported.y_m[j] - d.truth->aps.y_m[j], 2);
  }
  const double var = ss / (2.0 * static_cast<double>(m));
  EXPECT_NEAR(var / 25.0, 1.0, 4.0 * std::sqrt(2.0 / (2.0 * static_cast<double>(m))));
}

TEST(BaselineEstimators, EveryBaselineFixesEveryPointDeterministically) {
  const Dataset d = Sim(Small());
  est::Registry r;
  RegisterBaselineEstimators(r);
  for (const char* name :
       {"fingerprint_knn", "fingerprint_xgb", "fingerprint_rf", "ftm_openlocate", "rss_ranging"}) {
    auto e = r.Create(name, {});
    ASSERT_TRUE(e.ok()) << name;
    auto a = e.value()->Run(d.obs, nullptr);
    auto b = e.value()->Run(d.obs, nullptr);
    ASSERT_TRUE(a.ok()) << name << ": " << a.error().ToString();
    ASSERT_EQ(a->fixes.size(), d.obs.test_points.size()) << name;
    ASSERT_EQ(a->aps.size(), d.obs.aps.size()) << name;
    size_t fixed = 0;
    for (size_t k = 0; k < a->fixes.size(); ++k) {
      const auto& f = a->fixes[k];
      EXPECT_EQ(f.x_m, b->fixes[k].x_m) << name;
      EXPECT_EQ(f.y_m, b->fixes[k].y_m) << name;
      if (f.status != est::FitStatus::kConverged) continue;
      ++fixed;
      // A fix lies in the building box (the fits are bounded; kNN/trees average labels).
      EXPECT_GE(f.x_m, -1e-9) << name;
      EXPECT_LE(f.x_m, 40.0 + 1e-9) << name;
    }
    EXPECT_GT(fixed, 0u) << name;
  }
}

TEST(BaselineData, OptionalTablesRoundTripThroughHdf5) {
  Dataset d = Sim(Small());
  d.obs.test_point_floor.assign(d.obs.test_points.size(), 3);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("peeploc_baselines_" + std::to_string(getpid()) + ".h5"))
                               .string();
  ASSERT_TRUE(io::WriteDataset(d, path).ok());
  auto r = io::ReadDataset(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->obs.fingerprints.rssi_dbm, d.obs.fingerprints.rssi_dbm);
  EXPECT_EQ(r->obs.fingerprints.scan, d.obs.fingerprints.scan);
  EXPECT_EQ(r->obs.test_scans.ap, d.obs.test_scans.ap);
  EXPECT_EQ(r->obs.ftm.range_m, d.obs.ftm.range_m);
  EXPECT_EQ(r->obs.ap_reported.x_m, d.obs.ap_reported.x_m);
  EXPECT_EQ(r->obs.test_point_floor, d.obs.test_point_floor);
  // A table with a bad index is refused with the column named.
  d.obs.ftm.ap[0] = 999;
  const Status bad = io::ValidateDataset(d, "x.h5");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().key, "/ftm/ap");
}

}  // namespace
}  // namespace peeploc::baselines
