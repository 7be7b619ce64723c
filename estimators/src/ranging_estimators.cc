// The ranging estimators of paper Sections 4.2-4.3 and their ablations, as map
// builders and locators (stages.h) paired under the estimator names:
//
//   builder peeploc       Eq. 6 map (x_j, y_j, c_j) and Eq. 7 per-AP slope alpha_j
//   builder oracle_slope  true (x_j, y_j, c_j), alpha_j fitted on the crowd by Eq. 7
//   builder oracle_naive  true (x_j, y_j, c_j), alpha_j = 2/c
//   locator peeploc       Eq. 8 with each AP's alpha_j
//   locator naive         Eq. 8 with alpha_j = 2/c whatever the map says (Fig. 9c ablation)
//
//   peeploc = peeploc + peeploc     naive = peeploc + naive
//   oracle_slope = oracle_slope + peeploc     oracle_naive = oracle_naive + naive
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
#include "peeploc/estimators/floor_fit.h"
#include "peeploc/estimators/joint_refine.h"
#include "peeploc/estimators/nlos_fit.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/registry.h"

namespace peeploc::est {
namespace {

// Below this many samples (crowd rows, or test readings) a loop runs serially.
constexpr size_t kParallelMinSamples = 20000;

enum class MapMode { kFitted, kOracleNaive, kOracleSlope };

struct RangingMapConfig {
  MapMode mode = MapMode::kFitted;
  std::string label;    // estimator name, for messages
  std::string builder;  // builder name, for the provenance
  std::map<std::string, std::string> params;
  double margin_m = 0.0;
  ApFitOptions ap;
  double slope_min_ns_per_m = 0.5 * kTwoOverC_ns_per_m;
  double slope_max_ns_per_m = 5.0 * kTwoOverC_ns_per_m;
  int device_iterations = 10;
  // peeploc_nlos: the AP fit is FitApNlos (alpha_j fitted jointly, no Eq. 7 step).
  bool nlos = false;
  NlosFitOptions nlos_fit;
  // peeploc_nlos: the power of the per-walk weights (CrowdWalkWeights).
  double walk_weight_power = 0.0;
  // peeploc: on multi-floor data the map is refined in 3-D (floor_fit.h).
  bool floors = false;
};

bool IsOracle(MapMode mode) { return mode != MapMode::kFitted; }
bool FitsSlope(MapMode mode) { return mode != MapMode::kOracleNaive; }

class RangingMapBuilder final : public MapBuilder {
 public:
  explicit RangingMapBuilder(RangingMapConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.label; }
  RangingModelKind model() const override {
    return FitsSlope(config_.mode) ? RangingModelKind::kRttPerApSlope
                                   : RangingModelKind::kRttFixedSlope;
  }
  bool needs_ap_truth() const override { return IsOracle(config_.mode); }
  Result<ApMap> Build(const Observations& obs, const ApTruthView* truth) const override;
  Result<ApMap> BuildFromCrowd(const CrowdSamples& crowd) const override;

