#include "peeploc/sim/mobility.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/random.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Building A of the paper's Table 2 (94.17 x 37.4 m), default crowd/GPS/PDR.
Scenario ScenarioA() {
  Scenario s = DefaultScenario();
  s.building.length_m = 94.17;
  s.building.width_m = 37.4;
  return s;
}

// Everything that perturbs the estimate switched off.
Scenario Noiseless(Scenario s) {
  for (double* noise : {&s.gps.sigma_m, &s.gps.outage_bias_m, &s.pdr.step_scale_sigma, &s.pdr.heading_bias_sigma_deg,
                        &s.pdr.heading_walk_deg_per_sqrt_s, &s.pdr.step_length_noise}) {
    *noise = 0.0;
  }
  return s;
}

size_t IndexOf(const WalkSamples& w, int64_t t_ns) {
  return static_cast<size_t>(std::find(w.time_ns.begin(), w.time_ns.end(), t_ns) - w.time_ns.begin());
}

// Largest step a walker can take: speed at mean + 6 sigma.
double MaxStep(const CrowdConfig& c) {
  return (c.speed_mean_mps + 6.0 * c.speed_sigma_mps) / c.step_rate_hz;
}

void ExpectWalksClearOfWalls(const Scenario& s, int walks) {
  const Building b = BuildBuilding(s).value();
  for (int w = 0; w < walks; ++w) {
    RandomStream rng(7, EntityKind::kWalk, static_cast<uint64_t>(w), Purpose::kRoute);
    const std::vector<Vec2> route = PlanRoute(b, s.crowd, rng);
    ASSERT_GE(route.size(), 4u);
    for (size_t i = 1; i < route.size(); ++i) {
      ASSERT_EQ(b.walls.CountCrossings(route[i - 1], route[i]), 0) << "walk " << w << " leg " << i;
    }
    const WalkSamples ws = SimulateWalk(s, b, 7, w);
    ASSERT_GE(ws.time_ns.size(), 2u);
    for (size_t i = 1; i < ws.true_position.size(); ++i) {
      ASSERT_GT(ws.time_ns[i], ws.time_ns[i - 1]);
      ASSERT_EQ(b.walls.CountCrossings(ws.true_position[i - 1], ws.true_position[i]), 0)
          << "walk " << w << " sample " << i;
    }
  }
}

TEST(Mobility, TruePathNeverCrossesAWall) {
  ExpectWalksClearOfWalls(ScenarioA(), 300);
}

TEST(Mobility, TruePathNeverCrossesAWallWithRoomEntrancesAndRoomVisits) {
  Scenario s = ScenarioA();
  s.building.entrances = 6;
  s.crowd.room_visit_probability = 0.9;
  ExpectWalksClearOfWalls(s, 200);
}

TEST(Mobility, TruePathNeverCrossesAWallInExplicitLayout) {
  Scenario s = DefaultScenario();
  s.building.length_m = 40.0;
  s.building.width_m = 25.0;
  s.building.layout = LayoutKind::kExplicit;
  s.building.walls = {{{20.0, 0.0}, {20.0, 11.0}, "drywall"},
                      {{20.0, 13.0}, {20.0, 25.0}, "drywall"},
                      {{5.0, 18.0}, {15.0, 18.0}, "concrete"}};
  s.building.entrance_points = {{0.0, 5.0}, {40.0, 20.0}};
  ExpectWalksClearOfWalls(s, 100);
}

