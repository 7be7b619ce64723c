// Internal to peeploc_sim: the client walks to be tracked (scenario
// `tracking:`, docs/tracking.md). Simulate() calls it after the test points.
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/protocol.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim::internal {

// What the tracking walks need of Simulate's world (the final AP state, as the
// test points hear it).
struct TrackingContext {
  const Scenario& scenario;
  const Building& building;
  uint64_t seed;
  const ProtocolConfig& protocol;  // the crowd's; tracking.* cadence keys override it
  const RadioModel& radio;
  const std::vector<SimAp>& aps;
  const std::vector<int32_t>& devices;  // client.test_devices
  const std::vector<double>& device_offsets_ns;
  int threads;
};

// The scenario a tracking walk is planned with: the crowd's mobility with
// crowd.pdr_limit_m = tracking.length_m and every pdr sigma times
// tracking.pdr_error_scale.
Scenario TrackingWalkScenario(const Scenario& scenario);

// Appends scenario.tracking.walks walks to dataset->obs.track_* and their truth
// (nothing when tracking.walks is 0). Walk k draws only from (seed,
// kTrackWalk, k, *), so the result does not depend on `threads`.
void SimulateTracking(const TrackingContext& ctx, Dataset* dataset);

}  // namespace peeploc::sim::internal
