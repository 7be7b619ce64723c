// Synthetic Observations drawn from the estimators' own models, so that the
// estimator tests do not depend on the simulator:
//
//   crowd:  t_i = alpha_j * ||p_i - a_j|| + t_proc_j + offset[device(i)] + N(0, noise^2)
//   test:   t_k = alpha_j * ||q   - a_j|| + t_proc_j + offset[device(q)] + N(0, noise^2)
//
// with alpha_j = 2/c (paper Eq. 6) or, for per_ap_slope, alpha_j drawn in
// [1.0, 1.6] x 2/c (paper Eq. 7). Crowd positions are uniform over the building,
// so every AP is seen from all sides. All numbers come from RandomStream.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/core/units.h"

namespace peeploc::est::testing {

struct SyntheticSpec {
  uint64_t seed = 1;
  Rect bounds{{0.0, 0.0}, {40.0, 25.0}};
  int aps = 6;
  int samples_per_ap = 200;
  int test_points = 10;
  int readings_per_ap = 5;
  bool per_ap_slope = false;
  double noise_ns = 0.0;
  double ap_margin_m = 3.0;                       // APs at least this far inside the outline
  std::vector<int32_t> crowd_devices = {0};       // one walk per entry, samples round-robin
  std::vector<double> device_offset_ns = {0.0};   // absolute offset per device index
  std::vector<int32_t> test_devices = {0};        // test points round-robin
  double test_grid_m = 0.0;  // > 0: test points snapped to nodes of this grid from bounds.min
};

struct Synthetic {
  Observations obs;
  Truth truth;
  std::vector<double> slope_ns_per_m;  // alpha_j used to generate
};

inline Synthetic MakeSynthetic(const SyntheticSpec& spec) {
  Synthetic s;
  Observations& obs = s.obs;
  Truth& truth = s.truth;
  obs.world.bounds = spec.bounds;
  const Rect& b = spec.bounds;
  for (size_t d = 0; d < spec.device_offset_ns.size(); ++d) {
    obs.device_names.push_back("device" + std::to_string(d));
  }
  truth.device_offset_ns = spec.device_offset_ns;
  for (int j = 0; j < spec.aps; ++j) {
    RandomStream r(spec.seed, EntityKind::kAp, static_cast<uint64_t>(j), Purpose::kApPlacement);
    obs.aps.bssid.push_back("02:00:00:00:00:" + std::to_string(10 + j));
    truth.aps.x_m.push_back(r.Uniform(b.min.x + spec.ap_margin_m, b.max.x - spec.ap_margin_m));
    truth.aps.y_m.push_back(r.Uniform(b.min.y + spec.ap_margin_m, b.max.y - spec.ap_margin_m));
    truth.aps.z_m.push_back(0.0);
    truth.aps.processing_ns.push_back(r.Uniform(9000.0, 11000.0));
    truth.aps.model.push_back(0);
    truth.aps.tx_power_dbm.push_back(20.0);
    s.slope_ns_per_m.push_back(spec.per_ap_slope ? kTwoOverC_ns_per_m * r.Uniform(1.0, 1.6)
                                                 : kTwoOverC_ns_per_m);
  }
  for (const int32_t d : spec.crowd_devices) {
    obs.walks.device.push_back(d);
    obs.walks.start_ns.push_back(0);
    obs.walks.switch_ns.push_back(0);
    obs.walks.end_ns.push_back(0);
  }
  auto offset_of = [&](int32_t device) {
    return static_cast<size_t>(device) < spec.device_offset_ns.size()
               ? spec.device_offset_ns[static_cast<size_t>(device)]
               : 0.0;
  };
  auto rtt = [&](RandomStream& r, int j, double x, double y, int32_t device) {
    const double d = PlanarDistanceM(x, y, truth.aps.x_m[j], truth.aps.y_m[j]);
    return PredictRttNs(d, truth.aps.processing_ns[j] + offset_of(device), s.slope_ns_per_m[j]) +
           (spec.noise_ns > 0.0 ? r.Normal(0.0, spec.noise_ns) : 0.0);
  };
  auto rssi = [&](int j, double x, double y) {
    const double d = PlanarDistanceM(x, y, truth.aps.x_m[j], truth.aps.y_m[j]);
    return -40.0 - 20.0 * std::log10(std::max(d, 1.0));
  };
  CrowdTable& c = obs.crowd;
  const int walks = static_cast<int>(spec.crowd_devices.size());
  for (int j = 0; j < spec.aps; ++j) {
    RandomStream r(spec.seed, EntityKind::kAp, static_cast<uint64_t>(j), Purpose::kRanging);
    for (int i = 0; i < spec.samples_per_ap; ++i) {
      const int walk = walks > 0 ? i % walks : 0;
      const double x = r.Uniform(b.min.x, b.max.x), y = r.Uniform(b.min.y, b.max.y);
      const double t = rtt(r, j, x, y, spec.crowd_devices[walk]);
      c.time_ns.push_back(static_cast<int64_t>(c.time_ns.size()));
      c.walk.push_back(walk);
      c.est_x_m.push_back(x);
      c.est_y_m.push_back(y);
      c.ap.push_back(j);
      c.rtt_cycles.push_back(NsToCyclesFloor(t));
      c.rtt_ns.push_back(t);
      c.rssi_dbm.push_back(rssi(j, x, y));
      truth.crowd_x_m.push_back(x);
      truth.crowd_y_m.push_back(y);
    }
  }
  for (int p = 0; p < spec.test_points; ++p) {
    RandomStream r(spec.seed, EntityKind::kTestPoint, static_cast<uint64_t>(p), Purpose::kTestPoint);
    const int32_t device = spec.test_devices[static_cast<size_t>(p) % spec.test_devices.size()];
    obs.test_points.device.push_back(device);
    double x = r.Uniform(b.min.x + 1.0, b.max.x - 1.0);
    double y = r.Uniform(b.min.y + 1.0, b.max.y - 1.0);
    if (spec.test_grid_m > 0.0) {
      x = b.min.x + std::round((x - b.min.x) / spec.test_grid_m) * spec.test_grid_m;
      y = b.min.y + std::round((y - b.min.y) / spec.test_grid_m) * spec.test_grid_m;
    }
    truth.test_x_m.push_back(x);
    truth.test_y_m.push_back(y);
    RandomStream rr(spec.seed, EntityKind::kTestPoint, static_cast<uint64_t>(p), Purpose::kTestReadings);
    for (int k = 0; k < spec.readings_per_ap; ++k) {
      for (int j = 0; j < spec.aps; ++j) {
        const double t = rtt(rr, j, x, y, device);
        obs.test.point.push_back(p);
        obs.test.time_ns.push_back(k);
        obs.test.ap.push_back(j);
        obs.test.rtt_cycles.push_back(NsToCyclesFloor(t));
        obs.test.rtt_ns.push_back(t);
        obs.test.rssi_dbm.push_back(rssi(j, x, y));
      }
    }
  }
  return s;
}

}  // namespace peeploc::est::testing