TEST(Mobility, RouteIsLongEnoughAndVisitsRoomsAsConfigured) {
  Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  int with_room = 0;
  const int walks = 200;
  for (int w = 0; w < walks; ++w) {
    RandomStream rng(3, EntityKind::kWalk, static_cast<uint64_t>(w), Purpose::kRoute);
    const std::vector<Vec2> route = PlanRoute(b, s.crowd, rng);
    double indoor = 0.0;
    size_t gap = 0;
    for (size_t i = 0; i < route.size(); ++i) {
      if (b.outline.Contains(route[i])) {
        gap = i;
        break;
      }
    }
    ASSERT_GT(gap, 0u);
    for (size_t i = gap + 1; i < route.size(); ++i) {
      EXPECT_TRUE(b.outline.Contains(route[i]));
      indoor += Distance(route[i - 1], route[i]);
    }
    EXPECT_GT(indoor, 1.3 * s.crowd.pdr_limit_m);
    bool room = false;
    for (const Vec2& p : route) {
      for (size_t n = 0; n < b.nav_nodes.size(); ++n) {
        room = room || (b.nav_kind[n] == NavKind::kRoom && b.nav_nodes[n] == p);
      }
    }
    with_room += room ? 1 : 0;
  }
  // A route passes ~15 doors; with p = 0.4 nearly every route enters a room.
  EXPECT_GT(with_room, walks / 2);
  s.crowd.room_visit_probability = 0.0;
  for (int w = 0; w < 50; ++w) {
    RandomStream rng(3, EntityKind::kWalk, static_cast<uint64_t>(w), Purpose::kRoute);
    for (const Vec2& p : PlanRoute(b, s.crowd, rng)) {
      for (size_t n = 0; n < b.nav_nodes.size(); ++n) {
        EXPECT_FALSE(b.nav_kind[n] != NavKind::kCorridor && b.nav_nodes[n] == p);
      }
    }
  }
}

TEST(Mobility, StartsOnApronAndEntersThroughAnEntrance) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  for (int w = 0; w < 200; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 11, w);
    EXPECT_EQ(ws.time_ns.front(), 0);
    EXPECT_TRUE(b.apron.Contains(ws.true_position.front()));
    EXPECT_FALSE(b.outline.Contains(ws.true_position.front()));
    // Starts about start_distance_m from an entrance gap (less only if clamped to the apron).
    double nearest = 1e9;
    for (const Entrance& e : b.entrances) nearest = std::min(nearest, Distance(e.gap, ws.true_position[0]));
    EXPECT_LE(nearest, s.crowd.start_distance_m + 1e-9);
    // The first sample on or inside the outline is an entrance gap, and the
    // walk stays inside from then on.
    size_t first = 0;
    while (first < ws.true_position.size() && !b.outline.Contains(ws.true_position[first])) ++first;
    ASSERT_LT(first, ws.true_position.size());
    bool at_gap = false;
    for (const Entrance& e : b.entrances) at_gap = at_gap || Distance(e.gap, ws.true_position[first]) < 1e-9;
    EXPECT_TRUE(at_gap);
    EXPECT_EQ(ws.time_ns[first], ws.entry_ns);
    for (size_t i = first; i < ws.true_position.size(); ++i) {
      EXPECT_TRUE(b.outline.Contains(ws.true_position[i]));
    }
  }
}

TEST(Mobility, SwitchesToPdrJustAfterEntry) {
  // Reported accuracy passes switch_accuracy_m after
  // (switch_accuracy_m - accuracy_outdoor_m) / accuracy_growth_per_m = 1.75 m
  // of indoor path; samples are at most one step apart.
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  const double d_switch =
      (s.gps.switch_accuracy_m - s.gps.accuracy_outdoor_m) / s.gps.accuracy_growth_per_m;
  for (int w = 0; w < 200; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 13, w);
    ASSERT_GT(ws.switch_ns, ws.entry_ns);
    const size_t i_entry = IndexOf(ws, ws.entry_ns), i_switch = IndexOf(ws, ws.switch_ns);
    ASSERT_LT(i_switch, ws.time_ns.size());
    ASSERT_LT(i_entry, i_switch);
    EXPECT_TRUE(b.outline.Contains(ws.TrueAt(ws.switch_ns)));
    double path = 0.0;
    for (size_t i = i_entry + 1; i <= i_switch; ++i) path += Distance(ws.true_position[i - 1], ws.true_position[i]);
    EXPECT_GT(path, d_switch);
    EXPECT_LE(path, d_switch + MaxStep(s.crowd));
    for (size_t i = 0; i < ws.source.size(); ++i) {
      EXPECT_EQ(ws.source[i], static_cast<uint8_t>(i < i_switch ? PositionSource::kGps : PositionSource::kPdr));
    }
  }
}

