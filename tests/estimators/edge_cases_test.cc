// Numerical edge cases of the ranging estimators (issue 8): collinear crowd,
// one sample position, duplicated samples, an AP outside the bounds, RTTs below
// the offset bound, infinite / NaN / overflowing inputs and fewer than 3 usable
// APs. Each must give a FitStatus (and the run a note that counts it), never a
// NaN or infinity in the output and never a crash. The contract battery
// (estimator_contract_test.cc) covers fewer than 3 APs heard, poisoned rows
// among good ones, all samples at one spot, collinear along an axis and NaN
// RSSI; this file covers the rest, on every registered estimator where the
// case applies.
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/estimator.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/registry.h"
#include "synthetic.h"

namespace peeploc::est {
namespace {

using testing::MakeSynthetic;
using testing::Synthetic;
using testing::SyntheticSpec;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Registry Builtins() {
  Registry r;
  RegisterBuiltinEstimators(r);
  return r;
}

bool IsKnownStatus(FitStatus s) {
  return static_cast<uint8_t>(s) <= static_cast<uint8_t>(FitStatus::kUnknownDeviceOffset);
}

// The output contract: sizes, indices, finite numbers, zero coordinates for
// every failed AP or fix, and a fix inside the search box.
void ExpectContract(const EstimatorOutput& out, const Observations& obs, const Rect& box) {
  ASSERT_EQ(out.aps.size(), obs.aps.size());
  ASSERT_EQ(out.fixes.size(), obs.test_points.size());
  EXPECT_FALSE(out.note.empty());
  for (size_t j = 0; j < out.aps.size(); ++j) {
    const ApEstimate& a = out.aps[j];
    SCOPED_TRACE("AP " + std::to_string(j) + " " + ToString(a.status));
    EXPECT_EQ(a.ap, static_cast<int32_t>(j));
    EXPECT_TRUE(IsKnownStatus(a.status));
    EXPECT_TRUE(std::isfinite(a.x_m) && std::isfinite(a.y_m) && std::isfinite(a.offset_ns) &&
                std::isfinite(a.slope_ns_per_m));
    for (double c : a.covariance) EXPECT_TRUE(std::isfinite(c));
    if (a.status != FitStatus::kConverged) {
      EXPECT_EQ(a.x_m, 0.0);
      EXPECT_EQ(a.y_m, 0.0);
      EXPECT_EQ(a.offset_ns, 0.0);
    }
  }
  for (size_t p = 0; p < out.fixes.size(); ++p) {
    const ClientFix& f = out.fixes[p];
    SCOPED_TRACE("point " + std::to_string(p) + " " + ToString(f.status));
    EXPECT_EQ(f.point, static_cast<int32_t>(p));
    EXPECT_TRUE(IsKnownStatus(f.status));
    EXPECT_TRUE(std::isfinite(f.x_m) && std::isfinite(f.y_m));
    if (f.status == FitStatus::kConverged) {
      EXPECT_GE(f.x_m, box.min.x);
      EXPECT_LE(f.x_m, box.max.x);
      EXPECT_GE(f.y_m, box.min.y);
      EXPECT_LE(f.y_m, box.max.y);
    } else {
      EXPECT_EQ(f.x_m, 0.0);
      EXPECT_EQ(f.y_m, 0.0);
    }
  }
  ASSERT_EQ(out.device_offset_ns.size(), out.device_offset_known.size());
  for (size_t d = 0; d < out.device_offset_ns.size(); ++d) {
    EXPECT_TRUE(std::isfinite(out.device_offset_ns[d]));
    if (out.device_offset_known[d] == 0) {
      EXPECT_EQ(out.device_offset_ns[d], 0.0);
    }
  }
}

// Runs `name` with `params` on `data`; the oracle view is built from the truth.
EstimatorOutput RunChecked(const std::string& name, const Synthetic& data,
                           const std::map<std::string, std::string>& params = {}) {
  const Registry registry = Builtins();
  auto est = registry.Create(name, params);
  EXPECT_TRUE(est.ok()) << (est.ok() ? "" : est.error().message);
  if (!est.ok()) return {};
  Result<ApTruthView> view = MakeApTruthView(data.obs, data.truth);
  EXPECT_TRUE(view.ok());
  const ApTruthView* oracle = est.value()->needs_ap_truth() ? &view.value() : nullptr;
  auto out = est.value()->Run(data.obs, oracle);
  EXPECT_TRUE(out.ok()) << name << ": " << (out.ok() ? "" : out.error().ToString());
  if (!out.ok()) return {};
  ExpectContract(out.value(), data.obs, data.obs.world.bounds);
  return std::move(out).value();
}

size_t PerAp(const SyntheticSpec& spec) { return static_cast<size_t>(spec.samples_per_ap); }

// ---- crowd geometry ----------------------------------------------------------

TEST(EstimatorEdgeCases, CollinearCrowdOnADiagonalIsDegenerateGeometry) {
  // AP 0's samples on the diagonal y = 0.5 x + 2 (not axis-aligned, so the
  // sample covariance has no exact zero entry): its smaller eigenvalue is zero
  // up to rounding, below min_spread_m = 1 m.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  for (size_t i = 0; i < PerAp(spec); ++i) {
    data.obs.crowd.est_y_m[i] = 0.5 * data.obs.crowd.est_x_m[i] + 2.0;
  }
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    ASSERT_EQ(out.aps.size(), 6u);
    EXPECT_EQ(out.aps[0].status, FitStatus::kDegenerateGeometry);
    EXPECT_EQ(out.aps[0].samples, spec.samples_per_ap);
    // The fixes drop the unresolved AP and still use the other five.
    for (const ClientFix& f : out.fixes) {
      EXPECT_EQ(f.status, FitStatus::kConverged);
      EXPECT_EQ(f.aps_used, 5);
    }
    EXPECT_EQ(out.note, name + ": 5/6 APs usable (1 degenerate_geometry), 10/10 fixes, "
                               "1 crowd device(s)");
  }
}

