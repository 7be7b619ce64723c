// Wall index and radio hot path.
//
//   BM_CrossGrid / BM_CrossBruteForce: walls crossed by one ray, against the
//     number of walls. The building grows with its wall count (constant wall
//     density, as real floor plans do) and rays are at most 40 m long (the
//     reach of a -60 dBm beacon cutoff), so the grid's cost stays nearly flat
//     while the brute force grows linearly.
//   BM_CrossFan / BM_CrossGridFromOrigin: the same, all rays from one point
//     (an AP), through its WallFan vs the grid.
//   BM_RadioMeasurement: one ranging measurement as the simulator makes it:
//     Path() + SampleRssi() + SampleDelivered() + SampleRttCycles().
//
// Run: build-perf/bench/walls_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "peeploc/core/random.h"
#include "peeploc/core/units.h"
#include "peeploc/core/walls.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"

namespace peeploc {
namespace {

// About one wall per 10 m^2 (a 6 m x 6 m room has 4 walls shared by two rooms
// each: 2 walls per 36 m^2; doors, corridors and partitions add more).
constexpr double kWallDensityPerM2 = 0.1;

struct RandomBuilding {
  WallIndex index;
  double side_m = 0.0;
};

RandomBuilding MakeBuilding(int64_t walls) {
  RandomStream rng(1, EntityKind::kWorld, 0, Purpose::kBuilding);
  const double side = std::sqrt(static_cast<double>(walls) / kWallDensityPerM2);
  std::vector<Wall> list;
  list.reserve(static_cast<size_t>(walls));
  for (int64_t i = 0; i < walls; ++i) {
    const Vec2 a{rng.Uniform(0, side), rng.Uniform(0, side)};
    const double len = rng.Uniform(1.0, 8.0);
    // Mostly axis-aligned, like floor plans.
    const bool horizontal = rng.Bernoulli(0.5);
    const Vec2 b = horizontal ? Vec2{std::min(side, a.x + len), a.y} : Vec2{a.x, std::min(side, a.y + len)};
    list.push_back({{a, b}, static_cast<int32_t>(rng.UniformInt(2)), false});
  }
  std::vector<Material> materials = {{"drywall", 3.0, 0.06, 0.08}, {"concrete", 12.0, 0.44, 0.15}};
  return {WallIndex(std::move(list), std::move(materials), {{0, 0}, {side, side}}, 4.0), side};
}

std::vector<Segment> MakeRays(double side_m, int count) {
  RandomStream rng(2, EntityKind::kWorld, 0, Purpose::kTestPoint);
  std::vector<Segment> rays;
  for (int i = 0; i < count; ++i) {
    const Vec2 p{rng.Uniform(0, side_m), rng.Uniform(0, side_m)};
    const double len = rng.Uniform(0.0, std::min(40.0, side_m));
    const double phi = rng.Uniform(0, 2 * kPi);
    const Vec2 q{std::clamp(p.x + len * std::cos(phi), 0.0, side_m),
                 std::clamp(p.y + len * std::sin(phi), 0.0, side_m)};
    rays.push_back({p, q});
  }
  return rays;
}

// Times `cross(building, ray)` over 4096 random rays in a building of
// state.range(0) walls, one ray per iteration.
template <class Cross>
void TimeRays(benchmark::State& state, Cross cross) {
  const RandomBuilding building = MakeBuilding(state.range(0));
  const std::vector<Segment> rays = MakeRays(building.side_m, 4096);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(cross(building, rays[i++ & 4095]));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// The rays' lengths and directions moved to start at `origin`, clamped to the
// building.
std::vector<Vec2> EndsFrom(const Vec2& origin, const std::vector<Segment>& rays, double side_m) {
  std::vector<Vec2> ends;
  for (const Segment& r : rays) {
    const Vec2 q = origin + (r.b - r.a);
    ends.push_back({std::clamp(q.x, 0.0, side_m), std::clamp(q.y, 0.0, side_m)});
  }
  return ends;
}

void BM_CrossGrid(benchmark::State& state) {
  TimeRays(state, [](const RandomBuilding& b, const Segment& r) { return b.index.Cross(r.a, r.b); });
}
BENCHMARK(BM_CrossGrid)->RangeMultiplier(4)->Range(64, 16384);

// The same rays' lengths and directions, but all from one origin (as an AP's
// rays are) through that origin's WallFan: same answers as BM_CrossGrid.
void BM_CrossFan(benchmark::State& state) {
  const RandomBuilding building = MakeBuilding(state.range(0));
  const std::vector<Segment> rays = MakeRays(building.side_m, 4096);
  const Vec2 origin{0.5 * building.side_m, 0.5 * building.side_m};
  const WallFan fan(building.index, origin);
  const std::vector<Vec2> ends = EndsFrom(origin, rays, building.side_m);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(fan.Cross(ends[i++ & 4095]));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["entries"] = static_cast<double>(fan.entries());
}
BENCHMARK(BM_CrossFan)->RangeMultiplier(4)->Range(64, 16384);

// The grid on the same rays from one origin, for a like-for-like comparison.
void BM_CrossGridFromOrigin(benchmark::State& state) {
  const RandomBuilding building = MakeBuilding(state.range(0));
  const std::vector<Segment> rays = MakeRays(building.side_m, 4096);
  const Vec2 origin{0.5 * building.side_m, 0.5 * building.side_m};
  const std::vector<Vec2> ends = EndsFrom(origin, rays, building.side_m);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(building.index.Cross(origin, ends[i++ & 4095]));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_CrossGridFromOrigin)->RangeMultiplier(4)->Range(64, 16384);

void BM_CrossBruteForce(benchmark::State& state) {
  TimeRays(state, [](const RandomBuilding& b, const Segment& r) { return b.index.CrossBruteForce(r.a, r.b); });
}
BENCHMARK(BM_CrossBruteForce)->RangeMultiplier(4)->Range(64, 16384);

// Floorplan-A-sized building (94 m x 37 m, paper Table 2) with 6 m rooms on
// both sides of a 3 m corridor and 9 APs in rooms; argument: grid cell size.
void BM_RadioMeasurement(benchmark::State& state) {
  sim::Scenario scenario = sim::DefaultScenario();
  scenario.building.length_m = 94.0;
  scenario.building.width_m = 37.0;
  std::vector<Material> materials;
  for (const auto& [name, m] : scenario.materials) {
    materials.push_back({name, m.attenuation_db, m.excess_delay_ns, m.multipath_excess});
  }
  const auto material = [&](const char* name) {
    int32_t k = 0;
    for (const auto& [n, m] : scenario.materials) {
      if (n == name) return k;
      ++k;
    }
    return int32_t{0};
  };
  const int32_t drywall = material("drywall");
  const int32_t concrete = material("concrete");
  const double len = 94.0, wid = 37.0, c0 = 17.0, c1 = 20.0;
  std::vector<Wall> walls = {{{{0, 0}, {len, 0}}, concrete, true},
                             {{{len, 0}, {len, wid}}, concrete, true},
                             {{{len, wid}, {0, wid}}, concrete, true},
                             {{{0, wid}, {0, 0}}, concrete, true},
                             {{{0, c0}, {len, c0}}, drywall, false},
                             {{{0, c1}, {len, c1}}, drywall, false}};
  for (double x = 6.0; x < len; x += 6.0) {
    walls.push_back({{{x, 0}, {x, c0}}, drywall, false});
    walls.push_back({{{x, c1}, {x, wid}}, drywall, false});
  }
  const WallIndex index(std::move(walls), std::move(materials), {{0, 0}, {len, wid}},
                        static_cast<double>(state.range(0)));
  std::vector<sim::SimAp> aps;
  for (int j = 0; j < 9; ++j) {
    sim::SimAp ap;
    ap.position = {5.0 + 10.5 * j, (j % 2 == 0) ? 8.0 : 29.0};
    ap.model_name = "netgear_r6300v2";
    ap.processing_ns = 10250.0;
    aps.push_back(ap);
  }
  const sim::RadioModel radio(scenario, index, aps, 1);
  RandomStream rng(3, EntityKind::kWalk, 0, Purpose::kRanging);
  std::vector<Vec2> phones;
  for (int i = 0; i < 4096; ++i) phones.push_back({rng.Uniform(0, len), rng.Uniform(0, wid)});
  size_t i = 0;
  int64_t delivered = 0;
  for (auto _ : state) {
    const auto ap = static_cast<int32_t>(i % 9);
    const sim::PathGeometry path = radio.Path(ap, phones[i & 4095]);
    const double rssi = radio.SampleRssi(path, rng);
    if (radio.SampleDelivered(rssi, rng)) {
      ++delivered;
      benchmark::DoNotOptimize(radio.SampleRttCycles(ap, path, rssi, 0.0, rng));
    }
    ++i;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["delivered"] = static_cast<double>(delivered) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RadioMeasurement)->ArgName("cell_m")->Arg(2)->Arg(4)->Arg(8);

}  // namespace
}  // namespace peeploc

BENCHMARK_MAIN();
