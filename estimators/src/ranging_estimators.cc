// The ranging estimators of paper Sections 4.2-4.3 and their ablations:
//
//   peeploc       Eq. 6 map (x_j, y_j, c_j), Eq. 7 per-AP slope alpha_j, Eq. 8 fix
//   naive         Eq. 6 map, alpha_j = 2/c for the fix (Fig. 9c ablation)
//   oracle_naive  true (x_j, y_j, c_j), alpha_j = 2/c
//   oracle_slope  true (x_j, y_j, c_j), alpha_j fitted on the crowd by Eq. 7
//
// Mixed devices: a measured RTT carries the client device's offset on top of
// the AP's processing delay (paper Section 1). With one device, c_j absorbs it.
// With several crowd devices, each device d gets an offset delta_d relative to
// the reference device (the lowest crowd device index): after an AP fit with
// RTTs corrected by the current delta, delta_d moves by the median Eq. 6
// residual of its samples minus that of the reference device, and the map is
// refitted; this alternation runs until delta changes by < 1e-6 ns or
// device_iterations rounds. A test device never seen in the crowd has no
// offset and its fixes report kUnknownDeviceOffset.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/ranging_model.h"
#include "peeploc/core/statistics.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/registry.h"

namespace peeploc::est {
namespace {

// Below this many samples (crowd rows, or test readings) a loop runs serially.
constexpr size_t kParallelMinSamples = 20000;

enum class Mode { kPeeploc, kNaive, kOracleNaive, kOracleSlope };

struct RangingConfig {
  Mode mode = Mode::kPeeploc;
  std::string name;
  double margin_m = 0.0;
  ApFitOptions ap;
  ClientFitOptions client;
  double slope_min_ns_per_m = 0.5 * kTwoOverC_ns_per_m;
  double slope_max_ns_per_m = 5.0 * kTwoOverC_ns_per_m;
  bool aggregate_median = true;
  int device_iterations = 10;
};

bool IsOracle(Mode mode) { return mode == Mode::kOracleNaive || mode == Mode::kOracleSlope; }
bool FitsSlope(Mode mode) { return mode == Mode::kPeeploc || mode == Mode::kOracleSlope; }

Error RowError(const std::string& key, size_t row, const std::string& what) {
  return MakeError("row " + std::to_string(row) + ": " + what, key);
}

std::string OutsideRange(int64_t v, size_t n) {
  return "index " + std::to_string(v) + " is outside [0, " + std::to_string(n) + ")";
}

Status Validate(const Observations& obs) {
  const Rect& b = obs.world.bounds;
  if (!std::isfinite(b.min.x) || !std::isfinite(b.min.y) || !std::isfinite(b.max.x) ||
      !std::isfinite(b.max.y) || b.min.x > b.max.x || b.min.y > b.max.y) {
    return MakeError("building outline must be finite with min <= max", "world.bounds");
  }
  const size_t m = obs.aps.size();
  const CrowdTable& c = obs.crowd;
  const size_t n = c.ap.size();
  if (c.walk.size() != n || c.est_x_m.size() != n || c.est_y_m.size() != n ||
      c.rtt_ns.size() != n || (!c.rssi_dbm.empty() && c.rssi_dbm.size() != n)) {
    return MakeError("columns ap, walk, est_x_m, est_y_m, rtt_ns (and "
                                            "rssi_dbm if present) must have equal length", "crowd");
  }
  for (size_t i = 0; i < n; ++i) {
    if (c.ap[i] < 0 || static_cast<size_t>(c.ap[i]) >= m) {
      return RowError("crowd.ap", i, "AP " + OutsideRange(c.ap[i], m));
    }
    if (c.walk[i] < 0 || static_cast<size_t>(c.walk[i]) >= obs.walks.size()) {
      return RowError("crowd.walk", i, "walk " + OutsideRange(c.walk[i], obs.walks.size()));
    }
  }
  for (size_t w = 0; w < obs.walks.size(); ++w) {
    if (obs.walks.device[w] < 0) return RowError("walks.device", w, "negative device index");
  }
  for (size_t p = 0; p < obs.test_points.size(); ++p) {
    if (obs.test_points.device[p] < 0) {
      return RowError("test_points.device", p, "negative device index");
    }
  }
  const TestReadingTable& t = obs.test;
  const size_t k = t.point.size();
  if (t.ap.size() != k || t.rtt_ns.size() != k || (!t.rssi_dbm.empty() && t.rssi_dbm.size() != k)) {
    return MakeError("columns point, ap, rtt_ns (and rssi_dbm if present) "
                                           "must have equal length", "test");
  }
  for (size_t i = 0; i < k; ++i) {
    if (t.point[i] < 0 || static_cast<size_t>(t.point[i]) >= obs.test_points.size()) {
      return RowError("test.point", i, "test point " + OutsideRange(t.point[i], obs.test_points.size()));
    }
    if (t.ap[i] < 0 || static_cast<size_t>(t.ap[i]) >= m) {
      return RowError("test.ap", i, "AP " + OutsideRange(t.ap[i], m));
    }
  }
  return Status::Ok();
}

// One AP's crowd samples, gathered contiguously (structure of arrays, CSR by AP).
struct CrowdByAp {
  std::vector<size_t> start;  // size m + 1
  std::vector<double> x, y, t, rssi;
  std::vector<int32_t> device;
  std::vector<double> t_corrected;  // t - delta[device]
};

CrowdByAp GatherCrowd(const Observations& obs) {
  const size_t m = obs.aps.size();
  const CrowdTable& c = obs.crowd;
  const size_t n = c.ap.size();
  CrowdByAp g;
  g.start.assign(m + 1, 0);
  for (size_t i = 0; i < n; ++i) ++g.start[c.ap[i] + 1];
  for (size_t j = 0; j < m; ++j) g.start[j + 1] += g.start[j];
  g.x.resize(n);
  g.y.resize(n);
  g.t.resize(n);
  g.rssi.resize(n);
  g.device.resize(n);
  std::vector<size_t> next(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < n; ++i) {  // stable: crowd row order within an AP
    const size_t k = next[c.ap[i]]++;
    g.x[k] = c.est_x_m[i];
    g.y[k] = c.est_y_m[i];
    g.t[k] = c.rtt_ns[i];
    g.rssi[k] = c.rssi_dbm.empty() ? 0.0 : c.rssi_dbm[i];
    g.device[k] = obs.walks.device[c.walk[i]];
  }
  g.t_corrected = g.t;
  return g;
}

class RangingEstimator final : public Estimator {
 public:
  explicit RangingEstimator(RangingConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.name; }
  bool needs_ap_truth() const override { return IsOracle(config_.mode); }
  Result<EstimatorOutput> Run(const Observations& obs, const ApTruthView* oracle) const override;

