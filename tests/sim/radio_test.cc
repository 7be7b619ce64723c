// RadioModel / NlosModel: the statistics the simulator promises (sim/radio.h,
// docs/nlos-model.md). Tolerances are 4 standard errors of the estimate.
#include "peeploc/sim/radio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "peeploc/core/ranging_model.h"
#include "peeploc/core/units.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {
namespace {

constexpr double kCycleNs = 25.0 / 6.0;

struct Stats {
  double n = 0, sum = 0, sum2 = 0;
  void Add(double x) { n += 1; sum += x; sum2 += x * x; }
  double Mean() const { return sum / n; }
  double Var() const { return (sum2 - sum * sum / n) / (n - 1); }
  double Se() const { return std::sqrt(Var() / n); }
};

// Least squares y = a + b x with the offset free; slope and its standard error.
struct LineFit {
  double slope = 0, slope_se = 0, offset = 0;
};
LineFit FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  LineFit fit;
  fit.slope = sxy / sxx;
  fit.offset = my - fit.slope * mx;
  double rss = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - fit.offset - fit.slope * x[i];
    rss += r * r;
  }
  fit.slope_se = std::sqrt(rss / (n - 2) / sxx);
  return fit;
}

SimAp MakeAp(Vec2 position, double z_m, double processing_ns) {
  SimAp ap;
  ap.bssid = "02:00:00:00:00:01";
  ap.position = position;
  ap.z_m = z_m;
  ap.model_name = "netgear_r6300v2";
  ap.processing_ns = processing_ns;
  ap.tx_power_dbm = 20.0;
  return ap;
}

Scenario BaseScenario(NlosModelKind nlos_model) {
  Scenario s = DefaultScenario();
  s.building.length_m = 100.0;
  s.building.width_m = 100.0;
  s.client.height_m = 1.3;
  s.radio.nlos.model = nlos_model;
  if (s.ap_models.empty()) s.ap_models["netgear_r6300v2"] = ApModelConfig{};
  return s;
}

std::vector<Material> Materials(const Scenario& s) {
  std::vector<Material> out;
  for (const auto& [name, m] : s.materials) {
    out.push_back({name, m.attenuation_db, m.excess_delay_ns, m.multipath_excess});
  }
  return out;
}

int32_t MaterialIndex(const Scenario& s, const std::string& name) {
  int32_t i = 0;
  for (const auto& [n, m] : s.materials) {
    if (n == name) return i;
    ++i;
  }
  return -1;
}

// A closed 6 m x 6 m room centred on c.
std::vector<Wall> Room(Vec2 c, int32_t material) {
  const Vec2 a{c.x - 3, c.y - 3}, b{c.x + 3, c.y - 3}, d{c.x + 3, c.y + 3}, e{c.x - 3, c.y + 3};
  return {{{a, b}, material, false}, {{b, d}, material, false}, {{d, e}, material, false},
          {{e, a}, material, false}};
}

TEST(RadioModel, LosMeanRttIsEq1) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 2.5, 10250.0)};
  const RadioModel radio(s, walls, aps, 1);
  RandomStream rng(1, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  for (double d : {3.0, 10.0, 30.0}) {
    const PathGeometry path = radio.Path(0, {50 + d, 50});
    const double slant = std::hypot(d, 2.5 - 1.3);
    EXPECT_NEAR(path.slant_range_m, slant, 1e-12);
    EXPECT_NEAR(path.planar_range_m, d, 1e-12);
    const double expected = 2.0 * slant / kSpeedOfLight_m_per_ns + 10250.0;
    EXPECT_NEAR(radio.MeanRttNs(0, path, -50.0, 0.0), expected, 1e-9);
    Stats rtt;
    for (int i = 0; i < 20000; ++i) {
      const double rssi = radio.SampleRssi(path, rng);
      rtt.Add(CyclesToNs(radio.SampleRttCycles(0, path, rssi, 0.0, rng)));
    }
    // Outliers are one-sided: their mean outlier_fraction * outlier_scale_ns
    // belongs to the model's mean.
    const double outlier_mean = s.radio.noise.outlier_fraction * s.radio.noise.outlier_scale_ns;
    EXPECT_NEAR(rtt.Mean(), expected + outlier_mean, 4 * rtt.Se()) << "d = " << d;
  }
}

