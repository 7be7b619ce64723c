// Internal to peeploc_store: the per-AP, per-batch change test of `map update`
// (docs/store.md "Change detection").
//
// For AP j and a new batch b, m_jb is the median over the batch's samples of
// the absolute residual |t_i - (alpha_j d_i + c_j + o_dev)| under the map
// *before* the batch (Eq. 7 with the stored parameters and device offsets). A
// replaced AP (another t_proc) shifts every residual by the change of c_j, a
// moved one spreads them by alpha_j times the change of distance: both raise
// m_jb. Noise-only covariances understate how much m_jb moves between batches
// of an unchanged AP (each batch's walks see other NLOS), so the test is
// calibrated on the spread between batches actually observed: each AP keeps the
// count k_j, mean and sum of squared deviations of its past m_jb since its last
// change, the building's APs pool them into s^2 with sum (k_j - 1) degrees of
// freedom, and
//
//   z_jb = (m_jb - mean_j) / (s sqrt(1 + 1/k_j))
//
// is Student-t distributed under "no change" (a new draw against the mean of
// k_j earlier ones, normal batch statistics assumed), so the one-sided
// z > t_{1 - P, dof} fires at rate P per AP-batch.
#pragma once

#include <vector>

#include "peeploc/store/map_store.h"

namespace peeploc::store::internal {

// Residuals (ns) of samples (x, y, rtt, device offset) under `ap`.
std::vector<double> ResidualsNs(const StoredAp& ap, const std::vector<double>& x_m,
                                const std::vector<double>& y_m, const std::vector<double>& rtt_ns,
                                const std::vector<double>& device_offset_ns);
// m_jb: the median absolute residual.
double MedianAbsNs(std::vector<double> residuals_ns);

// The kind of a detected change, from the batch's samples against two
// hypotheses with the stored AP: "replaced" keeps the position and frees the
// offset c_j (another t_proc), "moved" keeps c_j and frees the position (a
// kMoveGridStepM grid within kMoveSearchM of it). Each is scored by the sum of
// absolute residuals (robust to NLOS outliers); the smaller wins. True: moved.
inline constexpr double kMoveSearchM = 15.0;
inline constexpr double kMoveGridStepM = 0.5;
bool ClassifyMoved(const StoredAp& ap, const std::vector<double>& x_m, const std::vector<double>& y_m,
                   const std::vector<double>& rtt_ns, const std::vector<double>& device_offset_ns);

struct ChangeTest {
  double pooled_var_ns2 = 0.0;
  int64_t dof = 0;
  double threshold = 0.0;  // 0: too little history in the building to test
};
// Needs at least kMinPooledDof degrees of freedom.
inline constexpr int64_t kMinPooledDof = 4;
// An AP is tested once it has this many batches of history.
inline constexpr int64_t kMinApHistory = 2;
ChangeTest CalibrateChangeTest(const std::vector<const StoredAp*>& aps, double false_alarm);

// z_jb; requires ap.resid_batches >= 1 and test.threshold > 0.
double ChangeZ(const StoredAp& ap, double median_ns, const ChangeTest& test);

// Adds m_jb to the AP's history (Welford).
void AddResidual(StoredAp* ap, double median_ns);
// Forgets the history (after a change: the re-mapped AP starts afresh).
void ResetResiduals(StoredAp* ap);

}  // namespace peeploc::store::internal