TEST(EstimatorEdgeCases, CrowdInsideTheMinimumSpreadIsDegenerateEvenWithSpreadZeroAllowed) {
  // All samples at one spot with min_spread_m = 0: the spread is exactly 0 and
  // the AP is not identifiable (every point on a circle fits), so the fit
  // must not run.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  for (size_t i = 0; i < PerAp(spec); ++i) {
    data.obs.crowd.est_x_m[i] = 20.0;
    data.obs.crowd.est_y_m[i] = 10.0;
  }
  const EstimatorOutput out = RunChecked("peeploc", data, {{"min_spread_m", "0"}});
  EXPECT_EQ(out.aps[0].status, FitStatus::kDegenerateGeometry);
}

TEST(EstimatorEdgeCases, CollinearCrowdWithSpreadCheckOffNeverGivesNan) {
  // min_spread_m = 0 lets the fit run on samples along a line through the
  // middle of the building: the AP is then only known up to its mirror image
  // in that line, and the Jacobian is rank-deficient where the AP sits on it.
  // Whatever the LM returns, it is a status and finite numbers.
  SyntheticSpec spec;
  spec.noise_ns = 2.0;
  Synthetic data = MakeSynthetic(spec);
  for (size_t j = 0; j < 6; ++j) {
    for (size_t i = j * PerAp(spec); i < (j + 1) * PerAp(spec); ++i) {
      data.obs.crowd.est_y_m[i] = 0.5 * data.obs.crowd.est_x_m[i] + 2.0;
    }
  }
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    RunChecked(name, data, {{"min_spread_m", "0"}});
  }
}

TEST(EstimatorEdgeCases, OneSampleIsTooFewSamples) {
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  // Keep one row of AP 0 (drop rows 1 .. per_ap - 1).
  CrowdTable& c = data.obs.crowd;
  const auto erase = [&](auto& v) {
    v.erase(v.begin() + 1, v.begin() + static_cast<std::ptrdiff_t>(PerAp(spec)));
  };
  erase(c.time_ns);
  erase(c.walk);
  erase(c.est_x_m);
  erase(c.est_y_m);
  erase(c.ap);
  erase(c.rtt_cycles);
  erase(c.rtt_ns);
  erase(c.rssi_dbm);
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    EXPECT_EQ(out.aps[0].status, FitStatus::kTooFewSamples);
    EXPECT_EQ(out.aps[0].samples, 1);
    EXPECT_EQ(out.aps[0].slope_ns_per_m, kTwoOverC_ns_per_m);
  }
}