TEST(RadioModel, ClientOffsetAddsToProcessingDelay) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 1.3, 9000.0)};
  const RadioModel radio(s, walls, aps, 1);
  const PathGeometry path = radio.Path(0, {60, 50});
  EXPECT_NEAR(radio.MeanRttNs(0, path, -50.0, 123.0) - radio.MeanRttNs(0, path, -50.0, 0.0), 123.0,
              1e-9);
}

TEST(RadioModel, RttSitsOnCycleGrid) {
  Scenario s = BaseScenario(NlosModelKind::kPhysical);
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 2.5, 10250.0)};
  const RadioModel radio(s, walls, aps, 1);
  RandomStream rng(2, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  const PathGeometry path = radio.Path(0, {57, 52});
  for (int i = 0; i < 1000; ++i) {
    const int64_t cycles = radio.SampleRttCycles(0, path, radio.SampleRssi(path, rng), 0.0, rng);
    const double ns = CyclesToNs(cycles);
    const double in_cycles = ns / kCycleNs;
    EXPECT_NEAR(in_cycles, std::round(in_cycles), 1e-9);
    EXPECT_EQ(static_cast<int64_t>(std::llround(in_cycles)), cycles);
  }
}

TEST(RadioModel, CycleQuantisationIsUnbiasedWithRandomPhase) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  s.radio.noise.sigma_ns = 0.0;
  s.radio.noise.outlier_fraction = 0.0;
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  // d chosen so the true RTT sits half a cycle off the grid, where a plain
  // floor would be biased by -q/2 ~ -2.08 ns.
  const std::vector<SimAp> aps = {MakeAp({0, 0}, 1.3, 2400.0 * kCycleNs)};
  const RadioModel radio(s, walls, aps, 1);
  const double d = 0.5 * kCycleNs / kTwoOverC_ns_per_m + 3.0 * kSpeedOfLight_m_per_ns * kCycleNs / 2.0;
  const PathGeometry path = radio.Path(0, {d, 0});
  const double truth = radio.MeanRttNs(0, path, -40.0, 0.0);
  RandomStream rng(3, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  Stats rtt;
  for (int i = 0; i < 20000; ++i) {
    const double ns = CyclesToNs(radio.SampleRttCycles(0, path, -40.0, 0.0, rng));
    EXPECT_LT(std::fabs(ns - truth), kCycleNs);  // one of the two neighbouring ticks
    rtt.Add(ns);
  }
  EXPECT_NEAR(rtt.Mean(), truth, 4 * rtt.Se());
  // The phase matters: the phase-less counter is off by more than the tolerance.
  EXPECT_GT(std::fabs(CyclesToNs(NsToCyclesFloor(truth)) - truth), 4 * rtt.Se());
}

TEST(RadioModel, OutliersOnlyAddDelay) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  s.radio.noise.sigma_ns = 0.0;
  s.radio.noise.outlier_fraction = 0.3;
  s.radio.noise.outlier_scale_ns = 150.0;
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({0, 0}, 1.3, 10000.0)};
  const RadioModel radio(s, walls, aps, 1);
  const PathGeometry path = radio.Path(0, {12, 5});
  const double truth = radio.MeanRttNs(0, path, -40.0, 0.0);
  RandomStream rng(4, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  Stats excess;
  int late = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double ns = CyclesToNs(radio.SampleRttCycles(0, path, -40.0, 0.0, rng));
    ASSERT_GT(ns, truth - kCycleNs);  // never early beyond the quantisation
    late += ns > truth + kCycleNs;
    excess.Add(ns - truth);
  }
  EXPECT_NEAR(excess.Mean(), 0.3 * 150.0, 4 * excess.Se());
  // P(late by more than a cycle) = f * P(Exp > q + quantisation) lies between
  // f * exp(-2q / m) and f * exp(-q / m).
  const double p_late = static_cast<double>(late) / n;
  const double se = std::sqrt(0.3 * 0.7 / n);
  EXPECT_GT(p_late, 0.3 * std::exp(-2 * kCycleNs / 150.0) - 4 * se);
  EXPECT_LT(p_late, 0.3 * std::exp(-kCycleNs / 150.0) + 4 * se);
}

