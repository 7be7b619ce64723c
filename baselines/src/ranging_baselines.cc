// ftm_openlocate and rss_ranging: the two ranging baselines of paper Section 6.3.
//
//   ftm_openlocate  a_j = the AP's self-reported position (OpenLocate: its own GPS
//                   averaged indoors, Observations::ap_reported)
//                   r_j = median of the point's two-sided FTM ranges to AP j (Eq. 2)
//                   p = argmin_p sum_j (r_j - ||p - a_j||)^2     (naive multilateration:
//                   no pair offset, no NLOS slope; the Fused Location Provider's view)
//   rss_ranging     per AP, from the crowd's (estimated position, RSSI) samples:
//                   rssi_i = A_j - 10 n_j log10(max(1, ||p_i - a_j||))
//                   (a_j, A_j, n_j) = argmin sum_i residual^2 (grid over a_j, linear
//                   least squares for A_j, n_j with n_j clamped), then
//                   r_j = 10^((A_j - rssi_j) / (10 n_j)) from the point's mean RSSI and
//                   the same multilateration (the RSS-based crowdsourcing the paper
//                   criticizes, Section 1).
// Each is a map builder and a locator (estimators/stages.h). The multilateration
// is estimators' Eq. 8 fit with offset 0 and slope 1 ns/m, so that its "RTT" is
// the range in metres.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "internal.h"
#include "peeploc/core/units.h"
#include "peeploc/core/statistics.h"
#include "peeploc/estimators/ranging_fit.h"

namespace peeploc::baselines {
namespace {

using est::FitStatus;

Rect Expand(Rect r, double margin) {
  r.min.x -= margin;
  r.min.y -= margin;
  r.max.x += margin;
  r.max.y += margin;
  return r;
}

// Log-distance fit of one AP at a fixed position: A and n by weighted least
// squares in closed form (n clamped, A refitted for the clamped n). Returns the
// weighted residual sum of squares.
double FitPathLoss(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& rssi, const std::vector<double>& w, double ax,
                   double ay, double n_min, double n_max, double* a_out, double* n_out) {
  const size_t n = x.size();
  double sw = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  for (size_t i = 0; i < n; ++i) {
    const double u = -10.0 * std::log10(std::max(1.0, std::hypot(x[i] - ax, y[i] - ay)));
    sw += w[i];
    su += w[i] * u;
    sv += w[i] * rssi[i];
    suu += w[i] * u * u;
    suv += w[i] * u * rssi[i];
    svv += w[i] * rssi[i] * rssi[i];
  }
  const double den = sw * suu - su * su;
  double slope = den > 1e-12 * sw * sw ? (sw * suv - su * sv) / den : 0.5 * (n_min + n_max);
  slope = std::clamp(slope, n_min, n_max);
  const double a = (sv - slope * su) / sw;
  *a_out = a;
  *n_out = slope;
  // sum w (v - a - slope u)^2 expanded, so that the fit is one pass.
  return std::max(0.0, svv - 2 * a * sv - 2 * slope * suv + a * a * sw + 2 * a * slope * su +
                           slope * slope * suu);
}

// The samples of one AP binned on a square grid of `bin_m` (0: no binning):
// per bin the mean position and mean RSSI, weighted by the sample count. The
// weighted fit has the same normal equations as the per-sample fit up to the
// spread of log-distance inside a bin, which is small against the crowd's PDR
// error when the bin is ~1 m and the AP metres away.
void BinSamples(double bin_m, std::vector<double>* x, std::vector<double>* y,
                std::vector<double>* r, std::vector<double>* w) {
  w->assign(x->size(), 1.0);
  if (bin_m <= 0.0) return;
  std::map<std::pair<int64_t, int64_t>, size_t> bin_of;
  std::vector<double> bx, by, br, bw;
  for (size_t i = 0; i < x->size(); ++i) {
    const auto key = std::make_pair(static_cast<int64_t>(std::floor((*x)[i] / bin_m)),
                                    static_cast<int64_t>(std::floor((*y)[i] / bin_m)));
    auto [it, inserted] = bin_of.try_emplace(key, bx.size());
    if (inserted) {
      bx.push_back(0);
      by.push_back(0);
      br.push_back(0);
      bw.push_back(0);
    }
    const size_t b = it->second;
    bx[b] += (*x)[i];
    by[b] += (*y)[i];
    br[b] += (*r)[i];
    bw[b] += 1.0;
  }
  for (size_t b = 0; b < bx.size(); ++b) {
    bx[b] /= bw[b];
    by[b] /= bw[b];
    br[b] /= bw[b];
  }
  *x = std::move(bx);
  *y = std::move(by);
  *r = std::move(br);
  *w = std::move(bw);
}

// ftm_openlocate's map: every AP at its self-reported position (kPosition).
class FtmBuilder final : public est::MapBuilder {
 public:
  explicit FtmBuilder(RangingBaselineConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.name; }
  RangingModelKind model() const override { return RangingModelKind::kPosition; }
  Result<ApMap> Build(const Observations& obs, const est::ApTruthView*) const override {
    ApMap map = EmptyMap(obs, model(), config_);
    const size_t m = obs.aps.size();
    const bool reported = obs.ap_reported.size() == m;
    for (size_t j = 0; j < m && reported; ++j) {
      if (!std::isfinite(obs.ap_reported.x_m[j]) || !std::isfinite(obs.ap_reported.y_m[j])) {
        continue;
      }
      map.aps[j].x_m = obs.ap_reported.x_m[j];
      map.aps[j].y_m = obs.ap_reported.y_m[j];
      map.aps[j].status = FitStatus::kConverged;
    }
    return map;
  }

