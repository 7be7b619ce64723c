// The Cramér-Rao bound as a yardstick: the bounds a run carries and the
// `efficiency` statistics that compare an estimator's errors with them
// (docs/crlb.md).
//
//   rmse_over_crlb = sqrt(mean_k e_k^2) / sqrt(mean_k b_k^2)
//
// over the scored points k (fixed test points, resolved APs) that have a
// finite bound b_k; e_k is the point's planar error. An unbiased estimator has
// E[e_k^2] >= b_k^2 (the bound is on the trace of the position covariance), so
// a ratio under 1 points at a bias or a prior that the bound does not model
// (a locator pulled towards the building, a map builder's bounds), not at a
// better-than-optimal estimator.
//
// The bounds themselves are computed from the truth in eval/crlb.h (analysis
// may not depend on the simulator); this header only holds and scores them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace peeploc::analysis {

// The bound over a grid of hypothetical test points (the GDOP picture of an AP
// layout): cell (ix, iy) at (x0_m + ix step_m, y0_m + iy step_m), values
// row-major by iy, NaN where fewer than 3 APs are heard.
struct CrlbGrid {
  double x0_m = 0.0, y0_m = 0.0;  // centre of cell (0, 0)
  double step_m = 0.0;
  int64_t nx = 0, ny = 0;
  int64_t readings_per_ap = 0;  // readings assumed per AP heard
  std::vector<double> crlb_m;
};

// One run's bounds, empty when none was computed (no truth, no scenario).
struct CrlbBounds {
  // "truth": from the scenario's true noise model and NLOS excess; "fitted":
  // recorded data, from noise fitted on the test readings (eval/crlb.h).
  std::string basis;
  std::vector<double> client_m;  // per test point (TestPointTable order), NaN: undefined
  std::vector<double> ap_m;      // per AP of the directory, NaN: undefined
  CrlbGrid grid;
  bool empty() const { return client_m.empty() && ap_m.empty(); }
};

// The efficiency of one block: errors and bounds of the same points.
struct EfficiencyStats {
  int64_t count = 0;       // points with an error and a finite bound
  double rmse_m = 0.0;     // sqrt(mean e^2) over them (NaN when count = 0)
  double crlb_rms_m = 0.0; // sqrt(mean b^2)
  double rmse_over_crlb = 0.0;
};
// errors_m[i] and crlb_m[i] belong to the same point; pairs with a
// non-finite bound or error are left out.
EfficiencyStats ComputeEfficiency(std::span<const double> errors_m, std::span<const double> crlb_m);

// Appends the bound of each scored point: bounds[index[i]] for every i
// (NaN when the index is outside the bounds), so that the result is aligned
// with the errors that `index` is aligned with.
void AppendBounds(std::span<const int32_t> index, std::span<const double> bounds,
                  std::vector<double>* out);

}  // namespace peeploc::analysis
