#include "peeploc/sim/des.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "peeploc/core/random.h"

namespace peeploc::sim {
namespace {

TEST(FirstAtOrAfter, RoundsUpOnTheGridOfThePhase) {
  EXPECT_EQ(FirstAtOrAfter(0, 10, 0), 0);
  EXPECT_EQ(FirstAtOrAfter(0, 10, 1), 10);
  EXPECT_EQ(FirstAtOrAfter(3, 10, 3), 3);
  EXPECT_EQ(FirstAtOrAfter(3, 10, 4), 13);
  EXPECT_EQ(FirstAtOrAfter(7, 10, -25), -23);  // negative delta: truncation is the ceiling
  EXPECT_EQ(FirstAtOrAfter(7, 10, -23), -23);
  EXPECT_EQ(FirstAtOrAfter(95, 10, 20), 25);   // a phase past `from`
}

// What the calendar must equal: every AP's next beacon and the boundary in one
// list, the earliest by (time, sequence) found by a full scan, each event
// rescheduled one period on with the next sequence number.
struct ReferenceCalendar {
  std::vector<CalendarEvent> beacons;
  CalendarEvent boundary;
  uint64_t sequence = 0;
};

TEST(PhoneCalendar, RunsEventsInTimeThenSchedulingOrder) {
  RandomStream rng(11);
  const int64_t interval_ns = 1'000'000'000;
  const int64_t period_ns = 102'400'000;
  std::vector<SimAp> aps(9);
  // Few distinct phases, so that beacons of different APs tie, and one equal
  // to the interval grid, so that a beacon ties with a boundary.
  for (SimAp& ap : aps) ap.beacon_phase_ns = static_cast<int64_t>(rng.UniformInt(4)) * 25'600'000;
  aps[3].beacon_phase_ns = 0;
  const int64_t start_ns = 3'300'000'000;

  ReferenceCalendar ref;
  ref.boundary = {FirstAtOrAfter(0, interval_ns, start_ns), ref.sequence++, 0, 0};
  for (size_t j = 0; j < aps.size(); ++j) {
    ref.beacons.push_back({FirstAtOrAfter(aps[j].beacon_phase_ns, period_ns, start_ns),
                           ref.sequence++, static_cast<uint32_t>(j), 0});
  }
  PhoneCalendar calendar;
  calendar.Start(start_ns, interval_ns, period_ns, aps);

  int boundaries = 0;
  int ties = 0;
  int64_t last_ns = 0;
  for (int step = 0; step < 20000; ++step) {
    size_t b = 0;
    for (size_t j = 1; j < ref.beacons.size(); ++j) {
      if (Before(ref.beacons[j], ref.beacons[b])) b = j;
    }
    const bool beacon_first = Before(ref.beacons[b], ref.boundary);
    ASSERT_EQ(calendar.BeaconFirst(), beacon_first) << "step " << step;
    const CalendarEvent& expected = beacon_first ? ref.beacons[b] : ref.boundary;
    const CalendarEvent& got = beacon_first ? calendar.beacon() : calendar.boundary();
    ASSERT_EQ(got.time_ns, expected.time_ns) << "step " << step;
    ASSERT_EQ(got.sequence, expected.sequence) << "step " << step;
    ASSERT_EQ(got.target, expected.target) << "step " << step;
    ties += step > 0 && got.time_ns == last_ns ? 1 : 0;
    last_ns = got.time_ns;
    if (beacon_first) {
      ref.beacons[b].time_ns += period_ns;
      ref.beacons[b].sequence = ref.sequence++;
      calendar.NextBeacon();
    } else {
      ref.boundary.time_ns += interval_ns;
      ref.boundary.sequence = ref.sequence++;
      calendar.NextBoundary();
      ++boundaries;
    }
  }
  EXPECT_GT(boundaries, 100);
  EXPECT_GT(ties, 1000);  // the order of equal times was exercised
  EXPECT_EQ(calendar.TakeSequence(), ref.sequence);
}

TEST(PhoneCalendar, WithoutApsOnlyTheBoundaryRuns) {
  PhoneCalendar calendar;
  calendar.Start(5, 10, 3, {});
  EXPECT_FALSE(calendar.has_beacons());
  EXPECT_FALSE(calendar.BeaconFirst());
  EXPECT_EQ(calendar.boundary().time_ns, 10);
  calendar.NextBoundary();
  EXPECT_EQ(calendar.boundary().time_ns, 20);
  EXPECT_EQ(calendar.boundary().sequence, 1u);
}

}  // namespace
}  // namespace peeploc::sim
