// Trackers (tracker.h, track_ekf.h; docs/tracking.md): the shared table and
// epoch helpers, the `ekf` tracker and the `static` sliding-window baseline.
#include "peeploc/estimators/track_ekf.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"
#include "peeploc/estimators/tracker.h"
#include "track_common.h"

namespace peeploc::est {

// ---- shared -------------------------------------------------------------------

Tracker::~Tracker() = default;

void TrackTable::Push(int32_t w, int64_t t_ns, double x, double y, double cxx, double cxy,
                      double cyy, int32_t n_aps, FitStatus s) {
  const bool ok = s == FitStatus::kConverged && std::isfinite(x) && std::isfinite(y);
  walk.push_back(w);
  time_ns.push_back(t_ns);
  x_m.push_back(ok ? x : 0.0);
  y_m.push_back(ok ? y : 0.0);
  const bool cov_ok = ok && std::isfinite(cxx) && std::isfinite(cxy) && std::isfinite(cyy);
  cov_xx_m2.push_back(cov_ok ? cxx : 0.0);
  cov_xy_m2.push_back(cov_ok ? cxy : 0.0);
  cov_yy_m2.push_back(cov_ok ? cyy : 0.0);
  aps.push_back(n_aps);
  status.push_back(static_cast<uint8_t>(ok ? s : (s == FitStatus::kConverged
                                                      ? FitStatus::kNoConvergence
                                                      : s)));
}

std::vector<int64_t> TrackEpochs(const TrackWalkTable& walks, size_t w) {
  std::vector<int64_t> out;
  for (int64_t t = walks.start_ns[w] + kTrackEpochNs; t <= walks.end_ns[w]; t += kTrackEpochNs) {
    out.push_back(t);
  }
  return out;
}

Status ValidateTracking(const Observations& obs) {
  const TrackWalkTable& w = obs.track_walks;
  const size_t n = w.size();
  if (w.start_ns.size() != n || w.end_ns.size() != n || w.start_known.size() != n) {
    return MakeError("tracking walks: columns of unequal length");
  }
  const TrajectoryTable& p = obs.track_pdr;
  if (p.time_ns.size() != p.size() || p.est_x_m.size() != p.size() || p.est_y_m.size() != p.size()) {
    return MakeError("tracking PDR: columns of unequal length");
  }
  const TestReadingTable& r = obs.track;
  if (r.time_ns.size() != r.size() || r.ap.size() != r.size() || r.rtt_ns.size() != r.size()) {
    return MakeError("tracking readings: columns of unequal length");
  }
  for (int32_t d : w.device) {
    if (d < 0) return MakeError("tracking walks: negative device index");
  }
  for (int32_t k : p.walk) {
    if (k < 0 || static_cast<size_t>(k) >= n) return MakeError("tracking PDR: walk index out of range");
  }
  for (size_t i = 0; i < r.size(); ++i) {
    if (r.point[i] < 0 || static_cast<size_t>(r.point[i]) >= n) {
      return MakeError("tracking readings: walk index out of range");
    }
    if (r.ap[i] < 0 || static_cast<size_t>(r.ap[i]) >= obs.aps.size()) {
      return MakeError("tracking readings: AP index out of range");
    }
  }
  return Status::Ok();
}

// ---- the filter -------------------------------------------------------------

void RangingEkf::Init(double x_m, double y_m, double sigma_m, double sigma_v_mps) {
  s_ << x_m, y_m, 0.0, 0.0;
  p_.setZero();
  p_(0, 0) = p_(1, 1) = sigma_m * sigma_m;
  p_(2, 2) = p_(3, 3) = sigma_v_mps * sigma_v_mps;
  initialized_ = true;
}

void RangingEkf::SetPdrBiasPrior(double heading_sigma_rad, double scale_sigma) {
  s_(2) = s_(3) = 0.0;
  p_.row(2).setZero();
  p_.row(3).setZero();
  p_.col(2).setZero();
  p_.col(3).setZero();
  p_(2, 2) = heading_sigma_rad * heading_sigma_rad;
  p_(3, 3) = scale_sigma * scale_sigma;
}

void RangingEkf::PredictPdr(double dx_m, double dy_m) {
  // u' = (1 + s) R(b) u: the PDR step corrected by the estimated heading bias
  // b = s_(2) and step-scale error s = s_(3) (mobility.h's PDR error model).
  const double c = std::cos(s_(2)), sn = std::sin(s_(2)), f = 1.0 + s_(3);
  const double rx = c * dx_m - sn * dy_m, ry = sn * dx_m + c * dy_m;
  Eigen::Matrix4d jf = Eigen::Matrix4d::Identity();
  jf(0, 2) = -f * ry;
  jf(1, 2) = f * rx;
  jf(0, 3) = rx;
  jf(1, 3) = ry;
  s_(0) += f * rx;
  s_(1) += f * ry;
  const double step = std::hypot(dx_m, dy_m);
  const double sigma = options_.pdr_sigma_frac * step + options_.pdr_sigma_floor_m;
  p_ = jf * p_ * jf.transpose();
  p_(0, 0) += sigma * sigma;
  p_(1, 1) += sigma * sigma;
  // The biases drift slowly (heading random walk, mobility.h): per metre walked.
  if (p_(2, 2) > 0.0) p_(2, 2) += options_.bias_walk_rad2_per_m * step;
  if (p_(3, 3) > 0.0) p_(3, 3) += options_.scale_walk_per_m * step;
}

void RangingEkf::PredictCv(double dt_s) {
  if (!(dt_s > 0.0)) return;
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = dt_s;
  const double q = options_.accel_sigma_mps2 * options_.accel_sigma_mps2;
  Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
  qm(0, 0) = qm(1, 1) = q * dt_s * dt_s * dt_s / 3.0;
  qm(0, 2) = qm(2, 0) = qm(1, 3) = qm(3, 1) = q * dt_s * dt_s / 2.0;
  qm(2, 2) = qm(3, 3) = q * dt_s;
  s_ = f * s_;
  p_ = f * p_ * f.transpose() + qm;
}

bool RangingEkf::Update(const ClientAp& ap, double r_ns2) {
  double nu = 0.0, j[2] = {0.0, 0.0};
  // The locator's residual z - h(s) and the Jacobian dh/d(x, y) of its model.
  ClientResidualAndJacobian(ap, s_(0), s_(1), &nu, j);
  const Eigen::Vector4d h(j[0], j[1], 0.0, 0.0);
  const Eigen::Vector4d ph = p_ * h;
  const double hph = h.dot(ph);
  double r = r_ns2;
  const double z = nu / std::sqrt(hph + r);
  if (options_.nlos == NlosHandling::kGate && z * z > options_.gate_chi2) return false;
  // one_sided: NLOS only lengthens a path (docs/nlos-model.md), so only
  // readings longer than predicted (z > 0) are down-weighted.
  const bool robust = options_.nlos == NlosHandling::kHuber ||
                      (options_.nlos == NlosHandling::kOneSided && z > 0.0);
  if (robust && std::fabs(z) > options_.huber_k) {
    // Huber weight w = k / |z| as an inflated variance (hph + r) / w.
    r = (hph + r) * std::fabs(z) / options_.huber_k - hph;
  }
  const double s = hph + r;
  if (!(s > 0.0) || !std::isfinite(s)) return false;
  const Eigen::Vector4d k = ph / s;
  s_ += k * nu;
  // Joseph form: stays symmetric and positive semi-definite.
  const Eigen::Matrix4d a = Eigen::Matrix4d::Identity() - k * h.transpose();
  p_ = a * p_ * a.transpose() + (r * k) * k.transpose();
  return true;
}

namespace {

using track_detail::PdrPath;
using track_detail::RowsByWalk;  // the static baseline's windows

// ---- the ekf tracker ------------------------------------------------------------

struct EkfTrackerConfig {
  EkfOptions filter;
  TrackerCommon common;
};

class EkfTracker final : public Tracker {
 public:
  explicit EkfTracker(EkfTrackerConfig config) : config_(config) {}
  std::string_view name() const override { return "ekf"; }
  RangingModelKind required_model() const override { return RangingModelKind::kRttFixedSlope; }
  Result<TrackTable> Track(const ApMap& map, const Observations& obs) const override;
  std::string note(const Observations& obs) const override {
    return obs.track_pdr.size() == 0 ? "ekf: constant-velocity model (no PDR)" : "";
  }

