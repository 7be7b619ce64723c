// One contract battery over every registry entry, the paper's ranging pairs
// and the baselines alike (STYLE.md 8, issue 14 item 6): on noise-free data
// of the estimator's own model the truth is recovered within a tolerance the
// method can honestly meet, the result does not depend on AP order,
// translating the world translates the result, a test point hearing too few
// APs gets too_few_aps and no position, and no NaN ever leaves an estimator.
// Each entry gets the data its registry declaration asks for (needs()).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/baselines/baselines.h"
#include "peeploc/estimators/estimator.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"
#include "synthetic.h"

namespace peeploc::est {
namespace {

using testing::MakeSynthetic;
using testing::Synthetic;
using testing::SyntheticSpec;

constexpr double kCentimetre = 0.01;
// Fingerprints are taken on a square grid of this pitch (the RADAR survey
// grid); the test points of the fingerprint methods sit on grid nodes.
constexpr double kGridM = 2.5;

// What each entry is held to. A new registry entry must be added here
// (EveryRegistryEntryHasAContract fails otherwise).
struct Contract {
  // Data model the method is exact under: peeploc and naive fit the map with
  // 2/c (Eq. 6), so only 2/c data recovers their map exactly; oracle_slope is
  // given the true map and is exact under the per-AP slopes of Eq. 7.
  bool per_ap_slope = false;
  // Test points on fingerprint grid nodes (a fingerprint method cannot place
  // a point off its training grid exactly: it returns labels of the grid).
  bool on_grid = false;
  // Noise-free fix error bound and its reason (see the table).
  double fix_tol_m = kCentimetre;
  // The map's AP positions are checked against the truth to this bound (< 0:
  // the method has no AP map).
  double ap_tol_m = kCentimetre;
  // The method multilaterates (needs 3 APs); fingerprint methods match a
  // scan of any size and fix a point hearing 1 AP.
  bool multilaterates = true;
  // AP-order and translation tolerances of the fix. Ranging methods: only
  // the summation order of the cost changes under a permutation (1e-6 m), and
  // the LM stops at steps < 1e-10 relative while the shifted problem differs
  // by the rounding of ~1e2 m coordinates (1e-5 m).
  double order_tol_m = 1e-6;
  double shift_tol_m = 1e-5;
  // Translation tolerance of the map's AP coordinates (same reason).
  double ap_shift_tol_m = 1e-5;
  // Offset tolerance (RTT models): 1 cm of range is 2/c * 1 cm = 0.067 ns.
  double offset_tol_ns = kTwoOverC_ns_per_m * kCentimetre;
};

// rss_ranging's AP position is the best cell centre of a grid search
// (ranging_baselines.cc: grid_cell_m = 1 m refined twice by 4, so cells of
// 1/16 m) with no continuous refinement: the AP is within half a cell
// diagonal of the truth, and a translated world may flip the argmin between
// two near-equal neighbouring cells (one cell per coordinate). A fix from APs
// each displaced by up to a cell moves by about a cell in this geometry;
// measured 0.033 m (noise-free) and 0.041 m (shift).
constexpr double kRssCellM = 1.0 / 16.0;

const std::map<std::string, Contract>& Contracts() {
  static const std::map<std::string, Contract> kContracts = [] {
    std::map<std::string, Contract> c;
    c["naive"] = {};
    c["oracle_naive"] = {};
    c["oracle_slope"] = {.per_ap_slope = true};
    c["peeploc"] = {};
    // peeploc_nlos fits alpha_j jointly with (x, y, c), so it is exact under
    // per-AP slopes (and under 2/c). Noise-free readings put sigma on its floor
    // (1 ns) and mu on its lower bound (0.1 ns); c lands on the EMG's mode,
    // which for mu << sigma is ~mu below the data (measured 0.099 ns): a common
    // shift of every residual that moves neither the AP nor the fix (the
    // readings sit at that same mode, score 0). Offset bound: mu's 0.1 ns.
    c["peeploc_nlos"] = {.per_ap_slope = true, .offset_tol_ns = 0.1};
    // peeploc_joint starts from peeploc_nlos's map and, on exact crowd
    // positions, leaves the walks at zero: the same EMG mode shift of c.
    c["peeploc_joint"] = {.per_ap_slope = true, .offset_tol_ns = 0.1};
    // FTM ranges equal to the true distances and APs at their true
    // self-reported positions: multilateration is exact.
    c["ftm_openlocate"] = {};
    // rss_ranging: log-distance model fitted to the crowd's noise-free RSSI
    // (-40 - 20 log10 d) by a refined grid search; tolerances: kRssCellM above.
    c["rss_ranging"] = {.fix_tol_m = kRssCellM,
                       .ap_tol_m = 0.5 * std::sqrt(2.0) * kRssCellM + 1e-9,
                       .shift_tol_m = 2 * kRssCellM,
                       .ap_shift_tol_m = kRssCellM + 1e-9};
    // kNN on a grid node: the node's own fingerprint is at signal distance 0
    // (weight 1e6, fingerprints.cc) against ~1/dB for its neighbours, so the
    // fix is the node to ~1e-6 of the grid pitch.
    c["fingerprint_knn"] = {.on_grid = true, .ap_tol_m = -1, .multilaterates = false};
    // fingerprint_xgb: 100 boosting rounds fit the training nodes' labels
    // almost exactly, but shrinkage (lambda) and float labels (XGBoost) leave
    // millimetres (measured 4.4 mm on grid nodes); the features are indexed by
    // AP column, so a permutation changes split tie-breaking (measured 4.8 mm);
    // float labels around a shifted mean (base_score) cost 3.3 mm. Bound: 1 cm.
    c["fingerprint_xgb"] = {.on_grid = true, .ap_tol_m = -1, .multilaterates = false,
                            .order_tol_m = kCentimetre, .shift_tol_m = kCentimetre};
    // fingerprint_rf: one round of 100 parallel trees with row subsampling
    // (0.8) and per-split feature sampling (0.8): a grid node left out of a
    // tree's sample is predicted there from other nodes, so a training node is
    // placed only near itself (measured 2.96 m; bound: two grid pitches, i.e.
    // within the neighbouring grid cells). The feature sampling draws by AP
    // column, so permuting the APs draws another forest (measured 0.32 m;
    // bound: one pitch). Shift: float labels (measured 0.17 mm; bound 1 cm).
    c["fingerprint_rf"] = {.on_grid = true, .fix_tol_m = 2 * kGridM, .ap_tol_m = -1,
                           .multilaterates = false, .order_tol_m = kGridM,
                           .shift_tol_m = kCentimetre};
    return c;
  }();
  return kContracts;
}

Registry Everything() {
  Registry r;
  RegisterBuiltinEstimators(r);
  baselines::RegisterBaselineEstimators(r);
  return r;
}

DataNeeds NeedsOf(const Registry& registry, const std::string& name) {
  auto needs = registry.needs(name);
  EXPECT_TRUE(needs.ok()) << name;
  return needs.ok() ? needs.value() : 0;
}

// The log-distance RSSI of synthetic.h, for the fingerprint grid.
double Rssi(const Truth& truth, size_t j, double x, double y) {
  const double d = PlanarDistanceM(x, y, truth.aps.x_m[j], truth.aps.y_m[j]);
  return -40.0 - 20.0 * std::log10(std::max(d, 1.0));
}

// The noise-free world of `spec`, with the tables the entry declares it
// reads: fingerprints on a kGridM grid, FTM ranges = true distances (Eq. 2 with
// the turnaround removed), self-reported AP positions = the truth. The
// ranging tables (crowd, test RTT and RSSI) come from MakeSynthetic.
Synthetic MakeWorld(SyntheticSpec spec, const Contract& contract, DataNeeds needs) {
  spec.per_ap_slope = contract.per_ap_slope;
  spec.test_grid_m = contract.on_grid ? kGridM : 0.0;
  Synthetic s = MakeSynthetic(spec);
  const Truth& t = s.truth;
  const size_t m = s.obs.aps.size();
  const Rect& b = spec.bounds;
  if (needs & kNeedTrainingScans) {
    FingerprintTable& f = s.obs.fingerprints;
    int32_t scan = 0;
    for (double y = b.min.y; y <= b.max.y + 1e-9; y += kGridM) {
      for (double x = b.min.x; x <= b.max.x + 1e-9; x += kGridM, ++scan) {
        for (size_t j = 0; j < m; ++j) {
          f.scan.push_back(scan);
          f.x_m.push_back(x);
          f.y_m.push_back(y);
          f.floor.push_back(0);
          f.ap.push_back(static_cast<int32_t>(j));
          f.rssi_dbm.push_back(Rssi(t, j, x, y));
        }
      }
    }
  }
  if (needs & kNeedFtmRanges) {
    for (size_t p = 0; p < s.obs.test_points.size(); ++p) {
      for (size_t j = 0; j < m; ++j) {
        s.obs.ftm.point.push_back(static_cast<int32_t>(p));
        s.obs.ftm.ap.push_back(static_cast<int32_t>(j));
        s.obs.ftm.range_m.push_back(
            PlanarDistanceM(t.test_x_m[p], t.test_y_m[p], t.aps.x_m[j], t.aps.y_m[j]));
        s.obs.ftm.rssi_dbm.push_back(Rssi(t, j, t.test_x_m[p], t.test_y_m[p]));
      }
    }
  }
  if (needs & kNeedApReported) {
    s.obs.ap_reported.x_m = t.aps.x_m;
    s.obs.ap_reported.y_m = t.aps.y_m;
  }
  return s;
}

EstimatorOutput RunOn(const Registry& registry, const std::string& name, const Synthetic& data) {
  EXPECT_EQ(UnmetDataNeed(NeedsOf(registry, name), data.obs, &data.truth), std::nullopt);
  auto est = registry.Create(name, {});
  EXPECT_TRUE(est.ok()) << est.error().message;
  Result<ApTruthView> view = MakeApTruthView(data.obs, data.truth);
  EXPECT_TRUE(view.ok());
  const ApTruthView* oracle = est.value()->needs_ap_truth() ? &view.value() : nullptr;
  auto out = est.value()->Run(data.obs, oracle);
  EXPECT_TRUE(out.ok()) << name << ": " << out.error().ToString();
  return out.ok() ? std::move(out).value() : EstimatorOutput{};
}

Synthetic WorldFor(const Registry& registry, const std::string& name, SyntheticSpec spec = {}) {
  return MakeWorld(spec, Contracts().at(name), NeedsOf(registry, name));
}


// The RTT ranging models (crowd RTT map builders, the oracles' given maps)
// carry an offset and a slope that the noise-free data pins down too.
bool RttModel(DataNeeds needs) { return (needs & (kNeedCrowdRtt | kNeedApTruth)) != 0; }

TEST(EstimatorContract, EveryRegistryEntryHasAContract) {
  std::vector<std::string> expected;
  for (const auto& [name, contract] : Contracts()) expected.push_back(name);
  EXPECT_EQ(Everything().names(), expected);
}

TEST(EstimatorContract, OnlyOraclesReceiveTruth) {
  const Registry registry = Everything();
  for (const std::string& name : registry.names()) {
    const Synthetic data = WorldFor(registry, name);
    auto est = registry.Create(name, {});
    ASSERT_TRUE(est.ok());
    const bool oracle = name.rfind("oracle_", 0) == 0;
    EXPECT_EQ(est.value()->needs_ap_truth(), oracle) << name;
    EXPECT_EQ((NeedsOf(registry, name) & kNeedApTruth) != 0, oracle) << name;
    EXPECT_EQ(est.value()->name(), name);
    if (oracle) {
      auto out = est.value()->Run(data.obs, nullptr);
      ASSERT_FALSE(out.ok()) << name;
      EXPECT_EQ(out.error().message, name + " needs the AP truth (ApTruthView), got none");
    }
  }
}

TEST(EstimatorContract, NoiseFreeDataRecoveredWithinTheMethodsTolerance) {
  const Registry registry = Everything();
  for (const std::string& name : registry.names()) {
    SCOPED_TRACE(name);
    const Contract& contract = Contracts().at(name);
    const DataNeeds needs = NeedsOf(registry, name);
    const Synthetic data = WorldFor(registry, name);
    const EstimatorOutput out = RunOn(registry, name, data);
    ASSERT_EQ(out.aps.size(), data.obs.aps.size());
    ASSERT_EQ(out.fixes.size(), data.obs.test_points.size());
    // Fingerprint methods have no map; the oracles report the truth they were given.
    if (contract.ap_tol_m < 0.0) {
      EXPECT_FALSE(out.has_ap_map);
    }
    double worst_ap_m = 0.0;
    for (size_t j = 0; j < out.aps.size() && contract.ap_tol_m >= 0.0; ++j) {
      const ApEstimate& a = out.aps[j];
      EXPECT_EQ(a.ap, static_cast<int32_t>(j));
      EXPECT_EQ(a.status, FitStatus::kConverged) << ToString(a.status);
      worst_ap_m = std::max(worst_ap_m, std::hypot(a.x_m - data.truth.aps.x_m[j],
                                                   a.y_m - data.truth.aps.y_m[j]));
      if (!RttModel(needs)) continue;
      EXPECT_LT(std::abs(a.offset_ns - data.truth.aps.processing_ns[j]), contract.offset_tol_ns);
      // The slope: 2/c for the naive models, the generating alpha_j for the slope fits
      // (1 cm over the ~20 m typical range is 0.05% of alpha).
      EXPECT_NEAR(a.slope_ns_per_m, data.slope_ns_per_m[j], 5e-4 * data.slope_ns_per_m[j]);
    }
    double worst_m = 0.0;
    for (size_t p = 0; p < out.fixes.size(); ++p) {
      const ClientFix& f = out.fixes[p];
      EXPECT_EQ(f.point, static_cast<int32_t>(p));
      EXPECT_EQ(f.status, FitStatus::kConverged) << ToString(f.status);
      EXPECT_EQ(f.aps_used, static_cast<int32_t>(data.obs.aps.size()));
      worst_m = std::max(worst_m, std::hypot(f.x_m - data.truth.test_x_m[p],
                                             f.y_m - data.truth.test_y_m[p]));
    }
    if (contract.ap_tol_m >= 0.0) {
      EXPECT_LT(worst_ap_m, contract.ap_tol_m);
    }
    EXPECT_LT(worst_m, contract.fix_tol_m);
    std::printf("[ recovery ] %-16s worst AP error %.3g m, fix error %.3g m\n", name.c_str(),
                worst_ap_m, worst_m);
  }
}

// Index maps of the AP directory: new index of old AP j is perm[j].
Synthetic PermuteAps(const Synthetic& data, const std::vector<int32_t>& perm) {
  const size_t m = data.obs.aps.size();
  Synthetic out = data;
  for (size_t j = 0; j < m; ++j) {
    out.obs.aps.bssid[perm[j]] = data.obs.aps.bssid[j];
    out.truth.aps.x_m[perm[j]] = data.truth.aps.x_m[j];
    out.truth.aps.y_m[perm[j]] = data.truth.aps.y_m[j];
    out.truth.aps.processing_ns[perm[j]] = data.truth.aps.processing_ns[j];
    out.slope_ns_per_m[perm[j]] = data.slope_ns_per_m[j];
    if (data.obs.ap_reported.size() == m) {
      out.obs.ap_reported.x_m[perm[j]] = data.obs.ap_reported.x_m[j];
      out.obs.ap_reported.y_m[perm[j]] = data.obs.ap_reported.y_m[j];
    }
  }
  for (auto& ap : out.obs.crowd.ap) ap = perm[ap];
  for (auto& ap : out.obs.test.ap) ap = perm[ap];
  for (auto& ap : out.obs.fingerprints.ap) ap = perm[ap];
  for (auto& ap : out.obs.ftm.ap) ap = perm[ap];
  return out;
}

TEST(EstimatorContract, ResultDoesNotDependOnApOrder) {
  const Registry registry = Everything();
  for (const std::string& name : registry.names()) {
    SCOPED_TRACE(name);
    const Contract& contract = Contracts().at(name);
    SyntheticSpec spec;
    spec.noise_ns = 3.0;  // noisy RTT, so the answer is not simply the truth
    const Synthetic data = WorldFor(registry, name, spec);
    const size_t m = data.obs.aps.size();
    std::vector<int32_t> perm(m);  // a fixed derangement
    for (size_t j = 0; j < m; ++j) perm[j] = static_cast<int32_t>((j * 5 + 3) % m);
    const Synthetic permuted = PermuteAps(data, perm);
    const EstimatorOutput a = RunOn(registry, name, data);
    const EstimatorOutput b = RunOn(registry, name, permuted);
    ASSERT_EQ(a.aps.size(), m);
    ASSERT_EQ(b.aps.size(), m);
    for (size_t j = 0; j < m && contract.ap_tol_m >= 0.0; ++j) {
      const ApEstimate& x = a.aps[j];
      const ApEstimate& y = b.aps[perm[j]];
      EXPECT_EQ(x.status, y.status);
      EXPECT_NEAR(x.x_m, y.x_m, 1e-9);
      EXPECT_NEAR(x.y_m, y.y_m, 1e-9);
      EXPECT_NEAR(x.offset_ns, y.offset_ns, 1e-9);
      EXPECT_NEAR(x.slope_ns_per_m, y.slope_ns_per_m, 1e-12);
    }
    ASSERT_EQ(a.fixes.size(), b.fixes.size());
    double worst_m = 0.0;
    for (size_t p = 0; p < a.fixes.size(); ++p) {
      EXPECT_EQ(a.fixes[p].status, b.fixes[p].status);
      EXPECT_EQ(a.fixes[p].aps_used, b.fixes[p].aps_used);
      worst_m = std::max(worst_m, std::hypot(a.fixes[p].x_m - b.fixes[p].x_m,
                                             a.fixes[p].y_m - b.fixes[p].y_m));
    }
    // Only the summation order of the client cost changes (ranging methods).
    EXPECT_LE(worst_m, contract.order_tol_m);
    std::printf("[ ap order ] %-16s worst fix change %.3g m\n", name.c_str(), worst_m);
  }
}

Synthetic Translate(const Synthetic& data, double dx, double dy) {
  Synthetic moved = data;
  Rect& b = moved.obs.world.bounds;
  b = {{b.min.x + dx, b.min.y + dy}, {b.max.x + dx, b.max.y + dy}};
  for (auto& x : moved.obs.crowd.est_x_m) x += dx;
  for (auto& y : moved.obs.crowd.est_y_m) y += dy;
  for (auto& x : moved.obs.fingerprints.x_m) x += dx;
  for (auto& y : moved.obs.fingerprints.y_m) y += dy;
  for (auto& x : moved.obs.ap_reported.x_m) x += dx;
  for (auto& y : moved.obs.ap_reported.y_m) y += dy;
  for (auto& x : moved.truth.aps.x_m) x += dx;
  for (auto& y : moved.truth.aps.y_m) y += dy;
  for (auto& x : moved.truth.test_x_m) x += dx;
  for (auto& y : moved.truth.test_y_m) y += dy;
  return moved;
}

TEST(EstimatorContract, TranslatingTheWorldTranslatesTheResult) {
  const Registry registry = Everything();
  const double dx = 137.25, dy = -58.5;
  for (const std::string& name : registry.names()) {
    SCOPED_TRACE(name);
    const Contract& contract = Contracts().at(name);
    SyntheticSpec spec;
    spec.noise_ns = 3.0;
    const Synthetic data = WorldFor(registry, name, spec);
    const Synthetic moved = Translate(data, dx, dy);
    const EstimatorOutput a = RunOn(registry, name, data);
    const EstimatorOutput c = RunOn(registry, name, moved);
    ASSERT_EQ(a.aps.size(), c.aps.size());
    for (size_t j = 0; j < a.aps.size() && contract.ap_tol_m >= 0.0; ++j) {
      EXPECT_EQ(a.aps[j].status, c.aps[j].status);
      EXPECT_NEAR(a.aps[j].x_m + dx, c.aps[j].x_m, contract.ap_shift_tol_m);
      EXPECT_NEAR(a.aps[j].y_m + dy, c.aps[j].y_m, contract.ap_shift_tol_m);
      EXPECT_NEAR(a.aps[j].offset_ns, c.aps[j].offset_ns, 1e-4);
    }
    ASSERT_EQ(a.fixes.size(), c.fixes.size());
    double worst_m = 0.0;
    for (size_t p = 0; p < a.fixes.size(); ++p) {
      EXPECT_EQ(a.fixes[p].status, c.fixes[p].status);
      worst_m = std::max(worst_m, std::hypot(a.fixes[p].x_m + dx - c.fixes[p].x_m,
                                             a.fixes[p].y_m + dy - c.fixes[p].y_m));
    }
    EXPECT_LE(worst_m, contract.shift_tol_m);
    std::printf("[ shift    ] %-16s worst fix change %.3g m\n", name.c_str(), worst_m);
  }
}

// Point 0 hears nothing: its RTT, RSSI and FTM readings are not finite.
void Deafen(Observations& obs, int32_t point) {
  const double nan = std::nan("");
  for (size_t k = 0; k < obs.test.size(); ++k) {
    if (obs.test.point[k] != point) continue;
    obs.test.rtt_ns[k] = HUGE_VAL;
    obs.test.rssi_dbm[k] = nan;
  }
  for (size_t k = 0; k < obs.ftm.size(); ++k) {
    if (obs.ftm.point[k] == point) obs.ftm.range_m[k] = nan;
  }
}

TEST(EstimatorContract, TooFewApsGiveTooFewApsAndNoPosition) {
  const Registry registry = Everything();
  for (const std::string& name : registry.names()) {
    SCOPED_TRACE(name);
    const Contract& contract = Contracts().at(name);
    SyntheticSpec spec;
    spec.aps = 2;
    Synthetic data = WorldFor(registry, name, spec);
    Deafen(data.obs, 0);
    const EstimatorOutput out = RunOn(registry, name, data);
    ASSERT_EQ(out.fixes.size(), data.obs.test_points.size());
    // A point hearing no AP gets no fix from any method.
    EXPECT_EQ(out.fixes[0].status, FitStatus::kTooFewAps);
    EXPECT_EQ(out.fixes[0].aps_used, 0);
    EXPECT_EQ(out.fixes[0].x_m, 0.0);
    EXPECT_EQ(out.fixes[0].y_m, 0.0);
    for (size_t p = 1; p < out.fixes.size(); ++p) {
      const ClientFix& f = out.fixes[p];
      EXPECT_EQ(f.aps_used, 2);
      if (contract.multilaterates) {
        // Two circles do not fix a point in the plane (Eq. 8 needs 3 APs).
        EXPECT_EQ(f.status, FitStatus::kTooFewAps);
        EXPECT_EQ(f.x_m, 0.0);
        EXPECT_EQ(f.y_m, 0.0);
      } else {
        // Fingerprint matching needs no 3 APs: a 2-AP scan is matched against
        // the 2-AP training grid (fingerprint_estimators.cc fixes any
        // non-empty scan); its fix lies inside the grid.
        EXPECT_EQ(f.status, FitStatus::kConverged);
        EXPECT_GE(f.x_m, spec.bounds.min.x - 1e-9);
        EXPECT_LE(f.x_m, spec.bounds.max.x + 1e-9);
        EXPECT_GE(f.y_m, spec.bounds.min.y - 1e-9);
        EXPECT_LE(f.y_m, spec.bounds.max.y + 1e-9);
      }
    }
  }
}

bool AllFinite(const EstimatorOutput& out) {
  for (const ApEstimate& a : out.aps) {
    if (!std::isfinite(a.x_m) || !std::isfinite(a.y_m) || !std::isfinite(a.offset_ns) ||
        !std::isfinite(a.slope_ns_per_m)) {
      return false;
    }
    for (double c : a.covariance) {
      if (!std::isfinite(c)) return false;
    }
  }
  for (const ClientFix& f : out.fixes) {
    if (!std::isfinite(f.x_m) || !std::isfinite(f.y_m)) return false;
  }
  for (double d : out.device_offset_ns) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}

TEST(EstimatorContract, NoNanLeavesAnEstimator) {
  const Registry registry = Everything();
  const double nan = std::nan(""), inf = HUGE_VAL;
  for (const std::string& name : registry.names()) {
    SCOPED_TRACE(name);
    const DataNeeds needs = NeedsOf(registry, name);
    SyntheticSpec spec;
    spec.aps = 5;
    spec.noise_ns = 2.0;
    Synthetic data = WorldFor(registry, name, spec);
    CrowdTable& c = data.obs.crowd;
    // AP 0: poisoned rows among good ones (NaN position, inf RTT, NaN RSSI).
    for (size_t i = 0; i < 40; i += 4) {
      c.est_x_m[i] = nan;
      c.rtt_ns[i + 1] = inf;
      c.rssi_dbm[i + 2] = nan;
      c.est_y_m[i + 3] = -inf;
    }
    const size_t per_ap = static_cast<size_t>(spec.samples_per_ap);
    // AP 1: every sample at one spot (duplicates).
    for (size_t i = per_ap; i < 2 * per_ap; ++i) {
      c.est_x_m[i] = 12.0;
      c.est_y_m[i] = 7.0;
    }
    // AP 2: collinear samples along y = 5.
    for (size_t i = 2 * per_ap; i < 3 * per_ap; ++i) c.est_y_m[i] = 5.0;
    // AP 3: all RSSI NaN (centroid weights fall back to uniform).
    for (size_t i = 3 * per_ap; i < 4 * per_ap; ++i) c.rssi_dbm[i] = nan;
    // Test readings: NaN RTTs, NaN RSSI; fingerprints with NaN RSSI (AP not
    // heard); FTM NaN and inf ranges; AP 4 reports no position.
    for (size_t k = 0; k < data.obs.test.size(); k += 3) data.obs.test.rtt_ns[k] = nan;
    for (size_t k = 1; k < data.obs.test.size(); k += 7) data.obs.test.rssi_dbm[k] = nan;
    for (size_t k = 0; k < data.obs.fingerprints.size(); k += 7) {
      data.obs.fingerprints.rssi_dbm[k] = nan;
    }
    for (size_t k = 0; k < data.obs.ftm.size(); k += 5) data.obs.ftm.range_m[k] = nan;
    for (size_t k = 2; k < data.obs.ftm.size(); k += 9) data.obs.ftm.range_m[k] = inf;
    if (data.obs.ap_reported.size() == 5) {
      data.obs.ap_reported.x_m[4] = nan;
      data.obs.ap_reported.y_m[4] = nan;
    }
    // Point 0 hears only poisoned readings.
    Deafen(data.obs, 0);
    const EstimatorOutput out = RunOn(registry, name, data);
    EXPECT_TRUE(AllFinite(out));
    ASSERT_EQ(out.fixes.size(), data.obs.test_points.size());
    EXPECT_EQ(out.fixes[0].status, FitStatus::kTooFewAps);
    EXPECT_EQ(out.fixes[0].x_m, 0.0);
    EXPECT_EQ(out.fixes[0].y_m, 0.0);
    if (out.has_ap_map && (needs & kNeedCrowdRtt)) {
      EXPECT_EQ(out.aps[0].status, FitStatus::kConverged);
      EXPECT_EQ(out.aps[0].samples, spec.samples_per_ap - 30);  // NaN RSSI rows stay usable
      EXPECT_EQ(out.aps[1].status, FitStatus::kDegenerateGeometry);
      EXPECT_EQ(out.aps[2].status, FitStatus::kDegenerateGeometry);
      EXPECT_EQ(out.aps[3].status, FitStatus::kConverged);
      for (int j : {1, 2}) {
        EXPECT_EQ(out.aps[j].x_m, 0.0);
        EXPECT_EQ(out.aps[j].y_m, 0.0);
        EXPECT_EQ(out.aps[j].offset_ns, 0.0);
      }
    }
    if (name == "ftm_openlocate") {
      // An AP that reports no position is not on the map.
      EXPECT_NE(out.aps[4].status, FitStatus::kConverged);
    }
  }
}

}  // namespace
}  // namespace peeploc::est
