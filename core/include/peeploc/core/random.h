// Seeded random streams, one per (seed, entity, purpose).
//
// Every simulated entity (an AP, a walk, a test point) draws from its own stream,
// so results do not depend on thread count or event interleaving (DESIGN.md,
// Conventions). The generator is xoshiro256++ seeded through SplitMix64 of a hash
// of (seed, entity kind, entity id, purpose); the distributions are our own
// (not <random>'s, whose algorithms differ between standard libraries), so a
// seed gives the same numbers on every platform and compiler.
#pragma once

#include <bit>
#include <cstdint>

namespace peeploc {

// What a stream is for; part of the stream key, so adding a purpose never shifts
// the numbers of another.
enum class Purpose : uint32_t {
  kBuilding = 1,
  kApPlacement = 2,
  kApDevice = 3,
  kShadowing = 4,
  kBeacon = 5,
  kRanging = 6,
  kRoute = 7,
  kGait = 8,
  kGps = 9,
  kPdr = 10,
  kTestPoint = 11,
  kTestReadings = 12,
  kDevice = 13,
  kEstimator = 14,
  // Baseline data (sim/src/baseline_data.cc), numbered from 101. A value is
  // part of every stream key of its purpose: renumbering one would change
  // every simulated dataset.
  kSurveyScans = 101,
  kCrowdScans = 102,
  kFtmRanges = 103,
  kOpenLocate = 104,
  kTestScans = 105,
  // The crowd row budget's reservoir (sim/src/simulate.cc).
  kCrowdSample = 106,
  // A replaced AP's new device draw (scenario aps.changes, sim/src/ap_changes.cc).
  kApChange = 107,
  // Multi-floor buildings (sim/floors.h): a phone's barometer, a test point's floor.
  kBarometer = 190,
  kFloor = 191,
};

enum class EntityKind : uint32_t {
  kWorld = 1,
  kAp = 2,
  kWalk = 3,
  kTestPoint = 4,
  kDevice = 5,
  kRun = 6,
  kTrackWalk = 7,  // client walks to be tracked (sim/src/tracking.cc)
};

namespace internal {
// The ziggurat's per-layer acceptance bounds k and widths w (RandomStream::
// Normal), copied from core/src/ziggurat_tables.h into one external object so
// the inline fast path can read them.
struct NormalTables {
  uint64_t k[256];
  double w[256];
};
extern const NormalTables kNormalTables;
}  // namespace internal

class RandomStream {
 public:
  RandomStream(uint64_t seed, EntityKind kind, uint64_t entity_id, Purpose purpose);
  explicit RandomStream(uint64_t raw_seed);

  // Uniform 64-bit integer: xoshiro256++ (Blackman and Vigna, 2019). Inline:
  // every draw of every distribution makes one or more of these calls.
  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's unbiased method).
  uint64_t UniformInt(uint64_t n);
  // Standard normal: 256-layer ziggurat (Marsaglia and Tsang 2000, with the
  // layer and the value from disjoint bits, Doornik 2005), exact tail and
  // wedge; one NextU64 per draw in 98.5 % of draws, no state besides the
  // generator's.
  // Inline (docs/benchmarks.md "Round 5"): the simulator draws one or two per
  // frame and beacon, and the fast path is a few instructions.
  double Normal() {
    const uint64_t bits = NextU64();
    const auto layer = static_cast<unsigned>(bits & 0xFFu);  // bits 0-7
    const uint64_t j = bits >> 11;                            // bits 11-63
    const uint64_t sign = (bits & 0x100u) << 55;              // bit 8, to the sign bit
    const double x = static_cast<double>(j) * internal::kNormalTables.w[layer];
    if (j < internal::kNormalTables.k[layer]) [[likely]] {
      return std::bit_cast<double>(std::bit_cast<uint64_t>(x) ^ sign);
    }
    return NormalSlow(layer, x, sign);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // Exponential with the given mean.
  double Exponential(double mean);
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  // Normal()'s rare branches (1.5 % of draws): the wedge test, a redraw
  // after a rejection, and the part of the base layer beyond r.
  double NormalSlow(unsigned layer, double x, uint64_t sign);
  double NormalTail();
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  uint64_t s_[4];
};

// SplitMix64 finaliser, also used to derive keys.
uint64_t SplitMix64(uint64_t& state);

}  // namespace peeploc
