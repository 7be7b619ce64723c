// Efficiency against the Cramér-Rao bound (efficiency.h, docs/crlb.md).
#include "peeploc/analysis/efficiency.h"

#include <cmath>
#include <limits>

namespace peeploc::analysis {

EfficiencyStats ComputeEfficiency(std::span<const double> errors_m, std::span<const double> crlb_m) {
  EfficiencyStats s;
  double sum_e2 = 0.0;
  double sum_b2 = 0.0;
  const size_t n = std::min(errors_m.size(), crlb_m.size());
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(errors_m[i]) || !std::isfinite(crlb_m[i])) continue;
    sum_e2 += errors_m[i] * errors_m[i];
    sum_b2 += crlb_m[i] * crlb_m[i];
    ++s.count;
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (s.count == 0) {
    s.rmse_m = s.crlb_rms_m = s.rmse_over_crlb = kNaN;
    return s;
  }
  const auto n_points = static_cast<double>(s.count);
  s.rmse_m = std::sqrt(sum_e2 / n_points);
  s.crlb_rms_m = std::sqrt(sum_b2 / n_points);
  s.rmse_over_crlb = s.crlb_rms_m > 0.0 ? s.rmse_m / s.crlb_rms_m : kNaN;
  return s;
}

void AppendBounds(std::span<const int32_t> index, std::span<const double> bounds,
                  std::vector<double>* out) {
  for (const int32_t i : index) {
    const bool inside = i >= 0 && static_cast<size_t>(i) < bounds.size();
    out->push_back(inside ? bounds[static_cast<size_t>(i)]
                          : std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace peeploc::analysis
