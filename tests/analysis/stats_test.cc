#include "peeploc/analysis/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace peeploc::analysis {
namespace {

// 11 unsorted errors. Golden values computed with Debian's numpy 1.24.2:
//   x = np.array([3.2, 0.5, 7.1, 1.8, 2.4, 9.6, 0.9, 4.4, 5.0, 2.2, 6.3])
//   np.percentile(x, [50, 75, 90, 95]), x.mean(), x.std(ddof=1),
//   np.sqrt(np.mean(x**2)), x.max()
const std::vector<double> kErrors = {3.2, 0.5, 7.1, 1.8, 2.4, 9.6, 0.9, 4.4, 5.0, 2.2, 6.3};

TEST(ErrorStats, MatchesNumpyGoldenValues) {
  const ErrorStats s = ComputeErrorStats(kErrors, 3);
  EXPECT_TRUE(s.has_errors);
  EXPECT_EQ(s.count, 11);
  EXPECT_EQ(s.discarded, 3);
  EXPECT_NEAR(s.median_m, 3.2, 1e-12);
  EXPECT_NEAR(s.p75_m, 5.65, 1e-12);
  EXPECT_NEAR(s.p90_m, 7.1, 1e-12);
  EXPECT_NEAR(s.p95_m, 8.35, 1e-12);
  EXPECT_NEAR(s.mean_m, 3.9454545454545458, 1e-12);
  EXPECT_NEAR(s.std_m, 2.837732769787753, 1e-12);
  EXPECT_NEAR(s.rmse_m, 4.784064456847622, 1e-12);
  EXPECT_EQ(s.max_m, 9.6);
}

TEST(ErrorStats, PercentileInterpolatesLinearlyBetweenOrderStatistics) {
  // By hand for {1,2,3,4}: h = 3q; q=0.5 -> h=1.5 -> 2.5; q=0.75 -> h=2.25 ->
  // 3.25; q=0.9 -> h=2.7 -> 3.7; q=0.95 -> h=2.85 -> 3.85 (numpy agrees:
  // np.percentile([1,2,3,4],[50,75,90,95]) = 2.5, 3.25, 3.7, 3.85).
  const std::vector<double> v = {1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(PercentileSorted(v, 0.50), 2.5);
  EXPECT_DOUBLE_EQ(PercentileSorted(v, 0.75), 3.25);
  EXPECT_DOUBLE_EQ(PercentileSorted(v, 0.90), 3.7);
  EXPECT_DOUBLE_EQ(PercentileSorted(v, 0.95), 3.85);
  EXPECT_EQ(PercentileSorted(v, 0.0), 1.0);
  EXPECT_EQ(PercentileSorted(v, 1.0), 4.0);
}

TEST(ErrorStats, IndependentOfPointOrder) {
  std::vector<double> reversed(kErrors.rbegin(), kErrors.rend());
  const ErrorStats a = ComputeErrorStats(kErrors);
  const ErrorStats b = ComputeErrorStats(reversed);
  for (const StatField& f : StatFields()) {
    EXPECT_EQ(f.Value(a), f.Value(b)) << f.name;  // bit-identical: sums over sorted
  }
}

TEST(ErrorStats, SingleErrorHasUndefinedSampleStd) {
  const ErrorStats s = ComputeErrorStats(std::vector<double>{2.5});
  EXPECT_TRUE(s.has_errors);
  EXPECT_EQ(s.mean_m, 2.5);
  EXPECT_EQ(s.median_m, 2.5);
  EXPECT_EQ(s.p95_m, 2.5);
  EXPECT_EQ(s.rmse_m, 2.5);
  EXPECT_TRUE(std::isnan(s.std_m));
}

TEST(ErrorStats, EmptyHasNoErrorsAndNaNStatistics) {
  const ErrorStats s = ComputeErrorStats({}, 7);
  EXPECT_FALSE(s.has_errors);
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.discarded, 7);
  for (const StatField& f : StatFields()) {
    if (f.kind == StatKind::kMetres) {
      EXPECT_TRUE(std::isnan(f.Value(s))) << f.name;
    }
  }
}

TEST(StatFields, FixedNamesInFixedOrder) {
  const std::vector<std::string> expected = {"count", "discarded", "mean_m", "median_m", "std_m",
                                             "p75_m", "p90_m",     "p95_m",  "rmse_m",   "max_m"};
  ASSERT_EQ(StatFields().size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(StatFields()[i].name, expected[i]);
    EXPECT_EQ(StatName(StatFields()[i], false), expected[i]);
  }
  EXPECT_EQ(StatName(StatFields()[1], true), "unresolved");
  EXPECT_EQ(StatName(StatFields()[0], true), "count");
}

TEST(StatFields, AccessorsReadTheNamedMember) {
  const ErrorStats s{.count = 4, .discarded = 1, .mean_m = 1, .median_m = 2, .std_m = 3,
                     .p75_m = 4, .p90_m = 5, .p95_m = 6, .rmse_m = 7, .max_m = 8};
  const std::vector<double> expected = {4, 1, 1, 2, 3, 4, 5, 6, 7, 8};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(StatFields()[i].Value(s), expected[i]) << StatFields()[i].name;
  }
}

