// The map store's change test on synthetic readings (store/src/change_detection.h,
// docs/store.md "Change detection"): its false-alarm rate under "no change"
// against the Student-t closed form it is built on, and detection and kind of a
// replaced and a moved AP. No simulator: readings are Eq. 7 plus noise, so the
// test is fast (well under a second) and the null holds exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "change_detection.h"

namespace peeploc::store::internal {
namespace {

constexpr double kSlopeNsPerM = 6.671;  // ~2/c, Eq. 7
constexpr double kOffsetNs = 10000.0;

struct Batch {
  std::vector<double> x, y, t, o;
};

// `n` readings of an AP whose true position is (ax, ay) and offset `offset_ns`,
// from positions uniform in the 40 m square centred on (cx, cy): Eq. 7 plus
// normal timing noise (sd 8 ns) and an exponential NLOS excess (mean 12 ns),
// i.i.d. between batches, so the batch medians are i.i.d. as the test assumes.
Batch Readings(std::mt19937_64& rng, double cx, double cy, double ax, double ay, double offset_ns,
               int n) {
  std::uniform_real_distribution<double> pos(-20.0, 20.0);
  std::normal_distribution<double> noise(0.0, 8.0);
  std::exponential_distribution<double> nlos(1.0 / 12.0);
  Batch b;
  for (int i = 0; i < n; ++i) {
    const double x = cx + pos(rng), y = cy + pos(rng);
    b.x.push_back(x);
    b.y.push_back(y);
    b.t.push_back(kSlopeNsPerM * std::hypot(x - ax, y - ay) + offset_ns + noise(rng) + nlos(rng));
    b.o.push_back(0.0);
  }
  return b;
}

StoredAp Ap(double x, double y) {
  StoredAp a;
  a.x_m = x;
  a.y_m = y;
  a.offset_ns = kOffsetNs;
  a.slope_ns_per_m = kSlopeNsPerM;
  a.status = est::FitStatus::kConverged;
  return a;
}

double Median(const StoredAp& ap, const Batch& b) {
  return MedianAbsNs(ResidualsNs(ap, b.x, b.y, b.t, b.o));
}

// `count` unchanged APs `spacing_m` apart with `batches` batches of `n`
// readings in their history.
std::vector<StoredAp> WithHistory(std::mt19937_64& rng, int count, double spacing_m, int batches,
                                  int n) {
  std::vector<StoredAp> aps;
  for (int j = 0; j < count; ++j) aps.push_back(Ap(spacing_m * j, 0.0));
  for (int batch = 0; batch < batches; ++batch) {
    for (StoredAp& a : aps) {
      AddResidual(&a, Median(a, Readings(rng, a.x_m, a.y_m, a.x_m, a.y_m, kOffsetNs, n)));
    }
  }
  return aps;
}

// The building's calibration at `p`.
ChangeTest Calibrate(const std::vector<StoredAp>& aps, double p) {
  std::vector<const StoredAp*> history;
  for (const StoredAp& a : aps) history.push_back(&a);
  return CalibrateChangeTest(history, p);
}

TEST(ChangeDetection, NullFalseAlarmRateMatchesTheStudentTClosedForm) {
  // 1500 independent buildings of 4 unchanged APs with 3 batches of history
  // each (pooled dof 4 x 2 = 8), then one more batch on which AP 0 is tested
  // as `map update` tests it. Under the model (i.i.d. normal batch
  // statistics, one variance) z is Student-t with the pooled dof, so the
  // alarms are Binomial(2000, P). One AP per building: the APs of a building
  // share the pooled s, and the batches of an AP its mean, so counting them
  // all would correlate the trials and widen the band beyond the binomial.
  // (The batch median of 100 skewed readings is slightly right-skewed: the
  // rate is ~0.103 at P = 0.1 by a 40000-trial numpy run, inside the band.)
  constexpr double kP = 0.1;
  constexpr int kBuildings = 1500;
  std::mt19937_64 rng(20261);
  int64_t tested = 0, alarms = 0;
  for (int building = 0; building < kBuildings; ++building) {
    const std::vector<StoredAp> aps = WithHistory(rng, 4, 10.0, 3, 100);
    const ChangeTest test = Calibrate(aps, kP);
    ASSERT_EQ(test.dof, 8);
    const StoredAp& a = aps[0];
    ASSERT_GE(a.resid_batches, kMinApHistory);
    ++tested;
    const double m = Median(a, Readings(rng, a.x_m, a.y_m, a.x_m, a.y_m, kOffsetNs, 100));
    alarms += ChangeZ(a, m, test) > test.threshold;
  }
  const double expected = kP * static_cast<double>(tested);
  const double sigma = std::sqrt(expected * (1.0 - kP));
  EXPECT_LE(std::abs(static_cast<double>(alarms) - expected), 3.0 * sigma)
      << alarms << " alarms in " << tested << " independent tests (expected " << expected << ")";
}

TEST(ChangeDetection, CalibrationNeedsPooledHistory) {
  // Two APs with two batches each: dof 2 < kMinPooledDof, no test.
  std::vector<StoredAp> aps = {Ap(0, 0), Ap(10, 0)};
  for (StoredAp& a : aps) {
    AddResidual(&a, 10.0);
    AddResidual(&a, 12.0);
  }
  const ChangeTest none = CalibrateChangeTest({&aps[0], &aps[1]}, 0.005);
  EXPECT_EQ(none.threshold, 0.0);
  for (StoredAp& a : aps) {
    AddResidual(&a, 11.0);
    AddResidual(&a, 13.0);
  }
  // dof 2 x (4 - 1) = 6: the threshold is Student's t_{0.995, 6} = 3.707.
  const ChangeTest test = CalibrateChangeTest({&aps[0], &aps[1]}, 0.005);
  EXPECT_EQ(test.dof, 6);
  EXPECT_NEAR(test.threshold, 3.7074, 1e-3);
  // s^2 = (M2_0 + M2_1) / 6 with M2 = 5 each (values 10, 12, 11, 13).
  EXPECT_NEAR(test.pooled_var_ns2, 10.0 / 6.0, 1e-12);
}

TEST(ChangeDetection, DetectsAReplacedAndAMovedApAndTellsThemApart) {
  constexpr double kP = 0.005;
  std::mt19937_64 rng(7);
  const std::vector<StoredAp> aps = WithHistory(rng, 6, 40.0, 4, 300);
  const ChangeTest test = Calibrate(aps, kP);
  ASSERT_GT(test.threshold, 0.0);
  // AP 0 replaced by a model 150 ns slower (another t_proc, Eq. 1): every
  // residual shifts by 150 ns.
  const StoredAp& replaced = aps[0];
  const Batch r = Readings(rng, replaced.x_m, replaced.y_m, replaced.x_m, replaced.y_m,
                           kOffsetNs + 150.0, 300);
  EXPECT_GT(ChangeZ(replaced, Median(replaced, r), test), test.threshold);
  EXPECT_FALSE(ClassifyMoved(replaced, r.x, r.y, r.t, r.o));
  // AP 1 moved 8 m, read from around its new place.
  const StoredAp& moved = aps[1];
  const Batch m = Readings(rng, moved.x_m + 8.0, moved.y_m, moved.x_m + 8.0, moved.y_m, kOffsetNs, 300);
  EXPECT_GT(ChangeZ(moved, Median(moved, m), test), test.threshold);
  EXPECT_TRUE(ClassifyMoved(moved, m.x, m.y, m.t, m.o));
  // AP 2 unchanged: no alarm on this batch.
  const StoredAp& same = aps[2];
  const Batch u = Readings(rng, same.x_m, same.y_m, same.x_m, same.y_m, kOffsetNs, 300);
  EXPECT_LT(ChangeZ(same, Median(same, u), test), test.threshold);
}

}  // namespace
}  // namespace peeploc::store::internal