 private:
  FloorFitOptions FloorOptions(const Rect& outline) const;
  // `walks`: the walk of every crowd sample (CrowdWalks), or empty (the store).
  Result<ApMap> Fit(const CrowdSamples& crowd, const ApTruthView* oracle,
                    const std::vector<int32_t>& walks = {}) const;
  // `walk_w`: CrowdWalkWeights (peeploc_nlos), or empty.
  void FitMap(const CrowdSamples& crowd, const std::vector<double>& walk_w,
              const std::vector<double>& t_corrected, const ApFitOptions& options,
              ApMap* map) const;
  std::vector<double> CrowdWalkWeights(const CrowdSamples& crowd,
                                       const std::vector<int32_t>& walks) const;
  RangingMapConfig config_;
};

// Per crowd sample, its weight in its AP's log-likelihood: n_wj^-p for the
// n_wj readings of the AP from the sample's walk, scaled so that the AP's
// weights sum to its reading count. A walk's readings share its position
// error (the hand-off offset, the PDR heading and scale bias), so they are
// not n_wj independent views of the AP: p = 1 gives every walk past the AP
// the same say. Empty when p = 0 or the walks are unknown.
std::vector<double> RangingMapBuilder::CrowdWalkWeights(const CrowdSamples& crowd,
                                                        const std::vector<int32_t>& walks) const {
  std::vector<double> out;
  const double p = config_.walk_weight_power;
  if (!(p > 0.0) || walks.size() != crowd.size()) return out;
  out.assign(crowd.size(), 1.0);
  std::vector<int32_t> sorted;  // one AP's walk indices
  for (size_t j = 0; j + 1 < crowd.start.size(); ++j) {
    const size_t b = crowd.start[j], e = crowd.start[j + 1];
    sorted.assign(walks.begin() + b, walks.begin() + e);
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (size_t k = b; k < e; ++k) {
      const auto same = std::equal_range(sorted.begin(), sorted.end(), walks[k]);
      out[k] = std::pow(static_cast<double>(same.second - same.first), -p);
      sum += out[k];
    }
    for (size_t k = b; k < e && sum > 0.0; ++k) out[k] *= static_cast<double>(e - b) / sum;
  }
  return out;
}

// The walk of every row of GatherCrowdSamples(obs): its rows are grouped by AP
// in crowd order, which a stable sort by AP reproduces.
std::vector<int32_t> CrowdWalks(const Observations& obs) {
  const CrowdTable& c = obs.crowd;
  std::vector<size_t> order(c.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return c.ap[a] < c.ap[b]; });
  std::vector<int32_t> walks(order.size());
  for (size_t k = 0; k < order.size(); ++k) walks[k] = c.walk[order[k]];
  return walks;
}

void RangingMapBuilder::FitMap(const CrowdSamples& crowd, const std::vector<double>& walk_w,
                               const std::vector<double>& t_corrected,
                               const ApFitOptions& options, ApMap* map) const {
  const int64_t m = static_cast<int64_t>(map->aps.size());
  // APs are independent, so the result is the same for any thread count. Small
  // maps run serially: waking a thread team costs more than it saves.
  const bool parallel = m > 1 && crowd.size() >= kParallelMinSamples;
#pragma omp parallel if (parallel)
  {
    FitWorkspace ws;
#pragma omp for schedule(dynamic, 1)
    for (int64_t j = 0; j < m; ++j) {
      const size_t b = crowd.start[j], e = crowd.start[j + 1];
      const auto span = [&](const std::vector<double>& v) {
        return std::span<const double>(v.data() + b, e - b);
      };
      MappedAp& a = map->aps[j];
      if (config_.nlos) {
        NlosFitOptions o = config_.nlos_fit;
        o.ap = options;
        const NlosApFit fit =
            FitApNlos(span(crowd.x_m), span(crowd.y_m), span(t_corrected), span(crowd.rssi_dbm), o,
                      &ws, walk_w.empty() ? std::span<const double>() : span(walk_w));
        a.x_m = fit.x_m;
        a.y_m = fit.y_m;
        a.offset_ns = fit.offset_ns;
        a.covariance.assign(3 * 3, 0.0);  // the (x, y, c) block of the 6x6 covariance
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) a.covariance[r * 3 + c] = fit.covariance[r * kNlosApParams + c];
        }
        a.samples = fit.samples;
        a.status = fit.status;
        a.model.slope_ns_per_m = fit.slope_ns_per_m;
        a.model.noise_sigma_ns = fit.sigma_ns;
        a.model.excess_mean_ns = fit.excess_mean_ns;
        if (fit.status != FitStatus::kConverged) {  // failed fits: zero values (as FitApLocation)
          a.x_m = a.y_m = a.offset_ns = 0.0;
          std::fill(a.covariance.begin(), a.covariance.end(), 0.0);
        }
        continue;
      }
      const ApFit fit = FitApLocation(span(crowd.x_m), span(crowd.y_m), span(t_corrected),
                                      span(crowd.rssi_dbm), options, &ws);
      a.x_m = fit.x_m;
      a.y_m = fit.y_m;
      a.offset_ns = fit.offset_ns;
      a.covariance.assign(fit.covariance.begin(), fit.covariance.end());
      a.samples = fit.samples;
      a.status = fit.status;
      a.model.slope_ns_per_m = kTwoOverC_ns_per_m;
    }
  }
}

Result<ApMap> RangingMapBuilder::Build(const Observations& obs, const ApTruthView* oracle) const {
  if (Status s = ValidateCrowd(obs); !s.ok()) return s.error();
  // The test part is the locator's, but malformed input is reported before any
  // fit, as one estimator would.
  if (Status s = ValidateTestReadings(obs); !s.ok()) return s.error();
  const size_t m = obs.aps.size();
  const std::string& label = config_.label;
  if (IsOracle(config_.mode)) {
    if (oracle == nullptr) {
      return MakeError(label + " needs the AP truth (ApTruthView), got none");
    }
    if (oracle->x_m.size() != m || oracle->y_m.size() != m || oracle->offset_ns.size() != m) {
      return MakeError(label + ": ApTruthView has " + std::to_string(oracle->x_m.size()) +
                       " APs, the directory " + std::to_string(m));
    }
  }
  const bool walk_weights = config_.nlos && config_.walk_weight_power > 0.0;
  Result<ApMap> map =
      Fit(GatherCrowdSamples(obs), oracle, walk_weights ? CrowdWalks(obs) : std::vector<int32_t>{});
  if (config_.floors && map.ok() && obs.floors.count() > 1) {  // floor_fit.h, step 2
    if (Status s = RefineMapFloors(obs, CrowdFloors(obs), FloorOptions(obs.world.bounds), &map.value());
        !s.ok()) {
      return s.error();
    }
    map->provenance.data += ", " + std::to_string(obs.floors.count()) + " floors";
  }
  return map;
}

