// Internal helpers of the trackers (track_ekf.cc, track_smoother.cc): rows
// grouped by walk, the phone's PDR path of one walk, and the parameters the
// ekf and the smoother share (same names, meanings and defaults).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"

namespace peeploc::est::track_detail {

// Row indices of `walk_column` grouped by walk, each group sorted by time
// (stable: equal times keep their row order).
inline std::vector<std::vector<size_t>> RowsByWalk(const std::vector<int32_t>& walk_column,
                                                   const std::vector<int64_t>& time_ns, size_t walks) {
  std::vector<std::vector<size_t>> out(walks);
  for (size_t i = 0; i < walk_column.size(); ++i) out[static_cast<size_t>(walk_column[i])].push_back(i);
  for (auto& rows : out) {
    std::stable_sort(rows.begin(), rows.end(),
                     [&](size_t a, size_t b) { return time_ns[a] < time_ns[b]; });
  }
  return out;
}

// The PDR estimate of one walk at time t: linear between its samples, held
// beyond them.
struct PdrPath {
  std::vector<int64_t> t;
  std::vector<double> x, y;
  Vec2 At(int64_t t_ns) const {
    if (t.empty()) return {};
    if (t_ns <= t.front()) return {x.front(), y.front()};
    if (t_ns >= t.back()) return {x.back(), y.back()};
    const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), t_ns) - t.begin()) - 1;
    const double f = static_cast<double>(t_ns - t[i]) / static_cast<double>(t[i + 1] - t[i]);
    return {x[i] + f * (x[i + 1] - x[i]), y[i] + f * (y[i + 1] - y[i])};
  }
};

}  // namespace peeploc::est::track_detail

namespace peeploc::est {

// The parameters of a tracker's motion model, measurement variance and start
// (registered by both the ekf and the smoother, track_ekf.cc).
struct TrackerCommon {
  double update_s = 0.25;          // readings of one AP in one window are one measurement
  double range_sigma_ns = 60.0;    // per-measurement floor: map error + residual NLOS
  double reading_sigma_ns = 20.0;  // one reading's timing noise (radio.noise.sigma_ns)
  double pdr_sigma_frac = 0.02;
  double pdr_sigma_floor_m = 0.02;
  double accel_sigma_mps2 = 0.5;
  double prior_sigma_m = 3.0;  // known start (GPS at the entrance)
  double init_sigma_m = 5.0;   // start from a window fix (unknown start)
  double margin_m = 0.0;
  double heading_bias_sigma_rad = 0.0;
  double step_scale_sigma = 0.0;
};
// update_s ... init_sigma_m (the motion and measurement rows).
std::vector<ParamSpec> TrackerMotionSpecs();
// margin_m, heading_bias_sigma_deg, step_scale_sigma (the start and PDR-bias rows).
std::vector<ParamSpec> TrackerStartSpecs();
TrackerCommon ReadTrackerCommon(const ParamValues& v);
// What both trackers derive from the map and the observations before the
// walks: the map aligned to obs.aps, the device offsets, the readings and PDR
// rows of every walk (by time), the window fit's options and the variance of
// a median of readings (x1.25^2 / n).
struct TrackSetup {
  std::vector<const MappedAp*> aligned;
  AlignedDeviceOffsets devices;
  std::vector<std::vector<size_t>> readings, pdr_rows;
  ClientFitOptions fit;
  double median_var_ns2 = 0.0;
  // The offset of walk w's device, false when the map does not know it.
  bool DeviceOffset(const Observations& obs, size_t w, double* offset_ns) const;
  // Walk w's PDR samples.
  track_detail::PdrPath Pdr(const Observations& obs, size_t w) const;
};
Result<TrackSetup> PrepareTracking(const ApMap& map, const Observations& obs, const TrackerCommon& common);

// Registers `smoother` (track_smoother.cc); RegisterBuiltinTrackers calls it.
void RegisterSmootherTracker(Registry& registry);

}  // namespace peeploc::est
