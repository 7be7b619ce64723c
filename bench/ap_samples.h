// The AP-discovery samples of bench/estimators_benchmark.cc (BM_ApDiscovery and
// friends) and of the perf tier's ap_discovery_10k workload
// (bench/perf/perf_workloads.cc), drawn in one place so both measure the same
// problem: n phone positions uniform over a 60 m x 40 m box, an AP at (23, 17)
// with offset 10.1 us, 4 ns Gaussian RTT noise (paper Eq. 5), log-distance RSSI.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"

namespace peeploc::bench {

inline const Rect kApBox{{0.0, 0.0}, {60.0, 40.0}};

struct ApSamples {
  std::vector<double> x, y, t, rssi;
};

inline ApSamples DrawApSamples(int n) {
  RandomStream r(42, EntityKind::kAp, 0, Purpose::kRanging);
  ApSamples s;
  for (int i = 0; i < n; ++i) {
    const double x = r.Uniform(kApBox.min.x, kApBox.max.x);
    const double y = r.Uniform(kApBox.min.y, kApBox.max.y);
    const double d = PlanarDistanceM(x, y, 23.0, 17.0);
    s.x.push_back(x);
    s.y.push_back(y);
    s.t.push_back(PredictRttNs(d, 10100.0) + r.Normal(0.0, 4.0));
    s.rssi.push_back(-40.0 - 20.0 * std::log10(std::max(d, 1.0)));
  }
  return s;
}

// DrawApSamples(n) with a one-sided NLOS excess (Exp, mean 8 ns) added to
// every RTT: what peeploc_nlos's builder sees on the paper's scenarios
// (BM_ApNlosExcessData, and the ap_nlos_* workloads of perf_workloads).
inline ApSamples DrawApExcessSamples(int n) {
  ApSamples s = DrawApSamples(n);
  RandomStream r(43, EntityKind::kAp, 0, Purpose::kRanging);
  for (double& t : s.t) t -= 8.0 * std::log(1.0 - r.Uniform(0.0, 1.0));
  return s;
}

}  // namespace peeploc::bench