TEST(EstimatorEdgeCases, DuplicatedRowsGiveTheSameMap) {
  // Every crowd row twice (adjacent): the Eq. 6 cost doubles, so the
  // minimiser is unchanged. Only rounding of the doubled sums differs
  // (relative 1e-16 per term); the LM stops at steps below 1e-10 relative,
  // so 1e-6 m / 1e-5 ns is far above the difference.
  SyntheticSpec spec;
  spec.noise_ns = 3.0;
  const Synthetic data = MakeSynthetic(spec);
  Synthetic doubled = data;
  CrowdTable& c = doubled.obs.crowd;
  c = CrowdTable{};
  const CrowdTable& s = data.obs.crowd;
  for (size_t i = 0; i < s.ap.size(); ++i) {
    for (int copy = 0; copy < 2; ++copy) {
      c.time_ns.push_back(s.time_ns[i]);
      c.walk.push_back(s.walk[i]);
      c.est_x_m.push_back(s.est_x_m[i]);
      c.est_y_m.push_back(s.est_y_m[i]);
      c.ap.push_back(s.ap[i]);
      c.rtt_cycles.push_back(s.rtt_cycles[i]);
      c.rtt_ns.push_back(s.rtt_ns[i]);
      c.rssi_dbm.push_back(s.rssi_dbm[i]);
    }
  }
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    // grid_samples >= 2 n, so the start grid ranks on all rows in both runs.
    const std::map<std::string, std::string> params = {{"grid_samples", "1000"}};
    const EstimatorOutput a = RunChecked(name, data, params);
    const EstimatorOutput b = RunChecked(name, doubled, params);
    for (size_t j = 0; j < a.aps.size(); ++j) {
      EXPECT_EQ(a.aps[j].status, FitStatus::kConverged);
      EXPECT_EQ(b.aps[j].status, FitStatus::kConverged);
      EXPECT_EQ(b.aps[j].samples, 2 * a.aps[j].samples);
      EXPECT_NEAR(a.aps[j].x_m, b.aps[j].x_m, 1e-6);
      EXPECT_NEAR(a.aps[j].y_m, b.aps[j].y_m, 1e-6);
      EXPECT_NEAR(a.aps[j].offset_ns, b.aps[j].offset_ns, 1e-5);
      EXPECT_NEAR(a.aps[j].slope_ns_per_m, b.aps[j].slope_ns_per_m, 1e-9);
    }
    for (size_t p = 0; p < a.fixes.size(); ++p) {
      EXPECT_EQ(a.fixes[p].status, b.fixes[p].status);
      EXPECT_NEAR(a.fixes[p].x_m, b.fixes[p].x_m, 1e-5);
      EXPECT_NEAR(a.fixes[p].y_m, b.fixes[p].y_m, 1e-5);
    }
  }
}

// ---- bounds --------------------------------------------------------------------

TEST(EstimatorEdgeCases, ApOutsideTheBoundsIsOnTheBoxEdgeOrFoundWithAMargin) {
  // AP 0 moved 10 m beyond the east wall (noise-free data). With the outline
  // as the box the estimate is clamped onto the wall (x = max.x, a KKT point of
  // Eq. 6 on the box); with margin_m = 15 the box contains it and it is
  // recovered to a centimetre.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  const double ap_x = spec.bounds.max.x + 10.0, ap_y = data.truth.aps.y_m[0];
  data.truth.aps.x_m[0] = ap_x;
  for (size_t i = 0; i < PerAp(spec); ++i) {
    const double d = PlanarDistanceM(data.obs.crowd.est_x_m[i], data.obs.crowd.est_y_m[i], ap_x, ap_y);
    data.obs.crowd.rtt_ns[i] = PredictRttNs(d, data.truth.aps.processing_ns[0], kTwoOverC_ns_per_m);
  }
  for (size_t k = 0; k < data.obs.test.size(); ++k) {
    if (data.obs.test.ap[k] != 0) continue;
    const size_t p = static_cast<size_t>(data.obs.test.point[k]);
    const double d = PlanarDistanceM(data.truth.test_x_m[p], data.truth.test_y_m[p], ap_x, ap_y);
    data.obs.test.rtt_ns[k] = PredictRttNs(d, data.truth.aps.processing_ns[0], kTwoOverC_ns_per_m);
  }
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput clamped = RunChecked(name, data);
    EXPECT_EQ(clamped.aps[0].status, FitStatus::kConverged);
    EXPECT_EQ(clamped.aps[0].x_m, spec.bounds.max.x);
    const EstimatorOutput found = RunChecked(name, data, {{"margin_m", "15"}});
    EXPECT_EQ(found.aps[0].status, FitStatus::kConverged);
    EXPECT_LT(std::hypot(found.aps[0].x_m - ap_x, found.aps[0].y_m - ap_y), 0.01);
  }
  for (const std::string name : {"oracle_naive", "oracle_slope"}) {
    SCOPED_TRACE(name);
    // The oracle is given the true position outside the box; the fixes use it.
    const EstimatorOutput out = RunChecked(name, data);
    EXPECT_EQ(out.aps[0].x_m, ap_x);
    for (size_t p = 0; p < out.fixes.size(); ++p) {
      EXPECT_EQ(out.fixes[p].status, FitStatus::kConverged);
      EXPECT_LT(std::hypot(out.fixes[p].x_m - data.truth.test_x_m[p],
                           out.fixes[p].y_m - data.truth.test_y_m[p]),
                0.01);
    }
  }
}