 private:
  void FitMap(const CrowdByAp& crowd, const ApFitOptions& options,
              std::vector<ApEstimate>* aps) const;
  RangingConfig config_;
};

void RangingEstimator::FitMap(const CrowdByAp& crowd, const ApFitOptions& options,
                              std::vector<ApEstimate>* aps) const {
  const int64_t m = static_cast<int64_t>(aps->size());
  // APs are independent, so the result is the same for any thread count. Small
  // maps run serially: waking a thread team costs more than it saves.
  const bool parallel = m > 1 && crowd.x.size() >= kParallelMinSamples;
#pragma omp parallel if (parallel)
  {
    FitWorkspace ws;
#pragma omp for schedule(dynamic, 1)
    for (int64_t j = 0; j < m; ++j) {
      const size_t b = crowd.start[j], e = crowd.start[j + 1];
      const auto span = [&](const std::vector<double>& v) {
        return std::span<const double>(v.data() + b, e - b);
      };
      const ApFit fit = FitApLocation(span(crowd.x), span(crowd.y), span(crowd.t_corrected),
                                      span(crowd.rssi), options, &ws);
      ApEstimate& a = (*aps)[j];
      a.ap = static_cast<int32_t>(j);
      a.x_m = fit.x_m;
      a.y_m = fit.y_m;
      a.offset_ns = fit.offset_ns;
      a.covariance = fit.covariance;
      a.samples = fit.samples;
      a.status = fit.status;
      a.slope_ns_per_m = kTwoOverC_ns_per_m;
    }
  }
}

Result<EstimatorOutput> RangingEstimator::Run(const Observations& obs,
                                              const ApTruthView* oracle) const {
  if (Status s = Validate(obs); !s.ok()) return s.error();
  const Mode mode = config_.mode;
  const size_t m = obs.aps.size();
  if (IsOracle(mode)) {
    if (oracle == nullptr) {
      return MakeError(config_.name + " needs the AP truth (ApTruthView), got none");
    }
    if (oracle->x_m.size() != m || oracle->y_m.size() != m || oracle->offset_ns.size() != m) {
      return MakeError(config_.name + ": ApTruthView has " +
                              std::to_string(oracle->x_m.size()) + " APs, the directory " +
                              std::to_string(m));
    }
  }

  size_t devices = obs.device_names.size();
  for (const int32_t d : obs.walks.device) devices = std::max(devices, static_cast<size_t>(d) + 1);
  for (const int32_t d : obs.test_points.device) {
    devices = std::max(devices, static_cast<size_t>(d) + 1);
  }
  if (IsOracle(mode) && !oracle->device_offset_ns.empty() &&
      oracle->device_offset_ns.size() < devices) {
    return MakeError(config_.name + ": ApTruthView has offsets for " +
                            std::to_string(oracle->device_offset_ns.size()) + " devices, need " +
                            std::to_string(devices));
  }

  EstimatorOutput out;
  out.has_ap_map = !IsOracle(mode);
  out.device_offset_ns.assign(devices, 0.0);
  out.device_offset_known.assign(devices, 0);
  CrowdByAp crowd = GatherCrowd(obs);
  const int32_t ref = ReferenceCrowdDevice(obs);
  int crowd_devices = 0;
  for (const int32_t d : crowd.device) {
    if (out.device_offset_known[d] == 0) ++crowd_devices;
    out.device_offset_known[d] = 1;
  }
  if (IsOracle(mode)) {
    std::fill(out.device_offset_known.begin(), out.device_offset_known.end(), 1);
    for (size_t d = 0; d < devices && d < oracle->device_offset_ns.size(); ++d) {
      // A non-finite given offset is unknown (its fixes: kUnknownDeviceOffset),
      // so no NaN reaches the fixes or the output.
      if (std::isfinite(oracle->device_offset_ns[d])) {
        out.device_offset_ns[d] = oracle->device_offset_ns[d];
      } else {
        out.device_offset_known[d] = 0;
      }
    }
  } else if (out.device_offset_known.empty() == false) {
    out.device_offset_known[ref] = 1;  // the reference is known by definition
  }
  auto correct = [&] {
    for (size_t k = 0; k < crowd.t.size(); ++k) {
      crowd.t_corrected[k] = crowd.t[k] - out.device_offset_ns[crowd.device[k]];
    }
  };
  correct();

  Rect box = obs.world.bounds.Expanded(config_.margin_m);
  ApFitOptions ap_options = config_.ap;
  ap_options.bounds = box;
  out.aps.resize(m);

  if (IsOracle(mode)) {
    for (size_t j = 0; j < m; ++j) {
      ApEstimate& a = out.aps[j];
      a.ap = static_cast<int32_t>(j);
      a.x_m = oracle->x_m[j];
      a.y_m = oracle->y_m[j];
      a.offset_ns = oracle->offset_ns[j];
      a.slope_ns_per_m = kTwoOverC_ns_per_m;
      a.samples = static_cast<int32_t>(crowd.start[j + 1] - crowd.start[j]);
      const bool finite = std::isfinite(a.x_m) && std::isfinite(a.y_m) && std::isfinite(a.offset_ns);
      a.status = finite ? FitStatus::kConverged : FitStatus::kDegenerateGeometry;
      if (!finite) a.x_m = a.y_m = a.offset_ns = 0.0;
    }
  } else {
    FitMap(crowd, ap_options, &out.aps);
    if (crowd_devices > 1) {
      // Alternate map fit and device-offset update (see the file comment).
      std::vector<std::vector<double>> residuals(devices);
      for (int round = 0; round < config_.device_iterations; ++round) {
        for (auto& r : residuals) r.clear();
        for (size_t j = 0; j < m; ++j) {
          const ApEstimate& a = out.aps[j];
          if (a.status != FitStatus::kConverged) continue;
          for (size_t k = crowd.start[j]; k < crowd.start[j + 1]; ++k) {
            const double d = PlanarDistanceM(crowd.x[k], crowd.y[k], a.x_m, a.y_m);
            const double r = crowd.t_corrected[k] - PredictRttNs(d, a.offset_ns, ap_options.slope_ns_per_m);
            if (std::isfinite(r)) residuals[crowd.device[k]].push_back(r);
          }
        }
        if (residuals[ref].empty()) break;
        const double ref_median = Median(residuals[ref]);
        double change = 0.0;
        for (size_t d = 0; d < devices; ++d) {
          if (static_cast<int32_t>(d) == ref || residuals[d].empty()) continue;
          const double step = Median(residuals[d]) - ref_median;
          out.device_offset_ns[d] += step;
          change = std::max(change, std::abs(step));
        }
        if (change < 1e-6) break;
        correct();
        FitMap(crowd, ap_options, &out.aps);
      }
    }
  }

  // Eq. 7: per-AP slope with (x, y, c) fixed.
  if (FitsSlope(mode)) {
    for (size_t j = 0; j < m; ++j) {
      ApEstimate& a = out.aps[j];
      if (a.status != FitStatus::kConverged) continue;
      const size_t b = crowd.start[j], e = crowd.start[j + 1];
      a.slope_ns_per_m = FitApSlope(
          std::span<const double>(crowd.x.data() + b, e - b),
          std::span<const double>(crowd.y.data() + b, e - b),
          std::span<const double>(crowd.t_corrected.data() + b, e - b), a.x_m, a.y_m, a.offset_ns,
          config_.slope_min_ns_per_m, config_.slope_max_ns_per_m);
    }
  }

  // Eq. 8 per test point. Readings grouped by point (CSR).
  const size_t points = obs.test_points.size();
  const TestReadingTable& test = obs.test;
  std::vector<size_t> pstart(points + 1, 0);
  for (const int32_t p : test.point) ++pstart[p + 1];
  for (size_t p = 0; p < points; ++p) pstart[p + 1] += pstart[p];
  std::vector<std::pair<int32_t, double>> readings(test.point.size());
  {
    std::vector<size_t> next(pstart.begin(), pstart.end() - 1);
    for (size_t i = 0; i < test.point.size(); ++i) {
      readings[next[test.point[i]]++] = {test.ap[i], test.rtt_ns[i]};
    }
  }
  ClientFitOptions client_options = config_.client;
  client_options.bounds = box;
  out.fixes.resize(points);
  const int64_t points_i = static_cast<int64_t>(points);
  const bool parallel = points > 1 && test.point.size() >= kParallelMinSamples;
#pragma omp parallel if (parallel)
  {
    std::vector<std::pair<int32_t, double>> local;
    std::vector<ClientAp> heard;
#pragma omp for schedule(static)
    for (int64_t p = 0; p < points_i; ++p) {
      ClientFix& fix = out.fixes[p];
      fix = ClientFix{};
      fix.point = static_cast<int32_t>(p);
      local.clear();
      for (size_t k = pstart[p]; k < pstart[p + 1]; ++k) {
        const auto& r = readings[k];
        if (std::isfinite(r.second) && out.aps[r.first].status == FitStatus::kConverged) {
          local.push_back(r);
        }
      }
      std::sort(local.begin(), local.end());
      heard.clear();
      const int32_t device = obs.test_points.device[p];
      const double delta = out.device_offset_ns[device];
      for (size_t k = 0; k < local.size();) {
        size_t e = k;
        while (e < local.size() && local[e].first == local[k].first) ++e;
        const size_t count = e - k;
        double value;
        if (config_.aggregate_median) {
          // `local` is sorted by (ap, rtt), so the median is the middle element.
          value = count % 2 == 1 ? local[k + count / 2].second
                                 : 0.5 * (local[k + count / 2 - 1].second + local[k + count / 2].second);
        } else {
          value = 0.0;
          for (size_t q = k; q < e; ++q) value += local[q].second;
          value /= static_cast<double>(count);
        }
        const ApEstimate& a = out.aps[local[k].first];
        heard.push_back(ClientAp{a.x_m, a.y_m, a.offset_ns, a.slope_ns_per_m, value - delta});
        k = e;
      }
      fix.aps_used = static_cast<int32_t>(heard.size());
      if (out.device_offset_known[device] == 0) {
        fix.status = FitStatus::kUnknownDeviceOffset;
        continue;
      }
      const ClientPosition pos = FitClientPosition(heard, client_options);
      fix.x_m = pos.x_m;
      fix.y_m = pos.y_m;
      fix.status = pos.status;
    }
  }

  // The run's message: how many APs and fixes succeeded, and why the others
  // did not, e.g. "peeploc: 5/6 APs usable (1 degenerate_geometry), 10/10
  // fixes, 1 crowd device(s)".
  auto tally = [](const auto& items) {
    std::array<size_t, 6> count{};
    for (const auto& item : items) {
      const size_t s = static_cast<size_t>(item.status);
      if (s < count.size()) ++count[s];
    }
    std::string why;
    for (size_t s = 1; s < count.size(); ++s) {
      if (count[s] == 0) continue;
      why += (why.empty() ? " (" : ", ") + std::to_string(count[s]) + " " +
             ToString(static_cast<FitStatus>(s));
    }
    if (!why.empty()) why += ")";
    return std::make_pair(count[0], why);
  };
  const auto [resolved, ap_why] = tally(out.aps);
  const auto [fixed, fix_why] = tally(out.fixes);
  out.note = config_.name + ": " + std::to_string(resolved) + "/" + std::to_string(m) +
             " APs usable" + ap_why + ", " + std::to_string(fixed) + "/" + std::to_string(points) +
             " fixes" + fix_why + ", " + std::to_string(crowd_devices) + " crowd device(s)";
  return out;
}

// ---- Registration ------------------------------------------------------------

ParamSpec Num(std::string name, std::string unit, double def, double lo, double hi,
              std::string help, bool integer = false) {
  ParamSpec s;
  s.name = std::move(name);
  s.unit = std::move(unit);
  s.help = std::move(help);
  s.default_value = def;
  s.min = lo;
  s.max = hi;
  s.integer = integer;
  return s;
}

ParamSpec Choice(std::string name, std::vector<std::string> choices, std::string def,
                 std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.help = std::move(help);
  s.choices = std::move(choices);
  s.default_choice = std::move(def);
  return s;
}

std::vector<ParamSpec> ClientSpecs() {
  return {
      Num("margin_m", "m", 0.0, 0.0, 1000.0,
          "expand the building outline by this much for the AP and client search boxes"),
      Choice("aggregate", {"median", "mean"}, "median",
             "how a test point's readings of one AP are combined before the fix"),
      Num("client_grid_cells", "", 100, 1, 100000,
          "start grid cells over the box for the client fit (Eq. 8)", true),
      Num("client_starts", "", 2, 1, 64,
          "grid local minima refined for the client fit (plus the weighted AP centroid)", true),
      Num("max_iterations", "", 50, 1, 10000, "Levenberg-Marquardt iteration limit per start",
          true),
  };
}

std::vector<ParamSpec> MapSpecs() {
  return {
      Num("offset_min_ns", "ns", 8000, -1e7, 1e7,
          "lower bound of c_j (paper Section 4.2: [8, 12] us; near 0 for FTM data)"),
      Num("offset_max_ns", "ns", 12000, -1e7, 1e7, "upper bound of c_j"),
      Num("grid_cell_m", "m", 2.0, 0.01, 1000.0, "start grid cell size for AP discovery"),
      Num("max_grid_cells", "", 1024, 1, 1e6,
          "cells are enlarged so that at most this many are evaluated", true),
      Num("grid_samples", "", 256, 1, 1e9,
          "samples (strided subset) used to rank the start grid", true),
      Num("starts", "", 3, 1, 64,
          "grid local minima refined by LM (plus the RSSI-weighted centroid)", true),
      Choice("loss", {"squared", "huber", "cauchy"}, "squared",
             "loss of the AP fit (squared = the paper's maximum-likelihood loss, Eq. 6)"),
      Num("loss_scale_ns", "ns", 10.0, 1e-6, 1e9,
          "scale of the huber/cauchy loss (about 2 sniffer cycles of 4.17 ns)"),
      Num("min_samples", "", 10, 4, 1e9, "APs with fewer usable samples are too_few_samples",
          true),
      Num("min_spread_m", "m", 1.0, 0.0, 1e6,
          "APs whose samples spread less (sqrt of the smaller covariance eigenvalue) are "
          "degenerate_geometry"),
      Num("device_iterations", "", 10, 1, 1000,
          "rounds of map fit / device-offset update when the crowd mixes devices", true),
  };
}

std::vector<ParamSpec> SlopeSpecs() {
  return {
      Num("slope_min_ns_per_m", "ns/m", 0.5 * kTwoOverC_ns_per_m, 0.0, 1e3,
          "lower clamp of the per-AP slope alpha_j (Eq. 7); 2/c = 6.67 ns/m"),
      Num("slope_max_ns_per_m", "ns/m", 5.0 * kTwoOverC_ns_per_m, 0.0, 1e3,
          "upper clamp of the per-AP slope alpha_j (Eq. 7)"),
  };
}

Result<std::unique_ptr<Estimator>> MakeRanging(Mode mode, std::string name,
                                               const ParamValues& v) {
  RangingConfig c;
  c.mode = mode;
  c.name = std::move(name);
  c.margin_m = v.Number("margin_m");
  c.aggregate_median = v.Choice("aggregate") == "median";
  c.client.grid_cells = v.Int("client_grid_cells");
  c.client.starts = v.Int("client_starts");
  c.client.max_iterations = v.Int("max_iterations");
  c.ap.max_iterations = c.client.max_iterations;
  if (!IsOracle(mode)) {
    c.ap.offset_min_ns = v.Number("offset_min_ns");
    c.ap.offset_max_ns = v.Number("offset_max_ns");
    if (c.ap.offset_min_ns > c.ap.offset_max_ns) {
      return MakeError(c.name + ": offset_min_ns must be <= offset_max_ns");
    }
    c.ap.grid_cell_m = v.Number("grid_cell_m");
    c.ap.max_grid_cells = v.Int("max_grid_cells");
    c.ap.grid_samples = v.Int("grid_samples");
    c.ap.starts = v.Int("starts");
    const std::string& loss = v.Choice("loss");
    c.ap.loss = loss == "huber" ? Loss::kHuber : loss == "cauchy" ? Loss::kCauchy : Loss::kSquared;
    c.ap.loss_scale_ns = v.Number("loss_scale_ns");
    c.ap.min_samples = v.Int("min_samples");
    c.ap.min_spread_m = v.Number("min_spread_m");
    c.device_iterations = v.Int("device_iterations");
  }
  if (FitsSlope(mode)) {
    c.slope_min_ns_per_m = v.Number("slope_min_ns_per_m");
    c.slope_max_ns_per_m = v.Number("slope_max_ns_per_m");
    if (c.slope_min_ns_per_m > c.slope_max_ns_per_m) {
      return MakeError(c.name + ": slope_min_ns_per_m must be <= slope_max_ns_per_m");
    }
  }
  return std::unique_ptr<Estimator>(std::make_unique<RangingEstimator>(std::move(c)));
}

template <typename... Lists>
std::vector<ParamSpec> Concat(Lists... lists) {
  std::vector<ParamSpec> out;
  (out.insert(out.end(), lists.begin(), lists.end()), ...);
  return out;
}

void RegisterOrDie(Registry& registry, std::string name, std::string help,
                   std::vector<ParamSpec> specs, Mode mode) {
  const std::string n = name;
  const Status s = registry.Register(
      std::move(name), std::move(help), std::move(specs),
      [mode, n](const ParamValues& v) { return MakeRanging(mode, n, v); });
  PEEPLOC_CHECK(s.ok(), s.ok() ? "" : s.error().message);
}

}  // namespace

void RegisterBuiltinEstimators(Registry& registry) {
  RegisterOrDie(registry, "peeploc",
                "PeepLoc: AP map by bounded least squares (Eq. 6), per-AP slope (Eq. 7), "
                "client fit (Eq. 8)",
                Concat(MapSpecs(), SlopeSpecs(), ClientSpecs()), Mode::kPeeploc);
  RegisterOrDie(registry, "naive",
                "PeepLoc's AP map (Eq. 6) with the fixed slope 2/c for the client fit "
                "(ablation, paper Fig. 9c)",
                Concat(MapSpecs(), ClientSpecs()), Mode::kNaive);
  RegisterOrDie(registry, "oracle_naive",
                "true AP positions and offsets, slope 2/c (upper bound)", ClientSpecs(),
                Mode::kOracleNaive);
  RegisterOrDie(registry, "oracle_slope",
                "true AP positions and offsets, per-AP slope fitted on the crowd (Eq. 7; "
                "upper bound, Horn's assumption)",
                Concat(SlopeSpecs(), ClientSpecs()), Mode::kOracleSlope);
}

}  // namespace peeploc::est
