// The change test (change_detection.h).
#include "change_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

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

using CellKey = std::pair<int64_t, int64_t>;

CellKey CellOf(double x_m, double y_m) {
  return {static_cast<int64_t>(std::floor(x_m / kCellM)), static_cast<int64_t>(std::floor(y_m / kCellM))};
}

struct Cell {
  std::vector<double> r;
  std::set<uint64_t> passes;
};

std::map<CellKey, Cell> Bin(const StoredAp& ap, const ApSamples& s) {
  const std::vector<double> r = ResidualsNs(ap, s.x_m, s.y_m, s.rtt_ns, s.device_offset_ns);
  std::map<CellKey, Cell> cells;
  for (size_t i = 0; i < r.size(); ++i) {
    Cell& c = cells[CellOf(s.x_m[i], s.y_m[i])];
    c.r.push_back(r[i]);
    c.passes.insert(s.pass[i]);
  }
  return cells;
}

}  // namespace

CellDiffs PairCells(const StoredAp& ap, const ApSamples& batch, const ApSamples& reservoir) {
  CellDiffs out;
  const std::map<CellKey, Cell> b = Bin(ap, batch);
  const std::map<CellKey, Cell> r = Bin(ap, reservoir);
  for (const auto& [key, cb] : b) {
    auto it = r.find(key);
    if (it == r.end()) continue;
    const Cell& cr = it->second;
    if (cb.r.size() < kMinCellSamples || cr.r.size() < kMinCellSamples) continue;
    const double d = Median(cb.r) - Median(cr.r);
    const double scale = std::sqrt(1.0 / static_cast<double>(cb.passes.size()) +
                                   1.0 / static_cast<double>(cr.passes.size()));
    out.x_m.push_back((static_cast<double>(key.first) + 0.5) * kCellM);
    out.y_m.push_back((static_cast<double>(key.second) + 0.5) * kCellM);
    out.d_ns.push_back(d);
    out.z.push_back(d / scale);
  }
  // kappa is not known here, so the clip is relative to the AP's own robust
  // spread (1.4826 MAD of z): it trims NLOS outliers, not the change.
  if (!out.z.empty()) {
    std::vector<double> absz(out.z.size());
    for (size_t i = 0; i < absz.size(); ++i) absz[i] = std::abs(out.z[i]);
    const double spread = 1.4826 * Median(absz);
    for (double& z : out.z) {
      if (spread > 0.0) z = std::clamp(z, -kClipZ * spread, kClipZ * spread);
      out.sum_z2 += z * z;
    }
  }
  return out;
}

bool ClassifyMoved(const StoredAp& ap, const CellDiffs& cells) {
  const double gamma = Median(cells.d_ns);
  double replaced_l1 = 0.0;
  for (double d : cells.d_ns) replaced_l1 += std::abs(d - gamma);
  const int steps = static_cast<int>(std::lround(kMoveSearchM / kMoveGridStepM));
  double moved_l1 = std::numeric_limits<double>::infinity();
  for (int i = -steps; i <= steps; ++i) {
    for (int j = -steps; j <= steps; ++j) {
      const double px = ap.x_m + i * kMoveGridStepM, py = ap.y_m + j * kMoveGridStepM;
      double l1 = 0.0;
      for (size_t k = 0; k < cells.d_ns.size() && l1 < moved_l1; ++k) {
        const double change_ns =
            ap.slope_ns_per_m * (PlanarDistanceM(cells.x_m[k], cells.y_m[k], px, py) -
                                 PlanarDistanceM(cells.x_m[k], cells.y_m[k], ap.x_m, ap.y_m));
        l1 += std::abs(cells.d_ns[k] - change_ns);
      }
      moved_l1 = std::min(moved_l1, l1);
    }
  }
  return moved_l1 < replaced_l1;
}

double CellRmsNs(const CellDiffs& cells) {
  return cells.z.empty() ? 0.0 : std::sqrt(cells.sum_z2 / static_cast<double>(cells.z.size()));
}

ChangeTest CalibrateChangeTest(const std::vector<const StoredAp*>& aps, double false_alarm) {
  ChangeTest test;
  double rel_m2 = 0.0;
  for (const StoredAp* ap : aps) {
    if (ap->resid_batches < 2 || !(ap->resid_mean_ns > 0.0)) continue;
    rel_m2 += ap->resid_m2_ns2 / (ap->resid_mean_ns * ap->resid_mean_ns);
    test.dof += ap->resid_batches - 1;
  }
  if (test.dof < kMinPooledDof || !(rel_m2 > 0.0)) return test;
  test.rel_var = rel_m2 / static_cast<double>(test.dof);
  test.threshold = analysis::StudentTQuantile(1.0 - false_alarm, static_cast<double>(test.dof));
  return test;
}

double ChangeZ(const StoredAp& ap, double q_ns, size_t cells, const ChangeTest& test) {
  const double k = static_cast<double>(ap.resid_batches);
  // The pooled spread plus this batch's own sampling spread of an RMS of
  // `cells` normal z's (var(q) / q^2 = 1 / (2 K)): an AP that shares few cells
  // with its reservoir this time is not judged by the pool's typical K.
  const double sd =
      std::sqrt(test.rel_var * (1.0 + 1.0 / k) + 1.0 / (2.0 * static_cast<double>(cells)));
  return sd > 0.0 && ap.resid_mean_ns > 0.0 ? (q_ns / ap.resid_mean_ns - 1.0) / sd : 0.0;
}

void AddResidual(StoredAp* ap, double q_ns) {
  ap->resid_batches += 1;
  const double delta = q_ns - ap->resid_mean_ns;
  ap->resid_mean_ns += delta / static_cast<double>(ap->resid_batches);
  ap->resid_m2_ns2 += delta * (q_ns - ap->resid_mean_ns);
}

void ResetResiduals(StoredAp* ap) {
  ap->resid_batches = 0;
  ap->resid_mean_ns = 0.0;
  ap->resid_m2_ns2 = 0.0;
}

}  // namespace peeploc::store::internal