TEST(EstimatorEdgeCases, ZeroAreaBuildingGivesFiniteOutput) {
  // A building outline that is a single point (min == max passes validation):
  // every box collapses, all positions are that point.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  data.obs.world.bounds = {{5.0, 5.0}, {5.0, 5.0}};
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    // The fitted maps have no spread in a point-sized box (every AP is
    // degenerate, so no fix); the oracles' true maps still fix every point,
    // at that point.
    const bool oracle = name.rfind("oracle_", 0) == 0;
    for (const ClientFix& f : out.fixes) {
      EXPECT_EQ(f.status, oracle ? FitStatus::kConverged : FitStatus::kDegenerateGeometry);
      if (f.status != FitStatus::kConverged) continue;
      EXPECT_EQ(f.x_m, 5.0);
      EXPECT_EQ(f.y_m, 5.0);
    }
  }
}

// ---- RTT below the offset bound -------------------------------------------------

TEST(EstimatorEdgeCases, CrowdRttBelowTheOffsetBoundClampsTheOffset) {
  // AP 0's processing delay 5 us, below c_min = 8 us: the offset sits on its
  // lower bound and the position absorbs the rest (a shorter reading looks
  // closer); the fit is a KKT point on the box, finite, with a status.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  for (size_t i = 0; i < PerAp(spec); ++i) data.obs.crowd.rtt_ns[i] -= data.truth.aps.processing_ns[0] - 5000.0;
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    EXPECT_EQ(out.aps[0].status, FitStatus::kConverged);  // a KKT point on the box
    EXPECT_EQ(out.aps[0].offset_ns, 8000.0);
  }
  // Every RTT of every AP below the bound, some negative.
  for (double& t : data.obs.crowd.rtt_ns) t = t - 11000.0;
  for (double& t : data.obs.test.rtt_ns) t = t - 11000.0;
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    RunChecked(name, data);
  }
}

TEST(EstimatorEdgeCases, ClientRttBelowTheOffsetGivesAFiniteFix) {
  // Test readings shorter than every AP's offset (t_j < c_j: a negative range).
  // The least-squares fix sits where the model is smallest -- on an AP (the
  // kink of Eq. 8, see FitClientPosition) or the box; it is a status and a
  // position inside the box.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  for (double& t : data.obs.test.rtt_ns) t = 100.0;
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    RunChecked(name, data);
  }
}

// ---- non-finite and overflowing inputs -------------------------------------------

TEST(EstimatorEdgeCases, EveryCrowdRowNonFiniteLeavesNoApAndNoFix) {
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  for (size_t i = 0; i < data.obs.crowd.size(); ++i) {
    data.obs.crowd.rtt_ns[i] = i % 2 == 0 ? kNan : -kInf;
  }
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    for (const ApEstimate& a : out.aps) {
      EXPECT_EQ(a.status, FitStatus::kTooFewSamples);
      EXPECT_EQ(a.samples, 0);
    }
    for (const ClientFix& f : out.fixes) {
      EXPECT_EQ(f.status, FitStatus::kTooFewAps);
      EXPECT_EQ(f.aps_used, 0);
    }
    EXPECT_EQ(out.note, name + ": 0/6 APs usable (6 too_few_samples), 0/10 fixes "
                               "(10 too_few_aps), 1 crowd device(s)");
  }
}