 private:
  EkfTrackerConfig config_;
};

// Median (n odd) or mean of the middle two, like AggregateReadings.
Result<TrackTable> EkfTracker::Track(const ApMap& map, const Observations& obs) const {
  auto setup = PrepareTracking(map, obs, config_.common);
  if (!setup.ok()) return setup.error();
  const std::vector<const MappedAp*>& aligned = setup->aligned;
  const auto& readings = setup->readings;
  const ClientFitOptions& fit = setup->fit;
  const double median_var = setup->median_var_ns2;
  const size_t walks = obs.track_walks.size();
  const auto update_ns = static_cast<int64_t>(config_.common.update_s * 1e9);
  TrackTable out;
  std::map<int32_t, std::vector<double>> window;  // AP -> readings in the window
  std::vector<ClientAp> heard;
  for (size_t w = 0; w < walks; ++w) {
    const std::vector<int64_t> epochs = TrackEpochs(obs.track_walks, w);
    double delta_ns = 0.0;
    if (!setup->DeviceOffset(obs, w, &delta_ns)) {
      for (int64_t t : epochs) {
        out.Push(static_cast<int32_t>(w), t, 0, 0, 0, 0, 0, 0, FitStatus::kUnknownDeviceOffset);
      }
      continue;
    }
    const PdrPath pdr = setup->Pdr(obs, w);
    const bool has_pdr = pdr.t.size() >= 2;
    RangingEkf filter(config_.filter);
    const int64_t start = obs.track_walks.start_ns[w];
    if (has_pdr && obs.track_walks.start_known[w] != 0) {
      const Vec2 p0 = pdr.At(start);
      filter.Init(p0.x, p0.y, config_.common.prior_sigma_m, 0.0);
      filter.SetPdrBiasPrior(config_.common.heading_bias_sigma_rad, config_.common.step_scale_sigma);
    }
    int64_t t_filter = start;  // time the filter state refers to
    Vec2 pdr_at = pdr.At(start);
    auto predict_to = [&](int64_t t) {
      if (has_pdr) {
        const Vec2 p = pdr.At(t);
        if (filter.initialized()) filter.PredictPdr(p.x - pdr_at.x, p.y - pdr_at.y);
        pdr_at = p;
      } else if (filter.initialized()) {
        filter.PredictCv(static_cast<double>(t - t_filter) * 1e-9);
      }
      t_filter = t;
    };
    std::vector<uint8_t> used(obs.aps.size(), 0);
    int32_t used_count = 0;
    size_t next = 0;  // next reading of readings[w]
    const std::vector<size_t>& rows = readings[w];
    size_t e = 0;
    for (int64_t t_end = start + update_ns; e < epochs.size(); t_end += update_ns) {
      // One window [t_end - update, t_end): its readings per usable AP.
      window.clear();
      const size_t first = next;
      for (; next < rows.size() && obs.track.time_ns[rows[next]] < t_end; ++next) {
        const size_t i = rows[next];
        const MappedAp* a = aligned[static_cast<size_t>(obs.track.ap[i])];
        if (a == nullptr || a->status != FitStatus::kConverged || !std::isfinite(obs.track.rtt_ns[i])) continue;
        window[obs.track.ap[i]].push_back(obs.track.rtt_ns[i]);
      }
      // The window's updates at the time of its middle reading (the phone
      // walks on while the window fills: 0.2 m in 0.15 s).
      if (next > first) predict_to(obs.track.time_ns[rows[first + (next - first) / 2]]);
      heard.clear();
      std::vector<double> variances;
      for (auto& [ap, values] : window) {
        const MappedAp& a = *aligned[static_cast<size_t>(ap)];
        const size_t n = values.size();
        const double z = AggregateReadings(values, true);
        heard.push_back(ClientAp{a.x_m, a.y_m, a.offset_ns, a.model.slope_ns_per_m, z - delta_ns});
        variances.push_back(config_.common.range_sigma_ns * config_.common.range_sigma_ns +
                            median_var / static_cast<double>(n));
        if (used[static_cast<size_t>(ap)] == 0) {
          used[static_cast<size_t>(ap)] = 1;
          ++used_count;
        }
      }
      if (!filter.initialized() && heard.size() >= 3) {
        // Unknown start: the first window that the locator's fit (Eq. 8) can fix.
        const ClientPosition p0 = FitClientPosition(heard, fit);
        if (p0.status == FitStatus::kConverged) {
          filter.Init(p0.x_m, p0.y_m, config_.common.init_sigma_m, has_pdr ? 0.0 : 1.0);
          if (has_pdr) filter.SetPdrBiasPrior(config_.common.heading_bias_sigma_rad, config_.common.step_scale_sigma);
        }
      }
      if (filter.initialized()) {
        for (size_t k = 0; k < heard.size(); ++k) filter.Update(heard[k], variances[k]);
      }
      predict_to(t_end);
      while (e < epochs.size() && epochs[e] <= t_end) {
        if (filter.initialized()) {
          const Eigen::Vector4d& s = filter.state();
          const Eigen::Matrix4d& p = filter.covariance();
          out.Push(static_cast<int32_t>(w), epochs[e], s(0), s(1), p(0, 0), p(0, 1), p(1, 1),
                   used_count, FitStatus::kConverged);
        } else {
          out.Push(static_cast<int32_t>(w), epochs[e], 0, 0, 0, 0, 0, used_count,
                   FitStatus::kTooFewAps);
        }
        std::fill(used.begin(), used.end(), 0);
        used_count = 0;
        ++e;
      }
    }
  }
  return out;
}

// ---- the static baseline -------------------------------------------------------

// The map's locator on the readings of [t - window, t) at every epoch t: what
// the paper's client fix (Eq. 8) gives a walking phone without a motion model.
class StaticTracker final : public Tracker {
 public:
  StaticTracker(std::unique_ptr<Locator> slope, std::unique_ptr<Locator> naive, int64_t window_ns)
      : slope_(std::move(slope)), naive_(std::move(naive)), window_ns_(window_ns) {}
  std::string_view name() const override { return kStaticTrackerName; }
  RangingModelKind required_model() const override { return RangingModelKind::kRttFixedSlope; }
  Result<TrackTable> Track(const ApMap& map, const Observations& obs) const override {
    if (Status s = ValidateTracking(obs); !s.ok()) return s.error();
    const Locator& locator =
        slope_ != nullptr && ModelProvides(map.model, slope_->required_model()) ? *slope_ : *naive_;
    // The windows as test points of an Observations of their own.
    Observations windows;
    windows.world.bounds = obs.world.bounds;
    windows.aps = obs.aps;
    windows.device_names = obs.device_names;
    const size_t walks = obs.track_walks.size();
    const auto readings = RowsByWalk(obs.track.point, obs.track.time_ns, walks);
    std::vector<std::pair<int32_t, int64_t>> epoch_of;  // window -> (walk, epoch)
    for (size_t w = 0; w < walks; ++w) {
      const std::vector<size_t>& rows = readings[w];
      size_t first = 0;
      for (int64_t t : TrackEpochs(obs.track_walks, w)) {
        const auto point = static_cast<int32_t>(epoch_of.size());
        epoch_of.emplace_back(static_cast<int32_t>(w), t);
        windows.test_points.device.push_back(obs.track_walks.device[w]);
        while (first < rows.size() && obs.track.time_ns[rows[first]] < t - window_ns_) ++first;
        for (size_t k = first; k < rows.size() && obs.track.time_ns[rows[k]] < t; ++k) {
          const size_t i = rows[k];
          windows.test.point.push_back(point);
          windows.test.time_ns.push_back(obs.track.time_ns[i]);
          windows.test.ap.push_back(obs.track.ap[i]);
          windows.test.rtt_cycles.push_back(obs.track.rtt_cycles.empty() ? 0 : obs.track.rtt_cycles[i]);
          windows.test.rtt_ns.push_back(obs.track.rtt_ns[i]);
          windows.test.rssi_dbm.push_back(obs.track.rssi_dbm.empty() ? 0.0 : obs.track.rssi_dbm[i]);
        }
      }
    }
    auto fixes = locator.Locate(map, windows);
    if (!fixes.ok()) return fixes.error();
    TrackTable out;
    for (size_t k = 0; k < epoch_of.size(); ++k) {
      const ClientFix& f = fixes.value()[k];
      out.Push(epoch_of[k].first, epoch_of[k].second, f.x_m, f.y_m, f.covariance[0],
               f.covariance[1], f.covariance[3], f.aps_used, f.status);
    }
    return out;
  }

