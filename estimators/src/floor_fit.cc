// The multi-floor path of `peeploc` (floor_fit.h has the model and the steps).
#include "peeploc/estimators/floor_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/ranging_model.h"
#include "peeploc/core/statistics.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/stages.h"
#include "lm_solver.h"

namespace peeploc::est {
namespace {

// Slant distance and its first and second derivatives with respect to the
// free point's (x, y) (the other end and both heights fixed).
struct Slant {
  double d = 0.0;
  double gx = 0.0, gy = 0.0;             // dd/dx, dd/dy
  double hxx = 0.0, hxy = 0.0, hyy = 0.0;  // second derivatives
};

Slant SlantOf(double x, double y, double z, double ox, double oy, double oz) {
  Slant s;
  const double dx = x - ox, dy = y - oy, dz = z - oz;
  s.d = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(s.d > 0.0)) return s;  // coincident: gradient taken as 0 (as ranging_fit.h)
  s.gx = dx / s.d;
  s.gy = dy / s.d;
  s.hxx = (1.0 - s.gx * s.gx) / s.d;
  s.hxy = -s.gx * s.gy / s.d;
  s.hyy = (1.0 - s.gy * s.gy) / s.d;
  return s;
}

// One slant-range term: the fixed end (x, y, z), its slope and offset, the RTT.
struct SlantTerm {
  double x_m, y_m, z_m, slope_ns_per_m, offset_ns, rtt_ns;
};

// Least squares over slant-range terms, the free end at height z_m.
//   N = 3: Eq. 6 for one AP, theta = (x, y, c) (the terms are its crowd
//          samples; their offset_ns is unused, c is theta[2]);
//   N = 2: Eq. 8 for one client, theta = (x, y) (the terms are the APs heard).
// Interface of lm::BoundedLm (lm_solver.h): cost = sum r^2, J of the
// prediction, hessian = J^T J - sum r d^2 f.
template <int N>
struct SlantProblem {
  const std::vector<SlantTerm>* terms;
  double z_m = 0.0;

  static double Offset(const SlantTerm& a, const lm::Vec<N>& th) {
    if constexpr (N == 3) {
      return th[2];
    } else {
      return a.offset_ns;
    }
  }
  double Cost(const lm::Vec<N>& th) const {
    double cost = 0.0;
    for (const SlantTerm& a : *terms) {
      const double d = SlantOf(th[0], th[1], z_m, a.x_m, a.y_m, a.z_m).d;
      const double r = a.rtt_ns - (a.slope_ns_per_m * d + Offset(a, th));
      cost += r * r;
    }
    return cost;
  }
  double Normal(const lm::Vec<N>& th, lm::Mat<N>* jtj, lm::Vec<N>* jtr, lm::Mat<N>* hessian) const {
    jtj->setZero();
    jtr->setZero();
    lm::Mat<N> curvature = lm::Mat<N>::Zero();
    double cost = 0.0;
    for (const SlantTerm& a : *terms) {
      const Slant s = SlantOf(th[0], th[1], z_m, a.x_m, a.y_m, a.z_m);
      const double r = a.rtt_ns - (a.slope_ns_per_m * s.d + Offset(a, th));
      lm::Vec<N> j = lm::Vec<N>::Zero();
      j[0] = a.slope_ns_per_m * s.gx;
      j[1] = a.slope_ns_per_m * s.gy;
      if constexpr (N == 3) j[2] = 1.0;
      *jtj += j * j.transpose();
      *jtr += j * r;
      curvature(0, 0) += r * a.slope_ns_per_m * s.hxx;
      curvature(0, 1) += r * a.slope_ns_per_m * s.hxy;
      curvature(1, 1) += r * a.slope_ns_per_m * s.hyy;
      cost += r * r;
    }
    curvature(1, 0) = curvature(0, 1);
    *hessian = *jtj - curvature;
    return cost;
  }
};

// sigma^2 (J^T J)^-1, sigma^2 = cost / (n - N); zeros when n <= N or singular.
template <int N>
std::vector<double> Covariance(const lm::LmResult<N>& fit, size_t n) {
  std::vector<double> out(N * N, 0.0);
  if (n <= static_cast<size_t>(N)) return out;
  lm::Mat<N> inverse;
  bool invertible = false;
  fit.jtj.computeInverseWithCheck(inverse, invertible);  // closed form for N <= 4
  if (!invertible) return out;
  const lm::Mat<N> cov = inverse * (fit.cost / static_cast<double>(n - N));
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) out[r * N + c] = cov(r, c);
  }
  if (!std::all_of(out.begin(), out.end(), [](double v) { return std::isfinite(v); })) {
    std::fill(out.begin(), out.end(), 0.0);
  }
  return out;
}