TEST(EstimatorEdgeCases, OverflowingFiniteInputsGiveAStatusNotNan) {
  // Finite values whose squares overflow: positions 1e200 m (d^2 = inf) and
  // RTTs 1e300 ns (r^2 = inf). The cost is infinite everywhere, so no start
  // can be refined.
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  CrowdTable& c = data.obs.crowd;
  for (size_t i = 0; i < PerAp(spec); i += 10) c.est_x_m[i] = 1e200;      // AP 0
  for (size_t i = PerAp(spec); i < 2 * PerAp(spec); ++i) c.rtt_ns[i] = 1e300;  // AP 1
  for (size_t i = 2 * PerAp(spec); i < 3 * PerAp(spec); ++i) c.rssi_dbm[i] = kInf;  // AP 2
  for (size_t k = 0; k < data.obs.test.size(); ++k) {
    if (data.obs.test.point[k] == 1) data.obs.test.rtt_ns[k] = 1e300;
  }
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    // Point 1's readings overflow the client cost: no fix.
    EXPECT_NE(out.fixes[1].status, FitStatus::kConverged);
    if (!out.has_ap_map) continue;
    EXPECT_NE(out.aps[0].status, FitStatus::kConverged);
    EXPECT_NE(out.aps[1].status, FitStatus::kConverged);
    // +inf RSSI only loses the centroid start (uniform weights instead).
    EXPECT_EQ(out.aps[2].status, FitStatus::kConverged);
  }
}

TEST(EstimatorEdgeCases, NonFiniteOracleTruthIsUnresolvedNotNan) {
  SyntheticSpec spec;
  spec.device_offset_ns = {0.0, 30.0};
  spec.test_devices = {0, 1};
  Synthetic data = MakeSynthetic(spec);
  auto view = MakeApTruthView(data.obs, data.truth);
  ASSERT_TRUE(view.ok());
  view.value().x_m[0] = kNan;
  view.value().offset_ns[1] = kInf;
  view.value().device_offset_ns[1] = kNan;
  for (const std::string name : {"oracle_naive", "oracle_slope"}) {
    SCOPED_TRACE(name);
    auto est = Builtins().Create(name, {});
    ASSERT_TRUE(est.ok());
    auto out = est.value()->Run(data.obs, &view.value());
    ASSERT_TRUE(out.ok());
    ExpectContract(out.value(), data.obs, data.obs.world.bounds);
    EXPECT_EQ(out->aps[0].status, FitStatus::kDegenerateGeometry);
    EXPECT_EQ(out->aps[1].status, FitStatus::kDegenerateGeometry);
    EXPECT_EQ(out->device_offset_known[1], 0);
    for (size_t p = 0; p < out->fixes.size(); ++p) {
      EXPECT_EQ(out->fixes[p].status,
                p % 2 == 1 ? FitStatus::kUnknownDeviceOffset : FitStatus::kConverged);
    }
  }
}

TEST(EstimatorEdgeCases, InfiniteOutlineIsAnErrorNamingTheKey) {
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  data.obs.world.bounds.min.y = -kInf;
  for (const std::string& name : Builtins().names()) {
    auto est = Builtins().Create(name, {});
    ASSERT_TRUE(est.ok());
    auto view = MakeApTruthView(data.obs, data.truth);
    auto out = est.value()->Run(data.obs, est.value()->needs_ap_truth() ? &view.value() : nullptr);
    ASSERT_FALSE(out.ok()) << name;
    EXPECT_EQ(out.error().ToString(), "world.bounds: building outline must be finite with min <= max");
  }
}

// ---- fewer than 3 usable APs ---------------------------------------------------

TEST(EstimatorEdgeCases, ThreeApsHeardButOneUnresolvedIsTooFewAps) {
  SyntheticSpec spec;
  spec.aps = 3;
  Synthetic data = MakeSynthetic(spec);
  for (size_t i = 0; i < PerAp(spec); ++i) data.obs.crowd.est_y_m[i] = 5.0;  // AP 0 collinear
  for (const std::string name : {"peeploc", "naive"}) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    for (const ClientFix& f : out.fixes) {
      EXPECT_EQ(f.status, FitStatus::kTooFewAps);
      EXPECT_EQ(f.aps_used, 2);
    }
  }
}

TEST(EstimatorEdgeCases, PointWithoutReadingsIsTooFewAps) {
  SyntheticSpec spec;
  Synthetic data = MakeSynthetic(spec);
  data.obs.test_points.device.push_back(0);  // point 10: no readings at all
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    Synthetic d = data;
    d.truth.test_x_m.push_back(0.0);
    d.truth.test_y_m.push_back(0.0);
    const EstimatorOutput out = RunChecked(name, d);
    EXPECT_EQ(out.fixes[10].status, FitStatus::kTooFewAps);
    EXPECT_EQ(out.fixes[10].aps_used, 0);
  }
}

