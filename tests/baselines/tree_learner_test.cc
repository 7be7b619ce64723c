// Our exact greedy tree learner (baselines/src/tree_learner.h) against
// libxgboost 1.7's tree_method=exact, and its own split rules on data small
// enough to know the answer.
#include "../../baselines/src/tree_learner.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/baselines/baselines.h"
#include "peeploc/core/random.h"

namespace peeploc::baselines {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A DumbLoc-like survey: 9 APs in a 40 m x 20 m building, fingerprints at
// uniform positions, log-distance RSSI with 4 dB shadowing averaged over 3
// scans (continuous, distinct values, as the simulated surveys give), APs
// below -90 dBm unheard. `floors` > 1 puts the rows on floors by x.
FingerprintMatrix Survey(size_t rows, uint64_t seed, int floors = 1) {
  const double ap_x[] = {2, 14, 26, 38, 8, 20, 32, 5, 35};
  const double ap_y[] = {2, 2, 2, 2, 10, 10, 10, 18, 18};
  constexpr size_t kAps = 9;
  RandomStream r(seed, EntityKind::kRun, 0, Purpose::kEstimator);
  FingerprintMatrix m;
  m.dims = kAps;
  // The mean of 3 scans of one AP at distance d (m).
  const auto scans = [&r](double d) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += -35.0 - 30.0 * std::log10(std::max(0.5, d)) + r.Normal(0.0, 4.0);
    return s / 3.0;
  };
  for (size_t i = 0; i < rows; ++i) {
    const double x = r.Uniform(0.0, 40.0), y = r.Uniform(0.0, 20.0);
    int32_t heard = 0;
    for (size_t j = 0; j < kAps; ++j) {
      const double v = scans(std::hypot(x - ap_x[j], y - ap_y[j]));
      m.rssi_dbm.push_back(v < -90.0 ? kNaN : static_cast<float>(v));
      heard += v < -90.0 ? 0 : 1;
    }
    m.x_m.push_back(x);
    m.y_m.push_back(y);
    m.floor.push_back(floors > 1 ? std::min(floors - 1, static_cast<int>(x / 40.0 * floors)) : 0);
    m.heard.push_back(heard);
    ++m.rows;
  }
  return m;
}

FingerprintMatrix Concatenated(FingerprintMatrix a, const FingerprintMatrix& b) {
  a.rssi_dbm.insert(a.rssi_dbm.end(), b.rssi_dbm.begin(), b.rssi_dbm.end());
  a.x_m.insert(a.x_m.end(), b.x_m.begin(), b.x_m.end());
  a.y_m.insert(a.y_m.end(), b.y_m.begin(), b.y_m.end());
  a.floor.insert(a.floor.end(), b.floor.begin(), b.floor.end());
  a.heard.insert(a.heard.end(), b.heard.begin(), b.heard.end());
  a.rows += b.rows;
  return a;
}

struct Fit {
  std::vector<double> x, y;
  std::vector<int32_t> floor;
};

Fit FitWith(const FingerprintMatrix& train, const FingerprintMatrix& test, XgbParams p,
        TreeEngine engine, bool floors = false) {
  p.engine = engine;
  Fit f;
  const Status s = XgbFitPredict(train, test, p, &f.x, &f.y, floors ? &f.floor : nullptr);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return f;
}

double MeanError(const FingerprintMatrix& truth, const Fit& f) {
  double s = 0.0;
  for (size_t i = 0; i < truth.rows; ++i) s += std::hypot(f.x[i] - truth.x_m[i], f.y[i] - truth.y_m[i]);
  return s / static_cast<double>(truth.rows);
}