// The map store's refit (CrowdSamples from its reservoirs): the same steps as
// Build, the 3-D refinement on the samples' own floors (floor_fit.h step 2).
// A builder without floor support refuses samples of several floors rather
// than answer in 2-D.
Result<ApMap> RangingMapBuilder::BuildFromCrowd(const CrowdSamples& crowd) const {
  if (IsOracle(config_.mode)) return MapBuilder::BuildFromCrowd(crowd);
  const size_t floors = crowd.floor_base_z_m.size();
  if (floors > 1 && !config_.floors) {
    return MakeError("map builder \"" + config_.label + "\" does not support several floors (the samples are on " +
                     std::to_string(floors) + " floors)");
  }
  Result<ApMap> map = Fit(crowd, nullptr);
  if (floors > 1 && map.ok()) {
    if (Status s = RefineMapFloors(crowd, FloorOptions(crowd.bounds), &map.value()); !s.ok()) {
      return s.error();
    }
    map->provenance.data += ", " + std::to_string(floors) + " floors";
  }
  return map;
}

FloorFitOptions RangingMapBuilder::FloorOptions(const Rect& outline) const {
  FloorFitOptions o;
  o.bounds = outline.Expanded(config_.margin_m);
  o.offset_min_ns = config_.ap.offset_min_ns;
  o.offset_max_ns = config_.ap.offset_max_ns;
  o.slope_min_ns_per_m = config_.slope_min_ns_per_m;
  o.slope_max_ns_per_m = config_.slope_max_ns_per_m;
  o.max_iterations = config_.ap.max_iterations;
  o.min_samples = config_.ap.min_samples;
  return o;
}

