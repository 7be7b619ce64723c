// Pedestrians: routes, gait, GPS+IMU fusion outdoors, PDR indoors (paper
// Sections 4.2 and 6.2).
//
// Gait (per walk):   v ~ N(speed_mean_mps, speed_sigma_mps), floored at kMinSpeedMps
//                    step length s = v / step_rate_hz, one step every 1 / step_rate_hz
// GPS error:         e_k = phi e_{k-1} + sqrt(1 - phi^2) sigma_m n_k,  phi = exp(-dt / tau)
//                    (2-D first-order Gauss-Markov, stationary std sigma_m per axis,
//                    tau = correlation_s), plus a facade bias
//                    b(p) = outage_bias_m * g(p) * u,  g = 1 inside the outline,
//                    1 - d_out / kFacadeZoneM outside (0 beyond), u a random unit
//                    vector per walk (multipath near the facade is systematic)
//                    fused estimate = truth + e + b
// Reported accuracy: a = accuracy_outdoor_m + accuracy_growth_per_m * (path length
//                    walked inside the outline); the phone switches to PDR at the
//                    first sample with a > switch_accuracy_m, from its last fused
//                    estimate (Section 4.2).
// PDR, per step k:   est += s (1 + scale) (1 + n_k) * R(bias + w_k) * h_k
//                    scale ~ N(0, step_scale_sigma), bias ~ N(0, heading_bias_sigma_deg)
//                    once per walk; n_k ~ N(0, step_length_noise);
//                    w_k = w_{k-1} + heading_walk_deg_per_sqrt_s * sqrt(1 / step_rate) * N(0,1);
//                    h_k the true unit heading of the path.
// The walk ends at the first sample where the PDR distance sum s (1+scale)(1+n_k)
// reaches pdr_limit_m (Section 6.2: walks are cut after 70 m of PDR).
//
// Samples are taken at every step and at every route corner (so the piecewise
// linear truth follows the route, which the navigation graph keeps clear of
// walls); a step split by a corner is applied in two pieces with that step's
// noise.
#include "peeploc/sim/mobility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"