  static ApMap EmptyMap(const Observations& obs, RangingModelKind kind,
                        const RangingBaselineConfig& config) {
    ApMap map;
    map.model = kind;
    map.bounds = obs.world.bounds;
    map.provenance.builder = config.name;
    map.provenance.params = config.params;
    for (size_t j = 0; j < obs.aps.size(); ++j) {
      map.aps.push_back(EmptyMappedAp(kind, obs.aps.bssid[j], static_cast<int32_t>(j)));
    }
    // Device offsets are not modelled: every device unknown (ranges carry none).
    for (size_t d = 0; d < obs.device_names.size(); ++d) {
      map.devices.push_back({obs.device_names[d], 0.0, false});
    }
    return map;
  }

 private:
  RangingBaselineConfig config_;
};

// rss_ranging's map: per AP the log-distance model fitted to the crowd's RSSI.
class RssBuilder final : public est::MapBuilder {
 public:
  explicit RssBuilder(RangingBaselineConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.name; }
  RangingModelKind model() const override { return RangingModelKind::kLogDistance; }
  Result<ApMap> Build(const Observations& obs, const est::ApTruthView*) const override;

 private:
  RangingBaselineConfig config_;
};

Result<ApMap> RssBuilder::Build(const Observations& obs, const est::ApTruthView*) const {
  const size_t m = obs.aps.size();
  const Rect box = Expand(obs.world.bounds, config_.margin_m);
  ApMap map = FtmBuilder::EmptyMap(obs, model(), config_);
  for (MappedAp& a : map.aps) {
    a.model.ref_rssi_dbm = 0.0;
    a.model.path_loss_exponent = 2.0;
  }
  // Crowd samples per AP.
  std::vector<std::vector<double>> sx(m), sy(m), sr(m);
  const CrowdTable& c = obs.crowd;
  for (size_t i = 0; i < c.size() && c.rssi_dbm.size() == c.size(); ++i) {
    const int32_t j = c.ap[i];
    if (j < 0 || static_cast<size_t>(j) >= m || !std::isfinite(c.rssi_dbm[i]) ||
        !std::isfinite(c.est_x_m[i]) || !std::isfinite(c.est_y_m[i])) {
      continue;
    }
    sx[j].push_back(c.est_x_m[i]);
    sy[j].push_back(c.est_y_m[i]);
    sr[j].push_back(c.rssi_dbm[i]);
  }
  const double w = box.max.x - box.min.x, h = box.max.y - box.min.y;
  for (size_t j = 0; j < m; ++j) {
    MappedAp& a = map.aps[j];
    a.samples = static_cast<int32_t>(sx[j].size());
    if (static_cast<int>(sx[j].size()) < config_.min_samples) continue;
    std::vector<double> sw;
    BinSamples(config_.sample_bin_m, &sx[j], &sy[j], &sr[j], &sw);
    // Coarse grid (at most ~64 x 64 cells), then two refinements around the best.
    double cell = std::max(config_.grid_cell_m, std::max(w, h) / 64.0);
    double best = std::numeric_limits<double>::infinity(), bx = box.min.x, by = box.min.y;
    double cx0 = box.min.x, cy0 = box.min.y, cx1 = box.max.x, cy1 = box.max.y;
    for (int level = 0; level < 3; ++level) {
      for (double gy = cy0 + 0.5 * cell; gy < cy1; gy += cell) {
        for (double gx = cx0 + 0.5 * cell; gx < cx1; gx += cell) {
          double pa = 0, pn = 0;
          const double rss = FitPathLoss(sx[j], sy[j], sr[j], sw, gx, gy, config_.exponent_min,
                                         config_.exponent_max, &pa, &pn);
          if (rss < best) {
            best = rss;
            bx = gx;
            by = gy;
          }
        }
      }
      cx0 = std::max(box.min.x, bx - 2 * cell);
      cx1 = std::min(box.max.x, bx + 2 * cell);
      cy0 = std::max(box.min.y, by - 2 * cell);
      cy1 = std::min(box.max.y, by + 2 * cell);
      cell /= 4.0;
    }
    FitPathLoss(sx[j], sy[j], sr[j], sw, bx, by, config_.exponent_min, config_.exponent_max,
                &a.model.ref_rssi_dbm, &a.model.path_loss_exponent);
    a.x_m = bx;
    a.y_m = by;
    a.status = FitStatus::kConverged;
  }
  return map;
}

// The two baselines' client side: per AP heard a range in metres (the median
// FTM range, or the mean RSSI through the AP's log-distance model), then naive
// multilateration (estimators' Eq. 8 fit with offset 0 and slope 1 ns/m).
class MultilaterationLocator final : public est::Locator {
 public:
  explicit MultilaterationLocator(RangingBaselineConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.name; }
  RangingModelKind required_model() const override {
    return config_.ftm ? RangingModelKind::kPosition : RangingModelKind::kLogDistance;
  }
  Result<std::vector<est::ClientFix>> Locate(const ApMap& map,
                                             const Observations& obs) const override;