// Rows of each walk in /trajectory, in time order.
std::vector<std::vector<size_t>> WalkRows(const TrajectoryTable& tr, size_t walks) {
  std::vector<std::vector<size_t>> rows(walks);
  for (size_t i = 0; i < tr.size(); ++i) {
    const int32_t w = tr.walk[i];
    if (w >= 0 && static_cast<size_t>(w) < walks) rows[w].push_back(i);
  }
  for (auto& r : rows) {
    std::stable_sort(r.begin(), r.end(),
                     [&](size_t a, size_t b) { return tr.time_ns[a] < tr.time_ns[b]; });
  }
  return rows;
}

// The floor whose crowd samples of one AP hear it loudest for their distance:
// per floor the median of rssi_i + 20 log10(max(d_i, 1 m)) (free-space
// spreading removed, d_i the planar distance to the 2-D fit; floors with at
// least min_samples finite readings), the highest wins; -1 when no floor
// qualifies. A slab costs 15 dB (ITU-R P.1238, docs/parameters.md), so the
// AP's own floor stands out where the slant ranges alone are nearly symmetric
// in height (a phone 1.3 m above its floor, the AP 2.5 m: the vertical offsets
// to the floors below and above are 1.2 m and 2.3 m). Chosen on office3 seeds
// 1-10 over the 90th and 100th percentiles and uncorrected RSSI
// (docs/results.md "Multi-floor").
int32_t RssiFloor(const CrowdSamples& crowd, const std::vector<size_t>& rows, size_t floors,
                  int min_samples, double ap_x, double ap_y) {
  if (crowd.rssi_dbm.size() != crowd.size()) return -1;
  std::vector<std::vector<double>> rssi(floors);
  for (const size_t i : rows) {
    const double d = std::hypot(crowd.x_m[i] - ap_x, crowd.y_m[i] - ap_y);
    const double r = crowd.rssi_dbm[i] + 20.0 * std::log10(std::max(d, 1.0));
    if (std::isfinite(r)) rssi[crowd.floor[i]].push_back(r);
  }
  int32_t best = -1;
  double best_median = 0.0;
  for (size_t f = 0; f < floors; ++f) {
    std::vector<double>& v = rssi[f];
    if (static_cast<int>(v.size()) < min_samples) continue;
    const double median = Median(v);
    if (best < 0 || median > best_median) {
      best = static_cast<int32_t>(f);
      best_median = median;
    }
  }
  return best;
}

}  // namespace

int32_t NearestFloor(const std::vector<double>& floor_base_z_m, double z_m) {
  int32_t best = 0;
  for (size_t f = 1; f < floor_base_z_m.size(); ++f) {
    if (std::abs(z_m - floor_base_z_m[f]) < std::abs(z_m - floor_base_z_m[best])) {
      best = static_cast<int32_t>(f);
    }
  }
  return best;
}

