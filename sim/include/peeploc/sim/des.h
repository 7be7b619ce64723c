// The discrete-event calendar of one simulated phone (ns-3 style, STYLE.md),
// shared by the protocol simulator (protocol.cc) and firmware in the loop
// (firmware_loop.cc), so the two see the same events in the same order.
//
// The clock is an int64 count of nanoseconds. Events are ordered by
// (time, sequence number), sequence numbers handed out in scheduling order, so
// events at equal times run first-in first-out and a run is deterministic. The
// calendar holds the fixed schedules: the ranging-interval boundary (absolute
// multiples of the interval) and every AP's next beacon (phase_j + k T_beacon).
// Beacons all repeat with the same period, so the pending ones form a FIFO
// that is always sorted: the one just rescheduled (time t + T, newest
// sequence) is after every pending one (scheduled at or before t, so due at or
// before t + T, with older sequences). A ring therefore replaces a heap, and
// scheduling allocates nothing. Other events (the protocol's dummy frames) take
// their sequence numbers from the same counter (TakeSequence) and are compared
// with Before.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "peeploc/sim/aps.h"

namespace peeploc::sim {

struct CalendarEvent {
  int64_t time_ns = 0;
  uint64_t sequence = 0;
  uint32_t target = 0;      // AP (beacons) or plan slot (frames)
  int64_t generation = 0;   // frames: the plan they belong to
};

inline bool Before(const CalendarEvent& a, const CalendarEvent& b) {
  return a.time_ns < b.time_ns || (a.time_ns == b.time_ns && a.sequence < b.sequence);
}

// Smallest t = phase + k * period (integer k) with t >= from; period > 0.
int64_t FirstAtOrAfter(int64_t phase_ns, int64_t period_ns, int64_t from_ns);

class PhoneCalendar {
 public:
  // A run from start_ns: the first boundary at or after it is scheduled first,
  // then AP 0..n-1's first beacons at or after it. Both periods > 0.
  void Start(int64_t start_ns, int64_t interval_ns, int64_t beacon_period_ns,
             const std::vector<SimAp>& aps);

  const CalendarEvent& boundary() const { return boundary_; }
  // The earliest pending beacon; precondition: has_beacons().
  const CalendarEvent& beacon() const { return beacons_[head_]; }
  bool has_beacons() const { return !beacons_.empty(); }
  // Whether the earliest beacon is due before the boundary.
  bool BeaconFirst() const { return has_beacons() && Before(beacon(), boundary_); }

  // The earliest beacon has run: its AP's next one is one period later.
  // (Inline: one call per beacon.)
  void NextBeacon() {
    CalendarEvent& head = beacons_[head_];
    head.time_ns += beacon_period_ns_;
    head.sequence = sequence_++;
    head_ = head_ + 1 == beacons_.size() ? 0 : head_ + 1;
  }
  // The boundary has run: the next one is one interval later.
  void NextBoundary() {
    boundary_.time_ns += interval_ns_;
    boundary_.sequence = sequence_++;
  }
  // A sequence number for an event the caller keeps itself.
  uint64_t TakeSequence() { return sequence_++; }

 private:
  int64_t interval_ns_ = 0;
  int64_t beacon_period_ns_ = 0;
  uint64_t sequence_ = 0;
  CalendarEvent boundary_;
  std::vector<CalendarEvent> beacons_;  // the ring, sorted from head_
  size_t head_ = 0;
};

}  // namespace peeploc::sim
