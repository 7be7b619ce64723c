// Internal to peeploc_sim (not installed, not a public header): the pieces the
// simulator (simulate.cc) and firmware in the loop (firmware_loop.cc) share, so
// that the two put walks on the same timeline and draw the same devices and
// test points. tests/firmware/firmware_loop_test.cc checks that their rows
// agree bit for bit.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/core/status.h"
#include "peeploc/core/units.h"
#include "peeploc/core/text.h"
#include "peeploc/sim/building.h"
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
Vec2 DrawTestPoint(const Building& building, RandomStream& rng);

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

}  // namespace peeploc::sim::internal