Result<ApMap> RangingMapBuilder::Fit(const CrowdSamples& crowd, const ApTruthView* oracle,
                                     const std::vector<int32_t>& walks) const {
  const MapMode mode = config_.mode;
  const size_t m = crowd.bssid.size();
  const size_t devices = crowd.device_names.size();
  if (IsOracle(mode) && !oracle->device_offset_ns.empty() &&
      oracle->device_offset_ns.size() < devices) {
    return MakeError(config_.label + ": ApTruthView has offsets for " +
                     std::to_string(oracle->device_offset_ns.size()) + " devices, need " +
                     std::to_string(devices));
  }

  ApMap map;
  map.model = model();
  map.bounds = crowd.bounds;
  map.estimated = !IsOracle(mode);
  map.provenance.builder = config_.builder;
  map.provenance.params = config_.params;
  for (size_t j = 0; j < m; ++j) {
    map.aps.push_back(EmptyMappedAp(map.model, crowd.bssid[j], static_cast<int32_t>(j)));
  }
  std::vector<double> offset_ns(devices, 0.0);
  std::vector<uint8_t> known(devices, 0);
  int32_t ref = -1;
  int crowd_devices = 0;
  for (const int32_t d : crowd.device) {
    if (known[d] == 0) ++crowd_devices;
    known[d] = 1;
    ref = ref < 0 ? d : std::min(ref, d);
  }
  if (ref < 0) ref = 0;
  if (IsOracle(mode)) {
    std::fill(known.begin(), known.end(), 1);
    for (size_t d = 0; d < devices && d < oracle->device_offset_ns.size(); ++d) {
      // A non-finite given offset is unknown (its fixes: kUnknownDeviceOffset),
      // so no NaN reaches the fixes or the output.
      if (std::isfinite(oracle->device_offset_ns[d])) {
        offset_ns[d] = oracle->device_offset_ns[d];
      } else {
        known[d] = 0;
      }
    }
  } else if (!known.empty()) {
    known[ref] = 1;  // the reference is known by definition
  }
  std::vector<double> t_corrected(crowd.size());
  auto correct = [&] {
    for (size_t k = 0; k < crowd.size(); ++k) {
      t_corrected[k] = crowd.rtt_ns[k] - offset_ns[crowd.device[k]];
    }
  };
  correct();

  ApFitOptions ap_options = config_.ap;
  ap_options.bounds = crowd.bounds.Expanded(config_.margin_m);

  if (IsOracle(mode)) {
    for (size_t j = 0; j < m; ++j) {
      MappedAp& a = map.aps[j];
      a.x_m = oracle->x_m[j];
      a.y_m = oracle->y_m[j];
      a.offset_ns = oracle->offset_ns[j];
      a.model.slope_ns_per_m = kTwoOverC_ns_per_m;
      a.samples = static_cast<int32_t>(crowd.start[j + 1] - crowd.start[j]);
      const bool finite = std::isfinite(a.x_m) && std::isfinite(a.y_m) && std::isfinite(a.offset_ns);
      a.status = finite ? FitStatus::kConverged : FitStatus::kDegenerateGeometry;
      if (!finite) a.x_m = a.y_m = a.offset_ns = 0.0;
    }
  } else {
    // The walk weights depend on the crowd alone: once for every refit below.
    const std::vector<double> walk_w =
        config_.nlos ? CrowdWalkWeights(crowd, walks) : std::vector<double>{};
    FitMap(crowd, walk_w, t_corrected, ap_options, &map);
    if (crowd_devices > 1) {
      // Alternate map fit and device-offset update (see the file comment).
      std::vector<std::vector<double>> residuals(devices);
      for (int round = 0; round < config_.device_iterations; ++round) {
        for (auto& r : residuals) r.clear();
        for (size_t j = 0; j < m; ++j) {
          const MappedAp& a = map.aps[j];
          if (a.status != FitStatus::kConverged) continue;
          for (size_t k = crowd.start[j]; k < crowd.start[j + 1]; ++k) {
            const double d = PlanarDistanceM(crowd.x_m[k], crowd.y_m[k], a.x_m, a.y_m);
            const double slope = config_.nlos ? a.model.slope_ns_per_m : ap_options.slope_ns_per_m;
            const double r = t_corrected[k] - PredictRttNs(d, a.offset_ns, slope);
            if (std::isfinite(r)) residuals[crowd.device[k]].push_back(r);
          }
        }
        if (residuals[ref].empty()) break;
        const double ref_median = Median(residuals[ref]);
        double change = 0.0;
        for (size_t d = 0; d < devices; ++d) {
          if (static_cast<int32_t>(d) == ref || residuals[d].empty()) continue;
          const double step = Median(residuals[d]) - ref_median;
          offset_ns[d] += step;
          change = std::max(change, std::abs(step));
        }
        if (change < 1e-6) break;
        correct();
        FitMap(crowd, walk_w, t_corrected, ap_options, &map);
      }
    }
  }

  // Eq. 7: per-AP slope with (x, y, c) fixed (peeploc_nlos fitted it jointly).
  if (FitsSlope(mode) && !config_.nlos) {
    for (size_t j = 0; j < m; ++j) {
      MappedAp& a = map.aps[j];
      if (a.status != FitStatus::kConverged) continue;
      const size_t b = crowd.start[j], e = crowd.start[j + 1];
      a.model.slope_ns_per_m = FitApSlope(
          std::span<const double>(crowd.x_m.data() + b, e - b),
          std::span<const double>(crowd.y_m.data() + b, e - b),
          std::span<const double>(t_corrected.data() + b, e - b), a.x_m, a.y_m, a.offset_ns,
          config_.slope_min_ns_per_m, config_.slope_max_ns_per_m);
    }
  }
  for (size_t d = 0; d < devices; ++d) {
    map.devices.push_back(DeviceOffsetEstimate{crowd.device_names[d], offset_ns[d], known[d] != 0});
  }
  map.provenance.data = std::to_string(crowd_devices) + " crowd device(s)";
  return map;
}

struct RangingLocatorConfig {
  std::string label;
  bool use_slope = true;  // false: alpha_j = 2/c (naive)
  double margin_m = 0.0;
  ClientFitOptions client;
  bool aggregate_median = true;
  // peeploc_nlos: maximum likelihood over every reading (FitClientNlos), no aggregation.
  bool nlos = false;
  // peeploc: on multi-floor data the floor-deciding fix (floor_fit.h).
  bool floors = false;
  // floor_prior=none: the floor from the ranging likelihood alone (issue 19's
  // barometer-free ablation); the default keeps the barometer prior.
  bool floor_baro_prior = true;
};