 private:
  RangingBaselineConfig config_;
};

Result<std::vector<est::ClientFix>> MultilaterationLocator::Locate(const ApMap& map,
                                                                   const Observations& obs) const {
  const size_t m = obs.aps.size();
  const size_t points = obs.test_points.size();
  const std::vector<const MappedAp*> aligned = est::AlignMap(map, obs.aps);
  // Per test point and AP: the readings that give its range.
  std::vector<std::vector<std::vector<double>>> readings(points,
                                                         std::vector<std::vector<double>>(m));
  if (config_.ftm) {
    for (size_t i = 0; i < obs.ftm.size(); ++i) {
      const int32_t p = obs.ftm.point[i], j = obs.ftm.ap[i];
      if (p < 0 || static_cast<size_t>(p) >= points || j < 0 || static_cast<size_t>(j) >= m) {
        continue;
      }
      if (std::isfinite(obs.ftm.range_m[i])) readings[p][j].push_back(obs.ftm.range_m[i]);
    }
  } else {
    const TestReadingTable& t = obs.test;
    for (size_t i = 0; i < t.size() && t.rssi_dbm.size() == t.size(); ++i) {
      const int32_t p = t.point[i], j = t.ap[i];
      if (p < 0 || static_cast<size_t>(p) >= points || j < 0 || static_cast<size_t>(j) >= m) {
        continue;
      }
      if (std::isfinite(t.rssi_dbm[i])) readings[p][j].push_back(t.rssi_dbm[i]);
    }
  }

  est::ClientFitOptions options;
  options.bounds = Expand(map.bounds, config_.margin_m);
  std::vector<est::ClientFix> fixes;
  for (size_t p = 0; p < points; ++p) {
    std::vector<est::ClientAp> heard;
    for (size_t j = 0; j < m; ++j) {
      const MappedAp* a = aligned[j];
      if (readings[p][j].empty() || a == nullptr || a->status != FitStatus::kConverged) continue;
      double range_m = 0.0;
      if (config_.ftm) {
        range_m = Median(readings[p][j]);
      } else {
        double mean = 0;
        for (double r : readings[p][j]) mean += r;
        mean /= static_cast<double>(readings[p][j].size());
        range_m = std::clamp(
            std::pow(10.0, (a->model.ref_rssi_dbm - mean) / (10.0 * a->model.path_loss_exponent)),
            1.0, config_.max_range_m);
      }
      est::ClientAp ap;
      ap.x_m = a->x_m;
      ap.y_m = a->y_m;
      ap.offset_ns = 0.0;
      ap.slope_ns_per_m = 1.0;  // "RTT" in ns = range in m
      ap.rtt_ns = range_m;
      heard.push_back(ap);
    }
    est::ClientFix fix;
    fix.point = static_cast<int32_t>(p);
    fix.aps_used = static_cast<int32_t>(heard.size());
    if (heard.size() >= 3) {
      const est::ClientPosition pos = est::FitClientPosition(heard, options);
      fix.x_m = pos.x_m;
      fix.y_m = pos.y_m;
      fix.status = pos.status;
    }
    fixes.push_back(fix);
  }
  return fixes;
}

}  // namespace

std::unique_ptr<est::MapBuilder> MakeRangingBaselineBuilder(RangingBaselineConfig config) {
  if (config.ftm) return std::make_unique<FtmBuilder>(std::move(config));
  return std::make_unique<RssBuilder>(std::move(config));
}

std::unique_ptr<est::Locator> MakeRangingBaselineLocator(RangingBaselineConfig config) {
  return std::make_unique<MultilaterationLocator>(std::move(config));
}

}  // namespace peeploc::baselines