// DumbLoc's boosted regressors (100 rounds, depth 6, eta 0.3, the 5 strongest
// APs): every rounding step that decides a split or a leaf follows XGBoost's
// (float gradients, double sums, float gains and leaves, float margins), so
// the predictions must be the same floats, not merely close: a one-ulp
// difference anywhere would mean a rule differs. The test rows are the 300
// training rows (every leaf is reached) and 100 held-out ones. This fixture's
// mean x (base_score) is one of the texts libxgboost reads one ulp above the
// nearest float (fingerprints.cc XgbParamFloat): with the nearest float every
// x prediction here differs by 1.9e-6.
TEST(TreeLearner, BoostedRegressorsAreLibxgboostsExactly) {
  const FingerprintMatrix train = Survey(300, 1);
  const FingerprintMatrix test = Concatenated(train, Survey(100, 2));
  const XgbParams p;  // fingerprint_xgb's defaults
  const Fit own = FitWith(train, test, p, TreeEngine::kOwn);
  const Fit ref = FitWith(train, test, p, TreeEngine::kXgboost);
  ASSERT_EQ(own.x.size(), test.rows);
  ASSERT_EQ(ref.x.size(), test.rows);
  for (size_t i = 0; i < test.rows; ++i) {
    EXPECT_EQ(own.x[i], ref.x[i]) << "row " << i;
    EXPECT_EQ(own.y[i], ref.y[i]) << "row " << i;
  }
  EXPECT_LT(MeanError(test, own), 1.5);  // and they learn something
}

// The floor classifiers: binary:logistic for two floors, multi:softmax for
// three; the classes (and the regressors beside them) are libxgboost's.
TEST(TreeLearner, FloorClassifiersAreLibxgboosts) {
  for (int floors : {2, 3}) {
    const FingerprintMatrix train = Survey(200, 3, floors), test = Survey(100, 4, floors);
    XgbParams p;
    p.rounds = 20;
    const Fit own = FitWith(train, test, p, TreeEngine::kOwn, true);
    const Fit ref = FitWith(train, test, p, TreeEngine::kXgboost, true);
    EXPECT_EQ(own.floor, ref.floor) << floors << " floors";
    EXPECT_EQ(own.x, ref.x) << floors << " floors";
    size_t right = 0;
    for (size_t i = 0; i < test.rows; ++i) right += own.floor[i] == test.floor[i] ? 1 : 0;
    EXPECT_GT(right, test.rows * 8 / 10) << floors << " floors";
  }
}

// fingerprint_rf's defaults (register.cc).
XgbParams Forest() {
  return XgbParams{.random_forest = true, .rounds = 1, .parallel_trees = 100, .max_depth = 8,
                   .eta = 1.0, .subsample = 0.8, .colsample_bynode = 0.8};
}

// Our forest draws from its own stream: the same run seed gives the same
// forest, another run seed another one. Its accuracy is libxgboost's forest's
// up to the spread between realizations: on this fixture two realizations
// differ by a few centimetres in mean error, against 2-3 m of error, so 10 %
// would only fail on a learner that is worse, not on a different draw.
TEST(TreeLearner, ForestIsSeededByTheRunAndAsAccurateAsLibxgboosts) {
  const FingerprintMatrix train = Survey(200, 5), test = Survey(100, 6);
  XgbParams p = Forest();
  p.run_seed = 7;
  const Fit a = FitWith(train, test, p, TreeEngine::kOwn);
  const Fit b = FitWith(train, test, p, TreeEngine::kOwn);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  p.run_seed = 8;
  const Fit c = FitWith(train, test, p, TreeEngine::kOwn);
  EXPECT_NE(a.x, c.x);
  const Fit ref = FitWith(train, test, p, TreeEngine::kXgboost);
  const double own_error = MeanError(test, a), ref_error = MeanError(test, ref);
  EXPECT_NEAR(own_error, ref_error, 0.1 * ref_error);
  EXPECT_NEAR(MeanError(test, c), own_error, 0.1 * ref_error);
}

// ---- Split rules on data small enough to know the answer -------------------

// One split at most, leaves = side means (lambda 0), margins from 0.
TreeLearnerParams Stump() {
  return TreeLearnerParams{.rounds = 1, .max_depth = 1, .eta = 1.0f, .lambda = 0.0f,
                           .base_score = 0.0f};
}