TEST(RadioModel, TurnaroundJitterAddsVariance) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  s.radio.noise.sigma_ns = 0.0;
  s.radio.noise.outlier_fraction = 0.0;
  s.ap_models["netgear_r6300v2"].proc_jitter_ns = 30.0;
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({0, 0}, 1.3, 10000.0)};
  const RadioModel radio(s, walls, aps, 1);
  const PathGeometry path = radio.Path(0, {10, 0});
  RandomStream rng(5, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  Stats rtt;
  const int n = 20000;
  for (int i = 0; i < n; ++i) rtt.Add(CyclesToNs(radio.SampleRttCycles(0, path, -40.0, 0.0, rng)));
  // Var = j^2 + quantisation (<= q^2 / 4); SE of a variance ~ var * sqrt(2 / n).
  const double expected_var = 30.0 * 30.0;
  EXPECT_GT(rtt.Var(), expected_var - 4 * expected_var * std::sqrt(2.0 / n));
  EXPECT_LT(rtt.Var(), expected_var + kCycleNs * kCycleNs / 4 + 4 * expected_var * std::sqrt(2.0 / n));
}

// Samples (planar distance, RTT) around AP `ap` with phones on an annulus.
void SampleAround(const RadioModel& radio, int32_t ap, Vec2 centre, double r_min, double r_max,
                  uint64_t seed, std::vector<double>& d, std::vector<double>& rtt) {
  RandomStream rng(seed, EntityKind::kTestPoint, static_cast<uint64_t>(ap), Purpose::kTestReadings);
  for (int i = 0; i < 20000; ++i) {
    const double r = rng.Uniform(r_min, r_max);
    const double phi = rng.Uniform(0, 2 * kPi);
    const Vec2 phone{centre.x + r * std::cos(phi), centre.y + r * std::sin(phi)};
    const PathGeometry path = radio.Path(ap, phone);
    const double rssi = radio.SampleRssi(path, rng);
    d.push_back(path.planar_range_m);
    rtt.push_back(CyclesToNs(radio.SampleRttCycles(ap, path, rssi, 0.0, rng)));
  }
}

TEST(RadioModel, PerApSlopeEmergesFromWallsAroundAp) {
  // Same model, same parameters; AP 0 sits in a closed drywall room, AP 1 in
  // open space. AP height = phone height so that planar range = slant range.
  Scenario s = BaseScenario(NlosModelKind::kPhysical);
  const int32_t drywall = MaterialIndex(s, "drywall");
  ASSERT_GE(drywall, 0);
  const Vec2 enclosed{50, 150};
  const Vec2 open{50, 50};
  const WallIndex walls(Room(enclosed, drywall), Materials(s), {{0, 0}, {100, 200}});
  const std::vector<SimAp> aps = {MakeAp(enclosed, 1.3, 10250.0), MakeAp(open, 1.3, 10250.0)};
  const RadioModel radio(s, walls, aps, 1);

  std::vector<double> d0, t0, d1, t1;
  SampleAround(radio, 0, enclosed, 6.0, 30.0, 10, d0, t0);
  SampleAround(radio, 1, open, 6.0, 30.0, 11, d1, t1);
  const LineFit fit0 = FitLine(d0, t0);
  const LineFit fit1 = FitLine(d1, t1);

  // Enclosed: every path crosses one drywall, so the multipath term alone
  // raises the slope to (2/c)(1 + m_drywall); the low-RSSI term only adds to it
  // (RSSI falls with distance).
  const double m = s.materials.at("drywall").multipath_excess;
  EXPECT_GT(fit0.slope - kTwoOverC_ns_per_m, 4 * fit0.slope_se);
  EXPECT_GT(fit0.slope, kTwoOverC_ns_per_m * (1 + m) - 4 * fit0.slope_se);
  // Open space: no wall, so the slope is 2/c (the low-RSSI term is ~0 within
  // 30 m: mean RSSI there is -49.5 dBm, 5.5 dB above the -55 dBm reference).
  EXPECT_NEAR(fit1.slope, kTwoOverC_ns_per_m, 4 * fit1.slope_se);
  EXPECT_GT(fit0.slope - fit1.slope, 4 * std::hypot(fit0.slope_se, fit1.slope_se));
}

