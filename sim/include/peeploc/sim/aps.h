// Access points: placement (explicit or generated in rooms at a minimum
// spacing), device model and the per-AP processing delay t_proc (paper Eq. 1).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/status.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

struct SimAp {
  std::string bssid;
  Vec2 position;
  double z_m = 2.5;             // above its own floor
  int32_t floor = 0;            // building.floors: 0 = ground
  int32_t model = 0;            // index into ap model names (sorted map order)
  std::string model_name;
  double processing_ns = 10000.0;  // true t_proc
  double tx_power_dbm = 20.0;
  int64_t beacon_phase_ns = 0;  // offset of the beacon schedule
};

// The building's AP count: aps.list's size, or the sum of aps.counts (negative
// counts as 0) times building.floors.count, since on several floors
// aps.counts is per floor (PlaceAps).
int ScenarioApCount(const Scenario& scenario);

// Streams: (seed, kAp, j, kApPlacement/kApDevice). Errors if the placement
// cannot honour min_spacing_m after many tries (names key aps.min_spacing_m).
Result<std::vector<SimAp>> PlaceAps(const Scenario& scenario, const Building& building,
                                    uint64_t seed);

// A replaced AP (scenario aps.changes[change_index].replace_with): a new device
// of `model_name`, t_proc and transmit power drawn as PlaceAps draws them but
// from (seed, kAp, change_index, kApChange); BSSID, position and beacon phase
// stay.
void RedrawApDevice(const Scenario& scenario, uint64_t seed, size_t change_index,
                    const std::string& model_name, SimAp* ap);

}  // namespace peeploc::sim