 private:
  std::unique_ptr<Locator> slope_, naive_;
  int64_t window_ns_;
};


}  // namespace

std::vector<ParamSpec> TrackerMotionSpecs() {
  return {ParamSpec{"update_s", "s",
                    "window whose readings of one AP are one update", 0.25, 0.01, 10, false, {}, ""},
          ParamSpec{"range_sigma_ns", "ns",
                    "per-update sigma floor: map error and NLOS bias, which is correlated over "
                    "updates, so each update weighs little (tuned on A_walkers, docs/tracking.md)", 60.0, 0.1, 1e4, false, {}, ""},
          ParamSpec{"reading_sigma_ns", "ns",
                    "one reading's timing noise (radio.noise.sigma_ns); median of n: x1.25/sqrt(n)", 20.0, 0.1, 1e4, false, {}, ""},
          ParamSpec{"pdr_sigma_frac", "",
                    "PDR displacement noise per axis, fraction", 0.02, 0.0, 10, false, {}, ""},
          ParamSpec{"pdr_sigma_floor_m", "m",
                    "PDR displacement noise floor per update", 0.02, 0.0, 10, false, {}, ""},
          ParamSpec{"accel_sigma_mps2", "m/s^2",
                    "white acceleration of the constant-velocity model (no PDR)", 0.5, 0.001, 100, false, {}, ""},
          ParamSpec{"prior_sigma_m", "m",
                    "prior sigma of a known (GPS) start", 3.0, 0.01, 1000, false, {}, ""},
          ParamSpec{"init_sigma_m", "m",
                    "sigma of a start from a window fix", 5.0, 0.01, 1000, false, {}, ""}};
}

std::vector<ParamSpec> TrackerStartSpecs() {
  return {ParamSpec{"margin_m", "m",
                    "outline margin of the initial window fix", 0.0, 0.0, 1000, false, {}, ""},
          ParamSpec{"heading_bias_sigma_deg", "deg",
                    "prior of the estimated PDR heading bias (pdr.heading_bias_sigma_deg); 0: none", 3.0, 0.0, 180, false, {}, ""},
          ParamSpec{"step_scale_sigma", "",
                    "prior of the estimated PDR step-scale error (pdr.step_scale_sigma); 0: none", 0.03, 0.0, 1, false, {}, ""}};
}

TrackerCommon ReadTrackerCommon(const ParamValues& v) {
  TrackerCommon c;
  c.update_s = v.Number("update_s");
  c.range_sigma_ns = v.Number("range_sigma_ns");
  c.reading_sigma_ns = v.Number("reading_sigma_ns");
  c.pdr_sigma_frac = v.Number("pdr_sigma_frac");
  c.pdr_sigma_floor_m = v.Number("pdr_sigma_floor_m");
  c.accel_sigma_mps2 = v.Number("accel_sigma_mps2");
  c.prior_sigma_m = v.Number("prior_sigma_m");
  c.init_sigma_m = v.Number("init_sigma_m");
  c.margin_m = v.Number("margin_m");
  c.heading_bias_sigma_rad = v.Number("heading_bias_sigma_deg") * std::numbers::pi / 180.0;
  c.step_scale_sigma = v.Number("step_scale_sigma");
  return c;
}

Result<TrackSetup> PrepareTracking(const ApMap& map, const Observations& obs, const TrackerCommon& common) {
  if (Status s = ValidateTracking(obs); !s.ok()) return s.error();
  TrackSetup t;
  t.aligned = AlignMap(map, obs.aps);
  t.devices = AlignDevices(map, obs);
  const size_t walks = obs.track_walks.size();
  t.readings = track_detail::RowsByWalk(obs.track.point, obs.track.time_ns, walks);
  t.pdr_rows = track_detail::RowsByWalk(obs.track_pdr.walk, obs.track_pdr.time_ns, walks);
  t.fit.bounds = map.bounds.Expanded(common.margin_m);
  t.median_var_ns2 = 1.2533 * 1.2533 * common.reading_sigma_ns * common.reading_sigma_ns;
  return t;
}

bool TrackSetup::DeviceOffset(const Observations& obs, size_t w, double* offset_ns) const {
  const auto device = static_cast<size_t>(obs.track_walks.device[w]);
  if (device >= devices.known.size() || devices.known[device] == 0) return false;
  *offset_ns = devices.offset_ns[device];
  return true;
}

track_detail::PdrPath TrackSetup::Pdr(const Observations& obs, size_t w) const {
  track_detail::PdrPath pdr;
  for (size_t i : pdr_rows[w]) {
    pdr.t.push_back(obs.track_pdr.time_ns[i]);
    pdr.x.push_back(obs.track_pdr.est_x_m[i]);
    pdr.y.push_back(obs.track_pdr.est_y_m[i]);
  }
  return pdr;
}

namespace {

// The ekf's rows: the shared ones around its NLOS handling.
std::vector<ParamSpec> EkfSpecs(const ParamSpec& nlos) {
  std::vector<ParamSpec> specs = TrackerMotionSpecs();
  specs.push_back(nlos);
  specs.push_back(ParamSpec{"huber_k", "",
                            "Huber threshold on the normalized innovation", 1.0, 0.1, 100, false, {}, ""});
  specs.push_back(ParamSpec{"gate_chi2", "",
                            "gate on the squared normalized innovation", 9.0, 0.1, 1e6, false, {}, ""});
  for (ParamSpec& p : TrackerStartSpecs()) specs.push_back(std::move(p));
  return specs;
}

}  // namespace

void RegisterBuiltinTrackers(Registry& registry) {
  ParamSpec nlos;
  nlos.name = "nlos";
  nlos.help =
      "NLOS readings: huber (heavy-tailed likelihood), one_sided (Huber on readings longer than "
      "predicted only), gate (drop beyond gate_chi2) or none";
  nlos.choices = {"huber", "one_sided", "gate", "none"};
  nlos.default_choice = "huber";
  Status s = registry.RegisterTracker(
      "ekf",
      "extended Kalman filter: PDR steps as motion (constant velocity without PDR), one update "
      "per AP and window with the map's Eq. 7 model, Huber or gated NLOS handling",
      EkfSpecs(nlos),
      RangingModelKind::kRttFixedSlope, [](const ParamValues& v) -> Result<std::unique_ptr<Tracker>> {
        EkfTrackerConfig c;
        c.common = ReadTrackerCommon(v);
        c.filter.pdr_sigma_frac = c.common.pdr_sigma_frac;
        c.filter.pdr_sigma_floor_m = c.common.pdr_sigma_floor_m;
        c.filter.accel_sigma_mps2 = c.common.accel_sigma_mps2;
        const std::string& n = v.Choice("nlos");
        c.filter.nlos = n == "huber"       ? NlosHandling::kHuber
                        : n == "one_sided" ? NlosHandling::kOneSided
                        : n == "gate"      ? NlosHandling::kGate
                                           : NlosHandling::kNone;
        c.filter.huber_k = v.Number("huber_k");
        c.filter.gate_chi2 = v.Number("gate_chi2");
        return std::unique_ptr<Tracker>(std::make_unique<EkfTracker>(c));
      });
  PEEPLOC_CHECK(s.ok(), s.ok() ? "" : s.error().message);
  const Registry* reg = &registry;
  s = registry.RegisterTracker(
      std::string(kStaticTrackerName),
      "baseline: the map's locator (peeploc's Eq. 8 with alpha_j, naive's 2/c on fixed-slope "
      "maps) on the readings of the last window_s before every epoch",
      {ParamSpec{"window_s", "s",
                 "sliding window before each epoch", 2.0, 0.1, 3600, false, {}, ""}},
      RangingModelKind::kRttFixedSlope, [reg](const ParamValues& v) -> Result<std::unique_ptr<Tracker>> {
        auto slope = reg->CreateLocator("peeploc", {});
        if (!slope.ok()) return slope.error();
        auto naive = reg->CreateLocator("naive", {});
        if (!naive.ok()) return naive.error();
        return std::unique_ptr<Tracker>(std::make_unique<StaticTracker>(
            std::move(slope).value(), std::move(naive).value(),
            static_cast<int64_t>(std::llround(v.Number("window_s") * 1e9))));
      });
  PEEPLOC_CHECK(s.ok(), s.ok() ? "" : s.error().message);
  RegisterSmootherTracker(registry);
}

}  // namespace peeploc::est