TEST(Cdf, SortedWithRightContinuousProbabilities) {
  const Cdf cdf = ComputeCdf(std::vector<double>{3.0, 1.0, 2.0, 2.0});
  EXPECT_EQ(cdf.error_m, (std::vector<double>{1.0, 2.0, 2.0, 3.0}));
  EXPECT_EQ(cdf.probability, (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
  EXPECT_TRUE(ComputeCdf({}).error_m.empty());
}

// Golden t quantiles from scipy 1.10.1: scipy.stats.t.ppf(p, dof); the classic
// table value t_{0.975, 9} = 2.262157. scipy's ppf itself is only good to about
// 2e-9 relative (t.sf(t.ppf(0.995, 3), 3) = 0.005000000024), hence 1e-8 here;
// the closed forms for 1, 2 and 3 dof below check us to 1e-12.
TEST(StudentTQuantile, MatchesKnownQuantiles) {
  struct Case {
    double p, dof, t;
  };
  const Case cases[] = {
      {0.975, 1, 12.706204736432095}, {0.975, 2, 4.302652729911275},
      {0.975, 4, 2.7764451051977987}, {0.975, 9, 2.2621571627409915},
      {0.975, 29, 2.045229642132703}, {0.975, 100, 1.9839715184496334},
      {0.995, 3, 5.84090929975643},   {0.9, 5, 1.4758840487820273},
      {0.999, 1, 318.3088389855419},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(StudentTQuantile(c.p, c.dof), c.t, 1e-8 * c.t) << c.p << " " << c.dof;
  }
  EXPECT_NEAR(StudentTQuantile(0.975, 9), 2.262157, 5e-7);
  EXPECT_EQ(StudentTQuantile(0.5, 3), 0.0);
  EXPECT_NEAR(StudentTQuantile(0.025, 9), -2.2621571627409915, 1e-9);
  // dof = 1 is the Cauchy distribution: t_p = tan(pi (p - 1/2)) exactly.
  EXPECT_NEAR(StudentTQuantile(0.8, 1), std::tan(M_PI * 0.3), 1e-12);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), std::tan(M_PI * 0.475), 1e-11);
  // dof = 2: t_p = (2p - 1) sqrt(2 / (4 p (1 - p))).
  for (double p : {0.6, 0.9, 0.975, 0.999}) {
    const double exact = (2 * p - 1) * std::sqrt(2.0 / (4 * p * (1 - p)));
    EXPECT_NEAR(StudentTQuantile(p, 2), exact, 1e-12 * exact) << p;
  }
  // dof = 3: F(t) = 1/2 + (t / (sqrt3 (1 + t^2/3)) + atan(t / sqrt3)) / pi.
  for (double p : {0.9, 0.975, 0.995}) {
    const double t = StudentTQuantile(p, 3);
    const double f =
        0.5 + (t / (std::sqrt(3.0) * (1 + t * t / 3)) + std::atan(t / std::sqrt(3.0))) / M_PI;
    EXPECT_NEAR(1.0 - f, 1.0 - p, 1e-14) << p;
  }
}

TEST(MeanCi, StudentIntervalAcrossSeeds) {
  // scipy: v=[3.1,3.6,2.9,3.4,3.3]; m +- t.ppf(0.975,4)*v.std(ddof=1)/sqrt(5)
  const std::vector<double> v = {3.1, 3.6, 2.9, 3.4, 3.3};
  const MeanCi ci = ComputeMeanCi(v);
  EXPECT_EQ(ci.n, 5);
  EXPECT_NEAR(ci.mean, 3.26, 1e-12);
  EXPECT_NEAR(ci.low, 2.924520861507334, 1e-9);
  EXPECT_NEAR(ci.high, 3.5954791384926663, 1e-9);
}

TEST(MeanCi, OneSeedHasNoIntervalAndNoSeedsNoMean) {
  const MeanCi one = ComputeMeanCi(std::vector<double>{4.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 4.0);
  EXPECT_TRUE(std::isnan(one.low));
  EXPECT_TRUE(std::isnan(one.high));
  const MeanCi none = ComputeMeanCi({});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean));
}

}  // namespace
}  // namespace peeploc::analysis
