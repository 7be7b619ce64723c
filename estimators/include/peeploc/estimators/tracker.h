// Trackers (docs/tracking.md, issue 17): an ApMap from any map builder plus a
// walking client's readings and PDR -> its position over time.
//
//   ApMap + Observations::track_walks / track_pdr / track  --Tracker-->  TrackTable
//
// A tracker is the walking counterpart of a Locator (stages.h): it sees the map
// and the tracking part of the observations, never the truth. Every tracker
// reports at the same epochs (TrackEpochs: every kTrackEpochNs after a walk's
// tracked start), so trackers are scored on the same instants. Estimates never
// hold NaN: an epoch without an estimate has a FitStatus other than kConverged
// and x = y = 0 (as a failed ClientFix). Trackers are registered like the
// stages (registry.h: RegisterTracker, CreateTracker); the name `static` is
// reserved for the baseline that runs the map's locator on sliding windows.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/core/units.h"

namespace peeploc::est {

// One tracked epoch every second: the ranging interval of the protocol
// (radio.ranging.interval_ms, paper Section 5), so each epoch has new readings.
inline constexpr int64_t kTrackEpochNs = kNsPerS;

// The reserved name of the sliding-window locator baseline.
inline constexpr std::string_view kStaticTrackerName = "static";

// One row per (walk, epoch), walks in index order, epochs ascending.
struct TrackTable {
  std::vector<int32_t> walk;      // index into Observations::track_walks
  std::vector<int64_t> time_ns;   // on the walk's clock
  std::vector<double> x_m, y_m;   // 0 when status != kConverged
  std::vector<double> cov_xx_m2, cov_xy_m2, cov_yy_m2;  // 0 when not estimated
  std::vector<int32_t> aps;       // distinct APs used since the previous epoch
  std::vector<uint8_t> status;    // FitStatus
  size_t size() const { return walk.size(); }
  void Push(int32_t w, int64_t t_ns, double x, double y, double cxx, double cxy, double cyy,
            int32_t n_aps, FitStatus s);
};

// The epochs of walk `w`: start + k * kTrackEpochNs for k = 1, 2, ... while
// <= end.
std::vector<int64_t> TrackEpochs(const TrackWalkTable& walks, size_t w);

// Column lengths and indices of the tracking part of `obs`.
Status ValidateTracking(const Observations& obs);

class Tracker {
 public:
  virtual ~Tracker();
  virtual std::string_view name() const = 0;
  // The ranging model a map must provide (ModelProvides).
  virtual RangingModelKind required_model() const = 0;
  // Every walk of obs.track_walks, rows as TrackTable says. Errors only for
  // malformed input.
  virtual Result<TrackTable> Track(const ApMap& map, const Observations& obs) const = 0;
  // A short note on how it ran ("constant-velocity model: no PDR"), empty if none.
  virtual std::string note(const Observations&) const { return {}; }
};

}  // namespace peeploc::est