std::vector<int32_t> CrowdFloors(const Observations& obs) {
  // Rows counted by `ap` (ValidateCrowd's columns); without times every row
  // stays on the ground floor.
  const size_t rows_n = obs.crowd.ap.size();
  std::vector<int32_t> floor(rows_n, 0);
  const std::vector<double>& baro = obs.floors.trajectory_baro_height_m;
  const std::vector<double>& base = obs.floors.floor_base_z_m;
  if (base.size() < 2 || baro.size() != obs.trajectory.size() ||
      obs.crowd.time_ns.size() != rows_n) {
    return floor;
  }
  const std::vector<std::vector<size_t>> rows = WalkRows(obs.trajectory, obs.walks.size());
  // Smoothed height per trajectory row: a centred mean within its walk.
  std::vector<double> smooth(baro.size(), std::numeric_limits<double>::quiet_NaN());
  for (const std::vector<size_t>& r : rows) {
    const int64_t n = static_cast<int64_t>(r.size());
    for (int64_t k = 0; k < n; ++k) {
      double sum = 0.0;
      int count = 0;
      for (int64_t m = std::max<int64_t>(0, k - kBaroHalfWindow);
           m <= std::min<int64_t>(n - 1, k + kBaroHalfWindow); ++m) {
        if (std::isfinite(baro[r[m]])) {
          sum += baro[r[m]];
          ++count;
        }
      }
      if (count > 0) smooth[r[k]] = sum / count;
    }
  }
  const TrajectoryTable& tr = obs.trajectory;
  for (size_t i = 0; i < rows_n; ++i) {
    const int32_t w = obs.crowd.walk[i];
    if (w < 0 || static_cast<size_t>(w) >= rows.size() || rows[w].empty()) continue;
    const std::vector<size_t>& r = rows[w];
    const int64_t t = obs.crowd.time_ns[i];
    const auto it = std::lower_bound(r.begin(), r.end(), t,
                                     [&](size_t row, int64_t v) { return tr.time_ns[row] < v; });
    double h;
    if (it == r.begin()) {
      h = smooth[r.front()];
    } else if (it == r.end()) {
      h = smooth[r.back()];
    } else {
      const size_t b = *it, a = *(it - 1);
      const double span = static_cast<double>(tr.time_ns[b] - tr.time_ns[a]);
      const double u = span > 0.0 ? static_cast<double>(t - tr.time_ns[a]) / span : 0.0;
      h = smooth[a] + u * (smooth[b] - smooth[a]);
    }
    if (std::isfinite(h)) floor[i] = NearestFloor(base, h);
  }
  return floor;
}

Status RefineMapFloors(const Observations& obs, const std::vector<int32_t>& crowd_floor,
                       const FloorFitOptions& options, ApMap* map) {
  if (obs.floors.floor_base_z_m.size() < 2) return Status::Ok();
  if (crowd_floor.size() != obs.crowd.ap.size()) {
    return MakeError("RefineMapFloors: " + std::to_string(crowd_floor.size()) +
                     " crowd floors for " + std::to_string(obs.crowd.ap.size()) + " crowd rows");
  }
  // The builders' samples (crowd row order within an AP), with each row's floor
  // scattered the same way; data without RSSI has none for the floor rule.
  CrowdSamples crowd = GatherCrowdSamples(obs);
  crowd.floor.resize(crowd_floor.size());
  std::vector<size_t> next(crowd.start.begin(), crowd.start.end() - 1);
  for (size_t i = 0; i < crowd_floor.size(); ++i) crowd.floor[next[obs.crowd.ap[i]]++] = crowd_floor[i];
  crowd.floor_base_z_m = obs.floors.floor_base_z_m;
  crowd.ap_height_m = obs.floors.ap_height_m;
  crowd.phone_height_m = obs.floors.phone_height_m;
  if (obs.crowd.rssi_dbm.size() != obs.crowd.ap.size()) crowd.rssi_dbm.clear();
  return RefineMapFloors(crowd, options, map);
}

