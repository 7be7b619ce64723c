// The simulator's per-event fast paths (docs/benchmarks.md "Round 4") give the
// bits of the code they stand in for: the walk cursor (sim/src/walk_cursor.h)
// against WalkSamples::TrueAt / EstimateAt; and ProtocolSimulator::Run's rows
// appended to columns that already hold rows equal a run into fresh columns
// (how the protocol stores rows is free to change, this contract is not).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "../../sim/src/walk_cursor.h"
#include "peeploc/core/random.h"
#include "peeploc/core/walls.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/mobility.h"
#include "peeploc/sim/protocol.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"
#include "peeploc/sim/scenario_loader.h"

namespace peeploc::sim {
namespace {

bool SameBits(Vec2 a, Vec2 b) {
  return std::bit_cast<uint64_t>(a.x) == std::bit_cast<uint64_t>(b.x) &&
         std::bit_cast<uint64_t>(a.y) == std::bit_cast<uint64_t>(b.y);
}

// Non-decreasing query times as the protocol and the row loop make them:
// before the walk, small steps (many inside one segment), exact sample times,
// repeats, jumps of seconds and past the end.
std::vector<int64_t> QueryTimes(const WalkSamples& w, uint64_t seed) {
  RandomStream rng(seed);
  std::vector<int64_t> t{-5'000'000, -1, 0, 0};
  const int64_t end = w.time_ns.back();
  while (t.back() <= end + 10'000'000) {
    const double u = rng.Uniform();
    int64_t next = t.back();
    if (u < 0.05) {
      next += 2'000'000'000;  // a jump over many segments
    } else if (u < 0.15) {
      const size_t i = rng.UniformInt(w.time_ns.size());  // an exact sample time
      next = std::max(next, w.time_ns[i]);
    } else if (u > 0.97) {
      // a repeat
    } else {
      next += static_cast<int64_t>(rng.UniformInt(3'000'000));
    }
    t.push_back(next);
  }
  return t;
}

// Samples whose interpolation rounds at every step: positions near 0 with
// jumps of many magnitudes and irregular sample intervals, so that an operand
// off by one ulp (the fraction taken through a reciprocal, say) shows.
WalkSamples SyntheticWalk(uint64_t seed) {
  RandomStream rng(seed);
  WalkSamples w;
  int64_t t = 0;
  for (int i = 0; i < 400; ++i) {
    w.time_ns.push_back(t);
    t += 1 + static_cast<int64_t>(rng.UniformInt(90'000'000));
    const double scale = std::ldexp(1.0, static_cast<int>(rng.UniformInt(40)) - 30);
    w.true_position.push_back({scale * rng.Uniform(-1.0, 1.0), scale * rng.Uniform(-1.0, 1.0)});
    w.est_position.push_back({3.0 + scale * rng.Uniform(-1.0, 1.0), -scale * rng.Uniform()});
  }
  return w;
}

TEST(WalkCursor, AnswersAsTrueAtAndEstimateAtBitForBit) {
  const Result<Scenario> loaded =
      LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.error().ToString();
  const Scenario& s = loaded.value();
  const Building b = BuildBuilding(s).value();
  size_t queries = 0;
  size_t slow = 0;
  for (int walk = 0; walk < 5; ++walk) {
    // Three of the simulator's walks, two synthetic ones.
    const WalkSamples w = walk < 3 ? SimulateWalk(s, b, 11, walk) : SyntheticWalk(static_cast<uint64_t>(walk));
    ASSERT_GT(w.time_ns.size(), 10u);
    for (const bool estimate : {false, true}) {
      const std::vector<Vec2>& positions = estimate ? w.est_position : w.true_position;
      internal::WalkCursor cursor(w.time_ns, positions);
      size_t reference_hint = 0;
      for (const int64_t t : QueryTimes(w, 100 + static_cast<uint64_t>(walk))) {
        const Vec2 expected =
            estimate ? w.EstimateAt(t, &reference_hint) : w.TrueAt(t, &reference_hint);
        const Vec2 got = cursor.At(t, [&](int64_t q, size_t* hint) {
          ++slow;
          return estimate ? w.EstimateAt(q, hint) : w.TrueAt(q, hint);
        });
        ++queries;
        ASSERT_TRUE(SameBits(got, expected))
            << "walk " << walk << (estimate ? " estimate" : " truth") << " t " << t << ": ("
            << got.x << ", " << got.y << ") vs (" << expected.x << ", " << expected.y << ")";
      }
    }
  }
  // The fast path answers most queries (otherwise the comparison tests only
  // the fallback): a segment holds several of the steps drawn above.
  EXPECT_LT(slow * 3, queries) << slow << " of " << queries << " queries took the fallback";
}

// An open world with walls, so the rows carry walls and LOS flags.
struct World {
  Scenario scenario;
  WallIndex walls;
  std::vector<SimAp> aps;
};

World MakeWorld() {
  World world;
  world.scenario = DefaultScenario();
  world.scenario.building.length_m = 60.0;
  world.scenario.building.width_m = 30.0;
  std::vector<Wall> walls;
  for (int k = 1; k < 6; ++k) {
    const double x = 10.0 * k;
    for (const auto& [y0, y1] : {std::pair{0.0, 12.0}, std::pair{18.0, 30.0}}) {  // a door gap at 12-18 m
      Wall w;
      w.segment.a = {x, y0};
      w.segment.b = {x, y1};
      walls.push_back(w);
    }
  }
  Material drywall;
  drywall.name = "drywall";
  drywall.attenuation_db = 4.0;
  drywall.excess_delay_ns = 2.0;
  world.walls = WallIndex(walls, {drywall}, Rect{{-10.0, -10.0}, {70.0, 40.0}});
  for (int j = 0; j < 4; ++j) {
    SimAp ap;
    ap.bssid = "02:00:00:00:00:" + std::to_string(10 + j);
    ap.position = {5.0 + 15.0 * j, j % 2 == 0 ? 5.0 : 25.0};
    ap.z_m = 2.5;
    ap.model_name = "netgear_r6300v2";
    ap.tx_power_dbm = 20.0;
    ap.beacon_phase_ns = static_cast<int64_t>(j) * 7'300'000;
    world.aps.push_back(ap);
  }
  return world;
}

// A phone walking along the corridor at 1.4 m/s.
class Stroll final : public PhoneTrajectory {
 private:
  Vec2 DoTrueAt(int64_t t_ns) override { return {2.0 + 1.4e-9 * static_cast<double>(t_ns), 15.0}; }
};

void RunStroll(const World& world, MeasurementRows* rows, ProtocolCounters* counters) {
  const RadioModel radio(world.scenario, world.walls, world.aps, 5);
  ProtocolSimulator simulator(ProtocolConfig::FromScenario(world.scenario), radio, world.aps);
  Stroll phone;
  RandomStream beacon_rng(5, EntityKind::kWalk, 0, Purpose::kBeacon);
  RandomStream ranging_rng(5, EntityKind::kWalk, 0, Purpose::kRanging);
  simulator.Run(phone, 0, 20'000'000'000, 3.0, beacon_rng, ranging_rng, rows, counters);
}

// Rows appended after existing ones (more than 2,000 of them: several chunks
// of any chunked store) are the rows of a run into empty columns, and the rows
// before them are left as they were.
TEST(ProtocolRows, AppendedRowsEqualAFreshRunAcrossChunks) {
  const World world = MakeWorld();
  MeasurementRows fresh;
  ProtocolCounters fresh_counters;
  RunStroll(world, &fresh, &fresh_counters);
  ASSERT_GT(fresh.size(), 2000u);
  ASSERT_EQ(static_cast<int64_t>(fresh.size()), fresh_counters.measurements);
  size_t nlos = 0;
  for (uint8_t los : fresh.los) nlos += los == 0 ? 1 : 0;
  EXPECT_GT(nlos, 0u);
  EXPECT_LT(nlos, fresh.size());

  MeasurementRows appended;
  ProtocolCounters counters;
  RunStroll(world, &appended, &counters);  // 1st run, then the same run appended
  const size_t first = appended.size();
  RunStroll(world, &appended, &counters);
  ASSERT_EQ(appended.size(), 2 * first);
  ASSERT_EQ(first, fresh.size());
  for (size_t part = 0; part < 2; ++part) {
    for (size_t i = 0; i < first; ++i) {
      const size_t k = part * first + i;
      ASSERT_EQ(appended.time_ns[k], fresh.time_ns[i]) << k;
      ASSERT_EQ(appended.ap[k], fresh.ap[i]) << k;
      ASSERT_EQ(appended.rtt_cycles[k], fresh.rtt_cycles[i]) << k;
      ASSERT_EQ(std::bit_cast<uint64_t>(appended.rtt_ns[k]), std::bit_cast<uint64_t>(fresh.rtt_ns[i])) << k;
      ASSERT_EQ(std::bit_cast<uint64_t>(appended.rssi_dbm[k]), std::bit_cast<uint64_t>(fresh.rssi_dbm[i])) << k;
      ASSERT_EQ(std::bit_cast<uint64_t>(appended.true_x_m[k]), std::bit_cast<uint64_t>(fresh.true_x_m[i])) << k;
      ASSERT_EQ(std::bit_cast<uint64_t>(appended.true_y_m[k]), std::bit_cast<uint64_t>(fresh.true_y_m[i])) << k;
      ASSERT_EQ(appended.walls[k], fresh.walls[i]) << k;
      ASSERT_EQ(appended.los[k], fresh.los[i]) << k;
    }
  }
  // One floor: the multi-floor columns stay empty.
  EXPECT_TRUE(appended.true_z_m.empty());
  EXPECT_TRUE(appended.slabs.empty());
  EXPECT_EQ(counters.measurements, 2 * fresh_counters.measurements);
}

}  // namespace
}  // namespace peeploc::sim