TEST(Mobility, PdrDistanceEndsAtLimitWithinOneStep) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  // A PDR step is s (1 + scale)(1 + n): bound it at 6 sigma of each.
  const double max_pdr_step = MaxStep(s.crowd) * (1.0 + 6.0 * s.pdr.step_scale_sigma) *
                              (1.0 + 6.0 * s.pdr.step_length_noise);
  for (int w = 0; w < 200; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 17, w);
    const size_t i_switch = IndexOf(ws, ws.switch_ns);
    ASSERT_LT(i_switch, ws.time_ns.size());
    double pdr = 0.0;
    for (size_t i = i_switch; i < ws.est_position.size(); ++i) {
      pdr += Distance(ws.est_position[i - 1], ws.est_position[i]);
    }
    EXPECT_GE(pdr, s.crowd.pdr_limit_m - 1e-9);
    EXPECT_LT(pdr, s.crowd.pdr_limit_m + max_pdr_step);
    EXPECT_EQ(ws.end_ns, ws.time_ns.back());
  }
}

TEST(Mobility, HeadingBiasGivesCrossTrackErrorInStraightCorridor) {
  // A 200 m corridor without room visits: after the hand-off the walker goes
  // straight, so the end error is d * (sin b) across and d * (cos b - 1) along,
  // d = the PDR distance; over n walks E[cross^2] = d^2 E[sin^2 b] ~ (d sigma_b)^2
  // with standard error (d sigma_b)^2 sqrt(2 / n).
  Scenario s = Noiseless(ScenarioA());
  s.building.length_m = 200.0;
  s.crowd.room_visit_probability = 0.0;
  s.pdr.heading_bias_sigma_deg = 3.0;
  const Building b = BuildBuilding(s).value();
  const int n = 1500;
  double sum_cross2 = 0.0, sum_d2 = 0.0;
  for (int w = 0; w < n; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 19, w);
    const Vec2 err = ws.est_position.back() - ws.true_position.back();
    const size_t i_switch = IndexOf(ws, ws.switch_ns);
    const double d = Distance(ws.true_position[i_switch - 1], ws.true_position.back());
    EXPECT_NEAR(std::abs(d - s.crowd.pdr_limit_m), 0.0, MaxStep(s.crowd));
    // Corridor along x: cross-track = y, and the along-track part is second order.
    const double sin_b = err.y / d;
    const double direction = ws.true_position.back().x < 100.0 ? 1.0 : -1.0;  // entered at x = 0?
    EXPECT_NEAR(err.x, direction * d * (std::sqrt(1.0 - sin_b * sin_b) - 1.0), 1e-6);
    sum_cross2 += err.y * err.y;
    sum_d2 += d * d;
  }
  const double sigma_rad = s.pdr.heading_bias_sigma_deg * kDeg;
  // E[sin^2 b] = (1 - exp(-2 sigma^2)) / 2 for b ~ N(0, sigma^2).
  const double predicted = sum_d2 / n * 0.5 * (1.0 - std::exp(-2.0 * sigma_rad * sigma_rad));
  EXPECT_NEAR(sum_cross2 / n, predicted, 4.0 * predicted * std::sqrt(2.0 / n));
}

TEST(Mobility, HeadingBiasErrorScalesWithDisplacementOnAnyRoute) {
  // With only a heading bias b the PDR track is the true track rotated by b
  // about the hand-off point, so |error| = 2 |sin(b/2)| |D|, D = displacement
  // from the last fused estimate (exact truth here) to the end:
  // E[|error|^2 / |D|^2] = E[4 sin^2(b/2)] = 2 (1 - exp(-sigma_b^2 / 2)).
  Scenario s = Noiseless(ScenarioA());
  s.pdr.heading_bias_sigma_deg = 3.0;
  const Building b = BuildBuilding(s).value();
  int n = 0;
  double sum = 0.0;
  for (int w = 0; w < 1500; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 23, w);
    const size_t i_switch = IndexOf(ws, ws.switch_ns);
    const Vec2 d = ws.true_position.back() - ws.true_position[i_switch - 1];
    if (Norm(d) < 5.0) continue;  // ended near the hand-off point: ratio ill-conditioned
    const Vec2 err = ws.est_position.back() - ws.true_position.back();
    sum += Dot(err, err) / Dot(d, d);
    ++n;
  }
  ASSERT_GT(n, 750);
  const double sigma_rad = s.pdr.heading_bias_sigma_deg * kDeg;
  const double predicted = 2.0 * (1.0 - std::exp(-0.5 * sigma_rad * sigma_rad));
  EXPECT_NEAR(sum / n, predicted, 4.0 * predicted * std::sqrt(2.0 / n));
}

