// The walks' ATE and RTE (analysis/walk_errors.h) on walks whose errors are
// known in closed form.
#include "peeploc/analysis/walk_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace peeploc::analysis {
namespace {

// One walk along y = 0, a sample per metre from x = 0 to 30 m, hand-off at
// the third sample; believed positions offset by (3, 4) (a hand-off error
// that PDR carries along). A fourth GPS-era sample far off must not count.
Dataset StraightWalk(bool with_truth = true) {
  Dataset d;
  Observations& o = d.obs;
  o.walks.device = {0};
  o.walks.start_ns = {0};
  o.walks.switch_ns = {2'000'000'000};
  o.walks.end_ns = {40'000'000'000};
  Truth t;
  for (int i = 0; i <= 30; ++i) {
    o.trajectory.walk.push_back(0);
    o.trajectory.time_ns.push_back(int64_t{i} * 1'000'000'000);
    o.trajectory.est_x_m.push_back(i + 3.0 + (i < 2 ? 100.0 : 0.0));
    o.trajectory.est_y_m.push_back(4.0);
    o.trajectory.source.push_back(i < 2 ? 0 : 1);
    t.trajectory_x_m.push_back(i);
    t.trajectory_y_m.push_back(0.0);
  }
  if (with_truth) d.truth = t;
  return d;
}

TEST(WalkErrors, OffsetWalkAgainstADriftingRefinement) {
  const Dataset d = StraightWalk();
  // Refined: the offset removed, a drift of 0.1 m per metre walked left
  // (x_ref = x_true + 0.1 (x - 2) on the indoor part).
  est::RefinedWalks walks;
  for (size_t i = 0; i < d.obs.trajectory.size(); ++i) {
    const double x = d.truth->trajectory_x_m[i];
    walks.x_m.push_back(x + 0.1 * (x - 2.0));
    walks.y_m.push_back(0.0);
  }
  auto r = ComputeWalkErrors(d, walks);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_TRUE(r.value().has_value());
  const WalkErrors& e = *r.value();
  EXPECT_EQ(e.indoor_samples, 29);  // x = 2 .. 30
  EXPECT_EQ(e.rte_pairs, 19);       // (2, 12) .. (20, 30)
  EXPECT_NEAR(e.ate_raw_m, 5.0, 1e-12);
  EXPECT_NEAR(e.rte_raw_m, 0.0, 1e-12);  // a constant offset has no relative error
  double sum = 0.0;
  for (int k = 0; k <= 28; ++k) sum += std::pow(0.1 * k, 2);
  EXPECT_NEAR(e.ate_refined_m, std::sqrt(sum / 29.0), 1e-12);
  EXPECT_NEAR(e.rte_refined_m, 1.0, 1e-12);  // 0.1 m per metre over 10 m

  JsonWriter w;
  w.BeginObject();
  WriteWalkErrorsMember(w, e);
  w.EndObject();
  EXPECT_EQ(w.str(), "{\n  \"walks\": {\n    \"indoor_samples\": 29,\n    \"rte_pairs\": 19,\n"
                     "    \"ate_m\": {\n      \"raw_pdr\": 5,\n      \"refined\": " +
                         JsonNumber(e.ate_refined_m) +
                         "\n    },\n    \"rte_m\": {\n      \"raw_pdr\": 0,\n      \"refined\": " +
                         JsonNumber(e.rte_refined_m) + "\n    }\n  }\n}");
}

TEST(WalkErrors, NoTruthIsNoErrorsAndMisalignedWalksAreAnError) {
  est::RefinedWalks walks;
  walks.x_m.assign(31, 0.0);
  walks.y_m.assign(31, 0.0);
  auto none = ComputeWalkErrors(StraightWalk(false), walks);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value().has_value());
  walks.y_m.pop_back();
  auto bad = ComputeWalkErrors(StraightWalk(), walks);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(),
            "refined_walks: refined walks have 31 x and 30 y values for 31 trajectory rows");
}

}  // namespace
}  // namespace peeploc::analysis