TEST(EstimatorEdgeCases, EmptyDataSetGivesEmptyOutput) {
  Synthetic data;
  data.obs.world.bounds = {{0.0, 0.0}, {10.0, 10.0}};
  for (const std::string& name : Builtins().names()) {
    SCOPED_TRACE(name);
    const EstimatorOutput out = RunChecked(name, data);
    EXPECT_TRUE(out.aps.empty());
    EXPECT_TRUE(out.fixes.empty());
  }
}

// ---- the fits directly -------------------------------------------------------------

TEST(FitClientEdgeCases, ColocatedApsAreDegenerateGeometry) {
  // Three APs at one spot: only the range to that spot is known (a circle).
  ClientFitOptions options;
  options.bounds = {{0.0, 0.0}, {40.0, 25.0}};
  std::vector<ClientAp> aps(3);
  for (ClientAp& a : aps) {
    a = ClientAp{20.0, 12.0, 10000.0, kTwoOverC_ns_per_m,
                 PredictRttNs(8.0, 10000.0, kTwoOverC_ns_per_m)};
  }
  const ClientPosition pos = FitClientPosition(aps, options);
  EXPECT_EQ(pos.status, FitStatus::kDegenerateGeometry);
  EXPECT_EQ(pos.x_m, 0.0);
  EXPECT_EQ(pos.y_m, 0.0);
}

TEST(FitClientEdgeCases, NonFiniteApOrReadingIsNoFix) {
  ClientFitOptions options;
  options.bounds = {{0.0, 0.0}, {40.0, 25.0}};
  const std::vector<ClientAp> good = {
      {5.0, 5.0, 10000.0, kTwoOverC_ns_per_m, PredictRttNs(10.0, 10000.0, kTwoOverC_ns_per_m)},
      {35.0, 5.0, 10000.0, kTwoOverC_ns_per_m, PredictRttNs(20.0, 10000.0, kTwoOverC_ns_per_m)},
      {20.0, 20.0, 10000.0, kTwoOverC_ns_per_m, PredictRttNs(12.0, 10000.0, kTwoOverC_ns_per_m)}};
  for (int field = 0; field < 5; ++field) {
    for (double bad : {kNan, kInf, -kInf}) {
      std::vector<ClientAp> aps = good;
      double* f[] = {&aps[1].x_m, &aps[1].y_m, &aps[1].offset_ns, &aps[1].slope_ns_per_m,
                     &aps[1].rtt_ns};
      *f[field] = bad;
      const ClientPosition pos = FitClientPosition(aps, options);
      SCOPED_TRACE(std::to_string(field) + " " + std::to_string(bad));
      EXPECT_NE(pos.status, FitStatus::kConverged) << ToString(pos.status);
      EXPECT_EQ(pos.x_m, 0.0);
      EXPECT_EQ(pos.y_m, 0.0);
    }
  }
}

TEST(FitApEdgeCases, NonFiniteOptionsGiveAStatusNotNan) {
  // The estimators validate the outline; the fit itself must still not
  // return NaN when called with a non-finite box or offset range.
  std::vector<double> x, y, t;
  for (int i = 0; i < 50; ++i) {
    x.push_back(1.0 + (i * 7) % 30);
    y.push_back(1.0 + (i * 11) % 20);
    t.push_back(PredictRttNs(PlanarDistanceM(x.back(), y.back(), 12.0, 9.0), 10000.0,
                             kTwoOverC_ns_per_m));
  }
  for (int which = 0; which < 3; ++which) {
    ApFitOptions o;
    o.bounds = {{0.0, 0.0}, {40.0, 25.0}};
    if (which == 0) o.bounds.max.x = kNan;
    if (which == 1) o.bounds.min.y = -kInf;
    if (which == 2) o.offset_max_ns = kNan;
    const ApFit fit = FitApLocation(x, y, t, {}, o);
    SCOPED_TRACE(which);
    EXPECT_TRUE(std::isfinite(fit.x_m) && std::isfinite(fit.y_m) && std::isfinite(fit.offset_ns));
    for (double c : fit.covariance) EXPECT_TRUE(std::isfinite(c));
    // A NaN or infinite bound constrains nothing (no comparison with it
    // holds), so the noise-free samples give the true AP, converged.
    EXPECT_EQ(fit.status, FitStatus::kConverged);
    EXPECT_NEAR(fit.x_m, 12.0, 1e-6);
    EXPECT_NEAR(fit.y_m, 9.0, 1e-6);
    EXPECT_NEAR(fit.offset_ns, 10000.0, 1e-6);
  }
}

}  // namespace
}  // namespace peeploc::est
