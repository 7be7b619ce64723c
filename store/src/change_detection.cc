// The change test (change_detection.h).
#include "change_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "peeploc/analysis/stats.h"
#include "peeploc/core/ranging_model.h"

namespace peeploc::store::internal {

std::vector<double> ResidualsNs(const StoredAp& ap, const std::vector<double>& x_m,
                                const std::vector<double>& y_m, const std::vector<double>& rtt_ns,
                                const std::vector<double>& device_offset_ns) {
  std::vector<double> r(x_m.size());
  for (size_t i = 0; i < r.size(); ++i) {
    const double d = PlanarDistanceM(x_m[i], y_m[i], ap.x_m, ap.y_m);
    r[i] = rtt_ns[i] - (ap.slope_ns_per_m * d + ap.offset_ns + device_offset_ns[i]);
  }
  return r;
}

namespace {
double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}
}  // namespace

double MedianAbsNs(std::vector<double> residuals_ns) {
  for (double& r : residuals_ns) r = std::abs(r);
  return Median(std::move(residuals_ns));
}

namespace {
// min over dc of mean |r_i - dc| for the AP at (x, y): dc = median(r).
double L1AtNs(const StoredAp& ap, double ax_m, double ay_m, const std::vector<double>& x_m,
              const std::vector<double>& y_m, const std::vector<double>& rtt_ns,
              const std::vector<double>& device_offset_ns, std::vector<double>* r) {
  r->resize(x_m.size());
  for (size_t i = 0; i < x_m.size(); ++i) {
    const double d = PlanarDistanceM(x_m[i], y_m[i], ax_m, ay_m);
    (*r)[i] = rtt_ns[i] - (ap.slope_ns_per_m * d + ap.offset_ns + device_offset_ns[i]);
  }
  const double m = Median(*r);
  double l1 = 0.0;
  for (double v : *r) l1 += std::abs(v - m);
  return l1 / static_cast<double>(x_m.size());
}
}  // namespace

double RefitGainNs(const StoredAp& ap, const std::vector<double>& x_m, const std::vector<double>& y_m,
                   const std::vector<double>& rtt_ns, const std::vector<double>& device_offset_ns) {
  if (x_m.empty()) return 0.0;
  double stored = 0.0;
  for (double v : ResidualsNs(ap, x_m, y_m, rtt_ns, device_offset_ns)) stored += std::abs(v);
  stored /= static_cast<double>(x_m.size());
  std::vector<double> r;
  // Coarse grid over the search square, then the fine grid around its best
  // point (the L1 surface is piecewise smooth at the scale of the samples'
  // spacing; a local refinement suffices).
  double best = std::numeric_limits<double>::infinity();
  double bx = ap.x_m, by = ap.y_m;
  const int coarse = static_cast<int>(std::lround(kMoveSearchM / kGainCoarseStepM));
  for (int i = -coarse; i <= coarse; ++i) {
    for (int j = -coarse; j <= coarse; ++j) {
      const double ax = ap.x_m + i * kGainCoarseStepM, ay = ap.y_m + j * kGainCoarseStepM;
      const double l1 = L1AtNs(ap, ax, ay, x_m, y_m, rtt_ns, device_offset_ns, &r);
      if (l1 < best) best = l1, bx = ax, by = ay;
    }
  }
  const int fine = static_cast<int>(std::lround(kGainCoarseStepM / kMoveGridStepM));
  const double cx = bx, cy = by;
  for (int i = -fine; i <= fine; ++i) {
    for (int j = -fine; j <= fine; ++j) {
      best = std::min(best, L1AtNs(ap, cx + i * kMoveGridStepM, cy + j * kMoveGridStepM, x_m, y_m,
                                   rtt_ns, device_offset_ns, &r));
    }
  }
  return std::max(0.0, stored - best);
}

bool ClassifyMoved(const StoredAp& ap, const std::vector<double>& x_m, const std::vector<double>& y_m,
                   const std::vector<double>& rtt_ns, const std::vector<double>& device_offset_ns) {
  const std::vector<double> r = ResidualsNs(ap, x_m, y_m, rtt_ns, device_offset_ns);
  const double m = Median(r);
  double replaced_l1 = 0.0;
  for (double v : r) replaced_l1 += std::abs(v - m);
  const int steps = static_cast<int>(std::lround(kMoveSearchM / kMoveGridStepM));
  double moved_l1 = std::numeric_limits<double>::infinity();
  StoredAp moved = ap;
  for (int i = -steps; i <= steps; ++i) {
    for (int j = -steps; j <= steps; ++j) {
      moved.x_m = ap.x_m + i * kMoveGridStepM;
      moved.y_m = ap.y_m + j * kMoveGridStepM;
      double l1 = 0.0;
      for (size_t k = 0; k < x_m.size() && l1 < moved_l1; ++k) {
        const double d = PlanarDistanceM(x_m[k], y_m[k], moved.x_m, moved.y_m);
        l1 += std::abs(rtt_ns[k] - (ap.slope_ns_per_m * d + ap.offset_ns + device_offset_ns[k]));
      }
      moved_l1 = std::min(moved_l1, l1);
    }
  }
  return moved_l1 < replaced_l1;
}

ChangeTest CalibrateChangeTest(const std::vector<const StoredAp*>& aps, double false_alarm) {
  ChangeTest test;
  double m2 = 0.0;
  for (const StoredAp* ap : aps) {
    if (ap->resid_batches < 2) continue;
    m2 += ap->resid_m2_ns2;
    test.dof += ap->resid_batches - 1;
  }
  if (test.dof < kMinPooledDof) return test;
  test.pooled_var_ns2 = m2 / static_cast<double>(test.dof);
  test.threshold =
      analysis::StudentTQuantile(1.0 - false_alarm, static_cast<double>(test.dof));
  return test;
}

double ChangeZ(const StoredAp& ap, double median_ns, const ChangeTest& test) {
  const double k = static_cast<double>(ap.resid_batches);
  const double sd = std::sqrt(test.pooled_var_ns2 * (1.0 + 1.0 / k));
  return sd > 0.0 ? (median_ns - ap.resid_mean_ns) / sd : 0.0;
}

void AddResidual(StoredAp* ap, double median_ns) {
  ap->resid_batches += 1;
  const double delta = median_ns - ap->resid_mean_ns;
  ap->resid_mean_ns += delta / static_cast<double>(ap->resid_batches);
  ap->resid_m2_ns2 += delta * (median_ns - ap->resid_mean_ns);
}

void ResetResiduals(StoredAp* ap) {
  ap->resid_batches = 0;
  ap->resid_mean_ns = 0.0;
  ap->resid_m2_ns2 = 0.0;
}

}  // namespace peeploc::store::internal
