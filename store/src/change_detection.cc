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
