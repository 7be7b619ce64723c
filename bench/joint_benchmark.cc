// Cost of peeploc_joint's solve (issue 16; docs/benchmarks.md, "peeploc_joint").
//
//   build/bench/joint_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// BM_JointSolve/<walks>/<threads>: RefineJoint (every Ceres round, the (sigma, mu)
// refits and the AP covariance) on floorplan A simulated with that many walks,
// from the peeploc_nlos map (built once, outside the timing). The counters give
// the problem size: crowd rows and parameter blocks' walks.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "source_dir.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/joint_refine.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::est {
namespace {

struct Prepared {
  Dataset data;
  ApMap init;
};

const Prepared& FloorplanA(int walks) {
  static std::map<int, std::unique_ptr<Prepared>> cache;
  auto& slot = cache[walks];
  if (!slot) {
    auto scenario = sim::LoadScenarioFile(peeploc::bench::SourceDir() +
                                          "/scenarios/paper/A.yaml");
    PEEPLOC_CHECK(scenario.ok(), "scenario");
    scenario->crowd.walks = walks;
    auto d = sim::Simulate(scenario.value(), sim::SimulateOptions{});
    PEEPLOC_CHECK(d.ok(), "simulate");
    Registry r;
    RegisterBuiltinEstimators(r);
    auto builder = r.CreateBuilder("peeploc_nlos", {});
    PEEPLOC_CHECK(builder.ok(), "builder");
    auto map = builder.value()->Build(d->obs, nullptr);
    PEEPLOC_CHECK(map.ok(), "map");
    slot = std::make_unique<Prepared>(Prepared{std::move(d.value()), std::move(map.value())});
  }
  return *slot;
}

void BM_JointSolve(benchmark::State& state) {
  const Prepared& p = FloorplanA(static_cast<int>(state.range(0)));
  JointOptions o;
  o.bounds = p.data.obs.world.bounds;
  o.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    auto sol = RefineJoint(p.data.obs, p.init, o);
    PEEPLOC_CHECK(sol.ok(), "solve");
    benchmark::DoNotOptimize(sol);
  }
  state.counters["crowd_rows"] = static_cast<double>(p.data.obs.crowd.size());
  state.counters["walks"] = static_cast<double>(p.data.obs.walks.size());
}
BENCHMARK(BM_JointSolve)
    ->ArgsProduct({{10, 100}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace peeploc::est

BENCHMARK_MAIN();