// The missing row's label decides its side: with the high values (10) the
// forward scan (missing to the right) separates perfectly, with the low ones
// (0) the backward scan (missing to the left). The split value is the float
// midpoint of 2 and 3; the leaves are the side means (lambda = 0).
TEST(TreeLearner, LearnsTheDefaultDirectionOfMissingValues) {
  const float rows[] = {1.0f, 2.0f, 3.0f, 4.0f, kNaN};
  for (float missing_label : {10.0f, 0.0f}) {
    const TreeFeatures f(rows, 5, 1);
    const TreeEnsemble e = TrainTrees(f, {0.0f, 0.0f, 10.0f, 10.0f, missing_label}, Stump());
    ASSERT_EQ(e.nodes().size(), 3u);
    EXPECT_EQ(e.nodes()[0].feature, 0);
    EXPECT_EQ(e.nodes()[0].split, 2.5f);
    EXPECT_EQ(e.nodes()[0].default_left, missing_label == 0.0f);
    const std::vector<float> m = e.PredictMargin(rows, 5, 1);
    EXPECT_EQ(m, (std::vector<float>{0.0f, 0.0f, 10.0f, 10.0f, missing_label}));
  }
}

// When the best split puts every present value on one side, the value lies
// |v| + 1e-6 beyond the last one (XGBoost's kRtEps), not at a midpoint.
TEST(TreeLearner, SplitsPresentFromMissingPastTheLastValue) {
  const float rows[] = {1.0f, 2.0f, 3.0f, kNaN, kNaN};
  const TreeFeatures f(rows, 5, 1);
  const TreeEnsemble e = TrainTrees(f, {0.0f, 0.0f, 0.0f, 10.0f, 10.0f}, Stump());
  ASSERT_EQ(e.nodes().size(), 3u);
  EXPECT_EQ(e.nodes()[0].split, 3.0f + (3.0f + 1e-6f));
  EXPECT_FALSE(e.nodes()[0].default_left);
}

// Equal gains: the first feature scanned (the lowest index) keeps the split;
// and no split at all when no gain exceeds 1e-6 (a constant label).
TEST(TreeLearner, TiesGoToTheLowerFeatureAndNoGainGivesALeaf) {
  const float rows[] = {1.0f, 1.0f, 2.0f, 2.0f, 3.0f, 3.0f, 4.0f, 4.0f};
  const TreeFeatures f(rows, 4, 2);
  const TreeEnsemble e = TrainTrees(f, {0.0f, 0.0f, 5.0f, 5.0f}, Stump());
  ASSERT_EQ(e.nodes().size(), 3u);
  EXPECT_EQ(e.nodes()[0].feature, 0);
  const TreeEnsemble flat = TrainTrees(f, {2.0f, 2.0f, 2.0f, 2.0f}, Stump());
  ASSERT_EQ(flat.nodes().size(), 1u);
  EXPECT_EQ(flat.nodes()[0].leaf, 2.0f);  // -G / H: G = 4 x (0 - 2), H = 4
}

// min_child_weight counts hessians (one per row for squared error): 5 rows
// cannot give two children of 3 each, so with 3 no split is taken; with 2 the
// 3 | 2 split is.
TEST(TreeLearner, MinChildWeightBlocksSmallChildren) {
  const float rows[] = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f};
  TreeLearnerParams p = Stump();
  p.min_child_weight = 3.0f;
  const TreeFeatures f(rows, 5, 1);
  EXPECT_EQ(TrainTrees(f, {0.0f, 0.0f, 0.0f, 9.0f, 9.0f}, p).nodes().size(), 1u);
  p.min_child_weight = 2.0f;
  EXPECT_EQ(TrainTrees(f, {0.0f, 0.0f, 0.0f, 9.0f, 9.0f}, p).nodes().size(), 3u);
}

}  // namespace
}  // namespace peeploc::baselines