namespace peeploc::sim {
namespace {

constexpr double kStartHalfAngleRad = std::numbers::pi / 3.0;  // start within +-60 deg of the normal
constexpr double kFacadeZoneM = 5.0;        // GPS multipath bias fades over this distance outdoors
constexpr double kMinSpeedMps = 0.3;        // slowest gait drawn
constexpr double kRouteMarginM = 5.0;       // indoor route = 1.3 * pdr_limit_m + this
constexpr double kRouteFactor = 1.3;
constexpr int kMaxRouteHops = 100000;
constexpr double kMinPieceM = 1e-6;
constexpr double kDegToRad = std::numbers::pi / 180.0;
// Multi-floor buildings: at a stair or elevator node a walker takes it (to an
// adjacent floor, up or down at random where both exist) with this probability;
// otherwise it walks on as on one floor. A modelling choice (docs/scenarios.md
// "Floors"): the crowd then covers every floor within its 70 m of PDR.
constexpr double kTakeLinkProbability = 0.75;

Vec2 Rotate(Vec2 v, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

Vec2 Unit(Vec2 v) {
  const double n = Norm(v);
  return n > 0.0 ? (1.0 / n) * v : Vec2{};
}

// Distance from p to the rectangle (0 inside).
double DistanceOutside(const Rect& r, Vec2 p) {
  const double dx = std::max({r.min.x - p.x, 0.0, p.x - r.max.x});
  const double dy = std::max({r.min.y - p.y, 0.0, p.y - r.max.y});
  return std::hypot(dx, dy);
}

// Index i of the segment [time[i], time[i+1]] holding t (t inside the range).
size_t FindSegment(const std::vector<int64_t>& time, int64_t t, size_t* hint) {
  const size_t n = time.size();
  if (hint != nullptr && *hint + 1 < n && time[*hint] <= t) {
    size_t i = *hint;
    // Sequential queries advance by a few samples at most: walk forward a little,
    // fall back to binary search for a jump.
    for (int k = 0; k < 8 && i + 2 < n && time[i + 1] <= t; ++k) ++i;
    if (time[i + 1] > t) {
      *hint = i;
      return i;
    }
  }
  const auto it = std::upper_bound(time.begin(), time.end(), t);
  size_t i = static_cast<size_t>(it - time.begin());
  i = i == 0 ? 0 : i - 1;
  i = std::min(i, n - 2);
  if (hint != nullptr) *hint = i;
  return i;
}

template <typename T>
T Interpolate(const std::vector<int64_t>& time, const std::vector<T>& pos, int64_t t,
              size_t* hint) {
  // The usual sequential query: t still in the hinted segment (strictly
  // inside the range, so it is FindSegment's answer and the checks below would
  // pass). The same formula, so the same bits.
  if (hint != nullptr) {
    const size_t h = *hint;
    if (h + 1 < time.size() && time[h] <= t && t < time[h + 1] && t > time.front()) {
      const double f =
          static_cast<double>(t - time[h]) / static_cast<double>(time[h + 1] - time[h]);
      return pos[h] + f * (pos[h + 1] - pos[h]);
    }
  }
  if (time.empty() || pos.empty()) return T{};
  if (time.size() == 1 || t <= time.front()) return pos.front();
  if (t >= time.back()) return pos.back();
  const size_t i = FindSegment(time, t, hint);
  const double f = static_cast<double>(t - time[i]) / static_cast<double>(time[i + 1] - time[i]);
  return pos[i] + f * (pos[i + 1] - pos[i]);
}

}  // namespace

Vec2 WalkSamples::TrueAt(int64_t t_ns, size_t* hint) const {
  return Interpolate(time_ns, true_position, t_ns, hint);
}

Vec2 WalkSamples::EstimateAt(int64_t t_ns, size_t* hint) const {
  return Interpolate(time_ns, est_position, t_ns, hint);
}

double WalkSamples::TrueZAt(int64_t t_ns, size_t* hint) const {
  if (true_z_m.empty()) return std::numeric_limits<double>::quiet_NaN();
  return Interpolate(time_ns, true_z_m, t_ns, hint);
}

std::vector<Vec2> PlanRoute(const Building& building, const CrowdConfig& crowd,
                            RandomStream& rng, std::vector<int32_t>* floors) {
  std::vector<Vec2> route;
  if (floors != nullptr) floors->clear();
  if (building.entrances.empty()) return route;
  const Entrance& e =
      building.entrances[rng.UniformInt(building.entrances.size())];
  const Vec2 normal = Unit(e.outside - e.gap);  // outward
  // Start on the apron, outward of the entrance's facade: both the start and
  // the outside point lie in the open half-plane beyond the facade, so the
  // straight leg between them crosses no wall (clamping to the apron keeps that).
  const double angle = rng.Uniform(-kStartHalfAngleRad, kStartHalfAngleRad);
  const double distance_m = std::max(crowd.start_distance_m, Distance(e.outside, e.gap));
  Vec2 start = e.gap + distance_m * Rotate(normal, angle);
  start.x = std::clamp(start.x, building.apron.min.x, building.apron.max.x);
  start.y = std::clamp(start.y, building.apron.min.y, building.apron.max.y);
  route.push_back(start);
  if (Distance(start, e.outside) > kMinPieceM) route.push_back(e.outside);
  route.push_back(e.gap);
  route.push_back(e.inside);
  if (floors != nullptr) floors->assign(route.size(), 0);
  if (e.nav_node < 0) return route;

  // Random walk on the navigation graph (see the header for the rules).
  const auto& adjacency = building.nav_adjacency;
  const auto& kind = building.nav_kind;
  const auto& nodes = building.nav_nodes;
  const double target_m = kRouteFactor * crowd.pdr_limit_m + kRouteMarginM;
  int32_t cur = e.nav_node, prev = -1;
  Vec2 dir = -1.0 * normal;           // last move
  Vec2 corridor_dir = dir;            // last move along the corridor
  double length_m = 0.0;
  std::vector<int32_t> candidates;
  std::vector<double> weights;
  for (int hop = 0; hop < kMaxRouteHops && length_m < target_m; ++hop) {
    const auto& nbs = adjacency[static_cast<size_t>(cur)];
    if (nbs.empty()) break;
    const NavKind here = kind[static_cast<size_t>(cur)];
    int32_t next = -1;
    candidates.clear();
    if (here == NavKind::kStairs || here == NavKind::kElevator) {  // multi-floor only
      const int32_t floor = building.nav_floor[static_cast<size_t>(cur)];
      for (int32_t n : nbs) {
        if (building.nav_floor[static_cast<size_t>(n)] != floor && n != prev) candidates.push_back(n);
      }
      if (!candidates.empty() && rng.Bernoulli(kTakeLinkProbability)) {
        next = candidates[rng.UniformInt(candidates.size())];
      }
      candidates.clear();
    }
    if (here == NavKind::kCorridor) {
      for (int32_t n : nbs) {
        if (n != prev && kind[static_cast<size_t>(n)] == NavKind::kDoor) candidates.push_back(n);
      }
      if (!candidates.empty() && rng.Bernoulli(crowd.room_visit_probability)) {
        next = candidates[rng.UniformInt(candidates.size())];
      }
      candidates.clear();
    }
    if (next < 0) {
      for (int32_t n : nbs) {
        const NavKind k = kind[static_cast<size_t>(n)];
        if (n == prev || k == NavKind::kEntrance) continue;
        // A link's vertical legs are taken above, never by the straight-on rule.
        if (!building.nav_floor.empty() &&
            building.nav_floor[static_cast<size_t>(n)] != building.nav_floor[static_cast<size_t>(cur)]) {
          continue;
        }
        if (here == NavKind::kCorridor && k == NavKind::kDoor) continue;
        candidates.push_back(n);
      }
      if (candidates.empty()) {
        if (prev >= 0) {
          candidates.push_back(prev);  // dead end: turn back
        } else {
          candidates.assign(nbs.begin(), nbs.end());
        }
      }
      // Prefer going straight on (no back-tracking where possible): weight
      // (1.05 + cos(turn))^2.
      const Vec2 ref = here == NavKind::kCorridor ? corridor_dir : dir;
      weights.clear();
      double total = 0.0;
      for (int32_t n : candidates) {
        const double c = Dot(ref, Unit(nodes[static_cast<size_t>(n)] - nodes[static_cast<size_t>(cur)]));
        weights.push_back((1.05 + c) * (1.05 + c));
        total += weights.back();
      }
      double u = rng.Uniform(0.0, total);
      next = candidates.back();
      for (size_t i = 0; i < candidates.size(); ++i) {
        if (u < weights[i]) {
          next = candidates[i];
          break;
        }
        u -= weights[i];
      }
    }
    const Vec2 a = nodes[static_cast<size_t>(cur)], b = nodes[static_cast<size_t>(next)];
    dir = Unit(b - a);
    if (here == NavKind::kCorridor && kind[static_cast<size_t>(next)] == NavKind::kCorridor) {
      corridor_dir = dir;
    }
    length_m += Distance(a, b);
    route.push_back(b);
    if (floors != nullptr) {
      floors->push_back(building.nav_floor.empty() ? 0 : building.nav_floor[static_cast<size_t>(next)]);
    }
    prev = cur;
    cur = next;
  }
  return route;
}

WalkSamples SimulateWalk(const Scenario& scenario, const Building& building, uint64_t seed,
                         int32_t walk, EntityKind kind) {
  const auto id = static_cast<uint64_t>(walk);
  RandomStream route_rng(seed, kind, id, Purpose::kRoute);
  RandomStream gait_rng(seed, kind, id, Purpose::kGait);
  RandomStream gps_rng(seed, kind, id, Purpose::kGps);
  RandomStream pdr_rng(seed, kind, id, Purpose::kPdr);
  const CrowdConfig& crowd = scenario.crowd;
  const GpsConfig& gps = scenario.gps;
  const PdrConfig& pdr = scenario.pdr;
  // The scenario loader rejects these; a walk cannot be simulated without them.
  PEEPLOC_CHECK(crowd.step_rate_hz > 0.0, "crowd.step_rate_hz must be > 0");
  PEEPLOC_CHECK(crowd.speed_mean_mps > 0.0, "crowd.speed_mean_mps must be > 0");

  WalkSamples out;
  // Multi-floor (sim/floors.h): the waypoints' floors, the phone's height and
  // the walking-equivalent length of each stair or elevator leg.
  const FloorsConfig& floors_cfg = scenario.building.floors;
  const bool multi_floor = floors_cfg.count > 1;
  std::vector<int32_t> route_floor;
  const std::vector<Vec2> route =
      PlanRoute(building, crowd, route_rng, multi_floor ? &route_floor : nullptr);
  auto leg_length_m = [&](size_t i) {  // waypoints i - 1 -> i
    if (!multi_floor || route_floor[i] == route_floor[i - 1]) return Distance(route[i - 1], route[i]);
    double per_floor_m = 0.0;
    for (const FloorLinkConfig& link : floors_cfg.links) {
      if (link.position == route[i]) per_floor_m = link.length_m;
    }
    return per_floor_m * std::abs(route_floor[i] - route_floor[i - 1]);
  };
  auto height_m = [&](size_t seg, double f) {  // along segment seg at fraction f
    const double f0 = route_floor[seg];
    const double f1 = route_floor[seg + 1];
    return (f0 + f * (f1 - f0)) * floors_cfg.height_m + scenario.client.height_m;
  };
  if (route.size() < 2) {
    out.time_ns.push_back(0);
    out.true_position.push_back(route.empty() ? Vec2{} : route.front());
    out.est_position.push_back(out.true_position.front());
    out.source.push_back(static_cast<uint8_t>(PositionSource::kGps));
    if (multi_floor) out.true_z_m.push_back(scenario.client.height_m);
    return out;
  }
  // Cumulative arc length at each waypoint; the gap waypoint is where the path
  // enters the outline (PlanRoute: start, [outside], gap, inside, ...).
  std::vector<double> arc(route.size(), 0.0);
  for (size_t i = 1; i < route.size(); ++i) arc[i] = arc[i - 1] + leg_length_m(i);
  const size_t gap_index = route.size() >= 4 && Distance(route[1], route[2]) > 0.0 &&
                                   !building.outline.Contains(route[1])
                               ? 2
                               : 1;
  const double arc_entry = arc[gap_index];
  const double total_m = arc.back();

  // Gait.
  const double speed = std::max(kMinSpeedMps, gait_rng.Normal(crowd.speed_mean_mps, crowd.speed_sigma_mps));
  const double step_m = speed / crowd.step_rate_hz;
  const double step_dt_s = 1.0 / crowd.step_rate_hz;
  const double ns_per_m = 1e9 / speed;
  out.entry_ns = std::llround(arc_entry * ns_per_m);

  // Per-walk draws.
  const double scale = pdr_rng.Normal(0.0, pdr.step_scale_sigma);
  const double bias_rad = pdr_rng.Normal(0.0, pdr.heading_bias_sigma_deg) * kDegToRad;
  const double walk_step_rad = pdr.heading_walk_deg_per_sqrt_s * std::sqrt(step_dt_s) * kDegToRad;
  const double bias_angle = gps_rng.Uniform(0.0, 2.0 * std::numbers::pi);
  const Vec2 bias_dir{std::cos(bias_angle), std::sin(bias_angle)};
  Vec2 e{gps_rng.Normal(0.0, gps.sigma_m), gps_rng.Normal(0.0, gps.sigma_m)};  // stationary start

  const size_t estimate = static_cast<size_t>(total_m / step_m) + route.size() + 4;
  out.time_ns.reserve(estimate);
  out.true_position.reserve(estimate);
  out.est_position.reserve(estimate);
  out.source.reserve(estimate);

  auto facade_bias = [&](Vec2 p) {
    const double d = DistanceOutside(building.outline, p);
    const double g = std::max(0.0, 1.0 - d / kFacadeZoneM);
    return (gps.outage_bias_m * g) * bias_dir;
  };
  double z_now = scenario.client.height_m;  // multi-floor: the height of the next push
  auto push = [&](int64_t t, Vec2 truth, Vec2 est, PositionSource src) {
    if (multi_floor) out.true_z_m.push_back(z_now);
    out.time_ns.push_back(t);
    out.true_position.push_back(truth);
    out.est_position.push_back(est);
    out.source.push_back(static_cast<uint8_t>(src));
  };
  push(0, route[0], route[0] + e + facade_bias(route[0]), PositionSource::kGps);

  bool on_pdr = false;
  double heading_walk = 0.0;
  double pdr_distance = 0.0;
  double step_factor = 1.0;  // (1 + scale)(1 + n_k) of the current step
  Vec2 est = out.est_position.back();
  size_t seg = 0;            // route segment holding the current arc position
  double a_prev = 0.0;
  int64_t t_prev = 0;
  bool done = false;
  for (int64_t k = 1; !done; ++k) {
    const double a_step = std::min(static_cast<double>(k) * step_m, total_m);
    if (on_pdr) {
      step_factor = (1.0 + scale) * (1.0 + pdr_rng.Normal(0.0, pdr.step_length_noise));
      heading_walk += walk_step_rad * pdr_rng.Normal();
    }
    // Pieces of this step: up to each corner inside it, then to the step's end.
    while (!done && a_prev < a_step) {
      while (seg + 2 < arc.size() && arc[seg + 1] <= a_prev + kMinPieceM) ++seg;
      double a_end = a_step;
      if (arc[seg + 1] < a_step - kMinPieceM) a_end = arc[seg + 1];
      const Vec2 seg_dir = Unit(route[seg + 1] - route[seg]);
      const double seg_len = arc[seg + 1] - arc[seg];
      const double f = seg_len > 0.0 ? (a_end - arc[seg]) / seg_len : 1.0;
      const Vec2 truth = route[seg] + std::clamp(f, 0.0, 1.0) * (route[seg + 1] - route[seg]);
      if (multi_floor) z_now = height_m(seg, std::clamp(f, 0.0, 1.0));
      const int64_t t = std::llround(a_end * ns_per_m);
      const double ds = a_end - a_prev;
      const double accuracy =
          gps.accuracy_outdoor_m + gps.accuracy_growth_per_m * std::max(0.0, a_end - arc_entry);
      if (!on_pdr && accuracy > gps.switch_accuracy_m) {
        // Hand-off: PDR continues from the last fused estimate (held in `est`).
        on_pdr = true;
        out.switch_ns = t;
        step_factor = (1.0 + scale) * (1.0 + pdr_rng.Normal(0.0, pdr.step_length_noise));
        heading_walk += walk_step_rad * pdr_rng.Normal();
      }
      if (on_pdr) {
        const double ds_est = ds * step_factor;
        est = est + ds_est * Rotate(seg_dir, bias_rad + heading_walk);
        // A stair or elevator leg holds the 2-D estimate (seg_dir is 0 there)
        // and adds no PDR distance; heading bias and walk carry on through it.
        if (!multi_floor || route_floor[seg] == route_floor[seg + 1]) pdr_distance += ds_est;
        push(t, truth, est, PositionSource::kPdr);
        done = pdr_distance >= crowd.pdr_limit_m;
      } else {
        const double dt_s = static_cast<double>(t - t_prev) * 1e-9;
        if (gps.correlation_s > 0.0) {
          const double phi = std::exp(-dt_s / gps.correlation_s);
          const double q = gps.sigma_m * std::sqrt(std::max(0.0, 1.0 - phi * phi));
          e = {phi * e.x + q * gps_rng.Normal(), phi * e.y + q * gps_rng.Normal()};
        } else {
          e = {gps.sigma_m * gps_rng.Normal(), gps.sigma_m * gps_rng.Normal()};
        }
        est = truth + e + facade_bias(truth);
        push(t, truth, est, PositionSource::kGps);
      }
      a_prev = a_end;
      t_prev = t;
      if (a_end >= total_m - kMinPieceM) done = true;  // route exhausted
    }
  }
  out.end_ns = out.time_ns.back();
  return out;
}

}  // namespace peeploc::sim
