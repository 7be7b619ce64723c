// The event calendar of one phone (see des.h).
#include "peeploc/sim/des.h"

#include <algorithm>

namespace peeploc::sim {

int64_t FirstAtOrAfter(int64_t phase_ns, int64_t period_ns, int64_t from_ns) {
  const int64_t delta = from_ns - phase_ns;
  int64_t k = delta / period_ns;
  // Division truncates toward zero: the ceiling already for negative delta.
  if (k * period_ns < delta) ++k;
  return phase_ns + k * period_ns;
}

void PhoneCalendar::Start(int64_t start_ns, int64_t interval_ns, int64_t beacon_period_ns,
                          const std::vector<SimAp>& aps) {
  interval_ns_ = interval_ns;
  beacon_period_ns_ = beacon_period_ns;
  sequence_ = 0;
  boundary_ = {FirstAtOrAfter(0, interval_ns, start_ns), sequence_++, 0, 0};
  beacons_.clear();
  beacons_.reserve(aps.size());
  for (size_t j = 0; j < aps.size(); ++j) {
    beacons_.push_back({FirstAtOrAfter(aps[j].beacon_phase_ns, beacon_period_ns, start_ns),
                        sequence_++, static_cast<uint32_t>(j), 0});
  }
  std::stable_sort(beacons_.begin(), beacons_.end(), Before);
  head_ = 0;
}

}  // namespace peeploc::sim
