// Internal to peeploc_store: the per-AP, per-batch change test of `map update`
// (docs/store.md "Change detection").
//
// Why not the batch refit: a batch of a few walks places an unchanged AP several
// metres from the stored one (the NLOS bias of Eq. 6 depends on which rooms the
// walks passed), and the stored map's own error is of the size of the moves to
// detect (5-10 m), so "stored vs refit" has little power. What is reproducible
// between batches of an unchanged AP is the residual *at a place*: the walls,
// hence the NLOS excess, and the map's bias are the same for every walk through
// a 2 m cell. So the test pairs cells: for AP j, the residuals
// r_i = t_i - (alpha_j d_i + c_j + o_dev) (Eq. 7 with the stored parameters)
// of the batch and of the AP's reservoir (the earlier batches) are binned into
// kCellM squares, and in each cell c holding both
//
//   d_c = median(batch r in c) - median(reservoir r in c),
//   z_c = d_c / sqrt(1/g_b + 1/g_r),
//
// g_b the walks of the batch and g_r the earlier batches with samples in the
// cell (the errors are per pass: a walk's GPS/PDR error and NLOS draw), z_c
// clipped at kClipZ times the AP's own robust spread (NLOS outliers). A move by
// delta changes d_c by alpha (|p_c - p - delta| - |p_c - p|), up to alpha
// |delta| = 53 ns for 8 m; a replacement (another t_proc, Eq. 1) by the change
// of c_j in every cell. The AP's statistic is the RMS q_jb = sqrt(mean_c z_c^2)
// (ns). Its scale differs between APs (their NLOS), its relative spread between
// batches much less, so, as before, the test is calibrated on the spread
// actually seen between batches of unchanged APs (never on the truth): each AP
// keeps count k_j, mean and squared deviations (Welford) of its q since its
// last change, the building's APs pool the relative deviations into
// rel_var = sum_j M2_j / mean_j^2 / sum_j (k_j - 1), and
//
//   z_jb = (q_jb / mean_j - 1) / sqrt(rel_var (1 + 1/k_j) + 1 / (2 K_jb))
//
// is compared one-sided with Student's t_{1-P, sum (k_j - 1)} (a new normal
// draw against the mean of k_j earlier ones). The last term is the sampling
// spread of an RMS of K_jb normal z's (var(q)/q^2 = 1/(2K)): a batch that shares
// few cells with the reservoir is not judged by the pool's usual K (it makes
// the test a little conservative when the pool already holds that spread).
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/store/map_store.h"

namespace peeploc::store::internal {

// One AP's samples: crowd position, RTT, the device's stored offset, and the
// pass each came from (a walk for the new batch, a batch for the reservoir).
struct ApSamples {
  std::vector<double> x_m, y_m, rtt_ns, device_offset_ns;
  std::vector<uint64_t> pass;
  size_t size() const { return x_m.size(); }
};

// Residuals (ns) of samples (x, y, rtt, device offset) under `ap`.
std::vector<double> ResidualsNs(const StoredAp& ap, const std::vector<double>& x_m,
                                const std::vector<double>& y_m, const std::vector<double>& rtt_ns,
                                const std::vector<double>& device_offset_ns);

inline constexpr double kCellM = 2.0;
// A cell counts when it holds this many samples of each side.
inline constexpr size_t kMinCellSamples = 3;
// An AP is tested with at least this many shared cells.
inline constexpr size_t kMinCells = 10;
inline constexpr double kClipZ = 4.0;

// The paired cells of one AP and batch.
struct CellDiffs {
  std::vector<double> x_m, y_m;  // cell centres
  std::vector<double> d_ns;      // d_c
  std::vector<double> z;         // z_c, clipped
  double sum_z2 = 0.0;           // S_j
};
CellDiffs PairCells(const StoredAp& ap, const ApSamples& batch, const ApSamples& reservoir);

// The kind of a detected change from the cell differences: "replaced" (d_c =
// gamma everywhere) against "moved" (d_c = alpha (|p_c - p - delta| - |p_c -
// p|), delta on a kMoveGridStepM grid within kMoveSearchM), the smaller sum of
// absolute misfits wins. True: moved.
inline constexpr double kMoveSearchM = 15.0;
inline constexpr double kMoveGridStepM = 0.5;
bool ClassifyMoved(const StoredAp& ap, const CellDiffs& cells);

// q_jb = sqrt(S_j / K_j), the RMS of the clipped z_c (ns): the AP's history.
double CellRmsNs(const CellDiffs& cells);

// The history test: q_jb against the mean of the AP's earlier q (since its
// last change), relative to it, with the relative spread between batches
// pooled over the building's APs.
struct ChangeTest {
  double rel_var = 0.0;  // pooled variance of q / mean_j between batches
  int64_t dof = 0;
  double threshold = 0.0;  // t_{1-P, dof}; 0: too little history to test
};
inline constexpr int64_t kMinPooledDof = 4;
ChangeTest CalibrateChangeTest(const std::vector<const StoredAp*>& aps, double false_alarm);
// z_jb (above); `cells` = K_jb.
double ChangeZ(const StoredAp& ap, double q_ns, size_t cells, const ChangeTest& test);

// An AP is tested once it has this many batches of history.
inline constexpr int64_t kMinApHistory = 2;
// Adds q_jb to the AP's history (Welford; the resid_* columns, schema 4).
void AddResidual(StoredAp* ap, double q_ns);
// Forgets the history (after a change: the re-mapped AP starts afresh).
void ResetResiduals(StoredAp* ap);

}  // namespace peeploc::store::internal
