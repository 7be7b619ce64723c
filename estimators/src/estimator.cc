#include "peeploc/estimators/estimator.h"

#include <algorithm>
#include <limits>

namespace peeploc::est {

Estimator::~Estimator() = default;

int32_t ReferenceCrowdDevice(const Observations& obs) {
  int32_t best = std::numeric_limits<int32_t>::max();
  for (const int32_t walk : obs.crowd.walk) {
    if (walk < 0 || static_cast<size_t>(walk) >= obs.walks.device.size()) continue;
    const int32_t device = obs.walks.device[walk];
    if (device >= 0) best = std::min(best, device);
  }
  return best == std::numeric_limits<int32_t>::max() ? 0 : best;
}

Result<ApTruthView> MakeApTruthView(const Observations& obs, const Truth& truth) {
  const size_t m = obs.aps.size();
  const ApTruthTable& t = truth.aps;
  if (t.x_m.size() != m || t.y_m.size() != m || t.processing_ns.size() != m) {
    return MakeError("AP truth table has " + std::to_string(t.x_m.size()) +
                            " rows, the AP directory " + std::to_string(m), "truth.aps");
  }
  const int32_t ref = ReferenceCrowdDevice(obs);
  auto device_offset = [&](size_t d) {
    return d < truth.device_offset_ns.size() ? truth.device_offset_ns[d] : 0.0;
  };
  ApTruthView view;
  view.x_m = t.x_m;
  view.y_m = t.y_m;
  view.offset_ns.resize(m);
  for (size_t j = 0; j < m; ++j) view.offset_ns[j] = t.processing_ns[j] + device_offset(ref);
  size_t devices = std::max(obs.device_names.size(), truth.device_offset_ns.size());
  for (const int32_t d : obs.walks.device) devices = std::max(devices, static_cast<size_t>(d) + 1);
  for (const int32_t d : obs.test_points.device) {
    devices = std::max(devices, static_cast<size_t>(d) + 1);
  }
  view.device_offset_ns.resize(devices);
  for (size_t d = 0; d < devices; ++d) {
    view.device_offset_ns[d] = device_offset(d) - device_offset(ref);
  }
  return view;
}

}  // namespace peeploc::est