TEST(Mobility, HeadingRandomWalkGrowsCrossTrackError) {
  // Only the heading random walk, straight corridor: step k's heading error is
  // w_k = z_1 + ... + z_k, z ~ N(0, q^2), q = walk_deg_per_sqrt_s * sqrt(1 / step_rate),
  // and the cross-track error after N steps of length s is ~ s (w_1 + ... + w_N), of
  // variance s^2 q^2 N (N + 1) (2N + 1) / 6 (N = PDR distance / s; the first step
  // may be partial, an O(1/N) effect).
  Scenario s = Noiseless(ScenarioA());
  s.building.length_m = 200.0;
  s.crowd.room_visit_probability = 0.0;
  s.pdr.heading_walk_deg_per_sqrt_s = 1.0;  // large enough to dominate rounding
  const Building b = BuildBuilding(s).value();
  const double q = s.pdr.heading_walk_deg_per_sqrt_s * kDeg / std::sqrt(s.crowd.step_rate_hz);
  const int n = 1500;
  double sum_cross2 = 0.0, sum_predicted = 0.0;
  for (int w = 0; w < n; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 47, w);
    double path = 0.0;
    for (size_t i = 1; i < ws.true_position.size(); ++i) {
      path += Distance(ws.true_position[i - 1], ws.true_position[i]);
    }
    const double step = path / (static_cast<double>(ws.end_ns) * 1e-9) / s.crowd.step_rate_hz;
    const double steps = s.crowd.pdr_limit_m / step;
    const Vec2 err = ws.est_position.back() - ws.true_position.back();
    sum_cross2 += err.y * err.y;
    sum_predicted += step * step * q * q * steps * (steps + 1.0) * (2.0 * steps + 1.0) / 6.0;
  }
  const double predicted = sum_predicted / n;
  EXPECT_NEAR(sum_cross2 / n, predicted, 4.0 * predicted * std::sqrt(2.0 / n));
}

TEST(Mobility, StepScaleErrorGivesAlongTrackError) {
  // With only the scale error, the PDR track is the true track scaled by
  // (1 + scale) about the hand-off point: error = scale * D, D as above, so
  // along-track error / |D| has std step_scale_sigma (SE sigma / sqrt(2 n)) and
  // the cross-track error is zero.
  Scenario s = Noiseless(ScenarioA());
  s.pdr.step_scale_sigma = 0.03;
  const Building b = BuildBuilding(s).value();
  const int n = 400;
  double sum = 0.0, sum2 = 0.0;
  int used = 0;
  for (int w = 0; w < n; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 29, w);
    const size_t i_switch = IndexOf(ws, ws.switch_ns);
    const Vec2 d = ws.true_position.back() - ws.true_position[i_switch - 1];
    if (Norm(d) < 5.0) continue;
    const Vec2 err = ws.est_position.back() - ws.true_position.back();
    const double along = Dot(err, d) / Norm(d);
    const double cross = Cross(d, err) / Norm(d);
    EXPECT_NEAR(cross, 0.0, 1e-6);
    const double ratio = along / Norm(d);
    sum += ratio;
    sum2 += ratio * ratio;
    ++used;
  }
  ASSERT_GT(used, n / 2);
  const double mean = sum / used;
  const double sd = std::sqrt(sum2 / used - mean * mean);
  const double sigma = s.pdr.step_scale_sigma;
  EXPECT_NEAR(mean, 0.0, 4.0 * sigma / std::sqrt(used));
  EXPECT_NEAR(sd, sigma, 4.0 * sigma / std::sqrt(2.0 * used));
}

