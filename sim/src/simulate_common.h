// Internal to peeploc_sim (not installed, not a public header): the pieces the
// simulator (simulate.cc) and firmware in the loop (firmware_loop.cc) share, so
// that the two put walks on the same timeline and draw the same devices and
// test points. tests/firmware/firmware_loop_test.cc checks that their rows
// agree bit for bit.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/core/status.h"
#include "peeploc/core/units.h"
#include "peeploc/core/text.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/protocol.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim::internal {

// Gap between consecutive walks on the crowd timeline.
inline constexpr int64_t kWalkGapNs = 1 * kNsPerS;

// The client model of walks and test points when the scenario lists none.
inline constexpr char kDefaultDevice[] = "esp32s3_pair";

// Devices are the client models in map (sorted) order; the index is the one
// stored in WalkTable::device and TestPointTable::device. `listed` empty means
// kDefaultDevice; an unknown name is an error at `key` of the scenario file.
Result<std::vector<int32_t>> DeviceIndices(const Scenario& scenario,
                                           const std::vector<std::string>& names,
                                           const std::vector<std::string>& listed, const char* key);

// One device of a list: the only one, or a uniform draw from the entity's
// kDevice stream when the list mixes devices.
int32_t PickDevice(const std::vector<int32_t>& devices, uint64_t seed, EntityKind kind,
                   uint64_t id);

// Uniform over the free-space regions' area (rooms and corridor), kept
// kTestPointInset_m away from the region's bounding walls so that a point never
// sits on a wall; uniform over the outline when there are no regions.
inline constexpr double kTestPointInset_m = 0.25;
// `floor`: the point's floor; its own layout's regions (Building::RegionsOfFloor),
// floor 0's when it repeats them.
Vec2 DrawTestPoint(const Building& building, RandomStream& rng, int32_t floor = 0);

// RSSI as the firmware reports it: integer dBm (ESP-IDF's rx_ctrl.rssi is an
// int8), rounded half away from zero and clamped to [-128, 127]. Inline: it
// runs once per frame in protocol.cc. std::round inline: for |x| < 2^52 the
// fraction x - t of the truncation t is exact, so comparing it with 0.5 rounds
// exactly.
inline int16_t RssiToFirmware(double rssi_dbm) {
  double rounded;
  if (std::fabs(rssi_dbm) < 0x1p52) {
    const auto t = static_cast<int64_t>(rssi_dbm);
    const double frac = rssi_dbm - static_cast<double>(t);
    rounded = static_cast<double>(t + (frac >= 0.5 ? 1 : 0) - (frac <= -0.5 ? 1 : 0));
  } else {
    rounded = std::round(rssi_dbm);
  }
  return static_cast<int16_t>(std::clamp(rounded, -128.0, 127.0));
}

// The scenario's client models in map (sorted) order with their offsets, and
// the device indices walks and test points draw from (client.crowd_devices,
// client.test_devices; see DeviceIndices).
struct ClientDevices {
  std::vector<std::string> names;
  std::vector<double> offsets_ns;
  std::vector<int32_t> crowd;
  std::vector<int32_t> test;
};
Result<ClientDevices> ResolveClientDevices(const Scenario& scenario);

// The simulated world of a validated scenario and seed: building, APs, radio
// and protocol, built in place (the radio refers to the building's walls and
// the APs, so the world does not move).
struct World {
  Building building;
  std::vector<SimAp> aps;
  std::optional<RadioModel> radio;
  ProtocolConfig protocol;
};
// Validates the scenario, then builds `world` (empty on entry).
Status BuildWorld(const Scenario& scenario, uint64_t seed, World* world);

// to.*m += from.*m for each counter member m: run counters into totals.
template <typename T, typename... Members>
void AddMembers(const T& from, T* to, Members... members) {
  ((to->*members += from.*members), ...);
}

}  // namespace peeploc::sim::internal