TEST(RadioModel, LossProbabilityIsHalfAtRssi50) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({0, 0}, 1.3, 10000.0)};
  const RadioModel radio(s, walls, aps, 1);
  RandomStream rng(6, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  const int n = 40000;
  const double r50 = s.radio.loss.rssi50_dbm;
  const double w = s.radio.loss.width_db;
  for (const auto& [rssi, p_ok] : std::vector<std::pair<double, double>>{
           {r50, 0.5}, {r50 + w, 1.0 / (1.0 + std::exp(-1.0))}, {r50 - 2 * w, 1.0 / (1.0 + std::exp(2.0))}}) {
    int ok = 0;
    for (int i = 0; i < n; ++i) ok += radio.SampleDelivered(rssi, rng);
    EXPECT_NEAR(static_cast<double>(ok) / n, p_ok, 4 * std::sqrt(p_ok * (1 - p_ok) / n)) << rssi;
  }
}

TEST(RadioModel, RssiFollowsPathLossLaw) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  s.radio.path_loss.shadowing_sigma_db = 0.0;
  const int32_t concrete = MaterialIndex(s, "concrete");
  const WallIndex walls({{{{70, 0}, {70, 100}}, concrete, false}}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 1.3, 10000.0)};
  const RadioModel radio(s, walls, aps, 1);
  const PathLossConfig& pl = s.radio.path_loss;
  RandomStream rng(7, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  for (double d : {0.5, 1.0, 5.0, 15.0, 40.0}) {
    const PathGeometry path = radio.Path(0, {50 - d, 50});
    const double expected = 20.0 - pl.reference_loss_db - 10 * pl.exponent * std::log10(std::max(d, 1.0));
    EXPECT_NEAR(path.mean_rssi_dbm, expected, 1e-9) << d;
    Stats rssi;
    for (int i = 0; i < 10000; ++i) rssi.Add(radio.SampleRssi(path, rng));
    EXPECT_NEAR(rssi.Mean(), expected, 4 * rssi.Se());
    EXPECT_NEAR(std::sqrt(rssi.Var()), pl.fading_sigma_db, 4 * pl.fading_sigma_db / std::sqrt(2.0 * 10000));
  }
  // Through the concrete wall at x = 70: 12 dB less than free space.
  const PathGeometry through = radio.Path(0, {80, 50});
  EXPECT_EQ(through.crossings.count, 1);
  EXPECT_NEAR(through.mean_rssi_dbm,
              20.0 - pl.reference_loss_db - 10 * pl.exponent * std::log10(30.0) -
                  s.materials.at("concrete").attenuation_db,
              1e-9);
}

TEST(RadioModel, ShadowingHasMarginalSigmaEverywhere) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  const double sigma = s.radio.path_loss.shadowing_sigma_db;
  const double cell = s.radio.path_loss.shadowing_cell_m;
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  std::vector<SimAp> aps;
  for (int j = 0; j < 20; ++j) aps.push_back(MakeAp({50, 50}, 1.3, 10000.0));
  const RadioModel radio(s, walls, aps, 1);
  // Points in the middle of cells (where plain bilinear interpolation would
  // have std sigma / 2) and at random offsets, 3 cells apart (independent).
  RandomStream rng(8, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  for (const bool centred : {true, false}) {
    Stats v;
    for (int j = 0; j < 20; ++j) {
      for (int ix = 0; ix < 15; ++ix) {
        for (int iy = 0; iy < 15; ++iy) {
          const double u = centred ? 0.5 : rng.Uniform();
          const double w = centred ? 0.5 : rng.Uniform();
          v.Add(radio.ShadowingDb(j, {(3 * ix + u) * cell, (3 * iy + w) * cell}));
        }
      }
    }
    EXPECT_NEAR(v.Mean(), 0.0, 4 * v.Se());
    EXPECT_NEAR(v.Var(), sigma * sigma, 4 * sigma * sigma * std::sqrt(2.0 / v.n)) << centred;
  }
}