// Eq. 8 per test point: a point's readings of one AP are aggregated, corrected
// by its device's offset and fitted against the map's (a_j, c_j, alpha_j).
class RangingLocator final : public Locator {
 public:
  explicit RangingLocator(RangingLocatorConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.label; }
  RangingModelKind required_model() const override {
    return config_.use_slope ? RangingModelKind::kRttPerApSlope : RangingModelKind::kRttFixedSlope;
  }
  Result<std::vector<ClientFix>> Locate(const ApMap& map, const Observations& obs) const override;

 private:
  RangingLocatorConfig config_;
};

// One test point of peeploc_nlos: every reading of a converged AP against the
// AP's (c_j, alpha_j, sigma_j, mu_j). A map without fitted noise (another
// builder's) gives sigma_j = 1 ns, mu_j = 0: least squares over the readings.
void LocateNlos(const std::vector<std::pair<int32_t, double>>& local,
                const std::vector<const MappedAp*>& aligned, double delta_ns, bool device_known,
                const ClientFitOptions& options, std::vector<NlosReading>* readings,
                ClientFix* fix) {
  readings->clear();
  int32_t distinct = 0;
  for (size_t k = 0; k < local.size(); ++k) {
    const MappedAp& a = *aligned[local[k].first];
    if (k == 0 || local[k].first != local[k - 1].first) ++distinct;
    const bool fitted = a.model.noise_sigma_ns > 0.0;
    readings->push_back(NlosReading{local[k].first, a.x_m, a.y_m, a.offset_ns,
                                    a.model.slope_ns_per_m, fitted ? a.model.noise_sigma_ns : 1.0,
                                    fitted ? a.model.excess_mean_ns : 0.0,
                                    local[k].second - delta_ns});
  }
  fix->aps_used = distinct;
  if (!device_known) {
    fix->status = FitStatus::kUnknownDeviceOffset;
    return;
  }
  const NlosClientFit pos = FitClientNlos(*readings, options);
  fix->x_m = pos.x_m;
  fix->y_m = pos.y_m;
  fix->status = pos.status;
  if (pos.status == FitStatus::kConverged) fix->covariance = pos.covariance;
}

// sigma^2 (J^T J)^-1 of the fix with sigma^2 = RSS / (n - 2); zero when n <= 2
// or J^T J is singular.
std::array<double, 4> FixCovariance(const std::vector<ClientAp>& heard, double x_m, double y_m) {
  std::array<double, 4> cov{};
  if (heard.size() <= 2) return cov;
  double a = 0, b = 0, c = 0, rss = 0;
  for (const ClientAp& ap : heard) {
    double r = 0.0, j[2] = {0.0, 0.0};
    ClientResidualAndJacobian(ap, x_m, y_m, &r, j);
    a += j[0] * j[0];
    b += j[0] * j[1];
    c += j[1] * j[1];
    rss += r * r;
  }
  const double det = a * c - b * b;
  if (!(det > 0.0) || !std::isfinite(det)) return cov;
  const double s2 = rss / static_cast<double>(heard.size() - 2);
  cov = {s2 * c / det, -s2 * b / det, -s2 * b / det, s2 * a / det};
  return cov;
}