Status RefineMapFloors(const CrowdSamples& crowd, const FloorFitOptions& options, ApMap* map) {
  const std::vector<double>& base = crowd.floor_base_z_m;
  if (base.size() < 2) return Status::Ok();
  if (crowd.floor.size() != crowd.size()) {
    return MakeError("RefineMapFloors: " + std::to_string(crowd.floor.size()) +
                     " sample floors for " + std::to_string(crowd.size()) + " samples");
  }
  for (size_t i = 0; i < crowd.floor.size(); ++i) {
    if (crowd.floor[i] < 0 || static_cast<size_t>(crowd.floor[i]) >= base.size()) {
      return MakeError("RefineMapFloors: sample " + std::to_string(i) + " is on floor " +
                       std::to_string(crowd.floor[i]) + " of a building of " +
                       std::to_string(base.size()) + " floors");
    }
  }
  const size_t m = std::min(map->aps.size(), crowd.bssid.size());
  const lm::Vec<3> lo(options.bounds.min.x, options.bounds.min.y, options.offset_min_ns);
  const lm::Vec<3> hi(options.bounds.max.x, options.bounds.max.y, options.offset_max_ns);
  std::vector<size_t> rows;
  std::vector<SlantTerm> samples;
  for (size_t j = 0; j < m; ++j) {
    MappedAp& a = map->aps[j];
    if (a.status != FitStatus::kConverged) continue;
    // The AP's usable samples and their phone heights.
    rows.clear();
    for (size_t i = crowd.start[j]; i < crowd.start[j + 1]; ++i) {
      if (std::isfinite(crowd.x_m[i]) && std::isfinite(crowd.y_m[i]) && std::isfinite(crowd.rtt_ns[i])) {
        rows.push_back(i);
      }
    }
    samples.clear();
    for (const size_t i : rows) {
      const int32_t device = crowd.device[i];
      const double delta = device >= 0 && static_cast<size_t>(device) < map->devices.size()
                               ? map->devices[device].offset_ns
                               : 0.0;
      samples.push_back(SlantTerm{crowd.x_m[i], crowd.y_m[i], base[crowd.floor[i]] + crowd.phone_height_m,
                                  kTwoOverC_ns_per_m, 0.0, crowd.rtt_ns[i] - delta});
    }
    SlantProblem<3> problem{&samples, 0.0};
    bool found = false;
    lm::LmResult<3> best;
    int32_t best_floor = -1;
    const int32_t rssi_floor = RssiFloor(crowd, rows, base.size(), options.min_samples, a.x_m, a.y_m);
    for (size_t f = 0; f < base.size(); ++f) {
      // The RSSI decides the floor where it can; else the least slant-range cost.
      if (rssi_floor >= 0 && static_cast<int32_t>(f) != rssi_floor) continue;
      problem.z_m = base[f] + crowd.ap_height_m;
      // Starts: the 2-D fit, and the centroid of this floor's samples (an AP
      // heard mostly from its own floor sits near them).
      std::vector<lm::Vec<3>> starts = {lm::Vec<3>(a.x_m, a.y_m, a.offset_ns)};
      double cx = 0.0, cy = 0.0;
      int on_floor = 0;
      for (size_t k = 0; k < samples.size(); ++k) {
        if (crowd.floor[rows[k]] != static_cast<int32_t>(f)) continue;
        cx += samples[k].x_m;
        cy += samples[k].y_m;
        ++on_floor;
      }
      if (on_floor >= options.min_samples) {
        starts.emplace_back(cx / on_floor, cy / on_floor, a.offset_ns);
      }
      for (const lm::Vec<3>& start : starts) {
        const lm::LmResult<3> fit =
            lm::BoundedLm<3>(problem, start, lo, hi, options.max_iterations);
        if (!fit.converged || !std::isfinite(fit.cost)) continue;
        if (!found || fit.cost < best.cost) {
          best = fit;
          best_floor = static_cast<int32_t>(f);
          found = true;
        }
      }
    }
    if (!found) {
      a.status = FitStatus::kNoConvergence;
      a.x_m = a.y_m = a.offset_ns = 0.0;
      std::fill(a.covariance.begin(), a.covariance.end(), 0.0);
      continue;
    }
    a.x_m = best.theta[0];
    a.y_m = best.theta[1];
    a.offset_ns = best.theta[2];
    a.floor = best_floor;
    a.z_m = base[best_floor] + crowd.ap_height_m;
    a.covariance = Covariance<3>(best, samples.size());
    // Eq. 7 on the slant ranges: alpha = sum d (t - c) / sum d^2, clamped.
    double num = 0.0, den = 0.0;
    for (const SlantTerm& q : samples) {
      const double d = SlantOf(a.x_m, a.y_m, a.z_m, q.x_m, q.y_m, q.z_m).d;
      num += d * (q.rtt_ns - a.offset_ns);
      den += d * d;
    }
    const double slope = den > 0.0 ? num / den : kTwoOverC_ns_per_m;
    a.model.slope_ns_per_m =
        std::clamp(slope, options.slope_min_ns_per_m, options.slope_max_ns_per_m);
  }
  return Status::Ok();
}

