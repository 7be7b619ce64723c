// A cursor over a walk's sampled positions for non-decreasing query times
// (docs/benchmarks.md "Round 4"): the protocol asks where the phone is for
// every beacon and frame, about 13 times per sample segment, and the crowd rows
// ask for the phone's estimate once per row. WalkSamples::TrueAt / EstimateAt
// (mobility.cc) answer a query inside the hinted segment with
//
//   pos[h] + f (pos[h+1] - pos[h]),  f = (t - time[h]) / (time[h+1] - time[h])
//
// and this cursor keeps that segment's time[h], pos[h], the difference
// pos[h+1] - pos[h] and the duration as a double, so the same operands give
// the same bits without the out-of-line call and its range checks. Any other
// query goes to the WalkSamples method with the same hint, and the cursor
// reloads from the hint it leaves, so the hint evolves exactly as before.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "peeploc/core/geometry.h"

namespace peeploc::sim::internal {

class WalkCursor {
 public:
  WalkCursor(const std::vector<int64_t>& time_ns, const std::vector<Vec2>& position)
      : time_(&time_ns), position_(&position) {
    Load();
  }

  // Interpolate(time, position, t, &hint) of mobility.cc; `slow(t, &hint)` is
  // the WalkSamples method (TrueAt or EstimateAt) for queries outside the segment.
  template <typename Slow>
  Vec2 At(int64_t t_ns, Slow&& slow) {
    if (t_ns >= lo_ns_ && t_ns < hi_ns_) [[likely]] {
      const double f = static_cast<double>(t_ns - t0_ns_) / duration_ns_;
      return p0_ + f * delta_;
    }
    const Vec2 p = slow(t_ns, &hint_);
    Load();
    return p;
  }

 private:
  // The fast path's condition in Interpolate: h + 1 < size, time[h] <= t <
  // time[h + 1] and t > time.front(); an empty range (lo > hi) otherwise.
  void Load() {
    const std::vector<int64_t>& time = *time_;
    const size_t h = hint_;
    lo_ns_ = 1;
    hi_ns_ = 0;
    if (h + 1 >= time.size() || position_->size() != time.size()) return;
    t0_ns_ = time[h];
    hi_ns_ = time[h + 1];
    lo_ns_ = time[h] > time.front() ? time[h] : time.front() + 1;
    p0_ = (*position_)[h];
    delta_ = (*position_)[h + 1] - (*position_)[h];
    duration_ns_ = static_cast<double>(time[h + 1] - time[h]);
  }

  const std::vector<int64_t>* time_;
  const std::vector<Vec2>* position_;
  size_t hint_ = 0;
  int64_t lo_ns_ = 1;  // queries in [lo, hi) take the fast path
  int64_t hi_ns_ = 0;
  int64_t t0_ns_ = 0;
  double duration_ns_ = 1.0;
  Vec2 p0_;
  Vec2 delta_;
};

}  // namespace peeploc::sim::internal