Result<std::vector<ClientFix>> RangingLocator::Locate(const ApMap& map,
                                                      const Observations& obs) const {
  if (Status s = ValidateTestReadings(obs); !s.ok()) return s.error();
  if (config_.floors && obs.floors.count() > 1) {  // floor_fit.h, step 3
    FloorLocateOptions o;
    o.bounds = map.bounds.Expanded(config_.margin_m);
    o.max_iterations = config_.client.max_iterations;
    o.aggregate_median = config_.aggregate_median;
    o.use_baro_prior = config_.floor_baro_prior;
    return LocateFloors(map, obs, o);
  }
  const std::vector<const MappedAp*> aligned = AlignMap(map, obs.aps);
  const AlignedDeviceOffsets devices = AlignDevices(map, obs);
  // Readings grouped by point (CSR).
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
  client_options.bounds = map.bounds.Expanded(config_.margin_m);
  std::vector<ClientFix> fixes(points);
  const int64_t points_i = static_cast<int64_t>(points);
  const bool parallel = points > 1 && test.point.size() >= kParallelMinSamples;
#pragma omp parallel if (parallel)
  {
    std::vector<std::pair<int32_t, double>> local;
    std::vector<double> values;
    std::vector<ClientAp> heard;
    std::vector<NlosReading> nlos;
#pragma omp for schedule(static)
    for (int64_t p = 0; p < points_i; ++p) {
      ClientFix& fix = fixes[p];
      fix = ClientFix{};
      fix.point = static_cast<int32_t>(p);
      local.clear();
      for (size_t k = pstart[p]; k < pstart[p + 1]; ++k) {
        const auto& r = readings[k];
        const MappedAp* a = aligned[r.first];
        if (std::isfinite(r.second) && a != nullptr && a->status == FitStatus::kConverged) {
          local.push_back(r);
        }
      }
      std::sort(local.begin(), local.end());
      heard.clear();
      const int32_t device = obs.test_points.device[p];
      const double delta = devices.offset_ns[device];
      if (config_.nlos) {
        LocateNlos(local, aligned, delta, devices.known[device] != 0, client_options, &nlos, &fix);
        continue;
      }
      for (size_t k = 0; k < local.size();) {
        size_t e = k;
        values.clear();
        while (e < local.size() && local[e].first == local[k].first) values.push_back(local[e++].second);
        const double value = AggregateReadings(values, config_.aggregate_median);
        const MappedAp& a = *aligned[local[k].first];
        const double slope = config_.use_slope ? a.model.slope_ns_per_m : kTwoOverC_ns_per_m;
        heard.push_back(ClientAp{a.x_m, a.y_m, a.offset_ns, slope, value - delta});
        k = e;
      }
      fix.aps_used = static_cast<int32_t>(heard.size());
      if (devices.known[device] == 0) {
        fix.status = FitStatus::kUnknownDeviceOffset;
        continue;
      }
      const ClientPosition pos = FitClientPosition(heard, client_options);
      fix.x_m = pos.x_m;
      fix.y_m = pos.y_m;
      fix.status = pos.status;
      if (pos.status == FitStatus::kConverged) fix.covariance = FixCovariance(heard, pos.x_m, pos.y_m);
    }
  }
  return fixes;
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

// The locator's parameters. margin_m and max_iterations are the builder's too
// (one box and one iteration limit for the AP and the client fits).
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

std::vector<ParamSpec> SharedSpecs() {
  const std::vector<ParamSpec> c = ClientSpecs();
  return {c[0], c[4]};  // margin_m, max_iterations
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

// peeploc_nlos's own parameters (docs/estimators.md, "peeploc_nlos").
std::vector<ParamSpec> NlosSpecs() {
  return {
      Choice("excess", {"exponential", "none"}, "exponential",
             "NLOS excess model: exponential (t = c + alpha d + N(0, sigma^2) + Exp(mu), the "
             "EMG likelihood) or none (4-parameter least squares of (x, y, c, alpha), ablation)"),
      Num("sigma_floor_ns", "ns", 1.0, 1e-3, 1e4,
          "lower bound of the per-AP timing noise sigma_j (the likelihood is unbounded as "
          "sigma -> 0; the sniffer's quantisation alone is 1.2 ns)"),
      Num("excess_mean_max_ns", "ns", 500.0, 1.0, 1e6,
          "upper bound of the per-AP mean NLOS excess mu_j (lower bound 0.1 ns)"),
      Num("walk_weight_power", "", 0.0, 0.0, 1.0,
          "a crowd reading weighs n^-p in its AP's likelihood, n the AP's readings from its "
          "walk (which share one position error): 0 every reading alike, 1 every walk alike"),
  };
}

// MapSpecs without the loss (peeploc_nlos's loss is its likelihood).
std::vector<ParamSpec> NlosMapSpecs() {
  std::vector<ParamSpec> out;
  for (ParamSpec& s : MapSpecs()) {
    if (s.name != "loss" && s.name != "loss_scale_ns") out.push_back(std::move(s));
  }
  return out;
}

Result<std::unique_ptr<MapBuilder>> MakeRangingBuilder(MapMode mode, std::string builder,
                                                       const ParamValues& v, bool nlos = false) {
  RangingMapConfig c;
  c.mode = mode;
  c.nlos = nlos;
  c.label = v.estimator.empty() ? builder : v.estimator;
  c.builder = std::move(builder);
  c.params = v.AsStrings();
  if (!IsOracle(mode)) {
    c.margin_m = v.Number("margin_m");
    c.ap.max_iterations = v.Int("max_iterations");
    c.ap.offset_min_ns = v.Number("offset_min_ns");
    c.ap.offset_max_ns = v.Number("offset_max_ns");
    if (c.ap.offset_min_ns > c.ap.offset_max_ns) {
      return MakeError(c.label + ": offset_min_ns must be <= offset_max_ns");
    }
    c.ap.grid_cell_m = v.Number("grid_cell_m");
    c.ap.max_grid_cells = v.Int("max_grid_cells");
    c.ap.grid_samples = v.Int("grid_samples");
    c.ap.starts = v.Int("starts");
    if (nlos) {
      c.nlos_fit.excess =
          v.Choice("excess") == "none" ? ExcessModel::kNone : ExcessModel::kExponential;
      c.nlos_fit.sigma_floor_ns = v.Number("sigma_floor_ns");
      c.nlos_fit.excess_mean_max_ns = v.Number("excess_mean_max_ns");
      c.walk_weight_power = v.Number("walk_weight_power");
    } else {
      const std::string& loss = v.Choice("loss");
      c.ap.loss =
          loss == "huber" ? Loss::kHuber : loss == "cauchy" ? Loss::kCauchy : Loss::kSquared;
      c.ap.loss_scale_ns = v.Number("loss_scale_ns");
    }
    c.ap.min_samples = v.Int("min_samples");
    c.ap.min_spread_m = v.Number("min_spread_m");
    c.device_iterations = v.Int("device_iterations");
  }
  c.floors = mode == MapMode::kFitted && !nlos && c.builder == "peeploc";
  if (FitsSlope(mode)) {
    c.slope_min_ns_per_m = v.Number("slope_min_ns_per_m");
    c.slope_max_ns_per_m = v.Number("slope_max_ns_per_m");
    if (c.slope_min_ns_per_m > c.slope_max_ns_per_m) {
      return MakeError(c.label + ": slope_min_ns_per_m must be <= slope_max_ns_per_m");
    }
    c.nlos_fit.slope_min_ns_per_m = c.slope_min_ns_per_m;
    c.nlos_fit.slope_max_ns_per_m = c.slope_max_ns_per_m;
  }
  return std::unique_ptr<MapBuilder>(std::make_unique<RangingMapBuilder>(std::move(c)));
}

Result<std::unique_ptr<Locator>> MakeRangingLocator(bool use_slope, const std::string& name,
                                                    const ParamValues& v, bool nlos = false) {
  RangingLocatorConfig c;
  c.label = v.estimator.empty() ? name : v.estimator;
  c.use_slope = use_slope;
  c.nlos = nlos;
  c.margin_m = v.Number("margin_m");
  if (!nlos) c.aggregate_median = v.Choice("aggregate") == "median";
  c.client.grid_cells = v.Int("client_grid_cells");
  c.client.starts = v.Int("client_starts");
  c.client.max_iterations = v.Int("max_iterations");
  c.floors = use_slope && !nlos && name == "peeploc";
  if (c.floors) c.floor_baro_prior = v.Choice("floor_prior") == "barometer";
  return std::unique_ptr<Locator>(std::make_unique<RangingLocator>(std::move(c)));
}

template <typename... Lists>
std::vector<ParamSpec> Concat(Lists... lists) {
  std::vector<ParamSpec> out;
  (out.insert(out.end(), lists.begin(), lists.end()), ...);
  return out;
}

void CheckOk(const Status& s) { PEEPLOC_CHECK(s.ok(), s.ok() ? "" : s.error().message); }

void RegisterBuilder(Registry& registry, const std::string& name, std::string help,
                     std::vector<ParamSpec> specs, DataNeeds needs, MapMode mode) {
  const RangingModelKind model =
      FitsSlope(mode) ? RangingModelKind::kRttPerApSlope : RangingModelKind::kRttFixedSlope;
  CheckOk(registry.RegisterBuilder(
      name, std::move(help), std::move(specs), needs, model,
      [mode, name](const ParamValues& v) { return MakeRangingBuilder(mode, name, v); }));
}

void RegisterLocator(Registry& registry, const std::string& name, std::string help,
                     bool use_slope) {
  std::vector<ParamSpec> specs = ClientSpecs();
  // Only peeploc's locator decides floors (floor_fit.h, step 3).
  if (name == "peeploc") {
    specs.push_back(Choice("floor_prior", {"barometer", "none"}, "barometer",
                           "multi-floor data: the floor from ranging plus the barometer prior, "
                           "or from ranging alone (none)"));
  }
  CheckOk(registry.RegisterLocator(
      name, std::move(help), std::move(specs), kNeedTestRtt,
      use_slope ? RangingModelKind::kRttPerApSlope : RangingModelKind::kRttFixedSlope,
      [use_slope, name](const ParamValues& v) { return MakeRangingLocator(use_slope, name, v); }));
}

}  // namespace

void RegisterBuiltinEstimators(Registry& registry) {
  RegisterBuilder(registry, "peeploc",
                  "AP map by bounded least squares (Eq. 6), per-AP slope (Eq. 7), device offsets",
                  Concat(MapSpecs(), SlopeSpecs(), SharedSpecs()), kNeedCrowdRtt, MapMode::kFitted);
  RegisterBuilder(registry, "oracle_slope",
                  "true AP positions and offsets, per-AP slope fitted on the crowd (Eq. 7)",
                  SlopeSpecs(), kNeedApTruth | kNeedCrowdRtt, MapMode::kOracleSlope);
  RegisterBuilder(registry, "oracle_naive", "true AP positions and offsets, slope 2/c", {},
                  kNeedApTruth | kNeedCrowdRtt, MapMode::kOracleNaive);
  RegisterLocator(registry, "peeploc", "client fit (Eq. 8) with each AP's slope alpha_j", true);
  RegisterLocator(registry, "naive", "client fit (Eq. 8) with the fixed slope 2/c", false);
  CheckOk(registry.RegisterBuilder(
      "peeploc_nlos",
      "AP map by maximum likelihood of t = c + alpha d + N(0, sigma^2) + Exp(mu) per AP "
      "(x, y, c, alpha, sigma, mu jointly; one-sided NLOS excess), device offsets",
      Concat(NlosMapSpecs(), SlopeSpecs(), NlosSpecs(), SharedSpecs()), kNeedCrowdRtt,
      RangingModelKind::kRttPerApSlope, [](const ParamValues& v) {
        return MakeRangingBuilder(MapMode::kFitted, "peeploc_nlos", v, true);
      }));
  {
    std::vector<ParamSpec> specs = ClientSpecs();
    specs.erase(specs.begin() + 1);  // no aggregate: every reading enters the likelihood
    CheckOk(registry.RegisterLocator(
        "peeploc_nlos",
        "client fix by maximum likelihood over every reading with each AP's fitted "
        "(c, alpha, sigma, mu)",
        std::move(specs), kNeedTestRtt, RangingModelKind::kRttPerApSlope,
        [](const ParamValues& v) { return MakeRangingLocator(true, "peeploc_nlos", v, true); }));
  }
  CheckOk(registry.RegisterPair("peeploc_nlos",
                                "NLOS-aware PeepLoc: one-sided (exponential) excess likelihood "
                                "for the AP map and the client fix (issue 15)",
                                "peeploc_nlos", "peeploc_nlos"));
  // peeploc_joint (joint_refine.h): peeploc_nlos's map refined together with the walks.
  CheckOk(registry.RegisterBuilder(
      "peeploc_joint",
      "peeploc_nlos's map refined jointly with every crowd walk's hand-off offset, heading, "
      "PDR scale and drift (Ceres bundle adjustment, EMG likelihood)",
      Concat(NlosMapSpecs(), SlopeSpecs(), NlosSpecs(), SharedSpecs(), JointRefineSpecs()),
      kNeedCrowdRtt, RangingModelKind::kRttPerApSlope,
      [](const ParamValues& v) -> Result<std::unique_ptr<MapBuilder>> {
        Result<std::unique_ptr<MapBuilder>> init =
            MakeRangingBuilder(MapMode::kFitted, "peeploc_nlos", v, true);
        if (!init.ok()) return init.error();
        return MakeJointBuilder(std::move(init.value()), v);
      }));
  CheckOk(registry.RegisterPair("peeploc_joint",
                                "joint refinement of the AP map and the crowd's walks (issue 16) "
                                "with peeploc_nlos's client fix",
                                "peeploc_joint", "peeploc_nlos"));
  CheckOk(registry.RegisterPair("peeploc",
                                "PeepLoc: AP map by bounded least squares (Eq. 6), per-AP slope "
                                "(Eq. 7), client fit (Eq. 8)",
                                "peeploc", "peeploc"));
  // Multi-floor data (floor_fit.h): the peeploc builder and locator.
  CheckOk(registry.DeclareSupportsFloors("peeploc"));
  CheckOk(registry.RegisterPair("naive",
                                "PeepLoc's AP map (Eq. 6) with the fixed slope 2/c for the client "
                                "fit (ablation, paper Fig. 9c)",
                                "peeploc", "naive"));
  CheckOk(registry.RegisterPair("oracle_naive",
                                "true AP positions and offsets, slope 2/c (upper bound)",
                                "oracle_naive", "naive"));
  CheckOk(registry.RegisterPair("oracle_slope",
                                "true AP positions and offsets, per-AP slope fitted on the crowd "
                                "(Eq. 7; upper bound, Horn's assumption)",
                                "oracle_slope", "peeploc"));
  RegisterBuiltinTrackers(registry);
}

}  // namespace peeploc::est