Result<std::vector<ClientFix>> LocateFloors(const ApMap& map, const Observations& obs,
                                            const FloorLocateOptions& options) {
  if (Status s = ValidateTestReadings(obs); !s.ok()) return s.error();
  const std::vector<double>& base = obs.floors.floor_base_z_m;
  if (base.empty()) return MakeError("LocateFloors: the data has no /floors");
  const std::vector<const MappedAp*> aligned = AlignMap(map, obs.aps);
  for (const MappedAp* a : aligned) {
    if (a != nullptr && a->status == FitStatus::kConverged && a->floor < 0) {
      return MakeError("the map of AP " + a->bssid +
                       " has no floor (a 2-D map) but the data has " +
                       std::to_string(base.size()) + " floors");
    }
  }
  const AlignedDeviceOffsets devices = AlignDevices(map, obs);
  const size_t points = obs.test_points.size();
  std::vector<std::vector<std::pair<int32_t, double>>> readings(points);
  for (size_t i = 0; i < obs.test.size(); ++i) {
    const MappedAp* a = aligned[obs.test.ap[i]];
    if (std::isfinite(obs.test.rtt_ns[i]) && a != nullptr && a->status == FitStatus::kConverged) {
      readings[obs.test.point[i]].emplace_back(obs.test.ap[i], obs.test.rtt_ns[i]);
    }
  }
  const bool has_baro =
      options.use_baro_prior && obs.floors.test_baro_height_m.size() == points;
  const lm::Vec<2> lo(options.bounds.min.x, options.bounds.min.y);
  const lm::Vec<2> hi(options.bounds.max.x, options.bounds.max.y);
  std::vector<ClientFix> fixes(points);
  std::vector<SlantTerm> heard;
  std::vector<ClientAp> planar;
  std::vector<double> values;
  for (size_t p = 0; p < points; ++p) {
    ClientFix& fix = fixes[p];
    fix.point = static_cast<int32_t>(p);
    std::vector<std::pair<int32_t, double>>& local = readings[p];
    std::sort(local.begin(), local.end());
    heard.clear();
    planar.clear();
    for (size_t k = 0; k < local.size();) {
      size_t e = k;
      values.clear();
      while (e < local.size() && local[e].first == local[k].first) values.push_back(local[e++].second);
      const MappedAp& a = *aligned[local[k].first];
      const double t = AggregateReadings(values, options.aggregate_median) -
                       devices.offset_ns[obs.test_points.device[p]];
      heard.push_back(SlantTerm{a.x_m, a.y_m, a.z_m, a.model.slope_ns_per_m, a.offset_ns, t});
      planar.push_back(ClientAp{a.x_m, a.y_m, a.offset_ns, a.model.slope_ns_per_m, t});
      k = e;
    }
    fix.aps_used = static_cast<int32_t>(heard.size());
    if (devices.known[obs.test_points.device[p]] == 0) {
      fix.status = FitStatus::kUnknownDeviceOffset;
      continue;
    }
    if (heard.size() < 3) {
      fix.status = FitStatus::kTooFewAps;
      continue;
    }
    // Start: the planar Eq. 8 fix (heights ignored), then each floor's optimum.
    ClientFitOptions planar_options;
    planar_options.bounds = options.bounds;
    planar_options.max_iterations = options.max_iterations;
    const ClientPosition start = FitClientPosition(planar, planar_options);
    std::vector<lm::Vec<2>> starts = {lm::Vec<2>(start.x_m, start.y_m)};
    const double n = static_cast<double>(heard.size());
    double best_score = -std::numeric_limits<double>::infinity();
    bool found = false;
    lm::LmResult<2> best;
    std::vector<lm::LmResult<2>> per_floor;
    for (size_t f = 0; f < base.size(); ++f) {
      SlantProblem<2> problem{&heard, base[f] + obs.floors.phone_height_m};
      bool floor_found = false;
      lm::LmResult<2> floor_best;
      for (const lm::Vec<2>& s : starts) {
        const lm::LmResult<2> fit = lm::BoundedLm<2>(problem, s, lo, hi, options.max_iterations);
        if (!fit.converged || !std::isfinite(fit.cost)) continue;
        if (!floor_found || fit.cost < floor_best.cost) floor_best = fit;
        floor_found = true;
      }
      if (!floor_found) continue;
      starts.push_back(floor_best.theta);
      double score = 0.0;
      if (options.use_ranging) score -= 0.5 * n * std::log(std::max(floor_best.cost, n) / n);
      if (has_baro && std::isfinite(obs.floors.test_baro_height_m[p])) {
        const double dz = obs.floors.test_baro_height_m[p] - base[f];
        score -= dz * dz / (2.0 * options.baro_sigma_m * options.baro_sigma_m);
      }
      if (!found || score > best_score) {
        best_score = score;
        best = floor_best;
        fix.floor = static_cast<int32_t>(f);
        found = true;
      }
    }
    if (!found) {
      fix.status = FitStatus::kNoConvergence;
      fix.floor = -1;
      continue;
    }
    fix.x_m = best.theta[0];
    fix.y_m = best.theta[1];
    fix.z_m = base[fix.floor] + obs.floors.phone_height_m;
    fix.status = FitStatus::kConverged;
    const std::vector<double> cov = Covariance<2>(best, heard.size());
    std::copy(cov.begin(), cov.end(), fix.covariance.begin());
  }
  return fixes;
}

}  // namespace peeploc::est
