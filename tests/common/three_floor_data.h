// A noise-free three-floor building from the multi-floor path's own model
// (estimators/floor_fit.h): four APs on three floors 3.5 m apart, one walk up
// through the floors ranging every AP at every sample, and test points. Shared
// by the floor fit's tests (tests/estimators/floor_fit_test.cc) and the map
// store's multi-floor locate (tests/store/map_store_test.cc).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/floor_fit.h"

namespace peeploc::test_floors {

using est::kApHeightM;
using est::kPhoneHeightM;

inline constexpr double kFloorH = 3.5;
inline const std::vector<double> kBase = {0.0, kFloorH, 2.0 * kFloorH};

struct TrueAp {
  double x, y;
  int floor;
  double offset_ns;
};
// Two APs on the middle floor, one each on the others; offsets inside [8, 12] us.
inline const std::vector<TrueAp> kAps = {
    {5.0, 5.0, 0, 9500.0}, {25.0, 6.0, 1, 9600.0}, {15.0, 15.0, 2, 9700.0}, {8.0, 16.0, 1, 9800.0}};

inline double Rtt(const TrueAp& a, double x, double y, double phone_z, double ap_height_m = kApHeightM) {
  const double dx = x - a.x, dy = y - a.y, dz = phone_z - (kBase[a.floor] + ap_height_m);
  return kTwoOverC_ns_per_m * std::sqrt(dx * dx + dy * dy + dz * dz) + a.offset_ns;
}

// Free-space spreading plus 15 dB per slab (the floors' RSSI cue, floor_fit.h).
inline double Rssi(const TrueAp& a, double x, double y, int floor) {
  const double d = std::max(1.0, std::hypot(x - a.x, y - a.y));
  return -30.0 - 20.0 * std::log10(d) - 15.0 * std::abs(floor - a.floor);
}

// One walk of 180 one-second samples, 60 on each floor going up, every AP
// ranged exactly (noise-free) at every sample; the barometer reads the
// feet's height. `true_floor` gets each crowd row's floor. The APs hang
// `ap_height_m` and the phone is carried `phone_height_m` above their floor,
// which /floors records (FloorObservations).
inline Observations ThreeFloorCrowd(std::vector<int32_t>* true_floor, double ap_height_m = kApHeightM,
                                    double phone_height_m = kPhoneHeightM) {
  Observations obs;
  obs.world.bounds = Rect{{0.0, 0.0}, {30.0, 20.0}};
  for (size_t j = 0; j < kAps.size(); ++j) obs.aps.bssid.push_back("02:00:00:00:00:0" + std::to_string(j));
  obs.device_names = {"phone"};
  obs.walks.device = {0};
  obs.walks.start_ns = {0};
  obs.walks.switch_ns = {0};
  obs.walks.end_ns = {180'000'000'000};
  obs.floors.floor_base_z_m = kBase;
  obs.floors.ap_height_m = ap_height_m;
  obs.floors.phone_height_m = phone_height_m;
  for (int k = 0; k < 180; ++k) {
    const int floor = k / 60;
    const double x = 15.0 + 12.0 * std::sin(0.37 * k), y = 10.0 + 8.0 * std::sin(0.23 * k + 1.0);
    const int64_t t = static_cast<int64_t>(k) * 1'000'000'000;
    obs.trajectory.walk.push_back(0);
    obs.trajectory.time_ns.push_back(t);
    obs.trajectory.est_x_m.push_back(x);
    obs.trajectory.est_y_m.push_back(y);
    obs.trajectory.source.push_back(static_cast<uint8_t>(PositionSource::kPdr));
    obs.floors.trajectory_baro_height_m.push_back(kBase[floor]);
    for (size_t j = 0; j < kAps.size(); ++j) {
      obs.crowd.time_ns.push_back(t);
      obs.crowd.walk.push_back(0);
      obs.crowd.est_x_m.push_back(x);
      obs.crowd.est_y_m.push_back(y);
      obs.crowd.ap.push_back(static_cast<int32_t>(j));
      obs.crowd.rtt_cycles.push_back(0);
      obs.crowd.rtt_ns.push_back(Rtt(kAps[j], x, y, kBase[floor] + phone_height_m, ap_height_m));
      obs.crowd.rssi_dbm.push_back(Rssi(kAps[j], x, y, floor));
      true_floor->push_back(floor);
    }
  }
  return obs;
}

// Test points at (x, y, floor), each hearing every AP once (noise-free), the
// barometer reading `baro_error_m` off the true floor level; the heights are
// the crowd's (obs->floors).
inline void AddTestPoints(Observations* obs, const std::vector<std::array<double, 3>>& points,
                   double baro_error_m) {
  for (size_t p = 0; p < points.size(); ++p) {
    const auto& [x, y, f] = points[p];
    const int floor = static_cast<int>(f);
    obs->test_points.device.push_back(0);
    obs->floors.test_baro_height_m.push_back(kBase[floor] + baro_error_m);
    for (size_t j = 0; j < kAps.size(); ++j) {
      obs->test.point.push_back(static_cast<int32_t>(p));
      obs->test.time_ns.push_back(0);
      obs->test.ap.push_back(static_cast<int32_t>(j));
      obs->test.rtt_cycles.push_back(0);
      obs->test.rtt_ns.push_back(Rtt(kAps[j], x, y, kBase[floor] + obs->floors.phone_height_m,
                                     obs->floors.ap_height_m));
      obs->test.rssi_dbm.push_back(-50.0);
    }
  }
}

}  // namespace peeploc::test_floors