TEST(RadioModel, ShadowingIsDeterministicAndSmooth) {
  Scenario s = BaseScenario(NlosModelKind::kNone);
  const WallIndex walls({}, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 1.3, 10000.0), MakeAp({50, 50}, 1.3, 10000.0)};
  const RadioModel a(s, walls, aps, 1);
  const RadioModel b(s, walls, aps, 1);
  const RadioModel other_seed(s, walls, aps, 2);
  const Vec2 p{12.3, 45.6};
  EXPECT_EQ(a.ShadowingDb(0, p), b.ShadowingDb(0, p));
  EXPECT_NE(a.ShadowingDb(0, p), other_seed.ShadowingDb(0, p));
  EXPECT_NE(a.ShadowingDb(0, p), a.ShadowingDb(1, p));  // one field per AP
  // Continuous across a node line (bilinear): 1 um apart differs by << 1 dB.
  const double x_line = 5 * s.radio.path_loss.shadowing_cell_m;
  EXPECT_NEAR(a.ShadowingDb(0, {x_line - 1e-6, 7.1}), a.ShadowingDb(0, {x_line + 1e-6, 7.1}), 1e-4);
  // Far outside the cached area the field is still defined and finite.
  EXPECT_TRUE(std::isfinite(a.ShadowingDb(0, {-1e4, 3e4})));
  EXPECT_EQ(a.ShadowingDb(0, {-1e4, 3e4}), b.ShadowingDb(0, {-1e4, 3e4}));
}

// The beacon fast path (protocol.cc) decides "under the cutoff" from
// PathWithoutWalls: that must bound Path()'s mean RSSI from above, and
// AddWalls must complete it into exactly Path() (walls from the AP's WallFan,
// the same as WallIndex::Cross from the AP).
TEST(RadioModel, PathWithoutWallsBoundsAndCompletesToPath) {
  Scenario s = BaseScenario(NlosModelKind::kPhysical);
  std::vector<Wall> list;
  for (double cx : {20.0, 35.0, 50.0, 65.0, 80.0}) {
    for (double cy : {20.0, 50.0, 80.0}) {
      for (const Wall& w : Room({cx, cy}, MaterialIndex(s, "concrete"))) list.push_back(w);
    }
  }
  const WallIndex walls(list, Materials(s), {{0, 0}, {100, 100}});
  const std::vector<SimAp> aps = {MakeAp({50, 50}, 2.5, 10250.0), MakeAp({21, 79}, 2.5, 10250.0)};
  const RadioModel radio(s, walls, aps, 3);
  ASSERT_TRUE(radio.walls_only_attenuate());
  RandomStream rng(4, EntityKind::kTestPoint, 0, Purpose::kTestPoint);
  int blocked = 0;
  for (int i = 0; i < 4000; ++i) {
    const int32_t ap = i % 2;
    const Vec2 phone{rng.Uniform(0, 100), rng.Uniform(0, 100)};
    const PathGeometry full = radio.Path(ap, phone);
    PathGeometry split = radio.PathWithoutWalls(ap, phone);
    EXPECT_EQ(split.crossings.count, 0);
    EXPECT_GE(split.free_rssi_dbm, full.mean_rssi_dbm);
    radio.AddWalls(ap, phone, &split);
    ASSERT_EQ(split.crossings.count, walls.Cross(aps[ap].position, phone).count);
    EXPECT_EQ(split.crossings.attenuation_db, walls.Cross(aps[ap].position, phone).attenuation_db);
    EXPECT_EQ(split.mean_rssi_dbm, full.mean_rssi_dbm);
    EXPECT_EQ(split.free_rssi_dbm, full.free_rssi_dbm);
    EXPECT_EQ(split.slant_range_m, full.slant_range_m);
    if (full.crossings.count > 0) {
      ++blocked;
      EXPECT_GT(full.free_rssi_dbm, full.mean_rssi_dbm);
    }
  }
  EXPECT_GT(blocked, 1000);
}

// The physical model with a cap of 0.3, 1.5 ns/dB below -55 dBm.
NlosConfig PhysicalTestConfig() {
  NlosConfig config;
  config.model = NlosModelKind::kPhysical;
  config.multipath_cap = 0.3;
  config.low_rssi_ns_per_db = 1.5;
  config.low_rssi_ref_dbm = -55.0;
  return config;
}