TEST(Mobility, GpsErrorIsGaussMarkov) {
  // e(t) per axis: stationary std sigma_m, autocorrelation exp(-lag / tau).
  // Pooled over walks (independent streams) and both axes: n = 2 * walks pairs.
  Scenario s = ScenarioA();
  s.gps.outage_bias_m = 0.0;
  s.crowd.start_distance_m = 20.0;  // > 10 s outdoors at any plausible speed
  const Building b = BuildBuilding(s).value();
  const int walks = 600;
  double s00 = 0.0, skk = 0.0, s0k = 0.0, expected_rho = 0.0;
  int n = 0;
  for (int w = 0; w < walks; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 31, w);
    size_t k = 0;
    while (ws.time_ns[k] < static_cast<int64_t>(s.gps.correlation_s * 1e9)) ++k;
    ASSERT_EQ(ws.source[k], static_cast<uint8_t>(PositionSource::kGps));
    const Vec2 e0 = ws.est_position[0] - ws.true_position[0];
    const Vec2 ek = ws.est_position[k] - ws.true_position[k];
    s00 += e0.x * e0.x + e0.y * e0.y;
    skk += ek.x * ek.x + ek.y * ek.y;
    s0k += e0.x * ek.x + e0.y * ek.y;
    expected_rho += std::exp(-static_cast<double>(ws.time_ns[k]) * 1e-9 / s.gps.correlation_s);
    n += 2;
  }
  expected_rho /= walks;  // lags differ slightly (step times), ~exp(-1)
  EXPECT_NEAR(expected_rho, std::exp(-1.0), 0.03);
  const double var = s.gps.sigma_m * s.gps.sigma_m;
  EXPECT_NEAR(s00 / n, var, 4.0 * var * std::sqrt(2.0 / n));
  EXPECT_NEAR(skk / n, var, 4.0 * var * std::sqrt(2.0 / n));
  const double rho = s0k / std::sqrt(s00 * skk);
  EXPECT_NEAR(rho, expected_rho, 4.0 * (1.0 - expected_rho * expected_rho) / std::sqrt(n));
}

TEST(Mobility, GpsFacadeBiasAppearsNearTheBuilding) {
  // sigma 0: the error is the facade bias alone, outage_bias_m on the outline,
  // nothing kFacadeZoneM = 5 m or more outside.
  Scenario s = ScenarioA();
  s.gps.sigma_m = 0.0;
  s.gps.outage_bias_m = 1.5;
  const Building b = BuildBuilding(s).value();
  for (int w = 0; w < 50; ++w) {
    const WalkSamples ws = SimulateWalk(s, b, 37, w);
    EXPECT_NEAR(Norm(ws.est_position[0] - ws.true_position[0]), 0.0, 1e-12);
    const size_t i = IndexOf(ws, ws.entry_ns);
    EXPECT_NEAR(Norm(ws.est_position[i] - ws.true_position[i]), 1.5, 1e-9);
  }
}

TEST(Mobility, InterpolationWithAndWithoutHint) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  const WalkSamples ws = SimulateWalk(s, b, 41, 0);
  // At sample times: the samples themselves.
  for (size_t i = 0; i < ws.time_ns.size(); ++i) {
    EXPECT_EQ(ws.TrueAt(ws.time_ns[i]), ws.true_position[i]);
    EXPECT_EQ(ws.EstimateAt(ws.time_ns[i]), ws.est_position[i]);
  }
  // Midway: the midpoint. Clamped outside [0, end].
  const Vec2 mid = ws.TrueAt((ws.time_ns[3] + ws.time_ns[4]) / 2);
  const Vec2 want = 0.5 * (ws.true_position[3] + ws.true_position[4]);
  EXPECT_NEAR(Distance(mid, want), 0.0, 1e-6);
  EXPECT_EQ(ws.TrueAt(-5), ws.true_position.front());
  EXPECT_EQ(ws.TrueAt(ws.end_ns + 1000000), ws.true_position.back());
  // Sequential queries with a hint (frames a few ms apart, with jumps) agree with
  // the plain binary search.
  RandomStream rng(5);
  size_t hint_true = 0, hint_est = 0;
  for (int64_t t = -1000; t < ws.end_ns + 1000;
       t += static_cast<int64_t>(rng.Uniform(0.0, rng.Bernoulli(0.05) ? 5e9 : 5e6))) {
    EXPECT_EQ(ws.TrueAt(t, &hint_true), ws.TrueAt(t));
    EXPECT_EQ(ws.EstimateAt(t, &hint_est), ws.EstimateAt(t));
  }
}

TEST(Mobility, DeterministicPerSeedAndWalk) {
  const Scenario s = ScenarioA();
  const Building b = BuildBuilding(s).value();
  const WalkSamples a = SimulateWalk(s, b, 43, 2);
  const WalkSamples c = SimulateWalk(s, b, 43, 2);
  const WalkSamples d = SimulateWalk(s, b, 43, 3);
  EXPECT_EQ(a.time_ns, c.time_ns);
  EXPECT_EQ(a.true_position, c.true_position);
  EXPECT_EQ(a.est_position, c.est_position);
  EXPECT_EQ(a.switch_ns, c.switch_ns);
  EXPECT_NE(a.true_position, d.true_position);
}

}  // namespace
}  // namespace peeploc::sim