TEST(NlosModel, PhysicalExcessEquations) {
  const auto model = MakeNlosModel(PhysicalTestConfig());
  ASSERT_NE(model, nullptr);
  PathGeometry path;
  path.slant_range_m = 20.0;
  path.crossings = {.count = 2, .attenuation_db = 15.0, .excess_delay_ns = 0.5, .multipath_excess = 0.2};
  const double multipath = 2.0 * 20.0 / kSpeedOfLight_m_per_ns * 0.2;
  EXPECT_NEAR(model->ExcessNs(path, -50.0), 0.5 + multipath, 1e-9);
  EXPECT_NEAR(model->ExcessNs(path, -65.0), 0.5 + multipath + 1.5 * 10.0, 1e-9);
  path.crossings.multipath_excess = 0.9;  // capped at 0.3
  EXPECT_NEAR(model->ExcessNs(path, -50.0), 0.5 + 2.0 * 20.0 / kSpeedOfLight_m_per_ns * 0.3, 1e-9);
  path.crossings = {};
  EXPECT_EQ(model->ExcessNs(path, -40.0), 0.0);  // LOS at high RSSI: none
}

// radio.nlos.scale multiplies each term of the physical excess and the
// multipath cap: 0 removes the excess, 2 doubles each term alone (every other
// term zeroed), capped or not. Doubling is exact in binary floating point.
TEST(NlosModel, ScaleMultipliesEveryTermAndTheCap) {
  NlosConfig config = PhysicalTestConfig();
  const auto unscaled = MakeNlosModel(config);
  config.scale = 0.0;
  const auto zero = MakeNlosModel(config);
  config.scale = 2.0;
  const auto doubled = MakeNlosModel(config);
  struct Term {
    const char* name;
    PathGeometry path;
    double rssi_dbm;
  };
  std::vector<Term> terms(4);
  terms[0] = {"wall delay", {}, -40.0};
  terms[0].path.crossings = {.count = 2, .attenuation_db = 6.0, .excess_delay_ns = 0.5, .multipath_excess = 0.0};
  terms[1] = {"multipath", {}, -40.0};
  terms[1].path.slant_range_m = 20.0;
  terms[1].path.crossings = {.count = 2, .attenuation_db = 6.0, .excess_delay_ns = 0.0, .multipath_excess = 0.2};
  terms[2] = {"multipath at the cap", terms[1].path, -40.0};
  terms[2].path.crossings.multipath_excess = 0.9;
  terms[3] = {"low-RSSI delay", {}, -65.0};
  const double multipath_ns = 2.0 * 20.0 / kSpeedOfLight_m_per_ns * 0.2;
  const double capped_ns = 2.0 * 20.0 / kSpeedOfLight_m_per_ns * 0.3;
  const double expected_ns[] = {0.5, multipath_ns, capped_ns, 1.5 * 10.0};
  for (size_t i = 0; i < terms.size(); ++i) {
    const Term& t = terms[i];
    const double base_ns = unscaled->ExcessNs(t.path, t.rssi_dbm);
    EXPECT_NEAR(base_ns, expected_ns[i], 1e-9) << t.name;
    EXPECT_GT(base_ns, 0.0) << t.name;
    EXPECT_EQ(zero->ExcessNs(t.path, t.rssi_dbm), 0.0) << t.name;
    EXPECT_EQ(doubled->ExcessNs(t.path, t.rssi_dbm), 2.0 * base_ns) << t.name;
  }
  // The cap scales with the terms: a doubled path past the cap reads twice the
  // unscaled capped value, not the cap of the doubled excess sum.
  EXPECT_NEAR(doubled->ExcessNs(terms[2].path, -40.0), 2.0 * capped_ns, 1e-9);
}

// (An unknown model name is the loader's error: ScenarioLoader tests.)
TEST(NlosModel, NoneAddsNothing) {
  NlosConfig config;
  config.model = NlosModelKind::kNone;
  const auto none = MakeNlosModel(config);
  ASSERT_NE(none, nullptr);
  PathGeometry path;
  path.slant_range_m = 50.0;
  path.crossings = {.count = 3, .attenuation_db = 30.0, .excess_delay_ns = 2.0, .multipath_excess = 0.5};
  EXPECT_EQ(none->ExcessNs(path, -90.0), 0.0);
}

}  // namespace
}  // namespace peeploc::sim
